//! `hopper-fit bench ...`: speed-against-error benchmarks. Each variant lives in its own file.

use anyhow::Result;
use clap::Subcommand;

use super::bench_reader;
use super::bench_theory;

/// Benchmark subcommands.
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// The `dump custom` reader: MB/s and frames/s on one thread and on all, on a generated
    /// wedge-like dump; with --against-python, OVITO and MDAnalysis on the same file.
    Reader(bench_reader::BenchReaderArgs),
    /// The theory solvers: Eq. 18 (Dopri5, Dop853) and Eq. 19 per tolerance, error against a
    /// tight reference, work and time per solve; time per Savage profile point.
    Theory(bench_theory::BenchTheoryArgs),
}

/// Runs a benchmark.
pub fn run(c: BenchCommand) -> Result<()> {
    match c {
        BenchCommand::Reader(a) => bench_reader::run(a),
        BenchCommand::Theory(a) => bench_theory::run(a),
    }
}
