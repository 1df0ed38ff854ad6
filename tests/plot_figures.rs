//! The figures from the committed LAMMPS reference run: `hopper-fit plot` and
//! `hopper-fit --dumps` write every figure the run supports, each a valid PNG and SVG with
//! real content (not blank: pixel spread and many colours; text in the SVG), and name the
//! figures they skip with what is missing. Cost: two analyses of the reference run (~1 s
//! each); the theory-solver figure is drawn from the committed timings
//! (benches/results/theory.json).

use std::path::Path;
use std::process::Command;

mod support;

use support::{check_png, check_svg};

const BIN: &str = env!("CARGO_BIN_EXE_hopper-fit");
const REFERENCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/reference_data/lammps/S2-ci");
/// The committed theory-solver timings (`hopper-fit bench theory --json`).
const THEORY_BENCH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/results/theory.json");

/// The figures of one system, as `plot::system_figures` makes them from the reference run.
const SYSTEM_FIGURES: [&str; 10] = [
    "fig03_dndt",
    "fig04_maps",
    "fig05_profiles",
    "fig07_exit_stress",
    "fig08_static_bed",
    "fig09_mu_phi_of_i",
    "fig12_savage_mu_i",
    "fig13_mu_i_variants",
    "fig14_mu_i_vs_data",
    "fig_angular_profile",
];

/// Runs `cmd`, asserts that it succeeded (printing its output otherwise) and returns stdout.
fn run_ok(cmd: &mut Command) -> String {
    let o = cmd.output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    stdout
}

fn check_figure(dir: &Path, stem: &str) {
    check_png(&dir.join(format!("{stem}.png")));
    check_svg(&dir.join(format!("{stem}.svg")));
}

#[test]
fn plot_writes_every_supported_figure_of_the_reference_run() {
    let out = tempfile::tempdir().unwrap();
    let o = Command::new(BIN)
        .args([
            "plot",
            "--runs",
            REFERENCE,
            "--theory-bench",
            THEORY_BENCH,
            "--out",
        ])
        .arg(out.path())
        .args(["--format", "png,svg", "--quiet"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let system = out.path().join("S2-ci");
    for stem in SYSTEM_FIGURES {
        check_figure(&system, stem);
    }
    for stem in [
        "fig15_velocity_constant",
        "fig16_mass_flow_rate",
        "work_precision_theory",
    ] {
        check_figure(out.path(), stem);
    }
    // A single system supports no sweep: those figures are named with what they need, and no
    // file is written for them.
    for stem in [
        "fig05_geometry_sweeps",
        "fig11_rheology_vs_mu_p",
        "fig17_wall_friction",
        "work_precision_dem",
    ] {
        assert!(
            stdout
                .lines()
                .any(|l| l.contains(&format!("{stem} skipped: "))),
            "{stem} not reported as skipped:\n{stdout}"
        );
        assert!(!out.path().join(format!("{stem}.png")).exists());
    }
    let files = std::fs::read_dir(&system).unwrap().count()
        + std::fs::read_dir(out.path()).unwrap().count()
        - 1;
    assert_eq!(files, 2 * (SYSTEM_FIGURES.len() + 3), "{stdout}");

    // Regression: a second plot into the same folder overwrote the first without asking.
    let again = |force: bool| {
        let mut c = Command::new(BIN);
        c.args(["plot", "--runs", REFERENCE, "--quiet", "--out"])
            .arg(out.path());
        if force {
            c.arg("--force");
        }
        c.output().unwrap()
    };
    let refused = again(false);
    // No inclined-plane runs given: Fig. 9's inclined-plane figure is named as skipped.
    assert!(
        stdout
            .lines()
            .any(|l| l.contains("fig09_inclined_plane skipped: ")),
        "{stdout}"
    );
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        !refused.status.success() && err.contains("--force") && err.contains(".png"),
        "{err}"
    );
    assert!(again(true).status.success());
}

#[test]
fn analyze_writes_its_figures() {
    let out = tempfile::tempdir().unwrap();
    let dumps: Vec<String> = std::fs::read_dir(Path::new(REFERENCE).join("dumps"))
        .unwrap()
        .map(|e| e.unwrap().path().display().to_string())
        .collect();
    let o = Command::new(BIN)
        .arg("--dumps")
        .args(&dumps)
        .arg("--out")
        .arg(out.path())
        .args(["--quiet", "--figures", "png"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for stem in SYSTEM_FIGURES {
        check_png(&out.path().join("figures").join(format!("{stem}.png")));
        assert!(
            !out.path()
                .join("figures")
                .join(format!("{stem}.svg"))
                .exists()
        );
    }
    let bad = Command::new(BIN)
        .arg("--dumps")
        .args(&dumps)
        .arg("--out")
        .arg(out.path())
        .args(["--quiet", "--force", "--figures", "png,jpeg"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("unknown figure format `jpeg`"));
}

#[test]
fn plot_puts_the_committed_inclined_plane_runs_beside_the_hopper() {
    let out = tempfile::tempdir().unwrap();
    let chute =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("reference_data/native/chute-ci-dt50/mu_p0.5");
    let o = Command::new(BIN)
        .args(["plot", "--runs", REFERENCE, "--quiet", "--chute"])
        .arg(chute.join("21"))
        .arg(chute.join("23"))
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check_figure(out.path(), "fig09_inclined_plane");
    // A folder that is not a chute run is refused with its path.
    let bad = Command::new(BIN)
        .args(["plot", "--runs", REFERENCE, "--quiet", "--chute", REFERENCE])
        .arg("--out")
        .arg(out.path().join("bad"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success() && err.contains("scene.toml"), "{err}");
}

#[test]
fn plot_reads_several_study_folders_and_saved_analyses() {
    // The reference run analysed once into a folder, then plotted from that folder beside
    // the run itself: two study folders, one of runs and one of a saved analysis.
    let saved = tempfile::tempdir().unwrap();
    let dumps = Path::new(REFERENCE).join("dumps");
    run_ok(
        Command::new(BIN)
            .arg("--dumps")
            .arg(&dumps)
            .arg("--out")
            .arg(saved.path().join("S2-saved"))
            .args(["--quiet", "--figures", "none"]),
    );
    let out = tempfile::tempdir().unwrap();
    run_ok(
        Command::new(BIN)
            .args(["plot", "--quiet", "--per-system", "S2-saved", "--runs"])
            .arg(REFERENCE)
            .arg(saved.path())
            .arg("--out")
            .arg(out.path()),
    );
    // Only the system asked for has its own folder, with every figure the run itself gives.
    assert!(!out.path().join("S2-ci").exists());
    for stem in SYSTEM_FIGURES {
        check_figure(&out.path().join("S2-saved"), stem);
    }
    check_figure(out.path(), "fig16_mass_flow_rate");

    // A name that is no system, and a system in two folders, are refused.
    let bad = Command::new(BIN)
        .args(["plot", "--quiet", "--per-system", "S9", "--runs"])
        .arg(REFERENCE)
        .arg("--out")
        .arg(out.path().join("bad"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        !bad.status.success() && err.contains("no system `S9`"),
        "{err}"
    );
    let twice = Command::new(BIN)
        .args(["plot", "--quiet", "--runs", REFERENCE, REFERENCE])
        .arg("--out")
        .arg(out.path().join("twice"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&twice.stderr);
    assert!(
        !twice.status.success() && err.contains("system `S2-ci` is in"),
        "{err}"
    );
}

/// The figures across systems, as `plot::sweep_figures` and `plot::correlation` name them.
const SWEEP_FIGURES: [&str; 11] = [
    "fig03_dndt_sweeps",
    "fig05_geometry_sweeps",
    "fig06_particle_sweeps",
    "fig07_exit_stress_sweeps",
    "fig08_static_sweeps",
    "fig09_mu_phi_of_i_hopper",
    "fig10_mu_phi_of_i_particles",
    "fig11_rheology_vs_mu_p",
    "fig14_mu_i_vs_data_mu_p",
    "fig15_velocity_constant",
    "fig16_mass_flow_rate",
];

#[test]
fn the_committed_native_study_makes_every_sweep_figure() {
    // The ci-scale study of S1-S31 is saved analyses only (no dumps): about 1 s to read.
    let study = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference_data/native/ci-study");
    let out = tempfile::tempdir().unwrap();
    let stdout = run_ok(
        Command::new(BIN)
            .args(["plot", "--quiet", "--per-system", "none", "--runs"])
            .arg(&study)
            .arg("--out")
            .arg(out.path()),
    );
    for stem in SWEEP_FIGURES {
        check_figure(out.path(), stem);
        assert!(!stdout.contains(&format!("{stem} skipped")), "{stdout}");
    }
    // --per-system none: no system folders.
    let dirs = std::fs::read_dir(out.path())
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().is_dir())
        .count();
    assert_eq!(dirs, 0);
}

/// Fig. 17 from the committed wall-friction study (S1-S5 at ci scale, smooth and mu_w = 0.5
/// side walls, saved analyses without their 2-D maps: the angular profiles are read back from
/// `angular_profile.csv`).
#[test]
fn plot_draws_fig17_from_the_committed_wall_friction_study() {
    let out = tempfile::tempdir().unwrap();
    let study = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/reference_data/native/wall-friction-ci"
    );
    let stdout = run_ok(
        Command::new(BIN)
            .args([
                "plot",
                "--runs",
                study,
                "--per-system",
                "S2-mu_w0.5",
                "--out",
            ])
            .arg(out.path())
            .args(["--format", "png,svg", "--quiet"]),
    );
    check_figure(out.path(), "fig17_wall_friction");
    check_figure(&out.path().join("S2-mu_w0.5"), "fig_angular_profile");
    assert!(!stdout.contains("fig17_wall_friction skipped"), "{stdout}");
}
