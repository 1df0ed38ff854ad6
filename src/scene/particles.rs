use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use super::error::{SceneError, check_open};

/// The grains: mean diameter, size spread and material density.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleParams {
    /// Mean particle diameter d_p in cm (paper: 0.1 cm for the base case).
    pub d_p: f64,
    /// Half-width of the uniform diameter distribution, relative to d_p: diameters are uniform
    /// in [d_p (1 - polydispersity), d_p (1 + polydispersity)] (paper: 0.1, i.e. +-10 %).
    pub polydispersity: f64,
    /// Particle material density rho_p in g/cm^3 (paper: 2.5).
    pub rho_p: f64,
}

impl ParticleParams {
    /// Mass in g of a particle of diameter `d` (cm).
    pub fn mass_of(&self, d: f64) -> f64 {
        self.rho_p * PI * d * d * d / 6.0
    }

    /// Mass in g of a particle of the mean diameter.
    pub fn mean_diameter_mass(&self) -> f64 {
        self.mass_of(self.d_p)
    }

    /// Smallest and largest diameter in cm.
    pub fn diameter_range(&self) -> (f64, f64) {
        (
            self.d_p * (1.0 - self.polydispersity),
            self.d_p * (1.0 + self.polydispersity),
        )
    }

    /// Mean particle volume in cm^3 over the uniform diameter distribution:
    /// E[d^3] = d_p^3 (1 + delta^2) for d uniform in d_p [1 - delta, 1 + delta].
    pub fn mean_volume(&self) -> f64 {
        let delta = self.polydispersity;
        PI / 6.0 * self.d_p.powi(3) * (1.0 + delta * delta)
    }

    /// Mean particle mass in g over the diameter distribution, rho_p `E[V_p]`: what a particle
    /// count converts to mass with when a file records counts only (1 % above the mass of
    /// the mean diameter for +-10 % polydispersity).
    pub fn mean_mass(&self) -> f64 {
        self.rho_p * self.mean_volume()
    }

    /// Refuses unphysical values.
    pub fn validate(&self) -> Result<(), SceneError> {
        check_open(
            "d_p",
            self.d_p,
            0.0,
            f64::INFINITY,
            "a positive diameter in cm",
        )?;
        check_open(
            "polydispersity",
            self.polydispersity + 1.0,
            0.999_999_999,
            2.0,
            "a relative half-width in [0, 1)",
        )
        .map_err(|_| SceneError::Invalid {
            name: "polydispersity",
            value: self.polydispersity,
            expected: "a relative half-width in [0, 1)",
        })?;
        check_open(
            "rho_p",
            self.rho_p,
            0.0,
            f64::INFINITY,
            "a positive density in g/cm^3",
        )
        .map_err(Into::into)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_volume_matches_numerical_average() {
        let p = ParticleParams {
            d_p: 0.1,
            polydispersity: 0.1,
            rho_p: 2.5,
        };
        let (lo, hi) = p.diameter_range();
        let n = 100_000;
        let avg: f64 = (0..n)
            .map(|i| {
                let d = lo + (hi - lo) * (i as f64 + 0.5) / n as f64;
                PI / 6.0 * d * d * d
            })
            .sum::<f64>()
            / n as f64;
        assert!((avg / p.mean_volume() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn refuses_polydispersity_of_one() {
        let p = ParticleParams {
            d_p: 0.1,
            polydispersity: 1.0,
            rho_p: 2.5,
        };
        assert!(p.validate().is_err());
    }
}
