//! The grain and contact parameters that both decks (`wedge.in` and `chute.in`) read from
//! `params.in`: the grains, their contact law, the walls, the time step and gravity.

use crate::scene::{ContactParams, ParticleParams, WallParams};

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
    /// Time step (s).
    pub dt: f64,
    /// Gravity magnitude g (cm/s^2).
    pub g: f64,
}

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
            dt,
            g,
        }
    }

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
        var("dt", real(self.dt), "time step (s)");
        var("g", real(self.g), notes.g);
    }
}
