//! The main job: from the dumps of one or many runs of one system to the continuum fields, the
//! fitted constants (A, k, the mu-I rheology, mdot, the exit-stress fraction) with standard
//! errors, and the comparison with both theories.
//!
//! Stages, each in its own module: [`discover`](mod@discover) (files to runs),
//! [`run`](mod@run) (windows and coarse-graining of one run, through the one-pass
//! [`RunAnalyzer`]: count series, blocked profiles and maps, fits), this file (averages over runs,
//! fits, theory against data) and [`output`] (tables and JSON).

pub mod chute;
pub mod closure;
pub mod discover;
mod estimate;
mod main_job;
pub mod output;
pub mod prediction;
pub mod run;
mod run_analyzer;
pub mod saved;
pub mod study;
mod summary_json;

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};

use crate::cg::{
    CgError, CgFields, DeriveOptions, Layout, RunAverage, ShearRate, StressSource, average_blocks,
    average_runs,
};
use crate::fit::angular::{AngularProfile, angular_profiles, fit_centre_line};
use crate::fit::{
    CentralRegion, FitError, I_MIN, VelocityFit, exit_stress_fraction, fit_stress_ratio,
    fit_velocity_constant,
};
use crate::scene::HopperScene;
use crate::theory::mu_i::OdeOptions;
use crate::theory::rheology::{LinearFriction, MuILaw, PHI_MIN_DEFAULT, SolidFraction};
use crate::theory::savage::SavageModel;
pub use discover::{RunFiles, discover};
pub use estimate::Estimate;
pub use main_job::{MainJobOptions, MainJobResult, run, run_folder_analysis};
pub use run::{RunOptions, RunResult, analyse_run};
pub use run_analyzer::{
    AnalysisError, AnalysisOptions, FlowFits, MAP_MAX_BLOCKS, PROFILE_MAX_BLOCKS, RunAnalysis,
    RunAnalyzer, ShearRateChoice, StaticAnalysis, mean_grain_mass, rheology_fits,
};
pub use study::{
    RUN_ANALYSIS_DIR, Study, StudyOptions, SystemFailure, SystemResult, SystemRuns,
    analyse_studies, analyse_study, discover_study,
};

/// Fitted constants and comparisons of one system, averaged over its runs. Its JSON is the
/// CLI's contract (`hopper-fit --dumps ... --json`, `fits.json`): flat keys, the field names
/// (`A_fitted`, `A_r_squared` and `A_savage` for the `a_` ones), each [`Estimate`] as two keys,
/// its value's and its error's (`k_fitted` and `k_se`, `A_fitted` and `A_fitted_se`; null
/// when missing). A `fits.json` missing some of them (written by an older version) reads back
/// with those empty ([`saved`]).
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
#[serde(from = "summary_json::SummaryJson", into = "summary_json::SummaryJson")]
pub struct Summary {
    /// Scene name.
    pub system: String,
    /// Runs (seeds) averaged.
    pub runs: usize,
    /// Frames accumulated in the steady-flow windows, all runs.
    pub frames_used: u64,
    /// Frames accumulated in the static-bed windows, all runs.
    pub static_frames_used: u64,
    /// Steady window of each run [t_start, t_end] (s).
    pub steady_window_s: Vec<[f64; 2]>,
    /// Each run's count source and windows, by run folder (what Fig. 3 shades).
    pub run_windows: Vec<RunWindows>,
    /// A of v_r = -A/r (Eq. 4), cm^2/s, fitted to the run-averaged profile; its standard
    /// error is the spread of the per-run fits / sqrt(runs) with two or more runs, else the
    /// fit's own.
    pub a_fitted: Option<Estimate>,
    /// R^2 of the fit of Eq. 4.
    pub a_r_squared: Option<f64>,
    /// A of Eq. 4 on the centre line, |theta| <= theta_w / 6, from the 2-D map's cells
    /// ([`crate::fit::angular`]; equal to `a_fitted` for radial flow, above it when frictional
    /// walls slow the grains beside them); standard error as for `a_fitted`.
    pub a_centre_line: Option<Estimate>,
    /// Level of the stress ratio k in the central region, with its standard error.
    pub k_fitted: Option<Estimate>,
    /// Whether k is flat there (drift within 10 %).
    pub k_flat: Option<bool>,
    /// Savage's A (Eq. 8) with the fitted k, exit at r1 + d_p/2, free surface at r2 (cm^2/s).
    pub a_savage: Option<f64>,
    /// Mass flow rate (g/s): mean over runs; its standard error is the spread over runs /
    /// sqrt(runs), or the batch-means error of one run.
    pub mdot_g_per_s: Option<Estimate>,
    /// sigma_rr at the exit over its maximum (Fig. 7), with its standard error: the total
    /// sigma_rr (streaming included) of the first bin above r1, [r1, r1 + d_p], over the
    /// largest bin value. It depends on the fill height (the paper's 0.10-0.15 is for its
    /// 10 cm of fill).
    pub exit_stress_fraction: Option<Estimate>,
    /// mu_s of mu = mu_s + a I (Eq. 26), points with I > 0.02, with its standard error.
    pub mu_s: Option<Estimate>,
    /// a of Eq. 26, with its standard error.
    pub a: Option<Estimate>,
    /// phi0 of phi = phi0 - c I (Eq. 27), with its standard error.
    pub phi0: Option<Estimate>,
    /// c of Eq. 27, with its standard error.
    pub c: Option<Estimate>,
    /// Free-surface radius measured from the profile (cm): where phi falls to half its peak.
    pub r2_measured_cm: Option<f64>,
    /// Exit radius r1 (cm) of the scene.
    pub r1_cm: f64,
    /// Free-surface radius used by the theories (cm): measured when available, else the scene's.
    pub r2_cm: f64,
    /// RMS of (mu-I prediction - data) / max(data) for sigma_rr over the central region.
    pub mu_i_sigma_rr_rms: Option<f64>,
    /// The same for phi, relative to the mean phi.
    pub mu_i_phi_rms: Option<f64>,
    /// The same for the stress ratio, relative to the fitted k.
    pub mu_i_k_rms: Option<f64>,
    /// RMS of (Savage sigma_rr with fitted k - data) / max(data), central region.
    pub savage_sigma_rr_rms: Option<f64>,
    /// Where the contact stress came from.
    pub stress_source: StressSource,
    /// What the per-bin standard errors of the flow profile (and of the fits that use them,
    /// such as the exit-stress fraction) are the spread of: the seeds, or the time blocks of
    /// a single run.
    pub profile_se_source: String,
    /// Fits that could not be made, with the reason.
    pub errors: Vec<String>,
    /// Non-fatal problems.
    pub warnings: Vec<String>,
}

/// One run's particle-count source and the windows detected in it.
#[derive(Debug, Clone, Serialize, Deserialize, Default, PartialEq)]
pub struct RunWindows {
    /// The run's folder, as in the `run` column of `count.csv`.
    pub run: String,
    /// Where its N(t) came from (a file name, or "frames").
    pub count_source: String,
    /// Steady-discharge window [t_start, t_end] (s), if the run flows.
    pub steady_s: Option<[f64; 2]>,
    /// Static-bed window [t_start, t_end] (s), if there is one.
    pub static_s: Option<[f64; 2]>,
}

/// Both models at one radius of the flow profile (Fig. 12; `theory.csv`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TheoryRow {
    /// Radius (cm), the profile bin's centre.
    pub r_cm: f64,
    /// sigma_rr of the mu-I model (Eq. 18, A and the rheology fitted) (dyn/cm^2).
    pub mu_i_sigma_rr: f64,
    /// Solid fraction of the mu-I model (Eq. 27 at its I).
    pub mu_i_phi: f64,
    /// Stress ratio k_d of the mu-I model.
    pub mu_i_k_d: f64,
    /// sigma_rr of the Savage model (Eq. 11, k fitted) (dyn/cm^2); NaN without a fitted k.
    pub savage_sigma_rr: f64,
}

/// The averaged fields with their theory predictions, for tables and figures.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// Constants and comparisons.
    pub summary: Summary,
    /// Radial profile during flow, mean and standard error over runs.
    pub profile: Option<RunAverage>,
    /// 2-D map during flow.
    pub map: Option<RunAverage>,
    /// -r v_r against theta at a few radii, from the map (empty without one).
    pub angular: Vec<AngularProfile>,
    /// Radial profile of the static bed.
    pub static_profile: Option<RunAverage>,
    /// Both models at the profile's radii inside [r1, r2].
    pub theory: Vec<TheoryRow>,
    /// The per-run results (count series and windows).
    pub runs: Vec<RunResult>,
}

/// One field set (flow profile, map or static profile) of every run, each with its time
/// blocks, so that one rule gives the error bars: the seed-to-seed spread with two or more
/// runs, the spread of the time blocks with one.
struct PerRun {
    fields: Vec<CgFields>,
    blocks: Vec<Vec<CgFields>>,
}

impl PerRun {
    fn new<'a>(items: impl Iterator<Item = (&'a CgFields, &'a Vec<CgFields>)>) -> Self {
        let (fields, blocks) = items.map(|(f, b)| (f.clone(), b.clone())).unzip();
        Self { fields, blocks }
    }

    fn derive(&mut self, layout: Layout, o: &DeriveOptions) {
        for f in self
            .fields
            .iter_mut()
            .chain(self.blocks.iter_mut().flatten())
        {
            f.derive(layout, o);
        }
    }

    fn combine(&self) -> Result<RunAverage, CgError> {
        match self.fields.as_slice() {
            [one] => average_blocks(one.clone(), &self.blocks[0]),
            many => average_runs(many),
        }
    }
}

/// Mean and standard error (sample spread / sqrt(n); NaN for one value).
pub(crate) fn mean_se(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let se = if x.len() > 1 {
        (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt()
    } else {
        f64::NAN
    };
    (m, se)
}

/// Radius where phi falls to half its peak, outermost crossing, linearly interpolated.
fn free_surface(r: &[f64], phi: &[f64]) -> Option<f64> {
    let peak = phi
        .iter()
        .copied()
        .filter(|p| p.is_finite())
        .fold(f64::NAN, f64::max);
    if peak.is_nan() || peak <= 0.0 {
        return None;
    }
    let half = 0.5 * peak;
    (1..r.len()).rev().find_map(|i| {
        let (p0, p1) = (phi[i - 1], phi[i]);
        (p0.is_finite() && p0 >= half && (p1 < half || !p1.is_finite())).then(|| {
            let p1 = if p1.is_finite() { p1 } else { 0.0 };
            r[i - 1] + (r[i] - r[i - 1]) * (p0 - half) / (p0 - p1)
        })
    })
}

fn rms_rel(pred: &[f64], data: &[f64], scale: f64) -> Option<f64> {
    let d: Vec<f64> = pred
        .iter()
        .zip(data)
        .filter(|(p, d)| p.is_finite() && d.is_finite())
        .map(|(p, d)| ((p - d) / scale).powi(2))
        .collect();
    (!d.is_empty() && scale > 0.0).then(|| (d.iter().sum::<f64>() / d.len() as f64).sqrt())
}

/// Reads the runs of one system (each once, [`analyse_run`]) and analyses them together
/// ([`analyse`]). With several runs each one's time blocks are dropped as soon as it is read,
/// so memory holds one run's blocks at a time.
pub fn analyse_runs(
    files: &[RunFiles],
    scene: &HopperScene,
    opts: &RunOptions,
) -> Result<Analysis> {
    let mut results = Vec::with_capacity(files.len());
    for f in files {
        if opts.progress {
            eprintln!(
                "run {}: {} particle dumps, {} contact dumps",
                f.dir.display(),
                f.particles.len(),
                f.contacts.len()
            );
        }
        let mut r = analyse_run(f, scene, opts)?;
        if files.len() > 1 {
            r.drop_blocks();
        }
        results.push(r);
    }
    analyse(results, scene)
}

/// Analyses the runs of one system: averages, fits, theory. The per-block fields of the runs
/// are used for the error bars of a single run and dropped from [`Analysis::runs`].
pub fn analyse(runs: Vec<RunResult>, scene: &HopperScene) -> Result<Analysis> {
    let mut s = Summary {
        system: scene.name.clone(),
        runs: runs.len(),
        r1_cm: scene.geometry.r1(),
        r2_cm: scene.geometry.r2,
        ..Default::default()
    };
    for r in &runs {
        s.frames_used += r.frames_used.0;
        s.static_frames_used += r.frames_used.1;
        if let Some((w, _)) = &r.flow {
            s.steady_window_s.push([w.t_start, w.t_end]);
        }
        s.run_windows.push(RunWindows {
            run: r.dir.display().to_string(),
            count_source: r.count_source.clone(),
            steady_s: r.flow.as_ref().map(|(w, _)| [w.t_start, w.t_end]),
            static_s: r.static_bed.as_ref().map(|(w, ..)| [w.t_start, w.t_end]),
        });
        s.warnings.extend(
            r.warnings
                .iter()
                .map(|w| format!("{}: {w}", r.dir.display())),
        );
    }
    // Without the contact part (Eq. 24) the stress is the streaming part alone, a small
    // fraction of it in a dense flow: runs with and without it cannot be averaged, and k,
    // the exit stress and the rheology from it alone would describe another flow.
    let contact_stress = runs.iter().all(|r| r.stress_source != StressSource::None);
    if !contact_stress && runs.iter().any(|r| r.stress_source != StressSource::None) {
        let without: Vec<String> = runs
            .iter()
            .filter(|r| r.stress_source == StressSource::None)
            .map(|r| r.dir.display().to_string())
            .collect();
        bail!(
            "{}: no contact stress (no `dump local` contacts, no per-atom stress columns), \
             while the other runs of {} have it: their profiles cannot be averaged; give \
             these runs their contact dumps or analyse them apart",
            without.join(", "),
            scene.name
        );
    }
    s.stress_source = runs
        .first()
        .map(|r| r.stress_source.clone())
        .unwrap_or_default();
    let rates: Vec<f64> = runs
        .iter()
        .filter_map(|r| r.flow.as_ref().map(|f| f.1.mdot))
        .collect();
    if !rates.is_empty() {
        let (m, se) = mean_se(&rates);
        let se = if rates.len() > 1 {
            se
        } else {
            runs.iter()
                .find_map(|r| r.flow.as_ref().map(|f| f.1.se))
                .unwrap_or(f64::NAN)
        };
        s.mdot_g_per_s = Some(Estimate::new(m, se));
    }
    let d_p = scene.particles.d_p;
    let rho_p = scene.particles.rho_p;
    let r1 = scene.geometry.r1();

    // Flow profiles: fit A per run and on the average, then derive I with gamma_dot = 2A/r^2.
    let mut flow = PerRun::new(
        runs.iter()
            .filter_map(|r| r.flow_profile.as_ref().map(|f| (f, &r.flow_profile_blocks))),
    );
    let mut maps = PerRun::new(
        runs.iter()
            .filter_map(|r| r.flow_map.as_ref().map(|f| (f, &r.flow_map_blocks))),
    );
    let mut profile = None;
    let mut map = None;
    let mut angular = Vec::new();
    let mut theory = Vec::new();
    if !flow.fields.is_empty() {
        let raw = average_runs(&flow.fields)?;
        let r2 = free_surface(&raw.mean.r, &raw.mean.phi).unwrap_or(scene.geometry.r2);
        s.r2_measured_cm = free_surface(&raw.mean.r, &raw.mean.phi);
        s.r2_cm = r2;
        let region = CentralRegion::between_boundary_layers(r1, r2, d_p);
        let annular = |f: &CgFields| fit_velocity_constant(&f.r, &f.v_r, region);
        let shear = match velocity_estimate(&raw.mean, &flow.fields, annular) {
            Ok((fit, a)) => {
                s.a_fitted = Some(a);
                s.a_r_squared = Some(fit.r_squared);
                ShearRate::FromA(fit.a)
            }
            Err(e) => {
                s.errors.push(e.to_string());
                ShearRate::Measured
            }
        };
        let derive = DeriveOptions {
            d_p,
            rho_p,
            shear_rate: shear,
        };
        flow.derive(Layout::Radial, &derive);
        let avg = flow.combine()?;
        s.profile_se_source = avg.se_source.to_string();
        if contact_stress {
            theory = stress_fits(&mut s, &avg, region, scene, r2);
        } else {
            s.errors.push(NO_CONTACT_STRESS.to_string());
        }
        profile = Some(avg);
        if let Some(first) = maps.fields.first() {
            let layout = Layout::Grid {
                nx: grid_nx(first),
                h: d_p,
            };
            maps.derive(layout, &derive);
            let m = maps.combine().context("averaging 2-D maps")?;
            angular = flow_across_the_wedge(&mut s, &m, &maps.fields, region, scene, r2);
            map = Some(m);
        }
    }
    let mut statics = PerRun::new(
        runs.iter()
            .filter_map(|r| r.static_bed.as_ref().map(|(_, f, b)| (f, b))),
    );
    let static_profile = if statics.fields.is_empty() {
        None
    } else {
        statics.derive(
            Layout::Radial,
            &DeriveOptions {
                d_p,
                rho_p,
                shear_rate: ShearRate::Measured,
            },
        );
        Some(statics.combine()?)
    };
    let mut runs = runs;
    runs.iter_mut().for_each(RunResult::drop_blocks);
    Ok(Analysis {
        summary: s,
        profile,
        map,
        angular,
        static_profile,
        theory,
        runs,
    })
}

/// Why the stress fits are not made for runs without contact stress.
const NO_CONTACT_STRESS: &str = "k, the exit stress, the mu(I) fits (Eqs. 26-27) and the theory \
    comparisons: not made, the inputs carry no contact stress (no `dump local` contacts, no \
    per-atom stress columns), and the streaming part alone describes another flow";

/// A fit of Eq. 4 (`fit`) to the run-averaged fields `mean`, with its estimate: the value of
/// that fit and, with two or more runs, the spread of the per-run fits / sqrt(runs) as its
/// error, else the fit's own.
fn velocity_estimate(
    mean: &CgFields,
    per_run: &[CgFields],
    fit: impl Fn(&CgFields) -> Result<VelocityFit, FitError>,
) -> Result<(VelocityFit, Estimate), FitError> {
    let on_mean = fit(mean)?;
    let runs: Vec<f64> = per_run
        .iter()
        .filter_map(|f| fit(f).ok())
        .map(|f| f.a)
        .collect();
    let se = if runs.len() > 1 {
        mean_se(&runs).1
    } else {
        on_mean.a_se
    };
    let a = Estimate::new(on_mean.a, se);
    Ok((on_mean, a))
}

/// Radii of the angular profiles, as fractions of the fill r1..r2.
const ANGULAR_RADII: [f64; 3] = [0.25, 0.5, 0.75];
/// Theta bins across the wedge of the angular profiles (odd: one on the centre line).
const ANGULAR_BINS: usize = 7;

/// The centre-line A (`s.a_centre_line`, cells with |theta| <= theta_w / 6; its error the
/// spread of the per-run fits with two or more runs) and the angular profiles
/// ([`angular_of_map`]) of the averaged map `m`, given the per-run maps `per_run`.
fn flow_across_the_wedge(
    s: &mut Summary,
    m: &RunAverage,
    per_run: &[CgFields],
    region: CentralRegion,
    scene: &HopperScene,
    r2: f64,
) -> Vec<AngularProfile> {
    let theta_w = scene.geometry.theta_w();
    let centre = |f: &CgFields| fit_centre_line(&f.r, &f.theta, &f.v_r, region, theta_w / 6.0);
    match velocity_estimate(&m.mean, per_run, centre) {
        Ok((_, a)) => s.a_centre_line = Some(a),
        Err(e) => s.warnings.push(format!("centre-line A: {e}")),
    }
    angular_of_map(m, scene, r2)
}

/// -r v_r against theta ([`angular_profiles`]) at a quarter, half and three quarters of the fill
/// r1..r2 (cm), in annuli one d_p either side, from a 2-D map.
pub fn angular_of_map(m: &RunAverage, scene: &HopperScene, r2: f64) -> Vec<AngularProfile> {
    let theta_w = scene.geometry.theta_w();
    let r1 = scene.geometry.r1();
    let radii = ANGULAR_RADII.map(|f| r1 + f * (r2 - r1));
    angular_profiles(
        &m.mean.r,
        &m.mean.theta,
        &m.mean.v_r,
        &m.se.v_r,
        &radii,
        scene.particles.d_p,
        theta_w,
        ANGULAR_BINS,
    )
}

/// The fits that need the stress, on the run-averaged flow profile `avg`: k in the central
/// region, the exit-stress fraction (Fig. 7), the mu(I) rheology (Eqs. 26-27), Savage's A
/// (Eq. 8) with the fitted k, and both theories against the data. Fills `s`, and returns the
/// theory rows [r, sigma_rr mu-I, phi mu-I, k mu-I, sigma_rr Savage] at the profile's radii
/// inside [r1, r2].
fn stress_fits(
    s: &mut Summary,
    avg: &RunAverage,
    region: CentralRegion,
    scene: &HopperScene,
    r2: f64,
) -> Vec<TheoryRow> {
    let r1 = scene.geometry.r1();
    let m = &avg.mean;
    let mut theory = Vec::new();
    match fit_stress_ratio(&m.r, &m.stress_ratio, region) {
        Ok(k) => {
            s.k_fitted = Some(Estimate::new(k.k, k.k_se));
            s.k_flat = Some(k.flat);
        }
        Err(e) => s.errors.push(e.to_string()),
    }
    match exit_stress_fraction(&m.r, &m.sigma_rr, Some(&avg.se.sigma_rr), r1) {
        Ok(x) => {
            s.exit_stress_fraction = Some(Estimate::new(x.fraction, x.fraction_se));
        }
        Err(e) => s.errors.push(e.to_string()),
    }
    let (friction, solid_fraction) = rheology_fits(m, region);
    match friction {
        Some(f) => {
            s.mu_s = Some(Estimate::new(f.mu_s, f.mu_s_se));
            s.a = Some(Estimate::new(f.a, f.a_se));
        }
        None => s.errors.push(format!(
            "fit of mu = mu_s + a I (Eq. 26): fewer than 3 bins with I > {I_MIN} below the surface layer, or a degenerate fit"
        )),
    }
    match solid_fraction {
        Some(f) => {
            s.phi0 = Some(Estimate::new(f.phi0, f.phi0_se));
            s.c = Some(Estimate::new(f.c, f.c_se));
        }
        None => s.errors.push(format!(
            "fit of phi = phi0 - c I (Eq. 27): fewer than 3 bins with I > {I_MIN} below the surface layer, or a degenerate fit"
        )),
    }
    let central: Vec<usize> = (0..m.len()).filter(|&b| region.contains(m.r[b])).collect();
    let rho_mean = {
        let v: Vec<f64> = central
            .iter()
            .map(|&b| m.rho[b])
            .filter(|x| x.is_finite())
            .collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    if let Some(Estimate { value: k, .. }) = s.k_fitted {
        match SavageModel::new(k, scene.savage_exit_radius(), r2, rho_mean, scene.g) {
            Ok(sav) => s.a_savage = Some(sav.velocity_constant()),
            Err(e) => s.errors.push(format!("Savage model: {e}")),
        }
    }
    // Theory against data at the profile's radii inside [r1, r2]: the model's points are
    // these bins', in order.
    let bins: Vec<usize> = (0..m.r.len())
        .filter(|&b| m.r[b] >= r1 && m.r[b] <= r2)
        .collect();
    let radii: Vec<f64> = bins.iter().map(|&b| m.r[b]).collect();
    if let (Some(a_fit), Some(mu_s), Some(a), Some(phi0), Some(c)) =
        (s.a_fitted, s.mu_s, s.a, s.phi0, s.c)
    {
        let (a_fit, phi0, c) = (a_fit.value, phi0.value, c.value);
        let model = LinearFriction::new(mu_s.value, a.value)
            .and_then(|law| {
                let sf = SolidFraction::new(phi0, c.max(0.0), PHI_MIN_DEFAULT.min(phi0))?;
                scene.mu_i_model(MuILaw::Linear(law), sf, a_fit, r2)
            })
            .and_then(|model| model.solve(&radii, &OdeOptions::default()));
        match model {
            Ok(sol) => {
                let savage = s.k_fitted.and_then(|k| {
                    SavageModel::new(k.value, scene.savage_exit_radius(), r2, rho_mean, scene.g)
                        .ok()
                });
                for p in &sol.points {
                    let sav = savage
                        .and_then(|m| m.sigma_rr(p.r.max(m.r1)).ok())
                        .unwrap_or(f64::NAN);
                    theory.push(TheoryRow {
                        r_cm: p.r,
                        mu_i_sigma_rr: p.sigma_rr,
                        mu_i_phi: p.phi,
                        mu_i_k_d: p.k_d,
                        savage_sigma_rr: sav,
                    });
                }
            }
            Err(e) => s.errors.push(format!("mu-I model (Eq. 18): {e}")),
        }
    }
    if !theory.is_empty() {
        let data_at = |col: &Vec<f64>| -> Vec<f64> { bins.iter().map(|&b| col[b]).collect() };
        let in_region: Vec<bool> = theory.iter().map(|t| region.contains(t.r_cm)).collect();
        let pick = |v: Vec<f64>| -> Vec<f64> {
            v.into_iter()
                .zip(&in_region)
                .map(|(x, ok)| if *ok { x } else { f64::NAN })
                .collect()
        };
        let sig = pick(data_at(&m.sigma_rr));
        let phi = pick(data_at(&m.phi));
        let kk = pick(data_at(&m.stress_ratio));
        let smax = sig
            .iter()
            .copied()
            .filter(|x| x.is_finite())
            .fold(0.0, f64::max);
        let col = |f: fn(&TheoryRow) -> f64| theory.iter().map(f).collect::<Vec<f64>>();
        s.mu_i_sigma_rr_rms = rms_rel(&col(|t| t.mu_i_sigma_rr), &sig, smax);
        s.mu_i_phi_rms = rms_rel(
            &col(|t| t.mu_i_phi),
            &phi,
            s.phi0.map_or(f64::NAN, |e| e.value),
        );
        s.mu_i_k_rms = rms_rel(
            &col(|t| t.mu_i_k_d),
            &kk,
            s.k_fitted.map_or(f64::NAN, |e| e.value),
        );
        s.savage_sigma_rr_rms = rms_rel(&col(|t| t.savage_sigma_rr), &sig, smax);
    }
    theory
}

/// Bins along x of a square-bin map: the number of bins before centre_b (z) first changes.
fn grid_nx(f: &CgFields) -> usize {
    let z0 = f.centre_b.first().copied().unwrap_or(0.0);
    f.centre_b.iter().take_while(|&&z| z == z0).count().max(1)
}
