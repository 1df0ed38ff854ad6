//! The mu-I model of the wedge hopper (paper Eqs. 12-18): Eq. 18 integrated numerically with
//! ode_solvers from the free surface sigma_rr(r2) = 0 toward the exit r1, with the velocity
//! constant A given (fitted to v_r = -A/r, Eq. 4), and the variants of Fig. 13.
//!
//! Regular formulation. With sigma_rr = P (1 - mu) (Eq. 15) the term (k_d - 1) sigma_rr of
//! Eq. 18 equals 2 mu P, which stays finite at the free surface where the naive
//! k_d = (1 + mu)/(1 - mu) blows up (mu -> 1 for the linear law; P -> 0, I -> infinity for
//! Jop's). In s = r2 - r, with gamma_dot = 2A/r^2 and rho = rho_p phi(I):
//!
//!   d sigma_rr / ds = rho (g - A^2 / r^3) - 2 mu P / r,   sigma_rr(s = 0) = 0,
//!
//! where (P, mu, I) come from the closure [`FrictionLaw::pressure`] at each step. The
//! integration runs forward in s (ode_solvers 0.6.2 breaks on backward dense
//! output) with sparse output, one segment per requested radius, so every reported value is a
//! step end point, not an interpolant.
//!
//! The system is made autonomous, state (sigma_rr, s) with ds/ds = 1: ode_solvers 0.6.2's
//! Dop853 tableau has the node c_12 = 0 instead of 1, so it evaluates a non-autonomous
//! right-hand side at the wrong abscissa (measured: 2e-5 relative error and a spurious
//! `StiffnessDetected` on y' = y/(a - x) + 1). Stage values of s come from the row sums of the
//! Runge-Kutta matrix, which are right. Tolerances apply to the RMS over both components, so
//! the effective tolerance on sigma_rr is about sqrt(2) times looser than rtol.

use std::cell::{Cell, RefCell};

use ode_solvers::dop_shared::{IntegrationError, OutputType, Stats, System};
use ode_solvers::{Dop853, Dopri5, Vector2};
use serde::Serialize;

use super::error::{TheoryError, check_closed_open, check_open};
use super::rheology::{FrictionLaw, MuILaw, SolidFraction, inertial_number, stress_ratio};

/// The mu-I model of one hopper flow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MuIModel {
    /// Friction law mu(I) (Eq. 26 or 28).
    pub law: MuILaw,
    /// Solid fraction phi(I) (Eq. 27, with its floor).
    pub solid_fraction: SolidFraction,
    /// Particle density rho_p (g/cm^3); the bulk density is rho_p phi(I).
    pub rho_p: f64,
    /// Particle diameter d_p (cm), in I (Eq. 14).
    pub d_p: f64,
    /// Radial gravity g (cm/s^2).
    pub g: f64,
    /// Velocity constant A (cm^2/s) of v_r = -A/r; sets gamma_dot = 2A/r^2.
    pub velocity_constant: f64,
    /// Exit radius r1 (cm), the inner end of the integration.
    pub r1: f64,
    /// Free-surface radius r2 (cm), where sigma_rr = 0.
    pub r2: f64,
    /// Whether the inertial term rho A^2 / r^3 of Eq. 18 is kept (false: Fig. 13's "no
    /// inertia" variant; A still sets the shear rate).
    pub inertia: bool,
}

/// Local state of the mu-I model at one radius.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ProfilePoint {
    /// Radius r (cm).
    pub r: f64,
    /// sigma_rr (dyn/cm^2).
    pub sigma_rr: f64,
    /// sigma_thetatheta = P (1 + mu) = sigma_rr + 2 mu P (dyn/cm^2), Eq. 16.
    pub sigma_thetatheta: f64,
    /// Pressure P = (sigma_rr + sigma_thetatheta)/2 (dyn/cm^2).
    pub pressure: f64,
    /// Friction coefficient mu(I).
    pub mu: f64,
    /// Inertial number I (Eq. 14); infinite at the free surface for Jop's law (JSON: null).
    pub inertial_number: f64,
    /// Solid fraction phi(I) (Eq. 27).
    pub phi: f64,
    /// Stress ratio k_d = (1 + mu)/(1 - mu) (Eq. 17); infinite where mu = 1 (JSON: null).
    pub k_d: f64,
}

/// Runge-Kutta method of ode_solvers used for Eq. 18.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OdeMethod {
    /// Dormand-Prince 5(4).
    Dopri5,
    /// Dormand-Prince 8(5,3).
    Dop853,
}

/// Longest stretch of Eq. 18 integrated in one go, as a fraction of the radius it starts at
/// (the integration restarts at its end, a step no longer than it). Near the exit the body
/// force rho phi (g - A^2 / r^3) changes over a fraction of r, and where the stress reaches
/// zero the inertial number diverges and phi(I) meets its floor; a step much longer than that
/// can cross both with an error estimate that misses them (a closure residual that jumped by
/// 1e-3 of the stress scale at its root,
/// `exit_closure::tests::a_step_across_the_zero_stress_point_no_longer_hides_the_root`).
const MAX_SEGMENT_OF_RADIUS: f64 = 0.0625;

/// Tolerances and limits of the Eq. 18 integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdeOptions {
    /// Method.
    pub method: OdeMethod,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance (dyn/cm^2); `None`: rtol times the stress scale rho_p phi0 g r2.
    pub atol: Option<f64>,
    /// Maximum steps per segment before `MaxNumStepReached`.
    pub max_steps: u32,
}

impl Default for OdeOptions {
    fn default() -> Self {
        Self {
            method: OdeMethod::Dop853,
            rtol: 1e-10,
            atol: None,
            max_steps: 100_000,
        }
    }
}

/// Work counters of one solve (summed over segments), from ode_solvers' `Stats`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct SolveStats {
    /// Right-hand-side evaluations.
    pub num_eval: u64,
    /// Accepted steps.
    pub accepted_steps: u64,
    /// Rejected steps.
    pub rejected_steps: u64,
}

impl SolveStats {
    fn add(&mut self, s: Stats) {
        self.num_eval += u64::from(s.num_eval);
        self.accepted_steps += u64::from(s.accepted_steps);
        self.rejected_steps += u64::from(s.rejected_steps);
    }
}

/// A profile of Eq. 18 and the work it took.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MuISolution {
    /// One point per requested radius, in the order requested.
    pub points: Vec<ProfilePoint>,
    /// Integrator work.
    pub stats: SolveStats,
}

impl MuIModel {
    /// Validates and builds the model (inertia kept): rho_p, d_p, g > 0; A >= 0;
    /// 0 < r1 < r2; all finite.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        law: MuILaw,
        solid_fraction: SolidFraction,
        rho_p: f64,
        d_p: f64,
        g: f64,
        velocity_constant: f64,
        r1: f64,
        r2: f64,
    ) -> Result<Self, TheoryError> {
        check_open(
            "rho_p",
            rho_p,
            0.0,
            f64::INFINITY,
            "a positive particle density in g/cm^3",
        )?;
        check_open(
            "d_p",
            d_p,
            0.0,
            f64::INFINITY,
            "a positive particle diameter in cm",
        )?;
        check_open("g", g, 0.0, f64::INFINITY, "a positive gravity in cm/s^2")?;
        check_closed_open(
            "A",
            velocity_constant,
            0.0,
            f64::INFINITY,
            "a finite velocity constant A >= 0 in cm^2/s",
        )?;
        check_open("r1", r1, 0.0, f64::INFINITY, "a positive exit radius in cm")?;
        check_open(
            "r2",
            r2,
            r1,
            f64::INFINITY,
            "a free-surface radius r2 > r1 in cm",
        )?;
        Ok(Self {
            law,
            solid_fraction,
            rho_p,
            d_p,
            g,
            velocity_constant,
            r1,
            r2,
            inertia: true,
        })
    }

    /// Fig. 13 "pure friction": a = 0, mu = mu_s everywhere.
    pub fn pure_friction(&self) -> Self {
        Self {
            law: self.law.pure_friction(),
            ..*self
        }
    }

    /// Fig. 13 "no inertia": the rho A^2 / r^3 term of Eq. 18 dropped (A still sets I).
    pub fn without_inertia(&self) -> Self {
        Self {
            inertia: false,
            ..*self
        }
    }

    /// Fig. 13 / Eq. 20 "no flow": A = 0.
    pub fn at_rest(&self) -> Self {
        Self {
            velocity_constant: 0.0,
            ..*self
        }
    }

    /// Shear-rate scale beta = gamma_dot d_p sqrt(rho_p), gamma_dot = 2A/r^2, so that
    /// I = beta / sqrt(P).
    pub fn shear_scale(&self, r: f64) -> f64 {
        2.0 * self.velocity_constant / (r * r) * self.d_p * self.rho_p.sqrt()
    }

    /// Stress scale rho_p phi0 g r2 (dyn/cm^2), the default absolute-tolerance unit.
    pub fn stress_scale(&self) -> f64 {
        self.rho_p * self.solid_fraction.phi0 * self.g * self.r2
    }

    /// g - A^2/r^3 (or g without inertia): the net body force per unit bulk density.
    fn net_gravity(&self, r: f64) -> f64 {
        if self.inertia {
            self.g - self.velocity_constant.powi(2) / r.powi(3)
        } else {
            self.g
        }
    }

    /// The local state (P, mu, I, phi, k_d, sigma_thetatheta) for a radial stress sigma_rr
    /// at radius r; negative sigma_rr (integration noise at the level of atol) is read as 0.
    pub fn local_state(&self, r: f64, sigma_rr: f64) -> Result<ProfilePoint, TheoryError> {
        let beta = self.shear_scale(r);
        let pressure = self
            .law
            .pressure(sigma_rr.max(0.0), beta)
            .map_err(|e| at_radius(e, r))?;
        let i = inertial_number(pressure, beta);
        let mu = self.law.friction(i);
        Ok(ProfilePoint {
            r,
            sigma_rr,
            sigma_thetatheta: sigma_rr + 2.0 * mu * pressure,
            pressure,
            mu,
            inertial_number: i,
            phi: self.solid_fraction.phi(i),
            k_d: stress_ratio(mu),
        })
    }

    /// d sigma_rr / ds at s = r2 - r (the regular form of Eq. 18, module docs).
    fn rhs(&self, s: f64, sigma_rr: f64) -> Result<f64, TheoryError> {
        let r = self.r2 - s;
        let st = self.local_state(r, sigma_rr)?;
        Ok(self.rho_p * st.phi * self.net_gravity(r) - 2.0 * st.mu * st.pressure / r)
    }

    pub(crate) fn check_radius(&self, r: f64) -> Result<(), TheoryError> {
        if r.is_finite() && r >= self.r1 && r <= self.r2 {
            Ok(())
        } else {
            Err(TheoryError::RadiusOutOfRange {
                r,
                r1: self.r1,
                r2: self.r2,
            })
        }
    }

    /// Integrates Eq. 18 from sigma_rr(r2) = 0 and returns the profile at `radii` (cm, any
    /// order, each in [r1, r2]). Integrator failures and a tensile stress (A too large for
    /// the geometry) are errors.
    pub fn solve(&self, radii: &[f64], opts: &OdeOptions) -> Result<MuISolution, TheoryError> {
        let (sigma, stats) = self.integrate(radii, opts, false)?;
        let points = radii
            .iter()
            .zip(&sigma)
            .map(|(&r, &sig)| {
                if r == self.r2 {
                    self.local_state(r, 0.0)
                } else {
                    self.local_state(r, sig)
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(MuISolution { points, stats })
    }

    /// sigma_rr (dyn/cm^2) at `radii` (each in [r1, r2]) of Eq. 18 integrated from the free
    /// surface, signed: where the 1-D model's stress reaches zero, the integration goes on
    /// instead of stopping, the closure reading the negative stress as zero (the grains carry
    /// no stress and fall under the net body force). Each value is then a continuous function
    /// of A that changes sign where the model's zero-stress point crosses its radius, which is
    /// what an exit condition needs for a bracketed root.
    pub fn signed_sigma_rr(
        &self,
        radii: &[f64],
        opts: &OdeOptions,
    ) -> Result<(Vec<f64>, SolveStats), TheoryError> {
        self.integrate(radii, opts, true)
    }

    fn integrate(
        &self,
        radii: &[f64],
        opts: &OdeOptions,
        allow_tensile: bool,
    ) -> Result<(Vec<f64>, SolveStats), TheoryError> {
        for &r in radii {
            self.check_radius(r)?;
        }
        check_open(
            "rtol",
            opts.rtol,
            0.0,
            1.0,
            "a relative tolerance in (0, 1)",
        )?;
        let atol = opts.atol.unwrap_or(opts.rtol * self.stress_scale());
        check_open(
            "atol",
            atol,
            0.0,
            f64::INFINITY,
            "a positive absolute tolerance",
        )?;
        // Visit the radii from the free surface inward (increasing s).
        let mut order: Vec<usize> = (0..radii.len()).collect();
        order.sort_by(|&a, &b| radii[b].total_cmp(&radii[a]));
        let mut sigma = vec![0.0; radii.len()];
        let mut stats = SolveStats::default();
        let (mut s, mut y, mut h) = (0.0, 0.0, 0.0);
        for &idx in &order {
            let s_end = self.r2 - radii[idx];
            while s_end > s {
                let s_stop = s_end.min(s + MAX_SEGMENT_OF_RADIUS * (self.r2 - s));
                let seg = self.segment(s, s_stop, y, h, opts, atol, allow_tensile)?;
                stats.add(seg.stats);
                y = seg.sigma_rr;
                h = seg.next_step;
                s = s_stop;
            }
            sigma[idx] = y;
        }
        Ok((sigma, stats))
    }

    #[allow(clippy::too_many_arguments)]
    fn segment(
        &self,
        s0: f64,
        s1: f64,
        y0: f64,
        h0: f64,
        opts: &OdeOptions,
        atol: f64,
        allow_tensile: bool,
    ) -> Result<Segment, TheoryError> {
        let failure = RefCell::new(None);
        let tensile = Cell::new(None);
        let rhs = Rhs {
            model: self,
            failure: &failure,
            tensile_below: if allow_tensile {
                f64::NEG_INFINITY
            } else {
                -10.0 * atol
            },
            tensile: &tensile,
        };
        let y = Vector2::new(y0, s0);
        let len = s1 - s0;
        let h = h0.min(len);
        let (result, xs, ys) = match opts.method {
            OdeMethod::Dopri5 => {
                let mut solver = Dopri5::from_param(
                    rhs,
                    s0,
                    s1,
                    len,
                    y,
                    opts.rtol,
                    atol,
                    0.9,
                    0.04,
                    0.2,
                    10.0,
                    len,
                    h,
                    opts.max_steps,
                    1000,
                    OutputType::Sparse,
                );
                let result = solver.integrate();
                let (xs, ys) = solver.results().get();
                (
                    result,
                    xs.clone(),
                    ys.iter().map(|v| v[0]).collect::<Vec<_>>(),
                )
            }
            OdeMethod::Dop853 => {
                let mut solver = Dop853::from_param(
                    rhs,
                    s0,
                    s1,
                    len,
                    y,
                    opts.rtol,
                    atol,
                    0.9,
                    0.0,
                    0.333,
                    6.0,
                    len,
                    h,
                    opts.max_steps,
                    1000,
                    OutputType::Sparse,
                );
                let result = solver.integrate();
                let (xs, ys) = solver.results().get();
                (
                    result,
                    xs.clone(),
                    ys.iter().map(|v| v[0]).collect::<Vec<_>>(),
                )
            }
        };
        if let Some(e) = failure.into_inner() {
            return Err(e);
        }
        if let Some((s, sigma_rr)) = tensile.get() {
            return Err(TheoryError::Tensile {
                r: self.r2 - s,
                sigma_rr,
            });
        }
        let stats = result.map_err(|e| self.integration_error(e))?;
        let sigma_rr = *ys.last().unwrap_or(&y0);
        let n = xs.len();
        let next_step = if n >= 3 {
            xs[n - 2] - xs[n - 3]
        } else {
            h0.max(len)
        };
        Ok(Segment {
            sigma_rr,
            next_step,
            stats,
        })
    }

    fn integration_error(&self, e: IntegrationError) -> TheoryError {
        let s = match e {
            IntegrationError::MaxNumStepReached { x, .. }
            | IntegrationError::StepSizeUnderflow { x }
            | IntegrationError::StiffnessDetected { x } => x,
        };
        TheoryError::Integration {
            r: self.r2 - s,
            message: e.to_string(),
        }
    }
}

fn at_radius(e: TheoryError, r: f64) -> TheoryError {
    match e {
        TheoryError::Root { message, .. } => TheoryError::Root { r, message },
        other => other,
    }
}

struct Segment {
    sigma_rr: f64,
    next_step: f64,
    stats: Stats,
}

/// The ODE system handed to ode_solvers. `System::system` cannot fail, so a closure error is
/// parked in `failure` (and NaN returned, which makes the step fail); `solout` stops the
/// integration when sigma_rr becomes tensile beyond the noise level.
struct Rhs<'a> {
    model: &'a MuIModel,
    failure: &'a RefCell<Option<TheoryError>>,
    tensile_below: f64,
    tensile: &'a Cell<Option<(f64, f64)>>,
}

impl System<f64, Vector2<f64>> for Rhs<'_> {
    fn system(&self, _s: f64, y: &Vector2<f64>, dy: &mut Vector2<f64>) {
        dy[1] = 1.0;
        dy[0] = match self.model.rhs(y[1], y[0]) {
            Ok(v) => v,
            Err(e) => {
                self.failure.borrow_mut().get_or_insert(e);
                f64::NAN
            }
        };
    }

    fn solout(&mut self, s: f64, y: &Vector2<f64>, _dy: &Vector2<f64>) -> bool {
        if self.failure.borrow().is_some() {
            return true;
        }
        if y[0] < self.tensile_below {
            self.tensile.set(Some((s, y[0])));
            return true;
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::theory::rheology::{JopFriction, LinearFriction, PHI_MIN_DEFAULT};
    use crate::theory::savage::sigma_rr_free_surface;

    const R1: f64 = 1.595_481; // S2: r1 + d_p/2
    const R2: f64 = 11.545_481; // S2: r1 + 10 cm
    const A_FIT: f64 = 103.315; // Table II, S2

    fn linear(mu_s: f64, a: f64, phi0: f64, c: f64, big_a: f64) -> MuIModel {
        MuIModel::new(
            MuILaw::Linear(LinearFriction::new(mu_s, a).unwrap()),
            SolidFraction::new(phi0, c, PHI_MIN_DEFAULT.min(phi0)).unwrap(),
            2.5,
            0.1,
            981.0,
            big_a,
            R1,
            R2,
        )
        .unwrap()
    }

    fn jop(big_a: f64) -> MuIModel {
        MuIModel::new(
            MuILaw::Jop(JopFriction::paper()),
            SolidFraction::new(0.60, 0.3, PHI_MIN_DEFAULT).unwrap(),
            2.5,
            0.1,
            981.0,
            big_a,
            R1,
            R2,
        )
        .unwrap()
    }

    fn grid(n: usize) -> Vec<f64> {
        crate::theory::radial_grid(R1, R2, n)
    }

    fn opts(method: OdeMethod, rtol: f64) -> OdeOptions {
        OdeOptions {
            method,
            rtol,
            ..OdeOptions::default()
        }
    }

    fn max_rel(a: &MuISolution, b: &MuISolution) -> f64 {
        let scale = b.points.iter().map(|p| p.sigma_rr).fold(0.0, f64::max);
        a.points
            .iter()
            .zip(&b.points)
            .map(|(x, y)| (x.sigma_rr - y.sigma_rr).abs() / scale)
            .fold(0.0, f64::max)
    }

    fn rel_to_local(a: &MuISolution, exact: impl Fn(f64) -> f64) -> f64 {
        a.points
            .iter()
            .filter(|p| p.r < R2)
            .map(|p| (p.sigma_rr - exact(p.r)).abs() / exact(p.r).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn pure_friction_constant_density_reproduces_the_closed_form() {
        // a = 0, c = 0: k = (1 + mu_s)/(1 - mu_s) and rho = rho_p phi0 are constant, so Eq. 18
        // is linear and its solution with sigma_rr(r2) = 0 is Eq. 19 with that k.
        let m = linear(0.36, 0.0, 0.60, 0.0, A_FIT);
        let k = 1.36 / 0.64;
        let exact = |r: f64| sigma_rr_free_surface(k, 2.5 * 0.6, 981.0, A_FIT, r, R2);
        for method in [OdeMethod::Dopri5, OdeMethod::Dop853] {
            let sol = m.solve(&grid(40), &opts(method, 1e-11)).unwrap();
            let err = rel_to_local(&sol, exact);
            assert!(err < 1e-8, "{method:?}: {err:e}");
            assert_eq!(sol.points.last().unwrap().sigma_rr, 0.0);
            // The Eq. 19 solver agrees too (k is constant, so it is exact here).
            let approx = m.approximate(&grid(40), 1e-14).unwrap();
            for p in approx.iter().filter(|p| p.r < R2) {
                assert!((p.sigma_rr / exact(p.r) - 1.0).abs() < 1e-12, "r = {}", p.r);
            }
        }
    }

    #[test]
    fn at_rest_with_constant_mu_gives_eq20() {
        let m = linear(0.36, 0.7, 0.60, 0.3, A_FIT).at_rest();
        let k = 1.36 / 0.64;
        let exact = |r: f64| sigma_rr_free_surface(k, 2.5 * 0.6, 981.0, 0.0, r, R2);
        let sol = m.solve(&grid(40), &opts(OdeMethod::Dop853, 1e-11)).unwrap();
        assert!(rel_to_local(&sol, exact) < 1e-8);
        for p in &sol.points {
            assert_eq!(p.inertial_number, 0.0);
            assert_eq!(p.mu, 0.36);
        }
    }

    #[test]
    fn error_falls_with_rtol() {
        for m in [linear(0.36, 0.7, 0.60, 0.3, A_FIT), jop(A_FIT)] {
            let radii = grid(20);
            let reference = m.solve(&radii, &opts(OdeMethod::Dop853, 1e-13)).unwrap();
            for method in [OdeMethod::Dopri5, OdeMethod::Dop853] {
                let errs: Vec<f64> = [1e-3, 1e-6, 1e-9, 1e-12]
                    .iter()
                    .map(|&rtol| {
                        max_rel(&m.solve(&radii, &opts(method, rtol)).unwrap(), &reference)
                    })
                    .collect();
                assert!(errs[0] < 1e-2, "{method:?} {errs:?}");
                for w in errs.windows(2) {
                    assert!(w[1] < w[0] || w[1] < 1e-12, "{method:?}: {errs:?}");
                }
                assert!(errs[3] < 1e-10, "{method:?}: {errs:?}");
            }
        }
    }

    #[test]
    fn base_cases_are_finite_at_both_ends_and_methods_agree() {
        for m in [linear(0.36, 0.7, 0.60, 0.3, A_FIT), jop(A_FIT)] {
            let radii = [R1, R1 + 1e-9, 0.5 * (R1 + R2), R2 - 1e-9, R2];
            let a = m.solve(&radii, &opts(OdeMethod::Dopri5, 1e-12)).unwrap();
            let b = m.solve(&radii, &opts(OdeMethod::Dop853, 1e-12)).unwrap();
            for (p, q) in a.points.iter().zip(&b.points) {
                for v in [p.sigma_rr, p.sigma_thetatheta, p.pressure, p.mu, p.phi] {
                    assert!(v.is_finite(), "{p:?}");
                }
                assert!(
                    (p.sigma_rr - q.sigma_rr).abs() <= 1e-9 * m.stress_scale(),
                    "{p:?} {q:?}"
                );
            }
            // Finite positive stress at the exit (the paper's sigma_rr(r1) > 0), zero at r2.
            assert!(b.points[0].sigma_rr > 0.0);
            assert_eq!(b.points[4].sigma_rr, 0.0);
            // Just below the free surface the stress is rho g (r2 - r) to first order.
            let top = b.points[3];
            let slope = top.sigma_rr / 1e-9;
            let expected = m.rho_p
                * m.solid_fraction.phi(b.points[4].inertial_number)
                * (m.g - A_FIT * A_FIT / R2.powi(3))
                - 2.0 * b.points[4].mu * b.points[4].pressure / R2;
            assert!(
                (slope / expected - 1.0).abs() < 1e-3,
                "{slope} vs {expected}"
            );
        }
    }

    #[test]
    fn approximate_solution_is_close_in_the_bulk() {
        // Fig. 13: Eq. 19 follows the full solution in the upper two thirds of the bed (within
        // 1.5 % of the peak there, measured); it falls below it toward the exit, where it is
        // clipped at 0.
        let m = linear(0.36, 0.7, 0.60, 0.3, A_FIT);
        let radii = grid(20);
        let full = m.solve(&radii, &opts(OdeMethod::Dop853, 1e-10)).unwrap();
        let approx = m.approximate(&radii, 1e-12).unwrap();
        let peak = full.points.iter().map(|p| p.sigma_rr).fold(0.0, f64::max);
        for (p, q) in full.points.iter().zip(&approx).filter(|(p, _)| p.r > 4.5) {
            assert!((p.sigma_rr - q.sigma_rr).abs() < 0.02 * peak, "{p:?} {q:?}");
        }
        assert!(approx.iter().all(|p| p.sigma_rr >= 0.0));
    }

    #[test]
    fn fig13_variants_order() {
        // Without the inertial term the stress is higher (rho A^2/r^3 relieves it); with pure
        // friction (a = 0) k is lower near the exit, so the stress is higher there.
        let m = linear(0.36, 0.7, 0.60, 0.3, A_FIT);
        let radii = [R1, 3.0, 6.0];
        let o = opts(OdeMethod::Dop853, 1e-10);
        let full = m.solve(&radii, &o).unwrap();
        let no_inertia = m.without_inertia().solve(&radii, &o).unwrap();
        let friction = m.pure_friction().solve(&radii, &o).unwrap();
        for i in 0..3 {
            assert!(no_inertia.points[i].sigma_rr > full.points[i].sigma_rr);
        }
        assert!(friction.points[0].sigma_rr > full.points[0].sigma_rr);
    }

    #[test]
    fn hard_cases() {
        let o = opts(OdeMethod::Dop853, 1e-10);
        let radii = grid(10);
        // A -> 0 approaches the static solution continuously.
        let rest = linear(0.36, 0.7, 0.60, 0.3, 0.0).solve(&radii, &o).unwrap();
        let slow = linear(0.36, 0.7, 0.60, 0.3, 1e-6)
            .solve(&radii, &o)
            .unwrap();
        assert!(max_rel(&slow, &rest) < 1e-6, "{}", max_rel(&slow, &rest));
        let slow_jop = jop(1e-6).solve(&radii, &o).unwrap();
        assert!(slow_jop.points.iter().all(|p| p.sigma_rr.is_finite()));
        // k_d -> 1 (mu_s -> 0, a -> 0): hydrostatic with inertia, rho_p phi0 (g (r2 - r) - ...).
        let hydro = linear(0.0, 0.0, 0.60, 0.0, A_FIT)
            .solve(&radii, &o)
            .unwrap();
        for p in hydro.points.iter().filter(|p| p.r < R2) {
            let exact = 1.5
                * (981.0 * (R2 - p.r)
                    - 0.5 * A_FIT * A_FIT * (1.0 / (p.r * p.r) - 1.0 / (R2 * R2)));
            assert!((p.sigma_rr / exact - 1.0).abs() < 1e-8, "{p:?} vs {exact}");
        }
        let near_one = linear(1e-6, 0.7, 0.60, 0.3, A_FIT)
            .solve(&radii, &o)
            .unwrap();
        assert!(
            near_one
                .points
                .iter()
                .all(|p| p.sigma_rr.is_finite() && p.k_d >= 1.0)
        );
        // Very large A: the bed would be in tension before the exit; refused clearly.
        let err = linear(0.36, 0.7, 0.60, 0.3, 400.0)
            .solve(&radii, &o)
            .unwrap_err();
        assert!(matches!(err, TheoryError::Tensile { .. }), "{err}");
        assert!(err.to_string().contains("A is too large"));
        // Large but admissible A still integrates.
        let fast = linear(0.36, 0.7, 0.60, 0.3, 130.0)
            .solve(&radii, &o)
            .unwrap();
        assert!(fast.points[0].sigma_rr >= 0.0);
    }

    #[test]
    fn solid_fraction_floor_does_not_move_the_stress() {
        // Jop's I -> infinity at the free surface: the floor acts only in a thin layer of
        // vanishing stress; lowering it from 0.3 to 0.05 moves the profile by ~1e-5 of the
        // peak (measured 9.6e-6).
        let radii = grid(10);
        let o = opts(OdeMethod::Dop853, 1e-12);
        let base = jop(A_FIT);
        let mut low = base;
        low.solid_fraction = SolidFraction::new(0.60, 0.3, 0.05).unwrap();
        let a = base.solve(&radii, &o).unwrap();
        let b = low.solve(&radii, &o).unwrap();
        assert!(max_rel(&a, &b) < 3e-5, "{}", max_rel(&a, &b));
    }

    #[test]
    fn bad_requests_are_errors() {
        let m = linear(0.36, 0.7, 0.60, 0.3, A_FIT);
        assert!(matches!(
            m.solve(&[R1 - 0.1], &OdeOptions::default()),
            Err(TheoryError::RadiusOutOfRange { .. })
        ));
        assert!(m.solve(&[R1], &opts(OdeMethod::Dopri5, 0.0)).is_err());
        let tight = OdeOptions {
            max_steps: 2,
            ..opts(OdeMethod::Dopri5, 1e-12)
        };
        let err = m.solve(&[R1], &tight).unwrap_err();
        assert!(matches!(err, TheoryError::Integration { .. }), "{err}");
        assert!(MuIModel::new(m.law, m.solid_fraction, 2.5, 0.1, 981.0, -1.0, R1, R2).is_err());
        assert!(MuIModel::new(m.law, m.solid_fraction, 2.5, 0.1, 981.0, 1.0, R2, R1).is_err());
    }
}
