//! `hopper-fit rheology --chute DIR...`: Eqs. 26-27 fitted to inclined-plane runs, one fit per
//! kind of grain (`analysis::chute::fit_chute_rheology`); `--json` is the table `predict
//! --rheology chute --chute-rheology FILE` reads.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use crate::analysis::chute::{ChuteRheologyTable, fit_chute_rheology};
use crate::plot::chute_rheology::fig_chute_rheology;
use crate::plot::{Format, draw_all};

/// Arguments of `rheology`.
#[derive(Debug, Args)]
pub struct RheologyArgs {
    /// Chute run folders (`hopper-fit simulate --chute` or a LAMMPS run of `deck --chute`:
    /// scene.toml and profile.txt), several angles per kind of grain.
    #[arg(long, value_name = "DIR", num_args = 1.., required = true)]
    pub chute: Vec<PathBuf>,
    /// Print the table as JSON (for `predict --chute-rheology FILE`).
    #[arg(long)]
    pub json: bool,
    /// Also draw `fig_chute_rheology` (PNG and SVG) into this folder.
    #[arg(long, value_name = "DIR")]
    pub figure: Option<PathBuf>,
    /// With --figure: hopper study folders whose fitted mu_s and a are drawn beside.
    #[arg(long, value_name = "DIR", num_args = 1.., requires = "figure")]
    pub runs: Vec<PathBuf>,
}

/// Runs `rheology`.
pub fn run(a: RheologyArgs) -> Result<()> {
    let table = ChuteRheologyTable {
        kinds: fit_chute_rheology(&a.chute)?,
    };
    if let Some(dir) = &a.figure {
        let study = if a.runs.is_empty() {
            None
        } else {
            Some(super::predict::load_study(&a.runs, false)?)
        };
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let fig = fig_chute_rheology(&table, study.as_ref());
        let (drawn, skipped) = draw_all(vec![fig], dir, &[Format::Png, Format::Svg])?;
        for f in drawn.iter().flat_map(|d| &d.files) {
            eprintln!("{}", f.display());
        }
        for s in skipped {
            eprintln!("{s}");
        }
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&table)?);
        return Ok(());
    }
    println!(
        "| mu_p | kn / (rho_p g d_p^2) | angles (deg) | points | I | mu_s | a | R^2 | phi0 | c | R^2 |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for k in &table.kinds {
        let angles: Vec<String> = k.runs.iter().map(|r| format!("{}", r.angle_deg)).collect();
        println!(
            "| {} | {:.4e} | {} | {} | {:.3}-{:.3} | {:.4} +- {:.4} | {:.3} +- {:.3} | {:.3} | {:.4} +- {:.4} | {:.3} +- {:.3} | {:.3} |",
            k.mu_p,
            k.stiffness,
            angles.join(", "),
            k.points,
            k.i_range[0],
            k.i_range[1],
            k.mu_s,
            k.mu_s_se,
            k.a,
            k.a_se,
            k.friction_r_squared,
            k.phi0,
            k.phi0_se,
            k.c,
            k.c_se,
            k.solid_fraction_r_squared
        );
    }
    Ok(())
}
