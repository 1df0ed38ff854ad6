//! From LAMMPS (or native-DEM) output files to the analysis of each run and their average:
//! the end-to-end path behind `hopper-fit --dumps`.
//!
//! Files are grouped into runs by directory (a trailing `dumps/` folder belongs to its parent,
//! as the decks write it) and told apart by content: `dump custom` frames, `dump local`
//! contacts, and a `fix ave/time` count file (`count.txt`, with `v_t` and `v_n_hopper`), which
//! is also picked up from the run directory when not listed. Frames stream through
//! [`RunAnalyzer`]; memory is one accumulator per dumped frame (a few tens of kB for the
//! profile, a few MB for a map), never the frames themselves.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::accumulate::StressSource;
use super::analysis::{
    AnalysisError, AnalysisOptions, RunAnalysis, RunAnalyzer, SeedAverage, average_seeds,
    mean_grain_mass,
};
use super::flow::CountSeries;
use crate::frame::ContactFrame;
use crate::io::{
    AveFile, ContactColumns, DumpCustomReader, DumpLocalReader, FileKind, ReadError, detect_kind,
    read_ave,
};
use crate::scene::HopperScene;

/// Why the files could not be analysed.
#[derive(Debug, thiserror::Error)]
pub enum DumpAnalysisError {
    /// A file could not be read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// The analysis of a run failed.
    #[error("run {run}")]
    Analysis {
        /// The run's directory.
        run: String,
        /// The failure.
        source: AnalysisError,
    },
    /// The inputs do not make a run.
    #[error("{0}")]
    Input(String),
}

/// The files of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunFiles {
    /// Run directory.
    pub dir: PathBuf,
    /// `dump custom` files (particles).
    pub particles: Vec<PathBuf>,
    /// `dump local` files (contacts).
    pub contacts: Vec<PathBuf>,
    /// Count file (`fix ave/time` with `v_t` and `v_n_hopper`), if any.
    pub counts: Option<PathBuf>,
}

fn run_dir(path: &Path) -> PathBuf {
    let parent = path.parent().unwrap_or(Path::new("."));
    if parent.file_name().is_some_and(|n| n == "dumps") {
        parent.parent().unwrap_or(Path::new(".")).to_path_buf()
    } else {
        parent.to_path_buf()
    }
}

/// Groups files (names and glob patterns) into runs by directory and kind. Log files and other
/// `fix ave` files are ignored; a `count.txt` in a run directory is used when no count file is
/// listed for it.
pub fn group_runs<P: AsRef<str>>(patterns: &[P]) -> Result<Vec<RunFiles>, DumpAnalysisError> {
    let mut runs: BTreeMap<PathBuf, RunFiles> = BTreeMap::new();
    for pat in patterns {
        let pat = pat.as_ref();
        let paths: Vec<PathBuf> = match glob::glob(pat) {
            Ok(g) => g.filter_map(Result::ok).collect(),
            Err(e) => {
                return Err(DumpAnalysisError::Input(format!(
                    "bad pattern `{pat}`: {e}"
                )));
            }
        };
        if paths.is_empty() {
            return Err(DumpAnalysisError::Input(format!("`{pat}` matches no file")));
        }
        for p in paths {
            if p.is_dir() {
                continue;
            }
            let dir = run_dir(&p);
            let entry = runs.entry(dir.clone()).or_insert_with(|| RunFiles {
                dir,
                particles: Vec::new(),
                contacts: Vec::new(),
                counts: None,
            });
            match detect_kind(&p)? {
                FileKind::DumpCustom => entry.particles.push(p),
                FileKind::DumpLocal => entry.contacts.push(p),
                FileKind::AveTime if is_count_file(&p) => entry.counts = Some(p),
                _ => {}
            }
        }
    }
    let mut out: Vec<RunFiles> = runs
        .into_values()
        .filter(|r| !r.particles.is_empty())
        .collect();
    if out.is_empty() {
        return Err(DumpAnalysisError::Input(
            "no `dump custom` particle files among the inputs".into(),
        ));
    }
    for r in &mut out {
        if r.counts.is_none() {
            let c = r.dir.join("count.txt");
            if c.is_file() && is_count_file(&c) {
                r.counts = Some(c);
            }
        }
    }
    Ok(out)
}

fn is_count_file(p: &Path) -> bool {
    matches!(read_ave(p), Ok(AveFile::Series(s)) if s.column("v_t").is_some() && s.column("v_n_hopper").is_some())
}

/// Reads a count file: time `v_t` (s) and grains above the orifice `v_n_hopper`, converted to
/// mass with the scene's mean grain mass.
pub fn read_count_series(
    path: &Path,
    scene: &HopperScene,
) -> Result<CountSeries, DumpAnalysisError> {
    let AveFile::Series(s) = read_ave(path)? else {
        return Err(DumpAnalysisError::Input(format!(
            "{}: expected a scalar `fix ave/time` file",
            path.display()
        )));
    };
    let (Some(t), Some(n)) = (s.column("v_t"), s.column("v_n_hopper")) else {
        return Err(DumpAnalysisError::Input(format!(
            "{}: needs the columns v_t and v_n_hopper (found {})",
            path.display(),
            s.columns.join(" ")
        )));
    };
    CountSeries::from_counts(t.to_vec(), n.to_vec(), mean_grain_mass(scene))
        .map_err(|e| DumpAnalysisError::Input(format!("{}: {e}", path.display())))
}

/// Analyses one run. The stress source follows `options.stress`, except that
/// [`StressSource::Contacts`] with no contact files falls back to the per-atom columns
/// `c_sa[1..6]` when the dumps have them (the returned options say which was used).
/// `threads` parsing threads per reader (0: one per core).
pub fn analyze_run_files(
    scene: &HopperScene,
    files: &RunFiles,
    options: &AnalysisOptions,
    threads: usize,
) -> Result<(RunAnalysis, AnalysisOptions), DumpAnalysisError> {
    let run = files.dir.display().to_string();
    let wrap = |source: AnalysisError| DumpAnalysisError::Analysis {
        run: run.clone(),
        source,
    };
    let patterns: Vec<String> = files
        .particles
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    let reader = DumpCustomReader::open_many(&patterns)?.threads(threads);
    let mut options = options.clone();
    if options.stress == StressSource::Contacts && files.contacts.is_empty() {
        if reader.columns().iter().any(|c| c == "c_sa[1]") {
            options.stress = StressSource::PerAtom {
                prefix: "c_sa".into(),
            };
        } else {
            return Err(DumpAnalysisError::Input(format!(
                "run {run}: no contact (dump local) files and no c_sa[1..6] per-atom stress \
                 columns: the contact stress (Eq. 24) cannot be computed"
            )));
        }
    }
    let mut contacts: Option<Box<dyn Iterator<Item = Result<ContactFrame, ReadError>>>> =
        if options.stress == StressSource::Contacts {
            let cp: Vec<String> = files
                .contacts
                .iter()
                .map(|p| p.display().to_string())
                .collect();
            let local = DumpLocalReader::open_many(&cp)?.threads(threads);
            Some(Box::new(local.map(|f| {
                f.and_then(|f| {
                    let spec = if f.column("id1").is_some() {
                        ContactColumns::native()
                    } else {
                        ContactColumns::default()
                    };
                    f.contacts(&spec)
                })
            })))
        } else {
            None
        };
    let mut pending: Option<ContactFrame> = None;
    let mut analyzer = RunAnalyzer::new(scene, options.clone());
    // Frames are coarse-grained in parallel batches (one rayon task per frame); a batch of a
    // few frames per core bounds the memory held.
    let batch_len = 2 * rayon::current_num_threads().max(1);
    let mut batch: Vec<(crate::frame::ParticleFrame, Option<ContactFrame>)> =
        Vec::with_capacity(batch_len);
    let flush =
        |analyzer: &mut RunAnalyzer,
         batch: &mut Vec<(crate::frame::ParticleFrame, Option<ContactFrame>)>| {
            let refs: Vec<_> = batch.iter().map(|(p, c)| (p, c.as_ref())).collect();
            let r = analyzer.add_batch(&refs);
            batch.clear();
            r
        };
    for frame in reader {
        let frame = frame?;
        let c = match &mut contacts {
            None => None,
            Some(it) => {
                // Contact frames in timestep order: skip those of undumped particle steps.
                while pending.as_ref().is_none_or(|c| c.timestep < frame.timestep) {
                    match it.next() {
                        Some(c) => pending = Some(c?),
                        None => {
                            pending = None;
                            break;
                        }
                    }
                }
                match pending.take() {
                    Some(c) if c.timestep == frame.timestep => Some(c),
                    _ => {
                        return Err(DumpAnalysisError::Input(format!(
                            "run {run}: no contact frame for the particle frame at timestep {} \
                             (the dump local files must have the same timesteps)",
                            frame.timestep
                        )));
                    }
                }
            }
        };
        batch.push((frame, c));
        if batch.len() == batch_len {
            flush(&mut analyzer, &mut batch).map_err(wrap)?;
        }
    }
    flush(&mut analyzer, &mut batch).map_err(wrap)?;
    let series = match &files.counts {
        Some(p) => Some(read_count_series(p, scene)?),
        None => None,
    };
    let analysis = analyzer.finish_with_series(series).map_err(wrap)?;
    Ok((analysis, options))
}

/// The analysis of every run of one system and their average.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DumpsAnalysis {
    /// The runs' files, in directory order.
    pub files: Vec<RunFiles>,
    /// Each run.
    pub runs: Vec<RunAnalysis>,
    /// The average over runs (seeds) and the fits on it.
    pub average: SeedAverage,
    /// Options used (the stress source after any fall-back).
    pub options: AnalysisOptions,
}

/// Groups the files into runs, analyses each and averages them (the seeds of one system).
/// The static-bed collection length defaults to the scene's protocol when `options` leave
/// it unset.
pub fn analyze_dumps<P: AsRef<str>>(
    scene: &HopperScene,
    patterns: &[P],
    options: &AnalysisOptions,
    threads: usize,
) -> Result<DumpsAnalysis, DumpAnalysisError> {
    let files = group_runs(patterns)?;
    let mut runs = Vec::with_capacity(files.len());
    let mut used = options.clone();
    if used.static_collect_s.is_none() {
        used.static_collect_s = Some(scene.protocol.collect_static_s);
    }
    for f in &files {
        let (r, o) = analyze_run_files(scene, f, &used, threads)?;
        used = o;
        runs.push(r);
    }
    let average = average_seeds(scene, &runs).map_err(|source| DumpAnalysisError::Analysis {
        run: "average over runs".into(),
        source,
    })?;
    Ok(DumpsAnalysis {
        files,
        runs,
        average,
        options: used,
    })
}
