//! The phases of the hopper protocol (paper Sec. III), numbered as the deck's `v_phase`.

/// Protocol phase, numbered as the deck's `v_phase`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[repr(u8)]
pub enum Phase {
    /// 0: settling of the lattice fill, orifice closed.
    FillSettle = 0,
    /// 1: settling after the arc cut.
    CutSettle = 1,
    /// 2: orifice open, start-up.
    Startup = 2,
    /// 3: flow collection.
    Flow = 3,
    /// 4: orifice closed, settling.
    ClosedSettle = 4,
    /// 5: static collection.
    Static = 5,
}

impl Phase {
    /// Name used in dump file names (`flow`, `static`, ...).
    pub fn name(&self) -> &'static str {
        match self {
            Self::FillSettle => "fill",
            Self::CutSettle => "cut",
            Self::Startup => "startup",
            Self::Flow => "flow",
            Self::ClosedSettle => "closed",
            Self::Static => "static",
        }
    }
}
