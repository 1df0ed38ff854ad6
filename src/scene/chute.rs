use serde::{Deserialize, Serialize};

use super::contact::ContactParams;
use super::particles::ParticleParams;
use super::{G_CGS, Scale, catalogue::system};

/// Flow down a rough inclined plane (paper Sec. III, used for the Jop et al. mu(I) fit):
/// a periodic box in x and y over a base of fixed grains on a square grid, each raised by a
/// random height in (0, d_p); gravity g (sin nu, 0, -cos nu).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChuteScene {
    /// Name, e.g. `chute-22.0`.
    pub name: String,
    /// Random seed (diameters, base roughness).
    pub seed: u64,
    /// Inclination nu in degrees (paper: 19.5 to 24 in steps of 0.5).
    pub angle_deg: f64,
    /// Box length along the flow, L_x (cm; paper 2 for d_p = 1 mm).
    pub l_x: f64,
    /// Box width, L_y (cm; paper 1).
    pub l_y: f64,
    /// Box height, L_z (cm; paper 6).
    pub l_z: f64,
    /// Number of flowing grains (paper 6000).
    pub n_particles: usize,
    /// Grains (the base grains have the mean diameter).
    pub particles: ParticleParams,
    /// Contacts.
    pub contact: ContactParams,
    /// Time step (s).
    pub dt: f64,
    /// Gravity magnitude (cm/s^2).
    pub g: f64,
    /// Time to reach steady flow before sampling (s).
    pub startup_s: f64,
    /// Sampling time (s).
    pub collect_s: f64,
    /// Interval between dumps (s).
    pub sample_every_s: f64,
}

impl ChuteScene {
    /// The paper's base-case chute at inclination `angle_deg`, for grains of diameter `d_p`
    /// (0.1 or 0.2 cm in the paper; the box scales with d_p).
    pub fn paper(angle_deg: f64, d_p: f64) -> Self {
        let base = system("S2").expect("S2 is in the catalogue");
        let scale = d_p / base.particles.d_p;
        let particles = ParticleParams {
            d_p,
            ..base.particles
        };
        let contact = ContactParams::silbert_l3(
            particles.mean_diameter_mass(),
            d_p,
            G_CGS,
            base.contact.mu_p,
        );
        let dt = contact.collision_time(0.5 * particles.mean_diameter_mass()) / 50.0;
        Self {
            name: format!("chute-{angle_deg:.1}"),
            seed: 1,
            angle_deg,
            l_x: 2.0 * scale,
            l_y: 1.0 * scale,
            l_z: 6.0 * scale,
            n_particles: 6000,
            particles,
            contact,
            dt,
            g: G_CGS,
            startup_s: 1.0,
            collect_s: 0.5,
            sample_every_s: 0.01,
        }
    }

    /// The chute at a reduced scale, keeping the depth of the layer (about 26 d_p) and the
    /// contact law: `Ci` a box of 10 x 5 d_p with 1500 grains, 0.5 s start-up and 0.25 s
    /// collection; `Tiny` 6 x 5 d_p with 900 grains, 0.2 s and 0.05 s (tests, not physics).
    pub fn at_scale(&self, scale: Scale) -> Self {
        let d = self.particles.d_p;
        let (l_x, l_y, n, startup, collect) = match scale {
            Scale::Full => return self.clone(),
            Scale::Ci => (10.0 * d, 5.0 * d, 1500, 0.5, 0.25),
            Scale::Tiny => (6.0 * d, 5.0 * d, 900, 0.2, 0.05),
        };
        Self {
            l_x,
            l_y,
            n_particles: n,
            startup_s: startup,
            collect_s: collect,
            ..self.clone()
        }
    }
}
