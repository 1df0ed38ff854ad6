//! The native discrete-element engine (paper Sec. III): the same contact physics as the LAMMPS
//! decks (`pair_style gran/hooke/history`, `fix wall/gran` with `hooke`, `fix nve/sphere`),
//! radial gravity toward the apex, periodic y, and the whole wedge protocol.
//!
//! One file per stage: [`state`] (particle arrays), [`neighbor`] (cell lists + Verlet skin),
//! [`contact`] (the pair law, on [`lanes`] of SIMD registers), [`walls`] (frictionless plane walls), [`body_force`] (gravity),
//! [`integrator`] (velocity Verlet for spheres), [`pair_pass`] (the pair forces of a block), [`data_file`] (configurations shared with
//! LAMMPS `read_data`), [`engine`] (one time step, threads),
//! [`wedge`] (the Sec. III protocol driver), [`chute`] (the inclined plane), [`output`]
//! (frames, dumps, N(t)), [`restart`] (restart files: a run continued bit for bit),
//! [`run_folder`] (a whole run into a folder laid out as a LAMMPS run's).
//!
//! Threads: each pair is evaluated once, by the particle of lower index, into a per-pair force
//! buffer; every particle then sums its own pairs and subtracts the pairs in which it is the
//! second partner, both in a fixed order, so the trajectory is bitwise identical for any
//! thread count (`tests/dem_determinism.rs`).
//!
//! Units: CGS (cm, g, s, dyn).

pub mod body_force;
pub mod chute;
pub mod contact;
pub mod data_file;
pub mod engine;
pub mod error;
pub mod integrator;
pub mod lanes;
pub mod neighbor;
pub mod output;
pub mod pair_pass;
pub mod pass_latch;
pub mod phase;
pub mod restart;
pub mod run_folder;
pub mod state;
pub mod walls;
pub mod wedge;

pub use body_force::BodyForce;
pub use chute::{ChuteRun, ChuteSummary};
pub use contact::{ContactRecord, PairLaw};
pub use data_file::{DataFile, read_data_file, write_data_file};
pub use engine::{
    DeepOverlap, Engine, EngineConfig, EngineState, MAX_WALLS, MIN_STEPS_PER_COLLISION, PhaseTimes,
};
pub use error::DemError;
pub use neighbor::Domain;
pub use output::{DumpSink, FrameSink, MemorySink, NullSink};
pub use pair_pass::{DEEP_OVERLAP_FRACTION, MAX_OVERLAP_FRACTION};
pub use phase::Phase;
pub use restart::{RESTART_FILE_NAME, RestartFile, RestartPolicy};
pub use run_folder::{DEFAULT_RESTART_EVERY, can_resume, resume, simulate, simulate_with_restarts};
pub use state::Particles;
pub use walls::{PlaneWall, WallContact};
pub use wedge::{Progress, WedgeRun, WedgeSummary};
