//! A system's discharge predicted with no simulation of it: the mu-I model (Eq. 18) with a
//! rheology that needs no hopper run (the paper's Eqs. 27-28, or Eqs. 26-27 fitted to
//! inclined-plane runs of the system's grains), closed at the exit by the shift law calibrated on a study
//! (`fit::exit_closure::fit_shift_law`), then mdot from Eq. 10 with the density the model
//! gives at the exit.

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};

use super::chute::ChuteRheologyTable;
use super::closure::{RheologySource, closure_case, scene_rheology};
use super::study::Study;
use crate::fit::exit_closure::{ShiftLaw, error_summary, fit_shift_law, leave_one_out_shift_law};
use crate::scene::{HopperScene, catalogue};
use crate::theory::correlation::mass_flow_rate;
use crate::theory::exit_closure::{ClosureOptions, ExitCondition, close_at_exit};
use crate::theory::table_two::table_two_row;

/// The calibration `predict --system --rheology paper` uses unless given another: the shift
/// law fitted on the full-height study (`reference_data/native/full-ly5`) with the paper's
/// rheology, made by `hopper-fit predict --calibrate reference_data/native/full-ly5
/// --rheology paper`.
pub const PAPER_CALIBRATION: &str =
    include_str!("../../reference_data/native/full-ly5/shift_law_paper.json");

/// The calibration `predict --system --rheology chute` uses unless given another: the shift
/// law fitted on the same study with the built-in chute rheology
/// ([`super::chute::DEFAULT_CHUTE_RHEOLOGY`]).
pub const CHUTE_CALIBRATION: &str =
    include_str!("../../reference_data/native/full-ly5/shift_law_chute.json");

/// The rheology of a prediction unless another is asked for.
pub const DEFAULT_RHEOLOGY: RheologySource = RheologySource::Chute;

/// The name of the default closure.
pub const SHIFT_LAW: &str = "shift_law";

/// The shift law's constants fitted on a study, with how well the law did there left out one
/// system at a time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShiftLawCalibration {
    /// The closure ([`SHIFT_LAW`]).
    pub closure: String,
    /// The rheology the shifts were measured with (a prediction needs `paper` or `chute`).
    pub rheology_source: RheologySource,
    /// The constants.
    pub law: ShiftLaw,
    /// The systems it was fitted on.
    pub systems: Vec<String>,
    /// Largest |relative error| of A, leave-one-out, on those systems.
    pub loo_max_abs_error: f64,
    /// RMS relative error of A, leave-one-out.
    pub loo_rms_error: f64,
}

impl ShiftLawCalibration {
    /// The committed calibration for `source` ([`PAPER_CALIBRATION`], [`CHUTE_CALIBRATION`]).
    pub fn default_calibration(source: RheologySource) -> Result<Self> {
        let text = match source {
            RheologySource::Paper => PAPER_CALIBRATION,
            RheologySource::Chute => CHUTE_CALIBRATION,
            RheologySource::Hopper => bail!(
                "no built-in calibration for the `hopper` rheology: a prediction needs `paper` or `chute`"
            ),
        };
        serde_json::from_str(text).with_context(|| {
            format!(
                "the built-in shift-law calibration of the `{}` rheology",
                source.name()
            )
        })
    }

    /// A calibration file written by `predict --calibrate`.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let cal: Self = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a shift-law calibration", path.display()))?;
        if cal.closure != SHIFT_LAW {
            bail!(
                "{}: closure `{}`, expected `{SHIFT_LAW}`",
                path.display(),
                cal.closure
            );
        }
        Ok(cal)
    }
}

/// Fits the shift law on every system of `study` with a fitted A, with the rheology of
/// `source` (`chute` from `chute`), and measures it leave-one-out.
pub fn calibrate_shift_law(
    study: &Study,
    source: RheologySource,
    opts: &ClosureOptions,
    chute: &ChuteRheologyTable,
) -> Result<ShiftLawCalibration> {
    let cases = study
        .systems
        .iter()
        .filter(|s| s.analysis.summary.a_fitted.is_some())
        .map(|s| closure_case(s, source, chute))
        .collect::<Result<Vec<_>>>()?;
    let law = fit_shift_law(&cases, opts)?;
    let (max, rms, _) = error_summary(&leave_one_out_shift_law(&cases, opts)?);
    Ok(ShiftLawCalibration {
        closure: SHIFT_LAW.to_string(),
        rheology_source: source,
        law,
        systems: cases.into_iter().map(|c| c.name).collect(),
        loo_max_abs_error: max,
        loo_rms_error: rms,
    })
}

/// A predicted discharge.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Prediction {
    /// The scene.
    pub system: String,
    /// The closure.
    pub closure: String,
    /// Where the rheology came from.
    pub rheology_source: RheologySource,
    /// How the rheology was found (for `chute`: measured, or interpolated in mu_p).
    pub rheology_note: String,
    /// Predicted A (cm^2/s).
    #[serde(rename = "A_predicted")]
    pub a_predicted: f64,
    /// mdot of Eq. 10 with the model's exit density (g/s).
    pub mdot_g_per_s: f64,
    /// The model's bulk density at r1 (g/cm^3).
    pub rho_exit: f64,
    /// The model's solid fraction at r1.
    pub phi_exit: f64,
    /// The shift r1 - r_e of the law (cm).
    pub shift_cm: f64,
    /// The effective exit radius r_e, where sigma_rr = 0 (cm).
    pub r_e_cm: f64,
    /// Eq. 29 with the paper's constants, for comparison (cm^2/s).
    #[serde(rename = "A_eq29")]
    pub a_eq29: f64,
    /// Eq. 18 solves the root took.
    pub solves: usize,
}

/// Predicts `scene`'s A and mdot from the calibration's rheology (`paper`, or `chute` from
/// `chute`) and its shift law: no run of the scene is used. A calibration made with the
/// `hopper` rheology is refused (it needs the scene's own run).
pub fn predict(
    scene: &HopperScene,
    cal: &ShiftLawCalibration,
    opts: &ClosureOptions,
    chute: &ChuteRheologyTable,
) -> Result<Prediction> {
    let source = cal.rheology_source;
    if source == RheologySource::Hopper {
        bail!(
            "the calibration was made with the `hopper` rheology; a prediction without a run \
             needs one made with `paper` or `chute` (hopper-fit predict --calibrate DIR --rheology chute)"
        );
    }
    let (law, solid_fraction, note) = scene_rheology(scene, source, chute)?;
    let g = &scene.geometry;
    let model = scene.mu_i_model(law, solid_fraction, 0.0, g.r2)?;
    let shift = cal.law.shift(scene.particles.d_p, g.r1());
    let r_e = g.r1() - shift;
    let flow = close_at_exit(&model, ExitCondition::ZeroStressAt { r_e }, opts)
        .with_context(|| format!("{}: closure {SHIFT_LAW} (r_e = {r_e:.4} cm)", scene.name))?;
    let a = flow.velocity_constant;
    Ok(Prediction {
        system: scene.name.clone(),
        closure: SHIFT_LAW.to_string(),
        rheology_source: source,
        rheology_note: note,
        a_predicted: a,
        mdot_g_per_s: mass_flow_rate(flow.rho_exit, a, g.theta_w(), g.l_y),
        rho_exit: flow.rho_exit,
        phi_exit: flow.phi_exit,
        shift_cm: shift,
        r_e_cm: r_e,
        a_eq29: scene.correlation_velocity_constant(),
        solves: flow.solves,
    })
}

/// One Table I system's prediction beside the paper's Table II and, where a study has the
/// system, its run's fitted A.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CataloguePrediction {
    /// The system.
    pub system: String,
    /// Predicted A (cm^2/s).
    #[serde(rename = "A_predicted")]
    pub a_predicted: f64,
    /// Predicted mdot at Table I's thickness (g/s).
    pub mdot_g_per_s: f64,
    /// The model's bulk density at r1 (g/cm^3).
    pub rho_exit: f64,
    /// Table II's fitted A (cm^2/s).
    #[serde(rename = "A_table2")]
    pub a_table2: Option<f64>,
    /// Table II's mdot (g/s).
    pub mdot_table2: Option<f64>,
    /// The study run's fitted A (cm^2/s).
    #[serde(rename = "A_run")]
    pub a_run: Option<f64>,
    /// Whether the calibration was fitted on this system (its error is then in-sample).
    pub calibrated_on_it: bool,
    /// How the rheology was found.
    pub rheology_note: String,
}

/// [`predict`] for every Table I system at full scale, beside Table II and `study`'s runs.
pub fn predict_catalogue(
    cal: &ShiftLawCalibration,
    study: Option<&Study>,
    opts: &ClosureOptions,
    chute: &ChuteRheologyTable,
) -> Result<Vec<CataloguePrediction>> {
    catalogue()?
        .into_iter()
        .map(|row| {
            let name = row.system.as_str();
            let pr = predict(&row.scene(), cal, opts, chute)?;
            let paper = table_two_row(name)?;
            Ok(CataloguePrediction {
                system: row.system.clone(),
                a_predicted: pr.a_predicted,
                mdot_g_per_s: pr.mdot_g_per_s,
                rho_exit: pr.rho_exit,
                a_table2: paper.as_ref().map(|r| r.a_fitted),
                mdot_table2: paper.as_ref().map(|r| r.mdot),
                a_run: study
                    .and_then(|st| st.system(name))
                    .and_then(|s| s.analysis.summary.a_fitted)
                    .map(|e| e.value),
                calibrated_on_it: cal.systems.iter().any(|s| s == name),
                rheology_note: pr.rheology_note,
            })
        })
        .collect()
}
