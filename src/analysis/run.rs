//! One run through the coarse-graining: find its steady-flow and static windows from the
//! particle count, then stream its frames once more and accumulate those in the windows.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};

use super::discover::RunFiles;
use crate::cg::flow::{
    CountSeries, MassFlowRate, SteadyWindow, WindowRule, detect_steady_window, mass_flow_rate,
    static_window,
};
use crate::cg::{Accumulator, Apex, CgFields, CgOptions, GridBins, RadialBins, StressSource};
use crate::frame::{ContactFrame, ParticleFrame};
use crate::io::{AveFile, ContactColumns, DumpCustomReader, DumpLocalReader, ReadError, read_ave};
use crate::scene::HopperScene;

/// Blocks of the batch-means standard error of the mass flow rate.
const FLOW_RATE_BLOCKS: usize = 10;

/// How a run is read.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Apex of the wedge in the dumps' coordinates.
    pub apex: Apex,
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
    /// 2-D map over the same frames.
    pub flow_map: Option<CgFields>,
    /// Static-bed window (constant particle count after the flow) and its radial profile.
    pub static_bed: Option<(SteadyWindow, CgFields)>,
    /// Frames accumulated: flowing, static.
    pub frames_used: (u64, u64),
    /// Where the contact stress came from.
    pub stress_source: StressSource,
    /// Non-fatal problems (for instance a truncated last frame).
    pub warnings: Vec<String>,
}

/// Time of a frame (s): its own `ITEM: TIME` when recorded, else timestep x dt.
fn frame_time(f: &ParticleFrame, dt: f64) -> f64 {
    f.time.unwrap_or(f.timestep as f64 * dt)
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

/// Collects the frames' own N(t), M(t) (first pass). A truncated last frame is reported as a
/// warning; the frames before it are used.
fn frame_series(
    files: &RunFiles,
    scene: &HopperScene,
    opts: &RunOptions,
    warnings: &mut Vec<String>,
) -> Result<(CountSeries, Vec<u64>, Vec<String>)> {
    let reader = DumpCustomReader::open_many(&paths(&files.particles))?.threads(opts.threads);
    let columns = reader.columns().to_vec();
    let pb = bar(opts.progress, None, "scanning");
    let (mut t, mut n, mut m, mut steps) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mean_mass = scene.particles.mean_mass();
    for frame in reader {
        match frame {
            Ok(f) => {
                t.push(frame_time(&f, scene.dt));
                n.push(f.len() as f64);
                m.push(f.total_mass().unwrap_or(f.len() as f64 * mean_mass));
                steps.push(f.timestep);
                pb.inc(1);
            }
            Err(e) if e.is_truncation() => {
                warnings.push(format!("{e} (the frames before it are used)"));
                break;
            }
            Err(e) => return Err(e.into()),
        }
    }
    pb.finish_and_clear();
    let series = CountSeries::new(t, n, m).context("particle frames")?;
    Ok((series, steps, columns))
}

fn paths(p: &[PathBuf]) -> Vec<String> {
    p.iter().map(|p| p.to_string_lossy().into_owned()).collect()
}

/// Analyses one run.
pub fn analyse_run(files: &RunFiles, scene: &HopperScene, opts: &RunOptions) -> Result<RunResult> {
    let mut warnings = Vec::new();
    let (frames, steps, columns) = frame_series(files, scene, opts, &mut warnings)?;
    if frames.is_empty() {
        bail!("{}: the dumps hold no complete frame", files.dir.display());
    }
    let (count, count_source) = match &files.count {
        Some(p) => (
            count_from_file(p, scene.dt, scene.particles.mean_mass())?,
            p.display().to_string(),
        ),
        None => (frames.clone(), "frames".to_string()),
    };
    // The count file samples N(t) finely; the frames may be few, so ask less of them.
    let rule = if files.count.is_some() {
        WindowRule::default()
    } else {
        WindowRule {
            half_span_s: 0.0,
            min_points: 5,
            ..WindowRule::default()
        }
    };
    let flow = match detect_steady_window(&count, &rule) {
        Ok(w) => {
            let rate = mass_flow_rate(&count, &w, FLOW_RATE_BLOCKS)
                .with_context(|| format!("{}: mass flow rate", files.dir.display()))?;
            Some((w, rate))
        }
        Err(e) => {
            warnings.push(format!("no steady discharge found: {e}"));
            None
        }
    };
    let flow_window = flow.as_ref().map(|(w, _)| *w);
    let in_flow: Vec<bool> = frames
        .t
        .iter()
        .map(|&t| flow_window.is_some_and(|w| w.contains(t)))
        .collect();
    // The static bed: the longest stretch of frames with a constant count after the flow.
    let after = match flow_window {
        Some(w) => frames
            .t
            .iter()
            .position(|&t| t > w.t_end)
            .unwrap_or(frames.len()),
        None => 0,
    };
    let static_w = static_window(&frames, after, Some(scene.protocol.collect_static_s)).ok();
    let in_static: Vec<bool> = frames
        .t
        .iter()
        .map(|&t| static_w.is_some_and(|w| w.contains(t)))
        .collect();
    if !in_flow.iter().any(|&b| b) && !in_static.iter().any(|&b| b) {
        bail!(
            "{}: no frame lies in a steady-flow or a static window ({} frames from t = {:.4} s to {:.4} s; {})",
            files.dir.display(),
            frames.len(),
            frames.t[0],
            frames.t[frames.len() - 1],
            warnings.join("; ")
        );
    }

    let source = stress_source(files, &columns);
    let options = CgOptions {
        apex: opts.apex,
        stress: source.clone(),
        rho_p: scene.particles.rho_p,
    };
    let mut radial = Accumulator::new(RadialBins::for_scene(scene), options.clone());
    let mut grid = Accumulator::new(GridBins::for_scene(scene), options.clone());
    let mut radial_static = Accumulator::new(RadialBins::for_scene(scene), options);

    let mut contacts = if files.contacts.is_empty() {
        None
    } else {
        let reader = DumpLocalReader::open_many(&paths(&files.contacts))?.threads(opts.threads);
        Some(reader.peekable())
    };
    let mut spec: Option<ContactColumns> = None;
    let wanted = in_flow
        .iter()
        .zip(&in_static)
        .filter(|(a, b)| **a || **b)
        .count();
    let pb = bar(opts.progress, Some(wanted as u64), "coarse-graining");
    let reader = DumpCustomReader::open_many(&paths(&files.particles))?.threads(opts.threads);
    for (k, frame) in reader.enumerate().take(steps.len()) {
        let frame = frame?;
        if !(in_flow[k] || in_static[k]) {
            continue;
        }
        let contact_frame: Option<ContactFrame> = match contacts.as_mut() {
            None => None,
            Some(it) => Some(next_contacts(it, frame.timestep, &mut spec)?),
        };
        if in_flow[k] {
            radial.add_frame(&frame, contact_frame.as_ref())?;
            grid.add_frame(&frame, contact_frame.as_ref())?;
        } else {
            radial_static.add_frame(&frame, contact_frame.as_ref())?;
        }
        pb.inc(1);
    }
    pb.finish_and_clear();
    let frames_used = (radial.frames(), radial_static.frames());
    let flow_profile = (radial.frames() > 0).then(|| radial.finish()).transpose()?;
    let flow_map = (grid.frames() > 0).then(|| grid.finish()).transpose()?;
    let static_bed = match static_w {
        Some(w) if radial_static.frames() > 0 => Some((w, radial_static.finish()?)),
        _ => None,
    };
    Ok(RunResult {
        dir: files.dir.clone(),
        count,
        count_source,
        flow,
        flow_profile,
        flow_map,
        static_bed,
        frames_used,
        stress_source: source,
        warnings,
    })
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
