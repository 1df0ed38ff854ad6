use serde::{Deserialize, Serialize};

/// How big a run is. The physics is the same at every scale; a smaller scale shortens the
/// fill height, thins the periodic slab and shortens the phases, so that a run fits CI.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// The paper's system: fill height as catalogued (10 cm), L_y = 10 d_p, paper phases
    /// (about 40 000 particles for S2).
    #[default]
    Full,
    /// Reduced: 0.4 of the catalogued fill height (4 cm for the 10 cm of most systems),
    /// L_y = 5 d_p, shorter phases (about 4 000 particles for S2).
    Ci,
    /// Smallest: 0.25 of the catalogued fill height (2.5 cm), L_y = 4 d_p, short phases
    /// (about 1 300 particles for S2); for unit and consistency tests, not for physics.
    Tiny,
}

impl Scale {
    /// Parses `full`, `ci` or `tiny`.
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "full" => Some(Self::Full),
            "ci" => Some(Self::Ci),
            "tiny" => Some(Self::Tiny),
            _ => None,
        }
    }

    /// Lower-case name, as used in file names and decks.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Full => "full",
            Self::Ci => "ci",
            Self::Tiny => "tiny",
        }
    }

    /// Fraction of the catalogued fill height r2 - r1 kept at this scale. A fraction rather
    /// than a fixed height, so that the systems varying r2 (S24-S27) still differ when reduced.
    pub fn fill_fraction(&self) -> f64 {
        match self {
            Self::Full => 1.0,
            Self::Ci => 0.4,
            Self::Tiny => 0.25,
        }
    }

    /// Slab thickness as a multiple of d_p (`None`: keep the catalogued value, 10 d_p).
    pub fn ly_over_dp(&self) -> Option<f64> {
        match self {
            Self::Full => None,
            Self::Ci => Some(5.0),
            Self::Tiny => Some(4.0),
        }
    }

    /// The phase lengths used at this scale.
    pub fn protocol(&self) -> Protocol {
        match self {
            Self::Full => Protocol {
                settle_fill_s: 0.25,
                settle_cut_s: 0.15,
                startup_s: 0.12,
                collect_exit_particles: 3000,
                collect_max_s: 0.5,
                settle_closed_s: 0.1,
                collect_static_s: 0.05,
                sample_every_s: 0.005,
                count_every_s: 0.001,
            },
            Self::Ci => Protocol {
                settle_fill_s: 0.12,
                settle_cut_s: 0.05,
                startup_s: 0.05,
                collect_exit_particles: 600,
                collect_max_s: 0.2,
                settle_closed_s: 0.05,
                collect_static_s: 0.02,
                sample_every_s: 0.002,
                count_every_s: 0.0005,
            },
            Self::Tiny => Protocol {
                settle_fill_s: 0.08,
                settle_cut_s: 0.03,
                startup_s: 0.03,
                collect_exit_particles: 200,
                collect_max_s: 0.1,
                settle_closed_s: 0.03,
                collect_static_s: 0.01,
                sample_every_s: 0.002,
                count_every_s: 0.0005,
            },
        }
    }
}

/// The run protocol of paper Sec. III, as phase lengths in simulated seconds:
/// fill and settle; cut the top to the arc r = r2'; settle; open the orifice; start-up;
/// collect while `collect_exit_particles` leave; close; settle; collect the static bed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Protocol {
    /// Settling time after the lattice fill, before the arc cut (s).
    pub settle_fill_s: f64,
    /// Settling time after the arc cut, orifice closed (s; paper 0.15).
    pub settle_cut_s: f64,
    /// Time from opening the orifice to the start of collection (s; paper about 0.1).
    pub startup_s: f64,
    /// Collection during flow ends once this many particles have left (paper about 3000).
    pub collect_exit_particles: u64,
    /// Upper bound on the flowing collection (s), in case the flow jams.
    pub collect_max_s: f64,
    /// Settling time after closing the orifice (s; paper 0.1).
    pub settle_closed_s: f64,
    /// Collection time for the static bed (s; paper 0.05).
    pub collect_static_s: f64,
    /// Interval between particle/contact dumps during collection (s).
    pub sample_every_s: f64,
    /// Interval between records of the particle count N(t) (s).
    pub count_every_s: f64,
}
