use serde::{Deserialize, Serialize};

use super::contact::{ContactParams, WallParams};
use super::error::{SceneError, check_open};
use super::geometry::WedgeGeometry;
use super::particles::ParticleParams;
use super::protocol::{Protocol, Scale};
use crate::theory::correlation::VelocityCorrelation;
use crate::theory::{MuILaw, MuIModel, SavageModel, SolidFraction, TheoryError};

/// A complete wedge-hopper run: geometry, grains, contacts, walls, time step and protocol.
/// This is the file `hopper-fit deck` writes next to a deck and the native DEM reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HopperScene {
    /// Name, e.g. `S2` or `S2-ci`.
    pub name: String,
    /// Scale the scene was built at (informational; the numbers below are what counts).
    #[serde(default)]
    pub scale: Scale,
    /// Random seed for the diameters and the initial lattice jitter.
    #[serde(default)]
    pub seed: u64,
    /// Wedge geometry.
    pub geometry: WedgeGeometry,
    /// Grains.
    pub particles: ParticleParams,
    /// Particle-particle contacts.
    pub contact: ContactParams,
    /// Walls and orifice plate.
    pub wall: WallParams,
    /// Time step in s (paper: t_col / 50).
    pub dt: f64,
    /// Gravitational acceleration in cm/s^2, directed radially toward the apex.
    pub g: f64,
    /// Phase lengths.
    pub protocol: Protocol,
}

/// Command-line style overrides of a catalogued scene (CGS; angle in degrees).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SceneOverrides {
    /// Orifice width d0 (cm).
    pub d0: Option<f64>,
    /// Full wedge angle (degrees).
    pub theta_w_deg: Option<f64>,
    /// Free-surface radius r2 (cm).
    pub r2: Option<f64>,
    /// Thickness L_y (cm).
    pub l_y: Option<f64>,
    /// Mean diameter d_p (cm). Re-derives the L3 contact (kn, gamma_n), dt = t_col/50 and
    /// L_y = 10 d_p, as Table I does for S28-S31, unless those are overridden too.
    pub d_p: Option<f64>,
    /// Particle friction mu_p.
    pub mu_p: Option<f64>,
    /// Friction mu_w of the side walls (0: the paper's smooth walls).
    pub mu_w: Option<f64>,
    /// Time step (s).
    pub dt: Option<f64>,
    /// Multiple of the normal stiffness kn (particles and walls; kt = 2/7 kn follows). The
    /// dampings scale with its square root, so the restitution stays the same, and dt keeps
    /// its fraction of the new t_col (t_col scales as 1/sqrt(factor)) unless `dt` is given.
    pub kn_factor: Option<f64>,
    /// Fill height r2 - r1 (cm): sets r2 from the exit radius; not together with `r2`.
    pub fill_height: Option<f64>,
}

impl HopperScene {
    /// Exit radius used in the Savage model's boundary condition sigma_rr(r1) = 0 (Eq. 8):
    /// r1 + d_p / 2. The centres of the lowest grains sit half a diameter above the orifice;
    /// with this convention Eq. 8 reproduces Table II's A_savage column to 0.5 % for most
    /// systems, with the geometric r1 it is 2-12 % low (`tests/table2_savage.rs`).
    pub fn savage_exit_radius(&self) -> f64 {
        self.geometry.r1() + 0.5 * self.particles.d_p
    }

    /// The Savage model (Eqs. 2-11) of this hopper for a stress ratio `k` and bulk density
    /// `rho` (g/cm^3), its exit at [`HopperScene::savage_exit_radius`].
    pub fn savage_model(&self, k: f64, rho: f64) -> Result<SavageModel, TheoryError> {
        SavageModel::new(k, self.savage_exit_radius(), self.geometry.r2, rho, self.g)
    }

    /// The mu-I model (Eq. 18) of this hopper for a rheology (`law`, Eq. 26 or 28;
    /// `solid_fraction`, Eq. 27), velocity constant `a` (cm^2/s) and free-surface radius `r2`
    /// (cm; measured in a run, else the scene's), its exit at the orifice radius r1.
    pub fn mu_i_model(
        &self,
        law: MuILaw,
        solid_fraction: SolidFraction,
        a: f64,
        r2: f64,
    ) -> Result<MuIModel, TheoryError> {
        MuIModel::new(
            law,
            solid_fraction,
            self.particles.rho_p,
            self.particles.d_p,
            self.g,
            a,
            self.geometry.r1(),
            r2,
        )
    }

    /// Mean particle mass (g).
    pub fn mean_mass(&self) -> f64 {
        self.particles.mean_diameter_mass()
    }

    /// Head-on collision time of two mean particles (s).
    pub fn collision_time(&self) -> f64 {
        self.contact.collision_time(0.5 * self.mean_mass())
    }

    /// Restitution of two mean particles.
    pub fn restitution(&self) -> f64 {
        self.contact.restitution(0.5 * self.mean_mass())
    }

    /// A (cm^2/s) of the paper's correlation (Eq. 29, its own constants) for this hopper.
    pub fn correlation_velocity_constant(&self) -> f64 {
        VelocityCorrelation::paper().predict_a(
            self.g,
            self.geometry.r1(),
            self.particles.d_p,
            self.geometry.r2,
            self.contact.mu_p,
        )
    }

    /// Radius r2' (cm) to which the settled bed is cut before the orifice opens, so that the
    /// free surface is near r2 when collection starts: the bulk volume drained during the
    /// start-up, A theta_w L_y t, is added back, r2'^2 = r2^2 + 2 A t, with A from the paper's
    /// correlation (Eq. 29).
    pub fn cut_radius(&self) -> f64 {
        let a = self.correlation_velocity_constant();
        (self.geometry.r2.powi(2) + 2.0 * a.max(0.0) * self.protocol.startup_s).sqrt()
    }

    /// The same system at another scale: fill height, thickness and protocol replaced, the
    /// physics (grains, contacts, walls, dt) kept.
    pub fn at_scale(&self, scale: Scale) -> Self {
        let mut s = self.clone();
        s.geometry.r2 = s.geometry.r1() + scale.fill_fraction() * self.geometry.fill_height();
        if let Some(n) = scale.ly_over_dp() {
            s.geometry.l_y = n * s.particles.d_p;
        }
        s.protocol = scale.protocol();
        s.scale = scale;
        let base = self
            .name
            .split('-')
            .next()
            .unwrap_or(&self.name)
            .to_string();
        s.name = match scale {
            Scale::Full => base,
            _ => format!("{base}-{}", scale.name()),
        };
        s
    }

    /// Applies overrides; see [`SceneOverrides`] for what `d_p` carries with it.
    pub fn with_overrides(&self, o: &SceneOverrides) -> Result<Self, SceneError> {
        let mut s = self.clone();
        if let Some(d_p) = o.d_p {
            check_open("d_p", d_p, 0.0, f64::INFINITY, "a positive diameter in cm")?;
            let ratio = d_p / s.particles.d_p;
            s.particles.d_p = d_p;
            let l3 = ContactParams::silbert_l3(s.mean_mass(), d_p, s.g, s.contact.mu_p);
            // Keep a non-default stiffness multiple (S18/S19) while rescaling with d_p.
            let kn_factor = s.contact.kn
                / ContactParams::silbert_l3(
                    self.mean_mass(),
                    self.particles.d_p,
                    self.g,
                    self.contact.mu_p,
                )
                .kn;
            s.contact.kn = l3.kn * kn_factor;
            s.contact.kt = 2.0 / 7.0 * s.contact.kn;
            s.contact.gamma_n = l3.gamma_n * kn_factor.sqrt();
            s.wall = WallParams {
                mu_w: self.wall.mu_w,
                ..WallParams::for_restitution(s.contact.kn, s.mean_mass(), self.wall_restitution())
            };
            s.dt = s.collision_time() / 50.0;
            s.geometry.l_y *= ratio;
        }
        if let Some(v) = o.d0 {
            s.geometry.d0 = v;
        }
        if let Some(v) = o.theta_w_deg {
            s.geometry.theta_w_deg = v;
        }
        if let Some(f) = o.kn_factor {
            check_open(
                "kn_factor",
                f,
                0.0,
                f64::INFINITY,
                "a positive multiple of the stiffness",
            )?;
            let t_col = s.collision_time();
            s.contact.kn *= f;
            s.contact.kt *= f;
            s.contact.gamma_n *= f.sqrt();
            s.contact.gamma_t *= f.sqrt();
            s.wall.kn *= f;
            s.wall.kt = s.wall.kt.map(|kt| kt * f);
            s.wall.gamma_n *= f.sqrt();
            s.dt *= s.collision_time() / t_col;
        }
        if o.r2.is_some() && o.fill_height.is_some() {
            return Err(SceneError::Conflict(
                "r2 and fill_height set the same radius: give one",
            ));
        }
        if let Some(h) = o.fill_height {
            check_open(
                "fill_height",
                h,
                0.0,
                f64::INFINITY,
                "a positive fill height in cm",
            )?;
            s.geometry.r2 = s.geometry.r1() + h;
        } else if let Some(v) = o.r2 {
            s.geometry.r2 = v;
        } else if o.d0.is_some() || o.theta_w_deg.is_some() {
            // Keep the fill height when the exit moves, as Table I does.
            s.geometry.r2 = s.geometry.r1() + self.geometry.fill_height();
        }
        if let Some(v) = o.l_y {
            s.geometry.l_y = v;
        }
        if let Some(v) = o.mu_p {
            s.contact.mu_p = v;
        }
        if let Some(v) = o.mu_w {
            s.wall.mu_w = v;
        }
        if let Some(v) = o.dt {
            s.dt = v;
        }
        s.validate()?;
        Ok(s)
    }

    /// Restitution of a mean particle against the walls.
    pub fn wall_restitution(&self) -> f64 {
        self.wall.restitution(self.mean_mass())
    }

    /// Refuses a scene that cannot be run: any part invalid, or a time step above t_col / 10.
    pub fn validate(&self) -> Result<(), SceneError> {
        self.geometry.validate()?;
        self.particles.validate()?;
        self.contact.validate()?;
        self.wall.validate()?;
        check_open(
            "g",
            self.g,
            0.0,
            f64::INFINITY,
            "a positive gravity in cm/s^2",
        )?;
        let t_col = self.collision_time();
        check_open(
            "dt",
            self.dt,
            0.0,
            t_col / 10.0,
            "a positive time step below t_col / 10 (the paper uses t_col / 50)",
        )
        .map_err(Into::into)
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::system;

    use super::*;

    #[test]
    fn overriding_d0_keeps_fill_height() {
        let s2 = system("S2").unwrap();
        let s = s2
            .with_overrides(&SceneOverrides {
                d0: Some(1.2),
                ..Default::default()
            })
            .unwrap();
        assert!((s.geometry.fill_height() - 10.0).abs() < 1e-12);
    }

    #[test]
    fn overriding_dp_reproduces_table_one_s31() {
        let s2 = system("S2").unwrap();
        let s31 = system("S31").unwrap();
        let s = s2
            .with_overrides(&SceneOverrides {
                d_p: Some(0.3),
                ..Default::default()
            })
            .unwrap();
        assert!((s.contact.kn / s31.contact.kn - 1.0).abs() < 2e-3);
        assert!((s.contact.gamma_n / s31.contact.gamma_n - 1.0).abs() < 2e-3);
        assert!(
            (s.dt / s31.dt - 1.0).abs() < 0.02,
            "dt {} vs {}",
            s.dt,
            s31.dt
        );
        assert!((s.geometry.l_y - 3.0).abs() < 1e-12);
    }

    #[test]
    fn too_large_dt_is_refused() {
        let s2 = system("S2").unwrap();
        let err = s2
            .with_overrides(&SceneOverrides {
                dt: Some(1e-5),
                ..Default::default()
            })
            .unwrap_err();
        assert!(err.to_string().contains("dt"), "{err}");
    }

    #[test]
    fn kn_factor_keeps_restitution_and_the_dt_fraction_of_t_col() {
        let s2 = system("S2").unwrap().at_scale(Scale::Ci);
        let soft = s2
            .with_overrides(&SceneOverrides {
                kn_factor: Some(0.1),
                ..Default::default()
            })
            .unwrap();
        assert!((soft.contact.kn / s2.contact.kn - 0.1).abs() < 1e-12);
        assert!((soft.contact.kt / soft.contact.kn - 2.0 / 7.0).abs() < 1e-12);
        assert!((soft.wall.kn / s2.wall.kn - 0.1).abs() < 1e-12);
        assert!((soft.restitution() - s2.restitution()).abs() < 1e-12);
        assert!((soft.wall_restitution() - s2.wall_restitution()).abs() < 1e-12);
        let frac = |s: &HopperScene| s.dt / s.collision_time();
        assert!((frac(&soft) / frac(&s2) - 1.0).abs() < 1e-12);
        assert!((soft.collision_time() / s2.collision_time() - 10f64.sqrt()).abs() < 1e-9);
        assert!(
            s2.with_overrides(&SceneOverrides {
                kn_factor: Some(0.0),
                ..Default::default()
            })
            .is_err()
        );
    }

    #[test]
    fn fill_height_sets_r2_and_conflicts_with_r2() {
        let s2 = system("S2").unwrap();
        let o = SceneOverrides {
            fill_height: Some(6.0),
            ..Default::default()
        };
        let s = s2.with_overrides(&o).unwrap();
        assert!((s.geometry.fill_height() - 6.0).abs() < 1e-12);
        let both = SceneOverrides { r2: Some(9.0), ..o };
        assert!(matches!(
            s2.with_overrides(&both),
            Err(SceneError::Conflict(_))
        ));
    }

    #[test]
    fn ci_scale_is_thinner_and_shorter() {
        let s = system("S2").unwrap().at_scale(Scale::Ci);
        assert_eq!(s.name, "S2-ci");
        assert!((s.geometry.fill_height() - 4.0).abs() < 1e-12);
        assert!((s.geometry.l_y - 0.5).abs() < 1e-12);
        assert!(s.cut_radius() > s.geometry.r2);
    }

    #[test]
    fn reduced_scales_keep_the_r2_sweep_apart() {
        // S24-S27 differ only in r2; a fixed reduced fill height made them one system.
        let heights: Vec<f64> = ["S24", "S2", "S25", "S27"]
            .iter()
            .map(|n| {
                system(n)
                    .unwrap()
                    .at_scale(Scale::Ci)
                    .geometry
                    .fill_height()
            })
            .collect();
        assert!(heights.windows(2).all(|w| w[1] > w[0] + 0.5), "{heights:?}");
        let s27 = system("S27").unwrap();
        let full = s27.geometry.fill_height();
        let tiny = s27.at_scale(Scale::Tiny).geometry.fill_height();
        assert!((tiny / full - 0.25).abs() < 1e-12);
    }

    #[test]
    fn scene_round_trips_through_toml() {
        let s = system("S7").unwrap().at_scale(Scale::Ci);
        let text = toml::to_string(&s).unwrap();
        let back: HopperScene = toml::from_str(&text).unwrap();
        assert_eq!(s, back);
    }
}
