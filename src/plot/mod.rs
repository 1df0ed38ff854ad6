//! The paper's figures, drawn with plotters from the project's own analysis results.
//!
//! Each figure function takes plain data (an [`Analysis`] and its scene, or several of them)
//! and returns a [`Figure`] description, or a [`Skipped`] naming the data it lacks; never a
//! blank image. [`render()`] draws a description to PNG and SVG in one house style
//! ([`style`]: embedded DejaVu Sans, Okabe-Ito palette, viridis maps). Figures of one system
//! are in [`flow`], [`maps`], [`profiles`] and [`rheology`]; figures across systems in
//! [`sweep`] and [`correlation`]; solver speed against error in [`work_precision`].

pub mod chute_rheology;
pub mod closure;
pub mod correlation;
pub mod files;
pub mod flow;
pub mod maps;
pub mod profiles;
pub mod render;
pub mod rheology;
pub mod spec;
pub mod style;
pub mod sweep;
pub mod wall_friction;
pub mod work_precision;

use std::path::PathBuf;

use thiserror::Error;

use crate::analysis::Analysis;
use crate::scene::HopperScene;
pub use files::{
    FigureSet, PerSystem, StudyFigureInputs, inclined_points, write_study_figures,
    write_system_figures,
};
pub use render::render;
pub use spec::{Axis, Figure, LegendAt, MapPanel, Mark, Panel, Series, Span, XyPanel};
pub use style::Format;

/// Errors of drawing.
#[derive(Debug, Error)]
pub enum PlotError {
    /// The embedded font did not parse (a build defect).
    #[error("the embedded font assets/fonts/DejaVuSans.ttf could not be registered")]
    Font,
    /// An unknown output format.
    #[error("unknown figure format `{0}` (expected png or svg)")]
    Format(String),
    /// plotters failed to draw or write.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// A figure or panel had nothing to draw.
    #[error("nothing to draw in {0}")]
    Empty(String),
    /// The output folder could not be created.
    #[error("{0}: {1}")]
    Io(PathBuf, std::io::Error),
}

/// A figure that was not made, and the data it needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Skipped {
    /// File stem of the figure.
    pub figure: String,
    /// What is missing, one line.
    pub missing: String,
}

impl std::fmt::Display for Skipped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} skipped: {}", self.figure, self.missing)
    }
}

/// A figure description, or why there is none.
pub type Made = Result<Figure, Skipped>;

/// Most system names a legend entry or title lists before it abbreviates (a longer list runs
/// out of the panel).
const LIST_NAMES: usize = 10;

/// Systems for a legend entry or a title: all of them, or the count with the first and last.
pub(crate) fn system_list<S: AsRef<str>>(names: &[S]) -> String {
    let all: Vec<&str> = names.iter().map(AsRef::as_ref).collect();
    match all.as_slice() {
        [first, .., last] if all.len() > LIST_NAMES => {
            format!("{} systems, {first} ... {last}", all.len())
        }
        _ => all.join(", "),
    }
}

pub(crate) fn skip(figure: &str, missing: impl Into<String>) -> Skipped {
    Skipped {
        figure: figure.to_string(),
        missing: missing.into(),
    }
}

/// One analysed system: what the figures across systems take.
#[derive(Debug, Clone, Copy)]
pub struct SystemData<'a> {
    /// Legend name (the system's name, e.g. `S2-ci`).
    pub label: &'a str,
    /// Its scene.
    pub scene: &'a HopperScene,
    /// Its analysis (averaged over seeds).
    pub analysis: &'a Analysis,
}

/// The figures of one analysed system (Figs. 3, 4, 5/6-style profiles, 7, 8, 9, 12, 13, 14,
/// and the flow across the wedge),
/// in order; the ones its data cannot support come back as [`Skipped`].
pub fn system_figures(analysis: &Analysis, scene: &HopperScene) -> Vec<Made> {
    let one = [SystemData {
        label: &scene.name,
        scene,
        analysis,
    }];
    // Without the contact stress the exit stress and mu(I), phi(I) would be the streaming
    // stress's, another flow's (the analysis leaves their fits out for the same reason).
    let contact_stress = analysis.summary.stress_source != crate::cg::StressSource::None;
    let with_contact_stress = |figure: &str, made: &dyn Fn() -> Made| {
        if contact_stress {
            made()
        } else {
            Err(skip(figure, "no contact stress in the inputs"))
        }
    };
    vec![
        flow::fig03_count(analysis),
        maps::fig04_maps(analysis, scene),
        profiles::profiles(&one),
        with_contact_stress("fig07_exit_stress", &|| {
            profiles::fig07_exit_stress(analysis, scene)
        }),
        profiles::fig08_static_bed(analysis, scene),
        with_contact_stress("fig09_mu_phi_of_i", &|| {
            rheology::fig09_rheology(&one, "fig09_mu_phi_of_i", &[])
        }),
        profiles::fig12_savage_mu_i(analysis, scene),
        rheology::fig13_mu_i_variants(analysis, scene),
        profiles::fig14_mu_i_vs_data(&one),
        wall_friction::fig_angular_profile(&one[0]),
    ]
}

/// The figures across systems (Figs. 3, 5-11, 14 from the sweeps among them; Figs. 15 and 16
/// with the paper's Table II beside them; Fig. 17 when they have two wall frictions; Fig. 9 (a, b) with the inclined-plane points of
/// `inclined`, one set per run, named), in order.
pub fn study_figures(
    systems: &[SystemData],
    inclined: &[(String, Vec<crate::fit::inclined_plane::RheologyPoint>)],
) -> Vec<Made> {
    const INCLINED: &str = "fig09_inclined_plane";
    let mut out = sweep::sweep_figures(systems);
    out.push(correlation::fig15_velocity_constant(systems));
    out.push(correlation::fig16_mass_flow_rate(systems));
    out.push(wall_friction::fig17_wall_friction(systems));
    // Beside the inclined plane, the hopper's base case(s) only (all of them when none is
    // the base case): a study's every system would bury the inclined-plane points.
    let scenes: Vec<&HopperScene> = systems.iter().map(|s| s.scene).collect();
    let base: Vec<SystemData> = systems
        .iter()
        .filter(|s| sweep::varied(s.scene, &scenes) == Some(None))
        .copied()
        .collect();
    let beside = if base.is_empty() { systems } else { &base };
    out.push(if inclined.is_empty() {
        Err(skip(
            INCLINED,
            "needs inclined-plane runs (--chute DIR: the scene.toml and profile.txt of \
             `hopper-fit simulate --chute` or of chute.in)",
        ))
    } else {
        rheology::fig09_rheology(beside, INCLINED, inclined)
    });
    out
}

/// One figure drawn by [`draw_all`]: its file stem, its title and the files written.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawn {
    /// File stem, e.g. `fig03_dndt`.
    pub name: String,
    /// Title printed above the panels.
    pub title: String,
    /// The files written, one per format, in the order of the formats asked for.
    pub files: Vec<PathBuf>,
}

/// Draws every figure that was made into `dir`; returns the figures drawn and the one-line
/// messages of the figures skipped (a figure that turns out to have nothing to draw is
/// skipped, not an error). A skipped figure's files from an earlier drawing into `dir` are
/// removed, so that the folder holds no figure of other results than the ones beside it.
pub fn draw_all(
    figures: Vec<Made>,
    dir: &std::path::Path,
    formats: &[Format],
) -> Result<(Vec<Drawn>, Vec<String>), PlotError> {
    let mut drawn = Vec::new();
    let mut skipped = Vec::new();
    for f in figures {
        let stale = match f {
            Ok(fig) => match render(&fig, dir, formats) {
                Ok(files) => {
                    drawn.push(Drawn {
                        name: fig.name,
                        title: fig.title,
                        files,
                    });
                    continue;
                }
                Err(PlotError::Empty(what)) => {
                    skipped.push(format!("{} skipped: nothing to draw in {what}", fig.name));
                    fig.name
                }
                Err(e) => return Err(e),
            },
            Err(s) => {
                skipped.push(s.to_string());
                s.figure
            }
        };
        for format in [Format::Png, Format::Svg] {
            let old = dir.join(format!("{stale}.{}", format.extension()));
            if old.is_file() {
                std::fs::remove_file(&old).map_err(|e| PlotError::Io(old.clone(), e))?;
            }
        }
    }
    Ok((drawn, skipped))
}

/// Draws every figure that was made into `dir`; returns the files written and the one-line
/// messages of the figures skipped ([`draw_all`] without the titles).
pub fn write_all(
    figures: Vec<Made>,
    dir: &std::path::Path,
    formats: &[Format],
) -> Result<(Vec<PathBuf>, Vec<String>), PlotError> {
    let (drawn, skipped) = draw_all(figures, dir, formats)?;
    Ok((drawn.into_iter().flat_map(|d| d.files).collect(), skipped))
}
