//! `params.in` of `lammps_inputs/wedge.in`: the layout of a [`crate::scene::HopperScene`]
//! ([`WedgeParams`]) as LAMMPS variables.

use std::fmt::Write as _;

use super::grains::GrainNotes;
use crate::scene::WedgeParams;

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

impl WedgeParams {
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
    use crate::scene::{Scale, WedgeParams, system};

    #[test]
    fn params_in_has_every_variable_of_wedge_in() {
        let s = system("S2").unwrap().at_scale(Scale::Ci);
        let text = WedgeParams::from_scene(&s).unwrap().render(&s.name);
        assert!(text.contains("variable        kn               string 2.5680000000000000e6"));
        assert_eq!(
            text.lines().filter(|l| l.starts_with("variable")).count(),
            50
        );
        assert!(text.contains(
            "variable        wall_side_model  string \"hooke 2.5680000000000000e6 NULL "
        ));
    }

    #[test]
    fn frictional_side_walls_take_the_history_model_and_mu_w() {
        let mut s = system("S2").unwrap();
        s.wall.mu_w = 0.5;
        let text = WedgeParams::from_scene(&s).unwrap().render(&s.name);
        assert!(text.contains(
            "variable        wall_side_model  string \"granular hooke 2.5680000000000000e6 "
        ));
        assert!(text.contains(" tangential linear_history "));
        assert!(text.contains("variable        mu_w             string 5.0000000000000000e-1"));
        let kt = format!("{:.16e}", 2.0 / 7.0 * s.wall.kn);
        assert!(text.contains(&format!("variable        kt_wall          string {kt}")));
    }
}
