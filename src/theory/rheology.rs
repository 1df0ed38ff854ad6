//! The mu(I) rheology of the wedge flow (paper Eqs. 13-17, 26-28): friction laws behind one
//! small trait, the closure that turns sigma_rr into the pressure P, and the solid fraction
//! phi(I) (Eq. 27).
//!
//! In the wedge the flow is purely extensional with shear rate gamma_dot = 2A/r^2, and
//! sigma_rr = P (1 - mu(I)), I = gamma_dot d_p sqrt(rho_p / P) (Eqs. 14-15). Writing
//! I = beta / sqrt(P) with the shear-rate scale beta = gamma_dot d_p sqrt(rho_p)
//! (dyn^(1/2)/cm), the closure is a scalar equation for P given sigma_rr and beta.

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::brent::BrentRoot;

use super::error::{TheoryError, check_closed_open, check_open};

/// Inertial number I = beta / sqrt(P) (Eq. 14 with beta = gamma_dot d_p sqrt(rho_p)); 0 when
/// there is no shear (beta = 0), infinite at zero pressure under shear.
pub fn inertial_number(pressure: f64, shear_scale: f64) -> f64 {
    if shear_scale == 0.0 {
        0.0
    } else if pressure == 0.0 {
        f64::INFINITY
    } else {
        shear_scale / pressure.sqrt()
    }
}

/// Eq. 17: k_d = (1 + mu) / (1 - mu); infinite at mu = 1 (the free surface under the linear
/// law).
pub fn stress_ratio(mu: f64) -> f64 {
    if mu >= 1.0 {
        f64::INFINITY
    } else {
        (1.0 + mu) / (1.0 - mu)
    }
}

/// A friction law mu(I) and the pressure closure the mu-I ODE (Eq. 18) needs.
pub trait FrictionLaw {
    /// mu(I), dimensionless; must accept I = +infinity (its limit).
    fn friction(&self, inertial_number: f64) -> f64;

    /// mu in the quasi-static limit I -> 0 (mu_s), the constant friction of Fig. 13's
    /// "pure friction" variant.
    fn static_friction(&self) -> f64;

    /// The pressure P (dyn/cm^2) that solves sigma_rr = P (1 - mu(I(P))) with
    /// I = shear_scale / sqrt(P), for sigma_rr >= 0 (dyn/cm^2) and shear_scale >= 0.
    fn pressure(&self, sigma_rr: f64, shear_scale: f64) -> Result<f64, TheoryError>;
}

fn check_closure_input(sigma_rr: f64, shear_scale: f64) -> Result<(), TheoryError> {
    check_closed_open(
        "sigma_rr",
        sigma_rr,
        0.0,
        f64::INFINITY,
        "a compressive (>= 0) finite radial stress in dyn/cm^2",
    )?;
    check_closed_open(
        "shear_scale",
        shear_scale,
        0.0,
        f64::INFINITY,
        "a shear-rate scale gamma_dot d_p sqrt(rho_p) >= 0",
    )
    .map_err(Into::into)
}

/// Eq. 26: mu = mu_s + a I.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearFriction {
    /// Static friction mu_s, in [0, 1).
    pub mu_s: f64,
    /// Slope a >= 0.
    pub a: f64,
}

impl LinearFriction {
    /// Validates 0 <= mu_s < 1 (k_d must be finite in the bulk) and 0 <= a, both finite.
    pub fn new(mu_s: f64, a: f64) -> Result<Self, TheoryError> {
        check_closed_open("mu_s", mu_s, 0.0, 1.0, "a static friction in [0, 1)")?;
        check_closed_open("a", a, 0.0, f64::INFINITY, "a finite slope a >= 0")?;
        Ok(Self { mu_s, a })
    }
}

impl FrictionLaw for LinearFriction {
    fn friction(&self, inertial_number: f64) -> f64 {
        if self.a == 0.0 {
            self.mu_s
        } else {
            self.mu_s + self.a * inertial_number
        }
    }

    fn static_friction(&self) -> f64 {
        self.mu_s
    }

    /// sigma_rr = (1 - mu_s) P - a beta sqrt(P) is a quadratic in sqrt(P); its positive root
    /// sqrt(P) = [a beta + sqrt(a^2 beta^2 + 4 (1 - mu_s) sigma_rr)] / (2 (1 - mu_s)) adds two
    /// non-negative terms (no cancellation) and is finite at sigma_rr = 0, where
    /// I = (1 - mu_s)/a and mu = 1.
    fn pressure(&self, sigma_rr: f64, shear_scale: f64) -> Result<f64, TheoryError> {
        check_closure_input(sigma_rr, shear_scale)?;
        let one_minus = 1.0 - self.mu_s;
        let ab = self.a * shear_scale;
        let root = (ab + (ab * ab + 4.0 * one_minus * sigma_rr).sqrt()) / (2.0 * one_minus);
        Ok(root * root)
    }
}

/// Eq. 28 (Jop et al.): mu = mu_s + (mu_m - mu_s) / (1 + I0 / I).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct JopFriction {
    /// Static friction mu_s.
    pub mu_s: f64,
    /// Limiting friction mu_m at I -> infinity, mu_s <= mu_m < 1.
    pub mu_m: f64,
    /// Inertial-number scale I0 > 0.
    pub i0: f64,
}

impl JopFriction {
    /// Validates 0 <= mu_s <= mu_m < 1 (so that sigma_rr = P (1 - mu) has one root for every
    /// sigma_rr >= 0) and I0 > 0, all finite.
    pub fn new(mu_s: f64, mu_m: f64, i0: f64) -> Result<Self, TheoryError> {
        check_closed_open("mu_s", mu_s, 0.0, 1.0, "a static friction in [0, 1)")?;
        check_closed_open(
            "mu_m",
            mu_m,
            mu_s,
            1.0,
            "a limiting friction mu_s <= mu_m < 1",
        )?;
        check_open(
            "I0",
            i0,
            0.0,
            f64::INFINITY,
            "a positive inertial-number scale",
        )?;
        Ok(Self { mu_s, mu_m, i0 })
    }

    /// The paper's inclined-plane fit: mu_s = 0.364, mu_m = 0.968, I0 = 0.875.
    pub fn paper() -> Self {
        Self {
            mu_s: 0.364,
            mu_m: 0.968,
            i0: 0.875,
        }
    }
}

/// Residual u (1 - mu(I)) / (1 - mu_s) - 1 of the Jop closure in the scaled pressure
/// u = P (1 - mu_s) / sigma_rr, bracketed by [1, (1 - mu_s)/(1 - mu_m)].
struct JopClosure<'a> {
    law: &'a JopFriction,
    sigma_rr: f64,
    shear_scale: f64,
}

impl CostFunction for JopClosure<'_> {
    type Param = f64;
    type Output = f64;

    fn cost(&self, u: &f64) -> Result<f64, argmin::core::Error> {
        let one_minus_s = 1.0 - self.law.mu_s;
        let p = u * self.sigma_rr / one_minus_s;
        let mu = self.law.friction(inertial_number(p, self.shear_scale));
        Ok(u * (1.0 - mu) / one_minus_s - 1.0)
    }
}

impl FrictionLaw for JopFriction {
    fn friction(&self, inertial_number: f64) -> f64 {
        if inertial_number.is_infinite() {
            self.mu_m
        } else {
            self.mu_s + (self.mu_m - self.mu_s) * inertial_number / (self.i0 + inertial_number)
        }
    }

    fn static_friction(&self) -> f64 {
        self.mu_s
    }

    /// P (1 - mu(I(P))) increases monotonically in P from 0 (mu -> mu_m) to infinity
    /// (mu -> mu_s), so P lies in [sigma_rr/(1 - mu_s), sigma_rr/(1 - mu_m)]; argmin's
    /// BrentRoot finds it in that bracket, scaled to O(1) so the tolerance is relative.
    /// P = 0 at sigma_rr = 0.
    fn pressure(&self, sigma_rr: f64, shear_scale: f64) -> Result<f64, TheoryError> {
        check_closure_input(sigma_rr, shear_scale)?;
        let one_minus_s = 1.0 - self.mu_s;
        if sigma_rr == 0.0 {
            return Ok(0.0);
        }
        if shear_scale == 0.0 || self.mu_m == self.mu_s {
            return Ok(sigma_rr / one_minus_s);
        }
        let u_max = one_minus_s / (1.0 - self.mu_m);
        let problem = JopClosure {
            law: self,
            sigma_rr,
            shear_scale,
        };
        let fail = |message: String| TheoryError::Root {
            r: f64::NAN,
            message,
        };
        let result = Executor::new(problem, BrentRoot::new(1.0, u_max, 1e-15))
            .configure(|s| s.max_iters(200))
            .run()
            .map_err(|e| {
                fail(format!(
                    "Jop pressure closure at sigma_rr = {sigma_rr}: {e}"
                ))
            })?;
        let u = result
            .state()
            .get_best_param()
            .copied()
            .ok_or_else(|| fail("Jop pressure closure returned no root".into()))?;
        Ok(u * sigma_rr / one_minus_s)
    }
}

/// The friction law of a mu-I model: linear (Eq. 26) or Jop et al. (Eq. 28).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MuILaw {
    /// Eq. 26.
    Linear(LinearFriction),
    /// Eq. 28.
    Jop(JopFriction),
}

impl MuILaw {
    /// The same law with the rate dependence removed, mu = mu_s (Fig. 13, "pure friction").
    pub fn pure_friction(&self) -> Self {
        MuILaw::Linear(LinearFriction {
            mu_s: self.static_friction(),
            a: 0.0,
        })
    }
}

impl FrictionLaw for MuILaw {
    fn friction(&self, inertial_number: f64) -> f64 {
        match self {
            MuILaw::Linear(l) => l.friction(inertial_number),
            MuILaw::Jop(l) => l.friction(inertial_number),
        }
    }

    fn static_friction(&self) -> f64 {
        match self {
            MuILaw::Linear(l) => l.static_friction(),
            MuILaw::Jop(l) => l.static_friction(),
        }
    }

    fn pressure(&self, sigma_rr: f64, shear_scale: f64) -> Result<f64, TheoryError> {
        match self {
            MuILaw::Linear(l) => l.pressure(sigma_rr, shear_scale),
            MuILaw::Jop(l) => l.pressure(sigma_rr, shear_scale),
        }
    }
}

/// Default floor of the solid fraction, see [`SolidFraction`].
pub const PHI_MIN_DEFAULT: f64 = 0.3;

/// Eq. 27 with a floor: phi(I) = max(phi0 - c I, phi_min).
///
/// Rule: the linear law is extrapolated down to `phi_min` and held there for larger I. Eq. 27
/// is a fit for I below about 0.3 (phi near 0.5-0.6), but the closure reaches larger I near
/// the free surface: I = (1 - mu_s)/a there for the linear mu(I), and I -> infinity for Jop's
/// law, where phi0 - c I -> -infinity. Without a floor the bulk density rho_p phi would be
/// negative; with a floor of zero, sigma_rr = 0 would be a fixed point of Eq. 18 at the free
/// surface for Jop's law (P = 0 and rho = 0 give d sigma_rr/dr = 0) and the bed would carry
/// no stress at all. The default `phi_min` = [`PHI_MIN_DEFAULT`] = 0.3, about half the dense
/// value, is below every solid fraction in the paper's data; it acts only in a thin layer of
/// vanishing stress at the free surface: for Jop's law, lowering it to 0.05 moves the S2
/// stress profile by 1e-5 of its peak (test in `mu_i`); for the base linear case
/// (mu_s = 0.36, a = 0.7, phi0 = 0.6, c = 0.3) phi >= 0.326 and the floor never acts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidFraction {
    /// Solid fraction phi0 at I = 0, in (0, 1).
    pub phi0: f64,
    /// Slope c >= 0.
    pub c: f64,
    /// Floor phi_min in (0, phi0].
    pub phi_min: f64,
}

impl SolidFraction {
    /// Validates 0 < phi0 < 1, c >= 0 and 0 < phi_min <= phi0 (finite).
    pub fn new(phi0: f64, c: f64, phi_min: f64) -> Result<Self, TheoryError> {
        check_open("phi0", phi0, 0.0, 1.0, "a solid fraction in (0, 1)")?;
        check_closed_open("c", c, 0.0, f64::INFINITY, "a finite slope c >= 0")?;
        if !(phi_min.is_finite() && phi_min > 0.0 && phi_min <= phi0) {
            return Err(TheoryError::Invalid {
                name: "phi_min",
                value: phi_min,
                expected: "a solid-fraction floor in (0, phi0]",
            });
        }
        Ok(Self { phi0, c, phi_min })
    }

    /// Eq. 27 with the floor: phi(I), dimensionless, for I >= 0 (I = infinity allowed).
    pub fn phi(&self, inertial_number: f64) -> f64 {
        if self.c == 0.0 {
            return self.phi0;
        }
        (self.phi0 - self.c * inertial_number).max(self.phi_min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn closure_residual(law: &impl FrictionLaw, sigma: f64, beta: f64) -> f64 {
        let p = law.pressure(sigma, beta).unwrap();
        p * (1.0 - law.friction(inertial_number(p, beta))) - sigma
    }

    #[test]
    fn linear_closure_solves_the_quadratic() {
        let law = LinearFriction::new(0.36, 0.7).unwrap();
        for sigma in [1e-12, 1e-3, 1.0, 1e3, 1e5] {
            for beta in [0.0, 1e-3, 0.1, 10.0] {
                // The residual P (1 - mu_s) - a beta sqrt(P) - sigma cancels at the level of P.
                let r = closure_residual(&law, sigma, beta);
                let p = law.pressure(sigma, beta).unwrap();
                assert!(r.abs() < 1e-14 * sigma.max(p), "{sigma} {beta}: {r}");
            }
        }
    }

    #[test]
    fn linear_closure_is_finite_at_the_free_surface() {
        let law = LinearFriction::new(0.36, 0.7).unwrap();
        let beta = 0.25;
        let p = law.pressure(0.0, beta).unwrap();
        let i = inertial_number(p, beta);
        assert!(p > 0.0 && p.is_finite());
        assert!((i - 0.64 / 0.7).abs() < 1e-14);
        assert!((law.friction(i) - 1.0).abs() < 1e-14);
        assert_eq!(stress_ratio(law.friction(i).max(1.0)), f64::INFINITY);
        // No shear: P = sigma / (1 - mu_s), I = 0.
        assert_eq!(law.pressure(0.0, 0.0).unwrap(), 0.0);
        assert_eq!(inertial_number(0.0, 0.0), 0.0);
    }

    #[test]
    fn jop_closure_root_and_free_surface_limit() {
        let law = JopFriction::paper();
        for sigma in [1e-10, 1e-2, 1.0, 1e4] {
            for beta in [1e-3, 0.1, 10.0] {
                let r = closure_residual(&law, sigma, beta);
                assert!(r.abs() < 1e-13 * sigma, "{sigma} {beta}: {r}");
            }
        }
        assert_eq!(law.pressure(0.0, 0.3).unwrap(), 0.0);
        assert_eq!(law.friction(f64::INFINITY), 0.968);
        // Small stress: P -> sigma/(1 - mu_m).
        let p = law.pressure(1e-12, 1.0).unwrap();
        assert!((p * (1.0 - 0.968) / 1e-12 - 1.0).abs() < 1e-4);
    }

    #[test]
    fn invalid_laws_are_refused() {
        assert!(LinearFriction::new(1.0, 0.5).is_err());
        assert!(LinearFriction::new(0.3, -0.1).is_err());
        assert!(JopFriction::new(0.5, 0.4, 1.0).is_err());
        assert!(JopFriction::new(0.3, 1.0, 1.0).is_err());
        assert!(JopFriction::new(0.3, 0.9, 0.0).is_err());
        assert!(SolidFraction::new(0.6, 0.3, 0.0).is_err());
        assert!(SolidFraction::new(0.6, 0.3, 0.7).is_err());
        assert!(SolidFraction::new(1.2, 0.3, 0.3).is_err());
        let law = LinearFriction::new(0.36, 0.7).unwrap();
        assert!(law.pressure(-1.0, 0.1).is_err());
        assert!(law.pressure(f64::NAN, 0.1).is_err());
    }

    #[test]
    fn solid_fraction_floor_rule() {
        let sf = SolidFraction::new(0.6, 0.3, PHI_MIN_DEFAULT).unwrap();
        assert_eq!(sf.phi(0.0), 0.6);
        assert!((sf.phi(0.5) - 0.45).abs() < 1e-15);
        // phi0 - c I reaches the floor at I = 1 and stays there, up to I = infinity.
        assert_eq!(sf.phi(1.0 + 1e-9), PHI_MIN_DEFAULT);
        assert_eq!(sf.phi(f64::INFINITY), PHI_MIN_DEFAULT);
        let constant = SolidFraction::new(0.6, 0.0, 0.3).unwrap();
        assert_eq!(constant.phi(f64::INFINITY), 0.6);
    }

    #[test]
    fn pure_friction_drops_rate_dependence() {
        let law = MuILaw::Jop(JopFriction::paper()).pure_friction();
        assert_eq!(law.friction(0.5), 0.364);
        assert_eq!(law.friction(f64::INFINITY), 0.364);
    }
}
