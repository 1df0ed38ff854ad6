//! Fits of the continuum constants to coarse-grained data: A (Eq. 4, and across the wedge:
//! [`angular`]), the stress ratio k, the
//! mu-I laws (Eqs. 26-28), the exit density (Eq. 10, Fig. 16), the exit-stress fraction
//! (Fig. 7), the correlation for A (Eq. 29), and the discharge of a run ([`discharge`]: its
//! steady window and mass flow rate, from the particle count against time).
//!
//! Every fit reports standard errors and R^2 and refuses degenerate data (too few points,
//! constant values, a singular design, no flow) with a [`FitError`] naming what is missing.
//! Linear fits use faer ([`linear`]); nonlinear ones argmin's Gauss-Newton with a
//! More-Thuente line search, bounds by reparameterisation.

pub mod angular;
mod correlation;
pub mod discharge;
mod error;
mod exit;
pub mod exit_closure;
pub mod inclined_plane;
pub mod linear;
mod nonlinear;
mod region;
mod rheology;
mod stress_ratio;
mod velocity;

pub use correlation::{CorrelationFit, CorrelationPoint, fit_correlation};
pub use error::FitError;
pub use exit::{ExitDensityFit, ExitStress, FlowPoint, exit_stress_fraction, fit_exit_density};
pub use linear::LinearFit;
pub use region::CentralRegion;
pub use rheology::{
    I_MIN, JopFit, LinearFrictionFit, SolidFractionFit, fit_jop, fit_linear_friction,
    fit_solid_fraction,
};
pub use stress_ratio::{FLATNESS_TOLERANCE, StressRatioFit, fit_stress_ratio};
pub use velocity::{VelocityFit, fit_velocity_constant};
