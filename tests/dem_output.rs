//! The native DEM's files read back with the crate's own LAMMPS readers (same columns as the
//! deck), and an interrupted run leaves only complete files.

use std::sync::atomic::{AtomicBool, Ordering};

use hopper_fit::dem::output::{CountRecord, add_stress_columns, contact_frame};
use hopper_fit::dem::wedge::{WedgeLayout, engine_for};
use hopper_fit::dem::{DumpSink, FrameSink, Phase, WedgeRun};
use hopper_fit::io::{AveFile, ContactColumns, DumpCustomReader, DumpLocalReader, read_ave};
use hopper_fit::scene::{Scale, system};

#[test]
fn dumps_and_counts_read_back_with_the_deck_columns() {
    let scene = system("S2").unwrap().at_scale(Scale::Tiny);
    let layout = WedgeLayout::from_scene(&scene).unwrap();
    let mut p = layout.fill(&scene);
    for (v, x) in p.vel.iter_mut().zip(&p.pos) {
        let rho = x[0].hypot(x[2]);
        *v = [-60.0 * x[0] / rho, 0.0, -60.0 * x[2] / rho];
    }
    let mut e = engine_for(&scene, &layout, p).unwrap();
    e.run(5000).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut sink = DumpSink::create(dir.path()).unwrap();
    let contacts = e.contacts();
    assert!(contacts.len() > 20);
    let mut frame = e.particle_frame();
    add_stress_columns(&mut frame, &contacts);
    sink.frame(Phase::Flow, &frame, &contacts).unwrap();
    let rec = CountRecord {
        step: e.step,
        time: e.time,
        n_all: e.len(),
        n_hopper: e.len(),
        phase: Phase::Flow,
    };
    sink.count(&rec).unwrap();
    sink.finish().unwrap();

    let dumps = dir.path().join("dumps");
    let pfile = dumps.join(format!("flow.{:010}.particles.gz", e.step));
    let back: Vec<_> = DumpCustomReader::open(&pfile)
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(back.len(), 1);
    let b = &back[0];
    assert_eq!(b.timestep, frame.timestep);
    assert_eq!(b.id, frame.id);
    assert_eq!(b.pos, frame.pos);
    assert_eq!(b.vel, frame.vel);
    assert_eq!(b.radius, frame.radius);
    for col in ["omegax", "omegay", "omegaz", "c_sa[1]", "c_sa[6]"] {
        assert_eq!(b.extra.get(col), frame.extra.get(col), "{col}");
    }
    let cfile = dumps.join(format!("flow.{:010}.contacts.gz", e.step));
    let cback: Vec<_> = DumpLocalReader::open(&cfile)
        .unwrap()
        .contacts(ContactColumns::default())
        .collect::<Result<_, _>>()
        .unwrap();
    let expect = contact_frame(e.step, &contacts);
    assert_eq!(cback.len(), 1);
    assert_eq!(cback[0].contacts.len(), expect.contacts.len());
    for (g, w) in cback[0].contacts.iter().zip(&expect.contacts) {
        assert_eq!((g.i, g.j, g.branch), (w.i, w.j, w.branch));
        for k in 0..3 {
            assert!((g.force[k] - w.force[k]).abs() <= 1e-12 * w.force[k].abs().max(1e-6));
        }
    }
    let AveFile::Series(count) = read_ave(dir.path().join("count.txt")).unwrap() else {
        panic!("count.txt is not a scalar fix ave/time file");
    };
    assert_eq!(count.timesteps, vec![e.step]);
    assert_eq!(count.column("v_n_all").unwrap()[0], e.len() as f64);
}

#[test]
fn an_interrupted_run_stops_at_a_step_and_leaves_complete_files() {
    let scene = system("S2").unwrap().at_scale(Scale::Tiny);
    let dir = tempfile::tempdir().unwrap();
    let stop = AtomicBool::new(false);
    let mut sink = DumpSink::create(dir.path()).unwrap();
    let mut on_progress = |_: &hopper_fit::dem::Progress| stop.store(true, Ordering::Relaxed);
    let run = WedgeRun::new(&scene, &mut sink, &stop, &mut on_progress).unwrap();
    let summary = run.run().unwrap();
    assert!(summary.interrupted);
    assert_eq!(
        summary.steps, 1000,
        "stops at the first step boundary after the request"
    );
    let AveFile::Series(count) = read_ave(dir.path().join("count.txt")).unwrap() else {
        panic!("count.txt is not a scalar fix ave/time file");
    };
    assert_eq!(count.timesteps.len(), 2, "N(t) every 0.5 ms up to the stop");
    let leftovers: Vec<_> = std::fs::read_dir(dir.path().join("dumps"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".part"))
        .collect();
    assert!(leftovers.is_empty());
}
