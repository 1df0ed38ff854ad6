//! `hopper-fit report --runs DIR --out report/`: one page, `report.md` and `report.html`,
//! with Table II from the runs beside the paper's, the fitted rheology, the other summary
//! numbers, every figure (drawn into `report/figures/` by the code of `plot`) and the
//! speed-against-error tables of the DEM settings and of the theory solvers.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;

use super::bench_theory::markdown_table;
use super::plot::{
    FigureSet, PerSystem, StudyInputs, inclined_points, load_study_checked, settings_path,
    theory_bench, write_study_figures,
};
use crate::plot::Format;
use crate::plot::work_precision::read_settings_csv;
use crate::report::page::{
    PageFigure, PageSkipped, ReportPage, SettingsTable, TheoryTable, html, is_non_empty_dir,
};
use crate::report::table_two::table_two_from_study;

/// Arguments of `report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The runs and the figures' other inputs, as for `plot`.
    #[command(flatten)]
    pub inputs: StudyInputs,
    /// Output folder: report.md, report.html and figures/.
    #[arg(long, default_value = "report")]
    pub out: PathBuf,
    /// Write into a non-empty --out (files of the same name are overwritten, others left).
    #[arg(long)]
    pub force: bool,
}

/// A path under `base` as a relative link with `/` separators.
fn relative(path: &Path, base: &Path) -> String {
    let rel = path.strip_prefix(base).unwrap_or(path);
    rel.components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}

/// The page's figure list from the folders `plot` drew into (`figures/<system>/` and
/// `figures/`).
fn page_figures(
    sets: &[FigureSet],
    out: &Path,
    figures_dir: &Path,
) -> (Vec<PageFigure>, Vec<PageSkipped>) {
    let mut figures = Vec::new();
    let mut skipped = Vec::new();
    for set in sets {
        let system = (set.dir != figures_dir).then(|| relative(&set.dir, figures_dir));
        for d in &set.drawn {
            let with_ext = |ext: &str| {
                d.files
                    .iter()
                    .find(|f| f.extension().is_some_and(|e| e == ext))
                    .map(|f| relative(f, out))
            };
            figures.push(PageFigure {
                system: system.clone(),
                name: d.name.clone(),
                title: d.title.clone(),
                png: with_ext("png"),
                svg: with_ext("svg"),
            });
        }
        skipped.extend(set.skipped.iter().map(|line| PageSkipped {
            system: system.clone(),
            line: line.clone(),
        }));
    }
    (figures, skipped)
}

/// The DEM settings table from --settings or DIR/settings.csv, or why not.
fn settings_table(settings: Option<&Path>, runs: &Path) -> SettingsTable {
    let path = match settings_path(settings, runs) {
        Ok(p) => p,
        Err(why) => return SettingsTable::NotGiven(why),
    };
    match read_settings_csv(&path) {
        Ok(rows) => {
            let md = path.with_file_name("settings.md");
            SettingsTable::Given {
                source: path.display().to_string(),
                rows,
                full_table: md.is_file().then(|| md.display().to_string()),
            }
        }
        Err(e) => SettingsTable::NotGiven(format!("could not read it: {e}")),
    }
}

/// Runs `report`.
pub fn run(a: ReportArgs) -> Result<()> {
    if is_non_empty_dir(&a.out).with_context(|| format!("reading {}", a.out.display()))? && !a.force
    {
        bail!(
            "{}: exists and is not empty; give --force to write the report into it \
             (report.md, report.html and figures/ are overwritten), or choose a new --out",
            a.out.display()
        );
    }
    if a.out.exists() && !a.out.is_dir() {
        bail!(
            "{}: exists and is not a folder (expected a folder for the report)",
            a.out.display()
        );
    }
    let i = &a.inputs;
    let per_system = PerSystem::parse(&i.per_system);
    let study = load_study_checked(&i.runs, i.threads, i.quiet)?;
    per_system.check(&study)?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let table_two = table_two_from_study(&study)?;
    let bench = (!i.no_bench).then(theory_bench);
    let figures_dir = a.out.join("figures");
    let sets = write_study_figures(
        &study,
        &per_system,
        &figures_dir,
        &[Format::Png, Format::Svg],
        bench.as_ref(),
        i.settings.as_deref(),
        &inclined_points(&i.chute)?,
    )?;
    let (figures, skipped) = page_figures(&sets, &a.out, &figures_dir);
    let theory = match &bench {
        None => TheoryTable::NotMeasured("left out (--no-bench)".into()),
        Some(Err(e)) => TheoryTable::NotMeasured(format!("bench theory failed: {e:#}")),
        Some(Ok(r)) => TheoryTable::Measured {
            caption: format!(
                "`hopper-fit bench theory` on this machine: the mu-I model (Eq. 18) for S2 with \
                 A from Table II, {} radii per solve; error = max |sigma_rr - reference| / \
                 max reference, reference Dop853 at rtol {:e}; Savage's closed form (Eq. 11): \
                 {:.1} ns per point.",
                r.points, r.reference_rtol, r.savage_ns_per_point
            ),
            table: markdown_table(r),
        },
    };
    let page = ReportPage {
        study: &study,
        table_two: &table_two,
        figures,
        skipped,
        settings: settings_table(i.settings.as_deref(), &study.dirs[0]),
        theory,
    };
    let md = page.markdown();
    let md_path = a.out.join("report.md");
    let html_path = a.out.join("report.html");
    std::fs::write(&md_path, &md).with_context(|| format!("writing {}", md_path.display()))?;
    std::fs::write(&html_path, html(&md, "hopper-fit report"))
        .with_context(|| format!("writing {}", html_path.display()))?;
    let files: usize = sets
        .iter()
        .flat_map(|s| &s.drawn)
        .map(|d| d.files.len())
        .sum();
    let skipped: usize = sets.iter().map(|s| s.skipped.len()).sum();
    println!(
        "wrote {} and {} ({} figure files in {}, {} figures skipped)",
        md_path.display(),
        html_path.display(),
        files,
        figures_dir.display(),
        skipped
    );
    Ok(())
}
