//! `hopper-fit analyze --dumps ...`: from LAMMPS (or native-DEM) dumps to profiles, maps, the
//! fitted constants and their errors (paper Secs. III-IV; `cg::analyze_dumps`).

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;

use crate::cg::flow::count_rate;
use crate::cg::{
    AnalysisOptions, Apex, ShearRateChoice, StressSource, Summary, analyze_dumps, average_runs,
};
use crate::report::table::{TableColumn, frame, write_table};

use super::SceneArgs;

/// Arguments of `analyze`.
#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    /// Dump files or glob patterns: `dump custom` particles, `dump local` contacts, optionally
    /// the `count.txt` of `fix ave/time` (picked up from each run directory otherwise). Files
    /// are grouped into runs (seeds) by directory (a `dumps/` folder belongs to its parent).
    #[arg(long, num_args = 1.., required = true)]
    pub dumps: Vec<String>,
    /// The scene the runs simulate.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Apex of the wedge in simulation coordinates (cm).
    #[arg(long, num_args = 2, value_names = ["X", "Z"], allow_negative_numbers = true)]
    pub apex: Option<Vec<f64>>,
    /// Output folder for tables (CSV and Parquet) and fits (JSON).
    #[arg(long, default_value = "hopper-fit-out")]
    pub out: PathBuf,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Use the per-atom stress columns c_sa[1..6] even when contact files are given.
    #[arg(long)]
    pub per_atom_stress: bool,
    /// Skip the 2-D maps.
    #[arg(long)]
    pub no_maps: bool,
    /// Inertial number from gamma_dot = 2A/r^2 with the fitted A instead of the measured
    /// velocity gradient.
    #[arg(long)]
    pub shear_rate_from_a: bool,
    /// Parsing threads per reader (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

/// Runs `analyze`.
pub fn run(a: AnalyzeArgs) -> Result<()> {
    let scene = a.scene.resolve(None)?;
    let apex = match a.apex.as_deref() {
        None => Apex::default(),
        Some([x, z]) => Apex { x: *x, z: *z },
        Some(v) => bail!("--apex takes two numbers X Z, got {}", v.len()),
    };
    let options = AnalysisOptions {
        apex,
        stress: if a.per_atom_stress {
            StressSource::PerAtom {
                prefix: "c_sa".into(),
            }
        } else {
            StressSource::Contacts
        },
        maps: !a.no_maps,
        shear_rate: if a.shear_rate_from_a {
            ShearRateChoice::FittedA
        } else {
            ShearRateChoice::Measured
        },
        ..Default::default()
    };
    let res = analyze_dumps(&scene, &a.dumps, &options, a.threads)?;
    let summary = Summary::new(&scene, &res.runs, &res.average);
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let write = |name: &str, cols: Vec<TableColumn>| -> Result<()> {
        let mut df = frame(cols)?;
        for ext in ["csv", "parquet"] {
            write_table(&mut df, &a.out.join(format!("{name}.{ext}")))?;
        }
        Ok(())
    };
    write("profile", res.average.profile.table_columns())?;
    let maps: Vec<_> = res.runs.iter().filter_map(|r| r.map.clone()).collect();
    if !maps.is_empty() {
        write("map", average_runs(&maps)?.table_columns())?;
    }
    if let Some(s) = &res.average.static_profile {
        write("static_profile", s.table_columns())?;
    }
    for (k, r) in res.runs.iter().enumerate() {
        let s = &r.series;
        write(
            &format!("series_run{k}"),
            vec![
                TableColumn::F64("t_s", s.t.clone()),
                TableColumn::F64("n", s.n.clone()),
                TableColumn::F64("mass_g", s.mass.clone()),
                TableColumn::F64(
                    "dn_dt_per_s",
                    count_rate(s, options.window_rule.half_span_s),
                ),
            ],
        )?;
    }
    let fits = serde_json::json!({
        "summary": summary,
        "fits": res.average.fits,
        "runs": res.runs.iter().zip(&res.files).map(|(r, f)| serde_json::json!({
            "dir": f.dir,
            "steady_window": r.steady_window,
            "mdot": r.mdot,
            "fits": r.fits,
            "frames_used": r.frames_used,
            "static_window": r.static_bed.as_ref().map(|s| s.window),
            "static_k": r.static_bed.as_ref().and_then(|s| s.stress_ratio.clone()),
        })).collect::<Vec<_>>(),
        "options": res.options,
    });
    let path = a.out.join("fits.json");
    std::fs::write(&path, serde_json::to_string_pretty(&fits)?)
        .with_context(|| format!("writing {}", path.display()))?;
    if a.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        let f = &res.average.fits;
        println!(
            "{}: {} run(s), {} frames in the steady windows",
            scene.name, summary.runs, summary.frames_used
        );
        for w in &summary.steady_window_s {
            println!("  steady window {:.4} - {:.4} s", w[0], w[1]);
        }
        println!(
            "  mdot  = {:.3} +- {:.3} g/s",
            summary.mdot_g_per_s, summary.mdot_se
        );
        println!(
            "  A     = {:.3} +- {:.3} cm^2/s (R^2 {:.4}, {} bins)",
            f.velocity.a, f.velocity.a_se, f.velocity.r_squared, f.velocity.n_bins
        );
        println!(
            "  k     = {:.3} +- {:.3} (flat: {}, drift {:.3})",
            f.stress_ratio.k, f.stress_ratio.k_se, f.stress_ratio.flat, f.stress_ratio.drift
        );
        if let Some(s) = summary.A_savage {
            println!("  A_savage (Eq. 8, fitted k) = {s:.3} cm^2/s");
        }
        println!(
            "  sigma_rr(r1)/max = {:.3} (max at r = {:.2} cm)",
            f.exit_stress.fraction, f.exit_stress.r_max
        );
        if let Some(m) = &f.friction {
            println!(
                "  mu = {:.3} + {:.3} I  (R^2 {:.3}, {} bins)",
                m.mu_s, m.a, m.r_squared, m.n
            );
        }
        if let Some(p) = &f.solid_fraction {
            println!(
                "  phi = {:.3} - {:.3} I (R^2 {:.3}, {} bins)",
                p.phi0, p.c, p.r_squared, p.n
            );
        }
        println!("  tables and fits.json in {}", a.out.display());
    }
    Ok(())
}
