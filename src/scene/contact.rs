use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use super::error::{SceneError, check_open};

/// Particle-particle contact law: Hookean spring-dashpot with tangential history and a Coulomb
/// cap (Silbert et al. L3; LAMMPS `pair_style gran/hooke/history`).
///
/// Normal force `kn delta - m_eff gamma_n v_n` with `m_eff = m_i m_j / (m_i + m_j)`; tangential
/// spring `kt` on the accumulated tangential displacement, capped at `mu_p |F_n|`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactParams {
    /// Normal stiffness k_n in dyn/cm (base case 2.568e6).
    pub kn: f64,
    /// Tangential stiffness k_t in dyn/cm (L3: 2/7 k_n).
    pub kt: f64,
    /// Normal damping gamma_n in 1/s (base case 4952).
    pub gamma_n: f64,
    /// Tangential damping gamma_t in 1/s (L3: 0).
    pub gamma_t: f64,
    /// Particle friction coefficient mu_p (base case 0.5).
    pub mu_p: f64,
}

impl ContactParams {
    /// Silbert L3 contact for particles of the given mean mass (g) and diameter (cm):
    /// kn = 2e5 m g / d, kt = 2/7 kn, gamma_n = 50 sqrt(g / d), gamma_t = 0.
    pub fn silbert_l3(mass: f64, d_p: f64, g: f64, mu_p: f64) -> Self {
        let kn = 2.0e5 * mass * g / d_p;
        Self {
            kn,
            kt: 2.0 / 7.0 * kn,
            gamma_n: 50.0 * (g / d_p).sqrt(),
            gamma_t: 0.0,
            mu_p,
        }
    }

    /// Binary head-on collision time t_col in s for the effective mass `m_eff` (g):
    /// pi / sqrt(kn / m_eff - gamma_n^2 / 4). Infinite when the contact is overdamped.
    pub fn collision_time(&self, m_eff: f64) -> f64 {
        damped_half_period(self.kn, self.gamma_n, m_eff)
    }

    /// Normal coefficient of restitution exp(-gamma_n t_col / 2) for the effective mass (g).
    pub fn restitution(&self, m_eff: f64) -> f64 {
        (-0.5 * self.gamma_n * self.collision_time(m_eff)).exp()
    }

    /// Refuses unphysical values.
    pub fn validate(&self) -> Result<(), SceneError> {
        check_open(
            "kn",
            self.kn,
            0.0,
            f64::INFINITY,
            "a positive stiffness in dyn/cm",
        )?;
        check_open(
            "kt",
            self.kt,
            -1e-300,
            f64::INFINITY,
            "a non-negative stiffness",
        )?;
        check_open(
            "gamma_n",
            self.gamma_n,
            -1e-300,
            f64::INFINITY,
            "a non-negative damping in 1/s",
        )?;
        check_open(
            "gamma_t",
            self.gamma_t,
            -1e-300,
            f64::INFINITY,
            "a non-negative damping in 1/s",
        )?;
        check_open(
            "mu_p",
            self.mu_p,
            -1e-300,
            f64::INFINITY,
            "a non-negative friction coefficient",
        )
        .map_err(Into::into)
    }
}

/// Inelastic plane walls (the wedge sides and the orifice plate). The wall is an infinitely
/// heavy partner, so `m_eff = m` of the particle (LAMMPS `fix wall/gran`). The paper's walls
/// are smooth (`mu_w = 0`); with `mu_w > 0` the side walls carry the pair law's tangential
/// spring and Coulomb cap (the paper's Fig. 17 uses mu_w = 0.5), the orifice plate stays
/// frictionless.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallParams {
    /// Normal stiffness in dyn/cm (the paper: same as the particles).
    pub kn: f64,
    /// Normal damping in 1/s, chosen so that a mean particle rebounds with the paper's
    /// e = 0.88 against the wall (see [`WallParams::for_restitution`]).
    pub gamma_n: f64,
    /// Tangential stiffness of a frictional wall contact in dyn/cm; absent: 2/7 kn, as the
    /// pairs (LAMMPS's `NULL`). See [`WallParams::kt`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kt: Option<f64>,
    /// Friction coefficient mu_w of the two side walls; 0 (the default) is the paper's smooth
    /// walls.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub mu_w: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl WallParams {
    /// Wall damping that gives restitution `e` for a particle of mass `mass` (g) against a
    /// wall of stiffness `kn`: with ln e = -pi zeta / sqrt(1 - zeta^2) and
    /// gamma_n = 2 zeta sqrt(kn / m).
    pub fn for_restitution(kn: f64, mass: f64, e: f64) -> Self {
        let ln_e = e.ln();
        let zeta = -ln_e / (PI * PI + ln_e * ln_e).sqrt();
        Self {
            kn,
            gamma_n: 2.0 * zeta * (kn / mass).sqrt(),
            kt: None,
            mu_w: 0.0,
        }
    }

    /// Tangential stiffness of a frictional wall contact (dyn/cm): `kt`, else 2/7 kn.
    pub fn kt(&self) -> f64 {
        self.kt.unwrap_or(2.0 / 7.0 * self.kn)
    }

    /// Restitution of a particle of mass `mass` (g) against this wall.
    pub fn restitution(&self, mass: f64) -> f64 {
        (-0.5 * self.gamma_n * damped_half_period(self.kn, self.gamma_n, mass)).exp()
    }

    /// Refuses unphysical values.
    pub fn validate(&self) -> Result<(), SceneError> {
        check_open(
            "wall.kn",
            self.kn,
            0.0,
            f64::INFINITY,
            "a positive stiffness in dyn/cm",
        )?;
        check_open(
            "wall.gamma_n",
            self.gamma_n,
            -1e-300,
            f64::INFINITY,
            "a non-negative damping",
        )?;
        check_open(
            "wall.kt",
            self.kt(),
            -1e-300,
            f64::INFINITY,
            "a non-negative stiffness in dyn/cm",
        )?;
        check_open(
            "wall.mu_w",
            self.mu_w,
            -1e-300,
            f64::INFINITY,
            "a non-negative friction coefficient",
        )
        .map_err(Into::into)
    }
}

/// Half period of a damped oscillator m x'' + m gamma x' + k x = 0, in s.
fn damped_half_period(k: f64, gamma: f64, m: f64) -> f64 {
    let omega_sq = k / m - 0.25 * gamma * gamma;
    if omega_sq > 0.0 {
        PI / omega_sq.sqrt()
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Mass of a 1 mm glass bead (rho_p = 2.5 g/cm^3).
    fn base_mass() -> f64 {
        2.5 * PI * 0.1f64.powi(3) / 6.0
    }

    #[test]
    fn silbert_l3_reproduces_table_one_base_case() {
        let c = ContactParams::silbert_l3(base_mass(), 0.1, 981.0, 0.5);
        assert!((c.kn / 2.568e6 - 1.0).abs() < 1e-3, "kn = {}", c.kn);
        assert!(
            (c.gamma_n / 4952.0 - 1.0).abs() < 1e-3,
            "gamma_n = {}",
            c.gamma_n
        );
    }

    #[test]
    fn base_case_pair_restitution_is_088_and_dt_is_tcol_over_50() {
        let c = ContactParams {
            kn: 2.568e6,
            kt: 2.0 / 7.0 * 2.568e6,
            gamma_n: 4952.0,
            gamma_t: 0.0,
            mu_p: 0.5,
        };
        let m_eff = base_mass() / 2.0;
        assert!((c.restitution(m_eff) - 0.88).abs() < 0.005);
        assert!((c.collision_time(m_eff) / 50.0 / 1e-6 - 1.0).abs() < 0.01);
    }

    #[test]
    fn wall_damping_inverts_restitution() {
        let w = WallParams::for_restitution(2.568e6, base_mass(), 0.88);
        assert!((w.restitution(base_mass()) - 0.88).abs() < 1e-12);
    }

    #[test]
    fn overdamped_contact_has_zero_restitution() {
        let c = ContactParams {
            kn: 1.0,
            kt: 0.0,
            gamma_n: 1e6,
            gamma_t: 0.0,
            mu_p: 0.0,
        };
        assert_eq!(c.restitution(1.0), 0.0);
    }
}
