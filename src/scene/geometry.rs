use serde::{Deserialize, Serialize};

use super::error::{SceneError, check_open};

/// The wedge: a quasi-2-D hopper with its apex at the origin and its axis along +z, walls at
/// theta = +-theta_w/2, periodic in y over `l_y` (paper Fig. 1a).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WedgeGeometry {
    /// Orifice width d0 in cm: the chord between the walls at the exit.
    pub d0: f64,
    /// Full included wedge angle theta_w in degrees.
    pub theta_w_deg: f64,
    /// Free-surface radius r2 in cm at the start of data collection (paper: r1 + 10 cm unless
    /// varied). The top of the bed is cut to an arc slightly above it (see `Protocol`).
    pub r2: f64,
    /// Thickness L_y in cm, the periodic direction (paper: 10 d_p; the "b" of Eq. 10).
    pub l_y: f64,
}

impl WedgeGeometry {
    /// Full wedge angle theta_w in radians.
    pub fn theta_w(&self) -> f64 {
        self.theta_w_deg.to_radians()
    }

    /// Exit radius r1 = d0 / (2 sin(theta_w / 2)) in cm: where the walls are d0 apart.
    pub fn r1(&self) -> f64 {
        self.d0 / (2.0 * (0.5 * self.theta_w()).sin())
    }

    /// Height z (cm) of the orifice plane above the apex: r1 cos(theta_w / 2).
    pub fn exit_z(&self) -> f64 {
        self.r1() * (0.5 * self.theta_w()).cos()
    }

    /// Fill height r2 - r1 in cm.
    pub fn fill_height(&self) -> f64 {
        self.r2 - self.r1()
    }

    /// Refuses a geometry that is not a hopper: theta_w outside (0, 180) degrees, r1 >= r2,
    /// non-positive widths, non-finite values.
    pub fn validate(&self) -> Result<(), SceneError> {
        check_open(
            "d0",
            self.d0,
            0.0,
            f64::INFINITY,
            "a positive orifice width in cm",
        )?;
        check_open(
            "theta_w_deg",
            self.theta_w_deg,
            0.0,
            180.0,
            "a full wedge angle strictly between 0 and 180 degrees",
        )?;
        check_open(
            "l_y",
            self.l_y,
            0.0,
            f64::INFINITY,
            "a positive thickness in cm",
        )?;
        check_open(
            "r2",
            self.r2,
            self.r1(),
            f64::INFINITY,
            "a free-surface radius larger than the exit radius r1 = d0 / (2 sin(theta_w/2))",
        )
        .map_err(Into::into)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_case_exit_radius() {
        let g = WedgeGeometry {
            d0: 0.8,
            theta_w_deg: 30.0,
            r2: 11.5,
            l_y: 1.0,
        };
        assert!((g.r1() - 1.545_481).abs() < 1e-6);
        assert!(g.validate().is_ok());
    }

    #[test]
    fn refuses_r2_below_r1_and_bad_angles() {
        let mut g = WedgeGeometry {
            d0: 0.8,
            theta_w_deg: 30.0,
            r2: 1.0,
            l_y: 1.0,
        };
        assert!(matches!(
            g.validate(),
            Err(SceneError::Invalid { name: "r2", .. })
        ));
        g.r2 = 11.0;
        for bad in [0.0, 180.0, -5.0, f64::NAN] {
            g.theta_w_deg = bad;
            assert!(g.validate().is_err(), "theta_w = {bad} accepted");
        }
    }
}
