//! Work-precision figures: error against cost, for the theory solvers (the rows `hopper-fit
//! bench theory` measures) and for the native DEM's model settings (the `settings.csv` of
//! `hopper-fit bench settings`).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::spec::{Axis, Figure, LegendAt, Mark, Panel, Series, XyPanel};
use super::{Made, skip};
use crate::io::table::{f64_column, markdown, read_table, str_column};

/// One measured case of a solver: which curve it belongs to, its cost and its error.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkPoint {
    /// Curve name (e.g. `linear, dopri5`); points of one curve are joined in cost order.
    pub curve: String,
    /// Cost (e.g. microseconds per solve).
    pub cost: f64,
    /// Error (e.g. max relative error against the reference).
    pub error: f64,
}

/// Fig. "work precision" of the theory solvers: error against time per solve, log-log, one
/// curve per law and method (the Eq. 19 approximation is one point per law).
pub fn theory_solvers(points: &[WorkPoint], caption: &str) -> Made {
    const NAME: &str = "work_precision_theory";
    let usable: Vec<&WorkPoint> = points
        .iter()
        .filter(|p| p.cost > 0.0 && p.error > 0.0)
        .collect();
    if usable.is_empty() {
        return Err(skip(NAME, "no solver timings with a positive error"));
    }
    let mut curves: Vec<&str> = Vec::new();
    for p in &usable {
        if !curves.contains(&p.curve.as_str()) {
            curves.push(&p.curve);
        }
    }
    let mut panel = XyPanel::new(
        caption,
        Axis::log("time per solve (µs)"),
        Axis::log("max |σ_rr - σ_ref| / max σ_ref (-)"),
    )
    .legend_at(LegendAt::UpperRight);
    for (i, c) in curves.iter().enumerate() {
        let mut pts: Vec<&&WorkPoint> = usable.iter().filter(|p| p.curve == *c).collect();
        pts.sort_by(|a, b| a.cost.total_cmp(&b.cost));
        let x: Vec<f64> = pts.iter().map(|p| p.cost).collect();
        let y: Vec<f64> = pts.iter().map(|p| p.error).collect();
        let mark = if pts.len() == 1 {
            Mark::Square
        } else {
            Mark::LineCircle
        };
        panel = panel.with(Series::new(c, &x, &y, mark, i));
    }
    Ok(Figure::new(
        NAME,
        "Work precision: μ-I solvers (Eq. 18 ODE, Eq. 19 approximation)",
        1,
        vec![Panel::Xy(panel)],
    ))
}

/// One measured case of `hopper-fit bench theory`: a law and solver at a tolerance, its
/// error and its cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TheoryBenchRow {
    /// Friction law of the case.
    pub law: String,
    /// dopri5, dop853 or approx (Eq. 19).
    pub method: String,
    /// ODE relative tolerance (approx: root tolerance in ln I).
    pub rtol: f64,
    /// max |sigma_rr - sigma_rr_ref| / max sigma_rr_ref over the profile.
    pub max_rel_error: f64,
    /// Right-hand-side evaluations per solve (approx: none reported).
    pub num_eval: Option<u64>,
    /// Median wall time per solve (microseconds).
    pub time_per_solve_us: f64,
}

/// What `hopper-fit bench theory --json` writes, and what `plot` and `report` read back (the
/// repository's own measurement is `benches/results/theory.json`), so that a report shows a
/// measurement with its machine rather than timing the solvers on the spot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TheoryBench {
    /// The machine it was measured on (CPU model and cores), when known.
    #[serde(default)]
    pub machine: Option<String>,
    /// Profile points per solve.
    pub points: usize,
    /// Reference: Dop853 at this rtol.
    pub reference_rtol: f64,
    /// max relative difference of the Dopri5 and Dop853 references (their own uncertainty).
    pub reference_spread: Vec<(String, f64)>,
    /// The measured cases.
    pub rows: Vec<TheoryBenchRow>,
    /// Median time per Savage profile point, Eq. 11 (nanoseconds).
    pub savage_ns_per_point: f64,
    /// A prediction of A without a run (`predict --closure shift_law`), when measured.
    #[serde(default)]
    pub prediction: Option<PredictionBench>,
}

/// The cost and the numerical error of one prediction of A (the closed mu-I model).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PredictionBench {
    /// The system.
    pub system: String,
    /// The closure and its rheology source, e.g. `shift_law (chute)`.
    pub closure: String,
    /// Predicted A at the default tolerances (cm^2/s).
    #[serde(rename = "A_predicted")]
    pub a_predicted: f64,
    /// Eq. 18 solves of one prediction.
    pub solves: usize,
    /// Median time of one prediction (ms).
    pub time_ms: f64,
    /// rtol of the Eq. 18 integration and relative tolerance of the root in A.
    pub rtol_ode: f64,
    /// Relative tolerance of the root in A (of the bracket's upper end).
    pub rtol_a: f64,
    /// |A - A_ref| / A_ref against a prediction with the integration at rtol 1e-12.
    pub rel_error: f64,
}

impl TheoryBench {
    /// Reads the JSON of `bench theory --json`; the error names the file and what is wrong.
    pub fn read(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        serde_json::from_str(&text).map_err(|e| {
            format!(
                "{}: not the JSON of `hopper-fit bench theory --json`: {e}",
                path.display()
            )
        })
    }

    /// The measured rows as a Markdown table: law, method, rtol, max relative error of
    /// sigma_rr against the reference (Eq. 18 solved at the reference tolerance),
    /// right-hand-side evaluations and time per solve (us).
    pub fn markdown_table(&self) -> String {
        let rows: Vec<Vec<String>> = self
            .rows
            .iter()
            .map(|r| {
                vec![
                    r.law.clone(),
                    r.method.clone(),
                    format!("{:.0e}", r.rtol),
                    format!("{:.2e}", r.max_rel_error),
                    r.num_eval.map_or("-".into(), |n| n.to_string()),
                    format!("{:.1}", r.time_per_solve_us),
                ]
            })
            .collect();
        markdown(
            &[
                "law",
                "method",
                "rtol",
                "max rel. error",
                "RHS evals",
                "time/solve (us)",
            ],
            &rows,
        )
    }

    /// The theory-solver work-precision figure of this measurement.
    pub fn figure(&self) -> Made {
        let points: Vec<WorkPoint> = self
            .rows
            .iter()
            .map(|r| WorkPoint {
                // The law names carry their constants; the caption gives them.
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
                "S2, A = Table II, linear μ = 0.36 + 0.7 I or Jop; {} radii; ref. Dop853 rtol {:e}{}",
                self.points,
                self.reference_rtol,
                self.machine
                    .as_deref()
                    .map_or(String::new(), |m| format!("; {m}"))
            ),
        )
    }
}

/// One row of `settings.csv` (`hopper-fit bench settings`): a DEM setting's cost and its
/// results with standard errors.
#[derive(Debug, Clone, PartialEq)]
pub struct SettingPoint {
    /// Setting name (`base`, `dt25`, `kn0.1`, ...).
    pub setting: String,
    /// Mean wall time per run (s).
    pub wall_s: f64,
    /// mdot (g/s) and its se.
    pub mdot: (f64, f64),
    /// A (cm^2/s) and its se.
    pub a: (f64, f64),
    /// k and its se.
    pub k: (f64, f64),
    /// Thickness L_y / d_p of the setting's scene.
    pub ly_over_dp: f64,
    /// Row status (`ok` or the error).
    pub status: String,
}

/// Reads `settings.csv`; errors name the file and the missing column.
pub fn read_settings_csv(path: &Path) -> Result<Vec<SettingPoint>, String> {
    const EXPECTED: &str = "the settings.csv of `hopper-fit bench settings`";
    let df = read_table(path).map_err(|e| format!("{e:#}"))?;
    let num = |name: &str| f64_column(&df, name, path, EXPECTED).map_err(|e| format!("{e:#}"));
    let text = |name: &str| str_column(&df, name, path, EXPECTED).map_err(|e| format!("{e:#}"));
    let (setting, status) = (text("setting")?, text("status")?);
    let (wall, mdot, mdot_se) = (num("wall_s")?, num("mdot_g_per_s")?, num("mdot_se")?);
    let (a, a_se, k, k_se) = (num("A")?, num("A_se")?, num("k")?, num("k_se")?);
    let ly = num("ly_over_dp")?;
    Ok((0..df.height())
        .map(|i| SettingPoint {
            setting: setting[i].clone(),
            wall_s: wall[i],
            mdot: (mdot[i], mdot_se[i]),
            a: (a[i], a_se[i]),
            k: (k[i], k_se[i]),
            ly_over_dp: ly[i],
            status: status[i].clone(),
        })
        .collect())
}

/// A value and its se of a setting.
type Getter = fn(&SettingPoint) -> (f64, f64);

/// Fig. "work precision" of the DEM settings: each setting's relative difference from the
/// base setting in mdot, A and k (+- the combined standard error) against its wall time per
/// run.
pub fn dem_settings(rows: &[SettingPoint], source: &str) -> Made {
    const NAME: &str = "work_precision_dem";
    let ok: Vec<&SettingPoint> = rows
        .iter()
        .filter(|r| r.status == "ok" && r.wall_s > 0.0)
        .collect();
    let Some(base) = ok.iter().find(|r| r.setting == "base") else {
        return Err(skip(
            NAME,
            format!("{source}: no `base` setting with status ok"),
        ));
    };
    if ok.len() < 2 {
        return Err(skip(
            NAME,
            format!("{source}: fewer than 2 settings with status ok"),
        ));
    }
    let mut panels = Vec::new();
    let parts: [(&str, Getter); 3] = [("mdot", |r| r.mdot), ("A", |r| r.a), ("k", |r| r.k)];
    let captions = [
        "mdot at the base's thickness (Eq. 10)",
        "A (Eq. 4)",
        "k (central region)",
    ];
    for (j, (what, get)) in parts.into_iter().enumerate() {
        let (b, b_se) = get(base);
        let mut p = XyPanel::new(
            &format!("({}) {}", (b'a' + j as u8) as char, captions[j]),
            Axis::log("wall time per run (s)"),
            Axis::linear(&format!("({what} - {what}_base) / {what}_base (-)")),
        )
        .legend_at(LegendAt::UpperRight);
        for (i, r) in ok.iter().enumerate() {
            let (mut v, mut se) = get(r);
            if j == 0 {
                // mdot is proportional to L_y (Eq. 10): compared at the base's thickness.
                let scale = base.ly_over_dp / r.ly_over_dp;
                (v, se) = (v * scale, se * scale);
            }
            let d = (v - b) / b;
            let e = if r.setting == "base" {
                se / b
            } else {
                (se * se + b_se * b_se).sqrt() / b.abs()
            };
            p = p.with(
                Series::new(&r.setting, &[r.wall_s], &[d], Mark::nth_marker(i + 1), i)
                    .with_y_err(&[e]),
            );
        }
        p = p.with(Series::new(
            "",
            &[
                ok.iter().map(|r| r.wall_s).fold(f64::INFINITY, f64::min),
                ok.iter().map(|r| r.wall_s).fold(0.0, f64::max),
            ],
            &[0.0, 0.0],
            Mark::Dashed,
            8,
        ));
        panels.push(Panel::Xy(p));
    }
    Ok(Figure::new(
        NAME,
        &format!("Work precision: native DEM settings against the base setting ({source})"),
        3,
        panels,
    ))
}
