//! A frame's particles in wedge polar coordinates, with what Eqs. 21-23 take of each particle
//! (mass, volume, polar velocity, per-atom contact virial): computed once per frame and shared
//! by every binning of it (the radial profile and the 2-D map), which would otherwise each
//! project every particle again.

use super::CgError;
use super::options::{CgOptions, FrameRef, StressSource};
use super::polar::{PlaneComponents, PolarPoint};
use crate::frame::ParticleFrame;

/// What the binnings take of one particle, in the polar basis of its own position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolarParticle {
    /// Position about the apex.
    pub point: PolarPoint,
    /// Mass (g): the frame's `mass` column, else rho_p V_p.
    pub mass: f64,
    /// Volume V_p = 4/3 pi R^3 (cm^3), the whole of which counts in the bin of its centre
    /// (Eq. 21).
    pub volume: f64,
    /// Velocity (v_r, v_theta, v_y) (cm/s).
    pub velocity: [f64; 3],
    /// Contact part of the per-atom virial, W = -S - m v v (g cm^2/s^2), the polar components
    /// the stress keeps, with [`StressSource::PerAtom`]; zero otherwise.
    pub contact_virial: PlaneComponents,
}

/// The particles of a frame in polar form, one record each (a binning that takes them out
/// of order reads one record, not five arrays).
#[derive(Debug, Clone, PartialEq)]
pub struct PolarParticles {
    /// The particles, in the frame's order.
    pub particles: Vec<PolarParticle>,
    /// Whether `contact_virial` was read ([`StressSource::PerAtom`]).
    pub has_contact_virial: bool,
}

/// A frame ready for binning: the frame itself (the contacts still need the particles'
/// positions by id) and its particles in polar form, made with the options of the
/// accumulators it goes into.
#[derive(Debug, Clone)]
pub struct PreparedFrame<'a> {
    /// The frame and its contacts.
    pub frame: FrameRef<'a>,
    /// Its particles in polar form.
    pub polar: PolarParticles,
    /// The coarse-graining options the polar form was made with.
    pub options: CgOptions,
}

impl<'a> PreparedFrame<'a> {
    /// Checks the columns the coarse-graining needs (`x y z`, `radius`, `vx vy vz`, and
    /// `mass` or rho_p; the per-atom stress columns with [`StressSource::PerAtom`]) and
    /// projects every particle.
    pub fn new(frame: FrameRef<'a>, options: &CgOptions) -> Result<Self, CgError> {
        Ok(Self {
            polar: PolarParticles::new(frame.particles, options)?,
            frame,
            options: options.clone(),
        })
    }
}

impl PolarParticles {
    /// Particles in the frame.
    pub fn len(&self) -> usize {
        self.particles.len()
    }

    /// Whether the frame has no particle.
    pub fn is_empty(&self) -> bool {
        self.particles.is_empty()
    }

    /// See [`PreparedFrame::new`].
    pub fn new(frame: &ParticleFrame, options: &CgOptions) -> Result<Self, CgError> {
        let ts = frame.timestep;
        let n = frame.len();
        let check = |name: &str, len: usize| {
            if len != n {
                Err(CgError::ColumnLength {
                    timestep: ts,
                    column: name.to_string(),
                    got: len,
                    expected: n,
                })
            } else {
                Ok(())
            }
        };
        check("x y z", frame.pos.len())?;
        let radius = frame.radius.as_ref().ok_or(CgError::MissingColumn {
            timestep: ts,
            column: "radius".into(),
            why: "particle volumes for the solid fraction, Eq. 21",
        })?;
        check("radius", radius.len())?;
        let vel = frame.vel.as_ref().ok_or(CgError::MissingColumn {
            timestep: ts,
            column: "vx vy vz".into(),
            why: "mean velocity and streaming stress, Eqs. 22-23",
        })?;
        check("vx vy vz", vel.len())?;
        if let Some(m) = &frame.mass {
            check("mass", m.len())?;
        }
        let atom_cols: Option<Vec<&Vec<f64>>> = match &options.stress {
            StressSource::PerAtom { .. } => {
                let mut cols = Vec::with_capacity(4);
                for name in options.stress.per_atom_columns() {
                    let c = frame
                        .extra
                        .get(&name)
                        .ok_or_else(|| CgError::MissingColumn {
                            timestep: ts,
                            column: name.clone(),
                            why: "per-atom stress (compute stress/atom)",
                        })?;
                    check(&name, c.len())?;
                    cols.push(c);
                }
                Some(cols)
            }
            _ => None,
        };

        let apex = options.apex;
        let particles = (0..n)
            .map(|i| {
                let point = apex.polar(frame.pos[i]);
                let rad = radius[i];
                let volume = 4.0 / 3.0 * std::f64::consts::PI * rad * rad * rad;
                let mass = frame.mass.as_ref().map_or(options.rho_p * volume, |m| m[i]);
                let u = vel[i];
                // S = -(m v v + W), of which the columns xx, yy, zz, xz were read.
                let contact_virial = atom_cols.as_ref().map_or([0.0; 4], |cols| {
                    let w = |k: usize, a: usize, b: usize| -cols[k][i] - mass * u[a] * u[b];
                    point.symmetric_tensor(w(0, 0, 0), w(1, 1, 1), w(2, 2, 2), w(3, 0, 2))
                });
                PolarParticle {
                    point,
                    mass,
                    volume,
                    velocity: point.vector(u),
                    contact_virial,
                }
            })
            .collect();
        Ok(Self {
            particles,
            has_contact_virial: atom_cols.is_some(),
        })
    }
}
