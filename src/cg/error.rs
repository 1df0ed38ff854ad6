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
    /// The steady window holds no whole time block of the dumped frames.
    #[error(
        "the steady discharge is t = {t_start} .. {t_end} s (from the particle count), but \
         {inside} of the {frames} dumped frames (t = {first} .. {last} s) lie inside it: dump \
         frames during the steady discharge"
    )]
    NoFramesInWindow {
        /// Start of the steady window (s).
        t_start: f64,
        /// End of the steady window (s).
        t_end: f64,
        /// Frames inside the window (too few for one time block).
        inside: usize,
        /// Frames dumped.
        frames: usize,
        /// Time of the first frame (s).
        first: f64,
        /// Time of the last frame (s).
        last: f64,
    },
}
