//! Parameters of `lammps_inputs/wedge.in`, derived from a [`HopperScene`].

use std::fmt::Write as _;

use super::DeckError;
use super::grains::{GrainNotes, GrainParams};
use crate::scene::HopperScene;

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

/// Wording of the grain lines of the wedge's `params.in`.
const NOTES: GrainNotes = GrainNotes {
    d_p: "mean diameter d_p (cm)",
    kn: "normal stiffness k_n (dyn/cm)",
    gamma_n: "normal damping gamma_n (1/s), times m_eff",
    mu_p: "particle friction mu_p",
    kn_wall: "wall stiffness (dyn/cm)",
    gamma_n_wall: "wall damping (1/s), times m (e = 0.88)",
    g: "radial gravity (cm/s^2)",
};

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

/// Number of steps closest to `seconds / dt`, at least 1.
fn steps(seconds: f64, dt: f64) -> u64 {
    ((seconds / dt).round() as u64).max(1)
}

impl WedgeParams {
    /// Derives the deck parameters; refuses a scene whose box would reach the apex or whose
    /// slab is thinner than one grain.
    pub fn from_scene(scene: &HopperScene) -> Result<Self, DeckError> {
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
            return Err(DeckError::Geometry(format!(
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
            return Err(DeckError::Geometry(format!(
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

    /// The text of `params.in`: one `variable NAME equal VALUE` line per parameter, with
    /// its unit, and a header naming the scene.
    pub fn render(&self, scene_name: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# params.in for wedge.in: scene {scene_name}, rendered by hopper-fit deck from scene.toml.\n\
             # CGS units (cm, g, s, dyn). Regenerate rather than edit."
        );
        // String variables: `${name}` is then the exact text, where an equal-style variable
        // would go through LAMMPS's formula parser, which is off by a few ulp.
        let mut var = |name: &str, value: String, what: &str| {
            let _ = writeln!(s, "variable        {name:<16} string {value:<24} # {what}");
        };
        // 17 significant digits: the deck gets the scene's numbers exactly, so that both
        // engines run the same contact law (tests/consistency_forces.rs).
        let f = |x: f64| format!("{x:.16e}");
        let i = |n: u64| n.to_string();
        self.grains.render_into(&NOTES, f, &mut var);
        var("d0", f(self.d0), "orifice width d0 (cm)");
        var("theta_w", f(self.theta_w_deg), "full wedge angle (degrees)");
        var("cos_a", f(self.cos_a), "cos(theta_w/2)");
        var("sin_a", f(self.sin_a), "sin(theta_w/2)");
        var(
            "r1",
            f(self.r1),
            "exit radius r1 = d0/(2 sin(theta_w/2)) (cm)",
        );
        var(
            "z_exit",
            f(self.z_exit),
            "orifice plane z = r1 cos(theta_w/2) (cm)",
        );
        var(
            "r2",
            f(self.r2),
            "free-surface radius at collection start (cm)",
        );
        var("r_cut", f(self.r_cut), "arc cut radius r2' (cm)");
        var("l_y", f(self.l_y), "periodic thickness L_y (cm)");
        var("x_lo", f(self.x_lo), "box (cm)");
        var("x_hi", f(self.x_hi), "box (cm)");
        var("z_lo", f(self.z_lo), "box (cm), below the deletion plane");
        var("z_hi", f(self.z_hi), "box (cm)");
        var("a_x", f(self.a_x), "fill lattice spacing x (cm)");
        var(
            "a_y",
            f(self.a_y),
            "fill lattice spacing y (cm), divides L_y",
        );
        var("a_z", f(self.a_z), "fill lattice spacing z (cm)");
        var(
            "jitter",
            f(self.jitter),
            "lattice jitter amplitude x, z (cm)",
        );
        var(
            "v_fill",
            f(self.v_fill),
            "random initial velocity amplitude (cm/s)",
        );
        var(
            "off_x",
            f(self.off_x),
            "fill planes shrunk from the walls, x (cm)",
        );
        var(
            "off_z",
            f(self.off_z),
            "fill planes shrunk from the walls, z (cm)",
        );
        var(
            "z_fill_lo",
            f(self.z_fill_lo),
            "bottom of the lattice fill (cm)",
        );
        var(
            "z_fill_hi",
            f(self.z_fill_hi),
            "top of the lattice fill (cm)",
        );
        var(
            "z_delete",
            f(self.z_delete),
            "grains below are deleted (cm): the orifice plane",
        );
        var("skin", f(self.skin), "neighbour skin (cm)");
        var(
            "n_exit",
            i(self.n_exit),
            "grains leaving during flow collection",
        );
        var("n_settle_fill", i(self.n_settle_fill), "steps, phase 0");
        var("n_settle_cut", i(self.n_settle_cut), "steps, phase 1");
        var("n_startup", i(self.n_startup), "steps, phase 2");
        var("n_sample", i(self.n_sample), "steps between dumps");
        var(
            "n_collect_chunks",
            i(self.n_collect_chunks),
            "bound on phase 3, in n_sample chunks",
        );
        var("n_settle_closed", i(self.n_settle_closed), "steps, phase 4");
        var("n_static", i(self.n_static), "steps, phase 5");
        var("n_count", i(self.n_count), "steps between N(t) records");
        var("n_thermo", i(self.n_thermo), "steps between thermo lines");
        var(
            "n_delete",
            i(self.n_delete),
            "steps between deletions below the exit",
        );
        s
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
        let text = p.render(&s.name);
        assert!(text.contains("variable        kn               string 2.5680000000000000e6"));
        assert_eq!(
            text.lines().filter(|l| l.starts_with("variable")).count(),
            47
        );
    }

    #[test]
    fn refuses_a_slab_thinner_than_a_grain() {
        let mut s = system("S2").unwrap();
        s.geometry.l_y = 0.1;
        assert!(matches!(
            WedgeParams::from_scene(&s),
            Err(DeckError::Geometry(_))
        ));
    }

    #[test]
    fn estimate_of_base_case_is_about_forty_thousand() {
        let s = system("S2").unwrap();
        let p = WedgeParams::from_scene(&s).unwrap();
        let n = p.estimated_particles(s.particles.mean_volume());
        assert!((30_000..50_000).contains(&n), "{n}");
    }
}
