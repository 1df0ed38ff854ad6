//! An analysis read back from the folder [`super::output::write`] made (`fits.json`, the
//! profile, map, static-profile, count and theory tables, `scene.toml`), so that a study
//! analysed once (for instance on the cluster that ran it) can be plotted, reported and put
//! into Table II without its dumps.
//!
//! What comes back is what the tables hold: the averaged fields with their standard errors,
//! the fitted constants, the theory curves and each run's count series with its windows. The
//! per-run fields and time blocks are not written, so a loaded [`Analysis`] has no
//! [`RunResult::flow`] or block fields; nothing downstream of the averages needs them.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use super::{Analysis, RunResult, Summary, TheoryRow};
use crate::cg::{CgFields, ErrorSource, RunAverage};
use crate::fit::angular::AngularProfile;
use crate::fit::discharge::{CountSeries, MassFlowRate, SteadyWindow};
use crate::io::table::{f64_column, read_table, str_column};
use crate::scene::HopperScene;

/// The file that marks an analysis folder.
pub const FITS_FILE: &str = "fits.json";
/// The scene the analysis was made with, beside it.
pub const SCENE_FILE: &str = "scene.toml";

/// Columns of the bin tables written without a standard error (bin geometry).
const GEOMETRY: [&str; 5] = ["centre_a", "centre_b", "r", "theta", "volume"];

/// Whether `dir` holds a saved analysis: `fits.json` and `scene.toml`.
pub fn is_saved_analysis(dir: &Path) -> bool {
    dir.join(FITS_FILE).is_file() && dir.join(SCENE_FILE).is_file()
}

/// The table `stem` in `dir`: Parquet when present (exact), else CSV; `None` when neither is.
fn table_path(dir: &Path, stem: &str) -> Option<PathBuf> {
    ["parquet", "csv"]
        .iter()
        .map(|ext| dir.join(format!("{stem}.{ext}")))
        .find(|p| p.is_file())
}

/// A bin table (profile, map, static profile) back into its averaged fields.
fn read_average(path: &Path, frames: u64, runs: usize) -> Result<RunAverage> {
    const EXPECTED: &str = "a profile table of `hopper-fit --dumps --out`";
    let df = read_table(path)?;
    let mut mean = CgFields::with_len(df.height());
    let mut se = CgFields::with_len(df.height());
    mean.frames = frames;
    se.frames = frames;
    for ((name, m), (_, e)) in mean.columns_mut().into_iter().zip(se.columns_mut()) {
        *m = f64_column(&df, name, path, EXPECTED)?;
        if !GEOMETRY.contains(&name) {
            *e = f64_column(&df, &format!("{name}_se"), path, EXPECTED)?;
        }
    }
    let source = str_column(&df, "se_source", path, EXPECTED)?;
    let text = source.first().map(String::as_str).unwrap_or("none");
    let se_source = ErrorSource::parse(text).with_context(|| {
        format!(
            "{}: se_source `{text}` is not one this crate writes",
            path.display()
        )
    })?;
    Ok(RunAverage {
        mean,
        se,
        runs,
        se_source,
    })
}

/// `theory.csv` back into its rows.
fn read_theory(path: &Path) -> Result<Vec<TheoryRow>> {
    const EXPECTED: &str = "the theory table of `hopper-fit --dumps --out`";
    let df = read_table(path)?;
    let cols = [
        "r_cm",
        "mu_i_sigma_rr",
        "mu_i_phi",
        "mu_i_k_d",
        "savage_sigma_rr",
    ]
    .map(|c| f64_column(&df, c, path, EXPECTED));
    let [r, s, p, k, sav] = cols;
    let (r, s, p, k, sav) = (r?, s?, p?, k?, sav?);
    Ok((0..r.len())
        .map(|i| TheoryRow {
            r_cm: r[i],
            mu_i_sigma_rr: s[i],
            mu_i_phi: p[i],
            mu_i_k_d: k[i],
            savage_sigma_rr: sav[i],
        })
        .collect())
}

/// `angular_profile.csv` back into its profiles, one per radius in the order written.
fn read_angular(path: &Path) -> Result<Vec<AngularProfile>> {
    const EXPECTED: &str = "the angular profile table of `hopper-fit --dumps --out`";
    let df = read_table(path)?;
    let cols = [
        "r_cm",
        "half_width_cm",
        "theta_deg",
        "minus_r_v_r_cm2_per_s",
        "minus_r_v_r_se",
        "cells",
    ]
    .map(|c| f64_column(&df, c, path, EXPECTED));
    let [r, half, theta, local, se, cells] = cols;
    let (r, half, theta, local, se, cells) = (r?, half?, theta?, local?, se?, cells?);
    let mut out: Vec<AngularProfile> = Vec::new();
    for i in 0..r.len() {
        if out.last().is_none_or(|p| p.r != r[i]) {
            out.push(AngularProfile {
                r: r[i],
                half_width: half[i],
                theta: vec![],
                a_local: vec![],
                a_local_se: vec![],
                cells: vec![],
            });
        }
        let p = out.last_mut().expect("pushed above");
        p.theta.push(theta[i].to_radians());
        p.a_local.push(local[i]);
        p.a_local_se.push(se[i]);
        p.cells.push(cells[i] as usize);
    }
    Ok(out)
}

/// `count.csv` back into one [`RunResult`] per run (count series, source and stress source;
/// no fields), in the order the runs appear.
fn read_counts(path: &Path, summary: &Summary) -> Result<Vec<RunResult>> {
    const EXPECTED: &str = "the count table of `hopper-fit --dumps --out`";
    let df = read_table(path)?;
    let run = str_column(&df, "run", path, EXPECTED)?;
    let t = f64_column(&df, "t_s", path, EXPECTED)?;
    let n = f64_column(&df, "n_particles", path, EXPECTED)?;
    let m = f64_column(&df, "mass_g", path, EXPECTED)?;
    let stress_source = summary.stress_source.clone();
    let mut out: Vec<RunResult> = Vec::new();
    let mut i = 0;
    while i < run.len() {
        let j = (i..run.len())
            .find(|&j| run[j] != run[i])
            .unwrap_or(run.len());
        let count = CountSeries::new(t[i..j].to_vec(), n[i..j].to_vec(), m[i..j].to_vec())
            .with_context(|| format!("{}: run `{}`", path.display(), run[i]))?;
        let count_source = summary
            .run_windows
            .iter()
            .find(|w| w.run == run[i])
            .map_or_else(|| path.display().to_string(), |w| w.count_source.clone());
        out.push(RunResult {
            dir: PathBuf::from(&run[i]),
            count,
            count_source,
            flow: None,
            flow_profile: None,
            flow_profile_blocks: Vec::new(),
            flow_map: None,
            flow_map_blocks: Vec::new(),
            static_bed: None,
            frames_used: (0, 0),
            stress_source: stress_source.clone(),
            warnings: Vec::new(),
        });
        i = j;
    }
    Ok(out)
}

/// Reads the analysis saved in `dir` and its scene. Tables that are absent (an analysis
/// without a static bed, or a folder where the map was left out to save space) come back as
/// `None`; a table that is present but malformed is an error naming the file and column.
pub fn load_saved(dir: &Path) -> Result<(HopperScene, Analysis)> {
    if !is_saved_analysis(dir) {
        bail!(
            "{}: not an analysis folder (expected {FITS_FILE} and {SCENE_FILE}, as \
             `hopper-fit --dumps ... --out DIR` writes them)",
            dir.display()
        );
    }
    let scene = HopperScene::load(&dir.join(SCENE_FILE))?;
    let fits = dir.join(FITS_FILE);
    let text =
        std::fs::read_to_string(&fits).with_context(|| format!("reading {}", fits.display()))?;
    let summary: Summary = serde_json::from_str(&text).with_context(|| {
        format!(
            "{}: not the fits.json of `hopper-fit --dumps --out`",
            fits.display()
        )
    })?;
    let average = |stem: &str, frames: u64| -> Result<Option<RunAverage>> {
        table_path(dir, stem)
            .map(|p| read_average(&p, frames, summary.runs))
            .transpose()
    };
    let profile = average("profile", summary.frames_used)?;
    let map = average("map", summary.frames_used)?;
    let static_profile = average("static_profile", summary.static_frames_used)?;
    let theory = table_path(dir, "theory")
        .map(|p| read_theory(&p))
        .transpose()?
        .unwrap_or_default();
    let runs = table_path(dir, "count")
        .map(|p| read_counts(&p, &summary))
        .transpose()?
        .unwrap_or_default();
    // From the map when it was kept, else from the profiles written beside it.
    let angular = match (&map, table_path(dir, "angular_profile")) {
        (Some(m), _) => super::angular_of_map(m, &scene, summary.r2_cm),
        (None, Some(p)) => read_angular(&p)?,
        (None, None) => Vec::new(),
    };
    Ok((
        scene,
        Analysis {
            summary,
            profile,
            map,
            angular,
            static_profile,
            theory,
            runs,
        },
    ))
}

/// One run's saved analysis (a folder of `hopper-fit --dumps --out` over a single run, such
/// as the `analysis/` that `hopper-fit study run` leaves in each job folder) as the run it
/// describes, so that the seeds of a system analysed where they ran are averaged and fitted
/// by the same [`super::analyse`] as runs read from their dumps: its steady window and mdot,
/// its flow and static-bed profiles (the fields of the run's window), its count series. The
/// per-block fields are not saved, so a system of one such run is read back whole instead
/// ([`load_saved`]).
pub fn load_saved_run(dir: &Path) -> Result<(HopperScene, RunResult)> {
    let (scene, analysis) = load_saved(dir)?;
    let s = &analysis.summary;
    if s.runs != 1 {
        bail!(
            "{}: an analysis of {} runs, not of one run (a study's seed folders each hold the \
             analysis of their own run)",
            dir.display(),
            s.runs
        );
    }
    let mut run = analysis
        .runs
        .into_iter()
        .next()
        .with_context(|| format!("{}: no count table (count.csv)", dir.display()))?;
    let window_of = |[t0, t1]: [f64; 2]| -> Result<SteadyWindow> {
        let t = &run.count.t;
        let find = |x: f64| t.iter().position(|&ti| ti == x);
        let (Some(start), Some(end)) = (find(t0), find(t1)) else {
            bail!(
                "{}: the window {t0}..{t1} s of fits.json is not on the times of count.csv",
                dir.display()
            );
        };
        let slope = (run.count.mass[end] - run.count.mass[start]) / (t1 - t0);
        Ok(SteadyWindow {
            start,
            end,
            t_start: t0,
            t_end: t1,
            slope,
        })
    };
    let windows = s.run_windows.first();
    let mdot = s.mdot_g_per_s.and_then(|e| Some((e.value, e.se?)));
    if let (Some(w), Some((mdot, se))) = (windows.and_then(|w| w.steady_s), mdot) {
        let window = window_of(w)?;
        let particles = run.count.n[window.start] - run.count.n[window.end];
        run.flow = Some((
            window,
            MassFlowRate {
                mdot,
                se,
                n_blocks: 0,
                ols_slope: f64::NAN,
                ols_r_squared: f64::NAN,
                particles,
                window,
            },
        ));
    }
    run.flow_profile = analysis.profile.map(|p| p.mean);
    run.flow_map = analysis.map.map(|p| p.mean);
    if let (Some(w), Some(p)) = (windows.and_then(|w| w.static_s), analysis.static_profile) {
        run.static_bed = Some((window_of(w)?, p.mean, Vec::new()));
    }
    run.frames_used = (s.frames_used, s.static_frames_used);
    Ok((scene, run))
}
