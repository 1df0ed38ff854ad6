//! `hopper-fit bench ...`: the flags of the benchmarks of [`crate::bench`], with the scene
//! flags of every command where a benchmark takes a scene.

use anyhow::Result;
use clap::{Args, Subcommand};

use super::SceneArgs;
use crate::bench::{analysis, dem, reader, settings, theory};

/// `bench dem` with its scene.
#[derive(Debug, Args)]
pub struct BenchDem {
    /// The scene (default: S2 at scale ci).
    #[command(flatten)]
    pub scene: SceneArgs,
    /// The benchmark's own flags.
    #[command(flatten)]
    pub bench: dem::BenchDemArgs,
}

/// `bench settings` with its base scene.
#[derive(Debug, Args)]
pub struct BenchSettings {
    /// The base scene (default: S2 at scale ci).
    #[command(flatten)]
    pub scene: SceneArgs,
    /// The benchmark's own flags.
    #[command(flatten)]
    pub bench: settings::BenchSettingsArgs,
}

/// Benchmark subcommands.
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// The `dump custom` reader: MB/s and frames/s on one thread and on all, on a generated
    /// wedge-like dump; with --against-python, OVITO and MDAnalysis on the same file.
    Reader(reader::BenchReaderArgs),
    /// The main job (`hopper-fit --dumps`) against its own reader on one generated full-scale
    /// discharge, in the same run: MB/s of each and their ratio, on one thread and on all.
    Analysis(analysis::BenchAnalysisArgs),
    /// The theory solvers: Eq. 18 (Dopri5, Dop853) and Eq. 19 per tolerance, error against a
    /// tight reference, work and time per solve; time per Savage profile point.
    Theory(theory::BenchTheoryArgs),
    /// Native DEM against LAMMPS on the same reduced wedge (particle-steps per second).
    Dem(Box<BenchDem>),
    /// Native DEM model settings (dt t_col/50, /25, /15; 1x and 0.1x kn; L_y 10 and 5 d_p):
    /// mdot, A, k with standard errors and wall time per setting, differences from the base
    /// and the cheapest settings inside the statistical error.
    Settings(Box<BenchSettings>),
}

/// Runs a benchmark.
pub fn run(c: BenchCommand) -> Result<()> {
    match c {
        BenchCommand::Reader(a) => reader::run(a),
        BenchCommand::Analysis(a) => analysis::run(a),
        BenchCommand::Theory(a) => theory::run(a),
        BenchCommand::Dem(a) => {
            let BenchDem { scene, mut bench } = *a;
            bench.scene = scene.selection();
            dem::run(bench)
        }
        BenchCommand::Settings(a) => {
            let BenchSettings { scene, mut bench } = *a;
            bench.scene = scene.selection();
            settings::run(bench)
        }
    }
}
