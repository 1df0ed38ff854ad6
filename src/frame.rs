//! The in-memory particle frame: the one currency between the LAMMPS reader, the native DEM
//! and the coarse-graining.
//!
//! A frame is a snapshot at one timestep: the box, per-particle columns and, optionally, the
//! contact list of the same step. Positions are in the simulation's own coordinates; the
//! analysis maps them to wedge polar coordinates with the apex it is given.

use std::collections::BTreeMap;

/// Simulation box of a frame, as LAMMPS writes it (`ITEM: BOX BOUNDS`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SimBox {
    /// Lower corner (cm). For a triclinic box, the bounds of the parallelepiped's origin cell
    /// (LAMMPS's xlo, ylo, zlo after removing the tilt-factor extension).
    pub lo: [f64; 3],
    /// Upper corner (cm).
    pub hi: [f64; 3],
    /// Tilt factors (xy, xz, yz) of a triclinic box; `None` for an orthogonal box.
    pub tilt: Option<[f64; 3]>,
    /// Boundary flags per dimension as LAMMPS writes them (`pp`, `ff`, `fm`, ...).
    pub boundary: [String; 3],
}

impl SimBox {
    /// Edge lengths hi - lo (cm).
    pub fn lengths(&self) -> [f64; 3] {
        [
            self.hi[0] - self.lo[0],
            self.hi[1] - self.lo[1],
            self.hi[2] - self.lo[2],
        ]
    }
}

/// Per-particle data of one timestep, structure-of-arrays. Every vector present has one entry
/// per particle, in the same order as `id`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParticleFrame {
    /// Timestep number.
    pub timestep: u64,
    /// Simulated time (s), when the file records it (`ITEM: TIME`) or the engine knows it.
    pub time: Option<f64>,
    /// Box.
    pub sim_box: SimBox,
    /// Atom ids.
    pub id: Vec<u64>,
    /// Atom types, when present.
    pub atom_type: Option<Vec<u32>>,
    /// Radius (cm), when present.
    pub radius: Option<Vec<f64>>,
    /// Mass (g), when present.
    pub mass: Option<Vec<f64>>,
    /// Position (cm).
    pub pos: Vec<[f64; 3]>,
    /// Velocity (cm/s), when present.
    pub vel: Option<Vec<[f64; 3]>>,
    /// Any other per-atom column by its LAMMPS name (e.g. `c_stress[1]`, `omegax`, `fx`).
    pub extra: BTreeMap<String, Vec<f64>>,
}

impl ParticleFrame {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// True when the frame has no particles.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Total mass (g), when masses are known.
    pub fn total_mass(&self) -> Option<f64> {
        self.mass.as_ref().map(|m| m.iter().sum())
    }
}

/// One particle-particle contact, as `compute pair/local` + `property/local` give it or the
/// native DEM records it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Id of the first particle.
    pub i: u64,
    /// Id of the second particle.
    pub j: u64,
    /// Branch vector r_i - r_j (cm), minimum image across periodic boundaries.
    pub branch: [f64; 3],
    /// Total contact force on i from j (dyn): normal plus tangential.
    pub force: [f64; 3],
}

/// The contact list of one timestep (a `dump local` frame).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ContactFrame {
    /// Timestep number.
    pub timestep: u64,
    /// Contacts.
    pub contacts: Vec<Contact>,
}
