//! Errors of the native DEM.

use thiserror::Error;

/// Why a native DEM run stopped: refused parameters, a detected instability, or output I/O.
#[derive(Debug, Error)]
pub enum DemError {
    /// The time step cannot resolve the stiffest contact.
    #[error(
        "time step dt = {dt:e} s is too large for the stiffness: the shortest collision time is \
         t_col = {t_col:e} s and dt must be below t_col / {min_steps} (the paper uses t_col / 50)"
    )]
    TimeStepTooLarge {
        /// Requested time step (s).
        dt: f64,
        /// Shortest binary (or particle-wall) collision time (s).
        t_col: f64,
        /// Minimum number of steps per collision.
        min_steps: f64,
    },
    /// Two grains (or a grain and a wall) overlap by more than the allowed fraction of a radius:
    /// the packing was created overlapping, or grains pass through one another.
    #[error(
        "step {step}: overlap of {fraction:.3} of the smaller radius between particle {id_i} and \
         {partner} exceeds the limit {limit} (stiffness too low, time step too large, or an \
         overlapping initial packing)"
    )]
    Overlap {
        /// Step at which it was detected.
        step: u64,
        /// Id of the particle.
        id_i: u64,
        /// The partner: `particle <id>` or `wall <index>`.
        partner: String,
        /// Overlap divided by the smaller radius.
        fraction: f64,
        /// The limit: [`crate::dem::DEEP_OVERLAP_FRACTION`] for the packing a run starts from,
        /// [`crate::dem::MAX_OVERLAP_FRACTION`] while it runs.
        limit: f64,
    },
    /// A particle left the simulation domain or its state became non-finite.
    #[error("step {step}: particle {id} escaped the domain or became non-finite at {pos:?} (cm)")]
    Escaped {
        /// Step.
        step: u64,
        /// Particle id.
        id: u64,
        /// Its position (cm).
        pos: [f64; 3],
    },
    /// Parameters the engine cannot run.
    #[error("invalid DEM setup: {0}")]
    Invalid(String),
    /// Output could not be written.
    #[error("writing {path}: {source}")]
    Io {
        /// File being written.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
}
