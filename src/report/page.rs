//! The report page of `hopper-fit report`: one Markdown document (and the same content as
//! HTML, rendered by pulldown-cmark) with Table II beside the paper's, the fitted rheology
//! (Eqs. 26 and 27), the other summary numbers of each system, every figure drawn (and the
//! ones skipped, with the reason), and the speed-against-error tables of the DEM settings and
//! the theory solvers.
//!
//! The page only lays out what other parts computed: Table II comes from
//! [`super::table_two`], the numbers from each system's [`Summary`], the figures from
//! `plot`, the settings rows from [`read_settings_csv`](crate::plot::work_precision).

use std::fmt::Write as _;
use std::path::Path;

use super::table_two::{TableTwoFromRuns, paper_row, thickness_ratio};
use crate::analysis::chute::ChuteRheologyTable;
use crate::analysis::prediction::{DEFAULT_RHEOLOGY, ShiftLawCalibration, predict};
use crate::analysis::{Estimate, Study, Summary};
use crate::io::table::markdown;
use crate::plot::work_precision::SettingPoint;
use crate::theory::exit_closure::ClosureOptions;

/// One figure drawn for the report, with paths relative to the report's folder.
#[derive(Debug, Clone, PartialEq)]
pub struct PageFigure {
    /// The system it belongs to, or `None` for a figure across systems.
    pub system: Option<String>,
    /// File stem, e.g. `fig03_dndt`.
    pub name: String,
    /// Its title (it names the paper's figure it is the analogue of).
    pub title: String,
    /// The PNG, relative to the report's folder (`figures/S2-ci/fig03_dndt.png`).
    pub png: Option<String>,
    /// The SVG, relative to the report's folder.
    pub svg: Option<String>,
}

/// A figure that was not made.
#[derive(Debug, Clone, PartialEq)]
pub struct PageSkipped {
    /// The system, or `None` for a figure across systems.
    pub system: Option<String>,
    /// `<stem> skipped: <what is missing>`.
    pub line: String,
}

/// The DEM speed-against-error table: the rows of a `settings.csv`, or why there is none.
#[derive(Debug, Clone, PartialEq)]
pub enum SettingsTable {
    /// Rows read from `source`.
    Given {
        /// The file read.
        source: String,
        /// Its rows.
        rows: Vec<SettingPoint>,
        /// A `settings.md` beside it (with the verdicts of `bench settings`), if there is one.
        full_table: Option<String>,
    },
    /// Not given: the reason (no file, or it could not be read).
    NotGiven(String),
}

/// The theory-solver speed-against-error table, or why there is none.
#[derive(Debug, Clone, PartialEq)]
pub enum TheoryTable {
    /// A caption line and the Markdown table of `bench theory`.
    Measured {
        /// What was solved and against which reference.
        caption: String,
        /// The table.
        table: String,
    },
    /// Not measured: the reason.
    NotMeasured(String),
}

/// Everything the page shows.
#[derive(Debug, Clone)]
pub struct ReportPage<'a> {
    /// The analysed study (its folder and every system's [`Summary`]).
    pub study: &'a Study,
    /// Table II from the runs.
    pub table_two: &'a TableTwoFromRuns,
    /// The figures drawn, per-system ones first.
    pub figures: Vec<PageFigure>,
    /// The figures skipped.
    pub skipped: Vec<PageSkipped>,
    /// The DEM settings table.
    pub settings: SettingsTable,
    /// The theory-solver table.
    pub theory: TheoryTable,
}

/// The closed mu-I model's prediction for every system of `study` (its scene, the built-in
/// chute rheology and shift-law calibration: no run used) beside the runs' A and mdot.
pub fn prediction_table(study: &Study) -> String {
    let (Ok(cal), Ok(chute)) = (
        ShiftLawCalibration::default_calibration(DEFAULT_RHEOLOGY),
        ChuteRheologyTable::default_table(),
    ) else {
        return "The built-in calibration or chute rheology could not be read.\n".into();
    };
    let opts = ClosureOptions::default();
    let pct = |x: f64, y: Option<Estimate>| {
        y.map_or("-".to_string(), |y| {
            format!("{:+.1} %", 100.0 * (x / y.value - 1.0))
        })
    };
    let vs_paper = |x: f64, y: Option<f64>| {
        y.map_or("-".to_string(), |y| {
            format!("{:+.1} %", 100.0 * (x / y - 1.0))
        })
    };
    let cells: Vec<Vec<String>> = study
        .systems
        .iter()
        .map(|sys| {
            let s = &sys.analysis.summary;
            let paper = paper_row(&sys.scene).ok().and_then(|r| r.ok());
            match predict(&sys.scene, &cal, &opts, &chute) {
                Ok(p) => vec![
                    sys.name.clone(),
                    format!("{:.2}", p.a_predicted),
                    pct(p.a_predicted, s.a_fitted),
                    vs_paper(p.a_predicted, paper.as_ref().map(|r| r.a_fitted)),
                    format!("{:.2}", p.mdot_g_per_s),
                    pct(p.mdot_g_per_s, s.mdot_g_per_s),
                    vs_paper(
                        p.mdot_g_per_s,
                        paper.as_ref().map(|r| r.mdot * thickness_ratio(&sys.scene)),
                    ),
                    format!("{:.2}", p.a_eq29),
                ],
                Err(e) => vec![sys.name.clone(), format!("not predicted: {e:#}")],
            }
        })
        .collect();
    markdown(
        &[
            "system",
            "A predicted (cm^2/s)",
            "vs run",
            "vs Table II",
            "mdot predicted (g/s)",
            "vs run",
            "vs Table II",
            "A Eq. 29",
        ],
        &cells,
    )
}

/// `v +- se` with `prec` decimals, `v` alone without a (finite) se, `-` without a value.
fn pm(e: Option<Estimate>, prec: usize) -> String {
    e.map_or_else(|| "-".into(), |e| e.pm(prec))
}

/// A relative path as a Markdown link target (angle brackets when it has spaces).
fn target(p: &str) -> String {
    if p.contains([' ', '(', ')']) {
        format!("<{p}>")
    } else {
        p.to_string()
    }
}

/// The fitted rheology of each system: mu = mu_s + a I (Eq. 26) and phi = phi0 - c I
/// (Eq. 27), with standard errors.
pub fn rheology_table(systems: &[(&str, &Summary)]) -> String {
    let rows: Vec<Vec<String>> = systems
        .iter()
        .map(|(name, s)| {
            vec![
                name.to_string(),
                pm(s.mu_s, 3),
                pm(s.a, 3),
                pm(s.phi0, 3),
                pm(s.c, 3),
            ]
        })
        .collect();
    markdown(
        &[
            "system",
            "mu_s (Eq. 26)",
            "a (Eq. 26)",
            "phi0 (Eq. 27)",
            "c (Eq. 27)",
        ],
        &rows,
    )
}

/// The other summary numbers of each system: A fitted to v_r = -A/r (Eq. 4, cm^2/s, with
/// R^2), the stress ratio k, Savage's A (Eq. 8, cm^2/s), the mass flow rate (g/s), the exit
/// stress over the maximum (Fig. 7), the free-surface radius used (cm), the steady windows
/// (s) and the frames used.
pub fn summary_table(systems: &[(&str, &Summary)]) -> String {
    let rows: Vec<Vec<String>> = systems
        .iter()
        .map(|(name, s)| {
            let windows: Vec<String> = s
                .steady_window_s
                .iter()
                .map(|[a, b]| format!("{a:.3}-{b:.3}"))
                .collect();
            vec![
                name.to_string(),
                s.runs.to_string(),
                pm(s.a_fitted, 2),
                s.a_r_squared.map_or("-".into(), |r| format!("{r:.4}")),
                match (pm(s.k_fitted, 3), s.k_flat) {
                    (k, Some(false)) => format!("{k} (not flat)"),
                    (k, _) => k,
                },
                pm(s.a_savage.map(Estimate::bare), 2),
                pm(s.mdot_g_per_s, 2),
                pm(s.exit_stress_fraction, 3),
                format!("{:.3}", s.r2_cm),
                if windows.is_empty() {
                    "-".into()
                } else {
                    windows.join(", ")
                },
                format!("{} / {}", s.frames_used, s.static_frames_used),
            ]
        })
        .collect();
    markdown(
        &[
            "system",
            "runs",
            "A fitted (cm^2/s)",
            "R^2 of Eq. 4",
            "k",
            "A_savage (cm^2/s)",
            "mdot (g/s)",
            "exit sigma_rr / max",
            "r2 used (cm)",
            "steady window (s)",
            "frames flow / static",
        ],
        &rows,
    )
}

/// The DEM settings as a table: wall time per run and mdot, A and k with their standard
/// errors, per setting of `bench settings`.
pub fn settings_rows_table(rows: &[SettingPoint]) -> String {
    let cells: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let f = |(v, e): (f64, f64), prec: usize| {
                pm(v.is_finite().then(|| Estimate::new(v, e)), prec)
            };
            vec![
                r.setting.clone(),
                format!("{:.1}", r.wall_s),
                f(r.mdot, 2),
                f(r.a, 2),
                f(r.k, 3),
                r.status.clone(),
            ]
        })
        .collect();
    markdown(
        &[
            "setting",
            "wall s/run",
            "mdot (g/s)",
            "A (cm^2/s)",
            "k",
            "status",
        ],
        &cells,
    )
}

impl ReportPage<'_> {
    /// The systems' names (folder names) and summaries, in study order.
    fn systems(&self) -> Vec<(&str, &Summary)> {
        self.study
            .systems
            .iter()
            .map(|s| (s.name.as_str(), &s.analysis.summary))
            .collect()
    }

    /// The whole page as Markdown (GitHub tables).
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let systems = self.systems();
        let names: Vec<&str> = systems.iter().map(|(n, _)| *n).collect();
        // Writing to a String cannot fail.
        let _ = writeln!(
            s,
            "# hopper-fit report\n\nRuns: `{}` ({} system{} analysed: {}).\n",
            self.study.dirs_text(),
            names.len(),
            if names.len() == 1 { "" } else { "s" },
            names.join(", ")
        );
        for f in &self.study.failures {
            let _ = writeln!(s, "- not analysed: {}: {}\n", f.name, f.error);
        }

        s.push_str("## Table II\n\nFrom the runs, beside the paper's Table II (diff = value / paper - 1).\n\n");
        s.push_str(&self.table_two.markdown());

        s.push_str(
            "\n## Fitted rheology\n\nmu = mu_s + a I (Eq. 26, points with I > 0.02) and \
             phi = phi0 - c I (Eq. 27), fitted to the coarse-grained flow; +- one standard \
             error.\n\n",
        );
        s.push_str(&rheology_table(&systems));

        s.push_str(
            "\n## Other numbers\n\nA fitted to v_r = -A/r (Eq. 4); k the stress ratio's level in \
             the central region; A_savage from Eq. 8 with that k; mdot the mass flow rate; exit \
             sigma_rr / max as in Fig. 7; steady window per run; frames used in the steady-flow \
             and static-bed windows.\n\n",
        );
        s.push_str(&summary_table(&systems));
        s.push_str(
            "\n## A predicted without a run\n\nThe mu-I model (Eq. 18) with the rheology of \
             each system's grains from inclined-plane runs (Eqs. 26-27, the built-in chute \
             rheology), closed at the exit by the shift law of the built-in calibration \
             (`hopper-fit predict --closure shift_law`), against each run's fitted A and mdot \
             and Table II's (its mdot at the run's thickness, Eq. 10); mdot from Eq. 10 with \
             the model's exit density; Eq. 29 beside it.\n\n",
        );
        s.push_str(&prediction_table(self.study));
        for (name, sum) in &systems {
            for e in &sum.errors {
                let _ = writeln!(s, "\n{name}: not fitted: {e}");
            }
            for w in &sum.warnings {
                let _ = writeln!(s, "\n{name}: warning: {w}");
            }
            if sum.runs > 0 {
                let _ = writeln!(s, "\n{name}: contact stress source: {}.", sum.stress_source);
            }
        }

        s.push_str("\n## Figures\n");
        let mut group: Option<Option<&str>> = None;
        for f in &self.figures {
            if group != Some(f.system.as_deref()) {
                group = Some(f.system.as_deref());
                match &f.system {
                    Some(sys) => {
                        let _ = writeln!(s, "\n### {sys}");
                    }
                    None => s.push_str("\n### Across systems and work precision\n"),
                }
            }
            let _ = writeln!(s, "\n**{}** (`{}`)\n", f.title, f.name);
            if let Some(png) = &f.png {
                let _ = writeln!(s, "![{}]({})\n", f.title, target(png));
            }
            if let Some(svg) = &f.svg {
                let _ = writeln!(s, "SVG: [{}]({})", svg, target(svg));
            }
        }
        if self.figures.is_empty() {
            s.push_str("\nNo figure could be drawn.\n");
        }
        if !self.skipped.is_empty() {
            s.push_str("\n### Figures not made\n\n");
            for k in &self.skipped {
                match &k.system {
                    Some(sys) => {
                        let _ = writeln!(s, "- {sys}: {}", k.line);
                    }
                    None => {
                        let _ = writeln!(s, "- {}", k.line);
                    }
                }
            }
        }

        s.push_str("\n## Speed against error: DEM settings\n\n");
        match &self.settings {
            SettingsTable::Given {
                source,
                rows,
                full_table,
            } => {
                let _ = writeln!(
                    s,
                    "From `{source}` (`hopper-fit bench settings`): wall time per run and the \
                     results with their standard errors.\n"
                );
                s.push_str(&settings_rows_table(rows));
                if let Some(full) = full_table {
                    let _ = writeln!(
                        s,
                        "\nThe full table, with the differences from `base` and the verdicts: \
                         `{full}`."
                    );
                }
            }
            SettingsTable::NotGiven(why) => {
                let _ = writeln!(s, "Not given: {why}.");
            }
        }

        s.push_str("\n## Speed against error: theory solvers\n\n");
        match &self.theory {
            TheoryTable::Measured { caption, table } => {
                let _ = writeln!(s, "{caption}\n");
                s.push_str(table);
            }
            TheoryTable::NotMeasured(why) => {
                let _ = writeln!(s, "Not measured: {why}.");
            }
        }
        s
    }
}

/// The Markdown page as a standalone HTML document (pulldown-cmark with GitHub tables), with
/// a small inline style sheet; images stay relative links.
pub fn html(markdown_text: &str, title: &str) -> String {
    use pulldown_cmark::{Options, Parser, html::push_html};
    let parser = Parser::new_ext(markdown_text, Options::ENABLE_TABLES);
    let mut body = String::new();
    push_html(&mut body, parser);
    let title = title
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{title}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n{body}</body>\n</html>\n"
    )
}

const STYLE: &str = "body { font-family: 'DejaVu Sans', sans-serif; max-width: 75em; margin: 1em auto; padding: 0 1em; line-height: 1.4; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: right; }
th { background: #eee; }
td:first-child, th:first-child { text-align: left; }
img { max-width: 100%; border: 1px solid #ddd; }
code { font-size: 0.95em; }
";

/// Whether `dir` exists and holds anything (`report` refuses to write into it then, unless
/// forced).
pub fn is_non_empty_dir(dir: &Path) -> std::io::Result<bool> {
    match std::fs::read_dir(dir) {
        Ok(mut entries) => Ok(entries.next().is_some()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(false),
        Err(e) => Err(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary() -> Summary {
        Summary {
            system: "S2-ci".into(),
            runs: 1,
            frames_used: 40,
            static_frames_used: 10,
            steady_window_s: vec![[0.1, 0.25]],
            a_fitted: Some(Estimate::new(12.345, 0.21)),
            a_r_squared: Some(0.99),
            k_fitted: Some(Estimate::new(1.9, 0.05)),
            k_flat: Some(false),
            mu_s: Some(Estimate::new(0.38, 0.01)),
            a: Some(Estimate::bare(0.7)),
            phi0: Some(Estimate::bare(0.6)),
            c: None,
            ..Default::default()
        }
    }

    #[test]
    fn rheology_and_summary_tables_show_values_with_errors() {
        let s = summary();
        let r = rheology_table(&[("S2", &s)]);
        assert!(
            r.contains("| S2 | 0.380 +- 0.010 | 0.700 | 0.600 | - |"),
            "{r}"
        );
        let t = summary_table(&[("S2", &s)]);
        assert!(t.contains("12.35 +- 0.21"), "{t}");
        assert!(t.contains("1.900 +- 0.050 (not flat)"), "{t}");
        assert!(t.contains("0.100-0.250"), "{t}");
        assert!(t.contains("40 / 10"), "{t}");
    }

    #[test]
    fn settings_table_keeps_failed_rows_with_their_status() {
        let rows = vec![
            SettingPoint {
                setting: "base".into(),
                wall_s: 120.0,
                mdot: (30.0, 0.5),
                a: (10.0, 0.2),
                k: (1.8, 0.04),
                ly_over_dp: 5.0,
                status: "ok".into(),
            },
            SettingPoint {
                setting: "dt25".into(),
                wall_s: 60.0,
                mdot: (f64::NAN, f64::NAN),
                a: (f64::NAN, f64::NAN),
                k: (f64::NAN, f64::NAN),
                ly_over_dp: 5.0,
                status: "bed exploded".into(),
            },
        ];
        let t = settings_rows_table(&rows);
        assert!(t.contains("| base | 120.0 | 30.00 +- 0.50 |"), "{t}");
        assert!(
            t.contains("| dt25 | 60.0 | - | - | - | bed exploded |"),
            "{t}"
        );
    }

    #[test]
    fn html_renders_tables_images_and_escapes_the_title() {
        let md = "# T\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n![fig](figures/x.png)\n";
        let h = html(md, "a <b>");
        assert!(h.starts_with("<!DOCTYPE html>"));
        assert!(h.contains("<title>a &lt;b&gt;</title>"));
        assert!(h.contains("<table>") && h.contains("<td>2</td>"), "{h}");
        assert!(h.contains("<img src=\"figures/x.png\" alt=\"fig\""), "{h}");
    }

    #[test]
    fn a_missing_or_empty_folder_is_not_refused() {
        let d = tempfile::tempdir().unwrap();
        assert!(!is_non_empty_dir(&d.path().join("new")).unwrap());
        assert!(!is_non_empty_dir(d.path()).unwrap());
        std::fs::write(d.path().join("x"), "").unwrap();
        assert!(is_non_empty_dir(d.path()).unwrap());
    }
}
