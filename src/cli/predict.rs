//! `hopper-fit predict`: a system's discharge with no simulation: A from the correlation
//! Eq. 29, mdot from Eq. 10, and the mu-I profiles (Eq. 18) with that A and a given rheology.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use super::SceneArgs;
use super::theory::{MethodArg, MuIArgs, TheoryCommand, VariantArg};
use crate::analysis::closure::compare_closures;
use crate::analysis::{AnalysisOptions, RunOptions, StudyOptions, analyse_studies};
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
}

/// Runs `predict`.
pub fn run(p: PredictArgs) -> Result<()> {
    if !p.compare.is_empty() {
        return compare(&p);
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
    let study = analyse_studies(
        &p.compare,
        &StudyOptions {
            run: RunOptions {
                analysis: AnalysisOptions::default(),
                threads: 0,
                progress: false,
            },
            progress: !p.json,
            fail_fast: false,
        },
    )?;
    let cmp = compare_closures(&study, &ClosureOptions::default())?;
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
            .map(|c| format!("{} ({})", c.closure, c.rheology.name())),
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
            c.rheology.name(),
            100.0 * c.max_abs_error,
            100.0 * c.rms_error,
            c.failed
        );
    }
    Ok(())
}
