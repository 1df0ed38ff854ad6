//! `hopper-fit bench ...`: speed-against-error benchmarks. Each variant lives in its own file.

use anyhow::Result;
use clap::Subcommand;

use super::bench_theory;
use super::{bench_dem, bench_reader, bench_settings};

/// Benchmark subcommands.
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// The `dump custom` reader: MB/s and frames/s on one thread and on all, on a generated
    /// wedge-like dump; with --against-python, OVITO and MDAnalysis on the same file.
    Reader(bench_reader::BenchReaderArgs),
    /// The theory solvers: Eq. 18 (Dopri5, Dop853) and Eq. 19 per tolerance, error against a
    /// tight reference, work and time per solve; time per Savage profile point.
    Theory(bench_theory::BenchTheoryArgs),
    /// Native DEM against LAMMPS on the same reduced wedge (particle-steps per second).
    Dem(Box<bench_dem::BenchDemArgs>),
    /// Native DEM model settings (dt t_col/50, /25, /15; 1x and 0.1x kn; L_y 10 and 5 d_p):
    /// mdot, A, k with standard errors and wall time per setting, differences from the base
    /// and the cheapest settings inside the statistical error.
    Settings(Box<bench_settings::BenchSettingsArgs>),
}

/// Runs a benchmark.
pub fn run(c: BenchCommand) -> Result<()> {
    match c {
        BenchCommand::Reader(a) => bench_reader::run(a),
        BenchCommand::Theory(a) => bench_theory::run(a),
        BenchCommand::Dem(a) => bench_dem::run(*a),
        BenchCommand::Settings(a) => bench_settings::run(*a),
    }
}
