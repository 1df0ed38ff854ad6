//! `hopper-fit plot --runs DIR --out figures/`: every figure the runs in DIR support (the
//! per-system figures into `<out>/<system>/`, the figures across systems and the
//! work-precision figures into `<out>/`); and the figures of `hopper-fit --dumps` into
//! `<out>/figures/`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;

use super::bench_theory::{BenchTheoryArgs, bench};
use crate::analysis::{Analysis, RunOptions, Study, StudyOptions, analyse_study};
use crate::cg::AnalysisOptions;
use crate::plot::work_precision::{WorkPoint, dem_settings, read_settings_csv, theory_solvers};
use crate::plot::{Format, Made, SystemData, skip, study_figures, system_figures, write_all};
use crate::scene::HopperScene;

/// Arguments of `plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// Study folder: DIR/<system>/<seed>/ (deck or simulate layout), DIR/<system>/ holding
    /// one run, or one run folder.
    #[arg(long)]
    pub runs: PathBuf,
    /// Output folder of the figures.
    #[arg(long, default_value = "figures")]
    pub out: PathBuf,
    /// Formats, comma-separated: png, svg.
    #[arg(long, default_value = "png,svg")]
    pub format: String,
    /// `settings.csv` of `hopper-fit bench settings` for the DEM work-precision figure
    /// (default: DIR/settings.csv when it exists).
    #[arg(long)]
    pub settings: Option<PathBuf>,
    /// Leave out the theory-solver work-precision figure (it times the solvers, ~1 s).
    #[arg(long)]
    pub no_bench: bool,
    /// Parsing threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Analyses a study folder through `analysis::study` (failed systems are reported, not
/// fatal).
pub(super) fn load_study(runs: &Path, threads: usize, quiet: bool) -> Result<Study> {
    let opts = StudyOptions {
        run: RunOptions {
            analysis: AnalysisOptions::default(),
            threads,
            progress: false,
        },
        progress: !quiet,
        fail_fast: false,
    };
    let study = analyse_study(runs, &opts)?;
    for f in &study.failures {
        eprintln!(
            "warning: system {} ({}): {}",
            f.name,
            f.dir.display(),
            f.error
        );
    }
    Ok(study)
}

/// The theory-solver work-precision figure from `bench theory`'s own measurement.
pub(super) fn theory_work_precision() -> Made {
    let args = BenchTheoryArgs {
        repeats: 5,
        points: 10,
        json: false,
    };
    let report = bench(&args).map_err(|e| {
        skip(
            "work_precision_theory",
            format!("bench theory failed: {e:#}"),
        )
    })?;
    let points: Vec<WorkPoint> = report
        .rows
        .iter()
        .map(|r| WorkPoint {
            // bench theory's law names carry their constants; the caption gives them.
            curve: format!(
                "{}, {}",
                r.law.split_whitespace().next().unwrap_or(&r.law),
                r.method.replace("approx (Eq. 19)", "Eq. 19")
            ),
            cost: r.time_per_solve_us,
            error: r.max_rel_error,
        })
        .collect();
    theory_solvers(
        &points,
        &format!(
            "S2, A = Table II, linear μ = 0.36 + 0.7 I or Jop; {} radii; ref. Dop853 rtol {:e}",
            report.points, report.reference_rtol
        ),
    )
}

/// The DEM work-precision figure from a `settings.csv`, or why not.
pub(super) fn dem_work_precision(settings: Option<&Path>, runs: &Path) -> Made {
    const NAME: &str = "work_precision_dem";
    let default = runs.join("settings.csv");
    let path = match settings {
        Some(p) => p.to_path_buf(),
        None if default.is_file() => default,
        None => {
            return Err(skip(
                NAME,
                format!(
                    "no settings.csv of `hopper-fit bench settings` (give --settings FILE; {} does not exist)",
                    default.display()
                ),
            ));
        }
    };
    let rows = read_settings_csv(&path).map_err(|e| skip(NAME, e))?;
    dem_settings(&rows, &path.display().to_string())
}

/// The per-system view of a study.
pub(super) fn system_views(study: &Study) -> Vec<SystemData<'_>> {
    study
        .systems
        .iter()
        .map(|s| SystemData {
            label: &s.name,
            scene: &s.scene,
            analysis: &s.analysis,
        })
        .collect()
}

fn report_written(files: &[PathBuf], skipped: &[String], dir: &Path) {
    println!("{} figure files written to {}", files.len(), dir.display());
    for s in skipped {
        println!("  {s}");
    }
}

/// Writes the figures of one analysed system into `dir` and prints what was skipped.
pub(super) fn write_system_figures(
    analysis: &Analysis,
    scene: &HopperScene,
    dir: &Path,
    formats: &[Format],
) -> Result<(Vec<PathBuf>, Vec<String>)> {
    let (files, skipped) = write_all(system_figures(analysis, scene), dir, formats)
        .with_context(|| format!("writing figures to {}", dir.display()))?;
    Ok((files, skipped))
}

/// Runs `plot`.
pub fn run(a: PlotArgs) -> Result<()> {
    let formats = Format::parse_list(&a.format)?;
    let study = load_study(&a.runs, a.threads, a.quiet)?;
    if study.systems.is_empty() {
        anyhow::bail!(
            "{}: no system could be analysed (expected DIR/<system>/<seed>/dumps/...)",
            a.runs.display()
        );
    }
    let mut all_files = Vec::new();
    for s in &study.systems {
        let dir = a.out.join(&s.name);
        let (files, skipped) = write_system_figures(&s.analysis, &s.scene, &dir, &formats)?;
        report_written(&files, &skipped, &dir);
        all_files.extend(files);
    }
    let views = system_views(&study);
    let mut figs = study_figures(&views);
    if !a.no_bench {
        figs.push(theory_work_precision());
    }
    figs.push(dem_work_precision(a.settings.as_deref(), &a.runs));
    let (files, skipped) = write_all(figs, &a.out, &formats)?;
    report_written(&files, &skipped, &a.out);
    all_files.extend(files);
    println!("{} files in all", all_files.len());
    Ok(())
}
