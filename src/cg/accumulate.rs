//! One-pass, mergeable accumulation of per-bin sums over the frames of a window, and the
//! fields they give (paper Eqs. 21-24).
//!
//! Memory is one fixed block of sums per bin, whatever the number of frames. Two accumulators
//! over disjoint frame sets merge by adding their sums, so frames can be processed in parallel
//! (one accumulator per thread, [`accumulate_par`]) or streamed from a reader.
//!
//! Streaming stress in one pass: Eq. 23 needs the mean velocity v(r_i) interpolated to each
//! particle, which is only known at the end of the window. With v(r_i) = sum_k w_k(r_i) V_k
//! over the nodes k of the particle's stencil,
//! sum_i m_i C_i C_i = sum m v v - sum_k (S1_k V_k + V_k S1_k) + sum_kl S2_kl V_k V_l,
//! with S1_k = sum_i m_i w_k v_i and S2_kl = sum_i m_i w_k w_l accumulated per bin, S1 per
//! stencil slot and S2 per unordered pair of slots that share a stencil. The result is exactly
//! Eq. 23 with the window's time-averaged mean field (not each frame's noisy one), at the cost
//! of a few sums per bin. Only the stress components the fields use are summed (rr,
//! theta theta, yy and the symmetric r theta part).

use std::collections::HashMap;

use rayon::prelude::*;

use super::CgError;
use super::bins::{Binning, MAX_SLOTS, MAX_STENCIL, StencilNode};
use super::fields::{CgFields, DeriveOptions};
use super::options::{CgOptions, FrameRef, StressSource};
use super::polar::{PlaneComponents, PolarPoint, RR, RT, TT, YY};
use super::prepared::{PolarParticle, PolarParticles, PreparedFrame};
use crate::frame::{ContactFrame, ParticleFrame};

// Offsets in a bin's block of sums. The tensors keep the plane components of the stress
// (rr, theta theta, yy, symmetric r theta: `PlaneComponents`), and the products of stencil
// weights w_k w_l one per unordered pair of slots that can share a stencil.
const COUNT: usize = 0;
const VOL: usize = 1;
const MASS: usize = 2;
const VEL: usize = 3; // 3: sum v (number-weighted, Eq. 22)
const MVV: usize = 6; // 4: sum m v v
const STRESS: usize = 10; // 4: sum F (x) r (shared by branch length) or the per-atom virials
const S1: usize = 14; // 3 per slot, then the pair sums

/// Each plane component with the polar velocity components (a, c) of its m v_a v_c.
const PLANE: [(usize, usize, usize); 4] = [(RR, 0, 0), (TT, 1, 1), (YY, 2, 2), (RT, 0, 1)];

/// `pair_index` entry of two slots that never share a stencil.
const NO_PAIR: u16 = u16::MAX;

/// `rows` entry of a bin that keeps no sums.
const NO_ROW: u32 = u32::MAX;

/// Per-bin sums over the frames of a window.
#[derive(Debug, Clone)]
pub struct Accumulator<B: Binning> {
    bins: B,
    options: CgOptions,
    slots: usize,
    /// Index among the pair sums of slots (k, l), at `k * slots + l` (symmetric), or
    /// [`NO_PAIR`].
    pair_index: Vec<u16>,
    /// The slot pairs (k <= l) of the pair sums, in their order.
    pairs: Vec<(usize, usize)>,
    stride: usize,
    /// Row of each bin's sums in `sums`, or [`NO_ROW`]: a bin wholly outside the wedge
    /// (volume 0, half the squares of a map) has no fields and keeps no sums, so a map's
    /// blocks take half the memory (and the page faults of first touching it).
    rows: Vec<u32>,
    sums: Vec<f64>,
    frames: u64,
    particles_seen: u64,
    particles_binned: u64,
}

/// `n` zeros, written rather than taken from the system's zeroed pages: every row of sums is
/// added to, and the first addition to a lazily zeroed page would fault twice (its read maps
/// the shared zero page, its write then copies it), once when the zeros are written.
fn zeroed(n: usize) -> Vec<f64> {
    let mut v = Vec::with_capacity(n);
    v.resize(n, 0.0);
    v
}

impl<B: Binning> Accumulator<B> {
    /// An empty accumulator over `bins`.
    pub fn new(bins: B, options: CgOptions) -> Self {
        let slots = bins.slots();
        assert!(
            slots <= MAX_SLOTS,
            "a binning with {slots} stencil slots; at most {MAX_SLOTS} are supported"
        );
        let mut pair_index = vec![NO_PAIR; slots * slots];
        let mut pairs = Vec::new();
        for k in 0..slots {
            for l in k..slots {
                if bins.stencil_pair(k, l) {
                    let at = u16::try_from(pairs.len()).expect("fewer than 65535 slot pairs");
                    pair_index[k * slots + l] = at;
                    pair_index[l * slots + k] = at;
                    pairs.push((k, l));
                }
            }
        }
        let stride = S1 + 3 * slots + pairs.len();
        let mut n_rows = 0;
        let rows: Vec<u32> = (0..bins.n_bins())
            .map(|b| {
                if bins.volume(b) > 0.0 {
                    n_rows += 1;
                    n_rows - 1
                } else {
                    NO_ROW
                }
            })
            .collect();
        let sums = zeroed(stride * n_rows as usize);
        Self {
            bins,
            options,
            slots,
            pair_index,
            pairs,
            stride,
            rows,
            sums,
            frames: 0,
            particles_seen: 0,
            particles_binned: 0,
        }
    }

    /// An accumulator with the same bins and options and no frame (its sums zeroed, not
    /// copied from an empty one).
    pub fn empty_like(&self) -> Self {
        Self {
            bins: self.bins.clone(),
            options: self.options.clone(),
            slots: self.slots,
            pair_index: self.pair_index.clone(),
            pairs: self.pairs.clone(),
            stride: self.stride,
            rows: self.rows.clone(),
            sums: zeroed(self.sums.len()),
            frames: 0,
            particles_seen: 0,
            particles_binned: 0,
        }
    }

    /// Where bin `b`'s sums start in `sums`; `None` for a bin that keeps none.
    fn offset(&self, b: usize) -> Option<usize> {
        let row = self.rows[b];
        (row != NO_ROW).then(|| row as usize * self.stride)
    }

    /// Empties it of frames, keeping its bins, options and memory.
    pub fn clear(&mut self) {
        self.sums.fill(0.0);
        self.frames = 0;
        self.particles_seen = 0;
        self.particles_binned = 0;
    }

    /// The bin layout.
    pub fn bins(&self) -> &B {
        &self.bins
    }

    /// The options.
    pub fn options(&self) -> &CgOptions {
        &self.options
    }

    /// Frames accumulated.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Particle-frames seen and, of those, the ones inside a bin.
    pub fn particle_frames(&self) -> (u64, u64) {
        (self.particles_seen, self.particles_binned)
    }

    /// Adds one frame. Particles are binned by their centre (Eq. 21 counts the whole volume of
    /// a particle in the bin of its centre). Needs `radius` and `vel` columns and either
    /// `mass` or `rho_p`. With [`StressSource::Contacts`], `contacts` must be the contact list
    /// of the same timestep; each contact's dyad F_ij (x) r_ij (F on i from j,
    /// r_ij = r_i - r_j) is split along the branch vector between the bins it crosses, in
    /// proportion to the length inside each, each part projected on the polar basis at the
    /// midpoint of its piece. This is the box-kernel limit of the Goldhirsch coarse-graining:
    /// the parts add up to the contact's full dyad, and the stress of any union of bins is the
    /// virial of the force chains that cross it, so a bin is not charged for a contact whose
    /// branch does not pass through it (as "half to each particle's bin" would do).
    pub fn add_frame(
        &mut self,
        particles: &ParticleFrame,
        contacts: Option<&ContactFrame>,
    ) -> Result<(), CgError> {
        let frame = FrameRef {
            particles,
            contacts,
        };
        self.add_prepared(&PreparedFrame::new(frame, &self.options)?)
    }

    /// [`add_frame`](Self::add_frame) with the particles already in polar form, as several
    /// binnings of one frame share them.
    pub fn add_prepared(&mut self, prepared: &PreparedFrame<'_>) -> Result<(), CgError> {
        if prepared.options != self.options {
            return Err(CgError::LayoutMismatch(
                "the frame was prepared with other coarse-graining options".into(),
            ));
        }
        let particles = prepared.frame.particles;
        let ts = particles.timestep;
        let contacts = match (&self.options.stress, prepared.frame.contacts) {
            (StressSource::Contacts, None) => {
                return Err(CgError::Contacts {
                    timestep: ts,
                    detail: "no contact list given, but the contact stress (Eq. 24) needs one"
                        .into(),
                });
            }
            (StressSource::Contacts, Some(c)) if c.timestep != ts => {
                return Err(CgError::Contacts {
                    timestep: ts,
                    detail: format!("contact list is of timestep {}", c.timestep),
                });
            }
            (StressSource::Contacts, Some(c)) => Some(c),
            _ => None,
        };
        let polar = &prepared.polar;
        let n = polar.len();
        let binned = self.add_particles(polar);
        if let Some(cf) = contacts {
            self.add_contacts(particles, cf)?;
        }
        self.frames += 1;
        self.particles_seen += n as u64;
        self.particles_binned += binned;
        Ok(())
    }

    /// The particle sums of one frame; returns how many particles went into a bin's sums.
    fn add_particles(&mut self, polar: &PolarParticles) -> u64 {
        let virial = polar.has_contact_virial;
        let mut stencil = [StencilNode::default(); MAX_STENCIL];
        let mut binned = 0;
        for p in &polar.particles {
            let Some((b, k)) = self.bins.locate_stencil(&p.point, &mut stencil) else {
                continue;
            };
            if let Some(at) = self.offset(b) {
                self.add_particle(at, p, virial, &stencil[..k]);
                binned += 1;
            }
        }
        binned
    }

    /// One particle's sums, in the bin whose sums start at `at`, with its stencil. The
    /// products are formed as in Eqs. 22-23 read left to right (m v_a v_c as (m v_a) v_c,
    /// m w_k w_l as (m w_k) w_l), with the common factors taken out of the loops.
    fn add_particle(
        &mut self,
        at: usize,
        p: &PolarParticle,
        virial: bool,
        stencil: &[StencilNode],
    ) {
        let slots = self.slots;
        let s = &mut self.sums[at..at + self.stride];
        let (head, rest) = s.split_at_mut(S1);
        let head: &mut [f64; S1] = head.try_into().expect("S1 sums before the stencil's");
        let (s1, s2) = rest.split_at_mut(3 * slots);
        let (m, v) = (p.mass, p.velocity);
        head[COUNT] += 1.0;
        head[VOL] += p.volume;
        head[MASS] += m;
        let mv = [m * v[0], m * v[1], m * v[2]];
        for a in 0..3 {
            head[VEL + a] += v[a];
        }
        for (q, a, c) in PLANE {
            head[MVV + q] += mv[a] * v[c];
        }
        for (i, na) in stencil.iter().enumerate() {
            let mw = m * na.weight;
            let s1_node = &mut s1[3 * na.slot..3 * na.slot + 3];
            for c in 0..3 {
                s1_node[c] += mw * v[c];
            }
            let pair_row = &self.pair_index[na.slot * slots..(na.slot + 1) * slots];
            for nb in &stencil[i..] {
                s2[pair_row[nb.slot] as usize] += mw * nb.weight;
            }
        }
        if virial {
            for (sum, w) in head[STRESS..STRESS + 4].iter_mut().zip(&p.contact_virial) {
                *sum += w;
            }
        }
    }

    fn add_contacts(
        &mut self,
        particles: &ParticleFrame,
        cf: &ContactFrame,
    ) -> Result<(), CgError> {
        // LAMMPS ids are dense (1..N with the holes of deleted grains): a direct table then,
        // a hash map for sparse ids.
        let max_id = particles.id.iter().copied().max().unwrap_or(0);
        let dense = max_id <= 4 * particles.id.len() as u64 + 1024;
        let mut table = Vec::new();
        let mut map = HashMap::new();
        if dense {
            table = vec![usize::MAX; max_id as usize + 1];
            for (k, &id) in particles.id.iter().enumerate() {
                table[id as usize] = k;
            }
        } else {
            map = particles
                .id
                .iter()
                .enumerate()
                .map(|(k, &id)| (id, k))
                .collect();
        }
        let lookup = |id: u64| -> Option<usize> {
            if dense {
                table.get(id as usize).copied().filter(|&k| k != usize::MAX)
            } else {
                map.get(&id).copied()
            }
        };
        let apex = self.options.apex;
        let mut ts = Vec::with_capacity(8);
        for c in &cf.contacts {
            let k = lookup(c.i).ok_or_else(|| CgError::Contacts {
                timestep: particles.timestep,
                detail: format!(
                    "contact ({}, {}) names atom {} absent from the frame",
                    c.i, c.j, c.i
                ),
            })?;
            let pi = particles.pos[k];
            // r_j = r_i - branch, the minimum image of j seen from i.
            let a = [pi[0] - c.branch[0] - apex.x, pi[2] - c.branch[2] - apex.z];
            let b = [pi[0] - apex.x, pi[2] - apex.z];
            ts.clear();
            ts.push(0.0);
            ts.push(1.0);
            self.bins.crossings(a, b, &mut ts);
            ts.sort_by(f64::total_cmp);
            for w in ts.windows(2) {
                let frac = w[1] - w[0];
                if frac <= 0.0 {
                    continue;
                }
                let tm = 0.5 * (w[0] + w[1]);
                let mid =
                    PolarPoint::from_xz([a[0] + tm * (b[0] - a[0]), a[1] + tm * (b[1] - a[1])]);
                if let Some(at) = self.bins.locate(&mid).and_then(|b| self.offset(b)) {
                    let d = mid.dyad(c.force, c.branch);
                    for (sum, x) in self.sums[at + STRESS..at + STRESS + 4].iter_mut().zip(d) {
                        *sum += frac * x;
                    }
                }
            }
        }
        Ok(())
    }

    /// Adds the sums of another accumulator over other frames (same layout and options).
    pub fn merge(&mut self, other: &Self) -> Result<(), CgError>
    where
        B: PartialEq,
    {
        if self.bins != other.bins || self.options != other.options {
            return Err(CgError::LayoutMismatch(
                "different bins or coarse-graining options".into(),
            ));
        }
        for (a, b) in self.sums.iter_mut().zip(&other.sums) {
            *a += b;
        }
        self.frames += other.frames;
        self.particles_seen += other.particles_seen;
        self.particles_binned += other.particles_binned;
        Ok(())
    }

    /// The time-averaged fields of the window: per bin, phi = sum V_p / (n_frames V)
    /// (Eq. 21: the paper's 1/N is the average over samples, not over particles), the
    /// number-averaged velocity (Eq. 22), the streaming stress with the window's mean velocity
    /// interpolated to each particle (Eq. 23), the contact stress (Eq. 24, or from per-atom
    /// stress) and their sum, all in polar components. Derived quantities (P, k, mu, shear rate,
    /// I) are filled by [`CgFields::derive`]. Bins with no particle have NaN velocities and
    /// stresses computed from whatever contacts crossed them.
    pub fn finish(&self) -> Result<CgFields, CgError> {
        if self.frames == 0 {
            return Err(CgError::NoFrames);
        }
        let nb = self.bins.n_bins();
        let nf = self.frames as f64;
        let stride = self.stride;
        let slots = self.slots;
        let no_sums = vec![0.0; stride];
        let sums_of = |b: usize| match self.offset(b) {
            Some(at) => &self.sums[at..at + stride],
            None => &no_sums[..],
        };
        let mean_v: Vec<[f64; 3]> = (0..nb)
            .map(|b| {
                let s = sums_of(b);
                let c = s[COUNT];
                if c > 0.0 {
                    [s[VEL] / c, s[VEL + 1] / c, s[VEL + 2] / c]
                } else {
                    [f64::NAN; 3]
                }
            })
            .collect();
        let mut f = CgFields::with_len(nb);
        for b in 0..nb {
            let s = sums_of(b);
            let vol = self.bins.volume(b);
            let centre = self.bins.centre(b);
            let pc = self.bins.polar_centre(b);
            f.centre_a[b] = centre[0];
            f.centre_b[b] = centre[1];
            f.r[b] = pc[0];
            f.theta[b] = pc[1];
            f.volume[b] = vol;
            f.samples[b] = s[COUNT] / nf;
            let norm = 1.0 / (nf * vol);
            let ok = vol > 0.0;
            f.phi[b] = if ok { s[VOL] * norm } else { f64::NAN };
            f.rho[b] = if ok { s[MASS] * norm } else { f64::NAN };
            let v = mean_v[b];
            f.v_r[b] = v[0];
            f.v_theta[b] = v[1];
            f.v_y[b] = v[2];
            // Streaming stress with the interpolated mean field; a node without data (no
            // particle in the window) takes the bin's own mean.
            let mut streaming: PlaneComponents = [0.0; 4];
            if s[COUNT] > 0.0 {
                let mut node_v = [[0.0; 3]; MAX_SLOTS];
                for (sl, node) in node_v[..slots].iter_mut().enumerate() {
                    *node = self
                        .bins
                        .slot_node(b, sl)
                        .map(|k| mean_v[k])
                        .filter(|v| v[0].is_finite())
                        .unwrap_or(v);
                }
                // The four components side by side, each summed in the same order as alone.
                let (s1, s2) = s[S1..].split_at(3 * slots);
                for (q, _, _) in PLANE {
                    streaming[q] = s[MVV + q];
                }
                for (s1k, vk) in s1.chunks_exact(3).zip(&node_v) {
                    for (q, a, c) in PLANE {
                        streaming[q] -= s1k[a] * vk[c] + vk[a] * s1k[c];
                    }
                }
                for (s2kl, &(k, l)) in s2.iter().zip(&self.pairs) {
                    let (vk, vl) = (&node_v[k], &node_v[l]);
                    for (q, a, c) in PLANE {
                        let vv = if k == l {
                            vk[a] * vk[c]
                        } else {
                            vk[a] * vl[c] + vl[a] * vk[c]
                        };
                        streaming[q] += s2kl * vv;
                    }
                }
            }
            let contact: PlaneComponents = match self.options.stress {
                StressSource::None => [0.0; 4],
                _ => s[STRESS..STRESS + 4].try_into().expect("four components"),
            };
            let put = |x: f64| if ok { x * norm } else { f64::NAN };
            f.sigma_s_rr[b] = put(streaming[RR]);
            f.sigma_s_tt[b] = put(streaming[TT]);
            f.sigma_s_rt[b] = put(streaming[RT]);
            f.sigma_c_rr[b] = put(contact[RR]);
            f.sigma_c_tt[b] = put(contact[TT]);
            f.sigma_c_rt[b] = put(contact[RT]);
            f.sigma_rr[b] = f.sigma_s_rr[b] + f.sigma_c_rr[b];
            f.sigma_tt[b] = f.sigma_s_tt[b] + f.sigma_c_tt[b];
            f.sigma_yy[b] = put(streaming[YY] + contact[YY]);
            f.sigma_rt[b] = f.sigma_s_rt[b] + f.sigma_c_rt[b];
        }
        f.frames = self.frames;
        Ok(f)
    }

    /// [`finish`](Self::finish) followed by [`CgFields::derive`] on this layout.
    pub fn fields(&self, derive: &DeriveOptions) -> Result<CgFields, CgError> {
        let mut f = self.finish()?;
        f.derive(self.bins.layout(), derive);
        Ok(f)
    }
}

/// Accumulates frames in parallel: the frames are cut into one contiguous chunk per rayon
/// thread, each chunk goes into a clone of `template`, and the clones are merged. Memory is
/// one accumulator per thread. Errors name the first bad frame.
pub fn accumulate_par<B: Binning + PartialEq>(
    template: &Accumulator<B>,
    frames: &[FrameRef<'_>],
) -> Result<Accumulator<B>, CgError> {
    let threads = rayon::current_num_threads().max(1);
    let chunk = frames.len().div_ceil(threads).max(1);
    let parts: Vec<Result<Accumulator<B>, CgError>> = frames
        .par_chunks(chunk)
        .map(|c| {
            let mut acc = template.clone();
            for f in c {
                acc.add_frame(f.particles, f.contacts)?;
            }
            Ok(acc)
        })
        .collect();
    let mut out = template.clone();
    for p in parts {
        out.merge(&p?)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cg::Apex;

    fn options() -> CgOptions {
        CgOptions {
            apex: Apex::default(),
            stress: StressSource::None,
            rho_p: 2.5,
        }
    }

    /// One grain in the middle of a 60-degree wedge's grid and one beyond its wall.
    fn frame_with_a_grain_inside_a_wall() -> ParticleFrame {
        ParticleFrame {
            id: vec![1, 2],
            pos: vec![[0.05, 0.0, 2.05], [1.95, 0.0, 2.05]],
            radius: Some(vec![0.05, 0.05]),
            vel: Some(vec![[0.0, 0.0, -1.0], [0.0, 0.0, -1.0]]),
            ..ParticleFrame::default()
        }
    }

    #[test]
    fn a_grid_keeps_sums_only_for_squares_inside_the_wedge() {
        let grid = crate::cg::GridBins::new(-2.0, 1.0, 0.1, 40, 20, 60f64.to_radians(), 1.0);
        let inside = (0..grid.n_bins()).filter(|&b| grid.volume(b) > 0.0).count();
        assert!(inside < grid.n_bins());
        let mut acc = Accumulator::new(grid, options());
        assert_eq!(acc.sums.len(), inside * acc.stride);
        acc.add_frame(&frame_with_a_grain_inside_a_wall(), None)
            .unwrap();
        // The grain beyond the wall (x = 1.95 at z = 2.05: theta = 43.6 deg > 30) is in a
        // square of volume 0, which has no fields: it is seen, not binned.
        assert_eq!(acc.particle_frames(), (2, 1));
        let f = acc.finish().unwrap();
        let outside = acc.bins().locate(&Apex::default().polar([1.95, 0.0, 2.05]));
        let b = outside.expect("on the grid");
        assert_eq!(acc.bins().volume(b), 0.0);
        assert!(f.v_r[b].is_nan() && f.phi[b].is_nan());
        let mid = acc
            .bins()
            .locate(&Apex::default().polar([0.05, 0.0, 2.05]))
            .unwrap();
        assert_eq!(f.samples[mid], 1.0);
        assert!((f.v_r[mid] + 1.0).abs() < 0.01);
    }

    #[test]
    fn a_frame_prepared_with_other_options_is_refused() {
        let bins = crate::cg::RadialBins::from_exit(1.0, 3.0, 0.1, 1.0, 1.0);
        let mut acc = Accumulator::new(bins, options());
        let frame = frame_with_a_grain_inside_a_wall();
        let other = CgOptions {
            rho_p: 1.0,
            ..options()
        };
        let fr = FrameRef {
            particles: &frame,
            contacts: None,
        };
        let prepared = PreparedFrame::new(fr, &other).unwrap();
        assert!(matches!(
            acc.add_prepared(&prepared),
            Err(CgError::LayoutMismatch(_))
        ));
        let prepared = PreparedFrame::new(fr, &options()).unwrap();
        acc.add_prepared(&prepared).unwrap();
        assert_eq!(acc.frames(), 1);
    }

    /// Eq. 23 the long way: a second pass over the frames with the window's mean velocity
    /// interpolated to each grain, sum m (v - v(r_i)) (v - v(r_i)) per bin.
    fn streaming_by_two_passes<B: Binning>(
        bins: &B,
        frames: &[ParticleFrame],
        mean_v: &[[f64; 3]],
    ) -> Vec<[f64; 4]> {
        let mut out = vec![[0.0; 4]; bins.n_bins()];
        let mut st = [StencilNode::default(); MAX_STENCIL];
        for f in frames {
            for (i, pos) in f.pos.iter().enumerate() {
                let p = Apex::default().polar(*pos);
                let Some(b) = bins.locate(&p) else { continue };
                if bins.volume(b) == 0.0 {
                    continue;
                }
                let v = p.vector(f.vel.as_ref().unwrap()[i]);
                let k = bins.stencil(b, &p, &mut st);
                let mut vi = [0.0; 3];
                for n in &st[..k] {
                    let node = Some(mean_v[n.node]).filter(|v| v[0].is_finite());
                    let vn = node.unwrap_or(mean_v[b]);
                    for c in 0..3 {
                        vi[c] += n.weight * vn[c];
                    }
                }
                let m = 2.5 * 4.0 / 3.0 * std::f64::consts::PI * 0.05f64.powi(3);
                let c = [v[0] - vi[0], v[1] - vi[1], v[2] - vi[2]];
                let o = &mut out[b];
                o[RR] += m * c[0] * c[0];
                o[TT] += m * c[1] * c[1];
                o[YY] += m * c[2] * c[2];
                o[RT] += m * c[0] * c[1];
            }
        }
        out
    }

    /// Grains scattered over a 60-degree wedge's grid with a sheared mean flow and noise.
    fn sheared_frames(n_frames: usize, grains: usize) -> Vec<ParticleFrame> {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n_frames)
            .map(|t| {
                let mut f = ParticleFrame {
                    timestep: t as u64,
                    ..ParticleFrame::default()
                };
                let (mut pos, mut vel, mut rad) = (Vec::new(), Vec::new(), Vec::new());
                while pos.len() < grains {
                    let (x, z) = (2.0 * next() - 1.0, 1.0 + 1.5 * next());
                    if x.abs() > z * 30f64.to_radians().tan() {
                        continue;
                    }
                    pos.push([x, 0.5 * next(), z]);
                    vel.push([
                        -0.3 * x + 0.05 * (next() - 0.5),
                        0.02 * (next() - 0.5),
                        -1.0 - 0.4 * x * x + 0.05 * (next() - 0.5),
                    ]);
                    rad.push(0.05);
                }
                f.id = (1..=grains as u64).collect();
                f.pos = pos;
                f.vel = Some(vel);
                f.radius = Some(rad);
                f
            })
            .collect()
    }

    fn one_pass_streaming_stress_is_the_two_pass_one<B: Binning>(bins: B) {
        let frames = sheared_frames(6, 3000);
        let mut acc = Accumulator::new(bins, options());
        for f in &frames {
            acc.add_frame(f, None).unwrap();
        }
        let fields = acc.finish().unwrap();
        let mean_v: Vec<[f64; 3]> = (0..fields.v_r.len())
            .map(|b| [fields.v_r[b], fields.v_theta[b], fields.v_y[b]])
            .collect();
        let want = streaming_by_two_passes(acc.bins(), &frames, &mean_v);
        let mut checked = 0;
        for (b, w) in want.iter().enumerate() {
            if fields.samples[b] < 1.0 {
                continue;
            }
            let norm = 1.0 / (fields.frames as f64 * fields.volume[b]);
            let got = [
                fields.sigma_s_rr[b],
                fields.sigma_s_tt[b],
                fields.sigma_yy[b],
                fields.sigma_s_rt[b],
            ];
            let scale = (w[RR] + w[TT] + w[YY]) * norm;
            for q in 0..4 {
                assert!(
                    (got[q] - w[q] * norm).abs() <= 1e-9 * scale,
                    "bin {b} component {q}: {} against {}",
                    got[q],
                    w[q] * norm
                );
            }
            checked += 1;
        }
        assert!(checked >= 10, "{checked} bins checked");
    }

    #[test]
    fn the_map_streaming_stress_is_eq_23_with_the_interpolated_mean_velocity() {
        let grid = crate::cg::GridBins::new(-1.0, 1.0, 0.1, 20, 15, 60f64.to_radians(), 0.5);
        one_pass_streaming_stress_is_the_two_pass_one(grid);
    }

    #[test]
    fn the_profile_streaming_stress_is_eq_23_with_the_interpolated_mean_velocity() {
        let bins = crate::cg::RadialBins::from_exit(1.0, 2.5, 0.1, 60f64.to_radians(), 0.5);
        one_pass_streaming_stress_is_the_two_pass_one(bins);
    }
}
