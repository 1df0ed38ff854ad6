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
        // Lengths in a hopper are far from where x^2 + z^2 over- or underflows: the plain
        // square root, not the slower `hypot`.
        let r = (xz[0] * xz[0] + xz[1] * xz[1]).sqrt();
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

    /// The [`PlaneComponents`] of a symmetric Cartesian tensor given by its xx, yy, zz and xz
    /// entries (the others do not enter: e_r and e_theta lie in the (x, z) plane).
    pub fn symmetric_tensor(&self, xx: f64, yy: f64, zz: f64, xz: f64) -> PlaneComponents {
        let (s, c) = (self.sin, self.cos);
        let (sc, two_sc_xz) = (s * c, 2.0 * s * c * xz);
        [
            s * s * xx + two_sc_xz + c * c * zz,
            c * c * xx - two_sc_xz + s * s * zz,
            yy,
            sc * (xx - zz) + (c * c - s * s) * xz,
        ]
    }

    /// The [`PlaneComponents`] of the dyad u (x) w of two Cartesian vectors (its r-theta
    /// entry the symmetric part, (u_r w_theta + u_theta w_r) / 2).
    pub fn dyad(&self, u: [f64; 3], w: [f64; 3]) -> PlaneComponents {
        let (pu, pw) = (self.vector(u), self.vector(w));
        [
            pu[0] * pw[0],
            pu[1] * pw[1],
            pu[2] * pw[2],
            0.5 * (pu[0] * pw[1] + pu[1] * pw[0]),
        ]
    }
}

/// The entries of a tensor in the polar basis that the coarse-grained stress keeps, in the
/// order (rr, theta theta, yy, r theta), the last the symmetric part (T_r theta + T_theta r) / 2.
/// The r-y and theta-y entries vanish in the wedge's plane flow and no field uses them.
pub type PlaneComponents = [f64; 4];

/// Index of T_rr in [`PlaneComponents`].
pub const RR: usize = 0;
/// Index of T_theta theta.
pub const TT: usize = 1;
/// Index of T_yy.
pub const YY: usize = 2;
/// Index of the symmetric T_r theta.
pub const RT: usize = 3;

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

    /// e_a . T . e_b over every Cartesian pair, from the basis.
    fn by_the_basis(p: &PolarPoint, t: &[[f64; 3]; 3], a: usize, b: usize) -> f64 {
        let e = p.basis();
        let mut s = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                s += e[a][i] * t[i][j] * e[b][j];
            }
        }
        s
    }

    #[test]
    fn plane_components_are_the_rotated_tensor_and_keep_trace_and_isotropy() {
        let p = PolarPoint::from_xz([1.0, 2.0]);
        let iso = p.symmetric_tensor(2.0, 2.0, 2.0, 0.0);
        for (got, want) in iso.iter().zip([2.0, 2.0, 2.0, 0.0]) {
            assert!((got - want).abs() < 1e-12);
        }
        let d = p.dyad([1.0, 0.0, 3.0], [0.5, 0.0, -1.0]);
        assert!((d[RR] + d[TT] - (0.5 - 3.0)).abs() < 1e-12);
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..500 {
            let p = PolarPoint::from_xz([3.0 * next(), 5.0 * next()]);
            let (xx, yy, zz, xz, xy, yz) = (next(), next(), next(), next(), next(), next());
            let t = [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]];
            let got = p.symmetric_tensor(xx, yy, zz, xz);
            let want = [
                by_the_basis(&p, &t, 0, 0),
                by_the_basis(&p, &t, 1, 1),
                by_the_basis(&p, &t, 2, 2),
                by_the_basis(&p, &t, 0, 1),
            ];
            for q in 0..4 {
                assert!((got[q] - want[q]).abs() < 1e-14, "{q} at {p:?}");
            }
            let (u, w) = ([next(), next(), next()], [next(), next(), next()]);
            let dy: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| u[i] * w[j]));
            let d = p.dyad(u, w);
            let sym = 0.5 * (by_the_basis(&p, &dy, 0, 1) + by_the_basis(&p, &dy, 1, 0));
            assert!((d[RR] - by_the_basis(&p, &dy, 0, 0)).abs() < 1e-14);
            assert!((d[TT] - by_the_basis(&p, &dy, 1, 1)).abs() < 1e-14);
            assert!((d[YY] - by_the_basis(&p, &dy, 2, 2)).abs() < 1e-14);
            assert!((d[RT] - sym).abs() < 1e-14);
        }
    }
}
