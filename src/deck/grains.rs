//! The grain and contact lines that both decks (`wedge.in` and `chute.in`) read from
//! `params.in`: the grains, their contact law, the walls, the time step and gravity.

use crate::scene::GrainParams;

/// The comments of the `params.in` lines whose wording a deck chooses (the others are the
/// same in both decks).
#[derive(Debug, Clone, Copy)]
pub struct GrainNotes {
    /// Comment of `dp`.
    pub d_p: &'static str,
    /// Comment of `kn`.
    pub kn: &'static str,
    /// Comment of `gamma_n`.
    pub gamma_n: &'static str,
    /// Comment of `mu_p`.
    pub mu_p: &'static str,
    /// Comment of `kn_wall`.
    pub kn_wall: &'static str,
    /// Comment of `gamma_n_wall`.
    pub gamma_n_wall: &'static str,
    /// Comment of `g`.
    pub g: &'static str,
}

impl GrainParams {
    /// Writes the `params.in` lines of these parameters through `var(name, value, comment)`,
    /// reals formatted by `real`, the comments a deck words its own way taken from `notes`.
    pub fn render_into(
        &self,
        notes: &GrainNotes,
        real: impl Fn(f64) -> String,
        var: &mut impl FnMut(&str, String, &str),
    ) {
        var("seed", self.seed.to_string(), "random seed");
        var("dp", real(self.d_p), notes.d_p);
        var("d_min", real(self.d_min), "smallest diameter (cm)");
        var("d_max", real(self.d_max), "largest diameter (cm)");
        var("rho_p", real(self.rho_p), "particle density (g/cm^3)");
        var("kn", real(self.kn), notes.kn);
        var("gamma_n", real(self.gamma_n), notes.gamma_n);
        var("mu_p", real(self.mu_p), notes.mu_p);
        var("kn_wall", real(self.kn_wall), notes.kn_wall);
        var("gamma_n_wall", real(self.gamma_n_wall), notes.gamma_n_wall);
        // The side walls' model. Smooth: LAMMPS's classic `hooke`, as the plate. Frictional:
        // the `granular` form of the same law (Hookean normal spring, m_eff gamma_n damping,
        // linear tangential spring with history, no tangential damping, Coulomb cap), which
        // on a plane wall is the pair law with R_j = 0 up to round-off; the classic
        // `hooke/history` wall of the 22 Jul 2025 release scales kt by the contact radius
        // sqrt(R delta) (measured with `tests/consistency_forces.rs`), which the pair law
        // does not.
        let side_model = if self.mu_w > 0.0 {
            format!(
                "\"granular hooke {kn} {gn} damping mass_velocity tangential linear_history {kt} 0.0 {mu}\"",
                kn = real(self.kn_wall),
                gn = real(self.gamma_n_wall),
                kt = real(self.kt_wall),
                mu = real(self.mu_w),
            )
        } else {
            format!(
                "\"hooke {kn} NULL {gn} 0.0 0.0 0\"",
                kn = real(self.kn_wall),
                gn = real(self.gamma_n_wall),
            )
        };
        var(
            "kt_wall",
            real(self.kt_wall),
            "side-wall tangential stiffness (dyn/cm)",
        );
        var(
            "mu_w",
            real(self.mu_w),
            "side-wall friction mu_w (0: smooth walls)",
        );
        var(
            "wall_side_model",
            side_model,
            "side-wall model and its arguments (fix wall/gran/region)",
        );
        var("dt", real(self.dt), "time step (s)");
        var("g", real(self.g), notes.g);
    }
}
