//! The flow across the wedge: the local velocity constant -r v_r against theta at fixed
//! radius, from the cells of the 2-D map, and the velocity constant on the centre line.
//!
//! With the paper's smooth walls the flow is radial and v_r = -A/r at every theta (Eq. 4);
//! frictional walls hold the grains back near them, so v_r depends on theta there and A has
//! two readings: the theta-averaged one ([`super::fit_velocity_constant`] on the annular
//! profile, whose bins average over theta), which carries the discharge, and the centre-line
//! one ([`fit_centre_line`], cells with |theta| <= theta_max), the fastest stream.

use serde::Serialize;

use super::velocity::{VelocityFit, fit_velocity_constant};
use super::{CentralRegion, FitError};

/// The local velocity constant -r v_r (cm^2/s) against theta in an annulus
/// |r - r_c| <= half_width: the mean over the map cells whose centres fall in each theta bin.
/// For the radial flow of Eq. 4 it is A at every theta; r v_r rather than v_r, so that the
/// spread of the cells' radii inside the annulus does not bias it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AngularProfile {
    /// Centre radius of the annulus (cm).
    pub r: f64,
    /// Half width of the annulus (cm).
    pub half_width: f64,
    /// Centre of each theta bin (rad, 0 on the wedge axis, positive toward +x).
    pub theta: Vec<f64>,
    /// Mean -r v_r of the cells in the bin (cm^2/s); NaN for a bin without cells.
    pub a_local: Vec<f64>,
    /// Standard error of that mean from the cells' own errors, sqrt(sum (r se)^2) / n.
    pub a_local_se: Vec<f64>,
    /// Cells averaged in the bin.
    pub cells: Vec<usize>,
}

impl AngularProfile {
    /// -r v_r / A at each theta: 1 where the flow is Eq. 4's radial flow with constant `a`.
    pub fn relative_to(&self, a: f64) -> Vec<f64> {
        self.a_local.iter().map(|x| x / a).collect()
    }
}

/// -r v_r against theta at each of `radii` from map cells at (`r`, `theta`) with `v_r` and its standard
/// error `v_r_se`: annuli of half width `half_width`, `n_theta` equal bins across the wedge
/// of full angle `theta_w` (rad). Cells with a non-finite v_r are left out.
#[allow(clippy::too_many_arguments)]
pub fn angular_profiles(
    r: &[f64],
    theta: &[f64],
    v_r: &[f64],
    v_r_se: &[f64],
    radii: &[f64],
    half_width: f64,
    theta_w: f64,
    n_theta: usize,
) -> Vec<AngularProfile> {
    let dtheta = theta_w / n_theta as f64;
    radii
        .iter()
        .map(|&rc| {
            let mut sum = vec![0.0; n_theta];
            let mut var = vec![0.0; n_theta];
            let mut cells = vec![0usize; n_theta];
            for k in 0..r.len() {
                if (r[k] - rc).abs() > half_width || !v_r[k].is_finite() {
                    continue;
                }
                let b = ((theta[k] + 0.5 * theta_w) / dtheta).floor();
                if !(0.0..n_theta as f64).contains(&b) {
                    continue;
                }
                let b = b as usize;
                sum[b] -= r[k] * v_r[k];
                if v_r_se[k].is_finite() {
                    var[b] += (r[k] * v_r_se[k]).powi(2);
                }
                cells[b] += 1;
            }
            let mean = |b: usize, x: f64| {
                if cells[b] == 0 {
                    f64::NAN
                } else {
                    x / cells[b] as f64
                }
            };
            AngularProfile {
                r: rc,
                half_width,
                theta: (0..n_theta)
                    .map(|b| -0.5 * theta_w + (b as f64 + 0.5) * dtheta)
                    .collect(),
                a_local: (0..n_theta).map(|b| mean(b, sum[b])).collect(),
                a_local_se: (0..n_theta).map(|b| mean(b, var[b].sqrt())).collect(),
                cells,
            }
        })
        .collect()
}

/// A of v_r = -A/r (Eq. 4) on the centre line: the map cells with |theta| <= `theta_max`
/// whose radius is in `region`, fitted as [`fit_velocity_constant`] fits the annular bins.
pub fn fit_centre_line(
    r: &[f64],
    theta: &[f64],
    v_r: &[f64],
    region: CentralRegion,
    theta_max: f64,
) -> Result<VelocityFit, FitError> {
    let (r, v): (Vec<f64>, Vec<f64>) = r
        .iter()
        .zip(theta)
        .zip(v_r)
        .filter(|((_, t), _)| t.abs() <= theta_max)
        .map(|((r, _), v)| (*r, *v))
        .unzip();
    fit_velocity_constant(&r, &v, region)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cells of a wedge of full angle 30 degrees on a 0.1 cm grid, with v_r from `field`.
    fn cells(field: impl Fn(f64, f64) -> f64) -> [Vec<f64>; 3] {
        let half = 15f64.to_radians();
        let (mut r, mut th, mut v) = (vec![], vec![], vec![]);
        for i in -60..=60 {
            for k in 10..120 {
                let (x, z) = (0.05 + 0.1 * i as f64, 0.05 + 0.1 * k as f64);
                let (rr, t) = (x.hypot(z), x.atan2(z));
                if t.abs() < half {
                    r.push(rr);
                    th.push(t);
                    v.push(field(rr, t));
                }
            }
        }
        [r, th, v]
    }

    #[test]
    fn radial_flow_is_flat_in_theta_and_gives_the_same_a_on_the_centre_line() {
        let [r, th, v] = cells(|r, _| -80.0 / r);
        let se = vec![0.1; r.len()];
        let p = angular_profiles(&r, &th, &v, &se, &[4.0, 8.0], 0.2, 30f64.to_radians(), 6);
        for prof in &p {
            assert!(prof.cells.iter().all(|&n| n > 0), "{:?}", prof.cells);
            for rel in prof.relative_to(80.0) {
                assert!((rel - 1.0).abs() < 1e-12, "{rel}");
            }
        }
        let region = CentralRegion {
            r_lo: 2.0,
            r_hi: 10.0,
        };
        let fit = fit_centre_line(&r, &th, &v, region, 5f64.to_radians()).unwrap();
        assert!((fit.a - 80.0).abs() < 1e-9, "{}", fit.a);
    }

    #[test]
    fn wall_drag_shows_as_a_slower_flow_near_the_walls() {
        // v_r = -A/r (1 - (theta / half)^2) * 1.5: centre 1.5 A/r, zero at the walls.
        let half = 15f64.to_radians();
        let [r, th, v] = cells(|r, t| -120.0 / r * (1.0 - (t / half).powi(2)));
        let se = vec![0.0; r.len()];
        let p = &angular_profiles(&r, &th, &v, &se, &[6.0], 0.3, 2.0 * half, 10)[0];
        let rel = p.relative_to(80.0);
        assert!(rel[4] > 1.4 && rel[5] > 1.4, "{rel:?}");
        assert!(rel[0] < 0.4 && rel[9] < 0.4, "{rel:?}");
        let region = CentralRegion {
            r_lo: 2.0,
            r_hi: 10.0,
        };
        let centre = fit_centre_line(&r, &th, &v, region, 2f64.to_radians()).unwrap();
        assert!((centre.a / 120.0 - 1.0).abs() < 0.02, "{}", centre.a);
    }
}
