//! The pair-force pass over one block of particles: the near list's entries are scanned in order,
//! the touching pairs are gathered into a `Stage` of up to [`STAGE`] contacts, the contact
//! law runs on them a SIMD register at a time ([`PairLaw::force_lanes`]), and the forces are
//! added back in entry order. Adding in entry order keeps the sums, and so the trajectory,
//! the same bits as one contact at a time, on any instruction set.
//!
//! Pairs inside the block are added to both particles here; a pair whose second particle lies
//! in another block leaves its force and torque lever in the per-entry buffers for the
//! transposed pass (see [`crate::dem::engine`]).

use pulp::{Simd, WithSimd};

use super::contact::{ContactLanes, PairLaw};
use super::lanes::Lanes;
use super::neighbor::NO_SHIFT;
use super::state::{add_assign, sub_assign, sub_scaled};

/// Overlap, as a fraction of the smaller radius, from which a contact is deep: the engine
/// records the deepest one ([`crate::dem::Engine::deepest_overlap`]) and refuses an initial
/// packing that has one. Silbert L3 beds 100 grains deep overlap by about 1e-3 of a radius.
pub const DEEP_OVERLAP_FRACTION: f64 = 0.1;

/// Overlap, as a fraction of the smaller radius, at which a running simulation stops. A
/// resolved impact (the time step is checked against t_col) overlaps at most
/// v_n sqrt(m_eff / k_n) whatever the step, so a deep contact in a running simulation is a
/// fast impact on a soft contact, not an integration error: at Table I's stiffness a grain
/// falling onto the orifice plate as it closes reaches 0.1 of its radius at about 2 m/s. At
/// half a radius the grains are passing through one another and the soft-sphere model no
/// longer describes them.
pub const MAX_OVERLAP_FRACTION: f64 = 0.5;

/// The worst overlap found in a force pass: (fraction, id, partner), partner < 0 for a wall.
pub(crate) type Worst = (f64, u64, i64);

pub(crate) fn worse(a: Worst, b: Worst) -> Worst {
    // Deterministic for any reduction order: larger fraction, then smaller ids.
    if a.0 > b.0 || (a.0 == b.0 && (a.1, a.2) < (b.1, b.2)) {
        a
    } else {
        b
    }
}

/// Contacts gathered before the law runs on them: a multiple of every register width (4
/// lanes for AVX2, 8 for AVX-512), large enough that the tail of a half-filled register is
/// rare.
pub const STAGE: usize = 64;

/// Touching pairs waiting for the contact law, one per slot, as structure of arrays.
struct Stage {
    del: [[f64; STAGE]; 3],
    rsq: [f64; STAGE],
    radi: [f64; STAGE],
    radj: [f64; STAGE],
    vr: [[f64; STAGE]; 3],
    omega_i: [[f64; STAGE]; 3],
    omega_j: [[f64; STAGE]; 3],
    /// Masses of i and j (g), for m_eff in the lanes; with frozen grains (`FIXED`) m_eff
    /// itself is staged in `meff` instead.
    mass_i: [f64; STAGE],
    mass_j: [f64; STAGE],
    meff: [f64; STAGE],
    shear: [[f64; STAGE]; 3],
    /// Results: pair force on i (dyn), torque lever (dyn), advanced history (cm).
    force: [[f64; STAGE]; 3],
    lever: [[f64; STAGE]; 3],
    shear_out: [[f64; STAGE]; 3],
    /// Owner, block-local.
    i_local: [u32; STAGE],
    /// Partner.
    j: [u32; STAGE],
    /// Entry index, block-relative.
    entry: [u32; STAGE],
    len: usize,
}

impl Stage {
    /// An empty stage whose unused slots hold a harmless contact (unit distance and radii),
    /// so that the lanes past the last staged contact compute finite numbers.
    fn new() -> Box<Self> {
        let one = [1.0; STAGE];
        let zero3 = [[0.0; STAGE]; 3];
        Box::new(Self {
            del: [one, [0.0; STAGE], [0.0; STAGE]],
            rsq: one,
            radi: one,
            radj: one,
            vr: zero3,
            omega_i: zero3,
            omega_j: zero3,
            mass_i: one,
            mass_j: one,
            meff: one,
            shear: zero3,
            force: zero3,
            lever: zero3,
            shear_out: zero3,
            i_local: [0; STAGE],
            j: [0; STAGE],
            entry: [0; STAGE],
            len: 0,
        })
    }
}

/// Everything the pass reads and writes for one block (particles `base_i..base_i + nloc`).
pub struct BlockPass<'a, const HIST: bool, const UPDATE: bool, const FIXED: bool> {
    /// Contact law.
    pub law: PairLaw,
    /// First particle of the block.
    pub base_i: usize,
    /// Positions of all particles (cm).
    pub pos: &'a [[f64; 3]],
    /// Velocities (cm/s).
    pub vel: &'a [[f64; 3]],
    /// Angular velocities (1/s).
    pub omega: &'a [[f64; 3]],
    /// Radii (cm).
    pub radius: &'a [f64],
    /// Masses (g).
    pub mass: &'a [f64],
    /// Ids, for the overlap report.
    pub ids: &'a [u64],
    /// Frozen grains (read only when `FIXED`).
    pub fixed: &'a [bool],
    /// Neighbour list: entries of particle i are `offsets[i]..offsets[i + 1]`.
    pub offsets: &'a [usize],
    /// Near list: the entries of particle i that can touch are
    /// `near_entry[near_offsets[i]..near_offsets[i + 1]]`.
    pub near_offsets: &'a [usize],
    /// Entry indices of the near list.
    pub near_entry: &'a [u32],
    /// Second partner and periodic image code of each near-list entry.
    pub near_partner: &'a [(u32, u8)],
    /// Shift of each periodic image code (cm).
    pub shifts: &'a [[f64; 3]; 27],
    /// Force on the block's particles (dyn), zeroed by the pass.
    pub f_out: &'a mut [[f64; 3]],
    /// Torque on the block's particles (dyn cm), zeroed by the pass.
    pub t_out: &'a mut [[f64; 3]],
    /// History of the block's entries (empty without `HIST`).
    pub hist: &'a mut [[f64; 3]],
    /// Pair force of the block's entries whose partner is in another block (dyn); zero for
    /// the entries outside the near list (not written here).
    pub pf: &'a mut [[f64; 3]],
    /// Torque lever of those entries (dyn).
    pub pl: &'a mut [[f64; 3]],
}

impl<const HIST: bool, const UPDATE: bool, const FIXED: bool> WithSimd
    for BlockPass<'_, HIST, UPDATE, FIXED>
{
    /// The deepest overlap seen.
    type Output = Worst;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Worst {
        let Self {
            law,
            base_i,
            pos,
            vel,
            omega,
            radius,
            mass,
            ids,
            fixed,
            offsets,
            near_offsets,
            near_entry,
            near_partner,
            shifts,
            f_out,
            t_out,
            hist,
            pf,
            pl,
        } = self;
        let mut worst: Worst = (0.0, 0, 0);
        let nloc = f_out.len().min(t_out.len());
        let base_k = offsets[base_i];
        f_out.fill([0.0; 3]);
        t_out.fill([0.0; 3]);
        let mut st = Stage::new();
        let mut out = Out {
            f_out,
            t_out,
            hist,
            pf,
            pl,
        };
        let entries = BlockEntries {
            base_i,
            base_k,
            nloc,
            pos,
            radius,
            near_offsets,
            near_entry,
            near_partner,
            shifts,
        };
        let mut cursor = Cursor {
            local: 0,
            at: near_offsets[base_i],
        };
        loop {
            let done = scan::<HIST>(&entries, &mut cursor, &mut st, &mut out);
            gather::<FIXED>(&mut st, base_i, vel, omega, mass, fixed);
            let w = run_law::<S, HIST, UPDATE, FIXED>(simd, &law, &mut st, base_i, ids);
            worst = worse(worst, w);
            out.add(&mut st, base_i, HIST);
            if done {
                return worst;
            }
        }
    }
}

/// What the scan reads of a block: its particles `base_i..base_i + nloc`, whose Verlet entries
/// start at `base_k`, and the near list.
struct BlockEntries<'a> {
    base_i: usize,
    base_k: usize,
    nloc: usize,
    pos: &'a [[f64; 3]],
    radius: &'a [f64],
    near_offsets: &'a [usize],
    near_entry: &'a [u32],
    near_partner: &'a [(u32, u8)],
    shifts: &'a [[f64; 3]; 27],
}

/// Where the scan of a block stands: the particle (block-local) and its next near entry (an
/// index into the near list).
struct Cursor {
    local: usize,
    at: usize,
}

/// Stages the near entries from `cur` on until the stage is full (false) or the block's
/// entries are done (true). A function of its own, not inlined into the pass, so that its
/// loop has the registers to itself: the scan is scalar code, the same instructions with or
/// without the law's instruction set.
#[inline(never)]
fn scan<const HIST: bool>(
    b: &BlockEntries<'_>,
    cur: &mut Cursor,
    st: &mut Stage,
    out: &mut Out<'_>,
) -> bool {
    let BlockEntries {
        base_i,
        base_k,
        nloc,
        pos,
        radius,
        near_offsets,
        near_entry,
        near_partner,
        shifts,
    } = *b;
    // Contacts staged; kept in a local rather than in `st.len` through the scan.
    let mut len = 0;
    let (mut local, mut at) = (cur.local, cur.at);
    while local < nloc {
        let i = base_i + local;
        let (xi, ri) = (pos[i], radius[i]);
        let end = near_offsets[i + 1];
        let entries = near_entry[at..end].iter().zip(&near_partner[at..end]);
        for (&entry, &(j, code)) in entries {
            at += 1;
            let j = j as usize;
            let xj = pos[j];
            let mut del = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
            if code != NO_SHIFT {
                add_assign(&mut del, shifts[code as usize]);
            }
            let rsq = del[0] * del[0] + del[1] * del[1] + del[2] * del[2];
            let rj = radius[j];
            let radsum = ri + rj;
            // j > i >= base_i: the offset in the block, or beyond it.
            let jl = j.wrapping_sub(base_i);
            let in_block = jl < nloc;
            let k = entry as usize - base_k;
            // Every entry is written to the next free slot, and the slot is kept (the count
            // advances) only when the pair touches: whether it does is close to a coin toss in
            // a dense bed, and a branch on it would be mispredicted often.
            let touching = rsq < radsum * radsum;
            let s = if HIST { out.hist[k] } else { [0.0; 3] };
            // Pairs apart have no history and no force; touching ones get theirs when the
            // stage is added.
            if HIST {
                out.hist[k] = [0.0; 3];
            }
            if !in_block {
                out.pf[k] = [0.0; 3];
                out.pl[k] = [0.0; 3];
            }
            // The mask keeps the slot in the stage (it is below STAGE, a power of two,
            // already) and lets the stores below go without bounds checks.
            let n = len & (STAGE - 1);
            // Only what the contact test needed is written here; velocities, spins and masses
            // are gathered for the pairs kept ([`gather`]), so an entry that does not touch
            // costs little.
            for a in 0..3 {
                st.del[a][n] = del[a];
                st.shear[a][n] = s[a];
            }
            st.rsq[n] = rsq;
            st.radi[n] = ri;
            st.radj[n] = rj;
            st.i_local[n] = local as u32;
            st.j[n] = j as u32;
            st.entry[n] = k as u32;
            len = n + touching as usize;
            if len == STAGE {
                st.len = len;
                (cur.local, cur.at) = (local, at);
                return false;
            }
        }
        local += 1;
    }
    st.len = len;
    (cur.local, cur.at) = (local, at);
    true
}

/// Fills in the staged pairs' relative velocities, spins and masses (m_eff with frozen
/// grains) from the particle arrays; `base_i`: the block's first particle.
#[inline(always)]
fn gather<const FIXED: bool>(
    st: &mut Stage,
    base_i: usize,
    vel: &[[f64; 3]],
    omega: &[[f64; 3]],
    mass: &[f64],
    fixed: &[bool],
) {
    for n in 0..st.len.min(STAGE) {
        let (i, j) = (base_i + st.i_local[n] as usize, st.j[n] as usize);
        let (vi, vj, wi, wj) = (vel[i], vel[j], omega[i], omega[j]);
        let (mi, mj) = (mass[i], mass[j]);
        for a in 0..3 {
            st.vr[a][n] = vi[a] - vj[a];
            st.omega_i[a][n] = wi[a];
            st.omega_j[a][n] = wj[a];
        }
        if FIXED {
            // LAMMPS gran/hooke/history: a frozen partner counts as infinitely heavy.
            st.meff[n] = if fixed[i] {
                mj
            } else if fixed[j] {
                mi
            } else {
                mi * mj / (mi + mj)
            };
        } else {
            st.mass_i[n] = mi;
            st.mass_j[n] = mj;
        }
    }
}

/// The pass's outputs for one block.
struct Out<'a> {
    f_out: &'a mut [[f64; 3]],
    t_out: &'a mut [[f64; 3]],
    hist: &'a mut [[f64; 3]],
    pf: &'a mut [[f64; 3]],
    pl: &'a mut [[f64; 3]],
}

impl Out<'_> {
    /// Adds the staged results in staging (entry) order, stores the history when
    /// `write_history` (advanced, or as it was without an update), and empties the stage. `base_i`: the block's first particle.
    #[inline(always)]
    fn add(&mut self, st: &mut Stage, base_i: usize, write_history: bool) {
        let nloc = self.f_out.len();
        let len = st.len.min(STAGE);
        let mut n = 0;
        while n < len {
            // The owner's sums stay in registers over its run of contacts: every partner has
            // a higher index (half list), so nothing else adds to the owner in the run, and
            // the additions keep their order.
            let il = st.i_local[n] as usize;
            let (mut fi, mut ti) = (self.f_out[il], self.t_out[il]);
            while n < len && st.i_local[n] as usize == il {
                let fk = [st.force[0][n], st.force[1][n], st.force[2][n]];
                let lk = [st.lever[0][n], st.lever[1][n], st.lever[2][n]];
                let k = st.entry[n] as usize;
                let jl = (st.j[n] as usize).wrapping_sub(base_i);
                add_assign(&mut fi, fk);
                sub_scaled(&mut ti, st.radi[n], lk);
                if jl < nloc {
                    sub_assign(&mut self.f_out[jl], fk);
                    sub_scaled(&mut self.t_out[jl], st.radj[n], lk);
                } else {
                    self.pf[k] = fk;
                    self.pl[k] = lk;
                }
                if write_history {
                    self.hist[k] = [st.shear_out[0][n], st.shear_out[1][n], st.shear_out[2][n]];
                }
                n += 1;
            }
            (self.f_out[il], self.t_out[il]) = (fi, ti);
        }
        st.len = 0;
    }
}

/// The contact law on the staged contacts, a register of `S` at a time; returns the deepest
/// overlap beyond [`DEEP_OVERLAP_FRACTION`] among them (ids from `ids`, the block starting at
/// particle `base_i`).
#[inline(always)]
fn run_law<S: Simd, const HIST: bool, const UPDATE: bool, const FIXED: bool>(
    simd: S,
    law: &PairLaw,
    st: &mut Stage,
    base_i: usize,
    ids: &[u64],
) -> Worst {
    let mut worst: Worst = (0.0, 0, 0);
    let lanes = |a: &[f64; STAGE], c: usize| Lanes(simd, S::as_simd_f64s(a).0[c]);
    let vec3 =
        |a: &[[f64; STAGE]; 3], c: usize| [lanes(&a[0], c), lanes(&a[1], c), lanes(&a[2], c)];
    let deep_overlap = Lanes::splat(simd, DEEP_OVERLAP_FRACTION);
    for c in 0..st.len.div_ceil(S::F64_LANES) {
        let (rsq, radi, radj) = (lanes(&st.rsq, c), lanes(&st.radi, c), lanes(&st.radj, c));
        // Only deep overlaps need their size (a square root and a division).
        let radsum = radi + radj;
        let deep = radsum - deep_overlap * radi.min(radj);
        if (deep * deep).gt(rsq).any() {
            let first = c * S::F64_LANES;
            for n in first..(first + S::F64_LANES).min(st.len) {
                let (rsum, rmin) = (st.radi[n] + st.radj[n], st.radi[n].min(st.radj[n]));
                let frac = (rsum - st.rsq[n].sqrt()) / rmin;
                if frac > DEEP_OVERLAP_FRACTION {
                    let i = base_i + st.i_local[n] as usize;
                    worst = worse(worst, (frac, ids[i], ids[st.j[n] as usize] as i64));
                }
            }
        }
        let meff = if FIXED {
            lanes(&st.meff, c)
        } else {
            let (mi, mj) = (lanes(&st.mass_i, c), lanes(&st.mass_j, c));
            mi * mj / (mi + mj)
        };
        let input = ContactLanes {
            del: vec3(&st.del, c),
            rsq,
            radi,
            radj,
            vr: vec3(&st.vr, c),
            omega_i: vec3(&st.omega_i, c),
            omega_j: vec3(&st.omega_j, c),
            meff,
            shear: vec3(&st.shear, c),
        };
        let r = law.force_lanes::<S, HIST>(simd, &input, UPDATE);
        for a in 0..3 {
            S::as_mut_simd_f64s(&mut st.force[a]).0[c] = (r.normal[a] + r.tangential[a]).1;
            S::as_mut_simd_f64s(&mut st.lever[a]).0[c] = r.torque_lever[a].1;
            S::as_mut_simd_f64s(&mut st.shear_out[a]).0[c] = r.shear[a].1;
        }
    }
    worst
}
