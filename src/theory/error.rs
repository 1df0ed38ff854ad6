//! Errors of the continuum theory: invalid model parameters and failed solves.

use thiserror::Error;

use crate::validate::OutOfRange;
pub(crate) use crate::validate::{check_closed_open, check_open};

/// Why a theory evaluation was refused or failed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum TheoryError {
    /// A parameter is outside its physical range (or not finite).
    #[error("invalid theory parameter `{name}` = {value}: expected {expected}")]
    Invalid {
        /// Parameter name, as in the paper (k, r1, r2, rho, mu_s, ...).
        name: &'static str,
        /// Offending value.
        value: f64,
        /// What was expected instead.
        expected: &'static str,
    },
    /// A requested radius is outside the bed [r1, r2].
    #[error("radius r = {r} cm is outside the bed [r1, r2] = [{r1}, {r2}] cm")]
    RadiusOutOfRange {
        /// Requested radius (cm).
        r: f64,
        /// Exit radius (cm).
        r1: f64,
        /// Free-surface radius (cm).
        r2: f64,
    },
    /// The ODE integrator gave up (ode_solvers' `IntegrationError`).
    #[error("integrating Eq. 18 from r2 toward r1 failed near r = {r} cm: {message}")]
    Integration {
        /// Radius (cm) where the integrator stopped.
        r: f64,
        /// The integrator's message.
        message: String,
    },
    /// The radial stress became tensile: the given A drains the bed faster than the stress
    /// field can carry it (for A at or above the Savage value the stress reaches zero before
    /// the exit). The model has no solution with sigma_rr >= 0 there.
    #[error(
        "sigma_rr became tensile ({sigma_rr} dyn/cm^2) at r = {r} cm: A is too large for this \
         geometry (sigma_rr >= 0 is required by the mu-I closure)"
    )]
    Tensile {
        /// Radius (cm) where the stress went negative.
        r: f64,
        /// The stress there (dyn/cm^2).
        sigma_rr: f64,
    },
    /// An exit closure found no single A meeting its condition.
    #[error("closing the mu-I model with {closure}: {message}")]
    Closure {
        /// The condition, with its parameters.
        closure: String,
        /// Why, with the values of A tried.
        message: String,
    },
    /// A scalar root (pressure from sigma_rr, or the self-consistent Eq. 19) was not found.
    #[error("root finding failed at r = {r} cm: {message}")]
    Root {
        /// Radius (cm).
        r: f64,
        /// What went wrong.
        message: String,
    },
}

impl From<OutOfRange> for TheoryError {
    fn from(e: OutOfRange) -> Self {
        TheoryError::Invalid {
            name: e.name,
            value: e.value,
            expected: e.expected,
        }
    }
}
