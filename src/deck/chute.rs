//! `params.in` of `lammps_inputs/chute.in`: the layout of a [`crate::scene::ChuteScene`]
//! ([`ChuteParams`]) as LAMMPS variables.

use std::fmt::Write as _;

use super::grains::GrainNotes;
use crate::scene::ChuteParams;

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

impl ChuteParams {
    /// The text of `params.in` for `chute.in`.
    pub fn render(&self, scene_name: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# params.in for chute.in: scene {scene_name}, rendered by hopper-fit deck --chute.\n\
             # CGS units (cm, g, s, dyn). Regenerate rather than edit."
        );
        let mut var = |name: &str, value: String, what: &str| {
            // A quoted value is text (the side-wall model that contact.in reads), which an
            // equal-style variable cannot hold.
            let style = if value.starts_with('"') {
                "string"
            } else {
                "equal"
            };
            let _ = writeln!(s, "variable        {name:<16} {style} {value:<24} # {what}");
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
