//! Frictionless, inelastic plane walls (the wedge sides and the orifice plate), computed as
//! LAMMPS `fix wall/gran/region hooke kn NULL gamma_n 0 0 0` does: the wall is an infinitely
//! heavy partner (m_eff = m), the force acts along the wall normal,
//! `F = (kn (R - d) - m gamma_n (v . n)) n` for a centre at distance `0 < d < R` on the
//! wall's inner side, and a centre behind the plane (d <= 0) does not interact, as a particle
//! outside a LAMMPS region does not.

use crate::scene::WallParams;

/// An infinite plane wall through `point` with unit inner normal `normal`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneWall {
    /// A point on the plane (cm).
    pub point: [f64; 3],
    /// Unit normal pointing into the granular domain.
    pub normal: [f64; 3],
    /// Stiffness (dyn/cm).
    pub kn: f64,
    /// Damping (1/s), applied with m_eff = m.
    pub gamma_n: f64,
    /// A removable wall (the orifice plate) is switched off instead of deleted.
    pub enabled: bool,
}

impl PlaneWall {
    /// A wall through `point` with inner normal along `normal` (normalised here).
    pub fn new(point: [f64; 3], normal: [f64; 3], params: &WallParams) -> Self {
        let n = (normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]).sqrt();
        Self {
            point,
            normal: [normal[0] / n, normal[1] / n, normal[2] / n],
            kn: params.kn,
            gamma_n: params.gamma_n,
            enabled: true,
        }
    }

    /// Signed distance (cm) of `x` from the plane, positive on the inner side.
    #[inline(always)]
    pub fn distance(&self, x: [f64; 3]) -> f64 {
        (x[0] - self.point[0]) * self.normal[0]
            + (x[1] - self.point[1]) * self.normal[1]
            + (x[2] - self.point[2]) * self.normal[2]
    }

    /// Force (dyn) on a sphere of radius `radius`, mass `mass` at `x` with velocity `v`, or
    /// `None` when it does not touch. Also returns the overlap `R - d` (cm).
    #[inline(always)]
    pub fn force(
        &self,
        x: [f64; 3],
        v: [f64; 3],
        radius: f64,
        mass: f64,
    ) -> Option<([f64; 3], f64)> {
        if !self.enabled {
            return None;
        }
        let d = self.distance(x);
        if d <= 0.0 || d >= radius {
            return None;
        }
        // Same operations as LAMMPS with (dx, dy, dz) = d n, r = d.
        let dx = [d * self.normal[0], d * self.normal[1], d * self.normal[2]];
        let rsq = d * d;
        let vnnr = v[0] * dx[0] + v[1] * dx[1] + v[2] * dx[2];
        let damp = mass * self.gamma_n * vnnr / rsq;
        let ccel = self.kn * (radius - d) / d - damp;
        Some(([dx[0] * ccel, dx[1] * ccel, dx[2] * ccel], radius - d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pushes_along_the_normal_only_when_touching() {
        let w = PlaneWall::new(
            [0.0; 3],
            [0.0, 0.0, 2.0],
            &WallParams {
                kn: 1000.0,
                gamma_n: 0.0,
            },
        );
        let (f, overlap) = w
            .force([0.3, 0.1, 0.04], [5.0, 0.0, 0.0], 0.05, 1.0)
            .unwrap();
        assert!((f[2] - 10.0).abs() < 1e-9 && f[0] == 0.0 && (overlap - 0.01).abs() < 1e-12);
        assert!(w.force([0.0, 0.0, 0.06], [0.0; 3], 0.05, 1.0).is_none());
        assert!(w.force([0.0, 0.0, -0.01], [0.0; 3], 0.05, 1.0).is_none());
    }
}
