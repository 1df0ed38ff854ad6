//! Generated wedge-like `dump custom` files, the input of the reader and analysis benchmarks:
//! 16 columns (`id type radius mass x y z vx vy vz c_s[1..6]`, the last six the per-atom
//! stress times volume as LAMMPS's `compute stress/atom` gives it), grains spread over a
//! wedge (a solid fraction of about 0.3) with radial inflow v_r = -A/r plus noise, floats at
//! 6 significant digits as LAMMPS's default `%g` dump format prints them.

use std::path::Path;

use anyhow::Result;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use crate::frame::{ParticleFrame, SimBox};
use crate::io::DumpCustomWriter;
use crate::scene::HopperScene;

/// The wedge the grains fill (apex at the origin, axis +z, periodic y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WedgeShape {
    /// Exit radius r1 (cm): the grains lie at r >= r1.
    pub r1: f64,
    /// Half the wedge angle (radians).
    pub half_angle: f64,
    /// Thickness L_y (cm).
    pub l_y: f64,
    /// Mean grain diameter d_p (cm); radii are spread +-10 % about d_p / 2.
    pub d_p: f64,
    /// Grain density (g/cm^3).
    pub rho_p: f64,
    /// Velocity constant A of v_r = -A/r (cm^2/s).
    pub a: f64,
}

impl WedgeShape {
    /// The reader benchmark's wedge: r1 = 1 cm, 60 degrees, L_y = 1 cm, 1 mm grains.
    pub const READER: Self = Self {
        r1: 1.0,
        half_angle: std::f64::consts::FRAC_PI_6,
        l_y: 1.0,
        d_p: 0.1,
        rho_p: 2.5,
        a: 5.0,
    };

    /// The wedge of a scene, with a flow of A = 100 cm^2/s (about Table II's).
    pub fn of_scene(scene: &HopperScene) -> Self {
        let g = &scene.geometry;
        Self {
            r1: g.r1(),
            half_angle: 0.5 * g.theta_w(),
            l_y: g.l_y,
            d_p: scene.particles.d_p,
            rho_p: scene.particles.rho_p,
            a: 100.0,
        }
    }

    /// How many grains fill the wedge from r1 to `r` as [`generate`] packs them.
    pub fn grains_up_to(&self, r: f64) -> usize {
        (self.half_angle * (r * r - self.r1 * self.r1) * self.l_y * 0.6 / self.d_p.powi(3)) as usize
    }
}

/// Rounds to 6 significant digits, as `%g` prints.
fn g6(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let k = 5 - v.abs().log10().floor() as i32;
    if (0..=22).contains(&k) {
        let s = 10f64.powi(k);
        (v * s).round() / s
    } else if (-22..0).contains(&k) {
        let s = 10f64.powi(-k);
        (v / s).round() * s
    } else {
        v
    }
}

/// A frame of `n` grains filling `shape` from r1 up to the radius that holds them.
fn wedge_frame(rng: &mut Pcg64, shape: &WedgeShape, timestep: u64, n: usize) -> ParticleFrame {
    let WedgeShape {
        r1,
        half_angle: half,
        l_y: ly,
        d_p,
        rho_p,
        a: a_flux,
    } = *shape;
    // Fill radius so that n grains, as cubes of side d_p, take 0.6 of the volume (a solid
    // fraction of about 0.3).
    let area = n as f64 * d_p.powi(3) / 0.6 / ly;
    let r2 = (r1 * r1 + area / half).sqrt();
    let margin = d_p;
    let mut f = ParticleFrame {
        timestep,
        time: None,
        sim_box: SimBox {
            lo: [-r2 * half.sin() - margin, 0.0, -margin],
            hi: [r2 * half.sin() + margin, ly, r2 + margin],
            tilt: None,
            boundary: ["ff".into(), "pp".into(), "ff".into()],
        },
        ..ParticleFrame::default()
    };
    let mut radius = Vec::with_capacity(n);
    let mut mass = Vec::with_capacity(n);
    let mut vel = Vec::with_capacity(n);
    let mut stress: Vec<Vec<f64>> = (0..6).map(|_| Vec::with_capacity(n)).collect();
    let mut types = Vec::with_capacity(n);
    for k in 0..n {
        let r = (r1 * r1 + rng.random::<f64>() * (r2 * r2 - r1 * r1)).sqrt();
        let th = (rng.random::<f64>() * 2.0 - 1.0) * half;
        let y = rng.random::<f64>() * ly;
        let rad = 0.5 * d_p * (0.9 + 0.2 * rng.random::<f64>());
        f.id.push(k as u64 + 1);
        types.push(1 + (k % 2) as u32);
        radius.push(g6(rad));
        mass.push(g6(rho_p * 4.0 / 3.0 * std::f64::consts::PI * rad.powi(3)));
        f.pos.push([g6(r * th.sin()), g6(y), g6(r * th.cos())]);
        let vr = -a_flux / r * (1.0 + 0.1 * (rng.random::<f64>() - 0.5));
        vel.push([
            g6(vr * th.sin() + 0.5 * (rng.random::<f64>() - 0.5)),
            g6(0.3 * (rng.random::<f64>() - 0.5)),
            g6(vr * th.cos() + 0.5 * (rng.random::<f64>() - 0.5)),
        ]);
        let p = 981.0 * rho_p * 0.6 * (r2 - r) * 5e-4;
        for (c, s) in stress.iter_mut().enumerate() {
            let scale = if c < 3 { -p } else { 0.2 * p };
            s.push(g6(scale * (1.0 + 0.5 * (rng.random::<f64>() - 0.5))));
        }
    }
    f.atom_type = Some(types);
    f.radius = Some(radius);
    f.mass = Some(mass);
    f.vel = Some(vel);
    for (c, s) in stress.into_iter().enumerate() {
        f.extra.insert(format!("c_s[{}]", c + 1), s);
    }
    f
}

/// Writes a dump of at least `bytes` bytes and `min_frames` frames, 1000 timesteps apart;
/// `counts` gives the atom count of frame k. Returns (frames, atoms in all frames).
pub fn generate(
    path: &Path,
    shape: &WedgeShape,
    (bytes, min_frames): (u64, u64),
    counts: impl Fn(usize) -> usize,
) -> Result<(u64, u64)> {
    let mut rng = Pcg64::seed_from_u64(2026);
    let mut w = DumpCustomWriter::create(path)?;
    let (mut frames, mut atoms) = (0u64, 0u64);
    while frames < min_frames || std::fs::metadata(path).map_or(0, |m| m.len()) < bytes {
        let n = counts(frames as usize);
        w.write_frame(&wedge_frame(&mut rng, shape, frames * 1000, n))?;
        frames += 1;
        atoms += n as u64;
        // The writer buffers; the size check lags by at most its buffer (1 MiB).
    }
    w.finish()?;
    Ok((frames, atoms))
}
