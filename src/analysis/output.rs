//! Writes an [`Analysis`] to a folder: profiles and maps as CSV and Parquet (mean and standard
//! error per column), the count series, the theory curves, `fits.json` and the scene it was
//! made with (`scene.toml`), so that the folder reads back whole ([`super::saved`]).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use polars::prelude::{Column, DataFrame};

use super::saved::SCENE_FILE;
use super::{Analysis, TheoryRow};
use crate::cg::RunAverage;
use crate::fit::discharge::{count_rate, mdot_by_window_start};
use crate::io::table::write_table;
use crate::scene::HopperScene;

/// The files [`write()`] creates in the output folder.
pub const OUTPUT_FILES: [&str; 15] = [
    "fits.json",
    "profile.csv",
    "profile.parquet",
    "map.csv",
    "map.parquet",
    "static_profile.csv",
    "static_profile.parquet",
    "count.csv",
    "count.parquet",
    "theory.csv",
    "theory.parquet",
    "window_starts.csv",
    "window_starts.parquet",
    "angular_profile.csv",
    "angular_profile.parquet",
];

fn averaged(avg: &RunAverage) -> Result<DataFrame> {
    let mut cols = Vec::new();
    for ((name, mean), (_, se)) in avg.mean.columns().into_iter().zip(avg.se.columns()) {
        cols.push(Column::new(name.into(), mean.clone()));
        if !matches!(name, "centre_a" | "centre_b" | "r" | "theta" | "volume") {
            cols.push(Column::new(format!("{name}_se").into(), se.clone()));
        }
    }
    let h = avg.mean.len();
    // Says what the `_se` columns are the spread of (seeds, or time blocks of one run).
    cols.push(Column::new(
        "se_source".into(),
        vec![avg.se_source.to_string(); h],
    ));
    Ok(DataFrame::new(h, cols)?)
}

fn both(df: &mut DataFrame, dir: &Path, stem: &str) -> Result<()> {
    write_table(df, &dir.join(format!("{stem}.csv")))?;
    write_table(df, &dir.join(format!("{stem}.parquet")))
}

/// The angular profiles, one row per (radius, theta bin): -r v_r, its error, the cells, and
/// -r v_r over the fitted A (1 for the radial flow of Eq. 4).
fn angular_table(analysis: &Analysis) -> Result<DataFrame> {
    let a = analysis.summary.a_fitted.map_or(f64::NAN, |e| e.value);
    let (mut r, mut half, mut theta, mut local, mut se, mut cells, mut rel) =
        (vec![], vec![], vec![], vec![], vec![], vec![], vec![]);
    for p in &analysis.angular {
        r.extend(std::iter::repeat_n(p.r, p.theta.len()));
        half.extend(std::iter::repeat_n(p.half_width, p.theta.len()));
        theta.extend(p.theta.iter().map(|t| t.to_degrees()));
        local.extend_from_slice(&p.a_local);
        se.extend_from_slice(&p.a_local_se);
        cells.extend(p.cells.iter().map(|&n| n as u64));
        rel.extend(p.relative_to(a));
    }
    Ok(DataFrame::new(
        r.len(),
        vec![
            Column::new("r_cm".into(), r),
            Column::new("half_width_cm".into(), half),
            Column::new("theta_deg".into(), theta),
            Column::new("minus_r_v_r_cm2_per_s".into(), local),
            Column::new("minus_r_v_r_se".into(), se),
            Column::new("cells".into(), cells),
            Column::new("over_A_fitted".into(), rel),
        ],
    )?)
}

/// Whether `path` already holds `scene` (parsed, so formatting and comments do not count).
fn holds_scene(path: &Path, scene: &HopperScene) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| toml::from_str::<HopperScene>(&t).ok())
        .is_some_and(|s| &s == scene)
}

/// Refuses to overwrite earlier results unless `force`: any of [`OUTPUT_FILES`] already in
/// `dir` is an error naming it, and so is a `scene.toml` there that describes another scene
/// (the run's own scene.toml, when `dir` is the run folder, is left as it is).
pub fn check_writable(dir: &Path, scene: &HopperScene, force: bool) -> Result<()> {
    if force {
        return Ok(());
    }
    let existing: Vec<PathBuf> = OUTPUT_FILES
        .iter()
        .map(|f| dir.join(f))
        .filter(|p| p.exists())
        .collect();
    if let Some(p) = existing.first() {
        bail!(
            "{} exists (results of an earlier analysis?): choose another --out or pass --force",
            p.display()
        );
    }
    let scene_path = dir.join(SCENE_FILE);
    if scene_path.exists() && !holds_scene(&scene_path, scene) {
        bail!(
            "{} exists and describes another scene: choose another --out or pass --force",
            scene_path.display()
        );
    }
    Ok(())
}

/// Writes every table, `fits.json` and `scene.toml` into `dir` (created if needed).
pub fn write(analysis: &Analysis, scene: &HopperScene, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let scene_path = dir.join(SCENE_FILE);
    if !holds_scene(&scene_path, scene) {
        let text = toml::to_string(scene).context("writing the scene as TOML")?;
        std::fs::write(&scene_path, text)
            .with_context(|| format!("writing {}", scene_path.display()))?;
    }
    for (avg, stem) in [
        (&analysis.profile, "profile"),
        (&analysis.map, "map"),
        (&analysis.static_profile, "static_profile"),
    ] {
        if let Some(avg) = avg {
            both(&mut averaged(avg)?, dir, stem)?;
        }
    }
    let (mut run, mut t, mut n, mut m, mut rate) = (vec![], vec![], vec![], vec![], vec![]);
    for r in &analysis.runs {
        let dndt = count_rate(&r.count, 0.01);
        run.extend(std::iter::repeat_n(
            r.dir.display().to_string(),
            r.count.len(),
        ));
        t.extend_from_slice(&r.count.t);
        n.extend_from_slice(&r.count.n);
        m.extend_from_slice(&r.count.mass);
        rate.extend(dndt);
    }
    let h = t.len();
    let mut count = DataFrame::new(
        h,
        vec![
            Column::new("run".into(), run),
            Column::new("t_s".into(), t),
            Column::new("n_particles".into(), n),
            Column::new("mass_g".into(), m),
            Column::new("dn_dt_per_s".into(), rate),
        ],
    )?;
    both(&mut count, dir, "count")?;
    // mdot against where the steady window starts, from 50 ms before the detected start, every
    // 2 ms (the start-up ramp lowers it).
    let (mut run, mut start, mut mdot, mut detected) = (vec![], vec![], vec![], vec![]);
    for r in &analysis.runs {
        let Some((w, _)) = &r.flow else { continue };
        for (t0, rate) in mdot_by_window_start(&r.count, w, w.t_start - 0.05, 0.002) {
            run.push(r.dir.display().to_string());
            start.push(t0);
            mdot.push(rate);
            detected.push(t0 == w.t_start);
        }
    }
    if !start.is_empty() {
        let mut starts = DataFrame::new(
            start.len(),
            vec![
                Column::new("run".into(), run),
                Column::new("t_start_s".into(), start),
                Column::new("mdot_g_per_s".into(), mdot),
                Column::new("detected_start".into(), detected),
            ],
        )?;
        both(&mut starts, dir, "window_starts")?;
    }
    if !analysis.theory.is_empty() {
        let col = |f: fn(&TheoryRow) -> f64| analysis.theory.iter().map(f).collect::<Vec<f64>>();
        let mut th = DataFrame::new(
            analysis.theory.len(),
            vec![
                Column::new("r_cm".into(), col(|t| t.r_cm)),
                Column::new("mu_i_sigma_rr".into(), col(|t| t.mu_i_sigma_rr)),
                Column::new("mu_i_phi".into(), col(|t| t.mu_i_phi)),
                Column::new("mu_i_k_d".into(), col(|t| t.mu_i_k_d)),
                Column::new("savage_sigma_rr".into(), col(|t| t.savage_sigma_rr)),
            ],
        )?;
        both(&mut th, dir, "theory")?;
    }
    if !analysis.angular.is_empty() {
        both(&mut angular_table(analysis)?, dir, "angular_profile")?;
    }
    let json = serde_json::to_string_pretty(&analysis.summary)?;
    std::fs::write(dir.join("fits.json"), json)
        .with_context(|| format!("writing {}", dir.join("fits.json").display()))?;
    Ok(())
}
