//! The stress ratio k = sigma_thetatheta / sigma_rr as the level of the flat central region of
//! its profile (paper Sec. IV D, Fig. 12d; Table II "k fitted").

use serde::Serialize;

use super::linear::fit_line;
use super::{CentralRegion, FitError};

/// Relative drift of k across the region above which the profile is not called flat.
pub const FLATNESS_TOLERANCE: f64 = 0.10;

/// The fitted level of k.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StressRatioFit {
    /// k: mean of the bins' k in the region (the horizontal line of Fig. 12d).
    pub k: f64,
    /// Standard error of k: sample standard deviation of the bins / sqrt(n).
    pub k_se: f64,
    /// Bins used.
    pub n_bins: usize,
    /// Change of k across the region from a straight-line fit, slope * (r_hi - r_lo).
    pub drift: f64,
    /// Standard error of the drift.
    pub drift_se: f64,
    /// Flatness check: |drift| <= FLATNESS_TOLERANCE * k.
    pub flat: bool,
    /// Region fitted.
    pub region: CentralRegion,
}

/// Fits the level of k over the bins in `region` with finite k. The flatness check fits a
/// straight line k = k0 + s r to the same bins and calls the profile flat when the change
/// s (r_hi - r_lo) is at most 10 % of k; the result says so rather than failing, so that a
/// non-flat profile is reported, not hidden. Refuses fewer than 3 bins.
pub fn fit_stress_ratio(
    r: &[f64],
    k: &[f64],
    region: CentralRegion,
) -> Result<StressRatioFit, FitError> {
    const WHAT: &str = "level of the stress ratio k";
    if r.len() != k.len() {
        return Err(FitError::Invalid {
            what: WHAT,
            detail: format!("{} radii for {} values of k", r.len(), k.len()),
        });
    }
    let (rs, ks): (Vec<f64>, Vec<f64>) = r
        .iter()
        .zip(k)
        .filter(|(r, k)| region.contains(**r) && k.is_finite())
        .map(|(r, k)| (*r, *k))
        .unzip();
    let n = ks.len();
    if n < 3 {
        return Err(FitError::TooFewPoints {
            what: WHAT,
            got: n,
            need: 3,
            hint: format!(
                " with finite k in the central region {:.3} <= r <= {:.3} cm",
                region.r_lo, region.r_hi
            ),
        });
    }
    let mean = ks.iter().sum::<f64>() / n as f64;
    let var = ks.iter().map(|k| (k - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let width = region.r_hi - region.r_lo;
    let (drift, drift_se) = match fit_line(WHAT, &rs, &ks) {
        Ok(f) => (f.params[1] * width, f.std_errors[1] * width),
        // Every bin equal: perfectly flat.
        Err(FitError::ConstantResponse { .. }) => (0.0, 0.0),
        Err(e) => return Err(e),
    };
    Ok(StressRatioFit {
        k: mean,
        k_se: (var / n as f64).sqrt(),
        n_bins: n,
        drift,
        drift_se,
        flat: drift.abs() <= FLATNESS_TOLERANCE * mean.abs(),
        region,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_profile_with_boundary_layers_gives_its_level() {
        let r: Vec<f64> = (0..100).map(|i| 1.55 + 0.1 * (i as f64 + 0.5)).collect();
        // k = 2.28 inside, wild in the layers.
        let k: Vec<f64> = r
            .iter()
            .enumerate()
            .map(|(i, r)| {
                if *r < 2.5 || *r > 10.6 {
                    5.0
                } else {
                    2.28 + 0.01 * ((i % 3) as f64 - 1.0)
                }
            })
            .collect();
        let f = fit_stress_ratio(
            &r,
            &k,
            CentralRegion::between_boundary_layers(1.55, 11.55, 0.1),
        )
        .unwrap();
        assert!((f.k - 2.28).abs() < 2e-3 && f.flat, "{f:?}");
    }

    #[test]
    fn sloped_profile_is_flagged_not_flat() {
        let r: Vec<f64> = (0..100).map(|i| 1.55 + 0.1 * (i as f64 + 0.5)).collect();
        let k: Vec<f64> = r.iter().map(|r| 1.5 + 0.1 * r).collect();
        let f = fit_stress_ratio(
            &r,
            &k,
            CentralRegion::between_boundary_layers(1.55, 11.55, 0.1),
        )
        .unwrap();
        assert!(!f.flat && (f.drift - 0.8).abs() < 0.02, "{f:?}");
    }
}
