//! # hopper-fit
//!
//! Theory, fitting and DEM for granular flow in a wedge-shaped hopper with smooth walls and
//! radial gravity (Savage 1965; the mu-I rheology), validated against LAMMPS.
//!
//! The data path runs one way (docs/design.md), and a module imports only the stages before
//! it (`tests/dependency_direction.rs` holds this):
//! [`scene`] and [`frame`] -> [`io`] (LAMMPS files and tables) -> LAMMPS decks ([`deck`]) or
//! the native DEM ([`dem`]) -> coarse-graining ([`cg`]) -> fits ([`fit`]) -> the main job
//! ([`analysis`]) -> figures ([`plot`]) -> Table II and the report ([`report`]) -> a study's
//! jobs on this machine ([`runner`]) -> the benchmarks ([`bench`](mod@bench)) -> the command line
//! ([`cli`]). The models ([`theory`]: Savage, mu-I, Eq. 29) take numbers, not data, and sit
//! below them all.
//!
//! Every pipeline is a library call; the command line only parses its flags into them:
//!
//! ```no_run
//! use std::path::Path;
//! use std::sync::atomic::AtomicBool;
//!
//! use hopper_fit::analysis::{self, MainJobOptions, StudyOptions, analyse_studies};
//! use hopper_fit::plot::{Format, PerSystem, StudyFigureInputs, write_system_figures};
//! use hopper_fit::report::write_report;
//! use hopper_fit::scene::{Scale, SceneSelection};
//!
//! # fn main() -> anyhow::Result<()> {
//! // A Table I system at a scale, simulated by the native DEM into a run folder.
//! let mut choice = SceneSelection::system("S2");
//! choice.scale = Some(Scale::Tiny);
//! let scene = choice.resolve(None)?;
//! std::fs::create_dir_all("run/S2/1")?;
//! let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build()?;
//! hopper_fit::dem::simulate(&scene, Path::new("run/S2/1"), &pool, &AtomicBool::new(false), &mut |_| {})?;
//!
//! // The main job on its dumps (or on LAMMPS's), its tables and fits.json, then its figures.
//! let options = MainJobOptions { out: Some("out/S2".into()), ..Default::default() };
//! let job = analysis::run(&["run/S2/1/dumps".to_string()], None, &options)?;
//! println!("A = {:?} cm^2/s", job.analysis.summary.a_fitted.map(|a| a.value));
//! write_system_figures(&job.analysis, &job.scene, Path::new("out/S2/figures"), &[Format::Png])?;
//!
//! // A study of many systems, its Table II and figures as one report folder.
//! let study = analyse_studies(&["study".into()], &StudyOptions::default())?;
//! write_report(&study, Path::new("report"), &PerSystem::All, &StudyFigureInputs::default())?;
//! # Ok(())
//! # }
//! ```
//!
//! Units are CGS throughout (cm, g, s, dyn, dyn/cm^2); compressive stress is positive.

pub mod analysis;
pub mod bench;
pub mod cg;
pub mod cli;
pub mod deck;
pub mod dem;
pub mod fit;
pub mod frame;
pub mod io;
pub mod plot;
pub mod report;
pub mod runner;
pub mod scene;
pub mod theory;
mod validate;
