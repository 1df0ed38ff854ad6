//! Ordinary (and weighted) linear least squares with standard errors and R^2, on faer.
//!
//! The solution comes from faer's QR least-squares solver; the singular values of the design
//! (faer's SVD) decide whether it is rank deficient and give the covariance
//! s^2 (X^T X)^-1 = s^2 V S^-2 V^T, with s^2 = SS_res / (n - p).

use faer::Mat;
use faer::prelude::SolveLstsq;

use super::FitError;

/// Smallest accepted ratio of the smallest to the largest singular value of the design.
const MIN_SINGULAR_RATIO: f64 = 1e-10;

/// Result of a linear least-squares fit y = X beta.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LinearFit {
    /// Fitted coefficients beta, one per design column.
    pub params: Vec<f64>,
    /// Standard errors of the coefficients, sqrt(diag(s^2 (X^T W X)^-1)).
    pub std_errors: Vec<f64>,
    /// Covariance matrix of the coefficients (row-major, p x p).
    pub covariance: Vec<f64>,
    /// Coefficient of determination 1 - SS_res / SS_tot, SS_tot about the (weighted) mean of
    /// y, also for models without an intercept (so a through-origin fit that is worse than a
    /// constant gets R^2 < 0 rather than a flattering uncentred value).
    pub r_squared: f64,
    /// Residual standard deviation s = sqrt(SS_res / (n - p)).
    pub residual_std: f64,
    /// Number of points used.
    pub n: usize,
    /// Residual degrees of freedom n - p.
    pub dof: usize,
}

impl LinearFit {
    /// Coefficient `i`, with its standard error.
    pub fn param(&self, i: usize) -> (f64, f64) {
        (self.params[i], self.std_errors[i])
    }
}

/// Fits y = X beta by least squares. `design` is row-major with `p` columns (one row per
/// point); `weights`, if given, are the inverse variances of the points (weighted least
/// squares; the covariance is then still scaled by the residual variance, so only relative
/// weights matter). Refuses fewer than p + 1 points, non-finite input, a constant response and a
/// rank-deficient design.
pub fn least_squares(
    what: &'static str,
    design: &[f64],
    p: usize,
    y: &[f64],
    weights: Option<&[f64]>,
) -> Result<LinearFit, FitError> {
    let n = y.len();
    if p == 0 || design.len() != n * p {
        return Err(FitError::Invalid {
            what,
            detail: format!("design has {} entries, expected {n} x {p}", design.len()),
        });
    }
    if let Some(w) = weights {
        if w.len() != n {
            return Err(FitError::Invalid {
                what,
                detail: format!("{} weights for {n} points", w.len()),
            });
        }
        if let Some(i) = w.iter().position(|w| !w.is_finite() || *w <= 0.0) {
            return Err(FitError::Invalid {
                what,
                detail: format!("weight {i} is {} (expected a positive finite value)", w[i]),
            });
        }
    }
    if n < p + 1 {
        return Err(FitError::TooFewPoints {
            what,
            got: n,
            need: p + 1,
            hint: String::new(),
        });
    }
    if let Some(i) = y.iter().position(|v| !v.is_finite()) {
        return Err(FitError::NonFinite {
            what,
            column: "y",
            index: i,
        });
    }
    if let Some(i) = design.iter().position(|v| !v.is_finite()) {
        return Err(FitError::NonFinite {
            what,
            column: "design",
            index: i / p,
        });
    }
    let w = |i: usize| weights.map_or(1.0, |w| w[i]);
    let sw: f64 = (0..n).map(w).sum();
    let y_mean = (0..n).map(|i| w(i) * y[i]).sum::<f64>() / sw;
    let ss_tot: f64 = (0..n).map(|i| w(i) * (y[i] - y_mean).powi(2)).sum();
    let scale = y
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    if ss_tot <= (1e-14 * scale).powi(2) * sw {
        return Err(FitError::ConstantResponse {
            what,
            column: "y",
            value: y_mean,
        });
    }
    // Row scaling by sqrt(w) turns WLS into OLS.
    let x = Mat::<f64>::from_fn(n, p, |i, j| w(i).sqrt() * design[i * p + j]);
    let b = Mat::<f64>::from_fn(n, 1, |i, _| w(i).sqrt() * y[i]);
    let svd = x.thin_svd().map_err(|e| FitError::SingularDesign {
        what,
        detail: format!("SVD failed: {e:?}"),
    })?;
    let s = svd.S().column_vector();
    let s_max = s[0];
    let s_min = s[p - 1];
    if s_max.is_nan() || s_max <= 0.0 || s_min / s_max < MIN_SINGULAR_RATIO {
        return Err(FitError::SingularDesign {
            what,
            detail: format!(
                "singular values {s_max:.3e} .. {s_min:.3e} (ratio below {MIN_SINGULAR_RATIO:e}): \
                 the columns of the design are (nearly) linearly dependent"
            ),
        });
    }
    let beta = x.qr().solve_lstsq(&b);
    let params: Vec<f64> = (0..p).map(|j| beta[(j, 0)]).collect();
    let ss_res: f64 = (0..n)
        .map(|i| {
            let fit: f64 = (0..p).map(|j| design[i * p + j] * params[j]).sum();
            w(i) * (y[i] - fit).powi(2)
        })
        .sum();
    let dof = n - p;
    let s2 = ss_res / dof as f64;
    let v = svd.V();
    let mut covariance = vec![0.0; p * p];
    for a in 0..p {
        for c in 0..p {
            covariance[a * p + c] = s2
                * (0..p)
                    .map(|k| v[(a, k)] * v[(c, k)] / (s[k] * s[k]))
                    .sum::<f64>();
        }
    }
    let std_errors = (0..p).map(|j| covariance[j * p + j].sqrt()).collect();
    Ok(LinearFit {
        params,
        std_errors,
        covariance,
        r_squared: 1.0 - ss_res / ss_tot,
        residual_std: s2.sqrt(),
        n,
        dof,
    })
}

/// Straight line y = c0 + c1 x; params = [intercept, slope].
pub fn fit_line(what: &'static str, x: &[f64], y: &[f64]) -> Result<LinearFit, FitError> {
    check_len(what, x, y)?;
    let design: Vec<f64> = x.iter().flat_map(|&x| [1.0, x]).collect();
    least_squares(what, &design, 2, y, None)
}

/// Proportionality y = c x through the origin; params = (c).
pub fn fit_proportional(
    what: &'static str,
    x: &[f64],
    y: &[f64],
    weights: Option<&[f64]>,
) -> Result<LinearFit, FitError> {
    check_len(what, x, y)?;
    least_squares(what, x, 1, y, weights)
}

fn check_len(what: &'static str, x: &[f64], y: &[f64]) -> Result<(), FitError> {
    if x.len() != y.len() {
        return Err(FitError::Invalid {
            what,
            detail: format!("{} x values for {} y values", x.len(), y.len()),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_line_is_recovered_with_zero_error() {
        let x: Vec<f64> = (0..10).map(f64::from).collect();
        let y: Vec<f64> = x.iter().map(|x| 3.0 - 0.5 * x).collect();
        let f = fit_line("t", &x, &y).unwrap();
        assert!((f.params[0] - 3.0).abs() < 1e-12 && (f.params[1] + 0.5).abs() < 1e-12);
        assert!(f.std_errors[1] < 1e-10 && (f.r_squared - 1.0).abs() < 1e-12);
    }

    #[test]
    fn standard_error_matches_textbook_formula() {
        // se(slope) = s / sqrt(sum (x - xbar)^2)
        let x = [0.0, 1.0, 2.0, 3.0, 4.0];
        let y = [0.1, 0.9, 2.2, 2.8, 4.1];
        let f = fit_line("t", &x, &y).unwrap();
        let xbar = 2.0;
        let sxx: f64 = x.iter().map(|x| (x - xbar) * (x - xbar)).sum();
        let res: f64 = x
            .iter()
            .zip(&y)
            .map(|(x, y)| (y - f.params[0] - f.params[1] * x).powi(2))
            .sum();
        let s = (res / 3.0).sqrt();
        assert!((f.std_errors[1] - s / sxx.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn degenerate_inputs_are_refused() {
        assert!(matches!(
            fit_line("t", &[1.0, 2.0], &[1.0, 2.0]),
            Err(FitError::TooFewPoints { need: 3, .. })
        ));
        assert!(matches!(
            fit_line("t", &[1.0, 2.0, 3.0], &[2.0, 2.0, 2.0]),
            Err(FitError::ConstantResponse { .. })
        ));
        assert!(matches!(
            fit_line("t", &[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]),
            Err(FitError::SingularDesign { .. })
        ));
        assert!(matches!(
            fit_line("t", &[1.0, f64::NAN, 1.0], &[1.0, 2.0, 3.0]),
            Err(FitError::NonFinite { index: 1, .. })
        ));
    }
}
