//! Continuum theory of the wedge hopper: the Savage model (Eqs. 2-11, 20), the mu-I model
//! (Eqs. 12-19, 26-28), the correlation for A (Eq. 29) and the paper's Table II.

pub mod correlation;
pub mod error;
pub mod exit_closure;
mod grid;
pub mod mu_i;
pub mod mu_i_approx;
pub mod rheology;
pub mod savage;
pub mod table_two;

pub use error::TheoryError;
pub use exit_closure::{ClosedFlow, ClosureOptions, ExitCondition, close_at_exit};
pub use grid::radial_grid;
pub use mu_i::{MuIModel, MuISolution, OdeMethod, OdeOptions, ProfilePoint, SolveStats};
pub use rheology::{FrictionLaw, JopFriction, LinearFriction, MuILaw, SolidFraction};
pub use savage::SavageModel;
