//! One native wedge run into a run folder, laid out as a LAMMPS run of the deck is:
//! `scene.toml`, `count.txt`, `dumps/*.gz` and the run's `summary.json`, with a restart file
//! (`restart.msgpack`) while it runs. The command line's `simulate`, the speed-against-error
//! sweep and the study runner all run scenes through here.

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use anyhow::{Context, Result};

use super::restart::{RESTART_FILE_NAME, RestartFile, RestartPolicy};
use super::{DumpSink, Progress, WedgeRun, WedgeSummary};
use crate::scene::HopperScene;

/// Wall-clock time between two restart files of [`simulate`] (a file is also written when a
/// run is stopped).
pub const DEFAULT_RESTART_EVERY: Duration = Duration::from_secs(600);

/// Runs `scene` (the whole Sec. III protocol) into the folder `out`, which must exist, on the
/// threads of `pool`: writes `scene.toml`, the dumps and `count.txt` (through [`DumpSink`])
/// and `summary.json`. `stop` ends the run early between steps with complete files
/// (`WedgeSummary::interrupted`) and a restart file that [`resume`] continues; while it
/// runs, the restart file is renewed every [`DEFAULT_RESTART_EVERY`], and it is removed at
/// the end. `on_progress` is called every 1000 steps. The trajectory does not depend on the
/// pool's size.
pub fn simulate(
    scene: &HopperScene,
    out: &Path,
    pool: &rayon::ThreadPool,
    stop: &AtomicBool,
    on_progress: &mut (dyn FnMut(&Progress) + Send),
) -> Result<WedgeSummary> {
    simulate_with_restarts(scene, out, pool, stop, on_progress, DEFAULT_RESTART_EVERY)
}

/// [`simulate`] with restart files `restart_every` apart.
pub fn simulate_with_restarts(
    scene: &HopperScene,
    out: &Path,
    pool: &rayon::ThreadPool,
    stop: &AtomicBool,
    on_progress: &mut (dyn FnMut(&Progress) + Send),
    restart_every: Duration,
) -> Result<WedgeSummary> {
    std::fs::write(out.join("scene.toml"), toml::to_string(scene)?)
        .with_context(|| format!("writing {}/scene.toml", out.display()))?;
    let mut sink = DumpSink::create(out)?;
    let policy = restart_policy(out, restart_every);
    let summary = pool.install(|| -> Result<_> {
        let run = WedgeRun::new(scene, &mut sink, stop, on_progress)?.with_restart(policy);
        Ok(run.run()?)
    })?;
    write_summary(out, &summary)?;
    Ok(summary)
}

/// Continues the run in folder `out` from its restart file, as [`simulate`] would have run
/// it without a stop: the remaining steps are bitwise the ones of an uninterrupted run (with
/// the same version of hopper-fit), the dumps and `count.txt` continue where the file was
/// written, and `summary.json` covers the whole run (wall time of all its sittings).
pub fn resume(
    out: &Path,
    pool: &rayon::ThreadPool,
    stop: &AtomicBool,
    on_progress: &mut (dyn FnMut(&Progress) + Send),
    restart_every: Duration,
) -> Result<WedgeSummary> {
    let path = out.join(RESTART_FILE_NAME);
    let restart = RestartFile::read(&path)?;
    let mut sink = DumpSink::resume(out, restart.engine.step)?;
    let policy = restart_policy(out, restart_every);
    let summary = pool.install(|| -> Result<_> {
        let run = WedgeRun::resume(restart, &mut sink, stop, on_progress)?.with_restart(policy);
        Ok(run.run()?)
    })?;
    write_summary(out, &summary)?;
    Ok(summary)
}

/// True when `out` holds a run that can be continued with [`resume`].
pub fn can_resume(out: &Path) -> bool {
    out.join(RESTART_FILE_NAME).is_file()
}

fn restart_policy(out: &Path, every: Duration) -> RestartPolicy {
    RestartPolicy {
        path: out.join(RESTART_FILE_NAME),
        every,
    }
}

fn write_summary(out: &Path, summary: &WedgeSummary) -> Result<()> {
    std::fs::write(
        out.join("summary.json"),
        serde_json::to_string_pretty(summary)?,
    )
    .with_context(|| format!("writing {}/summary.json", out.display()))
}
