//! LAMMPS input decks for the scenes (paper Sec. III): `lammps_inputs/wedge.in` and
//! `lammps_inputs/chute.in` are fixed texts driven by a `params.in` header that this module
//! renders from the layout of a [`HopperScene`] or a [`ChuteScene`]
//! ([`crate::scene::WedgeParams`], [`crate::scene::ChuteParams`]). A rendered deck folder holds the deck,
//! `contact.in`, `params.in` and the scene file (`scene.toml`), and runs unchanged with
//! `lmp -in wedge.in` or `mpirun -np N lmp -in wedge.in`.

mod chute;
mod grains;
mod study;
mod wedge;

use std::fs;
use std::path::{Path, PathBuf};

use thiserror::Error;

pub use grains::GrainNotes;
pub use study::{StudyJob, write_study};

use crate::scene::{ChuteParams, ChuteScene, HopperScene, SceneError, WedgeParams};

/// The wedge deck (`lammps_inputs/wedge.in`), embedded so that the binary renders it anywhere.
pub const WEDGE_IN: &str = include_str!("../../lammps_inputs/wedge.in");
/// The inclined-plane deck (`lammps_inputs/chute.in`).
pub const CHUTE_IN: &str = include_str!("../../lammps_inputs/chute.in");
/// Contact physics shared by both decks and the checks (`lammps_inputs/contact.in`).
pub const CONTACT_IN: &str = include_str!("../../lammps_inputs/contact.in");
/// Walls, orifice plate, radial gravity and integrator of the wedge, shared by `wedge.in`
/// and the LAMMPS-vs-native checks (`lammps_inputs/wedge_physics.in`).
pub const WEDGE_PHYSICS_IN: &str = include_str!("../../lammps_inputs/wedge_physics.in");

/// A deck that cannot be rendered or written.
#[derive(Debug, Error)]
pub enum DeckError {
    /// The scene is invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The output folder exists and is not empty.
    #[error("{0} exists and is not empty (pass --force to overwrite)")]
    NotEmpty(PathBuf),
    /// A file could not be written.
    #[error("writing {path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The scene could not be serialised.
    #[error("serialising the scene: {0}")]
    Serialise(#[from] toml::ser::Error),
    /// A request the deck writer cannot honour (an unknown system).
    #[error("{0}")]
    Invalid(String),
}

/// Creates `dir` (and parents); refuses an existing non-empty folder unless `force`.
pub fn prepare_dir(dir: &Path, force: bool) -> Result<(), DeckError> {
    let io = |source| DeckError::Io {
        path: dir.to_path_buf(),
        source,
    };
    if dir.exists() {
        let mut entries = fs::read_dir(dir).map_err(io)?;
        if entries.next().is_some() && !force {
            return Err(DeckError::NotEmpty(dir.to_path_buf()));
        }
    }
    fs::create_dir_all(dir).map_err(io)
}

fn write(dir: &Path, name: &str, text: &str) -> Result<(), DeckError> {
    let path = dir.join(name);
    fs::write(&path, text).map_err(|source| DeckError::Io { path, source })
}

/// Writes a runnable wedge deck folder for `scene`: `wedge.in`, `contact.in`,
/// `wedge_physics.in`, `params.in` and `scene.toml`. Returns the derived parameters.
pub fn write_wedge_deck(
    scene: &HopperScene,
    dir: &Path,
    force: bool,
) -> Result<WedgeParams, DeckError> {
    let params = WedgeParams::from_scene(scene)?;
    prepare_dir(dir, force)?;
    write(dir, "wedge.in", WEDGE_IN)?;
    write(dir, "contact.in", CONTACT_IN)?;
    write(dir, "wedge_physics.in", WEDGE_PHYSICS_IN)?;
    write(dir, "params.in", &params.render(&scene.name))?;
    write(dir, "scene.toml", &toml::to_string(scene)?)?;
    Ok(params)
}

/// Writes a runnable inclined-plane deck folder: `chute.in`, `contact.in`, `params.in` and
/// `scene.toml` (the serde [`ChuteScene`]).
pub fn write_chute_deck(
    scene: &ChuteScene,
    dir: &Path,
    force: bool,
) -> Result<ChuteParams, DeckError> {
    let params = ChuteParams::from_scene(scene)?;
    prepare_dir(dir, force)?;
    write(dir, "chute.in", CHUTE_IN)?;
    write(dir, "contact.in", CONTACT_IN)?;
    write(dir, "params.in", &params.render(&scene.name))?;
    write(dir, "scene.toml", &toml::to_string(scene)?)?;
    Ok(params)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Scale, system};

    #[test]
    fn refuses_to_overwrite_unless_forced() {
        let dir = tempfile::tempdir().unwrap();
        let s = system("S7").unwrap().at_scale(Scale::Ci);
        write_wedge_deck(&s, dir.path(), false).unwrap();
        let err = write_wedge_deck(&s, dir.path(), false).unwrap_err();
        assert!(matches!(err, DeckError::NotEmpty(_)), "{err}");
        write_wedge_deck(&s, dir.path(), true).unwrap();
        let back: HopperScene =
            toml::from_str(&fs::read_to_string(dir.path().join("scene.toml")).unwrap()).unwrap();
        assert_eq!(back, s);
    }

    /// Regression: the chute's params.in wrote the side-wall model, text, as an equal-style
    /// variable, which LAMMPS refuses ("Invalid thermo keyword 'hooke'").
    #[test]
    fn text_variables_are_string_style_in_both_decks() {
        let [wedge, chute] = rendered_params();
        for params in [wedge, chute] {
            for line in params.lines().filter(|l| l.contains('"')) {
                assert_eq!(line.split_whitespace().nth(2), Some("string"), "{line}");
            }
            assert!(params.contains("variable        wall_side_model  string \"hooke "));
        }
    }

    /// params.in of S2's tiny wedge and of the paper's chute at 22 deg.
    fn rendered_params() -> [String; 2] {
        let s = system("S2").unwrap().at_scale(Scale::Tiny);
        let c = ChuteScene::paper(22.0, 0.1);
        [
            WedgeParams::from_scene(&s).unwrap().render(&s.name),
            ChuteParams::from_scene(&c).unwrap().render(&c.name),
        ]
    }

    #[test]
    fn every_variable_the_decks_use_is_rendered() {
        let [wedge, chute] = rendered_params();
        for (params, deck) in [(wedge, WEDGE_IN), (chute, CHUTE_IN)] {
            let files = [params.as_str(), deck, CONTACT_IN, WEDGE_PHYSICS_IN];
            let defined: Vec<&str> = files
                .iter()
                .flat_map(|f| f.lines())
                .filter(|l| l.trim_start().starts_with("variable"))
                .filter_map(|l| l.split_whitespace().nth(1))
                .collect();
            let shared = if deck == WEDGE_IN {
                vec![deck, CONTACT_IN, WEDGE_PHYSICS_IN]
            } else {
                vec![deck, CONTACT_IN]
            };
            for file in shared {
                for name in used_variables(file) {
                    assert!(
                        defined.contains(&name.as_str()),
                        "a deck uses ${{{name}}} but nothing defines it"
                    );
                }
            }
        }
    }

    /// Names used as `${name}` and as `v_name` inside immediate `$(...)` expressions.
    fn used_variables(deck: &str) -> Vec<String> {
        let mut out = Vec::new();
        let mut rest = deck;
        while let Some(i) = rest.find("${") {
            let tail = &rest[i + 2..];
            let j = tail.find('}').expect("closed ${");
            out.push(tail[..j].to_string());
            rest = &tail[j..];
        }
        let mut rest = deck;
        while let Some(i) = rest.find("$(") {
            let tail = &rest[i + 2..];
            let j = tail.find(')').expect("closed $(");
            let expr = &tail[..j];
            for (k, _) in expr.match_indices("v_") {
                let before = expr[..k].chars().last();
                if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                    continue;
                }
                let name: String = expr[k + 2..]
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                out.push(name);
            }
            rest = &tail[j..];
        }
        out
    }
}
