//! The exit closures of the mu-I model measured on a study: every analysed system's fitted A
//! against the A each closure predicts for it (leave-one-out, [`crate::fit::exit_closure`]),
//! with each source of the rheology, beside Eq. 29 and Savage's Eq. 8.

use anyhow::{Result, anyhow};
use serde::{Deserialize, Serialize};

use super::chute::ChuteRheologyTable;
use super::study::{Study, SystemResult};
use crate::fit::exit_closure::{
    ClosureCase, ExitLength, LooPrediction, error_summary, leave_one_out_exit_radius,
    leave_one_out_fraction_law, leave_one_out_free_fall, leave_one_out_shift_law,
};
use crate::scene::HopperScene;
use crate::theory::exit_closure::ClosureOptions;
use crate::theory::rheology::{
    JopFriction, LinearFriction, MuILaw, PHI_MIN_DEFAULT, SolidFraction,
};

/// Where the mu-I rheology of a prediction comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RheologySource {
    /// The hopper run's own fits of Eqs. 26-27 (`fits.json`): a consistency check, not a
    /// prediction.
    Hopper,
    /// The paper's inclined-plane constants for every system: Eq. 28 (mu_s 0.364, mu_m 0.968,
    /// I0 0.875) and Eq. 27 with phi0 0.60, c 0.3.
    Paper,
    /// Eqs. 26-27 fitted to inclined-plane runs of the system's own grains (mu_p, stiffness):
    /// a [`ChuteRheologyTable`], no hopper run.
    Chute,
}

impl RheologySource {
    /// Every source, in the order of the tables.
    pub const ALL: [RheologySource; 3] = [
        RheologySource::Hopper,
        RheologySource::Paper,
        RheologySource::Chute,
    ];

    /// Its name in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            RheologySource::Hopper => "hopper",
            RheologySource::Paper => "paper",
            RheologySource::Chute => "chute",
        }
    }
}

/// The paper's solid-fraction law for the paper rheology (Eq. 27: phi0, c).
pub const PAPER_SOLID_FRACTION: (f64, f64) = (0.60, 0.3);

/// The paper's rheology: Eq. 28 with its inclined-plane constants and Eq. 27 with
/// [`PAPER_SOLID_FRACTION`], the same for every system.
pub fn paper_rheology() -> Result<(MuILaw, SolidFraction)> {
    let (phi0, c) = PAPER_SOLID_FRACTION;
    Ok((
        MuILaw::Jop(JopFriction::paper()),
        SolidFraction::new(phi0, c, PHI_MIN_DEFAULT)?,
    ))
}

/// The rheology of `scene` from a source that needs no hopper run (`paper` or `chute`, the
/// latter from `chute`), with a note on how it was found.
pub fn scene_rheology(
    scene: &HopperScene,
    source: RheologySource,
    chute: &ChuteRheologyTable,
) -> Result<(MuILaw, SolidFraction, String)> {
    match source {
        RheologySource::Paper => {
            let (law, sf) = paper_rheology()?;
            Ok((law, sf, "the paper's Eqs. 27-28".into()))
        }
        RheologySource::Chute => {
            let r = chute.for_scene(scene)?;
            Ok((MuILaw::Linear(r.friction), r.solid_fraction, r.note))
        }
        RheologySource::Hopper => Err(anyhow!(
            "{}: the `hopper` rheology is a run's own fit; a scene without a run needs `paper` or `chute`",
            scene.name
        )),
    }
}

/// `system` as a closure case with the rheology of `source` (`chute` from `chute`).
pub fn closure_case(
    system: &SystemResult,
    source: RheologySource,
    chute: &ChuteRheologyTable,
) -> Result<ClosureCase> {
    let s = &system.analysis.summary;
    let scene = &system.scene;
    let a_dem = s
        .a_fitted
        .map(|e| e.value)
        .ok_or_else(|| anyhow!("{}: no fitted A", system.name))?;
    let (law, solid_fraction) = match source {
        RheologySource::Hopper => {
            let value = |e: Option<super::Estimate>| e.map(|e| e.value);
            let (Some(mu_s), Some(a), Some(phi0), Some(c)) =
                (value(s.mu_s), value(s.a), value(s.phi0), value(s.c))
            else {
                return Err(anyhow!(
                    "{}: its run has no fit of Eqs. 26-27 (mu_s, a, phi0, c)",
                    system.name
                ));
            };
            (
                MuILaw::Linear(LinearFriction::new(mu_s, a)?),
                SolidFraction::new(phi0, c.max(0.0), PHI_MIN_DEFAULT.min(phi0))?,
            )
        }
        RheologySource::Paper | RheologySource::Chute => {
            let (law, sf, _) = scene_rheology(scene, source, chute)?;
            (law, sf)
        }
    };
    Ok(ClosureCase {
        name: system.name.clone(),
        model: scene.mu_i_model(law, solid_fraction, a_dem, s.r2_cm)?,
        d_p: scene.particles.d_p,
        d0: scene.geometry.d0,
        mu_p: scene.contact.mu_p,
        a_dem,
        exit_fraction: s.exit_stress_fraction.map(|e| e.value),
    })
}

/// One closure with one rheology source over the study.
#[derive(Debug, Clone, Serialize)]
pub struct ClosureColumn {
    /// The closure: `effective_exit_<length>`, `shift_law`, `fraction_law` or `free_fall`.
    pub closure: String,
    /// The rheology source; `None` for a closure that does not use the mu-I model
    /// (`free_fall`).
    pub rheology: Option<RheologySource>,
    /// One row per system with a fitted A, in the study's order.
    pub rows: Vec<LooPrediction>,
    /// Largest |relative error| of A.
    pub max_abs_error: f64,
    /// RMS relative error of A.
    pub rms_error: f64,
    /// Systems with no prediction.
    pub failed: usize,
}

impl ClosureColumn {
    /// Name of its rheology source in tables and figures, `none` without one.
    pub fn rheology_name(&self) -> &'static str {
        self.rheology.map_or("none", RheologySource::name)
    }
}

/// Every closure measured on a study.
#[derive(Debug, Clone, Serialize)]
pub struct ClosureComparison {
    /// The systems, in order.
    pub systems: Vec<String>,
    /// Their fitted A (cm^2/s).
    #[serde(rename = "A_dem")]
    pub a_dem: Vec<f64>,
    /// Eq. 29 with the paper's constants (cm^2/s).
    #[serde(rename = "A_eq29")]
    pub a_eq29: Vec<f64>,
    /// Savage's Eq. 8 with the run's fitted k, where it has one (cm^2/s).
    #[serde(rename = "A_savage")]
    pub a_savage: Vec<Option<f64>>,
    /// The closures.
    pub columns: Vec<ClosureColumn>,
}

/// Measures every closure with every rheology source (`chute` from `chute`) on the systems
/// of `study` that have a fitted A.
pub fn compare_closures(
    study: &Study,
    opts: &ClosureOptions,
    chute: &ChuteRheologyTable,
) -> Result<ClosureComparison> {
    let systems: Vec<&SystemResult> = study
        .systems
        .iter()
        .filter(|s| s.analysis.summary.a_fitted.is_some())
        .collect();
    let mut columns = Vec::new();
    for source in RheologySource::ALL {
        let cases: Vec<ClosureCase> = systems
            .iter()
            .map(|s| closure_case(s, source, chute))
            .collect::<Result<_>>()?;
        for length in ExitLength::ALL {
            let rows = leave_one_out_exit_radius(&cases, length, opts)?;
            columns.push(column(
                format!("effective_exit_{}", length.symbol()),
                Some(source),
                rows,
            ));
        }
        if let Ok(rows) = leave_one_out_shift_law(&cases, opts) {
            columns.push(column("shift_law".into(), Some(source), rows));
        }
        if let Ok(rows) = leave_one_out_fraction_law(&cases, opts) {
            columns.push(column("fraction_law".into(), Some(source), rows));
        }
    }
    // The free fall does not use the rheology: one column (the hopper source's cases carry
    // the same A, r1 and d0 as any other's).
    let cases: Vec<ClosureCase> = systems
        .iter()
        .map(|s| closure_case(s, RheologySource::Hopper, chute))
        .collect::<Result<_>>()?;
    if let Ok(rows) = leave_one_out_free_fall(&cases) {
        columns.push(column("free_fall".into(), None, rows));
    }
    Ok(ClosureComparison {
        systems: systems.iter().map(|s| s.name.clone()).collect(),
        a_dem: systems
            .iter()
            .map(|s| s.analysis.summary.a_fitted.map_or(f64::NAN, |e| e.value))
            .collect(),
        a_eq29: systems
            .iter()
            .map(|s| s.scene.correlation_velocity_constant())
            .collect(),
        a_savage: systems
            .iter()
            .map(|s| s.analysis.summary.a_savage)
            .collect(),
        columns,
    })
}

fn column(
    closure: String,
    rheology: Option<RheologySource>,
    rows: Vec<LooPrediction>,
) -> ClosureColumn {
    let (max_abs_error, rms_error, failed) = error_summary(&rows);
    ClosureColumn {
        closure,
        rheology,
        rows,
        max_abs_error,
        rms_error,
        failed,
    }
}
