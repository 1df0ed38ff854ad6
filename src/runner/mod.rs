//! Runs a study on this machine: the job folders that `hopper-fit deck --all` writes
//! (`<study>/<system>/<seed>/`, listed in `jobs.txt`), N at a time, on the native engine or
//! on the local LAMMPS, each followed by its analysis in the job's own `analysis/` folder
//! (what `hopper-fit table2 --runs <study>` and `plot --runs` read, so that the dumps may be
//! deleted and only the analyses travel).
//!
//! Resumable: a job is finished when its folder holds `done.json` (written last, after the run
//! and its analysis succeeded) and is then skipped; a job folder without it is cleaned of
//! the run's own outputs (`dumps/`, `count.txt`, `log.lammps`, `summary.json`, `analysis/`,
//! `run.log`) and run again from the start, so an interrupted run (Ctrl-C, a killed job, a
//! machine that went down) restarts cleanly. Nothing else in a job folder is touched: the
//! deck, `params.in`, `scene.toml` and `fill.data` are the job's inputs.
//!
//! A failed job leaves its output in `run.log` in its folder and no `done.json`; the other
//! jobs go on, and the report names every failure with its log.

pub mod lammps;
mod threads;

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};

pub use lammps::Lammps;
pub use threads::{ctrl_c_flag, thread_pool};

use crate::analysis::AnalysisOptions;
use crate::analysis::{RunOptions, analyse_runs, discover, output};
use crate::dem;
use crate::scene::HopperScene;

/// The file that marks a finished job.
pub const DONE_FILE: &str = "done.json";
/// The file a job's output and errors go to.
pub const LOG_FILE: &str = "run.log";
/// What a run writes into its job folder, removed before a job is run again.
pub const RUN_OUTPUTS: [&str; 7] = [
    "dumps",
    crate::dem::RESTART_FILE_NAME,
    "count.txt",
    "log.lammps",
    "summary.json",
    crate::analysis::RUN_ANALYSIS_DIR,
    LOG_FILE,
];

/// The engine that runs the jobs.
#[derive(Debug, Clone)]
pub enum Engine {
    /// The native DEM, one worker thread per job.
    Native,
    /// LAMMPS (`lmp -in wedge.in` in the job folder), on `ranks` MPI ranks per job.
    Lammps {
        /// The installation.
        lammps: Lammps,
        /// MPI ranks per job (1: no mpirun).
        ranks: u32,
    },
}

impl Engine {
    /// `native` or `lammps`.
    pub fn name(&self) -> &'static str {
        match self {
            Engine::Native => "native",
            Engine::Lammps { .. } => "lammps",
        }
    }
}

/// How a study is run.
#[derive(Debug, Clone)]
pub struct RunnerOptions {
    /// The engine.
    pub engine: Engine,
    /// Jobs at once (at least 1).
    pub parallel: usize,
    /// Analyse each run into its `analysis/` folder when it ends.
    pub analyse: bool,
    /// Delete a run's `dumps/` once its analysis is written.
    pub delete_dumps: bool,
    /// Show the progress bar over jobs.
    pub progress: bool,
}

/// What `done.json` holds.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct JobDone {
    /// The engine that ran the job.
    pub engine: String,
    /// Wall time of the run (s), analysis excluded.
    pub run_wall_s: f64,
    /// Whether `analysis/` was written.
    pub analysed: bool,
}

/// How one job ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Finished in an earlier call (its `done.json` was there).
    Skipped,
    /// Run (and analysed) now.
    Done(JobDone),
    /// Failed: the error, and the log with the job's output.
    Failed {
        /// The error, one line.
        error: String,
        /// The job's `run.log`.
        log: PathBuf,
    },
    /// Stopped by the stop flag before it finished; it runs again next time.
    Interrupted,
}

/// One job of the study and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct JobReport {
    /// The job folder, relative to the study folder (`<system>/<seed>`).
    pub dir: PathBuf,
    /// How it ended.
    pub outcome: Outcome,
}

/// The jobs of one call, in `jobs.txt` order.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyReport {
    /// Every job.
    pub jobs: Vec<JobReport>,
}

impl StudyReport {
    /// Jobs that failed.
    pub fn failures(&self) -> impl Iterator<Item = &JobReport> {
        self.jobs
            .iter()
            .filter(|j| matches!(j.outcome, Outcome::Failed { .. }))
    }

    /// Count of jobs with an outcome matching `f`.
    pub fn count(&self, f: impl Fn(&Outcome) -> bool) -> usize {
        self.jobs.iter().filter(|j| f(&j.outcome)).count()
    }
}

/// The job folders of a study, relative to it: the first field of each line of its
/// `jobs.txt`. Refuses a study without one and a listed folder that is missing.
pub fn read_jobs(study: &Path) -> Result<Vec<PathBuf>> {
    let list = study.join("jobs.txt");
    let text = std::fs::read_to_string(&list).with_context(|| {
        format!(
            "reading {} (a study folder as `hopper-fit deck --all --out DIR` writes it)",
            list.display()
        )
    })?;
    let mut jobs = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let Some(dir) = line.split_whitespace().next() else {
            continue;
        };
        let dir = PathBuf::from(dir);
        if dir.is_absolute() || !study.join(&dir).join("scene.toml").is_file() {
            bail!(
                "{}:{}: `{}` is not a job folder of the study (expected a folder below {} \
                 holding scene.toml)",
                list.display(),
                i + 1,
                dir.display(),
                study.display()
            );
        }
        jobs.push(dir);
    }
    if jobs.is_empty() {
        bail!("{}: no jobs listed", list.display());
    }
    Ok(jobs)
}

/// Whether a job folder holds a finished run.
pub fn is_done(job: &Path) -> bool {
    job.join(DONE_FILE).is_file()
}

/// Removes what an unfinished run left in its job folder (the [`RUN_OUTPUTS`]).
fn clean(job: &Path) -> Result<()> {
    for name in RUN_OUTPUTS {
        let p = job.join(name);
        if p.is_dir() {
            std::fs::remove_dir_all(&p)
        } else if p.exists() {
            std::fs::remove_file(&p)
        } else {
            continue;
        }
        .with_context(|| format!("removing {} of an unfinished run", p.display()))?;
    }
    Ok(())
}

/// Runs the study's unfinished jobs, `parallel` at a time, and reports each. `stop` (for
/// instance set by Ctrl-C) lets running native jobs end between steps and starts no more;
/// LAMMPS jobs then run to their end.
pub fn run_study(study: &Path, opts: &RunnerOptions, stop: &AtomicBool) -> Result<StudyReport> {
    let jobs = read_jobs(study)?;
    let bar = if opts.progress {
        ProgressBar::new(jobs.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} jobs  {msg}",
    )?);
    let next = AtomicUsize::new(0);
    let reports: Mutex<Vec<Option<Outcome>>> = Mutex::new(vec![None; jobs.len()]);
    let workers = opts.parallel.max(1).min(jobs.len());
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    if i >= jobs.len() {
                        break;
                    }
                    let job = study.join(&jobs[i]);
                    let outcome = if is_done(&job) {
                        Outcome::Skipped
                    } else if stop.load(Ordering::Relaxed) {
                        Outcome::Interrupted
                    } else {
                        bar.set_message(format!("running {}", jobs[i].display()));
                        run_job(&job, opts, stop)
                    };
                    if let Outcome::Failed { error, .. } = &outcome {
                        bar.println(format!("{}: failed: {error}", jobs[i].display()));
                    }
                    bar.inc(1);
                    reports.lock().expect("no worker panicked")[i] = Some(outcome);
                }
            });
        }
    });
    bar.finish_and_clear();
    let outcomes = reports.into_inner().expect("no worker panicked");
    Ok(StudyReport {
        jobs: jobs
            .into_iter()
            .zip(outcomes)
            .map(|(dir, o)| JobReport {
                dir,
                outcome: o.unwrap_or(Outcome::Interrupted),
            })
            .collect(),
    })
}

/// Cleans, runs and analyses one job; writes `done.json` last.
fn run_job(job: &Path, opts: &RunnerOptions, stop: &AtomicBool) -> Outcome {
    let log = job.join(LOG_FILE);
    let failed = |e: anyhow::Error| Outcome::Failed {
        error: format!("{e:#}"),
        log: log.clone(),
    };
    // A native run stopped after its restart file was written continues from it.
    let resume = matches!(opts.engine, Engine::Native) && dem::can_resume(job);
    if !resume {
        if let Err(e) = clean(job) {
            return failed(e);
        }
    }
    let t0 = Instant::now();
    let ran = match &opts.engine {
        Engine::Native => run_native(job, stop, resume),
        Engine::Lammps { lammps, ranks } => run_lammps(job, lammps, *ranks),
    };
    match ran {
        Ok(true) => {}
        Ok(false) => return Outcome::Interrupted,
        // Ctrl-C reaches LAMMPS too, which then exits with an error.
        Err(_) if stop.load(Ordering::Relaxed) => return Outcome::Interrupted,
        Err(e) => {
            append_log(&log, &format!("error: {e:#}\n"));
            return failed(e);
        }
    }
    let done = JobDone {
        engine: opts.engine.name().to_string(),
        run_wall_s: t0.elapsed().as_secs_f64(),
        analysed: opts.analyse,
    };
    if opts.analyse {
        if let Err(e) = analyse_job(job) {
            append_log(&log, &format!("analysis failed: {e:#}\n"));
            return failed(e.context("analysing the run"));
        }
        if opts.delete_dumps {
            if let Err(e) = std::fs::remove_dir_all(job.join("dumps")) {
                return failed(anyhow::Error::new(e).context("deleting the dumps"));
            }
        }
    }
    let written = serde_json::to_string_pretty(&done)
        .map_err(anyhow::Error::from)
        .and_then(|text| Ok(std::fs::write(job.join(DONE_FILE), text)?));
    match written {
        Ok(()) => Outcome::Done(done),
        Err(e) => failed(e.context("writing done.json")),
    }
}

fn append_log(log: &Path, text: &str) {
    if let Ok(mut f) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(log)
    {
        let _ = f.write_all(text.as_bytes());
    }
}

/// The native run of the job's `scene.toml` into its folder, one worker thread, or the
/// continuation of a stopped one from its restart file (`resume`); `Ok(false)` when stopped
/// before the end.
fn run_native(job: &Path, stop: &AtomicBool, resume: bool) -> Result<bool> {
    let scene: HopperScene = HopperScene::load(&job.join("scene.toml"))?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let summary = if resume {
        dem::resume(job, &pool, stop, &mut |_| {}, dem::DEFAULT_RESTART_EVERY)?
    } else {
        dem::simulate(&scene, job, &pool, stop, &mut |_| {})?
    };
    append_log(
        &job.join(LOG_FILE),
        &format!(
            "{}: {} steps in {:.1} s wall, {} grains after the cut, mdot {:.3} g/s\n",
            scene.name,
            summary.steps,
            summary.wall_seconds,
            summary.particles_after_cut,
            summary.mass_flow_rate
        ),
    );
    Ok(!summary.interrupted)
}

/// `lmp -in wedge.in` in the job folder (with `-var fill_from data` when the deck folder
/// holds the native fill), its screen output into `run.log`.
fn run_lammps(job: &Path, lammps: &Lammps, ranks: u32) -> Result<bool> {
    let log = std::fs::File::create(job.join(LOG_FILE))
        .with_context(|| format!("creating {}", job.join(LOG_FILE).display()))?;
    let mut cmd = lammps.command(ranks);
    cmd.args(["-in", "wedge.in", "-log", "log.lammps", "-nocite"]);
    if job.join("fill.data").is_file() {
        cmd.args(["-var", "fill_from", "data"]);
    }
    let status = cmd
        .current_dir(job)
        .stdout(log.try_clone()?)
        .stderr(log)
        .status()
        .with_context(|| format!("starting {}", lammps.lmp().display()))?;
    if !status.success() {
        bail!(
            "LAMMPS exited with {status} (its output: {})",
            job.join(LOG_FILE).display()
        );
    }
    Ok(true)
}

/// The job's analysis into `<job>/analysis` (no figures), as `hopper-fit --dumps
/// <job>/dumps --out <job>/analysis --figures none` writes it.
fn analyse_job(job: &Path) -> Result<()> {
    let runs = discover(&[job.join("dumps").display().to_string()])?;
    let scene = HopperScene::load(&job.join("scene.toml"))?;
    let out = job.join(crate::analysis::RUN_ANALYSIS_DIR);
    output::check_writable(&out, &scene, false)?;
    let opts = RunOptions {
        analysis: AnalysisOptions::default(),
        threads: 1,
        progress: false,
    };
    let analysis = analyse_runs(&runs, &scene, &opts)?;
    output::write(&analysis, &scene, &out)
}
