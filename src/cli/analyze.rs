//! `hopper-fit --dumps run/*.dump` (also `hopper-fit analyze`): from dumps to profiles, fits
//! and the comparison with theory.

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args;

use super::SceneArgs;
use crate::analysis::{
    Analysis, AnalysisOptions, Estimate, MainJobOptions, MainJobResult, RunOptions,
};
use crate::cg::Apex;
use crate::plot::{FigureSet, Format, write_system_figures};

/// Arguments of the analysis.
#[derive(Debug, Clone, Args, Default)]
pub struct AnalyzeArgs {
    /// Per-atom `dump custom` files (plain or .gz, any column order), with the runs' `dump
    /// local` contact files and `count.txt` if there are any; folders and glob patterns are
    /// expanded. Files are grouped into runs (seeds) by folder; runs are averaged.
    #[arg(long, num_args = 1.., value_name = "FILE")]
    pub dumps: Vec<String>,
    /// The scene of the runs. Default: the `scene.toml` next to the dumps.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Apex of the wedge in the dumps' coordinates, X Z (cm). Default: the origin.
    #[arg(long, num_args = 2, value_names = ["X", "Z"], allow_negative_numbers = true)]
    pub apex: Option<Vec<f64>>,
    /// Output folder for profiles, maps (CSV and Parquet) and fits.json.
    #[arg(long, default_value = "hopper-fit-out")]
    pub out: PathBuf,
    /// Overwrite earlier results in --out.
    #[arg(long)]
    pub force: bool,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Parsing threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
    /// Figures written to <out>/figures/: formats, comma-separated (png, svg); empty or
    /// `none` for no figures.
    #[arg(long, default_value = "png,svg")]
    pub figures: String,
}

/// An estimate with 4 decimals, or `-`.
fn pm(e: Option<Estimate>) -> String {
    e.map_or_else(|| "-".to_string(), |e| e.pm(4))
}

/// A value without an error with 4 decimals, or `-`.
fn num(v: Option<f64>) -> String {
    pm(v.map(Estimate::bare))
}

/// What [`analyse_inputs`] made: the analysis and, when figures were asked for, the figures
/// written and skipped.
pub(crate) struct Analyzed {
    pub analysis: Analysis,
    pub figures: Option<FigureSet>,
}

/// The analysis without the printing: the main job ([`crate::analysis::run`]) on `a.dumps`
/// into `a.out`, then the figures of `a.figures`. `simulate --analyze` and `bench settings`
/// call this too, so every run goes through the one pipeline.
pub(crate) fn analyse_inputs(a: &AnalyzeArgs) -> Result<Analyzed> {
    if a.dumps.is_empty() {
        bail!("no input: give --dumps FILE... (see --help)");
    }
    let scene = if a.scene.is_unset() {
        None
    } else {
        Some(a.scene.resolve(None)?)
    };
    let apex = match a.apex.as_deref() {
        Some([x, z]) => Apex { x: *x, z: *z },
        _ => Apex::default(),
    };
    let options = MainJobOptions {
        run: RunOptions {
            analysis: AnalysisOptions {
                apex,
                ..AnalysisOptions::default()
            },
            threads: a.threads,
            progress: !a.quiet && !a.json,
        },
        out: Some(a.out.clone()),
        force: a.force,
    };
    let MainJobResult { scene, analysis } = crate::analysis::run(&a.dumps, scene, &options)?;
    let figures = if a.figures.trim().is_empty() || a.figures.trim() == "none" {
        None
    } else {
        let formats = Format::parse_list(&a.figures)?;
        Some(write_system_figures(
            &analysis,
            &scene,
            &a.out.join("figures"),
            &formats,
        )?)
    };
    Ok(Analyzed { analysis, figures })
}

/// Runs the analysis.
pub fn run(a: AnalyzeArgs) -> Result<()> {
    let Analyzed { analysis, figures } = analyse_inputs(&a)?;
    let s = &analysis.summary;
    if a.json {
        println!("{}", serde_json::to_string_pretty(s)?);
    } else {
        println!(
            "## {} ({} run(s), {} flowing + {} static frames; stress from {})",
            s.system, s.runs, s.frames_used, s.static_frames_used, s.stress_source
        );
        println!();
        println!("| quantity | value |");
        println!("|---|---|");
        println!(
            "| A fitted (cm^2/s), Eq. 4 | {} (R^2 {}) |",
            pm(s.a_fitted),
            num(s.a_r_squared)
        );
        println!(
            "| k fitted (central region) | {} (flat: {}) |",
            pm(s.k_fitted),
            s.k_flat.map_or("-".into(), |f| f.to_string())
        );
        println!("| A Savage (cm^2/s), Eq. 8 | {} |", num(s.a_savage));
        println!("| mdot (g/s) | {} |", pm(s.mdot_g_per_s));
        println!(
            "| exit stress / max (Fig. 7) | {} |",
            pm(s.exit_stress_fraction)
        );
        println!("| mu = mu_s + a I | mu_s {}, a {} |", pm(s.mu_s), pm(s.a));
        println!("| phi = phi0 - c I | phi0 {}, c {} |", pm(s.phi0), pm(s.c));
        println!("| r1, r2 used (cm) | {:.3}, {:.3} |", s.r1_cm, s.r2_cm);
        println!(
            "| mu-I vs data, RMS rel. (sigma_rr, phi, k) | {}, {}, {} |",
            num(s.mu_i_sigma_rr_rms),
            num(s.mu_i_phi_rms),
            num(s.mu_i_k_rms)
        );
        println!(
            "| Savage vs data, RMS rel. sigma_rr | {} |",
            num(s.savage_sigma_rr_rms)
        );
        for w in &s.steady_window_s {
            println!("| steady window (s) | {:.4} .. {:.4} |", w[0], w[1]);
        }
        println!("| profile error bars | {} |", s.profile_se_source);
        if let Some(p) = &analysis.profile {
            println!();
            println!("Radial profile during flow (every 4th bin):");
            println!();
            println!("| r (cm) | v_r (cm/s) | phi | sigma_rr (dyn/cm^2) | se | k |");
            println!("|---|---|---|---|---|---|");
            let m = &p.mean;
            for b in (0..m.len()).step_by(4) {
                if m.phi[b].is_finite() && m.phi[b] > 0.0 {
                    println!(
                        "| {:.2} | {:.2} | {:.3} | {:.1} | {:.1} | {:.3} |",
                        m.r[b],
                        m.v_r[b],
                        m.phi[b],
                        m.sigma_rr[b],
                        p.se.sigma_rr[b],
                        m.stress_ratio[b]
                    );
                }
            }
        }
        println!();
        println!("Tables and fits.json written to {}", a.out.display());
        if let Some(set) = &figures {
            let files = set.file_count();
            println!("Figures ({files} files) written to {}", set.dir.display());
            for s in &set.skipped {
                println!("  {s}");
            }
        }
    }
    for e in &s.errors {
        eprintln!("note: {e}");
    }
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
    Ok(())
}
