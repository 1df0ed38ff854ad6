//! LAMMPS against the native engine on one configuration, force for force: the same grains
//! must feel the same forces and torques, and follow the same trajectory for a few hundred
//! steps; once with the paper's smooth walls and once with side walls of friction mu_w = 0.5
//! (LAMMPS `fix wall/gran/region hooke/history`), where grains slide on the walls.
//!
//! The configuration: the lower part (r < r1 + 15 d_p) of the committed LAMMPS S2-ci static
//! bed (`reference_data/lammps/S2-ci`, first static frame): dense, polydisperse, resting on
//! both side walls and on the orifice plate. Every grain gets a random velocity kick of
//! amplitude 0.1 sqrt(g d_p) per component and a random spin of amplitude 0.1 sqrt(g d_p) / R,
//! so that normal damping acts, tangential springs load and some contacts slide. It is written
//! as a LAMMPS data file at full precision and read by both engines
//! (`hopper_fit::dem::read_data_file` and `read_data`); LAMMPS runs
//! `lammps_inputs/checks/forces.in` (the pair law, walls, plate and radial gravity of
//! wedge.in through the same include files).
//!
//! Norms: per grain, `|F_lammps - F_native| / max(|F_native|, m g)` and
//! `|T_lammps - T_native| / max(|T_native|, m g R)` (the grain's own weight and weight times
//! radius are the scales), maxima over all grains; positions as max |dx| / d_p.
//!
//! LAMMPS semantics: step 0 is written during the setup of the run, whose force evaluation
//! does not advance the pair history (`pair_gran_hooke_history.cpp`: `shearupdate = 0` when
//! `update->setupflag`); the native engine's setup (`Engine::new`) does the same, so at step 0
//! every tangential force and torque is zero in both, and the tangential law is first tested
//! at step 1 (one history increment).

mod lammps_support;

use std::collections::HashMap;
use std::path::Path;
use std::sync::OnceLock;

use hopper_fit::deck::write_wedge_deck;
use hopper_fit::dem::wedge::{WedgeLayout, engine_for};
use hopper_fit::dem::{DataFile, Engine, read_data_file, write_data_file};
use hopper_fit::frame::ParticleFrame;
use hopper_fit::io::{DumpCustomReader, DumpLocalReader, LocalFrame};
use hopper_fit::scene::HopperScene;
use hopper_fit::scene::WedgeParams;
use lammps_support::{lammps_venv, repo, run_lmp};
use rand::{Rng, SeedableRng};

/// Steps of the trajectory.
const N_STEPS: u64 = 300;
/// Every step is compared up to this one ...
const N_DENSE: u64 = 10;
/// ... then every this many steps.
const N_EVERY: u64 = 10;
/// Contacts are compared every this many steps.
const N_CONTACTS: u64 = 50;
/// Force and torque agreement required over the dense steps (per-grain norm above).
const FORCE_TOL: f64 = 1e-10;
/// Per-contact agreement, |dF| / max(|F|, m g) with the mean grain weight: a position that
/// differs by one ulp moves an overlap-driven force by kn ulp(x), 2.8e-10 m g at y = 0.5 cm
/// (the periodic image is formed in a different order in each engine).
const CONTACT_TOL: f64 = 1e-9;
/// Position agreement required over the whole trajectory, as max |dx| / d_p. Two correct
/// engines that add the same terms in different orders part at round-off (1e-16) and the
/// difference grows by chaos in the dense bed; over 300 steps (6 binary collision times) it
/// stays far below this (measured 4.1e-14); a 1 % error in kt moves grains by 2.7e-6 d_p
/// within 50 steps.
const TRAJECTORY_TOL: f64 = 1e-12;

/// Friction of the side walls in the frictional case (the paper's Fig. 17).
const MU_W: f64 = 0.5;

/// The side walls of a case.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Walls {
    /// The paper's frictionless walls.
    Smooth,
    /// Side walls of friction [`MU_W`].
    Frictional,
}

/// The scene of the committed reference run, with the case's side walls.
fn scene(walls: Walls) -> HopperScene {
    let text =
        std::fs::read_to_string(repo().join("reference_data/lammps/S2-ci/scene.toml")).unwrap();
    let mut s: HopperScene = toml::from_str(&text).unwrap();
    if walls == Walls::Frictional {
        s.wall.mu_w = MU_W;
    }
    s
}

/// The configuration (see the module doc), in the deck's box.
fn write_configuration(scene: &HopperScene, path: &Path) {
    let dumps = repo().join("reference_data/lammps/S2-ci/dumps/static.*.particles.gz");
    let frame: ParticleFrame = DumpCustomReader::open_many(&[dumps.to_str().unwrap()])
        .unwrap()
        .next()
        .unwrap()
        .unwrap();
    let r_keep = scene.geometry.r1() + 15.0 * scene.particles.d_p;
    let kick = 0.1 * (scene.g * scene.particles.d_p).sqrt();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(6);
    let mut u = move || 2.0 * rng.random::<f64>() - 1.0;
    let radius = frame.radius.as_ref().unwrap();
    let vel = frame.vel.as_ref().unwrap();
    let omega: Vec<&Vec<f64>> = ["omegax", "omegay", "omegaz"]
        .iter()
        .map(|c| &frame.extra[*c])
        .collect();
    let mut p = hopper_fit::dem::Particles::default();
    for i in 0..frame.len() {
        let x = frame.pos[i];
        if x[0].hypot(x[2]) >= r_keep {
            continue;
        }
        let r = radius[i];
        let v: [f64; 3] = std::array::from_fn(|k| vel[i][k] + kick * u());
        p.push(frame.id[i], x, v, r, scene.particles.mass_of(2.0 * r));
        let w: [f64; 3] = std::array::from_fn(|k| omega[k][i] + kick / r * u());
        *p.omega.last_mut().unwrap() = w;
    }
    let w = WedgeParams::from_scene(scene).unwrap();
    write_data_file(
        path,
        "hopper-fit consistency check: lower part of the S2-ci static bed, kicked",
        [w.x_lo, 0.0, w.z_lo],
        [w.x_hi, w.l_y, w.z_hi],
        &p,
    )
    .unwrap();
}

/// One LAMMPS run per case, shared by the checks of this file (kept in memory: a static is
/// never dropped, so its folder is removed as soon as it has been read).
struct LammpsRun {
    config: DataFile,
    frames: Vec<ParticleFrame>,
    contacts: Vec<LocalFrame>,
    seconds: f64,
}

fn lammps_run(walls: Walls) -> Option<&'static LammpsRun> {
    static SMOOTH: OnceLock<Option<LammpsRun>> = OnceLock::new();
    static FRICTIONAL: OnceLock<Option<LammpsRun>> = OnceLock::new();
    let cell = match walls {
        Walls::Smooth => &SMOOTH,
        Walls::Frictional => &FRICTIONAL,
    };
    cell.get_or_init(|| {
        let venv = lammps_venv("consistency_forces")?;
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().to_path_buf();
        let s = scene(walls);
        write_wedge_deck(&s, &dir, true).unwrap();
        std::fs::copy(
            repo().join("lammps_inputs/checks/forces.in"),
            dir.join("forces.in"),
        )
        .unwrap();
        write_configuration(&s, &dir.join("config.data"));
        let t0 = std::time::Instant::now();
        let args = [
            ("n_steps", N_STEPS),
            ("n_dense", N_DENSE),
            ("n_every", N_EVERY),
            ("n_contacts", N_CONTACTS),
        ]
        .map(|(k, v)| format!("-var {k} {v}"))
        .join(" ");
        let args: Vec<&str> = args.split_whitespace().collect();
        run_lmp(&venv, &dir, "forces.in", &args);
        let seconds = t0.elapsed().as_secs_f64();
        let frames: Vec<ParticleFrame> = DumpCustomReader::open(dir.join("dumps/forces.dump"))
            .unwrap()
            .map(Result::unwrap)
            .collect();
        let contacts: Vec<LocalFrame> = DumpLocalReader::open(dir.join("dumps/contacts.dump"))
            .unwrap()
            .map(Result::unwrap)
            .collect();
        let config = read_data_file(&dir.join("config.data")).unwrap();
        drop(tmp);
        Some(LammpsRun {
            config,
            frames,
            contacts,
            seconds,
        })
    })
    .as_ref()
}

/// The native engine on the configuration LAMMPS read, with the scene's contact law.
fn native_engine(scene: &HopperScene, run: &LammpsRun) -> Engine {
    let data = run.config.clone();
    let layout = WedgeLayout::from_scene(scene).unwrap();
    assert_eq!(
        [data.lo, data.hi],
        [layout.domain.lo, layout.domain.hi],
        "box of the data file"
    );
    engine_for(scene, &layout, data.particles).unwrap()
}

/// Largest per-grain differences between a LAMMPS frame and the engine now.
#[derive(Debug, Clone, Copy, Default)]
struct Mismatch {
    /// max |dF| / max(|F|, m g).
    force: f64,
    /// max |dT| / max(|T|, m g R).
    torque: f64,
    /// max |dx| / d_p.
    position: f64,
    /// max |dv| / sqrt(g d_p).
    velocity: f64,
    /// Largest |F| / (m g) (to show what the forces are).
    force_scale: f64,
    /// Largest |T| / (m g R).
    torque_scale: f64,
    /// Id of the grain with the worst force.
    worst: u64,
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn triple(f: &ParticleFrame, names: [&str; 3], i: usize) -> [f64; 3] {
    std::array::from_fn(|k| f.extra[names[k]][i])
}

/// Compares forces, torques, positions and velocities grain by grain (by id).
fn compare(frame: &ParticleFrame, e: &Engine, scene: &HopperScene) -> Mismatch {
    let p = &e.particles;
    assert_eq!(
        frame.timestep, e.step,
        "frame and engine at different steps"
    );
    assert_eq!(frame.len(), p.len(), "step {}: grain counts", e.step);
    let index: HashMap<u64, usize> = p.id.iter().enumerate().map(|(k, &id)| (id, k)).collect();
    let g = scene.g;
    let (d_p, v_scale) = (scene.particles.d_p, (scene.g * scene.particles.d_p).sqrt());
    let vel = frame.vel.as_ref().unwrap();
    let mut m = Mismatch::default();
    for i in 0..frame.len() {
        let k = index[&frame.id[i]];
        let (mass, r) = (p.mass[k], p.radius[k]);
        let f_l = triple(frame, ["fx", "fy", "fz"], i);
        let t_l = triple(frame, ["tqx", "tqy", "tqz"], i);
        let (f_n, t_n) = (p.force[k], p.torque[k]);
        let df = norm(sub(f_l, f_n)) / norm(f_n).max(mass * g);
        let dt = norm(sub(t_l, t_n)) / norm(t_n).max(mass * g * r);
        if df > m.force {
            m.force = df;
            m.worst = frame.id[i];
        }
        m.torque = m.torque.max(dt);
        m.position = m.position.max(norm(sub(frame.pos[i], p.pos[k])) / d_p);
        m.velocity = m.velocity.max(norm(sub(vel[i], p.vel[k])) / v_scale);
        m.force_scale = m.force_scale.max(norm(f_n) / (mass * g));
        m.torque_scale = m.torque_scale.max(norm(t_n) / (mass * g * r));
    }
    m
}

/// Contacts of one engine at one step: by (smaller id, larger id), the normal and tangential
/// force on the smaller id.
type ContactMap = HashMap<(u64, u64), ([f64; 3], [f64; 3])>;

fn lammps_contacts(f: &LocalFrame) -> ContactMap {
    let col = |name: &str| f.column(name).unwrap();
    let (i, j) = (col("c_cp[1]"), col("c_cp[2]"));
    let c: Vec<&[f64]> = (1..=10).map(|k| col(&format!("c_cf[{k}]"))).collect();
    let mut out = ContactMap::new();
    for r in 0..f.len() {
        let (a, b) = (i[r] as u64, j[r] as u64);
        let s = if a < b { 1.0 } else { -1.0 };
        let fnorm = [s * c[4][r], s * c[5][r], s * c[6][r]];
        let ft = [s * c[7][r], s * c[8][r], s * c[9][r]];
        out.insert((a.min(b), a.max(b)), (fnorm, ft));
    }
    out
}

fn native_contacts(e: &Engine) -> ContactMap {
    e.contacts()
        .into_iter()
        .map(|c| {
            let s = if c.id_i < c.id_j { 1.0 } else { -1.0 };
            let scale = |v: [f64; 3]| [s * v[0], s * v[1], s * v[2]];
            (
                (c.id_i.min(c.id_j), c.id_i.max(c.id_j)),
                (scale(c.normal), scale(c.tangential)),
            )
        })
        .collect()
}

/// Contacts at the Coulomb limit |F_t| = mu_p |F_n| (to 1e-9), as the contact dump reports
/// them (history read, not advanced).
fn sliding(c: &ContactMap, mu_p: f64) -> usize {
    c.values()
        .filter(|(n, t)| norm(*t) >= mu_p * norm(*n) * (1.0 - 1e-9) && norm(*t) > 0.0)
        .count()
}

/// Per-contact differences: normal and tangential parts, |dF| / max(|F|, scale), separately
/// for the contacts inside the box and those across the periodic y boundary.
#[derive(Debug, Default)]
struct ContactMismatch {
    normal: f64,
    tangential: f64,
    normal_across: f64,
    tangential_across: f64,
    across: usize,
    /// Contacts only one engine has.
    unmatched: usize,
}

fn compare_contacts(
    a: &ContactMap,
    b: &ContactMap,
    scale: f64,
    across: impl Fn(&(u64, u64)) -> bool,
) -> ContactMismatch {
    let mut m = ContactMismatch::default();
    for (key, (na, ta)) in a {
        let Some((nb, tb)) = b.get(key) else {
            m.unmatched += 1;
            continue;
        };
        let dn = norm(sub(*na, *nb)) / norm(*nb).max(scale);
        let dt = norm(sub(*ta, *tb)) / norm(*tb).max(scale);
        if across(key) {
            m.across += 1;
            m.normal_across = m.normal_across.max(dn);
            m.tangential_across = m.tangential_across.max(dt);
        } else {
            m.normal = m.normal.max(dn);
            m.tangential = m.tangential.max(dt);
        }
    }
    m.unmatched += b.keys().filter(|k| !a.contains_key(k)).count();
    m
}

/// Grains touching each wall (left, right, plate).
fn wall_contacts(pos: &[[f64; 3]], radius: &[f64], e: &Engine) -> [usize; 3] {
    std::array::from_fn(|w| {
        let wall = &e.config.walls[w];
        pos.iter()
            .zip(radius)
            .filter(|(x, r)| {
                let d = wall.distance(**x);
                d > 0.0 && d < **r
            })
            .count()
    })
}

fn same_configuration_same_forces_and_trajectory() {
    forces_and_trajectory_agree(Walls::Smooth);
}

fn frictional_walls_same_forces_and_trajectory() {
    forces_and_trajectory_agree(Walls::Frictional);
}

/// Grains sliding on a frictional wall in the engine now: |F_t| = mu_w |F_n| (to 1e-9).
fn wall_sliding(e: &Engine) -> usize {
    e.wall_contacts()
        .iter()
        .filter(|c| {
            let cap = e.config.walls[c.wall].law.mu_p * norm(c.normal);
            cap > 0.0 && norm(c.tangential) >= cap * (1.0 - 1e-9)
        })
        .count()
}

fn forces_and_trajectory_agree(walls: Walls) {
    let Some(run) = lammps_run(walls) else {
        return;
    };
    let scene = scene(walls);
    let mut e = native_engine(&scene, run);
    eprintln!(
        "consistency_forces: {} grains, LAMMPS {:.1} s for {N_STEPS} steps",
        e.len(),
        run.seconds
    );
    // Masses: LAMMPS derives them from diameter and density as the native reader does.
    let f0 = &run.frames[0];
    let index: HashMap<u64, usize> = e
        .particles
        .id
        .iter()
        .enumerate()
        .map(|(k, &i)| (i, k))
        .collect();
    let mass = f0.mass.as_ref().unwrap();
    let dm = (0..f0.len())
        .map(|i| (mass[i] / e.particles.mass[index[&f0.id[i]]] - 1.0).abs())
        .fold(0.0, f64::max);
    eprintln!("max relative mass difference: {dm:.2e}");
    assert!(dm < 1e-15, "masses differ by {dm:e}");

    // Step 0: the setup forces (no history update).
    let m0 = compare(f0, &e, &scene);
    eprintln!(
        "step 0 (run 0 setup): force {:.2e} (largest |F| = {:.1} m g), torque {:.2e}",
        m0.force, m0.force_scale, m0.torque
    );
    assert!(m0.force < FORCE_TOL, "step 0 force mismatch {m0:?}");
    assert!(m0.torque < FORCE_TOL, "step 0 torque mismatch {m0:?}");
    // Wall and gravity terms on their own: LAMMPS's total minus its pair contacts, against
    // the engine's walls plus gravity.
    let c0 = lammps_contacts(&run.contacts[0]);
    let mut pair_sum: HashMap<u64, [f64; 3]> = HashMap::new();
    for (&(a, b), (n, t)) in &c0 {
        let f = [n[0] + t[0], n[1] + t[1], n[2] + t[2]];
        let ea = pair_sum.entry(a).or_default();
        for k in 0..3 {
            ea[k] += f[k];
        }
        let eb = pair_sum.entry(b).or_default();
        for k in 0..3 {
            eb[k] -= f[k];
        }
    }
    let mut wall_body = 0.0f64;
    let mut n_wall = 0;
    for i in 0..f0.len() {
        let k = index[&f0.id[i]];
        let p = &e.particles;
        let mut native = e.config.body.force(p.mass[k], p.pos[k]);
        // At setup no history has built up: the wall forces are normal only.
        for w in &e.config.walls {
            let (x, v, omega) = (p.pos[k], p.vel[k], p.omega[k]);
            if let Some((c, _)) = w.contact(x, v, omega, p.radius[k], p.mass[k], None, false) {
                n_wall += 1;
                for (f, fw) in native.iter_mut().zip(c.normal) {
                    *f += fw;
                }
            }
        }
        let total = triple(f0, ["fx", "fy", "fz"], i);
        let lammps = sub(total, pair_sum.get(&f0.id[i]).copied().unwrap_or_default());
        // The scale of this difference is the pair force it was separated from.
        let scale = norm(total).max(p.mass[k] * scene.g);
        wall_body = wall_body.max(norm(sub(lammps, native)) / scale);
    }
    eprintln!(
        "step 0 walls + gravity alone ({n_wall} wall contacts): {wall_body:.2e} of max(|F|, m g)"
    );
    assert!(wall_body < FORCE_TOL);

    // The trajectory.
    let mut frames = run.frames.iter().peekable();
    let mut contacts = run.contacts.iter().peekable();
    let mu_p = scene.contact.mu_p;
    let mut sliding_seen = 0;
    let mut wall_seen = [0usize; 3];
    let mut wall_sliding_seen = 0;
    let mut max_pos = 0.0f64;
    eprintln!(
        "| step | force | torque | |dx|/d_p | |dv|/sqrt(g d_p) | contacts L/N | sliding L/N | wall contacts L/N (left, right, plate) |"
    );
    eprintln!("|---|---|---|---|---|---|---|---|");
    loop {
        while frames.peek().is_some_and(|f| f.timestep < e.step) {
            frames.next();
        }
        if let Some(f) = frames.peek().filter(|f| f.timestep == e.step) {
            let m = compare(f, &e, &scene);
            max_pos = max_pos.max(m.position);
            let mut row = format!(
                "| {} | {:.2e} | {:.2e} | {:.2e} | {:.2e} |",
                e.step, m.force, m.torque, m.position, m.velocity
            );
            if let Some(c) = contacts.peek().filter(|c| c.timestep == e.step) {
                let (cl, cn) = (lammps_contacts(c), native_contacts(&e));
                let (sl, sn) = (sliding(&cl, mu_p), sliding(&cn, mu_p));
                let radius: Vec<f64> =
                    f.id.iter()
                        .map(|id| e.particles.radius[index_of(&e, *id)])
                        .collect();
                let wl = wall_contacts(&f.pos, &radius, &e);
                let wn = wall_contacts(&e.particles.pos, &e.particles.radius, &e);
                let y: HashMap<u64, f64> = e
                    .particles
                    .id
                    .iter()
                    .zip(&e.particles.pos)
                    .map(|(&id, x)| (id, x[1]))
                    .collect();
                let half = 0.5 * scene.geometry.l_y;
                let cm = compare_contacts(&cl, &cn, scene.mean_mass() * scene.g, |(a, b)| {
                    (y[a] - y[b]).abs() > half
                });
                row += &format!(" {}/{} | {sl}/{sn} | {wl:?}/{wn:?} |", cl.len(), cn.len());
                eprintln!("{row}");
                eprintln!(
                    "    contacts at step {}: normal {:.2e}, tangential {:.2e}; {} across the periodic boundary: normal {:.2e}, tangential {:.2e}",
                    e.step,
                    cm.normal,
                    cm.tangential,
                    cm.across,
                    cm.normal_across,
                    cm.tangential_across
                );
                sliding_seen = sliding_seen.max(sl.min(sn));
                for w in 0..3 {
                    wall_seen[w] = wall_seen[w].max(wl[w].min(wn[w]));
                }
                assert_eq!(cm.unmatched, 0, "contact sets differ at step {}", e.step);
                assert!(cm.across > 0, "no contact across the periodic boundary");
                // LAMMPS's contact dump after step 0 evaluates pairs across the periodic
                // boundary with the ghost atom's half-step velocity (ghosts are updated at the
                // start of a step, the dump comes after the second half kick), so their
                // damping differs; at step 0 (setup) the ghosts are current.
                if e.step == 0 {
                    assert!(cm.normal_across < CONTACT_TOL, "step 0 contacts: {cm:?}");
                }
                if e.step <= 100 {
                    assert!(
                        cm.normal < CONTACT_TOL && cm.tangential < CONTACT_TOL,
                        "step {} contacts: {cm:?}",
                        e.step
                    );
                }
                contacts.next();
            } else {
                row += " | | |";
                eprintln!("{row}");
            }
            if e.step <= N_DENSE {
                assert!(
                    m.force < FORCE_TOL && m.torque < FORCE_TOL,
                    "step {}: {m:?}",
                    e.step
                );
                if e.step >= 1 {
                    assert!(m.torque_scale > 0.1, "no torque at step {}", e.step);
                }
            }
            wall_sliding_seen = wall_sliding_seen.max(wall_sliding(&e));
            assert!(
                m.position < TRAJECTORY_TOL,
                "step {}: positions part by {:.2e} d_p",
                e.step,
                m.position
            );
        }
        if e.step >= N_STEPS {
            break;
        }
        e.step().unwrap();
    }
    eprintln!(
        "{walls:?} walls: max position divergence {max_pos:.2e} d_p; sliding contacts (min of both) {sliding_seen}, wall contacts {wall_seen:?}, grains sliding on a wall (native, most at one step) {wall_sliding_seen}"
    );
    assert!(sliding_seen > 0, "no contact slid");
    assert!(
        wall_seen.iter().all(|&n| n > 0),
        "a wall had no contact: {wall_seen:?}"
    );
    match walls {
        Walls::Smooth => assert_eq!(wall_sliding_seen, 0),
        Walls::Frictional => assert!(wall_sliding_seen > 0, "no grain slid on a wall"),
    }
}

fn index_of(e: &Engine, id: u64) -> usize {
    e.particles.id.iter().position(|&i| i == id).unwrap()
}

/// The comparison must be able to fail: the native kt off by 1 % (the scene's contact
/// parameter, changed on the native side only) is caught at step 1, the first step with
/// tangential forces, and moves the trajectory beyond its bound within 50 steps.
fn perturbed_kt_fails_the_force_comparison() {
    let Some(run) = lammps_run(Walls::Smooth) else {
        return;
    };
    let mut scene = scene(Walls::Smooth);
    scene.contact.kt *= 1.01;
    let mut e = native_engine(&scene, run);
    let m0 = compare(&run.frames[0], &e, &scene);
    e.step().unwrap();
    let m1 = compare(&run.frames[1], &e, &scene);
    e.run(49).unwrap();
    let f50 = run.frames.iter().find(|f| f.timestep == 50).unwrap();
    let m50 = compare(f50, &e, &scene);
    eprintln!(
        "kt x 1.01: step 0 force {:.2e} (kt does not act at setup); step 1 force {:.2e}, \
         torque {:.2e} (tolerance {FORCE_TOL:e}); step 50 positions {:.2e} d_p (bound {TRAJECTORY_TOL:e})",
        m0.force, m1.force, m1.torque, m50.position
    );
    assert!(m0.force < FORCE_TOL);
    assert!(
        m1.force > 1e3 * FORCE_TOL && m1.torque > 1e3 * FORCE_TOL,
        "a 1 % error in kt went unnoticed: {m1:?}"
    );
    assert!(
        m50.position > 10.0 * TRAJECTORY_TOL,
        "a 1 % error in kt left the trajectory within its bound: {m50:?}"
    );
}

/// With frictional walls, the native walls' kt off by 1 % is caught at step 1 on the grains
/// touching them, the pair law being the same.
fn perturbed_wall_kt_fails_the_force_comparison() {
    let Some(run) = lammps_run(Walls::Frictional) else {
        return;
    };
    let mut scene = scene(Walls::Frictional);
    scene.wall.kt = Some(scene.wall.kt() * 1.01);
    let mut e = native_engine(&scene, run);
    let m0 = compare(&run.frames[0], &e, &scene);
    e.step().unwrap();
    let m1 = compare(&run.frames[1], &e, &scene);
    eprintln!(
        "wall kt x 1.01: step 0 force {:.2e}; step 1 force {:.2e}, torque {:.2e} (tolerance {FORCE_TOL:e})",
        m0.force, m1.force, m1.torque
    );
    assert!(m0.force < FORCE_TOL);
    assert!(
        m1.force > 1e3 * FORCE_TOL && m1.torque > 1e3 * FORCE_TOL,
        "a 1 % error in the wall's kt went unnoticed: {m1:?}"
    );
}

fn main() {
    lammps_support::run_checks(&[
        (
            "same_configuration_same_forces_and_trajectory",
            same_configuration_same_forces_and_trajectory,
        ),
        (
            "perturbed_kt_fails_the_force_comparison",
            perturbed_kt_fails_the_force_comparison,
        ),
        (
            "frictional_walls_same_forces_and_trajectory",
            frictional_walls_same_forces_and_trajectory,
        ),
        (
            "perturbed_wall_kt_fails_the_force_comparison",
            perturbed_wall_kt_fails_the_force_comparison,
        ),
    ]);
}
