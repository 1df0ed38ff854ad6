//! Why a frame could not be coarse-grained.

/// A frame or contact list that the coarse-graining cannot use, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CgError {
    /// A per-atom column the analysis needs is absent.
    #[error("frame at timestep {timestep}: missing per-atom column `{column}` ({why})")]
    MissingColumn {
        /// Timestep of the frame.
        timestep: u64,
        /// Column name.
        column: String,
        /// What it is needed for.
        why: &'static str,
    },
    /// A column with the wrong number of entries.
    #[error(
        "frame at timestep {timestep}: column `{column}` has {got} entries for {expected} atoms"
    )]
    ColumnLength {
        /// Timestep of the frame.
        timestep: u64,
        /// Column name.
        column: String,
        /// Entries found.
        got: usize,
        /// Atoms in the frame.
        expected: usize,
    },
    /// Contacts were needed for the contact stress (Eq. 24) but none were given, or they
    /// belong to another timestep.
    #[error("frame at timestep {timestep}: {detail}")]
    Contacts {
        /// Timestep of the particle frame.
        timestep: u64,
        /// What is wrong.
        detail: String,
    },
    /// Two accumulators with different bin layouts or options cannot be merged.
    #[error("cannot merge accumulators: {0}")]
    LayoutMismatch(String),
    /// Nothing was accumulated.
    #[error("no frames were accumulated (none inside the window?)")]
    NoFrames,
}
