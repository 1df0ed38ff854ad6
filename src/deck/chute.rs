//! Parameters of `lammps_inputs/chute.in`, derived from a [`ChuteScene`].

use std::fmt::Write as _;

use super::DeckError;
use super::grains::{GrainNotes, GrainParams};
use crate::scene::{ChuteScene, WallParams};

/// Wording of the grain lines of the chute's `params.in`.
const NOTES: GrainNotes = GrainNotes {
    d_p: "mean diameter (cm)",
    kn: "normal stiffness (dyn/cm)",
    gamma_n: "normal damping (1/s)",
    mu_p: "particle friction",
    kn_wall: "wall stiffness (unused: no walls)",
    gamma_n_wall: "wall damping (unused: no walls)",
    g: "gravity (cm/s^2)",
};

/// Every number `chute.in` reads from `params.in`, in CGS.
///
/// The base is a square grid of spacing close to d_p that divides L_x and L_y; the flowing
/// grains start on a lattice (spacing above the largest diameter, dividing L_x and L_y) with
/// as many layers as `n_particles` needs, the surplus of the last layer deleted at random.
#[derive(Debug, Clone, PartialEq)]
pub struct ChuteParams {
    /// Grains, contact law, time step and gravity; `contact.in` reads the wall entries for its
    /// wall fix, which the chute (no walls) never uses.
    pub grains: GrainParams,
    /// Inclination nu (degrees).
    pub angle_deg: f64,
    /// sin(nu).
    pub sin_nu: f64,
    /// cos(nu).
    pub cos_nu: f64,
    /// Box length along the flow (cm).
    pub l_x: f64,
    /// Box width (cm).
    pub l_y: f64,
    /// Initial box top (cm); the top boundary then shrink-wraps.
    pub z_hi: f64,
    /// Base grid spacing in x (cm).
    pub a_bx: f64,
    /// Base grid spacing in y (cm).
    pub a_by: f64,
    /// Fill lattice spacing in x (cm).
    pub a_fx: f64,
    /// Fill lattice spacing in y (cm).
    pub a_fy: f64,
    /// Fill lattice spacing in z (cm).
    pub a_fz: f64,
    /// Fill region bottom (cm).
    pub z_flow_lo: f64,
    /// Fill region top (cm).
    pub z_flow_hi: f64,
    /// Lattice sites beyond `n_particles`, deleted at random.
    pub n_extra: u64,
    /// Neighbour skin (cm).
    pub skin: f64,
    /// Steps to reach steady flow.
    pub n_startup: u64,
    /// Steps of collection.
    pub n_collect: u64,
    /// Steps between dumps.
    pub n_sample: u64,
    /// Steps between profile samples.
    pub n_every: u64,
    /// Samples per profile output.
    pub n_repeat: u64,
    /// Steps between thermo lines.
    pub n_thermo: u64,
    base_sites: u64,
}

fn steps(seconds: f64, dt: f64) -> u64 {
    ((seconds / dt).round() as u64).max(1)
}

impl ChuteParams {
    /// Derives the deck parameters; refuses a box too small for one grain.
    pub fn from_scene(c: &ChuteScene) -> Result<Self, DeckError> {
        c.contact.validate()?;
        c.particles.validate()?;
        let d_max = c.particles.diameter_range().1;
        let d_p = c.particles.d_p;
        if c.l_x < 1.05 * d_max || c.l_y < 1.05 * d_max || c.n_particles == 0 {
            return Err(DeckError::Geometry(format!(
                "chute box {} x {} cm with {} grains: need at least one grain of 1.05 d_max = {} cm",
                c.l_x,
                c.l_y,
                c.n_particles,
                1.05 * d_max
            )));
        }
        if !(c.dt > 0.0 && c.startup_s > 0.0 && c.collect_s > 0.0 && c.sample_every_s > 0.0) {
            return Err(DeckError::Geometry(
                "chute dt, startup_s, collect_s and sample_every_s must be positive".into(),
            ));
        }
        let nb_x = (c.l_x / d_p).round().max(1.0);
        let nb_y = (c.l_y / d_p).round().max(1.0);
        let nf_x = (c.l_x / (1.05 * d_max)).floor();
        let nf_y = (c.l_y / (1.05 * d_max)).floor();
        let a_fz = 1.1 * d_max;
        let per_layer = (nf_x * nf_y) as u64;
        let layers = (c.n_particles as u64).div_ceil(per_layer);
        let k0 = ((1.5 * d_p + 0.6 * d_max) / a_fz).ceil();
        let z_flow_lo = k0 * a_fz;
        let z_flow_hi = (k0 + layers as f64) * a_fz;
        let dt = c.dt;
        let n_collect = steps(c.collect_s, dt);
        let n_every = steps(1e-4, dt).min(n_collect);
        let mass = c.particles.mean_diameter_mass();
        let wall = WallParams::for_restitution(c.contact.kn, mass, 0.88);
        let nu = c.angle_deg.to_radians();
        Ok(Self {
            grains: GrainParams::new(c.seed, &c.particles, &c.contact, &wall, dt, c.g),
            angle_deg: c.angle_deg,
            sin_nu: nu.sin(),
            cos_nu: nu.cos(),
            l_x: c.l_x,
            l_y: c.l_y,
            z_hi: (z_flow_hi + 2.0 * d_p).max(c.l_z),
            a_bx: c.l_x / nb_x,
            a_by: c.l_y / nb_y,
            a_fx: c.l_x / nf_x,
            a_fy: c.l_y / nf_y,
            a_fz,
            z_flow_lo,
            z_flow_hi,
            n_extra: layers * per_layer - c.n_particles as u64,
            skin: 0.2 * d_p,
            n_startup: steps(c.startup_s, dt),
            n_collect,
            n_sample: steps(c.sample_every_s, dt),
            n_every,
            n_repeat: (n_collect / n_every).max(1),
            n_thermo: steps(0.005, dt),
            base_sites: (nb_x * nb_y) as u64,
        })
    }

    /// Number of fixed base grains.
    pub fn n_base(&self) -> u64 {
        self.base_sites
    }

    /// Steps of the whole run.
    pub fn estimated_steps(&self) -> u64 {
        self.n_startup + self.n_collect
    }

    /// The text of `params.in` for `chute.in`.
    pub fn render(&self, scene_name: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# params.in for chute.in: scene {scene_name}, rendered by hopper-fit deck --chute.\n\
             # CGS units (cm, g, s, dyn). Regenerate rather than edit."
        );
        let mut var = |name: &str, value: String, what: &str| {
            let _ = writeln!(s, "variable        {name:<16} equal {value:<24} # {what}");
        };
        let f = |x: f64| format!("{x:.10e}");
        let i = |n: u64| n.to_string();
        self.grains.render_into(&NOTES, f, &mut var);
        var("angle", f(self.angle_deg), "inclination nu (degrees)");
        var("sin_nu", f(self.sin_nu), "sin(nu)");
        var("cos_nu", f(self.cos_nu), "cos(nu)");
        var("l_x", f(self.l_x), "box length, periodic (cm)");
        var("l_y", f(self.l_y), "box width, periodic (cm)");
        var("z_hi", f(self.z_hi), "initial box top (cm)");
        var("a_bx", f(self.a_bx), "base grid spacing x (cm)");
        var("a_by", f(self.a_by), "base grid spacing y (cm)");
        var("a_fx", f(self.a_fx), "fill lattice x (cm)");
        var("a_fy", f(self.a_fy), "fill lattice y (cm)");
        var("a_fz", f(self.a_fz), "fill lattice z (cm)");
        var("z_flow_lo", f(self.z_flow_lo), "fill bottom (cm)");
        var("z_flow_hi", f(self.z_flow_hi), "fill top (cm)");
        var("n_extra", i(self.n_extra), "surplus lattice sites deleted");
        var("skin", f(self.skin), "neighbour skin (cm)");
        var("n_startup", i(self.n_startup), "steps, phase 0");
        var("n_collect", i(self.n_collect), "steps, phase 1");
        var("n_sample", i(self.n_sample), "steps between dumps");
        var("n_every", i(self.n_every), "steps between profile samples");
        var("n_repeat", i(self.n_repeat), "profile samples per output");
        var("n_thermo", i(self.n_thermo), "steps between thermo lines");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_chute_has_its_grains_and_a_base_grid_of_d_p() {
        let c = ChuteScene::paper(22.0, 0.1);
        let p = ChuteParams::from_scene(&c).unwrap();
        let sites = ((p.l_x / p.a_fx).round() * (p.l_y / p.a_fy).round()) as u64
            * ((p.z_flow_hi - p.z_flow_lo) / p.a_fz).round() as u64;
        assert_eq!(sites - p.n_extra, 6000);
        assert_eq!(p.n_base(), 200);
        assert!((p.a_bx - 0.1).abs() < 1e-12 && p.a_fx >= 1.05 * p.grains.d_max);
        assert!(p.z_flow_lo > 1.5 * p.grains.d_p && p.z_hi >= 6.0);
        assert!((p.sin_nu - 22f64.to_radians().sin()).abs() < 1e-15);
    }

    #[test]
    fn refuses_a_box_narrower_than_a_grain() {
        let mut c = ChuteScene::paper(22.0, 0.1);
        c.l_y = 0.05;
        assert!(ChuteParams::from_scene(&c).is_err());
    }
}
