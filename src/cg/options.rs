//! What the coarse-graining is asked to do: where the contact stress comes from, the apex and
//! the particle density ([`CgOptions`]), and the unit of work, a frame with its contacts
//! ([`FrameRef`]).

use super::polar::Apex;
use crate::frame::{ContactFrame, ParticleFrame};

/// Where the contact part of the stress comes from. Written in `fits.json` (and read back) as
/// `Contacts`, `None` or `PerAtom { prefix: "c_sa" }` ([`std::fmt::Display`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum StressSource {
    /// Eq. 24 from the contact list (`dump local` or the native DEM). Each pair must appear
    /// once; each contact's F_ij (x) r_ij is shared among the bins its branch vector passes
    /// through in proportion to the length inside each (see
    /// [`Accumulator::add_frame`](super::Accumulator::add_frame)).
    Contacts,
    /// From LAMMPS `compute stress/atom` columns `{prefix}[1]..{prefix}[6]` (xx, yy, zz, xy,
    /// xz, yz), which hold -(stress x volume) including the kinetic term m v v with the raw
    /// velocity and excluding wall forces. The contact part is recovered per atom as
    /// W = -S - m v v and assigned to the atom's bin; the streaming part is then computed from
    /// the fluctuations as with contacts.
    PerAtom {
        /// Column prefix, e.g. `c_sa`.
        prefix: String,
    },
    /// Streaming stress only (no contact data).
    #[default]
    None,
}

impl StressSource {
    /// The per-atom stress columns the coarse-graining reads: of LAMMPS's six (xx, yy, zz,
    /// xy, xz, yz, numbered from 1), the four that enter the plane components of the stress
    /// in the x-z plane of the wedge (xx, yy, zz, xz; `PlaneComponents`). Empty for the other
    /// sources.
    pub fn per_atom_columns(&self) -> Vec<String> {
        match self {
            Self::PerAtom { prefix } => PER_ATOM_PLANE_COLUMNS
                .iter()
                .map(|k| format!("{prefix}[{k}]"))
                .collect(),
            _ => Vec::new(),
        }
    }
}

/// LAMMPS's numbers (1 to 6: xx, yy, zz, xy, xz, yz) of the per-atom stress components xx,
/// yy, zz and xz, in that order: xy and yz do not enter the stress in the x-z plane.
const PER_ATOM_PLANE_COLUMNS: [usize; 4] = [1, 2, 3, 5];

impl std::fmt::Display for StressSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Contacts => f.write_str("Contacts"),
            Self::PerAtom { prefix } => write!(f, "PerAtom {{ prefix: \"{prefix}\" }}"),
            Self::None => f.write_str("None"),
        }
    }
}

impl serde::Serialize for StressSource {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> serde::Deserialize<'de> for StressSource {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        Self::parse(&text).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "unknown stress source `{text}` (expected Contacts, None or PerAtom {{ prefix: \"...\" }})"
            ))
        })
    }
}

impl StressSource {
    /// The inverse of its [`std::fmt::Display`] text, which `fits.json` records.
    pub fn parse(text: &str) -> Option<Self> {
        match text.trim() {
            "Contacts" => Some(Self::Contacts),
            "None" => Some(Self::None),
            t => {
                let inner = t
                    .strip_prefix("PerAtom { prefix: \"")?
                    .strip_suffix("\" }")?;
                Some(Self::PerAtom {
                    prefix: inner.to_string(),
                })
            }
        }
    }
}

/// Options of the coarse-graining.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CgOptions {
    /// Apex of the wedge in simulation coordinates.
    pub apex: Apex,
    /// Source of the contact stress.
    pub stress: StressSource,
    /// Particle density (g/cm^3), used for masses when the frame has no `mass` column.
    pub rho_p: f64,
}

/// A borrowed frame with its contact list, the unit of work of
/// [`accumulate_par`](super::accumulate_par).
#[derive(Debug, Clone, Copy)]
pub struct FrameRef<'a> {
    /// Particles.
    pub particles: &'a ParticleFrame,
    /// Contacts of the same timestep, when the stress source needs them.
    pub contacts: Option<&'a ContactFrame>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stress_source_debug_text_parses_back() {
        for s in [
            StressSource::Contacts,
            StressSource::None,
            StressSource::PerAtom {
                prefix: "c_sa".into(),
            },
        ] {
            assert_eq!(StressSource::parse(&format!("{s:?}")), Some(s));
        }
        assert_eq!(StressSource::parse("contacts?"), None);
    }
}
