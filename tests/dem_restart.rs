//! Restart files: a native run stopped in several phases and continued from its restart
//! files gives the files of the same run in one sitting, byte for byte, including when it is
//! continued from an older restart file than its folder's last output (a run killed after
//! writing its file).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use hopper_fit::dem::wedge::WedgeLayout;
use hopper_fit::dem::{RESTART_FILE_NAME, WedgeSummary, resume, simulate_with_restarts};
use hopper_fit::scene::{HopperScene, Scale, SceneOverrides, system};

/// S2 at tiny scale with softer grains, a lower fill and a short protocol: every phase in a
/// few thousand steps.
fn quick_scene() -> HopperScene {
    let mut s = system("S2")
        .unwrap()
        .at_scale(Scale::Tiny)
        .with_overrides(&SceneOverrides {
            kn_factor: Some(0.2),
            fill_height: Some(2.0),
            l_y: Some(0.3),
            ..Default::default()
        })
        .unwrap();
    let p = &mut s.protocol;
    p.settle_fill_s = 0.02;
    p.settle_cut_s = 0.008;
    p.startup_s = 0.01;
    p.collect_exit_particles = 60;
    p.collect_max_s = 0.02;
    p.settle_closed_s = 0.006;
    p.collect_static_s = 0.005;
    p.sample_every_s = 0.002;
    s
}

fn pool() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
}

/// Runs (or continues, when `continue_run`) the run in `dir`, stopped at `stop_at` (a
/// multiple of 1000 steps, where progress is reported) or at the end.
fn sitting(scene: &HopperScene, dir: &Path, continue_run: bool, stop_at: u64) -> WedgeSummary {
    let stop = AtomicBool::new(false);
    let mut on_progress = |p: &hopper_fit::dem::Progress| {
        if p.step >= stop_at {
            stop.store(true, Ordering::Relaxed);
        }
    };
    let every = Duration::from_secs(3600);
    if continue_run {
        resume(dir, &pool(), &stop, &mut on_progress, every).unwrap()
    } else {
        simulate_with_restarts(scene, dir, &pool(), &stop, &mut on_progress, every).unwrap()
    }
}

/// Every file of a run folder (relative path, bytes), sorted.
fn files(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let path = e.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.file_name().unwrap() != "summary.json" {
                let bytes = std::fs::read(&path).unwrap();
                out.push((path.strip_prefix(dir).unwrap().to_path_buf(), bytes));
            }
        }
    }
    out.sort();
    out
}

fn without_wall_time(mut s: WedgeSummary) -> WedgeSummary {
    s.wall_seconds = 0.0;
    s.stage_seconds = Default::default();
    s
}

#[test]
fn a_run_continued_from_restart_files_is_the_run_in_one_sitting_byte_for_byte() {
    let scene = quick_scene();
    let l = WedgeLayout::from_scene(&scene).unwrap();
    let thousand = |n: u64| n / 1000 * 1000;
    let in_fill = thousand(l.n_settle_fill / 2);
    let flow_from = l.n_settle_fill + l.n_settle_cut + l.n_startup;
    let in_flow = thousand(flow_from + 2 * l.n_sample + l.n_sample / 2);
    assert!(
        in_fill > 0 && in_flow > flow_from,
        "{in_fill} {in_flow} {flow_from}"
    );

    let whole = tempfile::tempdir().unwrap();
    let reference = sitting(&scene, whole.path(), false, u64::MAX);
    assert!(!reference.interrupted);
    assert!(!whole.path().join(RESTART_FILE_NAME).exists());
    let in_static = thousand(reference.steps - l.n_static / 2);
    assert!(
        in_static as f64 > reference.flow_window_s[1] / scene.dt + l.n_settle_closed as f64,
        "the last stop falls in the static collection"
    );

    let parts = tempfile::tempdir().unwrap();
    let dir = parts.path();
    let first = sitting(&scene, dir, false, in_fill);
    assert!(first.interrupted);
    assert_eq!(first.steps, in_fill);
    let second = sitting(&scene, dir, true, in_flow);
    assert_eq!(second.steps, in_flow);
    // Keep the restart file of the flow phase, run on into the static bed, then go back
    // to it: the folder holds dumps and counts beyond the file, as after a kill.
    let kept = dir.join("restart.flow");
    std::fs::copy(dir.join(RESTART_FILE_NAME), &kept).unwrap();
    let third = sitting(&scene, dir, true, in_static);
    assert_eq!(third.steps, in_static);
    std::fs::rename(&kept, dir.join(RESTART_FILE_NAME)).unwrap();
    let last = sitting(&scene, dir, true, u64::MAX);
    assert!(!last.interrupted);
    assert!(!dir.join(RESTART_FILE_NAME).exists(), "removed at the end");

    // The engine's stages are timed inside the run's wall time, sitting by sitting.
    for s in [&reference, &last] {
        let stages = s.stage_seconds.total();
        assert!(
            stages > 0.0 && stages <= s.wall_seconds,
            "{stages} s in the stages of {} s",
            s.wall_seconds
        );
    }
    assert_eq!(without_wall_time(last), without_wall_time(reference));
    let (a, b) = (files(whole.path()), files(dir));
    assert_eq!(
        a.iter().map(|f| &f.0).collect::<Vec<_>>(),
        b.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{} differs", name.display());
    }
}

#[test]
fn simulate_resume_continues_a_stopped_run_and_refuses_a_folder_without_one() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
            .arg("simulate")
            .args(args)
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap()
    };
    let o = run(&["--resume", "--quiet"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(RESTART_FILE_NAME), "{err}");

    // A folder with a restart file is not started over by mistake.
    std::fs::write(dir.path().join(RESTART_FILE_NAME), b"not a restart file").unwrap();
    let o = run(&["--system", "S2", "--scale", "tiny", "--quiet"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--resume"), "{err}");
    let o = run(&["--resume", "--quiet"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("not a hopper-fit restart file"), "{err}");
}
