//! The inclined-plane runs (paper Sec. III, the Jop et al. mu(I) data): a run folder of
//! `lammps_inputs/chute.in` or of `hopper-fit simulate --chute` holds `scene.toml` (the
//! [`ChuteScene`]) and `profile.txt` (the `fix ave/chunk` depth profile); its last output
//! block gives the mu(I) and phi(I) points.

use std::path::Path;

use anyhow::{Context, Result, bail};

use crate::fit::inclined_plane::{RheologyPoint, depth_bins, rheology_points};
use crate::io::{AveFile, read_ave};
use crate::scene::ChuteScene;

/// Bins left out above the rough base (its first layers are ordered by it).
pub const SKIP_BASE_BINS: usize = 2;
/// Bins below this fraction of the profile's largest solid fraction (the dilute surface) are
/// left out.
pub const MIN_PHI_FRACTION: f64 = 0.5;

/// The mu(I) and phi(I) points of the chute run in `dir` and its scene.
pub fn chute_run_points(dir: &Path) -> Result<(ChuteScene, Vec<RheologyPoint>)> {
    let scene_path = dir.join("scene.toml");
    let text = std::fs::read_to_string(&scene_path)
        .with_context(|| format!("reading {}", scene_path.display()))?;
    let scene: ChuteScene = toml::from_str(&text).with_context(|| {
        format!(
            "{}: expected the scene of an inclined-plane run (`hopper-fit deck --chute` or `simulate --chute`)",
            scene_path.display()
        )
    })?;
    let points = chute_points(&scene, &dir.join("profile.txt"))?;
    Ok((scene, points))
}

/// The mu(I) and phi(I) points of `profile` (a chute run's `profile.txt`) for `scene`.
pub fn chute_points(scene: &ChuteScene, profile: &Path) -> Result<Vec<RheologyPoint>> {
    let AveFile::Blocks(blocks) = read_ave(profile)? else {
        bail!(
            "{}: expected a fix ave/chunk depth profile",
            profile.display()
        );
    };
    let bins = depth_bins(&blocks).with_context(|| profile.display().to_string())?;
    let area = scene.l_x * scene.l_y;
    rheology_points(
        &bins,
        area,
        scene.particles.d_p,
        scene.particles.rho_p,
        SKIP_BASE_BINS,
        MIN_PHI_FRACTION,
    )
    .with_context(|| profile.display().to_string())
}
