//! The wedge protocol of paper Sec. III on the native engine, phase for phase as
//! `lammps_inputs/wedge.in` runs it: lattice fill (y spacing dividing L_y), settle; cut the
//! top to the arc r = r2'; settle; open the orifice; start-up; flow collection until
//! `collect_exit_particles` grains have left; close (after deleting the grains in the orifice);
//! settle; static collection. Grains whose centres have passed the orifice plane are deleted
//! every 1e-4 s, as the deck's `fix evaporate` does.
//!
//! The fill layout ([`WedgeLayout`]) is derived from the deck's parameters
//! ([`crate::scene::WedgeParams`]), so both engines start from statistically the same bed.
//!
//! The driver is a state machine over the phases ([`ProtocolState`]: the phase, the steps of
//! its current leg, what has been counted), so that a run saved to a restart file
//! ([`crate::dem::restart`]) continues at the step where it stopped.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use super::body_force::BodyForce;
use super::contact::PairLaw;
use super::engine::{DeepOverlap, Engine, EngineConfig, PhaseTimes};
use super::error::DemError;
use super::neighbor::Domain;
use super::output::{CountRecord, FrameSink, add_stress_columns};
use super::phase::Phase;
use super::restart::{RestartFile, RestartPolicy};
use super::state::Particles;
use super::walls::PlaneWall;
use crate::scene::{HopperScene, WedgeParams};

/// Fill, box and phase lengths derived from a scene (CGS; steps from the protocol and dt).
#[derive(Debug, Clone, PartialEq)]
pub struct WedgeLayout {
    /// cos and sin of theta_w / 2.
    pub cos_a: f64,
    /// sin(theta_w / 2).
    pub sin_a: f64,
    /// Orifice plane z (cm).
    pub z_exit: f64,
    /// Arc cut radius r2' (cm).
    pub r_cut: f64,
    /// Lattice spacings (cm); `a[1]` divides L_y.
    pub a: [f64; 3],
    /// Jitter amplitude in x and z (cm).
    pub jitter: f64,
    /// Distance of the fill region from the walls and the plate (cm).
    pub shrink: f64,
    /// Lattice fill between these heights (cm).
    pub z_fill: [f64; 2],
    /// Deletion plane (cm).
    pub z_delete: f64,
    /// Verlet skin (cm; the deck's `neighbor`).
    pub skin: f64,
    /// Box.
    pub domain: Domain,
    /// Steps of the phases: settle fill, settle cut, start-up, sample interval, settle closed,
    /// static, count interval, deletion interval.
    pub n_settle_fill: u64,
    /// Steps after the cut.
    pub n_settle_cut: u64,
    /// Steps of start-up.
    pub n_startup: u64,
    /// Steps between samples.
    pub n_sample: u64,
    /// Upper bound on flow collection, in samples.
    pub n_collect_chunks: u64,
    /// Steps of settling after closing.
    pub n_settle_closed: u64,
    /// Steps of static collection.
    pub n_static: u64,
    /// Steps between N(t) records.
    pub n_count: u64,
    /// Steps between deletions.
    pub n_delete: u64,
}

impl WedgeLayout {
    /// Derives the layout from the deck's parameters ([`WedgeParams`]), so that the native
    /// engine and `wedge.in` fill, cut and time the same bed; refuses what the deck refuses
    /// (a slab thinner than a grain, a box reaching the apex).
    pub fn from_scene(scene: &HopperScene) -> Result<Self, DemError> {
        let w = WedgeParams::from_scene(scene).map_err(|e| DemError::Invalid(e.to_string()))?;
        Ok(Self {
            cos_a: w.cos_a,
            sin_a: w.sin_a,
            z_exit: w.z_exit,
            r_cut: w.r_cut,
            a: [w.a_x, w.a_y, w.a_z],
            jitter: w.jitter,
            shrink: w.off_x.hypot(w.off_z),
            z_fill: [w.z_fill_lo, w.z_fill_hi],
            z_delete: w.z_delete,
            skin: w.skin,
            domain: Domain {
                lo: [w.x_lo, 0.0, w.z_lo],
                hi: [w.x_hi, w.l_y, w.z_hi],
                periodic: [false, true, false],
            },
            n_settle_fill: w.n_settle_fill,
            n_settle_cut: w.n_settle_cut,
            n_startup: w.n_startup,
            n_sample: w.n_sample,
            n_collect_chunks: w.n_collect_chunks,
            n_settle_closed: w.n_settle_closed,
            n_static: w.n_static,
            n_count: w.n_count,
            n_delete: w.n_delete,
        })
    }

    /// The lattice fill: sites `((i + 1/2) a_x, (j + 1/2) a_y, (k + 1/2) a_z)` inside the
    /// wedge shrunk by `shrink` and between the fill heights, jittered in x and z, diameters
    /// uniform in the polydisperse range, ids from 1 in creation order, and random velocity
    /// components uniform in +-sqrt(g d_p) (as the deck: without motion in y the lattice's
    /// y planes, farther apart than a diameter, would settle as independent 2-D layers).
    pub fn fill(&self, scene: &HopperScene) -> Particles {
        let mut rng = Pcg64::seed_from_u64(scene.seed);
        let (d_min, d_max) = scene.particles.diameter_range();
        let [ax, ay, az] = self.a;
        let (off_x, off_z) = (self.shrink * self.cos_a, self.shrink * self.sin_a);
        let inside = |x: f64, z: f64| {
            (x - off_x) * self.cos_a + (z - off_z) * self.sin_a >= 0.0
                && (x + off_x) * -self.cos_a + (z - off_z) * self.sin_a >= 0.0
                && z >= self.z_fill[0]
                && z <= self.z_fill[1]
        };
        let ny = (scene.geometry.l_y / ay).round() as i64;
        let kmax = (self.z_fill[1] / az).ceil() as i64;
        let imax = (self.domain.hi[0] / ax).ceil() as i64;
        let mut sites = Vec::new();
        for k in 0..=kmax {
            for j in 0..ny {
                for i in -imax..=imax {
                    let (x, y, z) = (
                        (i as f64 + 0.5) * ax,
                        (j as f64 + 0.5) * ay,
                        (k as f64 + 0.5) * az,
                    );
                    if inside(x, z) {
                        sites.push([x, y, z]);
                    }
                }
            }
        }
        let v_fill = (scene.g * scene.particles.d_p).sqrt();
        let mut p = Particles::default();
        for (n, s) in sites.into_iter().enumerate() {
            let dx = self.jitter * (2.0 * rng.random::<f64>() - 1.0);
            let dz = self.jitter * (2.0 * rng.random::<f64>() - 1.0);
            let d = d_min + (d_max - d_min) * rng.random::<f64>();
            let v: [f64; 3] = std::array::from_fn(|_| v_fill * (2.0 * rng.random::<f64>() - 1.0));
            let m = scene.particles.mass_of(d);
            p.push(n as u64 + 1, [s[0] + dx, s[1], s[2] + dz], v, 0.5 * d, m);
        }
        p
    }
}

/// Index of the orifice plate among the walls.
pub const PLATE: usize = 2;

/// The engine set up for a scene: walls (left and right with the scene's mu_w, the smooth
/// plate), radial gravity, periodic y.
pub fn engine_for(
    scene: &HopperScene,
    layout: &WedgeLayout,
    particles: Particles,
) -> Result<Engine, DemError> {
    Engine::new(engine_config(scene, layout), particles)
}

/// The engine configuration of a scene: walls, contact law, radial gravity, box.
pub fn engine_config(scene: &HopperScene, layout: &WedgeLayout) -> EngineConfig {
    // The side walls carry the scene's friction mu_w, the orifice plate none.
    let side = PairLaw::wall(&scene.wall, scene.wall.mu_w, scene.dt);
    let walls = vec![
        PlaneWall::new([0.0; 3], [layout.cos_a, 0.0, layout.sin_a], side),
        PlaneWall::new([0.0; 3], [-layout.cos_a, 0.0, layout.sin_a], side),
        PlaneWall::smooth(
            [0.0, 0.0, layout.z_exit],
            [0.0, 0.0, 1.0],
            &scene.wall,
            scene.dt,
        ),
    ];
    EngineConfig {
        law: PairLaw::new(&scene.contact, scene.dt),
        walls,
        body: BodyForce::Radial { g: scene.g },
        domain: layout.domain,
        skin: layout.skin,
    }
}

/// Progress of a run, for a progress bar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Current phase.
    pub phase: Phase,
    /// Steps so far.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Grains above the orifice.
    pub n_hopper: usize,
    /// Grains in the simulation.
    pub n_all: usize,
    /// Particle-steps per wall-clock second since the start.
    pub particle_steps_per_s: f64,
    /// Upper estimate of the total steps.
    pub estimated_steps: u64,
}

impl Progress {
    /// One line for a progress bar: simulated time, phase, grains in the hopper, speed.
    pub fn message(&self) -> String {
        format!(
            "t = {:.4} s  phase {}  N_hopper = {}  {:.2e} particle-steps/s",
            self.time,
            self.phase.name(),
            self.n_hopper,
            self.particle_steps_per_s
        )
    }
}

/// What a run did.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WedgeSummary {
    /// Steps taken.
    pub steps: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Grains created by the fill.
    pub particles_filled: usize,
    /// Grains after the arc cut.
    pub particles_after_cut: usize,
    /// Grains at the end.
    pub particles_final: usize,
    /// Grains that left during the flow collection.
    pub exited_during_collection: u64,
    /// Flow collection window (s).
    pub flow_window_s: [f64; 2],
    /// Mass that left during the collection divided by its duration (g/s).
    pub mass_flow_rate: f64,
    /// Frames sampled.
    pub frames: usize,
    /// Neighbour-list builds.
    pub rebuilds: u64,
    /// Particle-steps.
    pub particle_steps: f64,
    /// Wall-clock time (s).
    pub wall_seconds: f64,
    /// Of `wall_seconds`, the engine's stages (s): the rest went to the protocol's own work
    /// (finding the grains below the orifice, counting, writing frames and restart files).
    #[serde(default)]
    pub stage_seconds: PhaseTimes,
    /// True when stopped by the caller (Ctrl-C) before the end.
    pub interrupted: bool,
    /// The deepest contact beyond a tenth of a radius, if the run had one (the orifice plate
    /// closing under fast grains, for example).
    pub deepest_overlap: Option<DeepOverlap>,
}

/// The start of the flow collection.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FlowStart {
    /// Simulated time (s).
    pub time: f64,
    /// Grains that had left by then.
    pub exited: u64,
    /// Their mass (g).
    pub exited_mass: f64,
    /// Grains above the orifice plane at which the collection ends.
    pub target: usize,
}

/// Where a run is in the protocol and what it has counted: with the engine's state, all
/// that a restart file needs to continue the run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProtocolState {
    /// The current phase.
    pub phase: Phase,
    /// Steps taken in the current leg: a settling phase, or one sample interval of a
    /// collection.
    pub leg_steps: u64,
    /// Legs finished in the current phase (the sample intervals of a collection).
    pub legs: u64,
    /// The start of the flow collection, once it has started.
    pub flow_start: Option<FlowStart>,
    /// Grains that left during the flow phase so far.
    pub exited: u64,
    /// Their mass (g).
    pub exited_mass: f64,
    /// Frames sampled.
    pub frames: usize,
    /// Particle-steps so far.
    pub particle_steps: f64,
    /// Wall-clock seconds of the run's earlier sittings, up to their last restart file.
    pub wall_seconds_before: f64,
    /// Of those, the engine's stages.
    #[serde(default)]
    pub stage_seconds_before: PhaseTimes,
    /// The summary as far as the protocol has filled it.
    pub summary: WedgeSummary,
}

/// A wedge run in progress.
pub struct WedgeRun<'a> {
    /// The scene.
    pub scene: HopperScene,
    /// Its layout.
    pub layout: WedgeLayout,
    /// The engine.
    pub engine: Engine,
    /// Where the protocol is.
    pub state: ProtocolState,
    sink: &'a mut dyn FrameSink,
    stop: &'a AtomicBool,
    progress: &'a mut dyn FnMut(&Progress),
    restart: Option<RestartPolicy>,
    started: Instant,
    last_restart: Instant,
    particle_steps_at_start: f64,
}

impl<'a> WedgeRun<'a> {
    /// Fills the wedge and builds the engine.
    pub fn new(
        scene: &HopperScene,
        sink: &'a mut dyn FrameSink,
        stop: &'a AtomicBool,
        progress: &'a mut dyn FnMut(&Progress),
    ) -> Result<Self, DemError> {
        let layout = WedgeLayout::from_scene(scene)?;
        let particles = layout.fill(scene);
        let engine = engine_for(scene, &layout, particles)?;
        let state = ProtocolState {
            phase: Phase::FillSettle,
            leg_steps: 0,
            legs: 0,
            flow_start: None,
            exited: 0,
            exited_mass: 0.0,
            frames: 0,
            particle_steps: 0.0,
            wall_seconds_before: 0.0,
            stage_seconds_before: PhaseTimes::default(),
            summary: WedgeSummary {
                particles_filled: engine.len(),
                ..WedgeSummary::default()
            },
        };
        Ok(Self::assemble(
            scene, layout, engine, state, sink, stop, progress,
        ))
    }

    /// Continues the run saved in `restart` where it was saved: the steps that follow are
    /// the ones the saved run would have taken, bit for bit.
    pub fn resume(
        restart: RestartFile<ProtocolState>,
        sink: &'a mut dyn FrameSink,
        stop: &'a AtomicBool,
        progress: &'a mut dyn FnMut(&Progress),
    ) -> Result<Self, DemError> {
        let scene = restart.scene;
        let layout = WedgeLayout::from_scene(&scene)?;
        let engine = Engine::from_state(engine_config(&scene, &layout), restart.engine)?;
        Ok(Self::assemble(
            &scene,
            layout,
            engine,
            restart.protocol,
            sink,
            stop,
            progress,
        ))
    }

    fn assemble(
        scene: &HopperScene,
        layout: WedgeLayout,
        engine: Engine,
        state: ProtocolState,
        sink: &'a mut dyn FrameSink,
        stop: &'a AtomicBool,
        progress: &'a mut dyn FnMut(&Progress),
    ) -> Self {
        let now = Instant::now();
        Self {
            scene: scene.clone(),
            layout,
            engine,
            particle_steps_at_start: state.particle_steps,
            state,
            sink,
            stop,
            progress,
            restart: None,
            started: now,
            last_restart: now,
        }
    }

    /// Writes a restart file as `policy` says, and when the run is stopped by the caller.
    /// The file is removed when the run completes.
    pub fn with_restart(mut self, policy: RestartPolicy) -> Self {
        self.restart = Some(policy);
        self
    }

    /// Grains above the orifice plane.
    pub fn n_hopper(&self) -> usize {
        let z = self.layout.z_exit;
        self.engine
            .particles
            .pos
            .iter()
            .filter(|x| x[2] >= z)
            .count()
    }

    fn estimated_steps(&self) -> u64 {
        let l = &self.layout;
        l.n_settle_fill
            + l.n_settle_cut
            + l.n_startup
            + l.n_collect_chunks * l.n_sample
            + l.n_settle_closed
            + l.n_static
    }

    fn report(&mut self) {
        let pr = Progress {
            phase: self.state.phase,
            step: self.engine.step,
            time: self.engine.time,
            n_hopper: self.n_hopper(),
            n_all: self.engine.len(),
            particle_steps_per_s: (self.state.particle_steps - self.particle_steps_at_start)
                / self.started.elapsed().as_secs_f64().max(1e-9),
            estimated_steps: self.estimated_steps(),
        };
        (self.progress)(&pr);
    }

    /// Runs the current leg to `n` steps with deletion below the exit and N(t) records;
    /// false when interrupted (after writing the restart file, if the run keeps one).
    fn advance(&mut self, n: u64) -> Result<bool, DemError> {
        while self.state.leg_steps < n {
            if self.stop.load(Ordering::Relaxed) {
                self.write_restart()?;
                return Ok(false);
            }
            self.state.particle_steps += self.engine.len() as f64;
            self.engine.step()?;
            self.state.leg_steps += 1;
            let step = self.engine.step;
            if step % self.layout.n_delete == 0 {
                let z_del = self.layout.z_delete;
                let mass: f64 = (0..self.engine.len())
                    .filter(|&i| self.engine.particles.pos[i][2] < z_del)
                    .map(|i| self.engine.particles.mass[i])
                    .sum();
                let gone = self.engine.delete_where(|p, i| p.pos[i][2] < z_del)?;
                if self.state.phase == Phase::Flow {
                    self.state.exited += gone.len() as u64;
                    self.state.exited_mass += mass;
                }
            }
            if step % self.layout.n_count == 0 {
                let rec = CountRecord {
                    step,
                    time: self.engine.time,
                    n_all: self.engine.len(),
                    n_hopper: self.n_hopper(),
                    phase: self.state.phase,
                };
                self.sink.count(&rec)?;
            }
            if step % 1000 == 0 {
                self.report();
                let due = self
                    .restart
                    .as_ref()
                    .is_some_and(|r| self.last_restart.elapsed() >= r.every);
                if due {
                    self.write_restart()?;
                }
            }
        }
        self.state.leg_steps = 0;
        Ok(true)
    }

    /// The restart file of the run as it is now, if it keeps one; the sink is flushed first,
    /// so that the run folder holds everything up to it.
    fn write_restart(&mut self) -> Result<(), DemError> {
        let Some(policy) = &self.restart else {
            return Ok(());
        };
        self.sink.flush()?;
        let mut protocol = self.state.clone();
        protocol.wall_seconds_before += self.started.elapsed().as_secs_f64();
        protocol.stage_seconds_before =
            protocol.stage_seconds_before.plus(&self.engine.phase_times);
        RestartFile::new(&self.scene, protocol, self.engine.state()).write(&policy.path)?;
        self.last_restart = Instant::now();
        Ok(())
    }

    fn sample(&mut self) -> Result<(), DemError> {
        let contacts = self.engine.contacts();
        let mut frame = self.engine.particle_frame();
        add_stress_columns(&mut frame, &contacts);
        self.sink.frame(self.state.phase, &frame, &contacts)?;
        self.state.frames += 1;
        Ok(())
    }

    /// Starts `phase` at its first leg.
    fn enter(&mut self, phase: Phase) {
        self.state.phase = phase;
        self.state.leg_steps = 0;
        self.state.legs = 0;
    }

    /// Runs the whole protocol, or what is left of it.
    pub fn run(mut self) -> Result<WedgeSummary, DemError> {
        let result = self.run_phases();
        self.sink.finish()?;
        let done = result?;
        if let (true, Some(policy)) = (done, &self.restart) {
            match std::fs::remove_file(&policy.path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(DemError::Io {
                        path: policy.path.display().to_string(),
                        source: e,
                    });
                }
                _ => {}
            }
        }
        self.report();
        let mut summary = self.state.summary.clone();
        summary.steps = self.engine.step;
        summary.time = self.engine.time;
        summary.particles_final = self.engine.len();
        summary.frames = self.state.frames;
        summary.rebuilds = self.engine.rebuilds;
        summary.particle_steps = self.state.particle_steps;
        summary.wall_seconds =
            self.state.wall_seconds_before + self.started.elapsed().as_secs_f64();
        summary.stage_seconds = self
            .state
            .stage_seconds_before
            .plus(&self.engine.phase_times);
        summary.interrupted = !done;
        summary.deepest_overlap = self.engine.deepest_overlap.clone();
        Ok(summary)
    }

    /// The protocol from the current phase on; false when interrupted.
    fn run_phases(&mut self) -> Result<bool, DemError> {
        let l = self.layout.clone();
        loop {
            match self.state.phase {
                Phase::FillSettle => {
                    if !self.advance(l.n_settle_fill)? {
                        return Ok(false);
                    }
                    let z_top = self
                        .engine
                        .particles
                        .pos
                        .iter()
                        .map(|x| x[2])
                        .fold(f64::MIN, f64::max);
                    if z_top < l.r_cut {
                        return Err(DemError::Invalid(format!(
                            "settled bed top z = {z_top} cm is below the cut radius r2' = {} cm: the fill is too low",
                            l.r_cut
                        )));
                    }
                    let r_cut = l.r_cut;
                    self.engine
                        .delete_where(|p, i| p.pos[i][0].hypot(p.pos[i][2]) > r_cut)?;
                    self.state.summary.particles_after_cut = self.engine.len();
                    self.enter(Phase::CutSettle);
                }
                Phase::CutSettle => {
                    if !self.advance(l.n_settle_cut)? {
                        return Ok(false);
                    }
                    self.engine.set_wall_enabled(PLATE, false);
                    self.enter(Phase::Startup);
                }
                Phase::Startup => {
                    if !self.advance(l.n_startup)? {
                        return Ok(false);
                    }
                    self.enter(Phase::Flow);
                    let target = self.n_hopper().saturating_sub(l.n_exit_target(&self.scene));
                    self.state.flow_start = Some(FlowStart {
                        time: self.engine.time,
                        exited: self.state.exited,
                        exited_mass: self.state.exited_mass,
                        target,
                    });
                    self.sample()?;
                }
                Phase::Flow => {
                    let start = self.state.flow_start.ok_or_else(|| {
                        DemError::Invalid("the flow phase has no recorded start".into())
                    })?;
                    while self.state.legs < l.n_collect_chunks {
                        if !self.advance(l.n_sample)? {
                            return Ok(false);
                        }
                        self.sample()?;
                        self.state.legs += 1;
                        if self.n_hopper() <= start.target {
                            break;
                        }
                    }
                    let t1 = self.engine.time;
                    let s = &mut self.state.summary;
                    s.flow_window_s = [start.time, t1];
                    s.exited_during_collection = self.state.exited - start.exited;
                    s.mass_flow_rate =
                        (self.state.exited_mass - start.exited_mass) / (t1 - start.time);
                    let z_close = l.z_exit + self.scene.particles.diameter_range().1 * 0.5;
                    self.engine.delete_where(|p, i| p.pos[i][2] < z_close)?;
                    self.engine.set_wall_enabled(PLATE, true);
                    self.enter(Phase::ClosedSettle);
                }
                Phase::ClosedSettle => {
                    if !self.advance(l.n_settle_closed)? {
                        return Ok(false);
                    }
                    self.enter(Phase::Static);
                    self.sample()?;
                }
                Phase::Static => {
                    // Sample intervals, the last one possibly short (and then not sampled).
                    loop {
                        let left = l.n_static.saturating_sub(self.state.legs * l.n_sample);
                        if left == 0 {
                            return Ok(true);
                        }
                        let chunk = left.min(l.n_sample);
                        if !self.advance(chunk)? {
                            return Ok(false);
                        }
                        self.state.legs += 1;
                        if chunk == l.n_sample {
                            self.sample()?;
                        }
                    }
                }
            }
        }
    }
}

impl WedgeLayout {
    /// Grains that must leave during the flow collection (the scene's protocol).
    pub fn n_exit_target(&self, scene: &HopperScene) -> usize {
        scene.protocol.collect_exit_particles as usize
    }
}
