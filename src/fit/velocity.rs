//! The velocity constant A from v_r = -A / r (paper Eq. 4).

use serde::Serialize;

use super::linear::fit_proportional;
use super::{CentralRegion, FitError};

/// A fitted to a radial velocity profile.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VelocityFit {
    /// A (cm^2/s), positive for discharge.
    pub a: f64,
    /// Standard error of A (cm^2/s), from the fit residuals.
    pub a_se: f64,
    /// R^2 of v_r against -A/r over the fitted bins (centred, see `LinearFit`).
    pub r_squared: f64,
    /// Bins used.
    pub n_bins: usize,
    /// Region fitted.
    pub region: CentralRegion,
}

/// Fits v_r = -A/r by least squares in 1/r through the origin, over the bins whose centre is
/// in `region` and whose v_r is finite. Unweighted: the bins of a time- and run-averaged
/// profile have similar errors in the central region, and weighting by per-bin standard errors
/// would let a few quiet bins near the surface dominate. Refuses fewer than 3 bins and a
/// profile with no flow (A not positive by more than two standard errors).
pub fn fit_velocity_constant(
    r: &[f64],
    v_r: &[f64],
    region: CentralRegion,
) -> Result<VelocityFit, FitError> {
    const WHAT: &str = "fit of v_r = -A/r (Eq. 4)";
    if r.len() != v_r.len() {
        return Err(FitError::Invalid {
            what: WHAT,
            detail: format!("{} radii for {} velocities", r.len(), v_r.len()),
        });
    }
    let (x, y): (Vec<f64>, Vec<f64>) = r
        .iter()
        .zip(v_r)
        .filter(|(r, v)| region.contains(**r) && v.is_finite() && **r > 0.0)
        .map(|(r, v)| (-1.0 / r, *v))
        .unzip();
    if x.len() < 3 {
        return Err(FitError::TooFewPoints {
            what: WHAT,
            got: x.len(),
            need: 3,
            hint: format!(
                " with finite v_r in the central region {:.3} <= r <= {:.3} cm",
                region.r_lo, region.r_hi
            ),
        });
    }
    let f = fit_proportional(WHAT, &x, &y, None)?;
    let (a, a_se) = f.param(0);
    if a.is_nan() || a <= 2.0 * a_se {
        return Err(FitError::NoFlow {
            what: WHAT,
            detail: format!("A = {a:.4} +- {a_se:.4} cm^2/s is not positive (no discharge?)"),
        });
    }
    Ok(VelocityFit {
        a,
        a_se,
        r_squared: f.r_squared,
        n_bins: f.n,
        region,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_profile_gives_a_and_unit_r2() {
        let r: Vec<f64> = (0..100).map(|i| 1.55 + 0.1 * (i as f64 + 0.5)).collect();
        let v: Vec<f64> = r.iter().map(|r| -103.3 / r).collect();
        let f = fit_velocity_constant(
            &r,
            &v,
            CentralRegion::between_boundary_layers(1.55, 11.55, 0.1),
        )
        .unwrap();
        assert!((f.a - 103.3).abs() < 1e-9 && f.r_squared > 1.0 - 1e-12);
        assert_eq!(f.n_bins, 80);
    }

    #[test]
    fn static_bed_is_refused_as_no_flow() {
        let r: Vec<f64> = (0..100).map(|i| 1.55 + 0.1 * (i as f64 + 0.5)).collect();
        let v: Vec<f64> = (0..100)
            .map(|i| if i % 2 == 0 { 1e-3 } else { -1e-3 })
            .collect();
        let err = fit_velocity_constant(
            &r,
            &v,
            CentralRegion::between_boundary_layers(1.55, 11.55, 0.1),
        )
        .unwrap_err();
        assert!(matches!(err, FitError::NoFlow { .. }), "{err}");
    }
}
