//! The mu-I rheology from coarse-grained data: the linear laws mu = mu_s + a I (Eq. 26) and
//! phi = phi0 - c I (Eq. 27) for I > 0.02, and the Jop et al. law (Eq. 28).

use serde::Serialize;

use super::FitError;
use super::linear::fit_line;
use super::nonlinear::{Bound, NlsModel, fit};
use crate::theory::rheology::JopFriction;

/// The paper's lower cut-off of the inertial number for Eqs. 26-27: below it the short flow
/// time leaves the bed unequilibrated (Sec. IV C).
pub const I_MIN: f64 = 0.02;

/// mu = mu_s + a I (Eq. 26).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinearFrictionFit {
    /// mu_s.
    pub mu_s: f64,
    /// Standard error of mu_s.
    pub mu_s_se: f64,
    /// a.
    pub a: f64,
    /// Standard error of a.
    pub a_se: f64,
    /// R^2.
    pub r_squared: f64,
    /// Points used (I > i_min, both finite).
    pub n: usize,
}

/// phi = phi0 - c I (Eq. 27).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolidFractionFit {
    /// phi0.
    pub phi0: f64,
    /// Standard error of phi0.
    pub phi0_se: f64,
    /// c.
    pub c: f64,
    /// Standard error of c.
    pub c_se: f64,
    /// R^2.
    pub r_squared: f64,
    /// Points used.
    pub n: usize,
}

/// A fitted Jop law with standard errors.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JopFit {
    /// Parameters.
    pub law: JopFriction,
    /// Standard error of mu_s.
    pub mu_s_se: f64,
    /// Standard error of mu_m (from the covariance of mu_s and mu_m - mu_s).
    pub mu_m_se: f64,
    /// Standard error of I0.
    pub i0_se: f64,
    /// R^2.
    pub r_squared: f64,
    /// Points used.
    pub n: usize,
    /// Gauss-Newton iterations.
    pub iterations: u64,
}

fn select(
    what: &'static str,
    i: &[f64],
    y: &[f64],
    i_min: f64,
) -> Result<(Vec<f64>, Vec<f64>), FitError> {
    if i.len() != y.len() {
        return Err(FitError::Invalid {
            what,
            detail: format!("{} values of I for {} values", i.len(), y.len()),
        });
    }
    let (xs, ys): (Vec<f64>, Vec<f64>) = i
        .iter()
        .zip(y)
        .filter(|(i, y)| i.is_finite() && y.is_finite() && **i > i_min)
        .map(|(i, y)| (*i, *y))
        .unzip();
    if xs.len() < 3 {
        return Err(FitError::TooFewPoints {
            what,
            got: xs.len(),
            need: 3,
            hint: format!(" with finite values and I > {i_min}"),
        });
    }
    Ok((xs, ys))
}

/// Fits Eq. 26 to (I, mu) points with I > `i_min` (the paper: [`I_MIN`]).
pub fn fit_linear_friction(
    i: &[f64],
    mu: &[f64],
    i_min: f64,
) -> Result<LinearFrictionFit, FitError> {
    const WHAT: &str = "fit of mu = mu_s + a I (Eq. 26)";
    let (x, y) = select(WHAT, i, mu, i_min)?;
    let f = fit_line(WHAT, &x, &y)?;
    Ok(LinearFrictionFit {
        mu_s: f.params[0],
        mu_s_se: f.std_errors[0],
        a: f.params[1],
        a_se: f.std_errors[1],
        r_squared: f.r_squared,
        n: f.n,
    })
}

/// Fits Eq. 27 to (I, phi) points with I > `i_min`.
pub fn fit_solid_fraction(
    i: &[f64],
    phi: &[f64],
    i_min: f64,
) -> Result<SolidFractionFit, FitError> {
    const WHAT: &str = "fit of phi = phi0 - c I (Eq. 27)";
    let (x, y) = select(WHAT, i, phi, i_min)?;
    let f = fit_line(WHAT, &x, &y)?;
    Ok(SolidFractionFit {
        phi0: f.params[0],
        phi0_se: f.std_errors[0],
        c: -f.params[1],
        c_se: f.std_errors[1],
        r_squared: f.r_squared,
        n: f.n,
    })
}

struct JopModel {
    i: Vec<f64>,
    mu: Vec<f64>,
}

impl NlsModel for JopModel {
    fn n_params(&self) -> usize {
        3
    }
    fn n_points(&self) -> usize {
        self.i.len()
    }
    fn observed(&self, k: usize) -> f64 {
        self.mu[k]
    }
    // theta = (mu_s, delta = mu_m - mu_s, I0)
    fn predict(&self, k: usize, t: &[f64], g: &mut [f64]) -> f64 {
        let i = self.i[k];
        let s = i / (i + t[2]);
        g[0] = 1.0;
        g[1] = s;
        g[2] = -t[1] * i / (i + t[2]).powi(2);
        t[0] + t[1] * s
    }
}

/// Fits Eq. 28 to (I, mu) points with I > `i_min` (inclined-plane data: the paper uses
/// I in (0.01, 0.13)) by Gauss-Newton with a More-Thuente line search, optimising
/// (mu_s, ln(mu_m - mu_s), ln I0) so that mu_m > mu_s and I0 > 0. Starts from `start`
/// (default: the paper's law). Refuses fewer than 4 points.
pub fn fit_jop(
    i: &[f64],
    mu: &[f64],
    i_min: f64,
    start: Option<JopFriction>,
) -> Result<JopFit, FitError> {
    const WHAT: &str = "fit of the Jop law (Eq. 28)";
    let (x, y) = select(WHAT, i, mu, i_min)?;
    let s = start.unwrap_or_else(JopFriction::paper);
    let model = JopModel { i: x, mu: y };
    let f = fit(
        WHAT,
        &model,
        &[s.mu_s, s.mu_m - s.mu_s, s.i0],
        &[Bound::Free, Bound::Positive, Bound::Positive],
    )?;
    let c = &f.covariance;
    let var_mu_m = c[0] + c[4] + 2.0 * c[1];
    Ok(JopFit {
        law: JopFriction {
            mu_s: f.theta[0],
            mu_m: f.theta[0] + f.theta[1],
            i0: f.theta[2],
        },
        mu_s_se: f.std_errors[0],
        mu_m_se: var_mu_m.max(0.0).sqrt(),
        i0_se: f.std_errors[2],
        r_squared: f.r_squared,
        n: model.i.len(),
        iterations: f.iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::theory::rheology::FrictionLaw;

    #[test]
    fn linear_laws_ignore_points_below_the_cutoff() {
        let i: Vec<f64> = (0..30).map(|k| 0.005 * k as f64).collect();
        let mu: Vec<f64> = i
            .iter()
            .map(|i| if *i > I_MIN { 0.3 + 1.2 * i } else { 9.0 })
            .collect();
        let f = fit_linear_friction(&i, &mu, I_MIN).unwrap();
        assert!((f.mu_s - 0.3).abs() < 1e-10 && (f.a - 1.2).abs() < 1e-9);
        let phi: Vec<f64> = i.iter().map(|i| 0.6 - 0.4 * i).collect();
        let p = fit_solid_fraction(&i, &phi, I_MIN).unwrap();
        assert!((p.phi0 - 0.6).abs() < 1e-10 && (p.c - 0.4).abs() < 1e-9);
    }

    #[test]
    fn jop_exact_data_from_poor_start() {
        let law = JopFriction::paper();
        let i: Vec<f64> = (1..=20).map(|k| 0.0065 * k as f64).collect();
        let mu: Vec<f64> = i.iter().map(|&i| law.friction(i)).collect();
        let start = JopFriction {
            mu_s: 0.2,
            mu_m: 0.5,
            i0: 0.1,
        };
        let f = fit_jop(&i, &mu, 0.0, Some(start)).unwrap();
        assert!((f.law.mu_s - 0.364).abs() < 1e-6, "{f:?}");
        assert!((f.law.mu_m / 0.968 - 1.0).abs() < 1e-4, "{f:?}");
        assert!((f.law.i0 / 0.875 - 1.0).abs() < 1e-4, "{f:?}");
    }

    #[test]
    fn too_few_points_above_cutoff_named() {
        let e = fit_linear_friction(&[0.01, 0.03, 0.015], &[0.3, 0.4, 0.35], I_MIN).unwrap_err();
        assert!(e.to_string().contains("I > 0.02"), "{e}");
    }
}
