//! The command line. `hopper-fit --dumps run/*.dump` analyses runs; subcommands simulate,
//! evaluate the theory, build tables, figures and decks. Each subcommand lives in its own file
//! with its arguments and its `run` function.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod analyze;
mod bench;
mod bench_reader;
mod bench_theory;
mod inspect;
mod scene_args;
mod table2;
mod theory;

pub use scene_args::SceneArgs;

/// Geometry conventions, printed in `--help`.
const CONVENTIONS: &str = "\
Conventions: CGS units (cm, g, s, dyn/cm^2); compressive stress positive; apex of the wedge at \
the origin, axis along +z, periodic in y; theta_w is the full wedge angle; \
r1 = d0 / (2 sin(theta_w/2)). The Savage model's exit condition sigma_rr = 0 (Eq. 8) is applied \
at r1 + d_p/2, where the centres of the lowest grains sit.";

/// hopper-fit: theory, fitting and DEM for the smooth-walled, radial-gravity wedge hopper.
#[derive(Debug, Parser)]
#[command(name = "hopper-fit", version, about, after_help = CONVENTIONS)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Evaluate the Savage or the mu-I model for a scene.
    #[command(subcommand, after_help = CONVENTIONS)]
    Theory(theory::TheoryCommand),
    /// Analyse dumps of one system (one or many seeds): profiles, maps, A, k, mdot, mu(I).
    #[command(after_help = CONVENTIONS)]
    Analyze(analyze::AnalyzeArgs),
    /// Table II: A_savage recomputed from the geometry (--savage-only), or assembled from runs.
    #[command(after_help = CONVENTIONS)]
    Table2(table2::Table2Args),
    /// Summarise LAMMPS output files: kind, frames, first/last timestep, atoms, columns.
    Inspect(inspect::InspectArgs),
    /// Speed-against-error benchmarks.
    #[command(subcommand)]
    Bench(bench::BenchCommand),
}

/// Parses the command line, runs the command and maps errors to a message and exit code 1.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Theory(c) => theory::run(c),
        Command::Analyze(a) => analyze::run(a),
        Command::Table2(a) => table2::run(a),
        Command::Inspect(a) => inspect::run(a),
        Command::Bench(c) => bench::run(c),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
