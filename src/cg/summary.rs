//! The one-object summary of a system's analysis (the `--json` output of `hopper-fit --dumps`):
//! the fitted constants with their standard errors, the Savage prediction with the fitted k,
//! the flow rate and the windows used.

use serde::Serialize;

use super::analysis::{RunAnalysis, SeedAverage};
use crate::scene::HopperScene;
use crate::theory::SavageModel;

/// Headline numbers of one system, averaged over its runs. Field names follow the CLI's JSON
/// contract.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[allow(non_snake_case)]
pub struct Summary {
    /// Scene name.
    pub system: String,
    /// Runs (seeds) averaged.
    pub runs: usize,
    /// A fitted to the mean v_r profile (Eq. 4), cm^2/s.
    pub A_fitted: f64,
    /// Its standard error.
    pub A_fitted_se: f64,
    /// R^2 of that fit.
    pub A_fitted_r_squared: f64,
    /// Level of k in the central region.
    pub k_fitted: f64,
    /// Its standard error.
    pub k_fitted_se: f64,
    /// Whether the k profile passed the flatness check.
    pub k_flat: bool,
    /// A from Savage's Eq. 8 with the fitted k, at the exit radius r1 + d_p/2
    /// (`HopperScene::savage_exit_radius`); `None` when Eq. 8 has no real solution for k.
    pub A_savage: Option<f64>,
    /// Mean mass flow rate (g/s).
    pub mdot_g_per_s: f64,
    /// Its standard error.
    pub mdot_se: f64,
    /// sigma_rr(r1) / sigma_rr,max (Fig. 7).
    pub exit_stress_fraction: f64,
    /// Its standard error (NaN for a single run).
    pub exit_stress_fraction_se: f64,
    /// mu_s of Eq. 26 (None when fewer than 3 bins have I > 0.02).
    pub mu_s: Option<f64>,
    /// a of Eq. 26.
    pub a: Option<f64>,
    /// phi0 of Eq. 27.
    pub phi0: Option<f64>,
    /// c of Eq. 27.
    pub c: Option<f64>,
    /// Steady window of each run, [start, end] in s.
    pub steady_window_s: Vec<[f64; 2]>,
    /// Frames averaged over all runs.
    pub frames_used: u64,
}

impl Summary {
    /// Builds the summary from the runs of one scene and their average.
    pub fn new(scene: &HopperScene, runs: &[RunAnalysis], avg: &SeedAverage) -> Self {
        let f = &avg.fits;
        let g = &scene.geometry;
        let a_savage = SavageModel::new(
            f.stress_ratio.k,
            scene.savage_exit_radius(),
            g.r2,
            // rho does not enter Eq. 8; any positive value.
            scene.particles.rho_p,
            scene.g,
        )
        .ok()
        .map(|m| m.velocity_constant())
        .filter(|a| a.is_finite());
        Self {
            system: scene.name.clone(),
            runs: avg.runs,
            A_fitted: f.velocity.a,
            A_fitted_se: f.velocity.a_se,
            A_fitted_r_squared: f.velocity.r_squared,
            k_fitted: f.stress_ratio.k,
            k_fitted_se: f.stress_ratio.k_se,
            k_flat: f.stress_ratio.flat,
            A_savage: a_savage,
            mdot_g_per_s: avg.mdot,
            mdot_se: avg.mdot_se,
            exit_stress_fraction: f.exit_stress.fraction,
            exit_stress_fraction_se: f.exit_stress.fraction_se,
            mu_s: f.friction.as_ref().map(|x| x.mu_s),
            a: f.friction.as_ref().map(|x| x.a),
            phi0: f.solid_fraction.as_ref().map(|x| x.phi0),
            c: f.solid_fraction.as_ref().map(|x| x.c),
            steady_window_s: runs
                .iter()
                .map(|r| [r.steady_window.t_start, r.steady_window.t_end])
                .collect(),
            frames_used: avg.frames_used,
        }
    }
}
