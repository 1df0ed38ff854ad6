//! Quantities at the exit: the effective bulk density from mdot against A theta_w L_y
//! (Fig. 16) and the exit-stress fraction sigma_rr(r1) / sigma_rr,max (Fig. 7).

use serde::Serialize;

use super::FitError;
use super::linear::fit_proportional;

/// One system's flow rate and fitted A, for the Fig. 16 fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlowPoint {
    /// Measured mass flow rate (g/s).
    pub mdot: f64,
    /// Fitted A (cm^2/s).
    pub a: f64,
    /// Full wedge angle (radians).
    pub theta_w: f64,
    /// Thickness L_y = b (cm).
    pub l_y: f64,
}

/// Effective exit density from Eq. 10, mdot = rho A theta_w b.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExitDensityFit {
    /// Slope rho (g/cm^3) of mdot against A theta_w L_y, through the origin.
    pub rho: f64,
    /// Standard error of rho.
    pub rho_se: f64,
    /// Effective solid fraction at the exit rho / rho_p.
    pub phi1: f64,
    /// Standard error of phi1.
    pub phi1_se: f64,
    /// R^2 (centred).
    pub r_squared: f64,
    /// Systems used.
    pub n: usize,
}

/// Fits mdot = rho (A theta_w L_y) through the origin (paper: rho = 1.43 g/cm^3,
/// phi1 = 0.57 for rho_p = 2.5). Refuses fewer than 2 systems.
pub fn fit_exit_density(points: &[FlowPoint], rho_p: f64) -> Result<ExitDensityFit, FitError> {
    const WHAT: &str = "fit of mdot = rho A theta_w L_y (Eq. 10, Fig. 16)";
    let x: Vec<f64> = points.iter().map(|p| p.a * p.theta_w * p.l_y).collect();
    let y: Vec<f64> = points.iter().map(|p| p.mdot).collect();
    let f = fit_proportional(WHAT, &x, &y, None)?;
    let (rho, rho_se) = f.param(0);
    Ok(ExitDensityFit {
        rho,
        rho_se,
        phi1: rho / rho_p,
        phi1_se: rho_se / rho_p,
        r_squared: f.r_squared,
        n: f.n,
    })
}

/// sigma_rr at the exit relative to its maximum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExitStress {
    /// Centre of the exit bin (cm).
    pub r_exit: f64,
    /// sigma_rr in the exit bin (dyn/cm^2).
    pub sigma_exit: f64,
    /// Largest sigma_rr of the profile (dyn/cm^2).
    pub sigma_max: f64,
    /// Where the maximum is (cm).
    pub r_max: f64,
    /// sigma_exit / sigma_max.
    pub fraction: f64,
    /// Standard error of the fraction, from the bins' standard errors when given (treated as
    /// independent), else NaN.
    pub fraction_se: f64,
}

/// The exit-stress fraction: the exit bin is the first bin whose centre is at or above r1 and
/// whose sigma_rr is finite (with bins starting at r1 its centre is r1 + d_p/2, where the
/// lowest grains sit); the maximum is over all finite bins. Refuses a profile with no finite
/// bin above r1 or a non-positive maximum.
pub fn exit_stress_fraction(
    r: &[f64],
    sigma_rr: &[f64],
    sigma_rr_se: Option<&[f64]>,
    r1: f64,
) -> Result<ExitStress, FitError> {
    const WHAT: &str = "exit-stress fraction sigma_rr(r1)/sigma_rr,max (Fig. 7)";
    if r.len() != sigma_rr.len() || sigma_rr_se.is_some_and(|s| s.len() != r.len()) {
        return Err(FitError::Invalid {
            what: WHAT,
            detail: "radii, stresses and errors differ in length".into(),
        });
    }
    let exit = (0..r.len())
        .filter(|&i| r[i] >= r1 && sigma_rr[i].is_finite())
        .min_by(|&a, &b| r[a].total_cmp(&r[b]))
        .ok_or(FitError::TooFewPoints {
            what: WHAT,
            got: 0,
            need: 1,
            hint: format!(" bin with finite sigma_rr at r >= r1 = {r1:.4} cm"),
        })?;
    let imax = (0..r.len())
        .filter(|&i| sigma_rr[i].is_finite())
        .max_by(|&a, &b| sigma_rr[a].total_cmp(&sigma_rr[b]))
        .expect("the exit bin is finite");
    let (se, sm) = (sigma_rr[exit], sigma_rr[imax]);
    if sm.is_nan() || sm <= 0.0 {
        return Err(FitError::Invalid {
            what: WHAT,
            detail: format!("maximum sigma_rr is {sm}, not positive (no compressive stress)"),
        });
    }
    let fraction = se / sm;
    let fraction_se = sigma_rr_se.map_or(f64::NAN, |e| {
        if exit == imax {
            0.0
        } else {
            (e[exit] / sm).hypot(fraction * e[imax] / sm)
        }
    });
    Ok(ExitStress {
        r_exit: r[exit],
        sigma_exit: se,
        sigma_max: sm,
        r_max: r[imax],
        fraction,
        fraction_se,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_two_flow_rates_give_the_papers_density() {
        // S1-S5 of Table II with theta_w = 30 deg, b = 1 cm.
        let pts: Vec<FlowPoint> = [
            (65.504, 47.86),
            (103.315, 76.44),
            (145.461, 107.98),
            (188.289, 140.83),
            (233.129, 174.64),
        ]
        .iter()
        .map(|&(a, mdot)| FlowPoint {
            mdot,
            a,
            theta_w: 30f64.to_radians(),
            l_y: 1.0,
        })
        .collect();
        let f = fit_exit_density(&pts, 2.5).unwrap();
        assert!((f.rho - 1.43).abs() < 0.01, "{f:?}");
        assert!((f.phi1 - 0.57).abs() < 0.01);
    }

    #[test]
    fn exit_fraction_picks_first_bin_above_r1() {
        let r = [1.5, 1.6, 1.7, 1.8, 1.9];
        let s = [f64::NAN, 100.0, 500.0, 1000.0, 400.0];
        let e = exit_stress_fraction(&r, &s, None, 1.55).unwrap();
        assert_eq!(e.r_exit, 1.6);
        assert!((e.fraction - 0.1).abs() < 1e-12 && e.r_max == 1.8);
    }
}
