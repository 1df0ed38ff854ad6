//! Coarse-graining of particle frames into continuum fields (paper Sec. III, Eqs. 21-25):
//! radial profiles over annular bins and 2-D maps over square bins, time averages over the
//! frames of a window (one pass, bounded memory, mergeable for parallel use), averages over
//! runs with standard errors. The discharge analysis (flow rate, steady and static windows)
//! is a fit, in [`crate::fit::discharge`].
//!
//! Conventions (docs/design.md): CGS, compressive stress positive, apex at the origin unless given,
//! wedge axis +z, theta from the axis, periodic in y.

mod accumulate;
mod average;
mod bins;
mod error;
mod fields;
mod options;
mod polar;
mod prepared;
mod window;

pub use accumulate::{Accumulator, accumulate_par};
pub use average::{ErrorSource, RunAverage, average_blocks, average_runs};
pub use bins::{
    Binning, GridBins, MAX_SLOTS, MAX_STENCIL, RadialBins, StencilNode, square_in_wedge_area,
};
pub use error::CgError;
pub use fields::{CgFields, DeriveOptions, Layout, ShearRate};
pub use options::{CgOptions, FrameRef, StressSource};
pub use polar::{Apex, PlaneComponents, PolarPoint};
pub use prepared::{PolarParticle, PolarParticles, PreparedFrame};
pub use window::BlockedAccumulator;
