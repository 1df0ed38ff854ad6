//! Body forces: the wedge's radial gravity toward the apex (paper Sec. III) or uniform
//! gravity (the inclined plane).

/// Gravity acting on every grain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BodyForce {
    /// `-m g (x, 0, z) / sqrt(x^2 + z^2)`: radial gravity of magnitude `g` (cm/s^2) toward the
    /// wedge apex at the origin, i.e. `(-m g sin(theta), 0, -m g cos(theta))`; what the deck
    /// imposes with `fix addforce` and atom-style variables.
    Radial {
        /// Magnitude (cm/s^2).
        g: f64,
    },
    /// `m g` along a fixed acceleration vector (cm/s^2).
    Uniform {
        /// Acceleration (cm/s^2).
        accel: [f64; 3],
    },
    /// No body force (collision tests).
    None,
}

impl BodyForce {
    /// Force (dyn) on a grain of mass `m` (g) at `x` (cm).
    #[inline(always)]
    pub fn force(&self, m: f64, x: [f64; 3]) -> [f64; 3] {
        match *self {
            Self::Radial { g } => {
                let rho = (x[0] * x[0] + x[2] * x[2]).sqrt();
                let s = -m * g / rho;
                [s * x[0], 0.0, s * x[2]]
            }
            Self::Uniform { accel } => [m * accel[0], m * accel[1], m * accel[2]],
            Self::None => [0.0; 3],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radial_gravity_points_to_the_apex_with_magnitude_mg() {
        let f = BodyForce::Radial { g: 981.0 }.force(2.0, [3.0, 7.0, 4.0]);
        assert!((f[0] + 2.0 * 981.0 * 0.6).abs() < 1e-9);
        assert!((f[2] + 2.0 * 981.0 * 0.8).abs() < 1e-9);
        assert_eq!(f[1], 0.0);
    }
}
