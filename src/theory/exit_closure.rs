//! Closing the mu-I model at the exit: the velocity constant A of Eq. 18 fixed by a condition
//! on the stress near the orifice instead of a fit to v_r = -A/r (the open problem of the
//! paper's Sec. VI), then the mass flow rate from Eq. 10 with the model's own exit density.
//!
//! The exit stress falls steadily as A grows (the inertial term rho A^2 / r^3 of Eq. 18 takes
//! over near the exit), so a condition on it is met at one A, found by a bracketed root:
//! the bracket is grown from A = 0 (the bed at rest, sigma_rr > 0 everywhere) until the
//! condition changes sign, scanned for a second sign change (a condition met at two values of
//! A is an error, not a silent pick), and refined with argmin's BrentRoot. The stress is the
//! signed one of [`MuIModel::signed_sigma_rr`], so an A whose stress would turn tensile above
//! the exit is a negative residual, not a failed solve.

use std::cell::Cell;

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::brent::BrentRoot;
use serde::Serialize;

use super::error::{TheoryError, check_open};
use super::mu_i::{MuIModel, OdeOptions};
use super::radial_grid;

/// Largest |residual| accepted at the root: far above Brent's tolerance, far below any
/// physical difference (a jump across a discontinuity, not a root, leaves an O(1) residual).
const ROOT_RESIDUAL_MAX: f64 = 1e-6;

/// The condition that fixes A.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "condition", rename_all = "snake_case")]
pub enum ExitCondition {
    /// sigma_rr = 0 at an effective exit radius `r_e` (cm): Savage's exit condition (Eq. 8)
    /// moved off the orifice. Below r1 the 1-D model is continued inward, the grains
    /// accelerating past the orifice as a Beverloo-type empty annulus has them do.
    ZeroStressAt {
        /// Effective exit radius (cm), 0 < r_e < r2.
        r_e: f64,
    },
    /// sigma_rr(r1) over the profile's maximum equals `fraction` (the quantity of Fig. 7).
    ExitFraction {
        /// Target fraction, in [0, 1).
        fraction: f64,
    },
}

/// Numerics of the root search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosureOptions {
    /// The Eq. 18 integration.
    pub ode: OdeOptions,
    /// Points of the scan for sign changes over the grown bracket.
    pub scan_points: usize,
    /// Tolerance of the root in A, relative to the bracket's upper end.
    pub rtol_a: f64,
    /// Radii of the grid on which the maximum of sigma_rr is taken (fraction condition).
    pub profile_points: usize,
}

impl Default for ClosureOptions {
    fn default() -> Self {
        Self {
            ode: OdeOptions {
                rtol: 1e-9,
                ..OdeOptions::default()
            },
            scan_points: 24,
            rtol_a: 1e-10,
            profile_points: 96,
        }
    }
}

/// A closed flow: the A that meets the condition and what follows from it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClosedFlow {
    /// The condition met.
    pub condition: ExitCondition,
    /// Velocity constant A (cm^2/s) meeting it.
    #[serde(rename = "A")]
    pub velocity_constant: f64,
    /// The condition's residual at that A (dimensionless: stress over rho_p phi0 g r2, or
    /// fraction).
    pub residual: f64,
    /// The sign-change bracket the root was refined in [A_lo, A_hi] (cm^2/s).
    pub bracket: [f64; 2],
    /// Eq. 18 solves it took (growth, scan and Brent).
    pub solves: usize,
    /// sigma_rr at r1 (dyn/cm^2), signed (negative: the model's stress vanishes above r1).
    pub sigma_rr_exit: f64,
    /// Solid fraction at r1, phi(I) of Eq. 27 (its floor where sigma_rr(r1) <= 0).
    pub phi_exit: f64,
    /// Bulk density at r1, rho_p phi_exit (g/cm^3), the density of Eq. 10.
    pub rho_exit: f64,
}

/// Solves `model`'s A (its own `velocity_constant` is ignored) for `condition`.
pub fn close_at_exit(
    model: &MuIModel,
    condition: ExitCondition,
    opts: &ClosureOptions,
) -> Result<ClosedFlow, TheoryError> {
    let residual = Residual::new(model, condition, opts)?;
    let f = |a: f64| residual.at(a);
    // Grow the bracket from the rest state: f(0) > 0; A0 is where the net body force at the
    // exit vanishes (A^2 = g r1^3), the scale of the flowing solutions.
    let f0 = f(0.0)?;
    if f0 <= 0.0 {
        return Err(closure_error(
            condition,
            format!("the condition is not positive for the bed at rest (A = 0: {f0:.3e})"),
        ));
    }
    let mut a_hi = (model.g * residual.model.r1.powi(3)).sqrt();
    let mut f_hi = f(a_hi)?;
    let mut tried = vec![(0.0, f0), (a_hi, f_hi)];
    while f_hi > 0.0 {
        if tried.len() > 40 {
            return Err(closure_error(
                condition,
                format!(
                    "no sign change up to A = {a_hi:.4e} cm^2/s; tried {}",
                    format_tried(&tried)
                ),
            ));
        }
        a_hi *= 2.0;
        f_hi = f(a_hi)?;
        tried.push((a_hi, f_hi));
    }
    // Scan [0, a_hi] for every sign change.
    let n = opts.scan_points.max(2);
    let mut scan = Vec::with_capacity(n + 1);
    scan.push((0.0, f0));
    for i in 1..n {
        let a = a_hi * i as f64 / n as f64;
        scan.push((a, f(a)?));
    }
    scan.push((a_hi, f_hi));
    let bracket = single_sign_change(&scan).map_err(|changes| {
        closure_error(
            condition,
            format!(
                "met at {} values of A (sign changes in {:?} cm^2/s); scanned {}",
                changes.len(),
                changes,
                format_tried(&scan)
            ),
        )
    })?;
    let a = if scan.iter().any(|&(a, v)| v == 0.0 && a == bracket[1]) {
        bracket[1]
    } else {
        let scaled = |u: f64| residual.at(u * a_hi);
        let u = brent_root(
            &scaled,
            [bracket[0] / a_hi, bracket[1] / a_hi],
            opts.rtol_a,
            condition,
        )?;
        u * a_hi
    };
    let value = f(a)?;
    if value.abs() > ROOT_RESIDUAL_MAX {
        return Err(closure_error(
            condition,
            format!(
                "no root in the bracket [{:.6e}, {:.6e}] cm^2/s: the best A = {a:.6e} leaves \
                 a residual {value:.3e}",
                bracket[0], bracket[1]
            ),
        ));
    }
    let flowing = MuIModel {
        velocity_constant: a,
        ..*model
    };
    let (sigma, _) = flowing.signed_sigma_rr(&[model.r1], &opts.ode)?;
    let sigma_rr_exit = sigma[0];
    let phi_exit = flowing.local_state(model.r1, sigma_rr_exit)?.phi;
    Ok(ClosedFlow {
        condition,
        velocity_constant: a,
        residual: value,
        bracket,
        solves: residual.solves.get(),
        sigma_rr_exit,
        phi_exit,
        rho_exit: model.rho_p * phi_exit,
    })
}

/// The one interval [A_i, A_i+1] of `scan` ((A, condition) pairs in increasing A) over which
/// the condition changes sign; `Err` with every such interval when there are none or several
/// (a condition met at two values of A has no single answer).
fn single_sign_change(scan: &[(f64, f64)]) -> Result<[f64; 2], Vec<[f64; 2]>> {
    let changes: Vec<[f64; 2]> = scan
        .windows(2)
        .filter(|w| (w[0].1 > 0.0) != (w[1].1 > 0.0))
        .map(|w| [w[0].0, w[1].0])
        .collect();
    match changes.as_slice() {
        [one] => Ok(*one),
        _ => Err(changes),
    }
}

/// The radius (cm) where `model`'s sigma_rr, integrated from the free surface with its own
/// A, first comes back to zero: the effective exit radius at which [`ExitCondition::ZeroStressAt`]
/// gives back that A (the inverse of [`close_at_exit`], used to calibrate an exit radius on
/// runs with a fitted A). The domain is extended below r1 (halving toward the apex) until the
/// stress is negative; an error where it never is.
pub fn zero_stress_radius(model: &MuIModel, opts: &ClosureOptions) -> Result<f64, TheoryError> {
    let condition = ExitCondition::ZeroStressAt { r_e: f64::NAN };
    let mut r_lo = model.r1;
    for _ in 0..30 {
        let m = MuIModel { r1: r_lo, ..*model };
        let mut radii = radial_grid(r_lo, model.r2, opts.profile_points.max(8));
        radii.pop(); // r2 itself: sigma_rr = 0 by the boundary condition.
        let (sigma, _) = m.signed_sigma_rr(&radii, &opts.ode)?;
        // The first sign change coming down from the free surface.
        if let Some(i) = (1..radii.len())
            .rev()
            .find(|&i| sigma[i - 1] <= 0.0 && sigma[i] > 0.0)
        {
            let f = |r: f64| -> Result<f64, TheoryError> {
                let (v, _) = m.signed_sigma_rr(&[r], &opts.ode)?;
                Ok(v[0] / m.stress_scale())
            };
            return brent_root(
                &f,
                [radii[i - 1], radii[i]],
                opts.rtol_a * model.r2,
                condition,
            );
        }
        r_lo *= 0.5;
    }
    Err(closure_error(
        condition,
        format!(
            "sigma_rr stays positive down to r = {r_lo:.3e} cm with A = {} cm^2/s",
            model.velocity_constant
        ),
    ))
}

/// The root of `f` in `bracket` (a sign change) by argmin's BrentRoot to tolerance `tol`.
fn brent_root(
    f: &dyn Fn(f64) -> Result<f64, TheoryError>,
    bracket: [f64; 2],
    tol: f64,
    condition: ExitCondition,
) -> Result<f64, TheoryError> {
    let result = Executor::new(FnProblem(f), BrentRoot::new(bracket[0], bracket[1], tol))
        .configure(|s| s.max_iters(200))
        .run()
        .map_err(|e| closure_error(condition, format!("Brent's method failed: {e}")))?;
    result
        .state()
        .get_best_param()
        .copied()
        .ok_or_else(|| closure_error(condition, "Brent's method gave no root".into()))
}

/// A fallible scalar function as argmin's cost function.
struct FnProblem<'a>(&'a dyn Fn(f64) -> Result<f64, TheoryError>);

impl CostFunction for FnProblem<'_> {
    type Param = f64;
    type Output = f64;

    fn cost(&self, x: &f64) -> Result<f64, argmin::core::Error> {
        (self.0)(*x).map_err(|e| argmin::core::Error::msg(e.to_string()))
    }
}

fn closure_error(condition: ExitCondition, message: String) -> TheoryError {
    TheoryError::Closure {
        closure: format!("{condition:?}"),
        message,
    }
}

fn format_tried(points: &[(f64, f64)]) -> String {
    points
        .iter()
        .map(|(a, f)| format!("A = {a:.4e}: {f:+.3e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The condition as a function of A, positive for the bed at rest.
struct Residual {
    /// The model, its domain reaching down to the effective exit where that lies below r1.
    model: MuIModel,
    condition: ExitCondition,
    radii: Vec<f64>,
    ode: OdeOptions,
    /// Eq. 18 solves so far.
    solves: Cell<usize>,
}

impl Residual {
    fn new(
        model: &MuIModel,
        condition: ExitCondition,
        opts: &ClosureOptions,
    ) -> Result<Self, TheoryError> {
        let (model, radii) = match condition {
            ExitCondition::ZeroStressAt { r_e } => {
                check_open(
                    "r_e",
                    r_e,
                    0.0,
                    model.r2,
                    "an effective exit radius 0 < r_e < r2 in cm",
                )?;
                let extended = MuIModel {
                    r1: model.r1.min(r_e),
                    ..*model
                };
                (extended, vec![r_e])
            }
            ExitCondition::ExitFraction { fraction } => {
                if !(0.0..1.0).contains(&fraction) {
                    return Err(TheoryError::Invalid {
                        name: "fraction",
                        value: fraction,
                        expected: "an exit-stress fraction in [0, 1)",
                    });
                }
                // r1 first, then the grid on which the maximum is taken.
                let mut radii = vec![model.r1];
                radii.extend(radial_grid(model.r1, model.r2, opts.profile_points.max(8)));
                (*model, radii)
            }
        };
        Ok(Self {
            model,
            condition,
            radii,
            ode: opts.ode,
            solves: Cell::new(0),
        })
    }

    fn at(&self, a: f64) -> Result<f64, TheoryError> {
        self.solves.set(self.solves.get() + 1);
        let m = MuIModel {
            velocity_constant: a,
            ..self.model
        };
        let (sigma, _) = m.signed_sigma_rr(&self.radii, &self.ode)?;
        Ok(match self.condition {
            ExitCondition::ZeroStressAt { .. } => sigma[0] / m.stress_scale(),
            ExitCondition::ExitFraction { fraction } => {
                let max = sigma.iter().copied().fold(0.0, f64::max);
                sigma[0] / max - fraction
            }
        })
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::theory::rheology::{
        JopFriction, LinearFriction, MuILaw, PHI_MIN_DEFAULT, SolidFraction,
    };

    /// S2 at full height with the base-case rheology of the paper (mu_s 0.36, a 0.7, phi0
    /// 0.60, c 0.3).
    fn s2() -> MuIModel {
        base_case_with_orifice(0.8)
    }

    /// The base-case wedge (30 degrees, 10 cm of fill, 1 mm grains) and rheology with orifice
    /// width `d0` (cm), A = 0.
    pub(crate) fn base_case_with_orifice(d0: f64) -> MuIModel {
        let r1 = d0 / (2.0 * 15f64.to_radians().sin());
        MuIModel::new(
            MuILaw::Linear(LinearFriction::new(0.36, 0.7).unwrap()),
            SolidFraction::new(0.60, 0.3, PHI_MIN_DEFAULT).unwrap(),
            2.5,
            0.1,
            981.0,
            0.0,
            r1,
            r1 + 10.0,
        )
        .unwrap()
    }

    #[test]
    fn zero_stress_at_the_exit_meets_the_condition_and_grows_as_r_e_falls() {
        let m = s2();
        let o = ClosureOptions::default();
        let at_r1 = close_at_exit(&m, ExitCondition::ZeroStressAt { r_e: m.r1 }, &o).unwrap();
        assert!(at_r1.residual.abs() < 1e-8, "{at_r1:?}");
        // The signed stress at r_e is zero there, to the root's tolerance.
        let check = MuIModel {
            velocity_constant: at_r1.velocity_constant,
            ..m
        };
        let (s, _) = check.signed_sigma_rr(&[m.r1], &o.ode).unwrap();
        assert!(s[0].abs() < 1e-6 * m.stress_scale());
        // Inside the orifice the stress reaches zero later: a larger A.
        let inside =
            close_at_exit(&m, ExitCondition::ZeroStressAt { r_e: m.r1 - 0.15 }, &o).unwrap();
        assert!(
            inside.velocity_constant < at_r1.velocity_constant,
            "{inside:?}"
        );
        assert!(inside.sigma_rr_exit > 0.0 && inside.phi_exit > PHI_MIN_DEFAULT);
    }

    #[test]
    fn the_zero_stress_radius_inverts_the_closure() {
        let m = s2();
        let o = ClosureOptions::default();
        let flowing = MuIModel {
            velocity_constant: 100.0,
            ..m
        };
        let r_e = zero_stress_radius(&flowing, &o).unwrap();
        assert!(
            r_e < m.r1,
            "A = 100 is below the zero-exit-stress A of S2: {r_e}"
        );
        let back = close_at_exit(&m, ExitCondition::ZeroStressAt { r_e }, &o).unwrap();
        assert!((back.velocity_constant - 100.0).abs() < 1e-6, "{back:?}");
    }

    #[test]
    fn the_fraction_condition_falls_with_a_and_meets_its_target() {
        let m = s2();
        let o = ClosureOptions::default();
        let lo = close_at_exit(&m, ExitCondition::ExitFraction { fraction: 0.3 }, &o).unwrap();
        let hi = close_at_exit(&m, ExitCondition::ExitFraction { fraction: 0.1 }, &o).unwrap();
        assert!(lo.velocity_constant < hi.velocity_constant);
        assert!(lo.residual.abs() < 1e-8 && hi.residual.abs() < 1e-8);
    }

    /// S1 with the paper's rheology (Eqs. 27-28), its effective exit 0.907 cm below its r1 of
    /// 1.159 cm: with steps as long as the whole bed, the integration stepped across the
    /// region where the stress reaches zero and the body force turns, and the residual jumped
    /// from +1.8e-4 to -8.0e-4 at A = 66.10043 cm^2/s, which the closure refused as no root.
    /// Integrated in stretches of at most a sixteenth of the radius (`MAX_SEGMENT_OF_RADIUS`),
    /// the residual is smooth there and the root is found.
    #[test]
    fn a_step_across_the_zero_stress_point_no_longer_hides_the_root() {
        let model = MuIModel::new(
            MuILaw::Jop(JopFriction::paper()),
            SolidFraction::new(0.6, 0.3, 0.3).unwrap(),
            2.5,
            0.1,
            981.0,
            0.0,
            1.159110991546882,
            10.840178094671996,
        )
        .unwrap();
        let r_e = 0.9074708583209226;
        let closed = close_at_exit(
            &model,
            ExitCondition::ZeroStressAt { r_e },
            &ClosureOptions::default(),
        )
        .unwrap();
        assert!(closed.residual.abs() < 1e-9, "{closed:?}");
        assert!(
            (closed.velocity_constant - 66.18).abs() < 0.01,
            "{closed:?}"
        );
        // The residual is smooth across the A where it jumped (its slope there is 2.3e-3 per
        // cm^2/s: 5e-8 over the 2e-5 between the two).
        let residual = Residual::new(
            &model,
            ExitCondition::ZeroStressAt { r_e },
            &ClosureOptions::default(),
        )
        .unwrap();
        let at = |a: f64| residual.at(a).unwrap();
        let (below, above) = (at(66.10042), at(66.10044));
        assert!((below - above).abs() < 1e-6, "{below:e} -> {above:e}");
        assert!(below > 0.0 && at(66.4) < 0.0);
    }

    #[test]
    fn a_condition_met_at_two_values_of_a_is_refused_with_both_brackets() {
        // (A - 45)(A - 125): positive at rest, negative between the roots, positive above.
        let scan: Vec<(f64, f64)> = (0..=24)
            .map(|i| {
                let a = 10.0 * i as f64;
                (a, (a - 45.0) * (a - 125.0))
            })
            .collect();
        assert_eq!(
            single_sign_change(&scan),
            Err(vec![[40.0, 50.0], [120.0, 130.0]])
        );
        let one: Vec<(f64, f64)> = scan.iter().map(|&(a, _)| (a, 45.0 - a)).collect();
        assert_eq!(single_sign_change(&one), Ok([40.0, 50.0]));
        let none: Vec<(f64, f64)> = scan.iter().map(|&(a, _)| (a, 1.0 + a)).collect();
        assert_eq!(single_sign_change(&none), Err(vec![]));
    }

    #[test]
    fn bad_conditions_are_errors_naming_the_closure() {
        let m = s2();
        let o = ClosureOptions::default();
        let e = close_at_exit(&m, ExitCondition::ZeroStressAt { r_e: m.r2 + 1.0 }, &o).unwrap_err();
        assert!(e.to_string().contains("r_e"), "{e}");
        let e = close_at_exit(&m, ExitCondition::ExitFraction { fraction: 1.2 }, &o).unwrap_err();
        assert!(e.to_string().contains("fraction"), "{e}");
    }
}
