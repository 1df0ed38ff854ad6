//! Plane walls (the wedge sides and the orifice plate), computed as LAMMPS
//! `fix wall/gran/region` does with the classic `hooke` (smooth) or `hooke/history`
//! (frictional) model: the wall is an infinitely heavy, motionless partner of radius 0, so the
//! contact is the pair law of [`PairLaw`] with `R_j = 0`, `v_j = omega_j = 0` and
//! `m_eff = m`, the branch vector `d n` for a centre at distance `0 < d < R` on the wall's
//! inner side. The normal force is `(kn (R - d) - m gamma_n (v . n)) n`; with friction the
//! tangential history is kept per grain and wall, rotated and capped at `mu_w |F_n|` as for a
//! pair, and the torque on the grain is `-R (n x F_t)`. A centre behind the plane (d <= 0)
//! does not interact, as a particle outside a LAMMPS region does not; a grain that leaves the
//! wall loses its history, as LAMMPS clears it.

use super::contact::{PairForce, PairLaw};
use crate::scene::WallParams;

/// One grain touching one wall, with the forces on the grain (the history read, not advanced).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallContact {
    /// Id of the grain.
    pub id: u64,
    /// Index of the wall in the engine's configuration.
    pub wall: usize,
    /// Normal force on the grain (dyn).
    pub normal: [f64; 3],
    /// Tangential force on the grain (dyn).
    pub tangential: [f64; 3],
}

/// An infinite plane wall through `point` with unit inner normal `normal`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneWall {
    /// A point on the plane (cm).
    pub point: [f64; 3],
    /// Unit normal pointing into the granular domain.
    pub normal: [f64; 3],
    /// Contact law against the wall (kn, gamma_n applied with m_eff = m; kt and mu the
    /// wall's friction, mu = 0 for a smooth wall); its time step is the engine's.
    pub law: PairLaw,
    /// A removable wall (the orifice plate) is switched off instead of deleted.
    pub enabled: bool,
}

impl PairLaw {
    /// The law of a wall contact: the wall's stiffnesses and normal damping, friction `mu`
    /// (0: smooth), no tangential damping (LAMMPS `dampflag 0`), time step `dt` (s).
    pub fn wall(params: &WallParams, mu: f64, dt: f64) -> Self {
        Self {
            kn: params.kn,
            kt: params.kt(),
            gamma_n: params.gamma_n,
            gamma_t: 0.0,
            mu_p: mu,
            dt,
        }
    }
}

impl PlaneWall {
    /// A wall through `point` with inner normal along `normal` (normalised here) and contact
    /// law `law`.
    pub fn new(point: [f64; 3], normal: [f64; 3], law: PairLaw) -> Self {
        let n = (normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]).sqrt();
        Self {
            point,
            normal: [normal[0] / n, normal[1] / n, normal[2] / n],
            law,
            enabled: true,
        }
    }

    /// A smooth wall (mu = 0) of the given parameters.
    pub fn smooth(point: [f64; 3], normal: [f64; 3], params: &WallParams, dt: f64) -> Self {
        Self::new(point, normal, PairLaw::wall(params, 0.0, dt))
    }

    /// True when the wall has friction, so that its contacts keep a tangential history.
    pub fn needs_history(&self) -> bool {
        self.law.needs_history()
    }

    /// Signed distance (cm) of `x` from the plane, positive on the inner side.
    #[inline(always)]
    pub fn distance(&self, x: [f64; 3]) -> f64 {
        (x[0] - self.point[0]) * self.normal[0]
            + (x[1] - self.point[1]) * self.normal[1]
            + (x[2] - self.point[2]) * self.normal[2]
    }

    /// Contact of a sphere of radius `radius` (cm), mass `mass` (g) at `x` with velocity `v`
    /// and spin `omega`: the forces on it (dyn) and the overlap `R - d` (cm), or `None` when
    /// it does not touch. `shear` is the grain's history against this wall (`None` for a
    /// smooth wall); it is advanced when `update` (a force evaluation), and cleared when the
    /// grain does not touch.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn contact(
        &self,
        x: [f64; 3],
        v: [f64; 3],
        omega: [f64; 3],
        radius: f64,
        mass: f64,
        shear: Option<&mut [f64; 3]>,
        update: bool,
    ) -> Option<(PairForce, f64)> {
        let d = self.distance(x);
        if !self.enabled || d <= 0.0 || d >= radius {
            if let (Some(s), true) = (shear, update) {
                *s = [0.0; 3];
            }
            return None;
        }
        let del = [d * self.normal[0], d * self.normal[1], d * self.normal[2]];
        let force = self.law.force(
            del,
            d * d,
            radius,
            0.0,
            v,
            omega,
            [0.0; 3],
            mass,
            shear,
            update,
        );
        Some((force, radius - d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> WallParams {
        WallParams {
            kn: 1000.0,
            gamma_n: 0.0,
            kt: None,
            mu_w: 0.0,
        }
    }

    #[test]
    fn pushes_along_the_normal_only_when_touching() {
        let w = PlaneWall::smooth([0.0; 3], [0.0, 0.0, 2.0], &params(), 1e-6);
        let contact = |x: [f64; 3]| w.contact(x, [5.0, 0.0, 0.0], [0.0; 3], 0.05, 1.0, None, true);
        let (f, overlap) = contact([0.3, 0.1, 0.04]).unwrap();
        assert!((f.normal[2] - 10.0).abs() < 1e-9 && f.normal[0] == 0.0);
        assert_eq!(f.tangential, [0.0; 3]);
        assert!((overlap - 0.01).abs() < 1e-12);
        assert!(contact([0.0, 0.0, 0.06]).is_none());
        assert!(contact([0.0, 0.0, -0.01]).is_none());
    }

    #[test]
    fn a_sliding_grain_feels_mu_w_times_the_normal_force_against_its_motion() {
        let law = PairLaw::wall(&params(), 0.5, 1e-3);
        let w = PlaneWall::new([0.0; 3], [0.0, 0.0, 1.0], law);
        let mut shear = [0.0; 3];
        // 0.01 cm overlap (10 dyn), sliding along +x at 5 cm/s: after one step the spring
        // kt |s| = 2/7 1000 0.005 = 1.43 dyn is below the cap of 5 dyn; after five it is capped.
        let step = |s: &mut [f64; 3]| {
            w.contact(
                [0.0, 0.0, 0.04],
                [5.0, 0.0, 0.0],
                [0.0; 3],
                0.05,
                1.0,
                Some(s),
                true,
            )
            .unwrap()
            .0
        };
        let f1 = step(&mut shear);
        assert!((f1.tangential[0] + 2.0 / 7.0 * 5.0).abs() < 1e-12, "{f1:?}");
        for _ in 0..4 {
            step(&mut shear);
        }
        let f5 = step(&mut shear);
        assert!((f5.tangential[0] + 5.0).abs() < 1e-12, "{f5:?}");
        assert!((shear[0] - 5.0 / (2.0 / 7.0 * 1000.0)).abs() < 1e-15);
        // The lever n x F_t = z x (-5 x) = -5 y: the torque -R n x F_t spins the grain about +y,
        // rolling it along its motion.
        assert!((f5.torque_lever[1] + 5.0).abs() < 1e-12, "{f5:?}");
        // Leaving the wall clears the history.
        let gone = w.contact(
            [0.0, 0.0, 0.06],
            [0.0; 3],
            [0.0; 3],
            0.05,
            1.0,
            Some(&mut shear),
            true,
        );
        assert!(gone.is_none() && shear == [0.0; 3]);
    }
}
