//! `hopper-fit bench ...`: speed comparisons run side by side on this machine.

use anyhow::Result;
use clap::Subcommand;

use super::bench_dem;

/// Benchmarks.
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Native DEM against LAMMPS on the same reduced wedge (particle-steps per second).
    Dem(Box<bench_dem::BenchDemArgs>),
}

/// Runs a benchmark.
pub fn run(c: BenchCommand) -> Result<()> {
    match c {
        BenchCommand::Dem(a) => bench_dem::run(*a),
    }
}
