//! Table II regenerated from runs: for each system of a study folder, the columns of the
//! paper's Table II that runs give (the stress ratio k fitted in the central region, A fitted
//! to v_r = -A/r (Eq. 4), Savage's A (Eq. 8) with the fitted k, and the mass flow rate), each
//! with its standard error, beside the paper's value and the relative difference. Written as
//! Markdown, CSV (polars) and LaTeX, or serialised as one JSON document.
//!
//! Paper values are shown only for a scene that is a Table I system (its folder's scene equals
//! the catalogued one at the scene's scale, seed aside); the paper's runs are full scale, so a
//! `ci` or `tiny` row is compared with them only as an indication (the `scale` column says
//! which). Other scenes get a row without paper values, with the reason.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::Serialize;

use crate::analysis::{Estimate, Study, SystemResult};
use crate::io::table::{TableColumn, frame, markdown, write_table};
use crate::scene::{HopperScene, SceneError, system};
use crate::theory::savage::SavageModel;
use crate::theory::table_two::{TableTwoRow, table_two_row};

/// One measured quantity of a row: value, standard error, the paper's value and
/// value / paper - 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Compared {
    /// Measured value (None where the fit could not be made).
    pub value: Option<f64>,
    /// Its standard error (None where there is none).
    pub se: Option<f64>,
    /// Table II's value, for a Table I system.
    pub paper: Option<f64>,
    /// value / paper - 1.
    pub rel_diff: Option<f64>,
}

impl Compared {
    /// A fitted estimate against the paper's value.
    fn of(e: Option<Estimate>, paper: Option<f64>) -> Self {
        let (value, se) = Estimate::split(e);
        Self::new(value, se, paper)
    }

    fn new(value: Option<f64>, se: Option<f64>, paper: Option<f64>) -> Self {
        let rel_diff = match (value, paper) {
            (Some(v), Some(p)) if p != 0.0 => Some(v / p - 1.0),
            _ => None,
        };
        Self {
            value,
            se: se.filter(|s| s.is_finite()),
            paper,
            rel_diff,
        }
    }
}

/// One system's row of the regenerated Table II.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableTwoRunRow {
    /// The system's folder name in the study (e.g. `S2`).
    pub system: String,
    /// The scene's name (e.g. `S2-ci`).
    pub scene: String,
    /// The scene's scale (`full`, `ci`, `tiny`): the paper's values are full scale.
    pub scale: String,
    /// Runs (seeds) averaged.
    pub runs: usize,
    /// The Table II row compared with, if any.
    pub paper_system: Option<String>,
    /// Why there are no paper values (empty when there are).
    pub paper_note: String,
    /// Numerical settings that differ from Table I's (the time step), which do not stop the
    /// comparison; empty when there are none.
    pub numerics_note: String,
    /// Stress ratio k, level in the central region.
    pub k_fitted: Compared,
    /// A of v_r = -A/r (Eq. 4), cm^2/s.
    #[serde(rename = "A_fitted")]
    pub a_fitted: Compared,
    /// Savage's A (Eq. 8) with the fitted k, exit at r1 + d_p/2, free surface at the
    /// measured r2 (cm^2/s); its error is that of k carried through Eq. 8.
    #[serde(rename = "A_savage")]
    pub a_savage: Compared,
    /// Mass flow rate (g/s); the paper's value is taken at the run's thickness (Eq. 10:
    /// mdot is proportional to L_y).
    pub mdot_g_per_s: Compared,
    /// What the standard errors are: the spread over seeds, or for one run the fits' own
    /// errors (A, k) and batch means over time (mdot).
    pub error_source: String,
}

/// A system whose runs could not be analysed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableTwoFailure {
    /// The system's folder name.
    pub system: String,
    /// Why.
    pub error: String,
}

/// The regenerated Table II.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableTwoFromRuns {
    /// The study folders.
    pub runs_dirs: Vec<PathBuf>,
    /// One row per system analysed, in name order.
    pub rows: Vec<TableTwoRunRow>,
    /// Systems that were found but could not be analysed.
    pub failures: Vec<TableTwoFailure>,
}

/// The Table I system a scene's name starts with (`S2` for `S2-ci`).
fn base_name(scene: &HopperScene) -> &str {
    scene.name.split('-').next().unwrap_or(&scene.name)
}

/// The Table II row a scene can be compared with: the catalogued system of its name, if the
/// scene is that system at its scale (seed, time step and thickness aside: the time step is
/// numerics, and `bench settings` measured t_col/15 inside the statistical error; with the box
/// periodic in y, A and k are per unit thickness, and mdot is compared at the run's thickness,
/// Eq. 10). Returns the row or the reason there is none.
pub fn paper_row(scene: &HopperScene) -> Result<std::result::Result<TableTwoRow, String>> {
    let base = base_name(scene);
    let catalogued = match system(base) {
        Ok(s) => s,
        Err(SceneError::UnknownSystem(_)) => {
            return Ok(Err(format!("`{}` is not a Table I system", scene.name)));
        }
        Err(e) => return Err(e.into()),
    };
    let mut want = catalogued.at_scale(scene.scale);
    want.seed = scene.seed;
    want.dt = scene.dt;
    want.geometry.l_y = scene.geometry.l_y;
    if want != *scene {
        return Ok(Err(format!(
            "scene `{}` differs from Table I's {base} at {} scale",
            scene.name,
            scene.scale.name()
        )));
    }
    match table_two_row(base)? {
        Some(row) => Ok(Ok(row)),
        None => Ok(Err(format!("{base} has no Table II row"))),
    }
}

/// Savage's A with k +- its standard error: half the change of A, as its standard error.
fn a_savage_se(s: &SystemResult) -> Option<f64> {
    let sum = &s.analysis.summary;
    let k = sum.k_fitted?;
    let (k, se) = (k.value, k.se.filter(|e| e.is_finite())?);
    let a = |k: f64| {
        SavageModel::new(k, s.scene.savage_exit_radius(), sum.r2_cm, 1.0, s.scene.g)
            .ok()
            .map(|m| m.velocity_constant())
    };
    Some(0.5 * (a(k + se)? - a(k - se)?).abs())
}

/// The time step and the thickness against Table I's at the run's scale, when they differ, as
/// ratios (so that the systems of one study share the note): e.g. `dt = t_col/15 (Table I:
/// t_col/50)`, `L_y = 5 d_p (Table I at full scale: 10 d_p; ...)`, joined by `; `.
fn numerics_note(scene: &HopperScene) -> String {
    let Ok(catalogued) = system(base_name(scene)) else {
        return String::new();
    };
    let mut notes = Vec::new();
    if (scene.dt - catalogued.dt).abs() > 1e-12 * catalogued.dt {
        let t_col = scene.collision_time();
        notes.push(format!(
            "dt = t_col/{:.0} (Table I: t_col/{:.0})",
            t_col / scene.dt,
            t_col / catalogued.dt
        ));
    }
    let at_scale = catalogued.at_scale(scene.scale);
    let (l_y, want) = (scene.geometry.l_y, at_scale.geometry.l_y);
    if (l_y - want).abs() > 1e-9 * want {
        let d_p = scene.particles.d_p;
        notes.push(format!(
            "L_y = {} d_p (Table I at {} scale: {} d_p; mdot compared at the run's thickness, \
             Eq. 10)",
            ratio_text(l_y / d_p),
            scene.scale.name(),
            ratio_text(want / d_p)
        ));
    }
    notes.join("; ")
}

/// A ratio to three decimals, without trailing zeros (`5`, `7.5`, `6.667`).
fn ratio_text(x: f64) -> String {
    let t = format!("{x:.3}");
    t.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Thickness of the run over that of its Table I system (1 when it is not one): the paper's
/// mdot is compared at the run's thickness, since mdot = rho A theta_w L_y (Eq. 10).
/// L_y of the scene over its Table I system's (1 for a scene of no Table I system): what
/// Table II's mdot is scaled by to compare it at the scene's thickness (Eq. 10).
pub fn thickness_ratio(scene: &HopperScene) -> f64 {
    system(base_name(scene)).map_or(1.0, |c| scene.geometry.l_y / c.geometry.l_y)
}

/// How a reduced-scale row's mdot is compared.
const THICKNESS_NOTE: &str =
    " (mdot against the paper's at the run's thickness: times L_y / L_y(Table I), Eq. 10)";

/// One system's row.
pub fn row(s: &SystemResult) -> Result<TableTwoRunRow> {
    let sum = &s.analysis.summary;
    let paper = paper_row(&s.scene)?;
    let p = paper.as_ref().ok();
    Ok(TableTwoRunRow {
        system: s.name.clone(),
        scene: s.scene.name.clone(),
        scale: s.scene.scale.name().to_string(),
        runs: sum.runs,
        paper_system: p.map(|r| r.system.clone()),
        paper_note: paper.as_ref().err().cloned().unwrap_or_default(),
        numerics_note: numerics_note(&s.scene),
        k_fitted: Compared::of(sum.k_fitted, p.map(|r| r.k_fitted)),
        a_fitted: Compared::of(sum.a_fitted, p.map(|r| r.a_fitted)),
        a_savage: Compared::new(sum.a_savage, a_savage_se(s), p.map(|r| r.a_savage)),
        mdot_g_per_s: Compared::of(
            sum.mdot_g_per_s,
            p.map(|r| r.mdot * thickness_ratio(&s.scene)),
        ),
        error_source: if sum.runs >= 2 {
            format!("seed-to-seed spread over {} runs", sum.runs)
        } else {
            "one run: fit errors (A, k), batch means over time (mdot)".to_string()
        },
    })
}

/// Table II from an analysed study. Refuses a study with no system analysed (naming the
/// failures).
pub fn table_two_from_study(study: &Study) -> Result<TableTwoFromRuns> {
    if study.systems.is_empty() {
        let why: Vec<String> = study
            .failures
            .iter()
            .map(|f| format!("{}: {}", f.name, f.error))
            .collect();
        bail!(
            "{}: no system could be analysed\n{}",
            study.dirs_text(),
            why.join("\n")
        );
    }
    Ok(TableTwoFromRuns {
        runs_dirs: study.dirs.clone(),
        rows: study.systems.iter().map(row).collect::<Result<_>>()?,
        failures: study
            .failures
            .iter()
            .map(|f| TableTwoFailure {
                system: f.name.clone(),
                error: f.error.clone(),
            })
            .collect(),
    })
}

/// The four compared quantities of a row, with their column stems and precision.
fn quantities(r: &TableTwoRunRow) -> [(&'static str, &Compared, usize); 4] {
    [
        ("k_fitted", &r.k_fitted, 3),
        ("A_fitted", &r.a_fitted, 2),
        ("A_savage", &r.a_savage, 2),
        ("mdot_g_per_s", &r.mdot_g_per_s, 2),
    ]
}

fn value_pm(c: &Compared, prec: usize, pm: &str) -> String {
    match (c.value, c.se) {
        (Some(v), Some(e)) => format!("{v:.prec$}{pm}{e:.prec$}"),
        (Some(v), None) => format!("{v:.prec$}"),
        _ => "-".into(),
    }
}

fn opt(v: Option<f64>, prec: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.prec$}"))
}

fn pct(v: Option<f64>, percent: &str) -> String {
    v.map_or("-".into(), |v| format!("{:+.1}{percent}", 100.0 * v))
}

impl TableTwoFromRuns {
    /// A Markdown table: per quantity the measured value +- standard error, the paper's value
    /// and the relative difference.
    pub fn markdown(&self) -> String {
        let headers = [
            "system",
            "scene",
            "runs",
            "k",
            "k paper",
            "diff",
            "A (cm^2/s)",
            "A paper",
            "diff",
            "A_savage (cm^2/s)",
            "A_savage paper",
            "diff",
            "mdot (g/s)",
            "mdot paper",
            "diff",
        ];
        let rows: Vec<Vec<String>> = self
            .rows
            .iter()
            .map(|r| {
                let mut cells = vec![r.system.clone(), r.scene.clone(), r.runs.to_string()];
                for (_, c, prec) in quantities(r) {
                    cells.push(value_pm(c, prec, " +- "));
                    cells.push(opt(c.paper, prec));
                    cells.push(pct(c.rel_diff, " %"));
                }
                cells
            })
            .collect();
        let mut s = markdown(&headers, &rows);
        // One line for what every row shares, one per row for the rest.
        let compared: Vec<&TableTwoRunRow> = self
            .rows
            .iter()
            .filter(|r| r.paper_note.is_empty())
            .collect();
        let scales: Vec<&str> = compared.iter().map(|r| r.scale.as_str()).collect();
        let shared_scale = compared.len() > 1 && scales.iter().all(|x| *x == scales[0]);
        if shared_scale && scales[0] != "full" {
            s.push_str(&format!(
                "\nAll systems compared: {} scale, against the paper's full-scale values{}.\n",
                scales[0], THICKNESS_NOTE
            ));
        }
        for r in &self.rows {
            if !r.paper_note.is_empty() {
                s.push_str(&format!(
                    "\n{}: no paper values ({}).\n",
                    r.system, r.paper_note
                ));
            } else if r.scale != "full" && !shared_scale {
                s.push_str(&format!(
                    "\n{}: {} scale, compared with the paper's full-scale values{}.\n",
                    r.system, r.scale, THICKNESS_NOTE
                ));
            }
        }
        for (note, systems) in self.shared(|r| &r.numerics_note) {
            s.push_str(&format!("\n{}: {note}.\n", systems.join(", ")));
        }
        for f in &self.failures {
            s.push_str(&format!("\n{}: not analysed: {}\n", f.system, f.error));
        }
        match self.shared(|r| &r.error_source).as_slice() {
            [] => {}
            [(source, _)] => s.push_str(&format!("\nErrors: {source}.\n")),
            groups => {
                for (source, systems) in groups {
                    s.push_str(&format!("\nErrors, {}: {source}.\n", systems.join(", ")));
                }
            }
        }
        s
    }

    /// The rows' non-empty values of `field`, each with the systems that share it, in row
    /// order (one note line per value instead of one per row).
    fn shared<'a>(
        &'a self,
        field: impl Fn(&'a TableTwoRunRow) -> &'a String,
    ) -> Vec<(&'a str, Vec<&'a str>)> {
        let mut groups: Vec<(&str, Vec<&str>)> = Vec::new();
        for r in self.rows.iter().filter(|r| !field(r).is_empty()) {
            match groups.iter_mut().find(|(v, _)| *v == field(r).as_str()) {
                Some((_, systems)) => systems.push(&r.system),
                None => groups.push((field(r), vec![&r.system])),
            }
        }
        groups
    }

    /// A LaTeX `tabular` of the same content.
    pub fn latex(&self) -> String {
        let esc = |t: &str| t.replace('_', "\\_").replace('%', "\\%");
        let mut s = String::from(
            "\\begin{tabular}{llr rrr rrr rrr rrr}\n\\hline\n\
             System & Scene & Runs & $k$ & paper & diff & $A$ (cm$^2$/s) & paper & diff & \
             $A_\\mathrm{Savage}$ (cm$^2$/s) & paper & diff & $\\dot m$ (g/s) & paper & diff \\\\\n\
             \\hline\n",
        );
        for r in &self.rows {
            let mut cells = vec![esc(&r.system), esc(&r.scene), r.runs.to_string()];
            for (_, c, prec) in quantities(r) {
                cells.push(format!("${}$", value_pm(c, prec, " \\pm ")));
                cells.push(opt(c.paper, prec));
                cells.push(pct(c.rel_diff, "\\%"));
            }
            s.push_str(&cells.join(" & "));
            s.push_str(" \\\\\n");
        }
        s.push_str("\\hline\n\\end{tabular}\n");
        s
    }

    /// The table as a polars frame: per quantity `<q>`, `<q>_se`, `<q>_paper`,
    /// `<q>_rel_diff` (NaN where absent).
    pub fn frame(&self) -> Result<polars::prelude::DataFrame> {
        let text = |f: &dyn Fn(&TableTwoRunRow) -> String| -> Vec<String> {
            self.rows.iter().map(f).collect()
        };
        let mut cols = vec![
            TableColumn::Str("system", text(&|r| r.system.clone())),
            TableColumn::Str("scene", text(&|r| r.scene.clone())),
            TableColumn::Str("scale", text(&|r| r.scale.clone())),
            TableColumn::F64("runs", self.rows.iter().map(|r| r.runs as f64).collect()),
        ];
        const NAMES: [[&str; 4]; 4] = [
            [
                "k_fitted",
                "k_fitted_se",
                "k_fitted_paper",
                "k_fitted_rel_diff",
            ],
            [
                "A_fitted",
                "A_fitted_se",
                "A_fitted_paper",
                "A_fitted_rel_diff",
            ],
            [
                "A_savage",
                "A_savage_se",
                "A_savage_paper",
                "A_savage_rel_diff",
            ],
            [
                "mdot_g_per_s",
                "mdot_g_per_s_se",
                "mdot_g_per_s_paper",
                "mdot_g_per_s_rel_diff",
            ],
        ];
        for (q, names) in NAMES.iter().enumerate() {
            let pick = |f: &dyn Fn(&Compared) -> Option<f64>| -> Vec<f64> {
                self.rows
                    .iter()
                    .map(|r| f(quantities(r)[q].1).unwrap_or(f64::NAN))
                    .collect()
            };
            cols.push(TableColumn::F64(names[0], pick(&|c| c.value)));
            cols.push(TableColumn::F64(names[1], pick(&|c| c.se)));
            cols.push(TableColumn::F64(names[2], pick(&|c| c.paper)));
            cols.push(TableColumn::F64(names[3], pick(&|c| c.rel_diff)));
        }
        cols.push(TableColumn::Str(
            "paper_note",
            text(&|r| r.paper_note.clone()),
        ));
        cols.push(TableColumn::Str(
            "numerics_note",
            text(&|r| r.numerics_note.clone()),
        ));
        cols.push(TableColumn::Str(
            "error_source",
            text(&|r| r.error_source.clone()),
        ));
        frame(cols)
    }

    /// Writes the table: to one file when `out` ends in `.md`, `.csv`, `.parquet` or `.tex`,
    /// else into the folder `out` as `table2.md`, `table2.csv` and `table2.tex`. Returns the
    /// files written.
    pub fn write(&self, out: &Path) -> Result<Vec<PathBuf>> {
        let ext = out
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let files: Vec<PathBuf> = match ext.as_deref() {
            Some("md" | "csv" | "parquet" | "tex") => vec![out.to_path_buf()],
            Some(other) => bail!(
                "{}: unknown table format `.{other}`; expected .md, .csv, .parquet, .tex or a folder",
                out.display()
            ),
            None => ["table2.md", "table2.csv", "table2.tex"]
                .iter()
                .map(|f| out.join(f))
                .collect(),
        };
        for f in &files {
            if let Some(dir) = f.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("creating {}", dir.display()))?;
            }
            match f.extension().and_then(|e| e.to_str()) {
                Some("md") => std::fs::write(f, self.markdown()),
                Some("tex") => std::fs::write(f, self.latex()),
                _ => {
                    write_table(&mut self.frame()?, f)?;
                    Ok(())
                }
            }
            .with_context(|| format!("writing {}", f.display()))?;
        }
        Ok(files)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catalogued_scenes_match_and_changed_ones_do_not() {
        let s2 = system("S2").unwrap();
        assert_eq!(paper_row(&s2).unwrap().unwrap().a_fitted, 103.315);
        let mut ci = s2.at_scale(crate::scene::Scale::Ci);
        ci.seed = 7;
        assert_eq!(paper_row(&ci).unwrap().unwrap().system, "S2");
        // The time step is numerics: compared all the same, and said so.
        let mut coarse = ci.clone();
        coarse.dt = ci.dt * 10.0 / 3.0;
        assert_eq!(paper_row(&coarse).unwrap().unwrap().system, "S2");
        assert!(
            numerics_note(&coarse).contains("t_col/15"),
            "{}",
            numerics_note(&coarse)
        );
        assert!(numerics_note(&ci).is_empty());
        // So is the thickness (A and k are per unit thickness, mdot is scaled by Eq. 10).
        let mut thin = system("S2").unwrap();
        thin.geometry.l_y = 0.5;
        assert_eq!(paper_row(&thin).unwrap().unwrap().system, "S2");
        assert!((thickness_ratio(&thin) - 0.5).abs() < 1e-12);
        let note = numerics_note(&thin);
        assert!(
            note.contains("L_y = 5 d_p") && note.contains("full scale: 10 d_p"),
            "{note}"
        );
        assert!(numerics_note(&system("S2").unwrap()).is_empty());
        let mut changed = ci.clone();
        changed.geometry.d0 = 0.9;
        assert!(
            paper_row(&changed)
                .unwrap()
                .unwrap_err()
                .contains("differs")
        );
        let mut custom = s2;
        custom.name = "wide".into();
        assert!(
            paper_row(&custom)
                .unwrap()
                .unwrap_err()
                .contains("not a Table I")
        );
    }

    #[test]
    fn relative_difference_and_missing_values() {
        let c = Compared::new(Some(110.0), Some(f64::NAN), Some(100.0));
        assert!((c.rel_diff.unwrap() - 0.1).abs() < 1e-12);
        assert_eq!(c.se, None);
        assert_eq!(Compared::new(None, None, Some(1.0)).rel_diff, None);
        assert_eq!(value_pm(&c, 1, " +- "), "110.0");
        assert_eq!(pct(c.rel_diff, " %"), "+10.0 %");
    }
}
