//! The numbers both engines lay a run out with, derived from a scene: the grains and their
//! contact law, the lattice of the fill, the box, and the protocol's phase lengths in steps.
//! The LAMMPS decks write them to `params.in` (`deck`), the native DEM builds its run from
//! them (`dem`), so both start from statistically the same bed.

use super::{ChuteScene, ContactParams, HopperScene, ParticleParams, SceneError, WallParams};

/// Solid fraction assumed for the settled bed when sizing the lattice fill: an upper estimate,
/// because a bed denser than assumed settles below the cut arc and the run cannot start,
/// while a surplus is only removed by the arc cut. Measured settled beds of frictional grains
/// (mu_p = 0.5): about 0.57 at full fill height (S2 with 0.55 here settled 2.4 d_p below its
/// target); a random close packing is about 0.64.
const PHI_SETTLED: f64 = 0.60;
/// The settled bed top must clear the cut arc r = r2' by this many d_p.
const FILL_MARGIN_DP: f64 = 2.0;
/// Lattice spacing in x and z relative to the largest diameter (room for the jitter).
const LATTICE_OVER_DMAX: f64 = 1.1;
/// Bottom of the box this many d_p below the orifice plane (below the deletion plane, which is
/// the orifice plane itself: a grain that reaches it is a lost atom, and the run stops with an
/// error).
const BOX_BELOW_EXIT_DP: f64 = 4.0;

/// The grains and their contact law as `params.in` gives them to a deck, in CGS.
#[derive(Debug, Clone, PartialEq)]
pub struct GrainParams {
    /// Random seed (diameters, initial positions and velocities, deletion order); at least 1,
    /// as LAMMPS requires.
    pub seed: u64,
    /// Mean diameter d_p (cm).
    pub d_p: f64,
    /// Smallest diameter d_p (1 - polydispersity) (cm).
    pub d_min: f64,
    /// Largest diameter d_p (1 + polydispersity) (cm).
    pub d_max: f64,
    /// Particle density rho_p (g/cm^3).
    pub rho_p: f64,
    /// Normal stiffness k_n (dyn/cm).
    pub kn: f64,
    /// Normal damping gamma_n (1/s), multiplied by m_eff = m_i m_j / (m_i + m_j).
    pub gamma_n: f64,
    /// Particle friction mu_p.
    pub mu_p: f64,
    /// Wall stiffness (dyn/cm).
    pub kn_wall: f64,
    /// Wall damping (1/s), multiplied by m_eff = m (infinitely heavy wall).
    pub gamma_n_wall: f64,
    /// Tangential stiffness of a frictional side wall (dyn/cm).
    pub kt_wall: f64,
    /// Friction of the side walls mu_w (0: smooth).
    pub mu_w: f64,
    /// Time step (s).
    pub dt: f64,
    /// Gravity magnitude g (cm/s^2).
    pub g: f64,
}

impl GrainParams {
    /// The grain parameters of a scene: its seed (raised to 1), grains, contact law, walls,
    /// time step `dt` (s) and gravity `g` (cm/s^2).
    pub fn new(
        seed: u64,
        particles: &ParticleParams,
        contact: &ContactParams,
        wall: &WallParams,
        dt: f64,
        g: f64,
    ) -> Self {
        let (d_min, d_max) = particles.diameter_range();
        Self {
            seed: seed.max(1),
            d_p: particles.d_p,
            d_min,
            d_max,
            rho_p: particles.rho_p,
            kn: contact.kn,
            gamma_n: contact.gamma_n,
            mu_p: contact.mu_p,
            kn_wall: wall.kn,
            gamma_n_wall: wall.gamma_n,
            kt_wall: wall.kt(),
            mu_w: wall.mu_w,
            dt,
            g,
        }
    }
}

/// Number of steps closest to `seconds / dt`, at least 1.
fn steps(seconds: f64, dt: f64) -> u64 {
    ((seconds / dt).round() as u64).max(1)
}

/// Every number `wedge.in` reads from `params.in`, in CGS (cm, g, s, dyn).
///
/// The first block is the scene itself (paper Table I and Sec. III); the rest is derived:
/// geometry of the wedge (r1 and the orifice plane z = r1 cos(theta_w/2)), the lattice of the
/// fill, the box, and the phase lengths of [`crate::scene::Protocol`] in steps.
#[derive(Debug, Clone, PartialEq)]
pub struct WedgeParams {
    /// Grains, contact law, walls (`scene.wall`), time step and gravity, radial toward the
    /// apex.
    pub grains: GrainParams,
    /// Orifice width d0 (cm).
    pub d0: f64,
    /// Full wedge angle theta_w (degrees).
    pub theta_w_deg: f64,
    /// cos(theta_w / 2).
    pub cos_a: f64,
    /// sin(theta_w / 2).
    pub sin_a: f64,
    /// Exit radius r1 = d0 / (2 sin(theta_w/2)) (cm).
    pub r1: f64,
    /// Orifice plane z = r1 cos(theta_w/2) (cm).
    pub z_exit: f64,
    /// Free-surface radius at the start of collection, r2 (cm).
    pub r2: f64,
    /// Cut radius r2' (cm), [`HopperScene::cut_radius`].
    pub r_cut: f64,
    /// Thickness L_y (cm), periodic.
    pub l_y: f64,
    /// Box, x from `x_lo` to `x_hi` (cm).
    pub x_lo: f64,
    /// Box upper x (cm).
    pub x_hi: f64,
    /// Box lower z (cm), below the deletion plane.
    pub z_lo: f64,
    /// Box upper z (cm).
    pub z_hi: f64,
    /// Lattice spacing in x (cm).
    pub a_x: f64,
    /// Lattice spacing in y (cm): L_y / n_y, so that it divides L_y.
    pub a_y: f64,
    /// Lattice spacing in z (cm).
    pub a_z: f64,
    /// Amplitude of the random lattice jitter in x and z (cm).
    pub jitter: f64,
    /// Amplitude of the random initial velocity components, sqrt(g d_p) (cm/s).
    pub v_fill: f64,
    /// x offset of the shrunk fill planes (cm): (d_max/2 + jitter) cos(theta_w/2).
    pub off_x: f64,
    /// z offset of the shrunk fill planes (cm): (d_max/2 + jitter) sin(theta_w/2).
    pub off_z: f64,
    /// Bottom of the lattice fill (cm).
    pub z_fill_lo: f64,
    /// Top of the lattice fill (cm).
    pub z_fill_hi: f64,
    /// Deletion plane (cm): the orifice plane. The paper's box ends at the orifice
    /// (L_x = 2 L_z tan(theta_w/2) + d0), so a grain is gone once its centre passes it; grains
    /// kept 2 d_p further, between the walls converging below the exit, held the flow back
    /// (S2-ci, one seed: mdot 25.96 g/s against 31.12 g/s deleting at the exit).
    pub z_delete: f64,
    /// Neighbour skin (cm).
    pub skin: f64,
    /// Grains that leave during the flow collection.
    pub n_exit: u64,
    /// Steps: settle the fill.
    pub n_settle_fill: u64,
    /// Steps: settle after the cut.
    pub n_settle_cut: u64,
    /// Steps: start-up after opening.
    pub n_startup: u64,
    /// Steps between dumps.
    pub n_sample: u64,
    /// Upper bound on the flow collection, in chunks of `n_sample` steps.
    pub n_collect_chunks: u64,
    /// Steps: settle after closing.
    pub n_settle_closed: u64,
    /// Steps: static collection.
    pub n_static: u64,
    /// Steps between N(t) records.
    pub n_count: u64,
    /// Steps between thermo lines.
    pub n_thermo: u64,
    /// Steps between deletions below the exit.
    pub n_delete: u64,
}

impl WedgeParams {
    /// Derives the layout; refuses a scene whose box would reach the apex or whose
    /// slab is thinner than one grain.
    pub fn from_scene(scene: &HopperScene) -> Result<Self, SceneError> {
        scene.validate()?;
        let g = &scene.geometry;
        let p = &scene.particles;
        let pr = &scene.protocol;
        let half = 0.5 * g.theta_w();
        let (sin_a, cos_a, tan_a) = (half.sin(), half.cos(), half.tan());
        let d_max = p.diameter_range().1;
        let d_p = p.d_p;
        let r1 = g.r1();
        let z_exit = g.exit_z();
        let r_cut = scene.cut_radius();

        let n_y = (g.l_y / (1.05 * d_max)).floor();
        if n_y < 1.0 {
            return Err(SceneError::Layout(format!(
                "L_y = {} cm is thinner than one largest grain (1.05 d_max = {} cm)",
                g.l_y,
                1.05 * d_max
            )));
        }
        let a_y = g.l_y / n_y;
        let a_x = LATTICE_OVER_DMAX * d_max;
        let a_z = a_x;
        let jitter = 0.4 * (a_x - d_max);
        let shrink = 0.5 * d_max + jitter + 0.05 * d_p;
        let (off_x, off_z) = (shrink * cos_a, shrink * sin_a);
        let z_fill_lo = z_exit + shrink;

        // Size the lattice so that, settled at PHI_SETTLED, the bed top clears the arc.
        let phi_lattice = p.mean_volume() / (a_x * a_y * a_z);
        let z_top = r_cut + FILL_MARGIN_DP * d_p;
        let bed_area = tan_a * (z_top * z_top - z_exit * z_exit);
        let b = 2.0 * shrink / cos_a;
        let c =
            tan_a * z_fill_lo * z_fill_lo - b * z_fill_lo + PHI_SETTLED / phi_lattice * bed_area;
        let z_fill_hi = (b + (b * b + 4.0 * tan_a * c).sqrt()) / (2.0 * tan_a);

        let z_hi = z_fill_hi + 2.0 * d_p;
        let x_hi = z_hi * tan_a + d_max;
        let z_delete = z_exit;
        let z_lo = z_exit - BOX_BELOW_EXIT_DP * d_p;
        if z_lo <= 0.0 {
            return Err(SceneError::Layout(format!(
                "the box bottom z = {z_lo} cm ({BOX_BELOW_EXIT_DP} d_p below the orifice) \
                 reaches the apex; the orifice plane z = {z_exit} cm is too close to it"
            )));
        }

        let dt = scene.dt;
        Ok(Self {
            grains: GrainParams::new(scene.seed, p, &scene.contact, &scene.wall, dt, scene.g),
            d0: g.d0,
            theta_w_deg: g.theta_w_deg,
            cos_a,
            sin_a,
            r1,
            z_exit,
            r2: g.r2,
            r_cut,
            l_y: g.l_y,
            x_lo: -x_hi,
            x_hi,
            z_lo,
            z_hi,
            a_x,
            a_y,
            a_z,
            jitter,
            v_fill: (scene.g * d_p).sqrt(),
            off_x,
            off_z,
            z_fill_lo,
            z_fill_hi,
            z_delete,
            skin: 0.2 * d_p,
            n_exit: pr.collect_exit_particles,
            n_settle_fill: steps(pr.settle_fill_s, dt),
            n_settle_cut: steps(pr.settle_cut_s, dt),
            n_startup: steps(pr.startup_s, dt),
            n_sample: steps(pr.sample_every_s, dt),
            n_collect_chunks: (pr.collect_max_s / pr.sample_every_s).ceil().max(1.0) as u64,
            n_settle_closed: steps(pr.settle_closed_s, dt),
            n_static: steps(pr.collect_static_s, dt),
            n_count: steps(pr.count_every_s, dt),
            n_thermo: steps(0.005, dt),
            n_delete: steps(1e-4, dt),
        })
    }

    /// Estimated number of grains in the bed after the arc cut: the wedge area between the
    /// orifice and the arc r = r2', times L_y, at the settled solid fraction.
    pub fn estimated_particles(&self, mean_volume: f64) -> u64 {
        let half = (self.sin_a).atan2(self.cos_a);
        // Sector of radius r2' minus the triangle below the orifice plane.
        let area = half * self.r_cut * self.r_cut - self.z_exit * self.z_exit * half.tan();
        (0.58 * area * self.l_y / mean_volume).round() as u64
    }

    /// Upper estimate of the steps of a run (the flow collection at its bound).
    pub fn estimated_steps(&self) -> u64 {
        self.n_settle_fill
            + self.n_settle_cut
            + self.n_startup
            + self.n_collect_chunks * self.n_sample
            + self.n_settle_closed
            + self.n_static
    }
}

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

impl ChuteParams {
    /// Derives the layout; refuses a box too small for one grain.
    pub fn from_scene(c: &ChuteScene) -> Result<Self, SceneError> {
        c.contact.validate()?;
        c.particles.validate()?;
        let d_max = c.particles.diameter_range().1;
        let d_p = c.particles.d_p;
        if c.l_x < 1.05 * d_max || c.l_y < 1.05 * d_max || c.n_particles == 0 {
            return Err(SceneError::Layout(format!(
                "chute box {} x {} cm with {} grains: need at least one grain of 1.05 d_max = {} cm",
                c.l_x,
                c.l_y,
                c.n_particles,
                1.05 * d_max
            )));
        }
        if !(c.dt > 0.0 && c.startup_s > 0.0 && c.collect_s > 0.0 && c.sample_every_s > 0.0) {
            return Err(SceneError::Layout(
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Scale, system};

    #[test]
    fn lattice_divides_ly_and_clears_the_largest_grain() {
        for scale in [Scale::Full, Scale::Ci, Scale::Tiny] {
            let s = system("S2").unwrap().at_scale(scale);
            let p = WedgeParams::from_scene(&s).unwrap();
            let n = s.geometry.l_y / p.a_y;
            assert!((n - n.round()).abs() < 1e-9, "{scale:?}: L_y / a_y = {n}");
            assert!(p.a_y >= p.grains.d_max && p.a_x - 2.0 * p.jitter >= p.grains.d_max);
        }
    }

    #[test]
    fn fill_reaches_above_the_cut_and_box_holds_it() {
        for name in ["S1", "S2", "S9", "S23", "S27", "S31"] {
            let s = system(name).unwrap();
            let p = WedgeParams::from_scene(&s).unwrap();
            assert!(
                p.z_fill_hi > p.r_cut + p.grains.d_p,
                "{name}: fill top {}",
                p.z_fill_hi
            );
            assert!(p.z_hi > p.z_fill_hi && p.x_hi > p.z_hi * p.sin_a / p.cos_a);
            assert!(p.z_lo > 0.0 && p.z_lo < p.z_delete && p.z_delete == p.z_exit);
        }
    }

    #[test]
    fn steps_follow_protocol_and_dt() {
        let s = system("S2").unwrap().at_scale(Scale::Ci);
        let p = WedgeParams::from_scene(&s).unwrap();
        assert_eq!(
            p.n_settle_cut,
            (s.protocol.settle_cut_s / s.dt).round() as u64
        );
        assert_eq!(p.n_sample * p.n_collect_chunks, 200_000);
    }

    #[test]
    fn refuses_a_slab_thinner_than_a_grain() {
        let mut s = system("S2").unwrap();
        s.geometry.l_y = 0.1;
        assert!(matches!(
            WedgeParams::from_scene(&s),
            Err(SceneError::Layout(_))
        ));
    }

    #[test]
    fn estimate_of_base_case_is_about_forty_thousand() {
        let s = system("S2").unwrap();
        let p = WedgeParams::from_scene(&s).unwrap();
        let n = p.estimated_particles(s.particles.mean_volume());
        assert!((30_000..50_000).contains(&n), "{n}");
    }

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
