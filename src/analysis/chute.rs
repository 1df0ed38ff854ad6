//! The inclined-plane runs (paper Sec. III, the Jop et al. mu(I) data): a run folder of
//! `lammps_inputs/chute.in` or of `hopper-fit simulate --chute` holds `scene.toml` (the
//! [`ChuteScene`]) and `profile.txt` (the `fix ave/chunk` depth profile); its last output
//! block gives the mu(I) and phi(I) points.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use serde::{Deserialize, Serialize};

use crate::fit::inclined_plane::{RheologyPoint, depth_bins, rheology_points};
use crate::fit::{I_MIN, fit_linear_friction, fit_solid_fraction};
use crate::io::{AveFile, read_ave};
use crate::scene::{ChuteScene, HopperScene};
use crate::theory::rheology::{LinearFriction, PHI_MIN_DEFAULT, SolidFraction};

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

/// The grains' dimensionless normal stiffness kn / (rho_p g d_p^2): the same for the Table I
/// systems whose kn follows d_p^2 (S28-S31 as the base case), larger for S18 and S19.
pub fn dimensionless_stiffness(kn: f64, rho_p: f64, g: f64, d_p: f64) -> f64 {
    kn / (rho_p * g * d_p * d_p)
}

/// The bulk of a chute run's points (depth order): the middle half, without the quarter
/// next to the rough base and the quarter next to the free surface. Near the surface the
/// pressure falls to zero, so I rises while mu stays at the bulk's value (the local
/// rheology does not hold there), and next to the base the layering of the base orders the
/// grains; both would flatten the fitted mu(I).
pub fn bulk_points(points: &[RheologyPoint]) -> &[RheologyPoint] {
    let quarter = points.len() / 4;
    &points[quarter..points.len() - quarter]
}

/// Stiffnesses closer than this (as |ln| of their ratio) are the same kind of grain: Table I
/// rounds kn (S31's is 1.0001 times the base case's scaled by d_p^2).
pub const SAME_STIFFNESS: f64 = 0.01;

/// Whether two dimensionless stiffnesses are those of one kind of grain ([`SAME_STIFFNESS`]).
pub fn same_stiffness(a: f64, b: f64) -> bool {
    (a / b).ln().abs() <= SAME_STIFFNESS
}

/// Eqs. 26-27 fitted to the inclined-plane runs of one kind of grain at several angles (the
/// paper's Fig. 9 dashed lines, here with the linear laws the mu-I model uses): every run's
/// [`bulk_points`] with I > [`I_MIN`], pooled. A run below the angle where the layer flows
/// has I below the cut-off and adds nothing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChuteRheology {
    /// Particle friction coefficient mu_p.
    pub mu_p: f64,
    /// kn / (rho_p g d_p^2) ([`dimensionless_stiffness`]).
    pub stiffness: f64,
    /// Mean diameter d_p of the runs (cm).
    pub d_p: f64,
    /// Time step of the runs (s).
    pub dt: f64,
    /// The runs, in increasing angle.
    pub runs: Vec<ChuteRunBulk>,
    /// Points in the fits.
    pub points: usize,
    /// Smallest and largest I among them.
    pub i_range: [f64; 2],
    /// mu_s of Eq. 26 and its standard error.
    pub mu_s: f64,
    /// Standard error of mu_s.
    pub mu_s_se: f64,
    /// a of Eq. 26.
    pub a: f64,
    /// Standard error of a.
    pub a_se: f64,
    /// R^2 of Eq. 26.
    pub friction_r_squared: f64,
    /// phi0 of Eq. 27.
    pub phi0: f64,
    /// Standard error of phi0.
    pub phi0_se: f64,
    /// c of Eq. 27.
    pub c: f64,
    /// Standard error of c.
    pub c_se: f64,
    /// R^2 of Eq. 27.
    pub solid_fraction_r_squared: f64,
}

/// One chute run's bulk ([`bulk_points`]): its means, the run's point in the mu(I) plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChuteRunBulk {
    /// The run's folder, as given.
    pub run: String,
    /// Inclination (degrees).
    pub angle_deg: f64,
    /// Bulk depth bins.
    pub bins: usize,
    /// Their mean I.
    pub mean_i: f64,
    /// Their mean mu (below tan(angle) while the layer still accelerates).
    pub mean_mu: f64,
    /// Their mean solid fraction.
    pub mean_phi: f64,
}

impl ChuteRunBulk {
    fn new(run: &str, scene: &ChuteScene, points: &[RheologyPoint]) -> Self {
        let bulk = bulk_points(points);
        let mean = |f: fn(&RheologyPoint) -> f64| {
            bulk.iter().map(f).sum::<f64>() / bulk.len().max(1) as f64
        };
        Self {
            run: run.to_string(),
            angle_deg: scene.angle_deg,
            bins: bulk.len(),
            mean_i: mean(|p| p.i),
            mean_mu: mean(|p| p.mu),
            mean_phi: mean(|p| p.phi),
        }
    }
}

/// Fits [`ChuteRheology`] to chute run folders, one fit per kind of grain (mu_p and
/// stiffness; the runs of one kind must share d_p and dt), in increasing mu_p. A kind needs
/// runs at two angles at least, since the points of one run cluster around one I.
pub fn fit_chute_rheology(dirs: &[PathBuf]) -> Result<Vec<ChuteRheology>> {
    let mut runs: Vec<(ChuteScene, Vec<RheologyPoint>, String)> = Vec::new();
    for d in dirs {
        let (scene, points) = chute_run_points(d)?;
        runs.push((scene, points, d.display().to_string()));
    }
    let kind = |s: &ChuteScene| {
        let p = &s.particles;
        (
            s.contact.mu_p,
            dimensionless_stiffness(s.contact.kn, p.rho_p, s.g, p.d_p),
        )
    };
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-12);
    let mut kinds: Vec<(f64, f64)> = Vec::new();
    for (scene, _, _) in &runs {
        let k = kind(scene);
        if !kinds
            .iter()
            .any(|q| same(q.0, k.0) && same_stiffness(q.1, k.1))
        {
            kinds.push(k);
        }
    }
    kinds.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    kinds
        .into_iter()
        .map(|(mu_p, stiffness)| {
            let mut group: Vec<_> = runs
                .iter()
                .filter(|(s, _, _)| {
                    let k = kind(s);
                    same(k.0, mu_p) && same_stiffness(k.1, stiffness)
                })
                .collect();
            // Angle order, so that the table does not depend on the order the folders came in.
            group.sort_by(|a, b| a.0.angle_deg.total_cmp(&b.0.angle_deg).then(a.2.cmp(&b.2)));
            let first = &group[0].0;
            for (s, _, name) in &group {
                if !same(s.particles.d_p, first.particles.d_p) || !same(s.dt, first.dt) {
                    bail!(
                        "{name}: d_p {} cm, dt {} s, but {} of the same grains (mu_p {mu_p}) has d_p {} cm, dt {} s",
                        s.particles.d_p,
                        s.dt,
                        group[0].2,
                        first.particles.d_p,
                        first.dt
                    );
                }
            }
            let mut angles: Vec<f64> = group.iter().map(|g| g.0.angle_deg).collect();
            angles.sort_by(f64::total_cmp);
            angles.dedup_by(|x, y| same(*x, *y));
            if angles.len() < 2 {
                bail!(
                    "the chute runs of mu_p {mu_p} ({}) are all at {} deg: the rheology needs two angles or more",
                    group.iter().map(|g| g.2.as_str()).collect::<Vec<_>>().join(", "),
                    first.angle_deg
                );
            }
            let pts: Vec<&RheologyPoint> =
                group.iter().flat_map(|g| bulk_points(&g.1).iter()).collect();
            let i: Vec<f64> = pts.iter().map(|p| p.i).collect();
            let mu: Vec<f64> = pts.iter().map(|p| p.mu).collect();
            let phi: Vec<f64> = pts.iter().map(|p| p.phi).collect();
            let context = || format!("chute runs of mu_p {mu_p}");
            let f = fit_linear_friction(&i, &mu, I_MIN).with_context(context)?;
            let sf = fit_solid_fraction(&i, &phi, I_MIN).with_context(context)?;
            let used = i.iter().copied().filter(|x| *x > I_MIN);
            let i_range = used.fold([f64::INFINITY, f64::NEG_INFINITY], |r, x| {
                [r[0].min(x), r[1].max(x)]
            });
            Ok(ChuteRheology {
                mu_p,
                stiffness,
                d_p: first.particles.d_p,
                dt: first.dt,
                runs: group
                    .iter()
                    .map(|g| ChuteRunBulk::new(&g.2, &g.0, &g.1))
                    .collect(),
                points: f.n,
                i_range,
                mu_s: f.mu_s,
                mu_s_se: f.mu_s_se,
                a: f.a,
                a_se: f.a_se,
                friction_r_squared: f.r_squared,
                phi0: sf.phi0,
                phi0_se: sf.phi0_se,
                c: sf.c,
                c_se: sf.c_se,
                solid_fraction_r_squared: sf.r_squared,
            })
        })
        .collect()
}

/// The inclined-plane rheology every prediction uses unless given another: `hopper-fit
/// rheology --chute reference_data/native/chute-ci/*/* --json` of the committed runs.
pub const DEFAULT_CHUTE_RHEOLOGY: &str =
    include_str!("../../reference_data/native/chute-ci/rheology.json");

/// Chute rheologies of several kinds of grain, and the one a hopper scene's grains get.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChuteRheologyTable {
    /// One entry per kind of grain, in increasing mu_p.
    pub kinds: Vec<ChuteRheology>,
}

/// The rheology a scene's grains get from a [`ChuteRheologyTable`], and how it was found.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneRheology {
    /// Eq. 26.
    pub friction: LinearFriction,
    /// Eq. 27.
    pub solid_fraction: SolidFraction,
    /// `measured` (a kind with the scene's mu_p and stiffness), `interpolated in mu_p`, and
    /// whether the stiffness differs from the scene's.
    pub note: String,
}

impl ChuteRheologyTable {
    /// The committed table ([`DEFAULT_CHUTE_RHEOLOGY`]).
    pub fn default_table() -> Result<Self> {
        serde_json::from_str(DEFAULT_CHUTE_RHEOLOGY).context("the built-in chute rheology")
    }

    /// A table written by `hopper-fit rheology --chute ... --json`.
    pub fn load(path: &Path) -> Result<Self> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        serde_json::from_str(&text).with_context(|| {
            format!(
                "{}: expected the JSON of `hopper-fit rheology --chute DIR... --json`",
                path.display()
            )
        })
    }

    /// The rheology of `scene`'s grains: among the kinds of the stiffness nearest the
    /// scene's (in log), the one with its mu_p, or a linear interpolation in mu_p between
    /// the two around it; a mu_p outside the measured range is an error.
    pub fn for_scene(&self, scene: &HopperScene) -> Result<SceneRheology> {
        let p = &scene.particles;
        let mu_p = scene.contact.mu_p;
        let stiffness = dimensionless_stiffness(scene.contact.kn, p.rho_p, scene.g, p.d_p);
        let log_gap = |k: &ChuteRheology| (k.stiffness / stiffness).ln().abs();
        let nearest = self.kinds.iter().map(log_gap).fold(f64::INFINITY, f64::min);
        let mut kinds: Vec<&ChuteRheology> = self
            .kinds
            .iter()
            .filter(|k| log_gap(k) <= nearest + SAME_STIFFNESS)
            .collect();
        kinds.sort_by(|a, b| a.mu_p.total_cmp(&b.mu_p));
        let (Some(lo), Some(hi)) = (kinds.first(), kinds.last()) else {
            return Err(anyhow!("the chute rheology table is empty"));
        };
        let tol = 1e-9;
        let (params, how) = if let Some(k) = kinds.iter().find(|k| (k.mu_p - mu_p).abs() <= tol) {
            ([k.mu_s, k.a, k.phi0, k.c], "measured".to_string())
        } else if mu_p < lo.mu_p || mu_p > hi.mu_p {
            bail!(
                "{}: mu_p = {mu_p} is outside the chute rheology's range {} to {}: run the chute \
                 with these grains (`hopper-fit simulate --chute --mu-p {mu_p} --angle ...`)",
                scene.name,
                lo.mu_p,
                hi.mu_p
            );
        } else {
            let upper = kinds
                .iter()
                .position(|k| k.mu_p > mu_p)
                .unwrap_or(kinds.len() - 1);
            let (a, b) = (kinds[upper - 1], kinds[upper]);
            let w = (mu_p - a.mu_p) / (b.mu_p - a.mu_p);
            let mix = |x: f64, y: f64| x + w * (y - x);
            (
                [
                    mix(a.mu_s, b.mu_s),
                    mix(a.a, b.a),
                    mix(a.phi0, b.phi0),
                    mix(a.c, b.c),
                ],
                format!("interpolated in mu_p between {} and {}", a.mu_p, b.mu_p),
            )
        };
        let stiff_note = if nearest > SAME_STIFFNESS {
            format!(
                ", at stiffness {:.3e} instead of the scene's {stiffness:.3e}",
                lo.stiffness
            )
        } else {
            String::new()
        };
        let [mu_s, a, phi0, c] = params;
        Ok(SceneRheology {
            friction: LinearFriction::new(mu_s, a)?,
            solid_fraction: SolidFraction::new(phi0, c.max(0.0), PHI_MIN_DEFAULT.min(phi0))?,
            note: format!("{how}{stiff_note}"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::system;

    fn kind(mu_p: f64, stiffness: f64, mu_s: f64, a: f64) -> ChuteRheology {
        ChuteRheology {
            mu_p,
            stiffness,
            d_p: 0.1,
            dt: 1e-6,
            runs: vec![],
            points: 10,
            i_range: [0.02, 0.06],
            mu_s,
            mu_s_se: 0.0,
            a,
            a_se: 0.0,
            friction_r_squared: 1.0,
            phi0: 0.6,
            phi0_se: 0.0,
            c: 0.2,
            c_se: 0.0,
            solid_fraction_r_squared: 1.0,
        }
    }

    fn base_stiffness() -> f64 {
        let s = system("S2").unwrap();
        dimensionless_stiffness(s.contact.kn, s.particles.rho_p, s.g, s.particles.d_p)
    }

    #[test]
    fn a_measured_kind_is_taken_as_it_is_and_others_are_interpolated_in_mu_p() {
        let k = base_stiffness();
        let table = ChuteRheologyTable {
            kinds: vec![
                kind(1.0, k, 0.40, 0.5),
                kind(0.0, k, 0.16, 0.9),
                kind(0.5, k, 0.36, 0.6),
            ],
        };
        let s2 = table.for_scene(&system("S2").unwrap()).unwrap();
        assert_eq!((s2.friction.mu_s, s2.friction.a), (0.36, 0.6));
        assert_eq!(s2.note, "measured");
        // S13: mu_p = 0.3, between 0 and 0.5.
        let s13 = table.for_scene(&system("S13").unwrap()).unwrap();
        assert!((s13.friction.mu_s - (0.16 + 0.6 * 0.20)).abs() < 1e-12);
        assert!((s13.friction.a - (0.9 - 0.6 * 0.3)).abs() < 1e-12);
        assert_eq!(s13.note, "interpolated in mu_p between 0 and 0.5");
        // S31's grains are S2's, scaled (kn follows d_p^2): the same kind.
        assert_eq!(
            table.for_scene(&system("S31").unwrap()).unwrap().note,
            "measured"
        );
        // S19's are 100 times stiffer: the nearest stiffness, said so.
        let s19 = table.for_scene(&system("S19").unwrap()).unwrap();
        assert!(
            s19.note.starts_with("measured, at stiffness"),
            "{}",
            s19.note
        );
    }

    #[test]
    fn a_mu_p_outside_the_measured_range_is_refused() {
        let k = base_stiffness();
        let table = ChuteRheologyTable {
            kinds: vec![kind(0.5, k, 0.36, 0.6), kind(1.0, k, 0.40, 0.5)],
        };
        let err = table.for_scene(&system("S10").unwrap()).unwrap_err();
        let msg = format!("{err:#}");
        assert!(
            msg.contains("mu_p = 0 is outside") && msg.contains("0.5 to 1"),
            "{msg}"
        );
        let empty = ChuteRheologyTable { kinds: vec![] };
        assert!(empty.for_scene(&system("S2").unwrap()).is_err());
    }

    #[test]
    fn the_bulk_leaves_out_a_quarter_at_each_end() {
        let p = |z: f64| RheologyPoint {
            z,
            i: 0.05,
            mu: 0.4,
            phi: 0.6,
        };
        let pts: Vec<RheologyPoint> = (0..10).map(|k| p(k as f64)).collect();
        let bulk = bulk_points(&pts);
        assert_eq!(bulk.len(), 6);
        assert_eq!((bulk[0].z, bulk[5].z), (2.0, 7.0));
        assert!(bulk_points(&[]).is_empty());
    }
}
