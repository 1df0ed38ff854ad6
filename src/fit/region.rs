//! The central region of the hopper, between the exit and free-surface boundary layers, where
//! the Savage assumptions (v_r = -A/r, constant k) are tested and fitted.

use serde::Serialize;

/// A closed interval r_lo <= r <= r_hi of bin centres (cm).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CentralRegion {
    /// Lower bound (cm).
    pub r_lo: f64,
    /// Upper bound (cm).
    pub r_hi: f64,
}

impl CentralRegion {
    /// The rule used by every fit unless told otherwise: drop a boundary layer of width
    /// w = max(3 d_p, (r2 - r1) / 10) at the exit and at the free surface, i.e.
    /// [r1 + w, r2 - w]. Three diameters is where the exit's free-fall arch and the loose
    /// surface layer end in the paper's profiles (Figs. 5, 12); the 10 % term keeps the layer in
    /// proportion for tall beds. For S2 (r1 = 1.55, r2 = 11.55, d_p = 0.1) it is [2.55, 10.55].
    pub fn between_boundary_layers(r1: f64, r2: f64, d_p: f64) -> Self {
        let w = (3.0 * d_p).max(0.1 * (r2 - r1));
        Self {
            r_lo: r1 + w,
            r_hi: r2 - w,
        }
    }

    /// True when r lies in the region.
    pub fn contains(&self, r: f64) -> bool {
        r >= self.r_lo && r <= self.r_hi
    }
}
