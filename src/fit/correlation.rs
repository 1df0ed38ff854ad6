//! Fit of the correlation for A over many systems (paper Eq. 29): five constants C_A, a1, a2,
//! a3, mu_p0 with standard errors.

use serde::Serialize;

use super::FitError;
use super::nonlinear::{Bound, NlsModel, fit};
use crate::theory::correlation::VelocityCorrelation;

/// One system for the Eq. 29 fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CorrelationPoint {
    /// Gravity (cm/s^2).
    pub g: f64,
    /// Exit radius r1 (cm).
    pub r1: f64,
    /// Particle diameter (cm).
    pub d_p: f64,
    /// Free-surface radius r2 (cm).
    pub r2: f64,
    /// Particle friction mu_p.
    pub mu_p: f64,
    /// Fitted A (cm^2/s).
    pub a: f64,
}

/// Fitted Eq. 29.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CorrelationFit {
    /// The constants.
    pub correlation: VelocityCorrelation,
    /// Standard errors in the order C_A, a1, a2, a3, mu_p0.
    pub std_errors: [f64; 5],
    /// R^2 of A.
    pub r_squared: f64,
    /// Systems used.
    pub n: usize,
    /// Gauss-Newton iterations.
    pub iterations: u64,
}

struct Model<'a>(&'a [CorrelationPoint]);

impl NlsModel for Model<'_> {
    fn n_params(&self) -> usize {
        5
    }
    fn n_points(&self) -> usize {
        self.0.len()
    }
    fn observed(&self, i: usize) -> f64 {
        self.0[i].a
    }
    fn predict(&self, i: usize, t: &[f64], g: &mut [f64]) -> f64 {
        let p = &self.0[i];
        let (c, a1, a2, a3, m0) = (t[0], t[1], t[2], t[3], t[4]);
        let open = p.r1 - a1 * p.d_p;
        if open <= 0.0 {
            g.iter_mut().for_each(|g| *g = 0.0);
            return 0.0;
        }
        let sg = p.g.sqrt();
        let o15 = open.powf(1.5);
        let h = 1.0 - a2 * p.r1 / p.r2;
        let e = (-p.mu_p / m0).exp();
        let f = 1.0 + a3 * e;
        g[0] = sg * o15 * h * f;
        g[1] = c * sg * 1.5 * open.sqrt() * (-p.d_p) * h * f;
        g[2] = c * sg * o15 * (-p.r1 / p.r2) * f;
        g[3] = c * sg * o15 * h * e;
        g[4] = c * sg * o15 * h * a3 * e * p.mu_p / (m0 * m0);
        c * g[0]
    }
}

/// Fits Eq. 29 to the systems' fitted A by unweighted least squares in A, starting from
/// `start` (default: the paper's constants), with mu_p0 kept positive. The five constants are
/// identifiable only when the systems vary r1 (or d_p), r2 and mu_p (three or more values of
/// mu_p), as Table I does; otherwise the design is singular and the fit is
/// refused. Needs at least 6 systems.
pub fn fit_correlation(
    points: &[CorrelationPoint],
    start: Option<VelocityCorrelation>,
) -> Result<CorrelationFit, FitError> {
    const WHAT: &str = "fit of the correlation for A (Eq. 29)";
    if let Some(i) = points.iter().position(|p| {
        ![p.g, p.r1, p.d_p, p.r2, p.mu_p, p.a]
            .iter()
            .all(|v| v.is_finite())
            || p.r2 <= 0.0
    }) {
        return Err(FitError::NonFinite {
            what: WHAT,
            column: "system parameters or A",
            index: i,
        });
    }
    let s = start.unwrap_or_else(VelocityCorrelation::paper);
    let f = fit(
        WHAT,
        &Model(points),
        &[s.c_a, s.a1, s.a2, s.a3, s.mu_p0],
        &[
            Bound::Free,
            Bound::Free,
            Bound::Free,
            Bound::Free,
            Bound::Positive,
        ],
    )?;
    let t = &f.theta;
    Ok(CorrelationFit {
        correlation: VelocityCorrelation {
            c_a: t[0],
            a1: t[1],
            a2: t[2],
            a3: t[3],
            mu_p0: t[4],
        },
        std_errors: [
            f.std_errors[0],
            f.std_errors[1],
            f.std_errors[2],
            f.std_errors[3],
            f.std_errors[4],
        ],
        r_squared: f.r_squared,
        n: points.len(),
        iterations: f.iterations,
    })
}
