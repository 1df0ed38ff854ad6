//! The correlation for the velocity constant A (paper Eq. 29) and the mass flow rate it gives.

use serde::{Deserialize, Serialize};

/// Eq. 29: A = C_A g^(1/2) (r1 - a1 d_p)^(3/2) [1 - a2 (r1/r2)] [1 + a3 exp(-mu_p/mu_p0)],
/// with A in cm^2/s, g in cm/s^2, lengths in cm. All constants are dimensionless.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VelocityCorrelation {
    /// Prefactor C_A.
    pub c_a: f64,
    /// Exit occlusion, in diameters (the Beverloo a_1).
    pub a1: f64,
    /// Fill-height coefficient a_2.
    pub a2: f64,
    /// Friction amplitude a_3.
    pub a3: f64,
    /// Friction scale mu_p0.
    pub mu_p0: f64,
}

impl VelocityCorrelation {
    /// The paper's fitted constants: C_A = 2.29, a1 = 1.63, a2 = 1.31, a3 = 0.38,
    /// mu_p0 = 0.23.
    pub fn paper() -> Self {
        Self {
            c_a: 2.29,
            a1: 1.63,
            a2: 1.31,
            a3: 0.38,
            mu_p0: 0.23,
        }
    }

    /// A in cm^2/s (Eq. 29). Zero when the orifice is occluded (r1 <= a1 d_p).
    pub fn predict_a(&self, g: f64, r1: f64, d_p: f64, r2: f64, mu_p: f64) -> f64 {
        let open = (r1 - self.a1 * d_p).max(0.0);
        self.c_a
            * g.sqrt()
            * open.powf(1.5)
            * (1.0 - self.a2 * r1 / r2)
            * (1.0 + self.a3 * (-mu_p / self.mu_p0).exp())
    }
}

/// Mass flow rate mdot = rho A theta_w b (Eq. 10), in g/s, for bulk density `rho` (g/cm^3),
/// `a` (cm^2/s), full wedge angle `theta_w` (radians) and thickness `b` = L_y (cm).
pub fn mass_flow_rate(rho: f64, a: f64, theta_w: f64, b: f64) -> f64 {
    rho * a * theta_w * b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_correlation_is_close_to_table_two_base_case() {
        let r1 = 0.8 / (2.0 * 15f64.to_radians().sin());
        let a = VelocityCorrelation::paper().predict_a(981.0, r1, 0.1, r1 + 10.0, 0.5);
        // Table II: A fitted = 103.315 for S2; the correlation is a fit, a few percent off.
        assert!((a / 103.315 - 1.0).abs() < 0.05, "A = {a}");
    }

    #[test]
    fn fig16_density_maps_a_to_table_two_flow_rate() {
        // S2: rho = 1.43, A = 103.315, theta_w = 30 deg, b = 1 cm; Table II mdot = 76.44.
        let m = mass_flow_rate(1.43, 103.315, 30f64.to_radians(), 1.0);
        assert!((m / 76.44 - 1.0).abs() < 0.02, "mdot = {m}");
    }
}
