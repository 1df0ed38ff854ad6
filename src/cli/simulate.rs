//! `hopper-fit simulate`: runs a wedge scene on the native DEM and writes a run folder
//! (scene.toml, count.txt, dumps/*.gz in the deck's layout, summary.json); with `--chute
//! --angle NU` the inclined plane (scene.toml, dumps/chute.*.particles.gz, profile.txt as the
//! chute deck writes them, summary.json, and the mu(I) points read back from profile.txt).

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use super::SceneArgs;
use super::analyze::AnalyzeArgs;
use crate::dem::{ChuteRun, Progress};
use crate::runner::{ctrl_c_flag, thread_pool};

/// Arguments of `simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The scene.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Output folder (must be empty or absent unless --force).
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite a non-empty output folder.
    #[arg(long)]
    pub force: bool,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Analyse the run when it ends (as `hopper-fit --dumps OUT/dumps/*`), into OUT/analysis.
    #[arg(long)]
    pub analyze: bool,
    /// The inclined plane (rough base, periodic x and y) instead of the wedge.
    #[arg(long, conflicts_with_all = ["system", "scene", "analyze"])]
    pub chute: bool,
    /// Inclination nu of the chute in degrees (paper: 19.5 to 24).
    #[arg(long, requires = "chute")]
    pub angle: Option<f64>,
    /// Continue the stopped run in --out from its restart file (OUT/restart.msgpack) instead
    /// of starting one: the scene is the one saved there, and the steps that follow are the
    /// ones the run would have taken without the stop.
    #[arg(long, conflicts_with_all = ["chute", "force"])]
    pub resume: bool,
    /// Minutes of wall time between two restart files of a wedge run (one is also written on
    /// Ctrl-C; the file is removed when the run completes); 0: only on Ctrl-C.
    #[arg(long, default_value_t = 10.0)]
    pub restart_minutes: f64,
}

/// Refuses a non-empty folder unless `force`.
pub(crate) fn prepare_out_dir(out: &Path, force: bool) -> Result<()> {
    if !force && crate::dem::can_resume(out) {
        bail!(
            "{} holds a stopped run ({}): continue it with `hopper-fit simulate --out {} \
             --resume`, or pass --force to start over",
            out.display(),
            crate::dem::RESTART_FILE_NAME,
            out.display()
        );
    }
    if out.exists() {
        let non_empty = std::fs::read_dir(out)
            .with_context(|| format!("reading {}", out.display()))?
            .next()
            .is_some();
        if non_empty && !force {
            bail!(
                "{} is not empty: choose another --out or pass --force",
                out.display()
            );
        }
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))
}

/// The progress bar of a run (steps done of the expected total), hidden with `--quiet`.
fn step_bar(quiet: bool) -> Result<ProgressBar> {
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1)
    };
    bar.set_style(ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} steps  {msg}",
    )?);
    Ok(bar)
}

/// `simulate --chute`: the inclined plane on the native engine.
fn run_chute(a: SimulateArgs) -> Result<()> {
    let scene = super::deck::chute_scene(&a.scene, a.angle)?;
    prepare_out_dir(&a.out, a.force)?;
    std::fs::write(a.out.join("scene.toml"), toml::to_string(&scene)?)
        .with_context(|| format!("writing {}/scene.toml", a.out.display()))?;
    let stop = ctrl_c_flag()?;
    let pool = thread_pool(a.threads)?;
    let bar = step_bar(a.quiet)?;
    let dt = scene.dt;
    let mut on_progress = |step: u64, total: u64, rate: f64| {
        bar.set_length(total);
        bar.set_position(step);
        bar.set_message(format!(
            "t = {:.4} s  {rate:.2e} particle-steps/s",
            step as f64 * dt
        ));
    };
    let summary = pool.install(|| -> Result<_> {
        let run = ChuteRun::new(&scene, Some(&a.out), &stop, &mut on_progress)?;
        Ok(run.run()?)
    })?;
    bar.finish_and_clear();
    std::fs::write(
        a.out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?,
    )
    .with_context(|| format!("writing {}/summary.json", a.out.display()))?;
    println!(
        "{}: {} steps ({:.4} s simulated) in {:.1} s wall, {:.3e} particle-steps/s; \
         {} flowing grains on {} base grains, mean v_x = {:.3} cm/s; {} frames in {}",
        scene.name,
        summary.steps,
        summary.time,
        summary.wall_seconds,
        summary.particle_steps / summary.wall_seconds,
        summary.n_flow,
        summary.n_base,
        summary.mean_vx,
        summary.frames,
        a.out.display()
    );
    if summary.interrupted {
        println!("interrupted: the files written so far are complete");
        return Ok(());
    }
    // The same path as for a LAMMPS chute run: profile.txt -> depth bins -> mu(I) points.
    let points = crate::analysis::chute::chute_points(&scene, &a.out.join("profile.txt"))?;
    println!("z (cm)     I          mu         phi");
    for p in &points {
        println!("{:<10.4} {:<10.4e} {:<10.4} {:.4}", p.z, p.i, p.mu, p.phi);
    }
    Ok(())
}

/// Runs `simulate`.
pub fn run(a: SimulateArgs) -> Result<()> {
    if a.chute {
        return run_chute(a);
    }
    if !(a.restart_minutes >= 0.0 && a.restart_minutes.is_finite()) {
        bail!(
            "--restart-minutes {}: expected a number of minutes >= 0",
            a.restart_minutes
        );
    }
    let every = if a.restart_minutes > 0.0 {
        Duration::from_secs_f64(a.restart_minutes * 60.0)
    } else {
        Duration::MAX
    };
    if a.resume {
        if a.scene.selection() != crate::scene::SceneSelection::default() {
            bail!("--resume takes the scene saved in the restart file: drop the scene options");
        }
        if !crate::dem::can_resume(&a.out) {
            bail!(
                "{}: no {} to continue from (a run writes it every --restart-minutes and when \
                 stopped with Ctrl-C, and removes it when it completes)",
                a.out.display(),
                crate::dem::RESTART_FILE_NAME
            );
        }
    } else {
        prepare_out_dir(&a.out, a.force)?;
    }
    let stop = ctrl_c_flag()?;
    let pool = thread_pool(a.threads)?;
    let bar = step_bar(a.quiet)?;
    let mut on_progress = |p: &Progress| {
        bar.set_length(p.estimated_steps.max(p.step));
        bar.set_position(p.step);
        bar.set_message(p.message());
    };
    let summary = if a.resume {
        crate::dem::resume(&a.out, &pool, &stop, &mut on_progress, every)?
    } else {
        let scene = a.scene.resolve(None)?;
        crate::dem::simulate_with_restarts(&scene, &a.out, &pool, &stop, &mut on_progress, every)?
    };
    let scene = crate::scene::HopperScene::load(&a.out.join("scene.toml"))?;
    bar.finish_and_clear();
    println!(
        "{}: {} steps ({:.4} s simulated) in {:.1} s wall, {:.3e} particle-steps/s; \
         {} grains after the cut, {} left during collection, mdot = {:.3} g/s; {} frames in {}",
        scene.name,
        summary.steps,
        summary.time,
        summary.wall_seconds,
        summary.particle_steps / summary.wall_seconds,
        summary.particles_after_cut,
        summary.exited_during_collection,
        summary.mass_flow_rate,
        summary.frames,
        a.out.display()
    );
    let (st, wall) = (
        &summary.stage_seconds,
        summary.wall_seconds.max(f64::MIN_POSITIVE),
    );
    let share = |s: f64| 100.0 * s / wall;
    println!(
        "  where the wall time went: pair forces {:.0} %, neighbour lists {:.0} %, walls, \
         gravity and second kick {:.0} %, first kick and drift {:.0} %, the protocol \
         (finding the grains to delete, counts, frames) {:.0} %",
        share(st.pairs),
        share(st.neighbor),
        share(st.walls_gravity_and_kick),
        share(st.integrate_first),
        share(wall - st.total()),
    );
    if summary.interrupted {
        println!(
            "interrupted: the files written so far are complete; continue with \
             `hopper-fit simulate --out {} --resume`",
            a.out.display()
        );
        return Ok(());
    }
    if a.analyze {
        // `hopper-fit --dumps OUT/dumps --out OUT/analysis`, as run_folder_analysis does.
        super::analyze::run(AnalyzeArgs {
            dumps: vec![a.out.join("dumps").display().to_string()],
            out: a.out.join("analysis"),
            force: a.force,
            quiet: a.quiet,
            figures: "png,svg".into(),
            ..Default::default()
        })?;
    }
    Ok(())
}
