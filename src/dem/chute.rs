//! Flow down a rough inclined plane (paper Sec. III, the Jop et al. mu(I) data) on the native
//! engine, as `lammps_inputs/chute.in` runs it: a box periodic in x and y over a base of fixed
//! grains (mean diameter, square grid, each raised by a random height), flowing grains filled
//! on a lattice above it, uniform gravity g (sin nu, 0, -cos nu); start-up, then collection.
//!
//! The scene builds only what it needs: no walls (no wall work), no pair history when
//! mu_p = 0 (the engine's choice), and contacts and per-atom stresses are evaluated only at
//! the samples of the collection window.
//!
//! Output has the deck run's layout: `dumps/chute.<step>.particles.gz` (flowing grains,
//! columns of the deck's dump with `c_sa[1..6]`) and `profile.txt` (`fix ave/chunk` of the
//! deck: bins of height d_p from z = 0, `Ncount vx vz density/mass c_sa[1..6]`, per-atom
//! means over the samples), which [`crate::fit::inclined_plane::depth_bins`] reads back.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rand::seq::index::sample;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use super::body_force::BodyForce;
use super::contact::PairLaw;
use super::engine::{DeepOverlap, Engine, EngineConfig};
use super::error::DemError;
use super::neighbor::Domain;
use super::output::{add_stress_columns, io_err, write_dump_custom, write_gz_file};
use super::state::Particles;
use crate::frame::ParticleFrame;
use crate::io::DepthBin;
use crate::scene::{ChuteParams, ChuteScene};

/// The deck's parameters of a chute scene, as a [`DemError`] on failure.
pub fn chute_params(scene: &ChuteScene) -> Result<ChuteParams, DemError> {
    ChuteParams::from_scene(scene).map_err(|e| DemError::Invalid(e.to_string()))
}

/// The grains of the deck's fill: the fixed base (ids first, as `create_atoms` numbers
/// them), then the flowing grains on their lattice with the surplus sites deleted at random.
pub fn chute_particles(scene: &ChuteScene, p: &ChuteParams) -> Particles {
    let mut rng = Pcg64::seed_from_u64(scene.seed);
    let mut out = Particles::default();
    let rho = scene.particles.rho_p;
    let nb = [
        (p.l_x / p.a_bx).round() as usize,
        (p.l_y / p.a_by).round() as usize,
    ];
    let mut id = 0u64;
    for ix in 0..nb[0] {
        for iy in 0..nb[1] {
            // displace_atoms random 0 0 0.4999 d_p around the layer at z = d_p / 2.
            let dz = 0.4999 * p.grains.d_p * (2.0 * rng.random::<f64>() - 1.0);
            let x = [
                (ix as f64 + 0.5) * p.a_bx,
                (iy as f64 + 0.5) * p.a_by,
                0.5 * p.grains.d_p + dz,
            ];
            id += 1;
            out.push_sphere(id, x, 0.5 * p.grains.d_p, rho);
            let last = out.len() - 1;
            out.fixed[last] = true;
        }
    }
    let nf = [
        (p.l_x / p.a_fx).round() as usize,
        (p.l_y / p.a_fy).round() as usize,
    ];
    let k0 = (p.z_flow_lo / p.a_fz).round() as usize;
    let layers = ((p.z_flow_hi - p.z_flow_lo) / p.a_fz).round() as usize;
    let mut sites = Vec::with_capacity(nf[0] * nf[1] * layers);
    for iz in k0..k0 + layers {
        for ix in 0..nf[0] {
            for iy in 0..nf[1] {
                sites.push([
                    (ix as f64 + 0.5) * p.a_fx,
                    (iy as f64 + 0.5) * p.a_fy,
                    (iz as f64 + 0.5) * p.a_fz,
                ]);
            }
        }
    }
    let mut keep = vec![true; sites.len()];
    for k in sample(&mut rng, sites.len(), p.n_extra as usize) {
        keep[k] = false;
    }
    for (x, _) in sites.into_iter().zip(keep).filter(|(_, k)| *k) {
        let d = p.grains.d_min + (p.grains.d_max - p.grains.d_min) * rng.random::<f64>();
        id += 1;
        out.push_sphere(id, x, 0.5 * d, rho);
    }
    out
}

/// The engine of a chute: periodic x and y, no walls, uniform tilted gravity.
pub fn chute_engine(
    scene: &ChuteScene,
    p: &ChuteParams,
    particles: Particles,
) -> Result<Engine, DemError> {
    let config = EngineConfig {
        law: PairLaw::new(&scene.contact, scene.dt),
        walls: Vec::new(),
        body: BodyForce::Uniform {
            accel: [scene.g * p.sin_nu, 0.0, -scene.g * p.cos_nu],
        },
        domain: Domain {
            lo: [0.0; 3],
            hi: [p.l_x, p.l_y, p.z_hi],
            periodic: [true, true, false],
        },
        skin: p.skin,
    };
    Engine::new(config, particles)
}

/// Time- and atom-averaged depth profile, as `fix ave/chunk ... bin/1d z lower d_p` with
/// `norm all` accumulates it.
#[derive(Debug, Clone)]
struct ProfileAccumulator {
    dz: f64,
    /// Per bin: atom count, mass, and sums of vx, vz, c_sa[1..6] over all samples.
    count: Vec<f64>,
    mass: Vec<f64>,
    sums: Vec<[f64; 8]>,
    samples: u64,
}

impl ProfileAccumulator {
    fn new(dz: f64, z_hi: f64) -> Self {
        let n = ((z_hi / dz).ceil() as usize).max(1);
        Self {
            dz,
            count: vec![0.0; n],
            mass: vec![0.0; n],
            sums: vec![[0.0; 8]; n],
            samples: 0,
        }
    }

    /// Adds one sample (a frame with its `c_sa` columns).
    fn add(&mut self, f: &ParticleFrame) {
        let n = self.count.len();
        let sa: Vec<&Vec<f64>> = (1..=6).map(|c| &f.extra[&format!("c_sa[{c}]")]).collect();
        let (mass, vel) = (f.mass.as_deref(), f.vel.as_deref());
        for i in 0..f.len() {
            // Atoms beyond the bins go to the end bins, as LAMMPS's `discard mixed`.
            let b = ((f.pos[i][2] / self.dz).floor().max(0.0) as usize).min(n - 1);
            self.count[b] += 1.0;
            self.mass[b] += mass.map_or(0.0, |m| m[i]);
            let v = vel.map_or([0.0; 3], |v| v[i]);
            let row = &mut self.sums[b];
            row[0] += v[0];
            row[1] += v[2];
            for c in 0..6 {
                row[2 + c] += sa[c][i];
            }
        }
        self.samples += 1;
    }

    /// The profile so far, one bin per d_p (empty bins are zeros, as LAMMPS prints them).
    fn bins(&self, area: f64) -> Vec<(DepthBin, [f64; 8])> {
        let s = self.samples.max(1) as f64;
        (0..self.count.len())
            .map(|b| {
                let c = self.count[b];
                let mean: [f64; 8] =
                    std::array::from_fn(|k| if c > 0.0 { self.sums[b][k] / c } else { 0.0 });
                let bin = DepthBin {
                    z: (b as f64 + 0.5) * self.dz,
                    count: c / s,
                    density: self.mass[b] / (s * area * self.dz),
                    vx: mean[0],
                    c_sa_xz: mean[6],
                    c_sa_zz: mean[4],
                };
                (bin, mean)
            })
            .collect()
    }

    /// `profile.txt` in the layout of `fix ave/chunk` (one output block).
    fn render(&self, step: u64, area: f64) -> String {
        let bins = self.bins(area);
        let total: f64 = bins.iter().map(|(b, _)| b.count).sum();
        let mut s = String::from(
            "# Chunk-averaged data for fix profile and group flow\n\
             # Timestep Number-of-chunks Total-count\n\
             # Chunk Coord1 Ncount vx vz density/mass c_sa[1] c_sa[2] c_sa[3] c_sa[4] c_sa[5] c_sa[6]\n",
        );
        let _ = writeln!(s, "{step} {} {}", bins.len(), total);
        for (k, (b, m)) in bins.iter().enumerate() {
            let _ = write!(
                s,
                "  {} {} {} {} {} {}",
                k + 1,
                b.z,
                b.count,
                m[0],
                m[1],
                b.density
            );
            for v in &m[2..] {
                let _ = write!(s, " {v}");
            }
            s.push('\n');
        }
        s
    }
}

/// What a chute run did.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ChuteSummary {
    /// Steps taken.
    pub steps: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Fixed base grains.
    pub n_base: usize,
    /// Flowing grains.
    pub n_flow: usize,
    /// Profile samples (all inside the collection window).
    pub profile_samples: u64,
    /// First step at which contacts and stresses were evaluated (none before it).
    pub first_stress_step: Option<u64>,
    /// Dumps written.
    pub frames: usize,
    /// Mean v_x of the flowing grains at the end (cm/s).
    pub mean_vx: f64,
    /// Kinetic energy per flowing grain at the end (erg).
    pub kinetic_energy_per_grain: f64,
    /// Depth profile of the collection (bins of d_p from z = 0).
    pub profile: Vec<DepthBin>,
    /// Neighbour-list builds.
    pub rebuilds: u64,
    /// Particle-steps.
    pub particle_steps: f64,
    /// Wall-clock time (s).
    pub wall_seconds: f64,
    /// True when stopped by the caller (Ctrl-C) before the end.
    pub interrupted: bool,
    /// The deepest contact beyond a tenth of a radius, if the run had one.
    pub deepest_overlap: Option<DeepOverlap>,
}

/// A chute run: the scene, its engine and where its files go (none: in memory only).
pub struct ChuteRun<'a> {
    /// The scene.
    pub scene: ChuteScene,
    /// The deck's parameters of it.
    pub params: ChuteParams,
    /// The engine.
    pub engine: Engine,
    out: Option<PathBuf>,
    stop: &'a AtomicBool,
    on_progress: &'a mut dyn FnMut(u64, u64, f64),
}

impl<'a> ChuteRun<'a> {
    /// Builds the fill and the engine; `out` (if any) receives `dumps/` and `profile.txt`.
    /// `on_progress(step, total_steps, particle_steps_per_s)` is called now and then.
    pub fn new(
        scene: &ChuteScene,
        out: Option<&Path>,
        stop: &'a AtomicBool,
        on_progress: &'a mut dyn FnMut(u64, u64, f64),
    ) -> Result<Self, DemError> {
        let params = chute_params(scene)?;
        let particles = chute_particles(scene, &params);
        let engine = chute_engine(scene, &params, particles)?;
        if let Some(dir) = out {
            let dumps = dir.join("dumps");
            std::fs::create_dir_all(&dumps).map_err(io_err(&dumps))?;
        }
        Ok(Self {
            scene: scene.clone(),
            params,
            engine,
            out: out.map(Path::to_path_buf),
            stop,
            on_progress,
        })
    }

    /// The flowing grains now with their per-atom stress columns (contacts with the base
    /// count half for the flowing grain, as `compute stress/atom` tallies them).
    fn stress_frame(&self) -> ParticleFrame {
        let contacts = self.engine.contacts();
        let mut frame = self.engine.particle_frame();
        add_stress_columns(&mut frame, &contacts);
        frame
    }

    /// Runs start-up and collection.
    pub fn run(mut self) -> Result<ChuteSummary, DemError> {
        let start = Instant::now();
        let p = self.params.clone();
        let total = p.n_startup + p.n_collect;
        let area = p.l_x * p.l_y;
        let n_flow = self.engine.particle_frame().len();
        let n_all = self.engine.len();
        let mut acc = ProfileAccumulator::new(p.grains.d_p, p.z_hi);
        let mut frames = 0;
        let mut first_stress_step = None;
        let mut interrupted = false;
        let report_every = p.n_thermo.max(1);
        while self.engine.step < total {
            if self.stop.load(Ordering::Relaxed) {
                interrupted = true;
                break;
            }
            self.engine.step()?;
            let step = self.engine.step;
            if step % report_every == 0 {
                let rate = (step as f64 * n_all as f64) / start.elapsed().as_secs_f64();
                (self.on_progress)(step, total, rate);
            }
            if step <= p.n_startup {
                continue;
            }
            let k = step - p.n_startup;
            let sample_profile = k % p.n_every == 0;
            let dump = self.out.is_some() && k % p.n_sample == 0;
            if !(sample_profile || dump) {
                continue;
            }
            let frame = self.stress_frame();
            first_stress_step.get_or_insert(step);
            if sample_profile {
                acc.add(&frame);
            }
            if let (true, Some(dir)) = (dump, &self.out) {
                let path = dir
                    .join("dumps")
                    .join(format!("chute.{step:010}.particles.gz"));
                write_gz_file(&path, |w| write_dump_custom(w, &frame))?;
                frames += 1;
            }
        }
        if let Some(dir) = &self.out {
            let path = dir.join("profile.txt");
            std::fs::write(&path, acc.render(self.engine.step, area)).map_err(io_err(&path))?;
        }
        let frame = self.engine.particle_frame();
        let vel = frame.vel.as_deref().unwrap_or(&[]);
        let mean_vx = vel.iter().map(|v| v[0]).sum::<f64>() / n_flow.max(1) as f64;
        Ok(ChuteSummary {
            steps: self.engine.step,
            time: self.engine.time,
            n_base: n_all - n_flow,
            n_flow,
            profile_samples: acc.samples,
            first_stress_step,
            frames,
            mean_vx,
            kinetic_energy_per_grain: self.engine.particles.kinetic_energy() / n_flow.max(1) as f64,
            profile: acc.bins(area).into_iter().map(|(b, _)| b).collect(),
            rebuilds: self.engine.rebuilds,
            particle_steps: self.engine.step as f64 * n_all as f64,
            wall_seconds: start.elapsed().as_secs_f64(),
            interrupted,
            deepest_overlap: self.engine.deepest_overlap.clone(),
        })
    }
}
