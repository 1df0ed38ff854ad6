//! `hopper-fit bench dem`: one reduced wedge (a Table I system at a small scale, default
//! S2 at `ci`), the same lattice fill and the same number of steps of the first protocol phase
//! (the fill settling onto the closed orifice: radial gravity, walls, contacts with history),
//! on the native engine and, with `--against-lammps`, on the PyPI LAMMPS through a deck with
//! the physics of `lammps_inputs/wedge.in` (same pair style, walls, `fix addforce` gravity,
//! `fix nve/sphere`, skin) started from a data file of the identical particles.
//! Reports particle-steps per second on 1 and 2 cores (or `--threads N` only), the best of
//! `--repeat` runs of each engine, the two alternating so that both meet the same load.
//! `--from-dump FILE` starts both engines from a dumped state instead (e.g. the settled bed of
//! a `simulate` run): the dense, contact-bound regime, where the ratio is smallest.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Args;

use crate::dem::wedge::{WedgeLayout, engine_for};
use crate::dem::{Particles, PhaseTimes, wedge::PLATE};
use crate::runner::thread_pool;
use crate::scene::{HopperScene, Scale, SceneSelection};

/// Arguments of `bench dem`.
#[derive(Debug, Args)]
pub struct BenchDemArgs {
    /// The scene (default: S2 at scale ci).
    #[arg(skip)]
    pub scene: SceneSelection,
    /// Also run LAMMPS (needs the venv of lammps_inputs/install_lammps.sh; folder from
    /// HOPPER_FIT_LAMMPS_VENV, default ./.venv-lammps, made absolute).
    #[arg(long)]
    pub against_lammps: bool,
    /// Only this core count (default: 1 and 2).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Time steps per run.
    #[arg(long, default_value_t = 10_000)]
    pub steps: u64,
    /// Runs of each engine per core count, the two alternating, the best of each reported
    /// (other load on the machine only ever slows a run down).
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Scratch folder for the LAMMPS run (default: a temporary folder).
    #[arg(long)]
    pub workdir: Option<PathBuf>,
    /// Start from the first frame of this `dump custom` file (e.g. a settled bed written by
    /// `simulate`: dumps/static.*.particles.gz) instead of the lattice fill, orifice closed.
    #[arg(long)]
    pub from_dump: Option<PathBuf>,
}

/// One measured configuration.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchRow {
    /// Grains.
    pub particles: usize,
    /// Time steps.
    pub steps: u64,
    /// Cores (threads or MPI ranks).
    pub threads: usize,
    /// Runs of each engine; the rates are the best of them.
    pub repeats: usize,
    /// Native engine throughput.
    pub native_particle_steps_per_s: f64,
    /// LAMMPS throughput (from its loop time), when run.
    pub lammps_particle_steps_per_s: Option<f64>,
    /// native / LAMMPS.
    pub ratio: Option<f64>,
    /// The native run's own counts and where its time went.
    pub native: NativeProfile,
}

/// What the native engine did in a benchmark run, at its end.
#[derive(Debug, Clone, serde::Serialize)]
pub struct NativeProfile {
    /// Verlet-list entries per grain (half list: each pair once).
    pub verlet_entries_per_grain: f64,
    /// Near-list entries per grain: the entries the force pass scans.
    pub near_entries_per_grain: f64,
    /// Touching pairs per grain.
    pub contacts_per_grain: f64,
    /// Verlet-list builds during the run.
    pub rebuilds: u64,
    /// Near-list refreshes during the run (builds included).
    pub near_refreshes: u64,
    /// Wall-clock seconds of each stage of the steps.
    pub phase_seconds: PhaseTimes,
}

/// Runs `bench dem`.
pub fn run(a: BenchDemArgs) -> Result<()> {
    let mut selection = a.scene.clone();
    if selection.is_unset() {
        selection.system = Some("S2".into());
        selection.scale = selection.scale.or(Some(Scale::Ci));
    }
    let scene = selection.resolve(None)?;
    let layout = WedgeLayout::from_scene(&scene)?;
    let particles = match &a.from_dump {
        Some(path) => particles_from_dump(path)?,
        None => layout.fill(&scene),
    };
    let threads: Vec<usize> = a.threads.map_or(vec![1, 2], |t| vec![t]);
    let workdir = match &a.workdir {
        Some(w) => {
            std::fs::create_dir_all(w).with_context(|| format!("creating {}", w.display()))?;
            w.clone()
        }
        None => tempdir()?,
    };
    let mut rows = Vec::new();
    let repeats = a.repeat.max(1);
    for &t in &threads {
        let mut best: Option<(f64, NativeProfile)> = None;
        let mut lammps: Option<f64> = None;
        for _ in 0..repeats {
            let run = native_rate(&scene, &layout, &particles, a.steps, t)?;
            if best.as_ref().is_none_or(|b| run.0 > b.0) {
                best = Some(run);
            }
            if a.against_lammps {
                let l = lammps_rate(&scene, &layout, &particles, a.steps, t, &workdir)?;
                lammps = Some(lammps.map_or(l, |b: f64| b.max(l)));
            }
        }
        let (native, profile) = best.expect("at least one run");
        rows.push(BenchRow {
            particles: particles.len(),
            steps: a.steps,
            threads: t,
            repeats,
            native_particle_steps_per_s: native,
            lammps_particle_steps_per_s: lammps,
            ratio: lammps.map(|l| native / l),
            native: profile,
        });
    }
    if a.workdir.is_none() {
        // Our own scratch folder: the data file and log are of no further use.
        let _ = std::fs::remove_dir_all(&workdir);
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        println!(
            "{}: {} grains, {} steps from {}, orifice closed; best of {} run(s) of each engine",
            scene.name,
            particles.len(),
            a.steps,
            a.from_dump
                .as_ref()
                .map_or("the lattice fill".to_string(), |d| d.display().to_string()),
            repeats
        );
        println!("cores  native (particle-steps/s)  LAMMPS (particle-steps/s)  ratio");
        for r in &rows {
            println!(
                "{:>5}  {:>26.3e}  {:>25}  {:>5}",
                r.threads,
                r.native_particle_steps_per_s,
                r.lammps_particle_steps_per_s
                    .map_or("-".into(), |l| format!("{l:.3e}")),
                r.ratio.map_or("-".into(), |x| format!("{x:.2}"))
            );
        }
        println!(
            "native engine, per grain: list entries, near entries, contacts; builds, refreshes; share of the step"
        );
        for r in &rows {
            let (n, t) = (&r.native, &r.native.phase_seconds);
            let share = |x: f64| 100.0 * x / t.total();
            println!(
                "{:>5}  {:.2} {:.2} {:.2}; {} {}; integrate {:.0} %, neighbour lists {:.0} %, \
                 pairs {:.0} %, walls, gravity and second kick {:.0} %",
                r.threads,
                n.verlet_entries_per_grain,
                n.near_entries_per_grain,
                n.contacts_per_grain,
                n.rebuilds,
                n.near_refreshes,
                share(t.integrate_first),
                share(t.neighbor),
                share(t.pairs),
                share(t.walls_gravity_and_kick)
            );
        }
    }
    Ok(())
}

/// The grains of the first frame of a dump with the deck's columns.
fn particles_from_dump(path: &Path) -> Result<Particles> {
    let frame = crate::io::DumpCustomReader::open(path)?
        .next()
        .with_context(|| format!("{}: no frame", path.display()))??;
    let need = |what: &str| anyhow::anyhow!("{}: the dump has no `{what}` column", path.display());
    let radius = frame.radius.as_ref().ok_or_else(|| need("radius"))?;
    let mass = frame.mass.as_ref().ok_or_else(|| need("mass"))?;
    let vel = frame.vel.as_ref().ok_or_else(|| need("vx"))?;
    let omega: Vec<&Vec<f64>> = ["omegax", "omegay", "omegaz"]
        .iter()
        .map(|c| frame.extra.get(*c).ok_or_else(|| need(c)))
        .collect::<Result<_>>()?;
    let mut p = Particles::default();
    for i in 0..frame.len() {
        p.push(frame.id[i], frame.pos[i], vel[i], radius[i], mass[i]);
        p.omega[i] = [omega[0][i], omega[1][i], omega[2][i]];
    }
    Ok(p)
}

fn tempdir() -> Result<PathBuf> {
    let dir = std::env::temp_dir().join(format!("hopper-fit-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    Ok(dir)
}

fn native_rate(
    scene: &HopperScene,
    layout: &WedgeLayout,
    p: &Particles,
    steps: u64,
    threads: usize,
) -> Result<(f64, NativeProfile)> {
    let pool = thread_pool(Some(threads))?;
    pool.install(|| -> Result<(f64, NativeProfile)> {
        let mut e = engine_for(scene, layout, p.clone())?;
        e.set_wall_enabled(PLATE, true);
        // The engine's set-up is not part of the measurement.
        let (rebuilds, refreshes) = (e.rebuilds, e.near_refreshes);
        e.phase_times = PhaseTimes::default();
        let start = Instant::now();
        let mut particle_steps = 0.0;
        for _ in 0..steps {
            particle_steps += e.len() as f64;
            e.step()?;
        }
        let rate = particle_steps / start.elapsed().as_secs_f64();
        let per_grain = |x: usize| x as f64 / e.len().max(1) as f64;
        let profile = NativeProfile {
            verlet_entries_per_grain: per_grain(e.neighbor_entries()),
            near_entries_per_grain: per_grain(e.near_entries()),
            contacts_per_grain: per_grain(e.contacts().len()),
            rebuilds: e.rebuilds - rebuilds,
            near_refreshes: e.near_refreshes - refreshes,
            phase_seconds: e.phase_times,
        };
        Ok((rate, profile))
    })
}

fn lammps_rate(
    scene: &HopperScene,
    layout: &WedgeLayout,
    p: &Particles,
    steps: u64,
    cores: usize,
    dir: &Path,
) -> Result<f64> {
    let lammps = crate::runner::Lammps::locate(None)?;
    crate::dem::write_data_file(
        &dir.join("bench.data"),
        "hopper-fit bench: native lattice fill",
        layout.domain.lo,
        layout.domain.hi,
        p,
    )?;
    std::fs::write(dir.join("bench.in"), deck(scene, layout, steps))?;
    let mut cmd = lammps.command(cores as u32);
    let out = cmd
        .args([
            "-in",
            "bench.in",
            "-log",
            "log.lammps",
            "-nocite",
            "-screen",
            "none",
        ])
        .current_dir(dir)
        .output()
        .with_context(|| format!("running {}", lammps.lmp().display()))?;
    let log = std::fs::read_to_string(dir.join("log.lammps")).unwrap_or_default();
    if !out.status.success() {
        bail!(
            "LAMMPS failed ({}): {}\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr),
            log.lines().rev().take(10).collect::<Vec<_>>().join("\n")
        );
    }
    parse_loop_rate(&log)
        .with_context(|| format!("{}/log.lammps: no `Loop time` line", dir.display()))
}

/// Particle-steps per second from `Loop time of T on P procs for S steps with N atoms`.
fn parse_loop_rate(log: &str) -> Option<f64> {
    let line = log.lines().rev().find(|l| l.starts_with("Loop time of"))?;
    let w: Vec<&str> = line.split_whitespace().collect();
    let t: f64 = w.get(3)?.parse().ok()?;
    let steps: f64 = w.get(8)?.parse().ok()?;
    let atoms: f64 = w.get(11)?.parse().ok()?;
    Some(steps * atoms / t)
}

/// The physics of `lammps_inputs/wedge.in` (phase 0), reading the bench data file.
fn deck(scene: &HopperScene, layout: &WedgeLayout, steps: u64) -> String {
    let c = &scene.contact;
    let w = &scene.wall;
    let (ca, sa) = (layout.cos_a, layout.sin_a);
    format!(
        "units cgs\natom_style sphere\ndimension 3\nboundary f p f\nnewton off\natom_modify map array\n\
         comm_modify vel yes\nread_data bench.data\n\
         pair_style gran/hooke/history {kn} NULL {gn} 0.0 {mu} 0\npair_coeff * *\n\
         neighbor {skin} bin\nneigh_modify delay 0 every 1 check yes\ntimestep {dt}\n\
         region wall_left plane 0.0 0.0 0.0 {ca} 0.0 {sa} side in units box\n\
         region wall_right plane 0.0 0.0 0.0 {mca} 0.0 {sa} side in units box\n\
         region plate plane 0.0 0.0 {ze} 0.0 0.0 1.0 side in units box\n\
         fix wall_l all wall/gran/region hooke {kw} NULL {gw} 0.0 0.0 0 region wall_left\n\
         fix wall_r all wall/gran/region hooke {kw} NULL {gw} 0.0 0.0 0 region wall_right\n\
         fix orifice all wall/gran/region hooke {kw} NULL {gw} 0.0 0.0 0 region plate\n\
         variable rxz atom sqrt(x*x+z*z)\nvariable gx atom -mass*{g}*x/v_rxz\nvariable gz atom -mass*{g}*z/v_rxz\n\
         fix gravity all addforce v_gx 0.0 v_gz\nfix integrate all nve/sphere\n\
         thermo 1000\nrun {steps}\n",
        kn = c.kn,
        gn = c.gamma_n,
        mu = c.mu_p,
        skin = 0.2 * scene.particles.d_p,
        dt = scene.dt,
        mca = -ca,
        ze = layout.z_exit,
        kw = w.kn,
        gw = w.gamma_n,
        g = scene.g,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loop_time_line_gives_particle_steps_per_second() {
        let log =
            "x\nLoop time of 2.5 on 1 procs for 10000 steps with 5000 atoms\n\nPerformance: ...";
        assert_eq!(parse_loop_rate(log), Some(2.0e7));
        assert_eq!(parse_loop_rate("no loop"), None);
    }
}
