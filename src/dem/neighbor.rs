//! Neighbour search: a cell grid (cell size = largest diameter + skin, so +-10 %
//! polydispersity costs nothing extra) builds a Verlet list of every pair closer than
//! `R_i + R_j + skin`; the list is reused until some particle has moved more than skin / 2
//! since the build. Each rebuild also sorts the particles by cell (memory locality) and carries
//! the tangential history of touching pairs over to the new list, keyed by particle ids.
//!
//! The list is a half list (pair i-j is stored once, under the lower index i) with its
//! transpose (the entries in which a particle is the second partner), both in a fixed order
//! (cell order, then index), so that force sums do not depend on the thread count.
//!
//! Inside the Verlet list, a near list holds the entries closer than `R_i + R_j + near_skin`
//! (a quarter of the skin), refreshed from the Verlet list, without the cell grid, once some
//! particle has moved more than near_skin / 2 since the refresh. Only its entries can touch
//! until then, so the force pass scans them alone: in the settled bed of `bench dem
//! --from-dump` 3.3 of a grain's 4.6 entries. It keeps the Verlet list's order and every touching pair, so the
//! force sums, and the trajectory, are the same bits as a scan of the whole list.

use rayon::prelude::*;

use super::error::DemError;
use super::state::Particles;

/// Most particles per block of the force pass.
pub const BLOCK_MAX: usize = 2048;

/// Skin of the near list as a fraction of the Verlet skin.
pub const NEAR_SKIN_FRACTION: f64 = 0.25;

/// Particles per block of the force pass for `n` particles. Pairs within a block are summed at
/// once; pairs across blocks go through the transposed list, a second pass that took about a
/// fifth of a step in a settled bed with blocks of 256, so blocks are made as large as
/// [`BLOCK_MAX`] allows, in an even number (two cores get equal shares): 3 923 grains make two
/// blocks of 1 962. The size depends on `n` only, never on the thread count, so neither do the
/// results.
pub fn block_size(n: usize) -> usize {
    let blocks = 2 * n.div_ceil(2 * BLOCK_MAX).max(1);
    n.div_ceil(blocks).max(1)
}

/// The simulation box: bounds (cm) and which axes are periodic. A non-periodic axis only sets
/// the cell grid; particles beyond it are clamped into the edge cells, particles far beyond it
/// (more than [`Domain::ESCAPE_MARGIN`] box lengths) are reported as escaped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Domain {
    /// Lower corner (cm).
    pub lo: [f64; 3],
    /// Upper corner (cm).
    pub hi: [f64; 3],
    /// Periodic axes.
    pub periodic: [bool; 3],
}

impl Domain {
    /// How far (in box lengths) outside a non-periodic bound a particle may be before it counts
    /// as escaped.
    pub const ESCAPE_MARGIN: f64 = 1.0;

    /// Period of each axis (cm), 0 for a non-periodic axis.
    pub fn periods(&self) -> [f64; 3] {
        std::array::from_fn(|k| {
            if self.periodic[k] {
                self.hi[k] - self.lo[k]
            } else {
                0.0
            }
        })
    }

    /// Applies the minimum-image convention to a separation vector.
    #[inline(always)]
    pub fn min_image(period: &[f64; 3], d: &mut [f64; 3]) {
        let code = Self::image_code(period, d);
        if code != NO_SHIFT {
            let s = Self::image_shifts(period)[code as usize];
            for k in 0..3 {
                d[k] += s[k];
            }
        }
    }

    /// The periodic image of a separation vector as a code: `9 (s_x + 1) + 3 (s_y + 1) +
    /// (s_z + 1)`, the vector being shifted by `s_k` periods (`s_k` in -1, 0, 1);
    /// [`NO_SHIFT`] for none.
    #[inline(always)]
    pub fn image_code(period: &[f64; 3], d: &[f64; 3]) -> u8 {
        let mut code = 0u8;
        for k in 0..3 {
            let l = period[k];
            let s = if l > 0.0 && d[k] > 0.5 * l {
                0
            } else if l > 0.0 && d[k] < -0.5 * l {
                2
            } else {
                1
            };
            code = 3 * code + s;
        }
        code
    }

    /// The shift vectors (cm) of the image codes of [`Self::image_code`]. Adding `-l` is
    /// exactly subtracting `l`, so a shifted separation is bitwise the minimum image.
    pub fn image_shifts(period: &[f64; 3]) -> [[f64; 3]; 27] {
        std::array::from_fn(|code| {
            let digits = [code / 9, (code / 3) % 3, code % 3];
            std::array::from_fn(|k| match digits[k] {
                0 => -period[k],
                2 => period[k],
                _ => 0.0,
            })
        })
    }
}

/// The image code of an unshifted separation.
pub const NO_SHIFT: u8 = 13;

/// A Verlet neighbour list in compressed-row form, with the pair history beside it.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NeighborList {
    /// Entries of particle i are `offsets[i]..offsets[i + 1]`.
    pub offsets: Vec<usize>,
    /// Neighbour indices.
    pub neigh: Vec<u32>,
    /// Periodic image of each entry ([`Domain::image_code`] of `x_i - x_j`), fixed from the
    /// build: while no grain has moved skin / 2, a pair within reach cannot change image
    /// (periods are at least twice the cutoff).
    pub image: Vec<u8>,
    /// Tangential shear displacement of each entry seen from its owner (cm); empty when the
    /// contact law has no history.
    pub history: Vec<[f64; 3]>,
    /// Positions at the build, for the skin check.
    pub pos_at_build: Vec<[f64; 3]>,
    /// Particles per block of the force pass ([`block_size`] of the count at the build).
    pub block: usize,
    /// Entries in which particle j is the second partner and the owner is in another
    /// block: `rev_entry[rev_offsets[j]..rev_offsets[j + 1]]`, ascending.
    pub rev_offsets: Vec<usize>,
    /// Entry indices of the transpose.
    pub rev_entry: Vec<u32>,
    /// Verlet skin (cm).
    pub skin: f64,
    /// Entries that can touch before the next refresh of the near list, per owner:
    /// `near_entry[near_offsets[i]..near_offsets[i + 1]]`, ascending entry indices. Empty
    /// until [`NeighborList::refresh_near`].
    pub near_offsets: Vec<usize>,
    /// Entry indices of the near list.
    pub near_entry: Vec<u32>,
    /// The partner (`neigh`) and image code (`image`) of each near-list entry, beside it so
    /// that the force pass reads the near list in one sweep rather than through the entry
    /// index ([`NeighborList::index_near`]); made again from the list, not saved.
    #[serde(skip)]
    pub near_partner: Vec<(u32, u8)>,
    /// Positions at the last refresh of the near list, for its skin check.
    pub pos_at_near: Vec<[f64; 3]>,
    /// Skin of the near list (cm).
    pub near_skin: f64,
}

/// One chunk of a new list: entry counts per particle, neighbours, images, history.
type ChunkList = (Vec<usize>, Vec<u32>, Vec<u8>, Vec<[f64; 3]>);

/// Per-axis cell layout.
#[derive(Debug, Clone, Copy)]
struct Axis {
    lo: f64,
    width: f64,
    n: usize,
    periodic: bool,
}

impl Axis {
    #[inline]
    fn cell(&self, x: f64) -> usize {
        let c = ((x - self.lo) / self.width).floor();
        if c <= 0.0 {
            0
        } else {
            (c as usize).min(self.n - 1)
        }
    }

    /// Neighbouring cell indices of `c`, the cell of coordinate `x`, each once (a periodic
    /// axis of one or two cells would otherwise visit a cell twice), with the gap along this
    /// axis from `x` to each: 0 for `c`, else the distance to the face of `c` towards it (the
    /// smaller one where both neighbours are one cell), which no grain of that cell, or of its
    /// periodic image, is nearer than.
    fn around(&self, c: usize, x: f64) -> ([usize; 3], [f64; 3], usize) {
        let mut out = [0; 3];
        let mut gaps = [0.0f64; 3];
        let mut len = 0;
        let face_below = self.lo + c as f64 * self.width;
        for off in [-1i64, 0, 1] {
            let mut k = c as i64 + off;
            if self.periodic {
                k = k.rem_euclid(self.n as i64);
            } else if k < 0 || k >= self.n as i64 {
                continue;
            }
            let k = k as usize;
            let gap = match off {
                -1 => (x - face_below).max(0.0),
                1 => (face_below + self.width - x).max(0.0),
                _ => 0.0,
            };
            match out[..len].iter().position(|&o| o == k) {
                Some(at) => gaps[at] = gaps[at].min(gap),
                None => {
                    out[len] = k;
                    gaps[len] = gap;
                    len += 1;
                }
            }
        }
        (out, gaps, len)
    }
}

impl NeighborList {
    /// The shear history of the pair of particles `a` and `b` seen from `a` (cm): the entry's
    /// as it is when `a` owns it, negated when `b` does, and +0 when they are no entry or
    /// their history is zero (so -0 too).
    fn history_seen_from(&self, a: usize, b: usize) -> [f64; 3] {
        let (owner, partner) = (a.min(b), a.max(b));
        let entries = self.offsets[owner]..self.offsets[owner + 1];
        let h = entries
            .clone()
            .zip(&self.neigh[entries])
            .find(|&(_, &j)| j as usize == partner)
            .map_or([0.0; 3], |(k, _)| self.history[k]);
        if h == [0.0; 3] {
            [0.0; 3]
        } else if a < b {
            h
        } else {
            [-h[0], -h[1], -h[2]]
        }
    }

    /// True once some particle has moved more than half the skin since the build.
    pub fn needs_rebuild(&self, max_disp_sq: f64) -> bool {
        max_disp_sq > 0.25 * self.skin * self.skin
    }

    /// Number of list entries (pairs within cutoff + skin).
    pub fn entries(&self) -> usize {
        self.neigh.len()
    }

    /// True once some particle has moved more than half the near skin since the near list
    /// was refreshed.
    pub fn needs_near_refresh(&self, max_disp_sq: f64) -> bool {
        max_disp_sq > 0.25 * self.near_skin * self.near_skin
    }

    /// Rebuilds the near list from the whole list at positions `pos` (those of the particles
    /// in the list's order) with skin `near_skin` (cm, at most the Verlet skin), and clears
    /// the history of every entry left out: such a pair is apart by more than `near_skin`,
    /// so it does not touch now and cannot before the next refresh.
    pub fn refresh_near(
        &mut self,
        pos: &[[f64; 3]],
        radius: &[f64],
        period: &[f64; 3],
        near_skin: f64,
    ) {
        let n = self.offsets.len().saturating_sub(1);
        let shifts = Domain::image_shifts(period);
        let (offsets, neigh, image) = (&self.offsets, &self.neigh, &self.image);
        let chunk = 256;
        let parts: Vec<(Vec<usize>, Vec<u32>)> = (0..n.div_ceil(chunk))
            .into_par_iter()
            .map(|b| {
                let range = b * chunk..((b + 1) * chunk).min(n);
                let mut counts = Vec::with_capacity(range.len());
                let mut kept = Vec::new();
                for i in range {
                    let before = kept.len();
                    let (xi, ri) = (pos[i], radius[i]);
                    for k in offsets[i]..offsets[i + 1] {
                        let j = neigh[k] as usize;
                        let xj = pos[j];
                        let mut d = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
                        if image[k] != NO_SHIFT {
                            let s = shifts[image[k] as usize];
                            for a in 0..3 {
                                d[a] += s[a];
                            }
                        }
                        let cut = ri + radius[j] + near_skin;
                        if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut {
                            kept.push(k as u32);
                        }
                    }
                    counts.push(kept.len() - before);
                }
                (counts, kept)
            })
            .collect();
        self.near_offsets.clear();
        self.near_offsets.reserve(n + 1);
        self.near_offsets.push(0);
        self.near_entry.clear();
        for (counts, kept) in parts {
            for c in counts {
                let last = self.near_offsets.last().copied().unwrap_or(0);
                self.near_offsets.push(last + c);
            }
            self.near_entry.extend_from_slice(&kept);
        }
        if !self.history.is_empty() {
            let mut kept = self.near_entry.iter().peekable();
            for (k, h) in self.history.iter_mut().enumerate() {
                if kept.peek().is_some_and(|&&e| e as usize == k) {
                    kept.next();
                } else {
                    *h = [0.0; 3];
                }
            }
        }
        self.index_near();
        self.pos_at_near.clear();
        self.pos_at_near.extend_from_slice(&pos[..n]);
        self.near_skin = near_skin;
    }

    /// Fills [`Self::near_partner`] from the near list's entries.
    pub fn index_near(&mut self) {
        let (neigh, image) = (&self.neigh, &self.image);
        self.near_partner.clear();
        self.near_partner.extend(
            self.near_entry
                .iter()
                .map(|&k| (neigh[k as usize], image[k as usize])),
        );
    }

    /// The list restricted to the particles with `keep[i]` true, re-indexed as
    /// [`Particles::retain`] re-indexes them (used to carry history through deletions).
    pub fn retain(&self, keep: &[bool]) -> Self {
        let mut new_index = vec![u32::MAX; keep.len()];
        let mut next = 0u32;
        for (i, &k) in keep.iter().enumerate() {
            if k {
                new_index[i] = next;
                next += 1;
            }
        }
        let kept = next as usize;
        let mut out = Self {
            offsets: Vec::with_capacity(kept + 1),
            neigh: Vec::with_capacity(self.neigh.len()),
            image: Vec::with_capacity(self.image.len()),
            history: Vec::with_capacity(self.history.len()),
            pos_at_build: Vec::with_capacity(kept),
            skin: self.skin,
            ..Default::default()
        };
        out.offsets.push(0);
        for (i, &k) in keep.iter().enumerate() {
            if !k {
                continue;
            }
            for e in self.offsets[i]..self.offsets[i + 1] {
                let j = new_index[self.neigh[e] as usize];
                if j != u32::MAX {
                    out.neigh.push(j);
                    out.image.push(self.image[e]);
                    if !self.history.is_empty() {
                        out.history.push(self.history[e]);
                    }
                }
            }
            out.offsets.push(out.neigh.len());
            out.pos_at_build.push(self.pos_at_build[i]);
        }
        out
    }

    /// Wraps periodic coordinates, sorts `p` by cell and builds the list. `old` is the list of
    /// `p` in its current order; the history of its touching pairs is carried over.
    pub fn build(
        p: &mut Particles,
        domain: &Domain,
        skin: f64,
        with_history: bool,
        old: Option<&NeighborList>,
        step: u64,
    ) -> Result<Self, DemError> {
        let n = p.len();
        let period = domain.periods();
        for i in 0..n {
            let x = &mut p.pos[i];
            for k in 0..3 {
                let len = domain.hi[k] - domain.lo[k];
                if !x[k].is_finite()
                    || (!domain.periodic[k]
                        && (x[k] < domain.lo[k] - Domain::ESCAPE_MARGIN * len
                            || x[k] > domain.hi[k] + Domain::ESCAPE_MARGIN * len))
                {
                    return Err(DemError::Escaped {
                        step,
                        id: p.id[i],
                        pos: *x,
                    });
                }
                if period[k] > 0.0 {
                    x[k] = domain.lo[k] + (x[k] - domain.lo[k]).rem_euclid(period[k]);
                }
            }
        }
        let max_radius = p.max_radius();
        let cut_cell = 2.0 * max_radius + skin;
        let axes: [Axis; 3] = std::array::from_fn(|k| {
            let len = domain.hi[k] - domain.lo[k];
            let ncell = ((len / cut_cell).floor() as usize).clamp(1, 1 << 20);
            Axis {
                lo: domain.lo[k],
                width: len / ncell as f64,
                n: ncell,
                periodic: domain.periodic[k],
            }
        });
        for (k, &l) in period.iter().enumerate() {
            if l > 0.0 && l < 2.0 * cut_cell {
                return Err(DemError::Invalid(format!(
                    "periodic length {l} cm along axis {k} is below twice the neighbour cutoff \
                     {cut_cell} cm (largest diameter + skin): the minimum image is ambiguous"
                )));
            }
        }
        let ncells = axes[0].n * axes[1].n * axes[2].n;
        let cell_of = |x: &[f64; 3]| -> usize {
            (axes[0].cell(x[0]) * axes[1].n + axes[1].cell(x[1])) * axes[2].n + axes[2].cell(x[2])
        };
        // Stable counting sort by cell: deterministic order.
        let cells: Vec<usize> = p.pos.iter().map(cell_of).collect();
        let mut start = vec![0usize; ncells + 1];
        for &c in &cells {
            start[c + 1] += 1;
        }
        for c in 0..ncells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut order = vec![0usize; n];
        for (i, &c) in cells.iter().enumerate() {
            order[fill[c]] = i;
            fill[c] += 1;
        }
        // The old list, if it is of these particles and keeps histories: a new pair takes
        // the history of the same two particles there, found through `order` (new index to
        // old).
        let carried =
            old.filter(|o| with_history && !o.history.is_empty() && o.offsets.len() == n + 1);
        p.permute(&order);

        let pos = &p.pos;
        let radius = &p.radius;
        let shifts = Domain::image_shifts(&period);
        let chunk = 256;
        let parts: Vec<ChunkList> = (0..n.div_ceil(chunk))
            .into_par_iter()
            .map(|b| {
                let range = b * chunk..((b + 1) * chunk).min(n);
                let mut counts = Vec::with_capacity(range.len());
                let mut neigh = Vec::new();
                let mut image = Vec::new();
                let mut hist = Vec::new();
                for i in range {
                    let before = neigh.len();
                    let xi = pos[i];
                    let ri = radius[i];
                    let own = [0, 1, 2].map(|k| axes[k].cell(xi[k]));
                    let own_cell = (own[0] * axes[1].n + own[1]) * axes[2].n + own[2];
                    let (ax, gx, nx) = axes[0].around(own[0], xi[0]);
                    let (ay, gy, ny) = axes[1].around(own[1], xi[1]);
                    let (az, gz, nz) = axes[2].around(own[2], xi[2]);
                    // A cell whose box is farther from i than any partner's cut can hold no
                    // entry of i (the margin covers the rounding of the cell assignment).
                    let reach = (ri + max_radius + skin) * (1.0 + 1e-9);
                    let reach_sq = reach * reach;
                    for (&cx, &gx) in ax[..nx].iter().zip(&gx) {
                        let gap_x = gx * gx;
                        for (&cy, &gy) in ay[..ny].iter().zip(&gy) {
                            let gap_xy = gap_x + gy * gy;
                            if gap_xy > reach_sq {
                                continue;
                            }
                            for (&cz, &gz) in az[..nz].iter().zip(&gz) {
                                if gap_xy + gz * gz > reach_sq {
                                    continue;
                                }
                                let c = (cx * axes[1].n + cy) * axes[2].n + cz;
                                // The grains are in cell order, so a cell before i's holds
                                // only grains before i, and i's own the ones after it from
                                // i + 1: the half list's partners j > i, in the same order
                                // as a test of every grain of the cells.
                                let first = match c.cmp(&own_cell) {
                                    std::cmp::Ordering::Less => continue,
                                    std::cmp::Ordering::Equal => i + 1,
                                    std::cmp::Ordering::Greater => start[c],
                                };
                                for j in first..start[c + 1] {
                                    let mut d =
                                        [xi[0] - pos[j][0], xi[1] - pos[j][1], xi[2] - pos[j][2]];
                                    let code = Domain::image_code(&period, &d);
                                    if code != NO_SHIFT {
                                        let s = shifts[code as usize];
                                        for k in 0..3 {
                                            d[k] += s[k];
                                        }
                                    }
                                    let cut = ri + radius[j] + skin;
                                    if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut {
                                        neigh.push(j as u32);
                                        image.push(code);
                                    }
                                }
                            }
                        }
                    }
                    if with_history {
                        for &j in &neigh[before..] {
                            let h = carried.map_or([0.0; 3], |o| {
                                o.history_seen_from(order[i], order[j as usize])
                            });
                            hist.push(h);
                        }
                    }
                    counts.push(neigh.len() - before);
                }
                (counts, neigh, image, hist)
            })
            .collect();
        let total: usize = parts.iter().map(|p| p.1.len()).sum();
        let mut offsets = Vec::with_capacity(n + 1);
        let mut neigh = Vec::with_capacity(total);
        let mut image = Vec::with_capacity(total);
        let mut history = Vec::with_capacity(if with_history { total } else { 0 });
        offsets.push(0);
        for (counts, nb, im, h) in parts {
            for c in counts {
                offsets.push(offsets.last().copied().unwrap_or(0) + c);
            }
            neigh.extend_from_slice(&nb);
            image.extend_from_slice(&im);
            history.extend_from_slice(&h);
        }
        // Only cross-block entries are transposed (see [`block_size`]).
        let block = block_size(n);
        // Partners come after their owner (j > i), so an entry crosses blocks when its
        // partner is at or beyond the end of the owner's block.
        let (offsets_ref, neigh_ref) = (&offsets, &neigh);
        let cross_entries = |i: usize| {
            let end = (i / block + 1) * block;
            (offsets_ref[i]..offsets_ref[i + 1]).filter(move |&k| neigh_ref[k] as usize >= end)
        };
        let mut rev_offsets = vec![0usize; n + 1];
        for i in 0..n {
            for k in cross_entries(i) {
                rev_offsets[neigh[k] as usize + 1] += 1;
            }
        }
        for j in 0..n {
            rev_offsets[j + 1] += rev_offsets[j];
        }
        let mut fill = rev_offsets.clone();
        let mut rev_entry = vec![0u32; rev_offsets[n]];
        for i in 0..n {
            for k in cross_entries(i) {
                let j = neigh[k] as usize;
                rev_entry[fill[j]] = k as u32;
                fill[j] += 1;
            }
        }
        Ok(Self {
            offsets,
            neigh,
            image,
            history,
            pos_at_build: p.pos.clone(),
            skin,
            block,
            rev_offsets,
            rev_entry,
            ..Default::default()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn domain() -> Domain {
        Domain {
            lo: [0.0, 0.0, 0.0],
            hi: [1.0, 0.5, 1.0],
            periodic: [false, true, false],
        }
    }

    #[test]
    fn a_pair_carries_its_history_seen_from_either_particle_and_a_zero_one_as_plus_zero() {
        let list = NeighborList {
            offsets: vec![0, 2, 3, 3],
            neigh: vec![1, 2, 2],
            history: vec![[1.0, -2.0, 0.5], [-0.0, 0.0, -0.0], [0.0; 3]],
            ..Default::default()
        };
        assert_eq!(list.history_seen_from(0, 1), [1.0, -2.0, 0.5]);
        assert_eq!(list.history_seen_from(1, 0), [-1.0, 2.0, -0.5]);
        for (a, b) in [(0, 2), (2, 0), (1, 2), (2, 1)] {
            let h = list.history_seen_from(a, b);
            assert!(h.iter().all(|x| x.to_bits() == 0), "({a}, {b}): {h:?}");
        }
    }

    #[test]
    fn finds_exactly_the_pairs_within_cutoff_including_across_the_period() {
        pairs_within_cutoff_are_found(&domain(), 0.0);
    }

    /// The cells a build skips (farther than any cut, or before a grain's own) skip no pair:
    /// on a periodic axis of two cells, whose two neighbours of a cell are one cell, and with
    /// grains beyond the non-periodic bounds, clamped into the edge cells.
    #[test]
    fn finds_exactly_the_pairs_on_a_two_cell_period_and_beyond_the_bounds() {
        let d = Domain {
            hi: [1.0, 0.27, 1.0],
            ..domain()
        };
        pairs_within_cutoff_are_found(&d, 0.08);
    }

    /// 400 random grains of radius 0.045-0.055 in `d`, `out` beyond its x and z bounds at
    /// most: the list holds exactly the pairs within the cut.
    fn pairs_within_cutoff_are_found(d: &Domain, out: f64) {
        let mut p = Particles::default();
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let len: [f64; 3] = std::array::from_fn(|k| d.hi[k] - d.lo[k]);
        for k in 0..400 {
            let r = 0.045 + 0.01 * rnd();
            let across = |u: f64, k: usize| d.lo[k] - out + (len[k] + 2.0 * out) * u;
            let x = [across(rnd(), 0), d.lo[1] + len[1] * rnd(), across(rnd(), 2)];
            p.push_sphere(k + 1, x, r, 2.5);
        }
        let list = NeighborList::build(&mut p, d, 0.02, false, None, 0).unwrap();
        let period = d.periods();
        for i in 0..p.len() {
            let mut expect: Vec<u32> = (0..p.len())
                .filter(|&j| {
                    if j <= i {
                        return false;
                    }
                    let mut dd: [f64; 3] = std::array::from_fn(|k| p.pos[i][k] - p.pos[j][k]);
                    Domain::min_image(&period, &mut dd);
                    let cut = p.radius[i] + p.radius[j] + 0.02;
                    dd.iter().map(|x| x * x).sum::<f64>() < cut * cut
                })
                .map(|j| j as u32)
                .collect();
            let mut got = list.neigh[list.offsets[i]..list.offsets[i + 1]].to_vec();
            expect.sort();
            got.sort();
            assert_eq!(got, expect, "particle {i}");
        }
    }

    #[test]
    fn history_follows_ids_through_a_rebuild() {
        let mut p = Particles::default();
        p.push_sphere(7, [0.5, 0.1, 0.5], 0.05, 2.5);
        p.push_sphere(3, [0.5, 0.1, 0.59], 0.05, 2.5);
        p.push_sphere(9, [0.1, 0.3, 0.1], 0.05, 2.5);
        let d = domain();
        let mut list = NeighborList::build(&mut p, &d, 0.02, true, None, 0).unwrap();
        *pair_history(&mut list, &p, 7, 3).unwrap() = [1.0, 2.0, 3.0];
        let owner = |p: &Particles| {
            let a = p.id.iter().position(|&i| i == 7).unwrap();
            let b = p.id.iter().position(|&i| i == 3).unwrap();
            if a < b { 7 } else { 3 }
        };
        let owner_before = owner(&p);
        for x in &mut p.pos {
            x[1] += 0.4; // the pair moves across the period together; the contact stays
        }
        let mut new = NeighborList::build(&mut p, &d, 0.02, true, Some(&list), 1).unwrap();
        let i7 = p.id.iter().position(|&i| i == 7).unwrap();
        assert!((p.pos[i7][1] - 0.0).abs() < 1e-12, "{:?}", p.pos[i7]);
        let h = *pair_history(&mut new, &p, 7, 3).unwrap();
        // Stored from the side of the lower index: negated when the owner changed.
        let sign = if owner(&p) == owner_before { 1.0 } else { -1.0 };
        assert_eq!(h, [sign, 2.0 * sign, 3.0 * sign]);
    }

    /// The history entry of the pair (id_a, id_b), whichever particle owns it.
    fn pair_history<'a>(
        list: &'a mut NeighborList,
        p: &Particles,
        id_a: u64,
        id_b: u64,
    ) -> Option<&'a mut [f64; 3]> {
        let a = p.id.iter().position(|&i| i == id_a)?;
        let b = p.id.iter().position(|&i| i == id_b)?;
        let (lo, hi) = (a.min(b), a.max(b));
        let k = (list.offsets[lo]..list.offsets[lo + 1]).find(|&k| list.neigh[k] as usize == hi)?;
        list.history.get_mut(k)
    }
}
