//! One run through the coarse-graining in one pass: its frames streamed once into time blocks
//! (only the columns the analysis uses parsed), the steady-flow and static windows found from
//! the particle count (the count file when there is one, else the frames), and the blocks
//! inside them averaged.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};

use super::discover::RunFiles;
use super::{AnalysisOptions, RunAnalysis, RunAnalyzer};
use crate::cg::{CgFields, StressSource};
use crate::fit::discharge::{CountSeries, MassFlowRate, SteadyWindow};
use crate::frame::ContactFrame;
use crate::io::{
    AveFile, ContactColumns, DumpCustomReader, DumpLocalReader, ReadError, read_ave,
    read_log_settings,
};
use crate::scene::HopperScene;

/// How a run is read (default: the default analysis, all cores, no progress bars).
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Options of the coarse-graining and windows (apex, window rule, ...); the stress source
    /// is replaced by what the run's files support.
    pub analysis: AnalysisOptions,
    /// Parsing threads (0: all cores).
    pub threads: usize,
    /// Show progress bars.
    pub progress: bool,
}

/// What one run gives.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The run's folder.
    pub dir: PathBuf,
    /// N(t) and M(t) used for the flow rate (the count file when there is one, else the frames).
    pub count: CountSeries,
    /// Where N(t) came from (a file name, or "frames").
    pub count_source: String,
    /// The steady discharge window and the mass flow rate in it, if the run flows.
    pub flow: Option<(SteadyWindow, MassFlowRate)>,
    /// Radial profile over the frames of the flow window (fields not yet derived).
    pub flow_profile: Option<CgFields>,
    /// The same over each time block of the window (for the errors of a single run).
    pub flow_profile_blocks: Vec<CgFields>,
    /// 2-D map over the same frames.
    pub flow_map: Option<CgFields>,
    /// The map over each map block of the window.
    pub flow_map_blocks: Vec<CgFields>,
    /// Static-bed window (constant particle count after the flow), its radial profile and
    /// that profile over each time block of the window.
    pub static_bed: Option<(SteadyWindow, CgFields, Vec<CgFields>)>,
    /// Frames accumulated: flowing, static.
    pub frames_used: (u64, u64),
    /// Where the contact stress came from.
    pub stress_source: StressSource,
    /// Non-fatal problems (for instance a truncated last frame).
    pub warnings: Vec<String>,
}

/// The contact-stress source the data supports: contact dumps if any; else LAMMPS per-atom
/// stress columns `<prefix>[1]..<prefix>[6]`; else none (streaming stress only).
fn stress_source(files: &RunFiles, columns: &[String]) -> StressSource {
    if !files.contacts.is_empty() {
        return StressSource::Contacts;
    }
    for c in columns {
        if let Some(prefix) = c.strip_suffix("[1]") {
            if (2..=6).all(|k| columns.iter().any(|x| *x == format!("{prefix}[{k}]"))) {
                return StressSource::PerAtom {
                    prefix: prefix.to_string(),
                };
            }
        }
    }
    StressSource::None
}

/// The columns the coarse-graining reads besides `id` and the positions (which the reader
/// always parses): radius or diameter, mass, velocity and, with per-atom stress, the four of
/// its six columns that enter the plane stress, where the dump has them. The others (type,
/// angular velocity, forces, the stress's xy and yz, a per-atom stress the contact dumps make
/// unneeded) are skipped, not parsed.
fn analysed_columns(columns: &[String], source: &StressSource) -> Vec<String> {
    let stress = source.per_atom_columns();
    columns
        .iter()
        .filter(|c| {
            ["radius", "diameter", "mass", "vx", "vy", "vz"].contains(&c.as_str())
                || stress.contains(c)
        })
        .cloned()
        .collect()
}

/// Refuses a run whose log says it ran in other units or with another time step than the
/// scene's: its frames would be binned in the wrong length unit, or the times computed from
/// the timesteps (and so mdot) scaled by the ratio of the time steps, without any error.
fn check_log(log: &Path, scene: &HopperScene) -> Result<()> {
    let settings = read_log_settings(log)?;
    if let Some(units) = settings.units.filter(|u| u.value != "cgs") {
        bail!(
            "{}:{}: the run uses `units {}`; the analysis reads lengths in cm, masses in g and \
             times in s (`units cgs`, the units of the scenes and the decks)",
            log.display(),
            units.line,
            units.value
        );
    }
    if let Some(dt) = settings.timestep {
        let same = (dt.value / scene.dt - 1.0).abs() <= 1e-6;
        if !same {
            bail!(
                "{}:{}: the run's timestep is {} s but the scene's dt is {} s: the frames' times \
                 and the mass flow rate would be off by a factor {:.4}; give the scene the \
                 run's time step (--dt {}) or use the run's own scene.toml",
                log.display(),
                dt.line,
                dt.value,
                scene.dt,
                scene.dt / dt.value,
                dt.value
            );
        }
    }
    Ok(())
}

/// The contact columns of a `dump local` file: the decks' `c_cp`/`c_cf` layout or the native
/// DEM's `id1 id2 dx dy dz fx fy fz`.
fn contact_spec(columns: &[String], file: &str) -> Result<ContactColumns> {
    let has = |n: &str| columns.iter().any(|c| c == n);
    for spec in [ContactColumns::default(), ContactColumns::native()] {
        if has(&spec.id_i) && has(&spec.id_j) {
            return Ok(spec);
        }
    }
    bail!(
        "{file}: dump local columns `{}` are neither the decks' layout (c_cp[1] c_cp[2] c_cf[1..10]) \
         nor the native one (id1 id2 dx dy dz fx fy fz)",
        columns.join(" ")
    )
}

/// N(t) from a `fix ave/time` count file: time from a column named like `v_t`/`time` or the
/// timestep x dt; the count from a column with `hopper` in its name, else one with `n`,
/// `count` or `atoms`.
fn count_from_file(path: &PathBuf, dt: f64, mean_mass: f64) -> Result<CountSeries> {
    let AveFile::Series(s) = read_ave(path)? else {
        bail!(
            "{}: expected a scalar `fix ave/time` file (one row per output)",
            path.display()
        );
    };
    let lower: Vec<String> = s.columns.iter().map(|c| c.to_ascii_lowercase()).collect();
    let find = |pred: &dyn Fn(&str) -> bool| lower.iter().position(|c| pred(c));
    let n_col = find(&|c| c.contains("hopper"))
        .or_else(|| find(&|c| c.contains("count") || c.contains("atoms") || c.starts_with("v_n")))
        .with_context(|| {
            format!(
                "{}: no particle-count column among `{}` (expected a name with hopper, count, atoms or v_n)",
                path.display(),
                s.columns.join(" ")
            )
        })?;
    let t: Vec<f64> = match find(&|c| c == "v_t" || c == "time" || c == "v_time") {
        Some(k) => s.data[k].clone(),
        None => s.timesteps.iter().map(|&ts| ts as f64 * dt).collect(),
    };
    let n = s.data[n_col].clone();
    let mass = n.iter().map(|n| n * mean_mass).collect();
    CountSeries::new(t, n, mass).with_context(|| format!("{}", path.display()))
}

fn bar(progress: bool, len: Option<u64>, what: &str) -> ProgressBar {
    if !progress {
        return ProgressBar::hidden();
    }
    let pb = match len {
        Some(n) => ProgressBar::new(n).with_style(
            ProgressStyle::with_template(
                "{msg:>14} [{bar:30}] {pos}/{len} frames {per_sec} ETA {eta}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        ),
        None => ProgressBar::new_spinner().with_style(
            ProgressStyle::with_template("{msg:>14} {spinner} {pos} frames {per_sec}")
                .expect("valid template"),
        ),
    };
    pb.set_message(what.to_string());
    pb
}

fn paths(p: &[PathBuf]) -> Vec<String> {
    p.iter().map(|p| p.to_string_lossy().into_owned()).collect()
}

/// Analyses one run in one streaming pass: every frame goes into `RunAnalyzer` (time
/// blocks of bounded number), which afterwards detects the steady and static windows from the
/// count file when there is one, else from the frames, and averages the blocks inside them.
/// A truncated last frame is reported as a warning; the frames before it are used.
pub fn analyse_run(files: &RunFiles, scene: &HopperScene, opts: &RunOptions) -> Result<RunResult> {
    if let Some(log) = &files.log {
        check_log(log, scene)?;
    }
    let mut warnings = Vec::new();
    let reader = DumpCustomReader::open_many(&paths(&files.particles))?.threads(opts.threads);
    let source = stress_source(files, reader.columns());
    // A stream's columns are known only at its first frame: it is parsed whole.
    let reader = if reader.columns().is_empty() {
        reader
    } else {
        let columns = analysed_columns(reader.columns(), &source);
        reader.only_columns(&columns)
    };
    if source == StressSource::None {
        warnings.push(
            "no contact dumps (`dump local`) and no per-atom stress columns (`compute \
             stress/atom` dumped as c_ID[1..6]): the stress is the streaming part alone \
             (Eq. 23), without the contact part (Eq. 24) that carries nearly all of it in a \
             dense flow, so k, the mu(I) fit, the exit stress and the theory comparisons do \
             not describe this flow"
                .to_string(),
        );
    }
    let mut analyzer = RunAnalyzer::new(
        scene,
        AnalysisOptions {
            stress: source.clone(),
            ..opts.analysis.clone()
        },
    )
    .binnings_in_parallel(opts.threads != 1);
    // A count file gives the windows before the frames are read: only the frames inside them
    // are coarse-grained (the same averages, to the bit).
    let count = files
        .count
        .as_ref()
        .map(|p| count_from_file(p, scene.dt, scene.particles.mean_mass()))
        .transpose()?;
    if let Some(series) = &count {
        if let Ok(windows) = analyzer.windows(series) {
            analyzer = analyzer.only_inside(windows);
        }
    }
    let mut contacts = if files.contacts.is_empty() {
        None
    } else {
        let reader = DumpLocalReader::open_many(&paths(&files.contacts))?.threads(opts.threads);
        Some(reader.peekable())
    };
    let mut spec: Option<ContactColumns> = None;
    let pb = bar(opts.progress, None, "coarse-graining");
    for frame in reader {
        let frame = match frame {
            Ok(f) => f,
            Err(e) if e.is_truncation() => {
                warnings.push(format!("{e} (the frames before it are used)"));
                break;
            }
            Err(e) => return Err(e.into()),
        };
        let contact_frame: Option<ContactFrame> = match contacts.as_mut() {
            None => None,
            Some(it) => Some(next_contacts(it, frame.timestep, &mut spec)?),
        };
        analyzer.add_frame(&frame, contact_frame.as_ref())?;
        pb.inc(1);
    }
    pb.finish_and_clear();
    let count_source = match &files.count {
        Some(p) => p.display().to_string(),
        None => {
            warnings.push(
                "no particle count file (`fix ave/time` of N(t), the decks' count.txt): the \
                 steady window and the mass flow rate come from the atom counts of the dumped \
                 frames alone, which are coarser"
                    .to_string(),
            );
            "frames".to_string()
        }
    };
    let run = analyzer
        .finish_with_series(count)
        .with_context(|| format!("{}: analysing the run", files.dir.display()))?;
    Ok(RunResult::from_analysis(
        files.dir.clone(),
        run,
        count_source,
        source,
        warnings,
    ))
}

impl RunResult {
    /// Drops the per-block fields, which only a system of one run needs (for its error bars):
    /// with many seeds they would hold up to `MAP_MAX_BLOCKS` maps per run in memory.
    pub fn drop_blocks(&mut self) {
        self.flow_profile_blocks = Vec::new();
        self.flow_map_blocks = Vec::new();
        if let Some((_, _, b)) = &mut self.static_bed {
            *b = Vec::new();
        }
    }

    /// A run's result from what `RunAnalyzer` measured on it (the frames may come from
    /// files, as in [`analyse_run`], or from memory).
    pub fn from_analysis(
        dir: PathBuf,
        run: RunAnalysis,
        count_source: String,
        stress_source: StressSource,
        warnings: Vec<String>,
    ) -> Self {
        let static_frames = run.static_bed.as_ref().map_or(0, |s| s.frames_used);
        Self {
            dir,
            count: run.series,
            count_source,
            flow: Some((run.steady_window, run.mdot)),
            flow_profile: Some(run.profile),
            flow_profile_blocks: run.profile_blocks,
            flow_map: run.map,
            flow_map_blocks: run.map_blocks,
            static_bed: run
                .static_bed
                .map(|s| (s.window, s.profile, s.profile_blocks)),
            frames_used: (run.frames_used, static_frames),
            stress_source,
            warnings,
        }
    }
}

/// The contact frame of `timestep`, skipping earlier ones; an error when it is missing.
fn next_contacts(
    it: &mut std::iter::Peekable<DumpLocalReader>,
    timestep: u64,
    spec: &mut Option<ContactColumns>,
) -> Result<ContactFrame> {
    loop {
        let Some(next) = it.peek() else {
            bail!("no `dump local` frame for timestep {timestep}: the contact dumps end earlier");
        };
        let ts = match next {
            Ok(f) => f.timestep,
            Err(_) => {
                let e: ReadError = it.next().expect("peeked").expect_err("peeked an error");
                return Err(e.into());
            }
        };
        if ts < timestep {
            it.next();
            continue;
        }
        if ts > timestep {
            bail!("no `dump local` frame for timestep {timestep} (the next one is {ts})");
        }
        let f = it.next().expect("peeked").expect("peeked Ok");
        if spec.is_none() {
            *spec = Some(contact_spec(&f.columns, &f.file.display().to_string())?);
        }
        return Ok(f.contacts(spec.as_ref().expect("set above"))?);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: &[&str]) -> Vec<String> {
        n.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn the_analysis_parses_only_the_columns_it_uses() {
        let lammps = names(&[
            "id", "type", "radius", "mass", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay",
            "omegaz", "c_sa[1]", "c_sa[2]", "c_sa[3]", "c_sa[4]", "c_sa[5]", "c_sa[6]",
        ]);
        let with_contacts = analysed_columns(&lammps, &StressSource::Contacts);
        assert_eq!(with_contacts, names(&["radius", "mass", "vx", "vy", "vz"]));
        let per_atom = StressSource::PerAtom {
            prefix: "c_sa".into(),
        };
        let mut want = names(&["radius", "mass", "vx", "vy", "vz"]);
        want.extend([1, 2, 3, 5].map(|k| format!("c_sa[{k}]")));
        assert_eq!(analysed_columns(&lammps, &per_atom), want);
        let diameters = names(&["id", "x", "y", "z", "diameter", "vx", "vy", "vz"]);
        assert_eq!(
            analysed_columns(&diameters, &StressSource::None),
            names(&["diameter", "vx", "vy", "vz"])
        );
    }
}
