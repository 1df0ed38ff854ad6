//! The approximate solution of the mu-I model, Eq. 19: the constant-k profile of Eq. 11 with
//! k replaced by k_d(I) "evaluated locally". At each radius the state is made self-consistent:
//! sigma_rr = Eq. 19 with k_d = k_d(I) and rho = rho_p phi(I), where I follows from
//! sigma_rr through the closure sigma_rr = P (1 - mu(I)), I = beta / sqrt(P).
//!
//! The unknown is I. Dividing Eq. 19 by 1 - mu = 2/(k_d + 1) gives the residual
//!   G(I) = beta^2 / I^2 - rho (g r (k_d+1) F(k_d-2) - A^2 (1 - (r/r2)^(k_d+1)) / r^2) / 2,
//! which stays finite at mu -> 1 (k_d -> infinity), where Eq. 19 itself has the trivial root
//! sigma_rr = 0 for the linear law. G > 0 for small I (large P); the root is the first sign
//! change scanned upward in ln I from there (the branch continuous with the quasi-static
//! Savage state), refined with argmin's BrentRoot.
//!
//! Where G has no sign change, Eq. 19 has no compressive self-consistent state: near the exit
//! the inertial term wins at large k_d, so Eq. 19 gives sigma_rr <= 0 there. The approximate
//! stress is then 0, the only state with sigma_rr >= 0 that the closure allows (for the
//! linear law it is the exact trivial root mu = 1 of Eq. 19). The full ODE has no such
//! clipping.

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::brent::BrentRoot;

use super::error::{TheoryError, check_open};
use super::mu_i::{MuIModel, ProfilePoint};
use super::rheology::{FrictionLaw, MuILaw, stress_ratio};
use super::savage::{power_factor, scaled_power_factor, sigma_rr_free_surface};

/// Residual G of the module docs as a function of t = ln I.
struct Eq19Residual<'a> {
    model: &'a MuIModel,
    r: f64,
    beta: f64,
}

impl Eq19Residual<'_> {
    fn g(&self, t: f64) -> f64 {
        let m = self.model;
        let i = t.exp();
        let mu = m.law.friction(i);
        let k = stress_ratio(mu);
        let rho = m.rho_p * m.solid_fraction.phi(i);
        let a2 = if m.inertia {
            m.velocity_constant.powi(2)
        } else {
            0.0
        };
        let tail = if k.is_infinite() {
            1.0
        } else {
            (k + 1.0) * power_factor(k + 1.0, self.r, m.r2)
        };
        let pressure = (self.beta / i).powi(2);
        pressure
            - 0.5
                * rho
                * (m.g * self.r * scaled_power_factor(k, self.r, m.r2) - a2 * tail / self.r.powi(2))
    }
}

impl CostFunction for Eq19Residual<'_> {
    type Param = f64;
    type Output = f64;

    fn cost(&self, t: &f64) -> Result<f64, argmin::core::Error> {
        Ok(self.g(*t))
    }
}

impl MuIModel {
    /// Eq. 19 with k_d evaluated locally (module docs), at each of `radii` (cm, in [r1, r2]).
    /// `tol` is the absolute tolerance on ln I of the root finder (relative on I).
    /// Where Eq. 19 has no compressive self-consistent state, sigma_rr = 0 (module docs).
    pub fn approximate(&self, radii: &[f64], tol: f64) -> Result<Vec<ProfilePoint>, TheoryError> {
        check_open("tol", tol, 0.0, 1.0, "a root tolerance in (0, 1)")?;
        radii.iter().map(|&r| self.approximate_at(r, tol)).collect()
    }

    fn approximate_at(&self, r: f64, tol: f64) -> Result<ProfilePoint, TheoryError> {
        self.check_radius(r)?;
        if r == self.r2 {
            return self.local_state(r, 0.0);
        }
        let beta = self.shear_scale(r);
        let a_eff = if self.inertia {
            self.velocity_constant
        } else {
            0.0
        };
        if beta == 0.0 {
            // No shear: I = 0, mu = mu_s, phi = phi0: Eq. 20 with k(mu_s).
            let k = stress_ratio(self.law.static_friction());
            let rho = self.rho_p * self.solid_fraction.phi0;
            let sigma = sigma_rr_free_surface(k, rho, self.g, a_eff, r, self.r2);
            return self.local_state(r, sigma);
        }
        let residual = Eq19Residual {
            model: self,
            r,
            beta,
        };
        let root_err = |message: String| TheoryError::Root { r, message };
        // Lower end: small enough I that the rheological pressure dominates (G > 0).
        let mut t_lo = (1e-3f64).ln();
        let mut tries = 0;
        while residual.g(t_lo) <= 0.0 {
            t_lo -= std::f64::consts::LN_10;
            tries += 1;
            if tries > 60 {
                return Err(root_err("Eq. 19: no state with P large enough".into()));
            }
        }
        // Upper end: mu = 1 for the linear law (I = (1 - mu_s)/a), else a very large I.
        let t_hi = match self.law {
            MuILaw::Linear(l) if l.a > 0.0 => ((1.0 - l.mu_s) / l.a).ln(),
            _ => (1e12f64).ln(),
        };
        let steps = (((t_hi - t_lo) / (std::f64::consts::LN_10 / 8.0)).ceil() as usize).max(1);
        let mut bracket = None;
        let mut prev = t_lo;
        for j in 1..=steps {
            let t = t_lo + (t_hi - t_lo) * j as f64 / steps as f64;
            if residual.g(t) <= 0.0 {
                bracket = Some((prev, t));
                break;
            }
            prev = t;
        }
        let Some((a, b)) = bracket else {
            // No compressive self-consistent state (module docs): sigma_rr = 0.
            return self.local_state(r, 0.0);
        };
        let result = Executor::new(residual, BrentRoot::new(a, b, tol))
            .configure(|s| s.max_iters(200))
            .run()
            .map_err(|e| root_err(format!("Eq. 19: {e}")))?;
        let t = result
            .state()
            .get_best_param()
            .copied()
            .ok_or_else(|| root_err("Eq. 19: no root returned".into()))?;
        let i = t.exp();
        let mu = self.law.friction(i);
        let rho = self.rho_p * self.solid_fraction.phi(i);
        let sigma = sigma_rr_free_surface(stress_ratio(mu), rho, self.g, a_eff, r, self.r2);
        self.local_state(r, sigma)
    }
}
