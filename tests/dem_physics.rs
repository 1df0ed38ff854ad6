//! Physics checks of the native DEM against closed forms: binary collision (restitution and
//! contact time of the linear spring-dashpot), stick-slip at the Coulomb limit, energy
//! conservation without dissipation, particle-wall restitution, a grain rolling or sliding
//! down a frictional wall, and refusal of under-resolved or overlapping setups.

use hopper_fit::dem::contact::PairLaw;
use hopper_fit::dem::{
    BodyForce, DEEP_OVERLAP_FRACTION, DemError, Domain, Engine, EngineConfig, MAX_OVERLAP_FRACTION,
    Particles, PlaneWall,
};
use hopper_fit::scene::{ContactParams, WallParams, system};

const RHO: f64 = 2.5;
const D: f64 = 0.1;

fn mass(d: f64) -> f64 {
    RHO * std::f64::consts::PI * d.powi(3) / 6.0
}

fn s2_contact(mu_p: f64) -> ContactParams {
    ContactParams {
        mu_p,
        ..system("S2").unwrap().contact
    }
}

fn open_domain() -> Domain {
    Domain {
        lo: [-1.0, -1.0, -1.0],
        hi: [1.0, 1.0, 1.0],
        periodic: [false; 3],
    }
}

fn config(
    c: &ContactParams,
    dt: f64,
    walls: Vec<PlaneWall>,
    body: BodyForce,
    domain: Domain,
) -> EngineConfig {
    EngineConfig {
        law: PairLaw::new(c, dt),
        walls,
        body,
        domain,
        skin: 0.02,
    }
}

/// Head-on collision at relative speed 2 v0; returns (restitution, contact time).
fn head_on(c: &ContactParams, dt: f64, v0: f64) -> (f64, f64) {
    let mut p = Particles::default();
    p.push(1, [0.0, 0.0, -0.0505], [0.0, 0.0, v0], 0.5 * D, mass(D));
    p.push(2, [0.0, 0.0, 0.0505], [0.0, 0.0, -v0], 0.5 * D, mass(D));
    let mut e = Engine::new(config(c, dt, vec![], BodyForce::None, open_domain()), p).unwrap();
    let mut contact_steps = 0u64;
    let mut touched = false;
    for _ in 0..200_000 {
        e.step().unwrap();
        let (za, zb) = (e.particles.pos[0][2], e.particles.pos[1][2]);
        let overlapping = (za - zb).abs() < D;
        if overlapping {
            contact_steps += 1;
            touched = true;
        } else if touched {
            break;
        }
    }
    let vrel = (e.particles.vel[0][2] - e.particles.vel[1][2]).abs();
    (vrel / (2.0 * v0), contact_steps as f64 * dt)
}

/// The half kick's factors (dt/2 over the mass and the moment of inertia) are kept per grain
/// in the engine's order, which every list build changes: a light grain grazes a heavy one
/// and flies on past it, so that the builds put it first, then last, and the
/// momentum of the two stays what it was to rounding (factors of the other grain would give
/// the light one the heavy one's 1/m).
#[test]
fn unequal_grains_reordered_by_the_builds_keep_their_momentum() {
    let (d_heavy, d_light) = (0.15, 0.1);
    let mut p = Particles::default();
    p.push(1, [0.0; 3], [0.0; 3], 0.5 * d_heavy, mass(d_heavy));
    p.push(
        2,
        [-0.3, 0.0, 0.12],
        [90.0, 0.0, 0.0],
        0.5 * d_light,
        mass(d_light),
    );
    let momentum = |e: &Engine| -> [f64; 2] {
        let p = &e.particles;
        [0, 2].map(|a| (0..2).map(|i| p.mass[i] * p.vel[i][a]).sum())
    };
    let c = s2_contact(0.5);
    let mut e = Engine::new(config(&c, 1e-6, vec![], BodyForce::None, open_domain()), p).unwrap();
    assert_eq!(
        e.particles.id,
        [2, 1],
        "the build should put the light grain first"
    );
    let before = momentum(&e);
    e.run(8000).unwrap();
    assert_eq!(
        e.particles.id,
        [1, 2],
        "a build should put the light grain last now: {:?}",
        e.particles.pos
    );
    let heavy = &e.particles.vel[0];
    assert!(
        heavy[2].abs() > 1.0,
        "the grains should have touched: {heavy:?}"
    );
    let scale = mass(d_light) * 90.0;
    let after = momentum(&e);
    for a in 0..2 {
        assert!(
            (after[a] - before[a]).abs() < 1e-12 * scale,
            "momentum {before:?} -> {after:?}"
        );
    }
}

#[test]
fn head_on_pair_has_restitution_088_and_the_analytic_contact_time() {
    let c = s2_contact(0.5);
    let m_eff = 0.5 * mass(D);
    let dt = 1e-8; // resolve the contact time to 1e-8 s out of 5e-5 s
    let (e, t) = head_on(&c, dt, 10.0);
    assert!(
        (e - c.restitution(m_eff)).abs() < 1e-3,
        "e = {e}, analytic {}",
        c.restitution(m_eff)
    );
    assert!((e - 0.88).abs() < 0.005, "e = {e}");
    let t_col = c.collision_time(m_eff);
    assert!(
        (t - t_col).abs() < 3.0 * dt,
        "contact time {t} s, analytic {t_col} s"
    );
    // At the paper's dt = t_col / 50 the restitution is still within 1 %.
    let (e50, _) = head_on(&c, 1e-6, 10.0);
    assert!(
        (e50 / c.restitution(m_eff) - 1.0).abs() < 0.01,
        "e(dt=1e-6) = {e50}"
    );
}

#[test]
fn s19_stiffness_collides_stably_at_its_own_time_step() {
    let s19 = system("S19").unwrap();
    let m_eff = 0.5 * mass(D);
    let (e, t) = head_on(&s19.contact, s19.dt, 50.0);
    let analytic = s19.contact.restitution(m_eff);
    assert!(
        (e / analytic - 1.0).abs() < 0.01,
        "e = {e}, analytic {analytic}"
    );
    assert!(
        (t / s19.contact.collision_time(m_eff) - 1.0).abs() < 0.05,
        "t = {t}"
    );
}

#[test]
fn tangential_force_sticks_then_slips_at_the_coulomb_limit_and_history_is_rescaled() {
    let c = s2_contact(0.5);
    let dt = 1e-6;
    let law = PairLaw::new(&c, dt);
    let (r, delta) = (0.05, 1e-4);
    let dist = 2.0 * r - delta;
    let del = [0.0, 0.0, dist];
    let fn_mag = c.kn * delta;
    let vt = 5.0; // cm/s sliding along x
    let mut shear = [0.0; 3];
    let mut slipped_at = None;
    for step in 1..=200 {
        let f = law.force(
            del,
            dist * dist,
            r,
            r,
            [vt, 0.0, 0.0],
            [0.0; 3],
            [0.0; 3],
            1e-3,
            Some(&mut shear),
            true,
        );
        let ft = f.tangential[0].abs();
        let stick = c.kt * vt * dt * step as f64;
        if stick <= 0.5 * fn_mag {
            assert!(
                (ft - stick).abs() < 1e-9 * fn_mag,
                "step {step}: {ft} vs stick {stick}"
            );
            assert!(f.tangential[0] < 0.0, "friction opposes the sliding");
        } else {
            slipped_at.get_or_insert(step);
            assert!(
                (ft - 0.5 * fn_mag).abs() < 1e-9 * fn_mag,
                "step {step}: {ft} vs Coulomb {}",
                0.5 * fn_mag
            );
            // The history is cut back so that kt |s| equals the Coulomb force.
            assert!((c.kt * shear[0].abs() - 0.5 * fn_mag).abs() < 1e-9 * fn_mag);
        }
    }
    assert!(slipped_at.is_some(), "never reached the Coulomb limit");
    // Reversal: the force unloads elastically from the Coulomb limit at once.
    let f = law.force(
        del,
        dist * dist,
        r,
        r,
        [-vt, 0.0, 0.0],
        [0.0; 3],
        [0.0; 3],
        1e-3,
        Some(&mut shear),
        true,
    );
    let expect = 0.5 * fn_mag - c.kt * vt * dt;
    assert!(
        (f.tangential[0].abs() - expect).abs() < 1e-9 * fn_mag,
        "{} vs {expect}",
        f.tangential[0]
    );
}

#[test]
fn energy_is_conserved_without_damping_or_friction() {
    let c = ContactParams {
        gamma_n: 0.0,
        mu_p: 0.0,
        ..s2_contact(0.0)
    };
    let domain = Domain {
        lo: [0.0; 3],
        hi: [1.0, 1.0, 1.0],
        periodic: [true; 3],
    };
    let mut p = Particles::default();
    let mut seed = 7u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut id = 1;
    for i in 0..6 {
        for j in 0..6 {
            for k in 0..6 {
                let d = D * (1.0 + 0.2 * rnd());
                let x = [
                    (i as f64 + 0.5) / 6.0,
                    (j as f64 + 0.5) / 6.0,
                    (k as f64 + 0.5) / 6.0,
                ];
                p.push(
                    id,
                    x,
                    [50.0 * rnd(), 50.0 * rnd(), 50.0 * rnd()],
                    0.5 * d,
                    mass(d),
                );
                id += 1;
            }
        }
    }
    let mut e = Engine::new(config(&c, 1e-6, vec![], BodyForce::None, domain), p).unwrap();
    let energy = |e: &Engine| {
        let p = &e.particles;
        let r: std::collections::HashMap<u64, f64> =
            p.id.iter().copied().zip(p.radius.iter().copied()).collect();
        let elastic: f64 = e
            .contacts()
            .iter()
            .map(|k| 0.5 * c.kn * (r[&k.id_i] + r[&k.id_j] - k.dist).powi(2))
            .sum();
        p.kinetic_energy() + elastic
    };
    let e0 = energy(&e);
    let mut worst = 0.0f64;
    for _ in 0..20 {
        e.run(1000).unwrap();
        worst = worst.max((energy(&e) / e0 - 1.0).abs());
    }
    assert!(worst < 2e-3, "relative energy error {worst}");
}

#[test]
fn particle_wall_impact_has_the_wall_restitution() {
    let m = mass(D);
    let wall_params = WallParams::for_restitution(2.568e6, m, 0.88);
    let wall = PlaneWall::smooth([0.0; 3], [0.0, 0.0, 1.0], &wall_params, 1e-8);
    let mut p = Particles::default();
    p.push(1, [0.0, 0.0, 0.051], [0.0, 0.0, -20.0], 0.5 * D, m);
    let mut e = Engine::new(
        config(
            &s2_contact(0.5),
            1e-8,
            vec![wall],
            BodyForce::None,
            open_domain(),
        ),
        p,
    )
    .unwrap();
    while e.particles.vel[0][2] < 0.0 || e.particles.pos[0][2] < 0.5 * D {
        e.step().unwrap();
    }
    let ratio = e.particles.vel[0][2] / 20.0;
    assert!((ratio - 0.88).abs() < 1e-3, "wall restitution {ratio}");
}

/// A grain pressed against a vertical wall with friction mu_w by a horizontal body force
/// m a_x, gravity along the wall: for 10 ms from rest, the centre's mean acceleration down the
/// wall (in g) and its spin against its speed, v_z / (omega_y R) at the end.
fn down_a_frictional_wall(mu_w: f64, a_x: f64) -> (f64, f64) {
    let (m, g, dt, t) = (mass(D), 981.0, 1e-6, 0.01);
    let params = WallParams {
        mu_w,
        ..WallParams::for_restitution(2.568e6, m, 0.88)
    };
    let wall = PlaneWall::new([0.0; 3], [1.0, 0.0, 0.0], PairLaw::wall(&params, mu_w, dt));
    let mut p = Particles::default();
    // At the overlap of static equilibrium, kn delta = m a_x.
    p.push(
        1,
        [0.5 * D - m * a_x / params.kn, 0.0, 0.0],
        [0.0; 3],
        0.5 * D,
        m,
    );
    let body = BodyForce::Uniform {
        accel: [-a_x, 0.0, -g],
    };
    let mut e = Engine::new(
        config(&s2_contact(0.5), dt, vec![wall], body, open_domain()),
        p,
    )
    .unwrap();
    e.run((t / dt).round() as u64).unwrap();
    let p = &e.particles;
    let accel = -2.0 * p.pos[0][2] / (t * t) / g;
    (accel, p.vel[0][2] / (p.omega[0][1] * 0.5 * D))
}

#[test]
fn a_grain_rolls_down_a_frictional_wall_below_the_coulomb_limit_and_slides_at_mu_w_f_n() {
    // Rolling without slip needs a friction of 2/7 m g (solid sphere), the centre then
    // accelerates at 5/7 g and v = omega R; pressed with a_x = 2 g the cap mu_w m a_x = m g
    // holds it (the undamped tangential spring swings the force up to 4/7 m g, still below).
    let (roll, spin) = down_a_frictional_wall(0.5, 2.0 * 981.0);
    assert!((roll - 5.0 / 7.0).abs() < 1e-3, "rolling: {roll} g");
    assert!(
        (spin + 1.0).abs() < 1e-2,
        "rolling: v_z / (omega_y R) = {spin}"
    );
    // Pressed with a_x = 0.2 g the cap 0.1 m g is below 2/7 m g: the grain slides with the
    // kinetic friction mu_w F_n, its centre at g - mu_w a_x = 0.9 g, spinning slower than it
    // rolls.
    let (slide, spin) = down_a_frictional_wall(0.5, 0.2 * 981.0);
    assert!((slide - 0.9).abs() < 1e-3, "sliding: {slide} g");
    assert!(spin < -1.5, "sliding: v_z / (omega_y R) = {spin}");
    // Without friction it falls freely and does not spin.
    let (free, _) = down_a_frictional_wall(0.0, 0.2 * 981.0);
    assert!((free - 1.0).abs() < 1e-9, "smooth: {free} g");
}

/// A column of grains touching on a simple cubic lattice, on a floor between two side walls.
fn column(d: f64, n: usize) -> Particles {
    let mut p = Particles::default();
    let mut id = 1;
    for i in 0..n {
        for j in 0..4 {
            for k in 0..n {
                let x = [
                    (i as f64 + 0.5) * d * 1.001,
                    (j as f64 + 0.5) * d * 1.001,
                    (k as f64 + 0.5) * d * 1.001,
                ];
                p.push(
                    id,
                    x,
                    [0.0; 3],
                    0.5 * d * (0.95 + 0.02 * ((id % 3) as f64)),
                    mass(d),
                );
                id += 1;
            }
        }
    }
    p
}

fn column_config(c: &ContactParams, wall: &WallParams, dt: f64, d: f64, n: usize) -> EngineConfig {
    let w = n as f64 * d * 1.001;
    let walls = vec![
        PlaneWall::smooth([0.0; 3], [0.0, 0.0, 1.0], wall, dt),
        PlaneWall::smooth([0.0; 3], [1.0, 0.0, 0.0], wall, dt),
        PlaneWall::smooth([w, 0.0, 0.0], [-1.0, 0.0, 0.0], wall, dt),
    ];
    let domain = Domain {
        lo: [0.0; 3],
        hi: [w, 4.0 * d * 1.001, 2.0 * w],
        periodic: [false, true, false],
    };
    EngineConfig {
        law: PairLaw::new(c, dt),
        walls,
        body: BodyForce::Uniform {
            accel: [0.0, 0.0, -981.0],
        },
        domain,
        skin: 0.2 * d,
    }
}

#[test]
fn s19_and_s31_beds_run_stably() {
    for name in ["S19", "S31"] {
        let s = system(name).unwrap();
        let d = s.particles.d_p;
        let mut e =
            Engine::new(column_config(&s.contact, &s.wall, s.dt, d, 8), column(d, 8)).unwrap();
        // 4 ms: the lattice gaps close and the column comes to rest on the floor.
        e.run((0.004 / s.dt).round() as u64).unwrap();
        // Grains 8 layers deep barely move: the bed must not heat up.
        let ke_per_grain = e.particles.kinetic_energy() / e.len() as f64;
        let scale = mass(d) * 981.0 * d;
        assert!(
            ke_per_grain < scale,
            "{name}: kinetic energy per grain {ke_per_grain} erg vs m g d = {scale}"
        );
        assert_eq!(e.len(), 256, "{name}");
    }
}

#[test]
fn a_time_step_too_large_for_the_stiffness_is_refused() {
    let c = s2_contact(0.5);
    let t_col = c.collision_time(0.5 * mass(D));
    let mut p = Particles::default();
    p.push(1, [0.0; 3], [0.0; 3], 0.5 * D, mass(D));
    let err = Engine::new(
        config(&c, t_col / 5.0, vec![], BodyForce::None, open_domain()),
        p,
    )
    .unwrap_err();
    assert!(matches!(err, DemError::TimeStepTooLarge { .. }), "{err}");
    assert!(err.to_string().contains("t_col"), "{err}");
}

#[test]
fn overlapping_packings_and_under_resolved_impacts_are_detected() {
    let c = s2_contact(0.5);
    let mut p = Particles::default();
    p.push(1, [0.0, 0.0, 0.0], [0.0; 3], 0.5 * D, mass(D));
    p.push(2, [0.0, 0.0, 0.08], [0.0; 3], 0.5 * D, mass(D));
    let err = Engine::new(config(&c, 1e-6, vec![], BodyForce::None, open_domain()), p).unwrap_err();
    assert!(matches!(err, DemError::Overlap { .. }), "{err}");
    assert!(
        err.to_string().contains("particle 1") || err.to_string().contains("particle 2"),
        "{err}"
    );

    // A soft contact (kn / 1000, dt still t_col / 50) hit at 3 m/s would overlap by more than
    // a diameter: past half a radius the run stops with a message instead of passing grains
    // through one another.
    let soft = ContactParams {
        kn: c.kn / 1000.0,
        kt: c.kt / 1000.0,
        gamma_n: c.gamma_n / 31.6,
        ..c
    };
    let dt = soft.collision_time(0.5 * mass(D)) / 50.0;
    let mut p = Particles::default();
    p.push(1, [0.0, 0.0, -0.0505], [0.0, 0.0, 300.0], 0.5 * D, mass(D));
    p.push(2, [0.0, 0.0, 0.0505], [0.0, 0.0, -300.0], 0.5 * D, mass(D));
    let mut e = Engine::new(config(&soft, dt, vec![], BodyForce::None, open_domain()), p).unwrap();
    let err = e.run(10_000).unwrap_err();
    assert!(
        matches!(err, DemError::Overlap { limit, .. } if limit == MAX_OVERLAP_FRACTION),
        "{err}"
    );
    assert!(err.to_string().contains("overlap"), "{err}");
}

/// S10 at full height stopped when the orifice plate closed: a frictionless grain arriving at
/// the plate at exit speed overlapped it by 0.101 of its radius, under a limit of 0.1 meant
/// for unresolved steps. At Table I's stiffness and t_col / 15 such an impact is resolved: it
/// runs to its rebound, and the engine records how deep it went.
#[test]
fn a_fast_grain_hitting_the_closed_plate_is_resolved_and_recorded_not_refused() {
    let s10 = system("S10").unwrap();
    let m = mass(D);
    // The full-height study's step: Table I's t_col / 50 taken 50 / 15 times larger.
    let dt = s10.dt * 50.0 / 15.0;
    let wall = PlaneWall::smooth([0.0; 3], [0.0, 0.0, 1.0], &s10.wall, dt);
    let v0 = 250.0;
    let mut p = Particles::default();
    p.push(1, [0.0, 0.0, 0.051], [0.0, 0.0, -v0], 0.5 * D, m);
    let mut e = Engine::new(
        config(&s10.contact, dt, vec![wall], BodyForce::None, open_domain()),
        p,
    )
    .unwrap();
    assert!(e.deepest_overlap.is_none());
    while e.particles.vel[0][2] < 0.0 || e.particles.pos[0][2] < 0.5 * D {
        e.step().unwrap();
    }
    let deep = e.deepest_overlap.clone().expect("a deep contact recorded");
    // Undamped, the deepest overlap is v0 sqrt(m / kn); the dashpot takes a little off it.
    let undamped = v0 * (m / s10.wall.kn).sqrt() / (0.5 * D);
    assert!(
        deep.fraction > DEEP_OVERLAP_FRACTION && deep.fraction < undamped,
        "{deep:?} against the undamped {undamped}"
    );
    assert!(
        deep.fraction > 0.8 * undamped,
        "{deep:?} against {undamped}"
    );
    assert_eq!((deep.particle, deep.partner.as_str()), (1, "wall 0"));
    let e_wall = e.particles.vel[0][2] / v0;
    assert!((e_wall - 0.88).abs() < 0.02, "restitution {e_wall}");
}
