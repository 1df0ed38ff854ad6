//! One time step of the engine, in the order of a LAMMPS `run` with `fix nve/sphere`:
//! half kick + drift, neighbour check (rebuild when a particle moved more than skin / 2),
//! pair forces, wall forces, body force, half kick. Force evaluation runs on the rayon pool of
//! the caller; the result does not depend on its size (see [`crate::dem`]).

use std::time::Instant;

use rayon::prelude::*;

use super::body_force::BodyForce;
use super::contact::{ContactRecord, PairLaw};
use super::error::DemError;
use super::integrator::{GRAIN_CHUNK, KickFactors, half_kick, initial_integrate, kick_factors};
use super::neighbor::{Domain, NEAR_SKIN_FRACTION, NeighborList};
use super::pair_pass::{BlockPass, DEEP_OVERLAP_FRACTION, MAX_OVERLAP_FRACTION, Worst, worse};
use super::pass_latch::PassLatch;
use super::state::{Particles, add_assign, sub_assign, sub_scaled};
use super::walls::{PlaneWall, WallContact};
use crate::frame::{ParticleFrame, SimBox};

/// Fewest time steps per binary collision time the engine accepts (the paper uses 50).
pub const MIN_STEPS_PER_COLLISION: f64 = 10.0;

/// Most plane walls an engine takes (one bit each in the per-grain wall mask).
pub const MAX_WALLS: usize = 64;

/// What the engine integrates: contact law (with dt), walls, body force, box, skin.
#[derive(Debug, Clone, PartialEq)]
pub struct EngineConfig {
    /// Pair law and time step.
    pub law: PairLaw,
    /// Plane walls (index = wall number in error messages); their laws take the time step of
    /// `law`.
    pub walls: Vec<PlaneWall>,
    /// Gravity.
    pub body: BodyForce,
    /// Box and periodicity.
    pub domain: Domain,
    /// Verlet skin (cm).
    pub skin: f64,
}

/// The deepest contact a run has had beyond [`DEEP_OVERLAP_FRACTION`] of a radius: kept so that
/// a run that went on (below [`MAX_OVERLAP_FRACTION`]) still says it had one.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DeepOverlap {
    /// Overlap divided by the smaller radius.
    pub fraction: f64,
    /// Step of the force pass that found it.
    pub step: u64,
    /// Simulated time then (s).
    pub time_s: f64,
    /// Id of the particle.
    pub particle: u64,
    /// The partner: `particle <id>` or `wall <index>`.
    pub partner: String,
}

/// Wall-clock seconds spent in each stage of [`Engine::step`] since the engine was made: where
/// the time goes, for `bench dem` and a run's summary.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PhaseTimes {
    /// First half kick and drift, with the skin checks.
    pub integrate_first: f64,
    /// Verlet-list builds (cell sort, history carried over), also those after a deletion
    /// ([`Engine::delete_where`]), and near-list refreshes.
    pub neighbor: f64,
    /// The pair-force pass over the near list.
    pub pairs: f64,
    /// Cross-block pair forces, walls and gravity, and the second half kick, which each grain
    /// takes as soon as its force is complete (one pass over the grains, not two).
    pub walls_gravity_and_kick: f64,
}

impl PhaseTimes {
    /// All stages together (s).
    pub fn total(&self) -> f64 {
        self.integrate_first + self.neighbor + self.pairs + self.walls_gravity_and_kick
    }

    /// Stage by stage, these and `other` together (s).
    pub fn plus(&self, other: &Self) -> Self {
        Self {
            integrate_first: self.integrate_first + other.integrate_first,
            neighbor: self.neighbor + other.neighbor,
            pairs: self.pairs + other.pairs,
            walls_gravity_and_kick: self.walls_gravity_and_kick + other.walls_gravity_and_kick,
        }
    }
}

/// The state of an [`Engine`] beyond its configuration ([`Engine::state`]), as a restart
/// file keeps it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EngineState {
    /// The grains, in the engine's order.
    pub particles: Particles,
    /// The Verlet and near lists with the pair histories.
    pub list: NeighborList,
    /// Steps taken.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Neighbour-list builds so far.
    pub rebuilds: u64,
    /// Near-list refreshes so far.
    pub near_refreshes: u64,
    /// Skin of the near list (cm).
    pub near_skin: f64,
    /// The deepest contact so far beyond [`DEEP_OVERLAP_FRACTION`].
    pub deepest_overlap: Option<DeepOverlap>,
    /// Per grain, the walls within reach since the last build (bit per wall).
    pub near_walls: Vec<u64>,
    /// Which walls are on (the orifice plate is switched).
    pub walls_enabled: Vec<bool>,
}

/// Checks the time step against the stiffest contact (pair or wall) and the rest of the
/// configuration, gives the walls the pair law's time step, and returns each wall's slot
/// among a grain's wall histories (the frictional ones have one).
fn check_config(
    config: &mut EngineConfig,
    particles: &Particles,
) -> Result<Vec<Option<usize>>, DemError> {
    let law = config.law;
    for w in &mut config.walls {
        w.law.dt = law.dt;
    }
    if !(law.dt > 0.0 && law.dt.is_finite()) {
        return Err(DemError::Invalid(format!(
            "time step {} s is not positive",
            law.dt
        )));
    }
    if config.skin.is_nan() || config.skin <= 0.0 {
        return Err(DemError::Invalid(format!(
            "skin {} cm is not positive",
            config.skin
        )));
    }
    if config.walls.len() > MAX_WALLS {
        return Err(DemError::Invalid(format!(
            "{} walls; the engine handles at most {MAX_WALLS}",
            config.walls.len()
        )));
    }
    if !particles.is_empty() {
        let m = particles.min_mass();
        let mut t_col = half_period(law.kn, law.gamma_n, 0.5 * m);
        for w in &config.walls {
            t_col = t_col.min(half_period(w.law.kn, w.law.gamma_n, m));
        }
        if law.dt > t_col / MIN_STEPS_PER_COLLISION {
            return Err(DemError::TimeStepTooLarge {
                dt: law.dt,
                t_col,
                min_steps: MIN_STEPS_PER_COLLISION,
            });
        }
    }
    let mut slots = 0;
    Ok(config
        .walls
        .iter()
        .map(|w| {
            w.needs_history().then(|| {
                slots += 1;
                slots - 1
            })
        })
        .collect())
}

/// A running simulation.
#[derive(Debug, Clone)]
pub struct Engine {
    /// What is simulated (its time step is taken when the engine is made: the walls' laws
    /// and the kick factors have it).
    pub config: EngineConfig,
    /// The grains. Their masses and radii are read at each list build (the cell size, the
    /// kick factors), so they are not to be changed in a running engine.
    pub particles: Particles,
    list: NeighborList,
    /// Steps taken.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Neighbour-list builds so far.
    pub rebuilds: u64,
    /// Near-list refreshes so far (each Verlet build refreshes it too).
    pub near_refreshes: u64,
    /// Skin of the near list (cm).
    near_skin: f64,
    /// Time spent in each stage of a step.
    pub phase_times: PhaseTimes,
    /// The deepest contact so far beyond [`DEEP_OVERLAP_FRACTION`] of a radius, if any.
    pub deepest_overlap: Option<DeepOverlap>,
    /// Per-entry pair force on the owner (dyn), scratch of the force pass.
    pair_force: Vec<[f64; 3]>,
    /// Per-entry torque lever (dyn), scratch of the force pass.
    pair_lever: Vec<[f64; 3]>,
    /// Per particle, bit `w` set when wall `w` may touch it before the next rebuild.
    near_walls: Vec<u64>,
    /// Per wall, its entry among a grain's wall histories (`Particles::wall_shear`), for the
    /// frictional walls.
    wall_slot: Vec<Option<usize>>,
    /// Some grain is fixed (the chute base).
    any_fixed: bool,
    /// SIMD instruction set of the pair pass, detected once.
    arch: pulp::Arch,
    /// Each grain's half-kick factors, in the particles' order (made anew at every build,
    /// which reorders them).
    kick: Vec<KickFactors>,
}

impl Engine {
    /// Checks the time step against the stiffest contact, builds the neighbour list and
    /// evaluates the initial forces (without advancing the history, as LAMMPS's setup).
    pub fn new(mut config: EngineConfig, particles: Particles) -> Result<Self, DemError> {
        let mut particles = particles;
        let wall_slot = check_config(&mut config, &particles)?;
        particles.set_wall_slots(wall_slot.iter().flatten().count());
        let list = NeighborList::build(
            &mut particles,
            &config.domain,
            config.skin,
            config.law.needs_history(),
            None,
            0,
        )?;
        let near_skin = config.skin * NEAR_SKIN_FRACTION;
        let mut e = Self {
            config,
            particles,
            list,
            step: 0,
            time: 0.0,
            rebuilds: 1,
            near_refreshes: 0,
            near_skin,
            phase_times: PhaseTimes::default(),
            deepest_overlap: None,
            pair_force: Vec::new(),
            pair_lever: Vec::new(),
            near_walls: Vec::new(),
            wall_slot,
            any_fixed: false,
            arch: pulp::Arch::new(),
            kick: Vec::new(),
        };
        e.any_fixed = e.particles.any_fixed();
        e.kick = kick_factors(&e.particles, e.config.law.dt);
        e.near_walls = e.wall_candidates();
        e.refresh_near();
        e.compute_forces(false)?;
        Ok(e)
    }

    /// Everything the engine has that its configuration does not give, for a restart file:
    /// an engine made again from it ([`Engine::from_state`]) takes the same steps, bit for bit.
    pub fn state(&self) -> EngineState {
        EngineState {
            particles: self.particles.clone(),
            list: self.list.clone(),
            step: self.step,
            time: self.time,
            rebuilds: self.rebuilds,
            near_refreshes: self.near_refreshes,
            near_skin: self.near_skin,
            deepest_overlap: self.deepest_overlap.clone(),
            near_walls: self.near_walls.clone(),
            walls_enabled: self.config.walls.iter().map(|w| w.enabled).collect(),
        }
    }

    /// The engine of `config` in a state saved by [`Engine::state`] (the configuration must
    /// be the one it was saved with: the same scene): the lists, histories and forces are
    /// taken as they were, so the next step is the one the saved engine would have taken.
    pub fn from_state(mut config: EngineConfig, state: EngineState) -> Result<Self, DemError> {
        let wall_slot = check_config(&mut config, &state.particles)?;
        let n = state.particles.len();
        let slots = wall_slot.iter().flatten().count();
        let consistent = state.walls_enabled.len() == config.walls.len()
            && state.particles.wall_slots == slots
            && state.list.offsets.len() == n + 1
            && state.list.near_offsets.len() == n + 1
            && state.near_walls.len() == n;
        if !consistent {
            return Err(DemError::Invalid(format!(
                "the saved state ({n} grains, {} walls, {} frictional) does not fit this \
                 configuration ({} walls, {slots} frictional)",
                state.walls_enabled.len(),
                state.particles.wall_slots,
                config.walls.len()
            )));
        }
        for (w, &on) in config.walls.iter_mut().zip(&state.walls_enabled) {
            w.enabled = on;
        }
        let entries = state.list.entries();
        let mut list = state.list;
        list.index_near();
        let mut e = Self {
            config,
            particles: state.particles,
            list,
            step: state.step,
            time: state.time,
            rebuilds: state.rebuilds,
            near_refreshes: state.near_refreshes,
            near_skin: state.near_skin,
            phase_times: PhaseTimes::default(),
            deepest_overlap: state.deepest_overlap,
            // The force pass zeroes the entries it reads from them; the rest stay zero.
            pair_force: vec![[0.0; 3]; entries],
            pair_lever: vec![[0.0; 3]; entries],
            near_walls: state.near_walls,
            wall_slot,
            any_fixed: false,
            arch: pulp::Arch::new(),
            kick: Vec::new(),
        };
        e.any_fixed = e.particles.any_fixed();
        e.kick = kick_factors(&e.particles, e.config.law.dt);
        Ok(e)
    }

    /// Runs the pair pass one contact at a time (pulp's one-lane `Scalar`) instead of on the
    /// widest SIMD registers this CPU has: the same bits, slower; for checks.
    pub fn use_one_lane(&mut self) {
        self.arch = pulp::Arch::Scalar;
    }

    /// How many contacts the pair pass evaluates side by side: the `f64` lanes of the SIMD
    /// registers it runs on (4 with AVX2, 1 with [`Engine::use_one_lane`] or on a CPU without
    /// wider registers).
    pub fn f64_lanes(&self) -> usize {
        struct Width;
        impl pulp::WithSimd for Width {
            type Output = usize;
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _simd: S) -> usize {
                S::F64_LANES
            }
        }
        self.arch.dispatch(Width)
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.particles.len()
    }

    /// True when no particle is left.
    pub fn is_empty(&self) -> bool {
        self.particles.is_empty()
    }

    /// Number of neighbour-list entries (pairs within cutoff + skin).
    pub fn neighbor_entries(&self) -> usize {
        self.list.entries()
    }

    /// Number of near-list entries (pairs within cutoff + near skin at its last refresh): the
    /// entries the force pass scans.
    pub fn near_entries(&self) -> usize {
        self.list.near_entry.len()
    }

    /// Sets the skin of the near list (cm; at most the Verlet skin, which makes the near list
    /// the whole list) and refreshes it. The trajectory does not depend on it.
    pub fn set_near_skin(&mut self, near_skin: f64) -> Result<(), DemError> {
        if !(near_skin > 0.0 && near_skin <= self.config.skin) {
            return Err(DemError::Invalid(format!(
                "near skin {near_skin} cm is not in (0, skin = {} cm]",
                self.config.skin
            )));
        }
        self.near_skin = near_skin;
        self.refresh_near();
        Ok(())
    }

    /// Number of list entries whose partners are in different force blocks (summed through
    /// the transposed list).
    pub fn cross_block_entries(&self) -> usize {
        self.list.rev_entry.len()
    }

    /// Number of stored pair histories: one per list entry with friction, none when
    /// mu_p = 0 (the history would be rescaled to zero every step).
    pub fn history_entries(&self) -> usize {
        self.list.history.len()
    }

    /// Advances one time step.
    pub fn step(&mut self) -> Result<(), DemError> {
        let dt = self.config.law.dt;
        let start = Instant::now();
        let [d2_build, d2_near] = initial_integrate(
            &mut self.particles,
            dt,
            &self.kick,
            [&self.list.pos_at_build, &self.list.pos_at_near],
        );
        let integrated = Instant::now();
        if self.list.needs_rebuild(d2_build) {
            self.rebuild(None)?;
        } else if self.list.needs_near_refresh(d2_near) {
            self.refresh_near();
        }
        let t = &mut self.phase_times;
        t.integrate_first += (integrated - start).as_secs_f64();
        t.neighbor += integrated.elapsed().as_secs_f64();
        self.step += 1;
        // From the step count, not a running sum, so that time does not drift.
        self.time = self.step as f64 * dt;
        // With the second half kick (`fix nve/sphere`'s final_integrate).
        self.compute_forces(true)?;
        Ok(())
    }

    /// Advances `n` steps.
    pub fn run(&mut self, n: u64) -> Result<(), DemError> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    fn rebuild(&mut self, old: Option<NeighborList>) -> Result<(), DemError> {
        let old = old.unwrap_or_else(|| std::mem::take(&mut self.list));
        self.list = NeighborList::build(
            &mut self.particles,
            &self.config.domain,
            self.config.skin,
            self.config.law.needs_history(),
            Some(&old),
            self.step,
        )?;
        self.rebuilds += 1;
        self.kick = kick_factors(&self.particles, self.config.law.dt);
        self.near_walls = self.wall_candidates();
        self.refresh_near();
        Ok(())
    }

    /// Refreshes the near list at the current positions and clears the per-entry pair
    /// forces, which the force pass writes for the near entries only.
    fn refresh_near(&mut self) {
        let p = &self.particles;
        self.list.refresh_near(
            &p.pos,
            &p.radius,
            &self.config.domain.periods(),
            self.near_skin,
        );
        let entries = self.list.entries();
        for scratch in [&mut self.pair_force, &mut self.pair_lever] {
            scratch.clear();
            scratch.resize(entries, [0.0; 3]);
        }
        self.near_refreshes += 1;
    }

    /// The walls each particle may touch before the next rebuild: those closer than its
    /// radius plus the skin at the build (a grain moves less than skin / 2 between builds),
    /// so that the other grains skip the wall work. A wall behind which a grain sits counts
    /// too (its distance is negative), though it exerts no force. A grain's history against a
    /// frictional wall out of its reach is cleared (it cannot be touching it).
    fn wall_candidates(&mut self) -> Vec<u64> {
        let p = &mut self.particles;
        let skin = self.config.skin;
        let walls = &self.config.walls;
        let mask: Vec<u64> = p
            .pos
            .iter()
            .zip(&p.radius)
            .map(|(&x, &r)| {
                walls
                    .iter()
                    .enumerate()
                    .filter(|(_, w)| w.distance(x) < r + skin)
                    .fold(0u64, |m, (k, _)| m | (1 << k))
            })
            .collect();
        if p.wall_slots > 0 {
            for (i, &m) in mask.iter().enumerate() {
                for (w, slot) in self.wall_slot.iter().enumerate() {
                    if let Some(s) = slot.filter(|_| m & (1 << w) == 0) {
                        p.wall_shear[i * p.wall_slots + s] = [0.0; 3];
                    }
                }
            }
        }
        mask
    }

    /// Removes the particles for which `remove(index)` is true, keeping the history of the
    /// others; returns the removed ids.
    pub fn delete_where(
        &mut self,
        remove: impl Fn(&Particles, usize) -> bool,
    ) -> Result<Vec<u64>, DemError> {
        let keep: Vec<bool> = (0..self.len())
            .map(|i| !remove(&self.particles, i))
            .collect();
        let removed: Vec<u64> = (0..self.len())
            .filter(|&i| !keep[i])
            .map(|i| self.particles.id[i])
            .collect();
        if removed.is_empty() {
            return Ok(removed);
        }
        let start = Instant::now();
        let old = self.list.retain(&keep);
        self.particles.retain(&keep);
        self.any_fixed = self.particles.any_fixed();
        self.rebuild(Some(old))?;
        self.phase_times.neighbor += start.elapsed().as_secs_f64();
        Ok(removed)
    }

    /// Switches wall `index` on or off (the orifice plate); its contacts' histories start
    /// anew, as those of a LAMMPS wall fix that is deleted and defined again.
    pub fn set_wall_enabled(&mut self, index: usize, enabled: bool) {
        self.config.walls[index].enabled = enabled;
        if let Some(s) = self.wall_slot[index] {
            let slots = self.particles.wall_slots;
            for h in self.particles.wall_shear.iter_mut().skip(s).step_by(slots) {
                *h = [0.0; 3];
            }
        }
    }

    /// Evaluates all forces and torques; `update` advances the pair history, as a step does,
    /// and ends with the step's second half kick of every mobile grain.
    ///
    /// Two parallel passes: (1) over blocks of `list.block` particles (set at the build from
    /// the particle count, [`super::neighbor::block_size`]), every pair of the half list is
    /// evaluated once by its owner (the lower index), which keeps its share; the partner's
    /// share is added at once when the partner is in the same block, and stored per entry
    /// otherwise; (2) over chunks of [`GRAIN_CHUNK`] particles, every particle subtracts the
    /// stored forces of the pairs in which it is the second partner from another block
    /// (transposed list, ascending), adds walls and gravity, and takes its half kick. The
    /// blocks do not depend on the thread count and each sum runs in a fixed order, so
    /// neither does the result.
    fn compute_forces(&mut self, update: bool) -> Result<(), DemError> {
        let worst = match (self.list.history.is_empty(), update, self.any_fixed) {
            (false, true, false) => self.compute_forces_with::<true, true, false>(),
            (false, false, false) => self.compute_forces_with::<true, false, false>(),
            (true, true, false) => self.compute_forces_with::<false, true, false>(),
            (true, false, false) => self.compute_forces_with::<false, false, false>(),
            (false, true, true) => self.compute_forces_with::<true, true, true>(),
            (false, false, true) => self.compute_forces_with::<true, false, true>(),
            (true, true, true) => self.compute_forces_with::<false, true, true>(),
            (true, false, true) => self.compute_forces_with::<false, false, true>(),
        };
        if worst.0 <= DEEP_OVERLAP_FRACTION {
            return Ok(());
        }
        let deep = DeepOverlap {
            fraction: worst.0,
            step: self.step,
            time_s: self.time,
            particle: worst.1,
            partner: if worst.2 < 0 {
                format!("wall {}", -worst.2 - 1)
            } else {
                format!("particle {}", worst.2)
            },
        };
        // The setup pass (no history update) sees the packing as given: a deep contact there
        // is an overlapping packing, not an impact.
        let limit = if update {
            MAX_OVERLAP_FRACTION
        } else {
            DEEP_OVERLAP_FRACTION
        };
        if deep.fraction > limit {
            return Err(DemError::Overlap {
                step: deep.step,
                id_i: deep.particle,
                partner: deep.partner,
                fraction: deep.fraction,
                limit,
            });
        }
        if self
            .deepest_overlap
            .as_ref()
            .is_none_or(|d| deep.fraction > d.fraction)
        {
            self.deepest_overlap = Some(deep);
        }
        Ok(())
    }

    /// [`Self::compute_forces`] with the history (`HIST`), its update and the second half kick
    /// (`UPDATE`) and the presence of fixed grains (`FIXED`) decided at compile time, so that
    /// the pair loop carries no branch on them.
    fn compute_forces_with<const HIST: bool, const UPDATE: bool, const FIXED: bool>(
        &mut self,
    ) -> Worst {
        let n = self.len();
        let p = &mut self.particles;
        let list = &mut self.list;
        let cfg = &self.config;
        let law = cfg.law;
        let period = cfg.domain.periods();
        let (pos, vel, omega, radius, mass, ids) = (
            &p.pos[..n],
            &p.vel[..n],
            &p.omega[..n],
            &p.radius[..n],
            &p.mass[..n],
            &p.id[..n],
        );
        let fixed = &p.fixed[..n];
        let offsets = &list.offsets[..=n];
        let shifts = Domain::image_shifts(&period);
        let (near_offsets, near_entry, near_partner) = (
            &list.near_offsets[..=n],
            &list.near_entry,
            &list.near_partner,
        );
        let block = list.block;
        let nblocks = n.div_ceil(block);
        let block_len = |b: usize| offsets[((b + 1) * block).min(n)] - offsets[b * block];
        let mut hist_blocks = Vec::with_capacity(nblocks);
        let mut pf_blocks = Vec::with_capacity(nblocks);
        let mut pl_blocks = Vec::with_capacity(nblocks);
        {
            let mut h_rest: &mut [[f64; 3]] = &mut list.history;
            let mut f_rest: &mut [[f64; 3]] = &mut self.pair_force;
            let mut l_rest: &mut [[f64; 3]] = &mut self.pair_lever;
            for b in 0..nblocks {
                let len = block_len(b);
                let (h, r) = std::mem::take(&mut h_rest).split_at_mut(if HIST { len } else { 0 });
                hist_blocks.push(h);
                h_rest = r;
                let (f, r) = std::mem::take(&mut f_rest).split_at_mut(len);
                pf_blocks.push(f);
                f_rest = r;
                let (l, r) = std::mem::take(&mut l_rest).split_at_mut(len);
                pl_blocks.push(l);
                l_rest = r;
            }
        }
        let arch = self.arch;
        let pair_latch = PassLatch::new(nblocks);
        let start = Instant::now();
        let worst_pairs = p
            .force
            .par_chunks_mut(block)
            .zip(p.torque.par_chunks_mut(block))
            .zip(hist_blocks.into_par_iter())
            .zip(pf_blocks.into_par_iter().zip(pl_blocks.into_par_iter()))
            .enumerate()
            .map(|(b, (((f_out, t_out), hist), (pf, pl)))| {
                let worst = arch.dispatch(BlockPass::<HIST, UPDATE, FIXED> {
                    law,
                    base_i: b * block,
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
                    shifts: &shifts,
                    f_out,
                    t_out,
                    hist,
                    pf,
                    pl,
                });
                pair_latch.finish(b);
                worst
            })
            .reduce(|| (0.0, 0, 0), worse);
        let paired = Instant::now();
        let (rev_offsets, rev_entry) = (&list.rev_offsets, &list.rev_entry);
        let (pair_force, pair_lever) = (&self.pair_force, &self.pair_lever);
        let near_walls = &self.near_walls[..n];
        let (wall_slot, slots) = (&self.wall_slot, p.wall_slots);
        // Cut finer than the pair pass's blocks (see GRAIN_CHUNK).
        let chunk = GRAIN_CHUNK;
        let mut ws_chunks = Vec::with_capacity(n.div_ceil(chunk));
        {
            let mut rest: &mut [[f64; 3]] = &mut p.wall_shear;
            for c in 0..n.div_ceil(chunk) {
                let len = slots * (chunk.min(n - c * chunk));
                let (w, r) = std::mem::take(&mut rest).split_at_mut(len);
                ws_chunks.push(w);
                rest = r;
            }
        }
        let kick = &self.kick[..n];
        let walls_latch = PassLatch::new(n.div_ceil(chunk));
        let worst_walls = p
            .force
            .par_chunks_mut(chunk)
            .zip(p.torque.par_chunks_mut(chunk))
            .zip(p.vel.par_chunks_mut(chunk))
            .zip(p.omega.par_chunks_mut(chunk))
            .zip(ws_chunks.into_par_iter())
            .enumerate()
            .map(|(c, ((((f_out, t_out), v_out), w_out), shear))| {
                let mut worst: Worst = (0.0, 0, 0);
                // The chunk's slices of the per-grain arrays zipped rather than indexed: no
                // bounds check per grain.
                let range = c * chunk..(c * chunk + f_out.len()).min(n);
                let sums = f_out.iter_mut().zip(t_out.iter_mut());
                let spins = v_out.iter_mut().zip(w_out.iter_mut());
                let grains = pos[range.clone()].iter().zip(&radius[range.clone()]);
                let own = mass[range.clone()].iter().zip(&kick[range.clone()]);
                let reach = near_walls[range.clone()]
                    .iter()
                    .zip(rev_offsets[range.start..=range.end].windows(2));
                let all = sums.zip(spins).zip(grains.zip(own).zip(reach));
                for (local, (((f, t), (v, w)), (((&xj, &rj), (&mj, &kj)), (&walls, rev)))) in
                    all.enumerate()
                {
                    let j = range.start + local;
                    let (vj, wj) = (*v, *w);
                    for &k in &rev_entry[rev[0]..rev[1]] {
                        let (fk, lk) = (pair_force[k as usize], pair_lever[k as usize]);
                        sub_assign(f, fk);
                        sub_scaled(t, rj, lk);
                    }
                    let mut mask = walls;
                    while mask != 0 {
                        let w_idx = mask.trailing_zeros() as usize;
                        mask &= mask - 1;
                        let history = wall_slot[w_idx].map(|s| &mut shear[local * slots + s]);
                        let wall = &cfg.walls[w_idx];
                        if let Some((c, overlap)) =
                            wall.contact(xj, vj, wj, rj, mj, history, UPDATE)
                        {
                            // As LAMMPS: the contact's normal and tangential parts summed, then
                            // added to the grain.
                            let fw = std::array::from_fn(|k| c.normal[k] + c.tangential[k]);
                            add_assign(f, fw);
                            sub_scaled(t, rj, c.torque_lever);
                            let frac = overlap / rj;
                            if frac > worst.0 {
                                worst = worse(worst, (frac, ids[j], -(w_idx as i64) - 1));
                            }
                        }
                    }
                    if FIXED && fixed[j] {
                        // `fix freeze`: no force, no torque; not integrated.
                        *f = [0.0; 3];
                        *t = [0.0; 3];
                    } else {
                        add_assign(f, cfg.body.force(mj, xj));
                        if UPDATE {
                            half_kick(kj, *f, *t, v, w);
                        }
                    }
                }
                walls_latch.finish(c);
                worst
            })
            .reduce(|| (0.0, 0, 0), worse);
        self.phase_times.pairs += (paired - start).as_secs_f64();
        self.phase_times.walls_gravity_and_kick += paired.elapsed().as_secs_f64();
        worse(worst_pairs, worst_walls)
    }

    /// The touching pairs now, each once, with normal and tangential force on the first
    /// particle, as `compute pair/local` reports them (the history is read, not advanced).
    pub fn contacts(&self) -> Vec<ContactRecord> {
        let p = &self.particles;
        let list = &self.list;
        let law = self.config.law;
        let period = self.config.domain.periods();
        let with_history = !list.history.is_empty();
        let mut out = Vec::new();
        for i in 0..p.len() {
            for k in list.offsets[i]..list.offsets[i + 1] {
                let j = list.neigh[k] as usize;
                let mut del: [f64; 3] = std::array::from_fn(|d| p.pos[i][d] - p.pos[j][d]);
                Domain::min_image(&period, &mut del);
                let rsq = del[0] * del[0] + del[1] * del[1] + del[2] * del[2];
                let radsum = p.radius[i] + p.radius[j];
                if rsq >= radsum * radsum {
                    continue;
                }
                let vr = [
                    p.vel[i][0] - p.vel[j][0],
                    p.vel[i][1] - p.vel[j][1],
                    p.vel[i][2] - p.vel[j][2],
                ];
                let meff = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
                let mut h = if with_history {
                    list.history[k]
                } else {
                    [0.0; 3]
                };
                let shear = if with_history { Some(&mut h) } else { None };
                let pf = law.force(
                    del,
                    rsq,
                    p.radius[i],
                    p.radius[j],
                    vr,
                    p.omega[i],
                    p.omega[j],
                    meff,
                    shear,
                    false,
                );
                out.push(ContactRecord {
                    id_i: p.id[i],
                    id_j: p.id[j],
                    dist: rsq.sqrt(),
                    branch: del,
                    normal: pf.normal,
                    tangential: pf.tangential,
                });
            }
        }
        out
    }

    /// The grains touching a wall now, with the wall's forces on them (the history read, not
    /// advanced), in particle order then wall order.
    pub fn wall_contacts(&self) -> Vec<WallContact> {
        let p = &self.particles;
        let mut out = Vec::new();
        for i in 0..p.len() {
            for (w, wall) in self.config.walls.iter().enumerate() {
                let mut h = self.wall_slot[w].map(|s| p.wall_shear[i * p.wall_slots + s]);
                let (x, v, omega) = (p.pos[i], p.vel[i], p.omega[i]);
                if let Some((c, _)) =
                    wall.contact(x, v, omega, p.radius[i], p.mass[i], h.as_mut(), false)
                {
                    out.push(WallContact {
                        id: p.id[i],
                        wall: w,
                        normal: c.normal,
                        tangential: c.tangential,
                    });
                }
            }
        }
        out
    }

    /// The mobile particles now as a frame sorted by id (columns of the deck's `dump custom`:
    /// radius, mass, x, v, and omega in `extra` as `omegax`, `omegay`, `omegaz`). Fixed
    /// grains are left out, as the chute deck dumps only its flowing group.
    pub fn particle_frame(&self) -> ParticleFrame {
        let p = &self.particles;
        let mut order: Vec<usize> = (0..p.len()).filter(|&i| !p.fixed[i]).collect();
        order.sort_by_key(|&i| p.id[i]);
        let d = &self.config.domain;
        let flag = |k: usize| {
            if d.periodic[k] {
                "pp".to_string()
            } else {
                "ff".to_string()
            }
        };
        let mut frame = ParticleFrame {
            timestep: self.step,
            time: Some(self.time),
            sim_box: SimBox {
                lo: d.lo,
                hi: d.hi,
                tilt: None,
                boundary: [flag(0), flag(1), flag(2)],
            },
            id: order.iter().map(|&i| p.id[i]).collect(),
            atom_type: Some(vec![1; order.len()]),
            radius: Some(order.iter().map(|&i| p.radius[i]).collect()),
            mass: Some(order.iter().map(|&i| p.mass[i]).collect()),
            pos: order.iter().map(|&i| p.pos[i]).collect(),
            vel: Some(order.iter().map(|&i| p.vel[i]).collect()),
            extra: Default::default(),
        };
        for (k, name) in ["omegax", "omegay", "omegaz"].iter().enumerate() {
            frame.extra.insert(
                name.to_string(),
                order.iter().map(|&i| p.omega[i][k]).collect(),
            );
        }
        frame
    }
}

/// Half period (s) of a damped oscillator, infinite when overdamped.
fn half_period(k: f64, gamma: f64, m: f64) -> f64 {
    let w2 = k / m - 0.25 * gamma * gamma;
    if w2 > 0.0 {
        std::f64::consts::PI / w2.sqrt()
    } else {
        f64::INFINITY
    }
}
