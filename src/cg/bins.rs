//! Bin layouts: annular bins for radial profiles and square bins for 2-D maps (paper Sec. III).
//!
//! A layout locates particles, gives each bin its volume, gives the stencil that interpolates
//! the mean velocity between bin centres to a particle (for the streaming stress, Eq. 23), and
//! cuts a contact's branch vector where it crosses bin boundaries (for Eq. 24).

use super::fields::Layout;
use super::polar::PolarPoint;

/// At most this many nodes in an interpolation stencil (bilinear: 4).
pub const MAX_STENCIL: usize = 4;

/// At most this many slots ([`Binning::slots`]) a stencil can refer to (a square's 3 x 3).
pub const MAX_SLOTS: usize = 9;

/// One node of an interpolation stencil: local slot (relative to the particle's bin), global
/// bin index of the node and weight.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StencilNode {
    /// Slot in 0..Binning::slots(), the node's position relative to the particle's bin.
    pub slot: usize,
    /// Bin whose mean velocity is the node value.
    pub node: usize,
    /// Interpolation weight (the weights of a stencil sum to 1).
    pub weight: f64,
}

/// A bin layout in the wedge.
pub trait Binning: Sync + Send + Clone {
    /// Number of bins.
    fn n_bins(&self) -> usize;
    /// Bin containing the point, if any.
    fn locate(&self, p: &PolarPoint) -> Option<usize>;
    /// Volume of the bin (cm^3) that particles can occupy.
    fn volume(&self, bin: usize) -> f64;
    /// Centre of the bin: (r, 0) for annular bins, (x, z) relative to the apex for squares.
    fn centre(&self, bin: usize) -> [f64; 2];
    /// (r, theta) of the bin centre: theta = 0 for annular bins, whose fields are averages
    /// over the whole arc.
    fn polar_centre(&self, bin: usize) -> [f64; 2];
    /// Neighbour structure, for measured velocity gradients.
    fn layout(&self) -> Layout;
    /// Number of local slots a stencil can refer to, at most [`MAX_SLOTS`].
    fn slots(&self) -> usize;
    /// Bin at `slot` relative to `bin`, if it exists.
    fn slot_node(&self, bin: usize, slot: usize) -> Option<usize>;
    /// Whether slots `a` and `b` can be nodes of one stencil (the streaming-stress sums keep a
    /// product of weights only for such pairs).
    fn stencil_pair(&self, a: usize, b: usize) -> bool;
    /// Interpolation stencil of the mean velocity at `p`, which lies in `bin`; returns the
    /// number of nodes written.
    fn stencil(&self, bin: usize, p: &PolarPoint, out: &mut [StencilNode; MAX_STENCIL]) -> usize;
    /// [`locate`](Self::locate) and [`stencil`](Self::stencil) at once: the bin and the number
    /// of stencil nodes written. A binning whose two steps share work overrides it.
    fn locate_stencil(
        &self,
        p: &PolarPoint,
        out: &mut [StencilNode; MAX_STENCIL],
    ) -> Option<(usize, usize)> {
        let bin = self.locate(p)?;
        Some((bin, self.stencil(bin, p, out)))
    }
    /// Appends the parameters t in (0, 1) where the segment a + t (b - a) (relative to the
    /// apex) crosses a bin boundary, unsorted.
    fn crossings(&self, a: [f64; 2], b: [f64; 2], out: &mut Vec<f64>);
}

/// Annular bins of equal height `dr` from `r_min` (paper: dr = d_p, from the exit r1). The
/// volume of bin b is dr r_b theta_w L_y with r_b its centre, which is exactly the volume of
/// the annular sector between its edges, (r_out^2 - r_in^2) theta_w L_y / 2. Particles are
/// binned by r alone (a centre pressed slightly into a soft wall still counts), and the
/// fields are averages over the whole arc, with polar components taken at each particle.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RadialBins {
    /// Inner edge of the first bin (cm).
    pub r_min: f64,
    /// Bin height (cm).
    pub dr: f64,
    /// Number of bins.
    pub n: usize,
    /// Full wedge angle (radians).
    pub theta_w: f64,
    /// Thickness L_y (cm).
    pub l_y: f64,
}

impl RadialBins {
    /// Bins of height d_p from r1 up to and including r_top (e.g. the cut radius r2').
    pub fn from_exit(r1: f64, r_top: f64, d_p: f64, theta_w: f64, l_y: f64) -> Self {
        Self {
            r_min: r1,
            dr: d_p,
            n: ((r_top - r1) / d_p).ceil().max(1.0) as usize,
            theta_w,
            l_y,
        }
    }

    /// Bins for a scene: from r1 to the cut radius r2' plus one diameter.
    pub fn for_scene(scene: &crate::scene::HopperScene) -> Self {
        let g = &scene.geometry;
        let d = scene.particles.d_p;
        Self::from_exit(g.r1(), scene.cut_radius() + d, d, g.theta_w(), g.l_y)
    }

    /// Centre radius of bin b (cm).
    pub fn r_centre(&self, b: usize) -> f64 {
        self.r_min + (b as f64 + 0.5) * self.dr
    }
}

impl Binning for RadialBins {
    fn n_bins(&self) -> usize {
        self.n
    }
    fn locate(&self, p: &PolarPoint) -> Option<usize> {
        let f = (p.r - self.r_min) / self.dr;
        (f >= 0.0 && f < self.n as f64).then(|| (f as usize).min(self.n - 1))
    }
    fn volume(&self, bin: usize) -> f64 {
        self.dr * self.r_centre(bin) * self.theta_w * self.l_y
    }
    fn centre(&self, bin: usize) -> [f64; 2] {
        [self.r_centre(bin), 0.0]
    }
    fn polar_centre(&self, bin: usize) -> [f64; 2] {
        [self.r_centre(bin), 0.0]
    }
    fn layout(&self) -> Layout {
        Layout::Radial
    }
    fn slots(&self) -> usize {
        3
    }
    fn slot_node(&self, bin: usize, slot: usize) -> Option<usize> {
        let node = bin as isize + slot as isize - 1;
        (node >= 0 && (node as usize) < self.n).then_some(node as usize)
    }
    // A stencil is the bin and one neighbour.
    fn stencil_pair(&self, a: usize, b: usize) -> bool {
        a.abs_diff(b) <= 1
    }
    // Linear in r between the centres of the two nearest bins; constant beyond the outermost
    // centres.
    fn stencil(&self, bin: usize, p: &PolarPoint, out: &mut [StencilNode; MAX_STENCIL]) -> usize {
        let t = (p.r - self.r_centre(bin)) / self.dr;
        let other = if t >= 0.0 {
            bin + 1
        } else {
            bin.wrapping_sub(1)
        };
        if other >= self.n {
            out[0] = StencilNode {
                slot: 1,
                node: bin,
                weight: 1.0,
            };
            return 1;
        }
        let w = t.abs();
        out[0] = StencilNode {
            slot: 1,
            node: bin,
            weight: 1.0 - w,
        };
        out[1] = StencilNode {
            slot: if t >= 0.0 { 2 } else { 0 },
            node: other,
            weight: w,
        };
        2
    }
    fn crossings(&self, a: [f64; 2], b: [f64; 2], out: &mut Vec<f64>) {
        // |a + t d|^2 = R^2 for each edge radius R between the segment's extreme radii.
        let d = [b[0] - a[0], b[1] - a[1]];
        let dd = d[0] * d[0] + d[1] * d[1];
        if dd == 0.0 {
            return;
        }
        let ad = a[0] * d[0] + a[1] * d[1];
        let aa = a[0] * a[0] + a[1] * a[1];
        let t_near = (-ad / dd).clamp(0.0, 1.0);
        let r_near = ((a[0] + t_near * d[0]).powi(2) + (a[1] + t_near * d[1]).powi(2)).sqrt();
        let r_far = aa.sqrt().max((b[0] * b[0] + b[1] * b[1]).sqrt());
        let j_lo = ((r_near - self.r_min) / self.dr).ceil().max(0.0) as usize;
        let j_hi =
            (((r_far - self.r_min) / self.dr).floor().max(-1.0) as isize).min(self.n as isize);
        for j in j_lo as isize..=j_hi {
            let rr = self.r_min + j as f64 * self.dr;
            let disc = ad * ad - dd * (aa - rr * rr);
            if disc < 0.0 {
                continue;
            }
            let s = disc.sqrt();
            for t in [(-ad - s) / dd, (-ad + s) / dd] {
                if t > 0.0 && t < 1.0 {
                    out.push(t);
                }
            }
        }
    }
}

/// Square bins of side `h` (paper: d_p) and depth L_y on a regular grid in (x, z) relative to
/// the apex. A bin cut by a wall counts only the part inside the wedge: its volume is the exact
/// area of the square clipped by the two wall half-planes (polygon clipping), times L_y.
/// Bins wholly outside the wedge have volume 0 and no fields. The exit plane and the free
/// surface do not clip: bins there are open to particles and report what they hold.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GridBins {
    /// x of the left edge of the grid, relative to the apex (cm).
    pub x0: f64,
    /// z of the bottom edge of the grid, relative to the apex (cm).
    pub z0: f64,
    /// Side of a bin (cm).
    pub h: f64,
    /// Bins along x.
    pub nx: usize,
    /// Bins along z.
    pub nz: usize,
    /// Thickness L_y (cm).
    pub l_y: f64,
    /// Bin volumes (cm^3), row-major with x fastest.
    volumes: Vec<f64>,
}

impl GridBins {
    /// A grid of `nx` x `nz` squares of side `h` with lower-left corner (x0, z0) relative to the
    /// apex, in a wedge of full angle `theta_w` (radians).
    pub fn new(x0: f64, z0: f64, h: f64, nx: usize, nz: usize, theta_w: f64, l_y: f64) -> Self {
        let mut volumes = Vec::with_capacity(nx * nz);
        for iz in 0..nz {
            for ix in 0..nx {
                let (xa, za) = (x0 + ix as f64 * h, z0 + iz as f64 * h);
                volumes.push(square_in_wedge_area(xa, za, h, theta_w) * l_y);
            }
        }
        Self {
            x0,
            z0,
            h,
            nx,
            nz,
            l_y,
            volumes,
        }
    }

    /// Grid covering the wedge of a scene from the exit plane to the cut radius r2' plus one
    /// diameter, bins of side d_p, symmetric about the axis.
    pub fn for_scene(scene: &crate::scene::HopperScene) -> Self {
        let g = &scene.geometry;
        let h = scene.particles.d_p;
        let top = scene.cut_radius() + h;
        let half = top * (0.5 * g.theta_w()).sin();
        let nx = (2.0 * half / h).ceil() as usize;
        let z0 = g.exit_z();
        let nz = ((top - z0) / h).ceil() as usize;
        Self::new(-0.5 * nx as f64 * h, z0, h, nx, nz, g.theta_w(), g.l_y)
    }

    fn ixz(&self, bin: usize) -> (usize, usize) {
        (bin % self.nx, bin / self.nx)
    }

    /// Position in units of squares from the grid's lower-left corner.
    fn grid_coordinates(&self, p: &PolarPoint) -> [f64; 2] {
        [(p.xz[0] - self.x0) / self.h, (p.xz[1] - self.z0) / self.h]
    }

    /// Column and row of the square holding `p`, with its grid coordinates; `None` off the
    /// grid.
    fn square_of(&self, p: &PolarPoint) -> Option<(usize, usize, [f64; 2])> {
        let f = self.grid_coordinates(p);
        let [fx, fz] = f;
        if fx < 0.0 || fz < 0.0 || fx >= self.nx as f64 || fz >= self.nz as f64 {
            return None;
        }
        Some((
            (fx as usize).min(self.nx - 1),
            (fz as usize).min(self.nz - 1),
            f,
        ))
    }

    /// The stencil of a point at grid coordinates `f` in square (ix, iz): bilinear between
    /// the four nearest square centres; along an axis where the neighbour is off the grid the
    /// value is held constant.
    fn stencil_in(
        &self,
        ix: usize,
        iz: usize,
        [fx, fz]: [f64; 2],
        out: &mut [StencilNode; MAX_STENCIL],
    ) -> usize {
        let axis = |f: f64, i: usize, n: usize| -> [(isize, f64); 2] {
            let t = f - (i as f64 + 0.5);
            let o: isize = if t >= 0.0 { 1 } else { -1 };
            let j = i as isize + o;
            if j < 0 || j as usize >= n {
                [(0, 1.0), (o, 0.0)]
            } else {
                [(0, 1.0 - t.abs()), (o, t.abs())]
            }
        };
        let ax = axis(fx, ix, self.nx);
        let az = axis(fz, iz, self.nz);
        let mut k = 0;
        for &(ox, wx) in &ax {
            for &(oz, wz) in &az {
                let w = wx * wz;
                if w == 0.0 {
                    continue;
                }
                let slot = ((oz + 1) * 3 + ox + 1) as usize;
                let node = ((iz as isize + oz) as usize) * self.nx + (ix as isize + ox) as usize;
                out[k] = StencilNode {
                    slot,
                    node,
                    weight: w,
                };
                k += 1;
            }
        }
        k
    }
}

impl Binning for GridBins {
    fn n_bins(&self) -> usize {
        self.nx * self.nz
    }
    fn locate(&self, p: &PolarPoint) -> Option<usize> {
        let (ix, iz, _) = self.square_of(p)?;
        Some(iz * self.nx + ix)
    }
    fn volume(&self, bin: usize) -> f64 {
        self.volumes[bin]
    }
    fn centre(&self, bin: usize) -> [f64; 2] {
        let (ix, iz) = self.ixz(bin);
        [
            self.x0 + (ix as f64 + 0.5) * self.h,
            self.z0 + (iz as f64 + 0.5) * self.h,
        ]
    }
    fn polar_centre(&self, bin: usize) -> [f64; 2] {
        let p = PolarPoint::from_xz(self.centre(bin));
        [p.r, p.theta()]
    }
    fn layout(&self) -> Layout {
        Layout::Grid {
            nx: self.nx,
            h: self.h,
        }
    }
    fn slots(&self) -> usize {
        9
    }
    fn slot_node(&self, bin: usize, slot: usize) -> Option<usize> {
        let (ix, iz) = self.ixz(bin);
        let (jx, jz) = (
            ix as isize + (slot % 3) as isize - 1,
            iz as isize + (slot / 3) as isize - 1,
        );
        (jx >= 0 && jz >= 0 && (jx as usize) < self.nx && (jz as usize) < self.nz)
            .then(|| jz as usize * self.nx + jx as usize)
    }
    // A stencil is the 2 x 2 square of nodes around the grain: slots at most one apart along
    // each axis.
    fn stencil_pair(&self, a: usize, b: usize) -> bool {
        (a % 3).abs_diff(b % 3) <= 1 && (a / 3).abs_diff(b / 3) <= 1
    }
    // Bilinear between the four nearest bin centres; along an axis where the neighbour is off
    // the grid the value is held constant.
    fn stencil(&self, bin: usize, p: &PolarPoint, out: &mut [StencilNode; MAX_STENCIL]) -> usize {
        let (ix, iz) = self.ixz(bin);
        self.stencil_in(ix, iz, self.grid_coordinates(p), out)
    }
    fn locate_stencil(
        &self,
        p: &PolarPoint,
        out: &mut [StencilNode; MAX_STENCIL],
    ) -> Option<(usize, usize)> {
        let (ix, iz, f) = self.square_of(p)?;
        Some((iz * self.nx + ix, self.stencil_in(ix, iz, f, out)))
    }
    fn crossings(&self, a: [f64; 2], b: [f64; 2], out: &mut Vec<f64>) {
        for (axis, o, n) in [(0, self.x0, self.nx), (1, self.z0, self.nz)] {
            let d = b[axis] - a[axis];
            if d == 0.0 {
                continue;
            }
            let (lo, hi) = (a[axis].min(b[axis]), a[axis].max(b[axis]));
            let j_lo = ((lo - o) / self.h).ceil().max(0.0) as usize;
            let j_hi = ((hi - o) / self.h).floor().min(n as f64);
            if j_hi < 0.0 {
                continue;
            }
            for j in j_lo..=j_hi as usize {
                let t = (o + j as f64 * self.h - a[axis]) / d;
                if t > 0.0 && t < 1.0 {
                    out.push(t);
                }
            }
        }
    }
}

/// Area of the square [x, x + h] x [z, z + h] inside the wedge |theta| <= theta_w / 2 with apex
/// at the origin (exact: the square clipped by the two wall half-planes, shoelace formula).
pub fn square_in_wedge_area(x: f64, z: f64, h: f64, theta_w: f64) -> f64 {
    let (s, c) = (0.5 * theta_w).sin_cos();
    let mut poly = vec![[x, z], [x + h, z], [x + h, z + h], [x, z + h]];
    // Inside the wall at +theta_w/2: x cos - z sin <= 0; at -theta_w/2: -x cos - z sin <= 0.
    for n in [[c, -s], [-c, -s]] {
        poly = clip_half_plane(&poly, n);
        if poly.is_empty() {
            return 0.0;
        }
    }
    let m = poly.len();
    0.5 * (0..m)
        .map(|i| {
            let (p, q) = (poly[i], poly[(i + 1) % m]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum::<f64>()
        .abs()
}

/// Sutherland-Hodgman: keeps the part of a convex polygon with n . p <= 0.
fn clip_half_plane(poly: &[[f64; 2]], n: [f64; 2]) -> Vec<[f64; 2]> {
    let f = |p: [f64; 2]| n[0] * p[0] + n[1] * p[1];
    let mut out = Vec::with_capacity(poly.len() + 2);
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        let (fp, fq) = (f(p), f(q));
        if fp <= 0.0 {
            out.push(p);
        }
        if (fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0) {
            let t = fp / (fp - fq);
            out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_volumes_sum_to_the_wedge_area() {
        // Wedge of 30 deg cut at z = 10 (all grid rows below): area z^2 tan(15 deg).
        let tw = 30f64.to_radians();
        let g = GridBins::new(-3.0, 0.0, 0.1, 60, 100, tw, 1.0);
        let total: f64 = (0..g.n_bins()).map(|b| g.volume(b)).sum();
        let exact = 100.0 * (0.5 * tw).tan();
        assert!((total / exact - 1.0).abs() < 1e-12, "{total} vs {exact}");
        // A bin straddling the axis far up is whole.
        let b = g.locate(&PolarPoint::from_xz([0.05, 9.0])).unwrap();
        assert!((g.volume(b) - 0.01).abs() < 1e-15);
    }

    #[test]
    fn annular_volume_is_the_sector_volume() {
        let bins = RadialBins::from_exit(1.5, 11.5, 0.1, 0.5, 1.0);
        let sum: f64 = (0..bins.n).map(|b| bins.volume(b)).sum();
        assert!((sum - 0.5 * (11.5f64.powi(2) - 1.5f64.powi(2)) * 0.5).abs() < 1e-9);
        assert_eq!(bins.n, 100);
    }

    #[test]
    fn radial_crossings_hit_the_edges() {
        let bins = RadialBins::from_exit(1.0, 2.0, 0.1, 0.5, 1.0);
        let mut t = Vec::new();
        bins.crossings([0.0, 1.05], [0.0, 1.35], &mut t);
        t.sort_by(f64::total_cmp);
        let want = [0.05 / 0.3, 0.15 / 0.3, 0.25 / 0.3];
        assert_eq!(t.len(), 3);
        for (a, b) in t.iter().zip(want) {
            assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn stencil_weights_interpolate_linearly() {
        let bins = RadialBins::from_exit(1.0, 2.0, 0.1, 0.5, 1.0);
        let p = PolarPoint::from_xz([0.0, 1.17]);
        let b = bins.locate(&p).unwrap();
        let mut st = [StencilNode::default(); MAX_STENCIL];
        let k = bins.stencil(b, &p, &mut st);
        // Interpolating f(r) = r through the nodes must give r back.
        let v: f64 = st[..k]
            .iter()
            .map(|s| s.weight * bins.r_centre(s.node))
            .sum();
        assert!((v - 1.17).abs() < 1e-12);
        let g = GridBins::new(-1.0, 0.0, 0.1, 20, 20, 1.0, 1.0);
        let p = PolarPoint::from_xz([0.123, 1.071]);
        let b = g.locate(&p).unwrap();
        let k = g.stencil(b, &p, &mut st);
        let (x, z) = st[..k].iter().fold((0.0, 0.0), |(x, z), s| {
            let c = g.centre(s.node);
            (x + s.weight * c[0], z + s.weight * c[1])
        });
        assert!((x - 0.123).abs() < 1e-12 && (z - 1.071).abs() < 1e-12);
        for s in &st[..k] {
            assert_eq!(g.slot_node(b, s.slot), Some(s.node));
        }
    }

    #[test]
    fn the_nodes_of_every_stencil_are_stencil_pairs() {
        fn check<B: Binning>(bins: &B, points: impl Iterator<Item = [f64; 2]>) {
            let mut st = [StencilNode::default(); MAX_STENCIL];
            for xz in points {
                let p = PolarPoint::from_xz(xz);
                let Some(b) = bins.locate(&p) else { continue };
                let k = bins.stencil(b, &p, &mut st);
                for a in &st[..k] {
                    for c in &st[..k] {
                        assert!(bins.stencil_pair(a.slot, c.slot), "{xz:?}: {a:?} {c:?}");
                    }
                }
            }
        }
        let grid = |i: usize| [-1.0 + 0.013 * (i % 160) as f64, 0.01 * (i / 160) as f64];
        check(
            &GridBins::new(-1.0, 0.0, 0.1, 20, 20, 1.0, 1.0),
            (0..32000).map(grid),
        );
        let radial = RadialBins::from_exit(1.0, 2.0, 0.1, 0.5, 1.0);
        check(&radial, (0..2000).map(|i| [0.0, 0.9 + 0.0006 * i as f64]));
    }

    #[test]
    fn a_grids_square_and_stencil_at_once_are_its_locate_and_stencil() {
        let grid = GridBins::new(-1.0, 0.0, 0.1, 20, 20, 1.0, 1.0);
        let (mut apart, mut at_once) = (
            [StencilNode::default(); MAX_STENCIL],
            [StencilNode::default(); MAX_STENCIL],
        );
        let mut inside = 0;
        // Off the grid on every side, on its edges and on square centres too.
        for i in 0..48_000 {
            let xz = [
                -1.05 + 0.0131 * (i % 170) as f64,
                -0.05 + 0.0075 * (i / 170) as f64,
            ];
            let p = PolarPoint::from_xz(xz);
            let both = grid.locate_stencil(&p, &mut at_once);
            let Some(b) = grid.locate(&p) else {
                assert_eq!(both, None, "{xz:?}");
                continue;
            };
            inside += 1;
            let k = grid.stencil(b, &p, &mut apart);
            assert_eq!(both, Some((b, k)), "{xz:?}");
            assert_eq!(at_once[..k], apart[..k], "{xz:?}");
        }
        assert!(inside > 20_000 && inside < 48_000, "{inside}");
    }
}
