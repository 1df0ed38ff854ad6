//! The native DEM gives bitwise the same trajectory for any thread count (pair forces are
//! summed per particle in a fixed order over blocks of particles whose size depends on the
//! particle count only), and the same seed
//! gives the same run. The pair pass on SIMD registers gives the bits of one contact at a time,
//! and scanning the near list alone gives the bits of a scan of the whole Verlet list.

use hopper_fit::dem::Engine;
use hopper_fit::dem::wedge::{WedgeLayout, engine_for};
use hopper_fit::scene::{Scale, system};

fn run(threads: usize, seed: u64, steps: u64) -> Engine {
    run_lanes(threads, seed, steps, false)
}

fn run_lanes(threads: usize, seed: u64, steps: u64, one_lane: bool) -> Engine {
    run_with(threads, seed, steps, |e| {
        if one_lane {
            e.use_one_lane();
        }
    })
}

/// The packing run of [`run`], with `setup` applied to the engine before the first step.
fn run_with(threads: usize, seed: u64, steps: u64, setup: impl Fn(&mut Engine) + Sync) -> Engine {
    let mut scene = system("S2").unwrap().at_scale(Scale::Tiny);
    scene.seed = seed;
    let layout = WedgeLayout::from_scene(&scene).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        // Thrown toward the apex at 60 cm/s, the lattice packs against the plate and the
        // walls within a few ms: many contacts, history, rebuilds.
        let mut p = layout.fill(&scene);
        for (v, x) in p.vel.iter_mut().zip(&p.pos) {
            let rho = x[0].hypot(x[2]);
            *v = [-60.0 * x[0] / rho, 0.0, -60.0 * x[2] / rho];
        }
        let mut e = engine_for(&scene, &layout, p).unwrap();
        setup(&mut e);
        e.run(steps).unwrap();
        e
    })
}

#[test]
fn trajectory_is_bitwise_independent_of_the_thread_count() {
    let steps = 5_000;
    let a = run(1, 3, steps);
    let b = run(2, 3, steps);
    assert!(a.rebuilds > 1);
    assert!(
        a.cross_block_entries() > 100,
        "pairs across force blocks should be exercised: {} of {} entries",
        a.cross_block_entries(),
        a.neighbor_entries()
    );
    assert!(
        a.contacts().len() > 20,
        "the bed should be in contact: {} contacts",
        a.contacts().len()
    );
    assert_eq!(a.particles, b.particles);
    assert_eq!(a.rebuilds, b.rebuilds);
    let d = run(2, 4, 10);
    assert_ne!(
        a.particles.radius, d.particles.radius,
        "another seed, other diameters"
    );
}

/// The bits of every position, velocity and spin (`==` on floats would let 0.0 and -0.0 pass
/// for each other).
fn state_bits(e: &Engine) -> Vec<u64> {
    let p = &e.particles;
    p.pos
        .iter()
        .chain(&p.vel)
        .chain(&p.omega)
        .flat_map(|v| v.iter().map(|x| x.to_bits()))
        .collect()
}

#[test]
fn simd_pair_pass_gives_the_bits_of_one_contact_at_a_time() {
    let steps = 5_000;
    let wide = run_lanes(1, 3, steps, false);
    let one = run_lanes(1, 3, steps, true);
    assert_eq!(one.f64_lanes(), 1);
    #[cfg(target_arch = "x86_64")]
    let avx2 =
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma");
    #[cfg(not(target_arch = "x86_64"))]
    let avx2 = false;
    if avx2 {
        assert_eq!(
            wide.f64_lanes(),
            4,
            "AVX2 is there, but the pair pass did not use it"
        );
    } else {
        eprintln!(
            "\n!!!!!!!! this CPU has no AVX2: the pair pass ran on {} lane(s), so the wide \
             path was compared with the one-lane one only as far as this CPU goes !!!!!!!!\n",
            wide.f64_lanes()
        );
    }
    assert!(wide.contacts().len() > 20);
    assert_eq!(state_bits(&wide), state_bits(&one));
    assert_eq!(wide.particles, one.particles);
    assert_eq!(wide.rebuilds, one.rebuilds);
}

#[test]
fn scanning_the_near_list_gives_the_bits_of_the_whole_list() {
    let steps = 5_000;
    let near = run(1, 3, steps);
    // A near skin equal to the Verlet skin makes the near list the whole list.
    let whole = run_with(1, 3, steps, |e| {
        let skin = e.config.skin;
        e.set_near_skin(skin).unwrap();
    });
    assert!(
        near.near_refreshes > 2 * near.rebuilds,
        "the near list should be refreshed between builds: {} refreshes, {} builds",
        near.near_refreshes,
        near.rebuilds
    );
    assert!(
        near.near_entries() < near.neighbor_entries() * 3 / 4,
        "the near list should leave entries out: {} of {}",
        near.near_entries(),
        near.neighbor_entries()
    );
    assert_eq!(whole.near_entries(), whole.neighbor_entries());
    assert!(near.contacts().len() > 20);
    assert_eq!(state_bits(&near), state_bits(&whole));
    assert_eq!(near.rebuilds, whole.rebuilds);
}
