//! `hopper-fit bench settings`: speed against error of the native DEM's model settings
//! (model only what a scene needs). One base scene (default S2 at scale ci) is run
//! with the time step at t_col/50 (the catalogue's dt), t_col/25 and t_col/15; with 0.1x the
//! stiffness kn (walls too, dampings by its square root so e stays 0.88, dt the same fraction
//! of the new t_col); and with the other thickness of {10 d_p, 5 d_p}. Every run goes through
//! `simulate`'s code path ([`crate::dem::simulate`]) and the one analysis pipeline
//! ([`crate::analysis`]); each setting's seeds are also averaged by that pipeline.
//!
//! Files in `--out DIR`:
//! - `runs/<setting>/seed<N>/`: each run folder as `simulate --analyze` writes it; a complete
//!   run whose scene.toml matches is reused, so an interrupted sweep resumes, and `--settings`
//!   runs a subset in one process.
//! - `settings_runs.csv`: one row per run, columns `setting, dt_over_tcol, tcol_over_dt,
//!   kn_factor, ly_over_dp, seed, particles, steps, wall_s, particle_steps, mdot_g_per_s,
//!   mdot_se, A, A_se, k, k_se, status` (mdot in g/s, A in cm^2/s, k dimensionless, wall time in
//!   s; the se are the analysis's single-run errors: batch means over time blocks for mdot, the
//!   fits' own for A and k; `status` is `ok` or the error).
//! - `settings.csv` (and `.md`, `.json`): one row per setting, columns `setting, dt_over_tcol,
//!   tcol_over_dt, kn_factor, ly_over_dp, seeds, particles, wall_s, particle_steps,
//!   mdot_g_per_s, mdot_se, A, A_se, k, k_se, d_mdot, d_A, d_k, z_mdot, z_A, z_k, inside,
//!   status`: values of the seeds averaged by the analysis pipeline; wall_s and particle_steps
//!   are means per run; `d_x` = x - x_base, with mdot first scaled to the base's thickness
//!   (mdot is proportional to L_y, Eq. 10); `z_x` = |d_x| / sqrt(se_x^2 + se_x,base^2);
//!   `inside` = all three z within `--sigmas`. The se of a setting with several seeds is the
//!   largest of the pipeline's, the spread of the per-seed values / sqrt(seeds) and the
//!   single-run errors combined, sqrt(sum se_i^2) / seeds: with two or three seeds the spread
//!   alone has too few degrees of freedom to be trusted, and the single-run errors alone miss
//!   the seed-to-seed variation.
//!
//! The verdict rule: on each axis (time step, stiffness, thickness) the reference is the most
//! faithful setting (smallest dt/t_col, 1x kn, thickest slab); the choice is the cheapest
//! setting (fewest particle-steps) whose mdot, A and k lie within `--sigmas` combined standard
//! errors of the reference.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use crate::analysis::{Estimate, Summary, mean_se};
use crate::analysis::{MainJobOptions, run_folder_analysis};
use crate::io::table::markdown;
use crate::io::table::{TableColumn, frame, write_table};
use crate::runner::{ctrl_c_flag, thread_pool};
use crate::scene::{HopperScene, Scale, SceneOverrides, SceneSelection};

/// Arguments of `bench settings`.
#[derive(Debug, Args)]
pub struct BenchSettingsArgs {
    /// The base scene (default: S2 at scale ci).
    #[arg(skip)]
    pub scene: SceneSelection,
    /// Seeds per setting (1..=N; the scene's own seed is not used).
    #[arg(long, default_value_t = 2)]
    pub seeds: u64,
    /// Seeds of the base setting, when more than --seeds (for its seed-to-seed spread).
    #[arg(long)]
    pub base_seeds: Option<u64>,
    /// Only these settings (comma-separated names: base,dt25,dt15,kn0.1,ly10 or ly5), for
    /// instance one per process; the tables then hold only these. A later call with all
    /// settings reuses the complete runs and writes the whole table.
    #[arg(long, value_delimiter = ',')]
    pub settings: Option<Vec<String>>,
    /// Worker threads per run (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder (runs and tables); complete runs found there are reused.
    #[arg(long)]
    pub out: PathBuf,
    /// Re-run every run even when a complete one is in --out.
    #[arg(long)]
    pub force: bool,
    /// A difference is inside the statistical error when |d| <= SIGMAS x the combined se.
    #[arg(long, default_value_t = 2.0)]
    pub sigmas: f64,
    /// Print the result as JSON instead of Markdown.
    #[arg(long)]
    pub json: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Which model setting a run varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// The base scene.
    Base,
    /// Time step.
    Dt,
    /// Stiffness kn.
    Kn,
    /// Thickness L_y.
    Ly,
}

/// One model setting of the sweep, relative to the base scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Setting {
    /// Name (also the folder under runs/).
    pub name: String,
    /// What it varies.
    pub axis: Axis,
    /// t_col / dt; `None`: the base scene's dt (scaled with t_col when kn changes).
    pub tcol_over_dt: Option<f64>,
    /// Multiple of kn.
    pub kn_factor: f64,
    /// L_y / d_p.
    pub ly_over_dp: f64,
}

impl Setting {
    /// The base scene with this setting applied (seed set too).
    pub fn scene(&self, base: &HopperScene, seed: u64) -> Result<HopperScene> {
        let mut s = base.with_overrides(&SceneOverrides {
            kn_factor: (self.kn_factor != 1.0).then_some(self.kn_factor),
            l_y: Some(self.ly_over_dp * base.particles.d_p),
            ..Default::default()
        })?;
        if let Some(n) = self.tcol_over_dt {
            s = s.with_overrides(&SceneOverrides {
                dt: Some(s.collision_time() / n),
                ..Default::default()
            })?;
        }
        s.seed = seed;
        Ok(s)
    }
}

/// The settings of the study for a base scene: base (its own dt, about t_col/50, and its own
/// L_y), dt = t_col/25 and t_col/15, 0.1x kn, and L_y = 10 d_p or 5 d_p, whichever the base
/// does not have.
pub fn study_settings(base: &HopperScene) -> Vec<Setting> {
    let ly = base.geometry.l_y / base.particles.d_p;
    let other_ly = if (ly - 10.0).abs() < 1e-9 { 5.0 } else { 10.0 };
    let s = |name: String, axis, tcol_over_dt, kn_factor, ly_over_dp| Setting {
        name,
        axis,
        tcol_over_dt,
        kn_factor,
        ly_over_dp,
    };
    vec![
        s("base".into(), Axis::Base, None, 1.0, ly),
        s("dt25".into(), Axis::Dt, Some(25.0), 1.0, ly),
        s("dt15".into(), Axis::Dt, Some(15.0), 1.0, ly),
        s("kn0.1".into(), Axis::Kn, None, 0.1, ly),
        s(format!("ly{other_ly}"), Axis::Ly, None, 1.0, other_ly),
    ]
}

/// One run of one setting.
#[derive(Debug, Clone, Serialize)]
pub struct RunRow {
    /// Setting name.
    pub setting: String,
    /// Seed.
    pub seed: u64,
    /// dt / t_col of the run.
    pub dt_over_tcol: f64,
    /// kn multiple.
    pub kn_factor: f64,
    /// L_y / d_p.
    pub ly_over_dp: f64,
    /// Grains after the arc cut.
    pub particles: f64,
    /// Time steps.
    pub steps: f64,
    /// Wall-clock seconds of the simulation (without the analysis).
    pub wall_s: f64,
    /// Particle-steps (sum over steps of the grains present).
    pub particle_steps: f64,
    /// The analysis's results (NaN where it failed).
    pub values: Values,
    /// `ok`, or what failed.
    pub status: String,
}

/// mdot (g/s), A (cm^2/s, Eq. 4) and k with their standard errors.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Values {
    /// Mass flow rate (g/s).
    pub mdot_g_per_s: f64,
    /// Its se.
    pub mdot_se: f64,
    /// A of v_r = -A/r (cm^2/s).
    #[serde(rename = "A")]
    pub a: f64,
    /// Its se.
    #[serde(rename = "A_se")]
    pub a_se: f64,
    /// Stress ratio k.
    pub k: f64,
    /// Its se.
    pub k_se: f64,
}

impl Values {
    const MISSING: Self = Self {
        mdot_g_per_s: f64::NAN,
        mdot_se: f64::NAN,
        a: f64::NAN,
        a_se: f64::NAN,
        k: f64::NAN,
        k_se: f64::NAN,
    };

    fn from_summary(s: &Summary) -> Self {
        let v = |x: Option<f64>| x.unwrap_or(f64::NAN);
        let (mdot, mdot_se) = Estimate::split(s.mdot_g_per_s);
        let (a, a_se) = Estimate::split(s.a_fitted);
        let (k, k_se) = Estimate::split(s.k_fitted);
        Self {
            mdot_g_per_s: v(mdot),
            mdot_se: v(mdot_se),
            a: v(a),
            a_se: v(a_se),
            k: v(k),
            k_se: v(k_se),
        }
    }

    /// mdot, A and k all measured.
    fn complete(&self) -> bool {
        self.triples().iter().all(|(v, _)| v.is_finite())
    }

    fn triples(&self) -> [(f64, f64); 3] {
        [
            (self.mdot_g_per_s, self.mdot_se),
            (self.a, self.a_se),
            (self.k, self.k_se),
        ]
    }

    /// Differences from `other` and |d| / combined se, for mdot, A, k; mdot (and its se) is
    /// first multiplied by `mdot_scale`.
    fn compare(&self, other: &Values, mdot_scale: f64) -> ([f64; 3], [f64; 3]) {
        let (mut a, b) = (self.triples(), other.triples());
        a[0] = (a[0].0 * mdot_scale, a[0].1 * mdot_scale);
        let d: [f64; 3] = std::array::from_fn(|i| a[i].0 - b[i].0);
        let z: [f64; 3] = std::array::from_fn(|i| d[i].abs() / a[i].1.hypot(b[i].1));
        (d, z)
    }
}

/// One setting, its seeds averaged.
#[derive(Debug, Clone, Serialize)]
pub struct SettingRow {
    /// The setting.
    pub setting: Setting,
    /// dt / t_col.
    pub dt_over_tcol: f64,
    /// Seeds averaged.
    pub seeds: usize,
    /// Mean grains after the cut.
    pub particles: f64,
    /// Mean wall seconds per run.
    pub wall_s: f64,
    /// Mean particle-steps per run.
    pub particle_steps: f64,
    /// Averaged values (se: see the module doc).
    pub values: Values,
    /// Differences from the base: mdot, A, k.
    pub diff: [f64; 3],
    /// |diff| / combined se: mdot, A, k.
    pub z: [f64; 3],
    /// All three z within the threshold.
    pub inside: bool,
    /// `ok`, or what failed.
    pub status: String,
}

impl SettingRow {
    /// Differences from `other` and |d| / combined se for mdot, A and k; mdot is compared at
    /// `other`'s thickness (mdot = rho A theta_w L_y, Eq. 10, is proportional to L_y).
    fn compare(&self, other: &SettingRow) -> ([f64; 3], [f64; 3]) {
        let scale = other.setting.ly_over_dp / self.setting.ly_over_dp;
        self.values.compare(&other.values, scale)
    }
}

/// The verdict on one axis.
#[derive(Debug, Clone, Serialize)]
pub struct AxisVerdict {
    /// The axis.
    pub axis: Axis,
    /// The most faithful setting of the axis.
    pub reference: String,
    /// Settings of the axis within the error of the reference.
    pub acceptable: Vec<String>,
    /// The cheapest of them (fewest particle-steps).
    pub choice: Option<String>,
}

/// The whole study.
#[derive(Debug, Clone, Serialize)]
pub struct SettingsReport {
    /// Base scene name.
    pub scene: String,
    /// t_col of the base scene (s).
    pub t_col_s: f64,
    /// Threshold in combined standard errors.
    pub sigmas: f64,
    /// One row per setting.
    pub settings: Vec<SettingRow>,
    /// One row per run.
    pub runs: Vec<RunRow>,
    /// Per axis.
    pub verdict: Vec<AxisVerdict>,
    /// The rule, in words.
    pub rule: String,
}

fn seeds_of(a: &BenchSettingsArgs, s: &Setting) -> u64 {
    match (s.axis, a.base_seeds) {
        (Axis::Base, Some(n)) => n.max(a.seeds),
        _ => a.seeds,
    }
}

/// A complete earlier run of exactly `scene` in `dir`: its summary.json, or `None`.
fn reusable(dir: &Path, scene: &HopperScene) -> Result<Option<serde_json::Value>> {
    let (scene_file, summary_file) = (dir.join("scene.toml"), dir.join("summary.json"));
    if !scene_file.is_file() || !summary_file.is_file() || !dir.join("analysis").is_dir() {
        return Ok(None);
    }
    if HopperScene::load(&scene_file)? != *scene {
        bail!(
            "{} holds a run of another scene: choose another --out or pass --force",
            dir.display()
        );
    }
    let text = std::fs::read_to_string(&summary_file)
        .with_context(|| format!("reading {}", summary_file.display()))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a run summary", summary_file.display()))?;
    Ok((v["interrupted"] == false).then_some(v))
}

/// Runs (or reuses) one run; its summary.json as a value.
fn one_run(
    scene: &HopperScene,
    dir: &Path,
    force: bool,
    pool: &rayon::ThreadPool,
    stop: &AtomicBool,
    bar: &ProgressBar,
    label: &str,
) -> Result<serde_json::Value> {
    if let (false, Some(v)) = (force, reusable(dir, scene)?) {
        return Ok(v);
    }
    if dir.exists() {
        // Our own run folder, incomplete or to be redone.
        std::fs::remove_dir_all(dir).with_context(|| format!("clearing {}", dir.display()))?;
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut on_progress = |p: &crate::dem::Progress| {
        bar.set_message(format!("{label}: {}", p.message()));
    };
    let s = crate::dem::simulate(scene, dir, pool, stop, &mut on_progress)?;
    if s.interrupted {
        bail!("interrupted");
    }
    Ok(serde_json::to_value(&s)?)
}

fn num(v: &serde_json::Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or(f64::NAN)
}

fn mean(x: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = x.collect();
    v.iter().sum::<f64>() / v.len() as f64
}

/// The se of a setting (module doc): the largest of the pipeline's, the spread of the per-seed
/// values / sqrt(seeds), and the single-run errors combined, sqrt(sum se_i^2) / seeds. The
/// pipeline averages k's profile before fitting, so its k se is a fit error, not a spread.
fn setting_se(pipeline: f64, per_seed: &[(f64, f64)]) -> f64 {
    if per_seed.len() < 2 {
        return pipeline;
    }
    let values: Vec<f64> = per_seed.iter().map(|p| p.0).collect();
    let spread = mean_se(&values).1;
    let combined = per_seed.iter().map(|p| p.1 * p.1).sum::<f64>().sqrt() / per_seed.len() as f64;
    pipeline.max(spread).max(combined)
}

/// Averages a setting's complete runs through the analysis pipeline.
fn setting_values(dirs: &[PathBuf], out: &Path, runs: &[&RunRow]) -> Result<Values> {
    let dumps: Vec<String> = dirs
        .iter()
        .map(|d| d.join("dumps").display().to_string())
        .collect();
    let options = MainJobOptions {
        out: Some(out.to_path_buf()),
        force: true,
        ..Default::default()
    };
    let analysis = crate::analysis::run(&dumps, None, &options)?.analysis;
    let mut v = Values::from_summary(&analysis.summary);
    let per_seed =
        |i: usize| -> Vec<(f64, f64)> { runs.iter().map(|r| r.values.triples()[i]).collect() };
    v.mdot_se = setting_se(v.mdot_se, &per_seed(0));
    v.a_se = setting_se(v.a_se, &per_seed(1));
    v.k_se = setting_se(v.k_se, &per_seed(2));
    Ok(v)
}

/// The verdicts of each axis: reference, acceptable settings, cheapest acceptable.
pub fn verdicts(rows: &[SettingRow], sigmas: f64) -> Vec<AxisVerdict> {
    let base = rows.iter().find(|r| r.setting.axis == Axis::Base);
    let mut out = Vec::new();
    for axis in [Axis::Dt, Axis::Kn, Axis::Ly] {
        let mut on_axis: Vec<&SettingRow> =
            rows.iter().filter(|r| r.setting.axis == axis).collect();
        on_axis.extend(base);
        if on_axis.len() < 2 {
            continue;
        }
        // The most faithful: smallest dt/t_col, largest kn, thickest slab.
        let fidelity = |r: &SettingRow| match axis {
            Axis::Dt => -r.dt_over_tcol,
            Axis::Kn => r.setting.kn_factor,
            _ => r.setting.ly_over_dp,
        };
        let reference = on_axis
            .iter()
            .copied()
            .max_by(|a, b| fidelity(a).total_cmp(&fidelity(b)))
            .expect("two rows");
        let mut acceptable: Vec<&SettingRow> = on_axis
            .iter()
            .copied()
            .filter(|r| {
                r.status == "ok"
                    && (std::ptr::eq(*r, reference)
                        || r.compare(reference).1.iter().all(|z| *z <= sigmas))
            })
            .collect();
        acceptable.sort_by(|a, b| a.particle_steps.total_cmp(&b.particle_steps));
        out.push(AxisVerdict {
            axis,
            reference: reference.setting.name.clone(),
            acceptable: acceptable.iter().map(|r| r.setting.name.clone()).collect(),
            choice: acceptable.first().map(|r| r.setting.name.clone()),
        });
    }
    out
}

/// The rule the verdict applies, in words.
pub fn rule_text(sigmas: f64) -> String {
    format!(
        "Verdict rule: on each axis (time step, stiffness, thickness) pick the cheapest setting \
         (fewest particle-steps) whose mdot, A and k all lie within {sigmas} combined standard \
         errors of the axis's most faithful setting (smallest dt/t_col, 1x kn, thickest slab). \
         The axes were varied one at a time; their combination is not itself tested."
    )
}

fn runs_table(runs: &[RunRow]) -> Result<polars::prelude::DataFrame> {
    let f = |g: fn(&RunRow) -> f64| runs.iter().map(g).collect::<Vec<f64>>();
    let mut columns = vec![
        TableColumn::Str("setting", runs.iter().map(|r| r.setting.clone()).collect()),
        TableColumn::F64("dt_over_tcol", f(|r| r.dt_over_tcol)),
        TableColumn::F64("tcol_over_dt", f(|r| 1.0 / r.dt_over_tcol)),
        TableColumn::F64("kn_factor", f(|r| r.kn_factor)),
        TableColumn::F64("ly_over_dp", f(|r| r.ly_over_dp)),
        TableColumn::F64("seed", f(|r| r.seed as f64)),
        TableColumn::F64("particles", f(|r| r.particles)),
        TableColumn::F64("steps", f(|r| r.steps)),
        TableColumn::F64("wall_s", f(|r| r.wall_s)),
        TableColumn::F64("particle_steps", f(|r| r.particle_steps)),
    ];
    columns.extend(value_columns(runs.iter().map(|r| &r.values)));
    columns.push(TableColumn::Str(
        "status",
        runs.iter().map(|r| r.status.clone()).collect(),
    ));
    frame(columns)
}

/// The columns `mdot_g_per_s, mdot_se, A, A_se, k, k_se` of both tables.
fn value_columns<'a>(values: impl Iterator<Item = &'a Values> + Clone) -> Vec<TableColumn> {
    let f = |g: fn(&Values) -> f64| values.clone().map(g).collect::<Vec<f64>>();
    vec![
        TableColumn::F64("mdot_g_per_s", f(|v| v.mdot_g_per_s)),
        TableColumn::F64("mdot_se", f(|v| v.mdot_se)),
        TableColumn::F64("A", f(|v| v.a)),
        TableColumn::F64("A_se", f(|v| v.a_se)),
        TableColumn::F64("k", f(|v| v.k)),
        TableColumn::F64("k_se", f(|v| v.k_se)),
    ]
}

fn settings_table(rows: &[SettingRow]) -> Result<polars::prelude::DataFrame> {
    let f = |g: fn(&SettingRow) -> f64| rows.iter().map(g).collect::<Vec<f64>>();
    let mut columns = vec![
        TableColumn::Str(
            "setting",
            rows.iter().map(|r| r.setting.name.clone()).collect(),
        ),
        TableColumn::F64("dt_over_tcol", f(|r| r.dt_over_tcol)),
        TableColumn::F64("tcol_over_dt", f(|r| 1.0 / r.dt_over_tcol)),
        TableColumn::F64("kn_factor", f(|r| r.setting.kn_factor)),
        TableColumn::F64("ly_over_dp", f(|r| r.setting.ly_over_dp)),
        TableColumn::F64("seeds", f(|r| r.seeds as f64)),
        TableColumn::F64("particles", f(|r| r.particles)),
        TableColumn::F64("wall_s", f(|r| r.wall_s)),
        TableColumn::F64("particle_steps", f(|r| r.particle_steps)),
    ];
    columns.extend(value_columns(rows.iter().map(|r| &r.values)));
    columns.extend([
        TableColumn::F64("d_mdot", f(|r| r.diff[0])),
        TableColumn::F64("d_A", f(|r| r.diff[1])),
        TableColumn::F64("d_k", f(|r| r.diff[2])),
        TableColumn::F64("z_mdot", f(|r| r.z[0])),
        TableColumn::F64("z_A", f(|r| r.z[1])),
        TableColumn::F64("z_k", f(|r| r.z[2])),
        TableColumn::Str(
            "inside",
            rows.iter().map(|r| r.inside.to_string()).collect(),
        ),
        TableColumn::Str("status", rows.iter().map(|r| r.status.clone()).collect()),
    ]);
    frame(columns)
}

fn pm(v: f64, se: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$} +- {se:.digits$}")
    } else {
        "-".into()
    }
}

/// The settings table in Markdown, followed by the rule and the verdicts.
pub fn markdown_report(r: &SettingsReport) -> String {
    let rows: Vec<Vec<String>> = r
        .settings
        .iter()
        .map(|s| {
            let v = &s.values;
            vec![
                s.setting.name.clone(),
                format!("t_col/{:.1}", 1.0 / s.dt_over_tcol),
                format!("{:.2}", s.setting.kn_factor),
                format!("{:.1}", s.setting.ly_over_dp),
                s.seeds.to_string(),
                format!("{:.0}", s.particles),
                format!("{:.0}", s.wall_s),
                format!("{:.3e}", s.particle_steps),
                pm(v.mdot_g_per_s, v.mdot_se, 2),
                pm(v.a, v.a_se, 2),
                pm(v.k, v.k_se, 3),
                format!("{:+.2} / {:+.2} / {:+.3}", s.diff[0], s.diff[1], s.diff[2]),
                format!("{:.1} / {:.1} / {:.1}", s.z[0], s.z[1], s.z[2]),
                if s.status == "ok" {
                    if s.inside { "yes" } else { "no" }.into()
                } else {
                    s.status.clone()
                },
            ]
        })
        .collect();
    let mut text = format!(
        "{} (t_col = {:.3e} s). Differences d from `base` (mdot scaled to the base's L_y, as mdot is \
         proportional to L_y), z = |d| / combined se; inside = z <= {} for all three.\n\n",
        r.scene, r.t_col_s, r.sigmas
    );
    text.push_str(&markdown(
        &[
            "setting",
            "dt",
            "kn x",
            "L_y/d_p",
            "seeds",
            "grains",
            "wall s/run",
            "particle-steps/run",
            "mdot (g/s)",
            "A (cm^2/s)",
            "k",
            "d mdot / d A / d k",
            "z mdot / A / k",
            "inside",
        ],
        &rows,
    ));
    text.push('\n');
    text.push_str(&r.rule);
    text.push_str("\n\n");
    for v in &r.verdict {
        text.push_str(&format!(
            "- {:?}: reference {}, within its error: [{}], choice: {}\n",
            v.axis,
            v.reference,
            v.acceptable.join(", "),
            v.choice.as_deref().unwrap_or("none")
        ));
    }
    text
}

/// Runs `bench settings`.
pub fn run(a: BenchSettingsArgs) -> Result<()> {
    let mut selection = a.scene.clone();
    if selection.is_unset() {
        selection.system = Some("S2".into());
        selection.scale = selection.scale.or(Some(Scale::Ci));
    }
    if a.seeds == 0 {
        bail!("--seeds must be at least 1");
    }
    let base = selection.resolve(None)?;
    let mut settings = study_settings(&base);
    if let Some(only) = &a.settings {
        for name in only {
            if !settings.iter().any(|s| &s.name == name) {
                bail!(
                    "--settings: unknown setting `{name}`; expected one of {}",
                    settings
                        .iter()
                        .map(|s| s.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
        }
        settings.retain(|s| only.contains(&s.name));
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let stop = ctrl_c_flag()?;
    let pool = thread_pool(a.threads)?;
    let total: u64 = settings.iter().map(|s| seeds_of(&a, s)).sum();
    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total)
    };
    bar.set_style(ProgressStyle::with_template(
        "[{elapsed_precise}] {bar:20} {pos}/{len} runs  {msg}",
    )?);
    let t_col = base.collision_time();
    let mut runs = Vec::new();
    let mut rows = Vec::new();
    for setting in &settings {
        let mut dirs = Vec::new();
        let first_run = runs.len();
        for seed in 1..=seeds_of(&a, setting) {
            if stop.load(Ordering::Relaxed) {
                bail!(
                    "interrupted: the completed runs in {} are kept",
                    a.out.display()
                );
            }
            let scene = setting.scene(&base, seed)?;
            let dir = a
                .out
                .join("runs")
                .join(&setting.name)
                .join(format!("seed{seed}"));
            let label = format!("{} seed {seed}", setting.name);
            let summary = one_run(&scene, &dir, a.force, &pool, &stop, &bar, &label);
            let analysis = summary
                .as_ref()
                .map_err(|e| anyhow::anyhow!("{e:#}"))
                .and_then(|_| run_folder_analysis(&dir, true));
            let (values, status) = match analysis {
                Ok(analysis) => {
                    let values = Values::from_summary(&analysis.summary);
                    let status = if values.complete() {
                        dirs.push(dir);
                        "ok".to_string()
                    } else {
                        format!("no mdot, A or k: {}", analysis.summary.errors.join("; "))
                    };
                    (values, status)
                }
                Err(e) => (Values::MISSING, format!("{e:#}")),
            };
            let summary = summary.unwrap_or_default();
            bar.println(format!(
                "{label}: {:.0} s wall, {} grains, mdot {:.2}, A {:.2}, k {:.3} ({status})",
                num(&summary, "wall_seconds"),
                num(&summary, "particles_after_cut"),
                values.mdot_g_per_s,
                values.a,
                values.k
            ));
            runs.push(RunRow {
                setting: setting.name.clone(),
                seed,
                dt_over_tcol: scene.dt / scene.collision_time(),
                kn_factor: setting.kn_factor,
                ly_over_dp: setting.ly_over_dp,
                particles: num(&summary, "particles_after_cut"),
                steps: num(&summary, "steps"),
                wall_s: num(&summary, "wall_seconds"),
                particle_steps: num(&summary, "particle_steps"),
                values,
                status,
            });
            bar.inc(1);
        }
        let mine: Vec<&RunRow> = runs[first_run..].iter().collect();
        let ok: Vec<&RunRow> = mine.iter().copied().filter(|r| r.status == "ok").collect();
        let (values, status) = if ok.is_empty() {
            (Values::MISSING, "no complete run".to_string())
        } else {
            match setting_values(
                &dirs,
                &a.out.join("runs").join(&setting.name).join("analysis"),
                &ok,
            ) {
                Ok(v) if v.complete() => (v, "ok".to_string()),
                Ok(v) => (
                    v,
                    "the average of the seeds has no mdot, A or k".to_string(),
                ),
                Err(e) => (Values::MISSING, format!("{e:#}")),
            }
        };
        rows.push(SettingRow {
            setting: setting.clone(),
            dt_over_tcol: mine[0].dt_over_tcol,
            seeds: ok.len(),
            particles: mean(ok.iter().map(|r| r.particles)),
            wall_s: mean(ok.iter().map(|r| r.wall_s)),
            particle_steps: mean(ok.iter().map(|r| r.particle_steps)),
            values,
            diff: [f64::NAN; 3],
            z: [f64::NAN; 3],
            inside: false,
            status,
        });
    }
    bar.finish_and_clear();
    if let Some(b) = rows.iter().find(|r| r.setting.axis == Axis::Base).cloned() {
        for r in &mut rows {
            let (d, z) = r.compare(&b);
            r.diff = d;
            r.z = z;
            r.inside = r.setting.axis == Axis::Base || z.iter().all(|z| *z <= a.sigmas);
        }
    }
    let report = SettingsReport {
        scene: base.name.clone(),
        t_col_s: t_col,
        sigmas: a.sigmas,
        verdict: verdicts(&rows, a.sigmas),
        rule: rule_text(a.sigmas),
        settings: rows,
        runs,
    };
    write_table(
        &mut settings_table(&report.settings)?,
        &a.out.join("settings.csv"),
    )?;
    write_table(
        &mut runs_table(&report.runs)?,
        &a.out.join("settings_runs.csv"),
    )?;
    let md = markdown_report(&report);
    std::fs::write(a.out.join("settings.md"), &md)
        .with_context(|| format!("writing {}/settings.md", a.out.display()))?;
    let json = serde_json::to_string_pretty(&report)?;
    std::fs::write(a.out.join("settings.json"), &json)
        .with_context(|| format!("writing {}/settings.json", a.out.display()))?;
    if a.json {
        println!("{json}");
    } else {
        println!("{md}");
        println!("Tables written to {}", a.out.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::system;

    #[test]
    fn settings_of_the_ci_base_case() {
        let base = system("S2").unwrap().at_scale(Scale::Ci);
        let t_col = base.collision_time();
        let s = study_settings(&base);
        let names: Vec<&str> = s.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["base", "dt25", "dt15", "kn0.1", "ly10"]);
        let b = s[0].scene(&base, 1).unwrap();
        assert_eq!(b.dt, base.dt);
        assert!((t_col / b.dt - 50.0).abs() < 0.5, "{}", t_col / b.dt);
        let dt15 = s[2].scene(&base, 1).unwrap();
        assert!((dt15.collision_time() / dt15.dt - 15.0).abs() < 1e-9);
        let soft = s[3].scene(&base, 1).unwrap();
        assert!((soft.contact.kn / base.contact.kn - 0.1).abs() < 1e-12);
        assert!((soft.collision_time() / soft.dt - t_col / base.dt).abs() < 1e-9);
        let thick = s[4].scene(&base, 2).unwrap();
        assert!((thick.geometry.l_y / thick.particles.d_p - 10.0).abs() < 1e-12);
        assert_eq!(thick.seed, 2);
        let full = study_settings(&system("S2").unwrap());
        assert_eq!(full[4].name, "ly5");
    }

    fn row(name: &str, axis: Axis, dt: f64, ly: f64, steps: f64, mdot: f64) -> SettingRow {
        SettingRow {
            setting: Setting {
                name: name.into(),
                axis,
                tcol_over_dt: None,
                kn_factor: 1.0,
                ly_over_dp: ly,
            },
            dt_over_tcol: dt,
            seeds: 2,
            particles: 1.0,
            wall_s: 1.0,
            particle_steps: steps,
            values: Values {
                mdot_g_per_s: mdot,
                mdot_se: 1.0,
                a: 10.0,
                a_se: 1.0,
                k: 2.0,
                k_se: 0.1,
            },
            diff: [0.0; 3],
            z: [0.0; 3],
            inside: true,
            status: "ok".into(),
        }
    }

    #[test]
    fn verdict_picks_the_cheapest_setting_inside_the_error() {
        let rows = vec![
            row("base", Axis::Base, 0.02, 5.0, 100.0, 20.0),
            row("dt25", Axis::Dt, 0.04, 5.0, 50.0, 21.0),
            row("dt15", Axis::Dt, 0.0667, 5.0, 30.0, 26.0),
            row("ly10", Axis::Ly, 0.02, 10.0, 200.0, 40.0),
        ];
        let v = verdicts(&rows, 2.0);
        assert_eq!(v.len(), 2);
        assert_eq!(v[0].reference, "base");
        assert_eq!(v[0].acceptable, ["dt25", "base"]);
        assert_eq!(v[0].choice.as_deref(), Some("dt25"));
        // Thickness: the thick slab is the reference; twice the mdot at twice L_y is the same
        // flow per thickness, so the thin base is inside and the cheaper.
        assert_eq!(v[1].reference, "ly10");
        assert_eq!(v[1].choice.as_deref(), Some("base"));
        let mut far = rows.clone();
        far[3].values.mdot_g_per_s = 60.0;
        let v = verdicts(&far, 2.0);
        assert_eq!(v[1].acceptable, ["ly10"]);
        assert_eq!(v[1].choice.as_deref(), Some("ly10"));
    }

    #[test]
    fn setting_se_is_the_largest_of_pipeline_spread_and_single_run_errors() {
        assert_eq!(setting_se(0.1, &[(1.0, 0.5)]), 0.1);
        let close = [(1.0, 0.5), (1.0, 0.5)];
        assert!((setting_se(0.1, &close) - 0.5f64.hypot(0.5) / 2.0).abs() < 1e-12);
        assert_eq!(setting_se(0.9, &close), 0.9);
        // Two seeds 2 apart: spread / sqrt(2) = sd / sqrt(2) = 1.
        let far = [(0.0, 0.01), (2.0, 0.01)];
        assert!((setting_se(0.1, &far) - 1.0).abs() < 1e-12);
    }
}
