//! `hopper-fit bench theory`: speed against error of the mu-I solvers (Eq. 18 with Dopri5 and
//! Dop853, Eq. 19) and the cost of a Savage profile point (Eq. 11), for S2 with Table II's
//! fitted A.

use std::hint::black_box;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;

use crate::analysis::chute::ChuteRheologyTable;
use crate::analysis::prediction::{DEFAULT_RHEOLOGY, ShiftLawCalibration, predict};
use crate::plot::work_precision::{PredictionBench, TheoryBench, TheoryBenchRow};
use crate::scene::system;
use crate::theory::exit_closure::ClosureOptions;
use crate::theory::rheology::PHI_MIN_DEFAULT;
use crate::theory::table_two::table_two_row;
use crate::theory::{
    JopFriction, LinearFriction, MuILaw, MuIModel, OdeMethod, OdeOptions, ProfilePoint,
    SolidFraction,
};

use crate::theory::radial_grid;
use crate::theory::savage::{K_DEFAULT, RHO_BULK_DEFAULT};

/// Arguments of `bench theory`.
#[derive(Debug, Args)]
pub struct BenchTheoryArgs {
    /// Timed repeats per case (the median is reported).
    #[arg(long, default_value_t = 7)]
    pub repeats: usize,
    /// Profile intervals per solve (radii from the exit to the free surface).
    #[arg(long, default_value_t = 10)]
    pub points: usize,
    /// Print JSON instead of Markdown.
    #[arg(long)]
    pub json: bool,
}

const RTOLS: [f64; 4] = [1e-3, 1e-6, 1e-9, 1e-12];
/// Root tolerance (in ln I) of the Eq. 19 rows; their error is the model error of Eq. 19.
const APPROX_TOL: f64 = 1e-12;
const REFERENCE_RTOL: f64 = 1e-13;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn max_rel_error(p: &[ProfilePoint], reference: &[ProfilePoint]) -> f64 {
    let scale = reference.iter().map(|x| x.sigma_rr).fold(0.0, f64::max);
    p.iter()
        .zip(reference)
        .map(|(a, b)| (a.sigma_rr - b.sigma_rr).abs() / scale)
        .fold(0.0, f64::max)
}

fn timed<T>(repeats: usize, mut f: impl FnMut() -> Result<T>) -> Result<(T, f64)> {
    let mut times = Vec::with_capacity(repeats);
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        let v = f()?;
        times.push(t.elapsed().as_secs_f64());
        last = Some(v);
    }
    Ok((last.context("no repeats")?, median(times)))
}

/// Runs the benchmark and returns the report.
pub fn bench(args: &BenchTheoryArgs) -> Result<TheoryBench> {
    let scene = system("S2")?;
    let a_fit = table_two_row("S2")?.context("S2 not in Table II")?.a_fitted;
    let make = |law: MuILaw| {
        MuIModel::new(
            law,
            SolidFraction::new(0.60, 0.3, PHI_MIN_DEFAULT)?,
            scene.particles.rho_p,
            scene.particles.d_p,
            scene.g,
            a_fit,
            scene.savage_exit_radius(),
            scene.geometry.r2,
        )
    };
    let cases = [
        (
            "linear mu_s=0.36 a=0.7",
            make(MuILaw::Linear(LinearFriction::new(0.36, 0.7)?))?,
        ),
        ("Jop (paper)", make(MuILaw::Jop(JopFriction::paper()))?),
    ];
    let radii = radial_grid(scene.savage_exit_radius(), scene.geometry.r2, args.points);
    let mut rows = Vec::new();
    let mut spread = Vec::new();
    for (name, model) in &cases {
        let opts = |method, rtol| OdeOptions {
            method,
            rtol,
            ..OdeOptions::default()
        };
        let reference = model.solve(&radii, &opts(OdeMethod::Dop853, REFERENCE_RTOL))?;
        let other = model.solve(&radii, &opts(OdeMethod::Dopri5, REFERENCE_RTOL))?;
        spread.push((
            name.to_string(),
            max_rel_error(&other.points, &reference.points),
        ));
        for (method, label) in [(OdeMethod::Dopri5, "dopri5"), (OdeMethod::Dop853, "dop853")] {
            for rtol in RTOLS {
                let (sol, t) = timed(args.repeats, || {
                    Ok(model.solve(&radii, &opts(method, rtol))?)
                })?;
                rows.push(TheoryBenchRow {
                    law: name.to_string(),
                    method: label.into(),
                    rtol,
                    max_rel_error: max_rel_error(&sol.points, &reference.points),
                    num_eval: Some(sol.stats.num_eval),
                    time_per_solve_us: t * 1e6,
                });
            }
        }
        {
            let (p, t) = timed(args.repeats, || Ok(model.approximate(&radii, APPROX_TOL)?))?;
            rows.push(TheoryBenchRow {
                law: name.to_string(),
                method: "approx (Eq. 19)".into(),
                rtol: APPROX_TOL,
                max_rel_error: max_rel_error(&p, &reference.points),
                num_eval: None,
                time_per_solve_us: t * 1e6,
            });
        }
    }
    let savage = scene.savage_model(K_DEFAULT, RHO_BULK_DEFAULT)?;
    let grid = radial_grid(savage.r1, savage.r2, 100_000);
    let (_, t) = timed(args.repeats, || {
        let mut acc = 0.0;
        for &r in &grid {
            acc += savage.sigma_rr(black_box(r))?;
        }
        Ok(black_box(acc))
    })?;
    Ok(TheoryBench {
        prediction: Some(prediction_row(args.repeats)?),
        machine: Some(super::machine()),
        points: radii.len(),
        reference_rtol: REFERENCE_RTOL,
        reference_spread: spread,
        rows,
        savage_ns_per_point: t / grid.len() as f64 * 1e9,
    })
}

/// One prediction of S2's A (the default closure and rheology, built-in calibration): its time
/// and its difference from one with the Eq. 18 integration at rtol 1e-12.
fn prediction_row(repeats: usize) -> Result<PredictionBench> {
    let scene = system("S2")?;
    let cal = ShiftLawCalibration::default_calibration(DEFAULT_RHEOLOGY)?;
    let chute = ChuteRheologyTable::default_table()?;
    let opts = ClosureOptions::default();
    let (pr, t) = timed(repeats, || predict(&scene, &cal, &opts, &chute))?;
    let tight = ClosureOptions {
        ode: OdeOptions {
            rtol: 1e-12,
            ..opts.ode
        },
        ..opts
    };
    let reference = predict(&scene, &cal, &tight, &chute)?;
    Ok(PredictionBench {
        system: scene.name.clone(),
        closure: format!("{} ({})", pr.closure, pr.rheology_source.name()),
        a_predicted: pr.a_predicted,
        solves: pr.solves,
        time_ms: t * 1e3,
        rtol_ode: opts.ode.rtol,
        rtol_a: opts.rtol_a,
        rel_error: (pr.a_predicted / reference.a_predicted - 1.0).abs(),
    })
}

/// Runs `bench theory`.
pub fn run(args: BenchTheoryArgs) -> Result<()> {
    let report = bench(&args)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "mu-I model, S2 geometry, A = Table II A_fitted, phi = 0.60 - 0.3 I; {} radii per solve; \
         reference: Dop853 at rtol {:e}",
        report.points, report.reference_rtol
    );
    for (law, s) in &report.reference_spread {
        println!(
            "reference spread (Dopri5 vs Dop853 at rtol {:e}), {law}: {s:.1e}",
            report.reference_rtol
        );
    }
    println!();
    print!("{}", report.markdown_table());
    println!(
        "\nSavage profile (Eq. 11): {:.1} ns per point",
        report.savage_ns_per_point
    );
    if let Some(p) = &report.prediction {
        println!(
            "Prediction of A without a run ({}, {}): A = {:.4} cm^2/s in {:.1} ms ({} Eq. 18 solves; \
             rtol {:e}, root rtol {:e}); {:.1e} from the prediction at rtol 1e-12",
            p.system,
            p.closure,
            p.a_predicted,
            p.time_ms,
            p.solves,
            p.rtol_ode,
            p.rtol_a,
            p.rel_error
        );
    }
    Ok(())
}
