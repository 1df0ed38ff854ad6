//! `hopper-fit predict`: a system's discharge with no simulation: A from the correlation
//! Eq. 29, mdot from Eq. 10, and the mu-I profiles (Eq. 18) with that A and a given rheology;
//! or (`--closure shift_law`) A from the mu-I model closed at the exit with a rheology that
//! needs no hopper run (`--rheology chute`, the default: inclined-plane runs of the system's
//! grains; or `paper`), mdot from Eq. 10 with the model's exit density; `--calibrate` fits
//! the closure on a study, `--compare` measures every closure on one.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use super::SceneArgs;
use super::theory::{MethodArg, MuIArgs, TheoryCommand, VariantArg};
use crate::analysis::chute::ChuteRheologyTable;
use crate::analysis::closure::{RheologySource, compare_closures};
use crate::analysis::prediction::{
    ShiftLawCalibration, calibrate_shift_law, predict, predict_catalogue,
};
use crate::analysis::{AnalysisOptions, RunOptions, StudyOptions, analyse_studies};
use crate::plot::closure::fig_closure_parity;
use crate::plot::{Format, draw_all};
use crate::theory::correlation::{VelocityCorrelation, mass_flow_rate};
use crate::theory::exit_closure::ClosureOptions;
use crate::theory::rheology::PHI_MIN_DEFAULT;

/// Arguments of `predict`.
#[derive(Debug, Args)]
pub struct PredictArgs {
    /// The scene (geometry, d_p and mu_p enter Eq. 29).
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Bulk density in Eq. 10 (g/cm^3); default: the effective exit density of Fig. 16.
    #[arg(long, default_value_t = crate::theory::savage::RHO_BULK_DEFAULT)]
    pub rho: f64,
    /// mu_s of Eq. 26 (default: the base case S2's fitted value, mu_s = 0.36).
    #[arg(long = "mu-s", default_value_t = 0.36)]
    pub mu_s: f64,
    /// a of Eq. 26.
    #[arg(long, default_value_t = 0.7)]
    pub a: f64,
    /// phi0 of Eq. 27.
    #[arg(long, default_value_t = 0.60)]
    pub phi0: f64,
    /// c of Eq. 27.
    #[arg(long, default_value_t = 0.3)]
    pub c: f64,
    /// Radii of the printed profile.
    #[arg(long, default_value_t = 20)]
    pub points: usize,
    /// JSON output (the mu-I profile's JSON, after one line with A and mdot).
    #[arg(long)]
    pub json: bool,
    /// Write the profile as CSV or Parquet.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Instead of one system: measure every exit closure, leave-one-out, on the systems of
    /// these study folders (as `table2 --runs` reads them), against their fitted A.
    #[arg(long, value_name = "DIR", num_args = 1..)]
    pub compare: Vec<PathBuf>,
    /// With --compare: also draw the parity figure (`fig_closure_parity`, PNG and SVG) into
    /// this folder.
    #[arg(long, value_name = "DIR", requires = "compare")]
    pub figure: Option<PathBuf>,
    /// Close the mu-I model at the exit (Eq. 18 with the rheology of --rheology) instead of
    /// using Eq. 29: `shift_law` (zero stress at r1 - (c0 + c1 d_p + c2 r1), constants from
    /// --calibration); mdot from Eq. 10 with the model's exit density.
    #[arg(long, value_parser = ["shift_law"])]
    pub closure: Option<String>,
    /// Rheology of --closure and --calibrate: `chute` (Eqs. 26-27 fitted to inclined-plane
    /// runs of the system's grains, from --chute-rheology) or `paper` (Eqs. 27-28 with the
    /// paper's constants for every system).
    #[arg(long, value_parser = ["chute", "paper"], default_value = "chute")]
    pub rheology: String,
    /// The chute rheology (JSON of `hopper-fit rheology --chute DIR... --json`); default: the
    /// built-in one, fitted to the repository's inclined-plane runs.
    #[arg(long, value_name = "FILE")]
    pub chute_rheology: Option<PathBuf>,
    /// Calibration of the closure (JSON of `predict --calibrate`; its rheology is the one it
    /// was made with); default: the built-in one of --rheology, fitted on the full-height
    /// study of the repository.
    #[arg(long, value_name = "FILE", requires = "closure")]
    pub calibration: Option<PathBuf>,
    /// With --closure: every Table I system, beside Table II and, with --runs, the fitted A of
    /// the study's runs.
    #[arg(long, requires = "closure")]
    pub all: bool,
    /// With --closure --all: study folders whose fitted A the predictions are compared with.
    #[arg(long, value_name = "DIR", num_args = 1.., requires = "all")]
    pub runs: Vec<PathBuf>,
    /// Fit the shift-law closure on the systems of these study folders with the rheology of
    /// --rheology and print the calibration (JSON, for --calibration).
    #[arg(long, value_name = "DIR", num_args = 1..)]
    pub calibrate: Vec<PathBuf>,
}

pub(crate) fn load_study(dirs: &[PathBuf], progress: bool) -> Result<crate::analysis::Study> {
    analyse_studies(
        dirs,
        &StudyOptions {
            run: RunOptions {
                analysis: AnalysisOptions::default(),
                threads: 0,
                progress: false,
            },
            progress,
            fail_fast: false,
        },
    )
}

/// The rheology source named by --rheology.
fn rheology_source(p: &PredictArgs) -> RheologySource {
    if p.rheology == "paper" {
        RheologySource::Paper
    } else {
        RheologySource::Chute
    }
}

/// The chute rheology of --chute-rheology, or the built-in one.
fn chute_table(p: &PredictArgs) -> Result<ChuteRheologyTable> {
    match &p.chute_rheology {
        Some(path) => ChuteRheologyTable::load(path),
        None => ChuteRheologyTable::default_table(),
    }
}

/// Runs `predict`.
pub fn run(p: PredictArgs) -> Result<()> {
    if !p.compare.is_empty() {
        return compare(&p);
    }
    if !p.calibrate.is_empty() {
        let study = load_study(&p.calibrate, false)?;
        let cal = calibrate_shift_law(
            &study,
            rheology_source(&p),
            &ClosureOptions::default(),
            &chute_table(&p)?,
        )?;
        println!("{}", serde_json::to_string_pretty(&cal)?);
        return Ok(());
    }
    if p.closure.is_some() {
        return closed(&p);
    }
    let scene = p.scene.resolve(None)?;
    let g = &scene.geometry;
    let a = VelocityCorrelation::paper().predict_a(
        scene.g,
        g.r1(),
        scene.particles.d_p,
        g.r2,
        scene.contact.mu_p,
    );
    let mdot = mass_flow_rate(p.rho, a, g.theta_w(), g.l_y);
    if p.json {
        println!(
            "{}",
            serde_json::json!({ "system": scene.name, "A_eq29": a, "rho": p.rho, "mdot_g_per_s": mdot })
        );
    } else {
        println!(
            "{}: Eq. 29 (C_A = 2.29, a1 = 1.63, a2 = 1.31, a3 = 0.38, mu_p0 = 0.23): A = {a:.3} cm^2/s; \
             Eq. 10 with rho = {} g/cm^3: mdot = {mdot:.3} g/s\n",
            scene.name, p.rho
        );
    }
    super::theory::run(TheoryCommand::MuI(Box::new(MuIArgs {
        scene: p.scene,
        a_flow: a,
        mu_s: Some(p.mu_s),
        a: Some(p.a),
        jop: None,
        phi0: p.phi0,
        c: p.c,
        phi_min: PHI_MIN_DEFAULT,
        method: MethodArg::Dop853,
        rtol: 1e-10,
        variant: VariantArg::Full,
        points: p.points,
        json: p.json,
        out: p.out,
    })))
}

/// `predict --compare DIR...`: every closure against every analysed system's fitted A.
fn compare(p: &PredictArgs) -> Result<()> {
    let study = load_study(&p.compare, !p.json)?;
    let cmp = compare_closures(&study, &ClosureOptions::default(), &chute_table(p)?)?;
    if let Some(dir) = &p.figure {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let formats = [Format::Png, Format::Svg];
        let (drawn, skipped) = draw_all(vec![fig_closure_parity(&cmp)], dir, &formats)?;
        for d in drawn {
            eprintln!(
                "{}",
                d.files
                    .iter()
                    .map(|f| f.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        for s in skipped {
            eprintln!("{s}");
        }
    }
    if p.json {
        println!("{}", serde_json::to_string_pretty(&cmp)?);
        return Ok(());
    }
    let pct = |x: Option<f64>| x.map_or("-".to_string(), |e| format!("{:+.1}", 100.0 * e));
    let mut head = vec![
        "system".to_string(),
        "A_DEM".into(),
        "Eq. 29".into(),
        "Eq. 8".into(),
    ];
    head.extend(
        cmp.columns
            .iter()
            .map(|c| format!("{} ({})", c.closure, c.rheology_name())),
    );
    println!("| {} |", head.join(" | "));
    println!("|{}", "---|".repeat(head.len()));
    for (i, name) in cmp.systems.iter().enumerate() {
        let a = cmp.a_dem[i];
        let mut row = vec![
            name.clone(),
            format!("{a:.2}"),
            pct(Some(cmp.a_eq29[i] / a - 1.0)),
            pct(cmp.a_savage[i].map(|s| s / a - 1.0)),
        ];
        row.extend(cmp.columns.iter().map(|c| {
            let r = &c.rows[i];
            format!("{} ({:.3})", pct(r.rel_error), r.constant)
        }));
        println!("| {} |", row.join(" | "));
    }
    for c in &cmp.columns {
        println!(
            "{} ({}): max |error| {:.1} %, RMS {:.1} %, {} without a prediction",
            c.closure,
            c.rheology_name(),
            100.0 * c.max_abs_error,
            100.0 * c.rms_error,
            c.failed
        );
    }
    Ok(())
}

/// `predict --closure NAME`: one system's predicted A and mdot, or (`--all`) every Table I
/// system's beside Table II and the runs of `--runs`.
fn closed(p: &PredictArgs) -> Result<()> {
    let cal = match &p.calibration {
        Some(path) => ShiftLawCalibration::load(path)?,
        None => ShiftLawCalibration::default_calibration(rheology_source(p))?,
    };
    let chute = chute_table(p)?;
    let opts = ClosureOptions::default();
    if !p.all {
        let pr = predict(&p.scene.resolve(None)?, &cal, &opts, &chute)?;
        if p.json {
            println!("{}", serde_json::to_string_pretty(&pr)?);
        } else {
            println!(
                "{}: closure {} (shift {:.4} cm, r_e = {:.4} cm), {} rheology ({}): A = {:.3} \
                 cm^2/s, rho_exit = {:.4} g/cm^3, mdot = {:.3} g/s (Eq. 29: A = {:.3})",
                pr.system,
                pr.closure,
                pr.shift_cm,
                pr.r_e_cm,
                pr.rheology_source.name(),
                pr.rheology_note,
                pr.a_predicted,
                pr.rho_exit,
                pr.mdot_g_per_s,
                pr.a_eq29
            );
        }
        return Ok(());
    }
    let study = if p.runs.is_empty() {
        None
    } else {
        Some(load_study(&p.runs, false)?)
    };
    let rows = predict_catalogue(&cal, study.as_ref(), &opts, &chute)?;
    if p.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    let pct = |a: f64, b: Option<f64>| {
        b.map_or("-".to_string(), |b| {
            format!("{:+.1}", 100.0 * (a / b - 1.0))
        })
    };
    println!(
        "| system | A predicted | mdot predicted | A vs Table II (%) | mdot vs Table II (%) | A vs run (%) |"
    );
    println!("|---|---|---|---|---|---|");
    for r in &rows {
        let (a, m) = (r.a_predicted, r.mdot_g_per_s);
        println!(
            "| {}{} | {a:.2} | {m:.2} | {} | {} | {} |",
            r.system,
            if r.calibrated_on_it { "*" } else { "" },
            pct(a, r.a_table2),
            pct(m, r.mdot_table2),
            pct(a, r.a_run)
        );
    }
    println!(
        "\n* in the calibration ({} systems, {} rheology; leave-one-out on them: max |error| {:.1} %, RMS {:.1} %)",
        cal.systems.len(),
        cal.rheology_source.name(),
        100.0 * cal.loo_max_abs_error,
        100.0 * cal.loo_rms_error
    );
    Ok(())
}
