//! The command line. `hopper-fit --dumps run/*.dump` analyses runs; subcommands simulate,
//! evaluate the theory, build tables, figures and decks. Each subcommand lives in its own file
//! with its arguments and its `run` function.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod analyze;
mod bench;
mod deck;
mod inspect;
mod plot;
mod predict;
mod report;
mod rheology;
mod scene_args;
mod simulate;
mod study;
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
#[command(
    name = "hopper-fit",
    version,
    about,
    after_help = CONVENTIONS,
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
pub struct Cli {
    /// The subcommand; without one, `hopper-fit --dumps ...` analyses runs.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// The main command: `hopper-fit --dumps run/*.dump ...` (same as `hopper-fit analyze`).
    #[command(flatten)]
    pub analyze: analyze::AnalyzeArgs,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Analyse runs: profiles, maps, fits of A, k and the mu-I rheology, theory against data.
    #[command(after_help = CONVENTIONS)]
    Analyze(Box<analyze::AnalyzeArgs>),
    /// Evaluate the Savage or the mu-I model for a scene.
    #[command(subcommand, after_help = CONVENTIONS)]
    Theory(theory::TheoryCommand),
    /// Table II: A_savage recomputed from the geometry (--savage-only), or assembled from runs.
    #[command(after_help = CONVENTIONS)]
    Table2(table2::Table2Args),
    /// Eqs. 26-27 fitted to inclined-plane runs (`simulate --chute`), one fit per kind of grain.
    Rheology(rheology::RheologyArgs),
    /// Run a wedge scene on the native DEM (paper Sec. III protocol).
    #[command(after_help = CONVENTIONS)]
    Simulate(Box<simulate::SimulateArgs>),
    /// Summarise LAMMPS output files: kind, frames, first/last timestep, atoms, columns.
    Inspect(inspect::InspectArgs),
    /// A system's discharge with no simulation: A from Eq. 29, mdot, and mu-I profiles.
    #[command(after_help = CONVENTIONS)]
    Predict(Box<predict::PredictArgs>),
    /// Speed-against-error benchmarks.
    #[command(subcommand)]
    Bench(bench::BenchCommand),
    /// The paper's figures from a folder of runs (PNG and SVG).
    Plot(plot::PlotArgs),
    /// One report page (report.md and report.html) from a folder of runs: Table II beside
    /// the paper's, the fitted rheology, every figure, the speed-against-error tables.
    Report(report::ReportArgs),
    /// Render runnable LAMMPS deck folders: one scene, the whole study (--all), or the chute.
    #[command(after_help = CONVENTIONS)]
    Deck(Box<deck::DeckArgs>),
    /// Run a study folder of `deck --all` here, N jobs at a time on the native engine or the
    /// local LAMMPS, each run analysed into its folder; resumable.
    Study(study::StudyArgs),
}

/// Parses the command line, runs the command and maps errors to a message and exit code 1.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => analyze::run(cli.analyze),
        Some(Command::Analyze(a)) => analyze::run(*a),
        Some(Command::Theory(c)) => theory::run(c),
        Some(Command::Table2(a)) => table2::run(a),
        Some(Command::Inspect(a)) => inspect::run(a),
        Some(Command::Bench(c)) => bench::run(c),
        Some(Command::Predict(a)) => predict::run(*a),
        Some(Command::Deck(a)) => deck::run(*a),
        Some(Command::Simulate(a)) => simulate::run(*a),
        Some(Command::Plot(a)) => plot::run(a),
        Some(Command::Report(a)) => report::run(a),
        Some(Command::Study(a)) => study::run(a),
        Some(Command::Rheology(a)) => rheology::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
