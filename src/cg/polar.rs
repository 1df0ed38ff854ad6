//! Wedge polar coordinates: r from the apex in the (x, z) plane, theta from the +z axis
//! (positive toward +x), y the periodic direction.
//!
//! The local basis at a point is e_r = (sin th, 0, cos th), e_theta = (cos th, 0, -sin th),
//! e_y = (0, 1, 0); vectors and tensors are given in the order (r, theta, y).

/// Apex of the wedge in the simulation's (x, z) coordinates (cm); the default is the origin,
/// as the decks and the native DEM place it.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Apex {
    /// x of the apex (cm).
    pub x: f64,
    /// z of the apex (cm).
    pub z: f64,
}

/// A point in wedge polar coordinates with its local basis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolarPoint {
    /// In-plane position relative to the apex, (x - x_apex, z - z_apex) (cm).
    pub xz: [f64; 2],
    /// Distance from the apex in the (x, z) plane (cm).
    pub r: f64,
    sin: f64,
    cos: f64,
}

impl Apex {
    /// Maps a position to polar coordinates about this apex.
    pub fn polar(&self, pos: [f64; 3]) -> PolarPoint {
        PolarPoint::from_xz([pos[0] - self.x, pos[2] - self.z])
    }
}

impl PolarPoint {
    /// From a position relative to the apex. At the apex itself the basis is that of theta = 0.
    pub fn from_xz(xz: [f64; 2]) -> Self {
        let r = xz[0].hypot(xz[1]);
        let (sin, cos) = if r > 0.0 {
            (xz[0] / r, xz[1] / r)
        } else {
            (0.0, 1.0)
        };
        Self { xz, r, sin, cos }
    }

    /// Angle from the +z axis (radians), positive toward +x (computed on demand: binning and
    /// projection need only its sine and cosine).
    pub fn theta(&self) -> f64 {
        self.xz[0].atan2(self.xz[1])
    }

    /// Unit vectors (e_r, e_theta, e_y) in Cartesian components.
    pub fn basis(&self) -> [[f64; 3]; 3] {
        [
            [self.sin, 0.0, self.cos],
            [self.cos, 0.0, -self.sin],
            [0.0, 1.0, 0.0],
        ]
    }

    /// Polar components (v_r, v_theta, v_y) of a Cartesian vector.
    pub fn vector(&self, v: [f64; 3]) -> [f64; 3] {
        let [vx, vy, vz] = v;
        [
            self.sin * vx + self.cos * vz,
            self.cos * vx - self.sin * vz,
            vy,
        ]
    }

    /// Polar components T'_ab = e_a . T . e_b of a Cartesian tensor (row-major). Only the
    /// basis's non-zero entries enter (e_r and e_theta lie in the (x, z) plane, e_y is the
    /// y axis), summed in the order of the full double sum over i and j, so the result is the
    /// full sum's.
    pub fn tensor(&self, t: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        // (x, z) components of e_r and e_theta.
        let e = [[self.sin, self.cos], [self.cos, -self.sin]];
        let (xx, xz, zx, zz) = (t[0][0], t[0][2], t[2][0], t[2][2]);
        let mut out = [[0.0; 3]; 3];
        for a in 0..2 {
            let [ax, az] = e[a];
            for b in 0..2 {
                let [bx, bz] = e[b];
                out[a][b] = 0.0 + ax * xx * bx + ax * xz * bz + az * zx * bx + az * zz * bz;
            }
            out[a][2] = 0.0 + ax * t[0][1] + az * t[2][1];
            out[2][a] = 0.0 + t[1][0] * e[a][0] + t[1][2] * e[a][1];
        }
        out[2][2] = 0.0 + t[1][1];
        out
    }

    /// Polar components of the dyad u (x) w of two Cartesian vectors.
    pub fn dyad(&self, u: [f64; 3], w: [f64; 3]) -> [[f64; 3]; 3] {
        let (pu, pw) = (self.vector(u), self.vector(w));
        let mut out = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in 0..3 {
                out[a][b] = pu[a] * pw[b];
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radial_vector_has_only_r_component() {
        let apex = Apex { x: 0.5, z: -1.0 };
        let p = apex.polar([0.5 + 3.0, 7.0, -1.0 + 4.0]);
        assert!((p.r - 5.0).abs() < 1e-12);
        assert!((p.theta() - (3.0f64).atan2(4.0)).abs() < 1e-12);
        let v = p.vector([-0.6, 0.0, -0.8]);
        assert!((v[0] + 1.0).abs() < 1e-12 && v[1].abs() < 1e-12);
    }

    #[test]
    fn tensor_rotation_preserves_trace_and_isotropy() {
        let p = PolarPoint::from_xz([1.0, 2.0]);
        let iso = [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]];
        let t = p.tensor(&iso);
        for a in 0..3 {
            for b in 0..3 {
                assert!((t[a][b] - iso[a][b]).abs() < 1e-12);
            }
        }
        let d = p.dyad([1.0, 0.0, 3.0], [0.5, 0.0, -1.0]);
        assert!((d[0][0] + d[1][1] - (0.5 - 3.0)).abs() < 1e-12);
    }

    /// The double sum over every Cartesian pair, in order, which `tensor` shortens.
    fn tensor_by_the_full_sum(p: &PolarPoint, t: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        let e = p.basis();
        let mut out = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in 0..3 {
                let mut s = 0.0;
                for i in 0..3 {
                    for j in 0..3 {
                        s += e[a][i] * t[i][j] * e[b][j];
                    }
                }
                out[a][b] = s;
            }
        }
        out
    }

    #[test]
    fn tensor_is_the_full_double_sum_to_the_bit() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..2000 {
            let p = PolarPoint::from_xz([3.0 * next(), 5.0 * next()]);
            let mut t = [[0.0; 3]; 3];
            for row in &mut t {
                for x in row.iter_mut() {
                    *x = 1e3 * next();
                }
            }
            let (fast, full) = (p.tensor(&t), tensor_by_the_full_sum(&p, &t));
            for a in 0..3 {
                for b in 0..3 {
                    assert_eq!(
                        fast[a][b].to_bits(),
                        full[a][b].to_bits(),
                        "{a}{b} at {p:?}"
                    );
                }
            }
        }
    }
}
