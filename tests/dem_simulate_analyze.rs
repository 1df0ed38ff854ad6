//! The native engine end to end: `simulate --analyze` on the tiny base case writes a run folder
//! in the deck's layout and the analysis of it finds steady discharge with v_r = -A/r; with
//! frictional side walls (mu_w = 0.5) on the same seed the discharge is slower.

use std::process::Command;
use std::sync::OnceLock;

/// What a run folder held: its scene file, the engine's summary and the analysis's fits.
struct Run {
    scene: String,
    summary: serde_json::Value,
    fits: serde_json::Value,
}

/// `simulate --analyze` of the tiny base case, seed 3, with `extra` flags; the folder is read
/// and removed.
fn simulate(extra: &[&str]) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("S2-tiny");
    let o = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .args([
            "simulate", "--system", "S2", "--scale", "tiny", "--seed", "3",
        ])
        .args(extra)
        .arg("--out")
        .arg(&out)
        .args(["--analyze", "--quiet"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    eprintln!("{}", String::from_utf8_lossy(&o.stdout));
    for f in [
        "scene.toml",
        "count.txt",
        "summary.json",
        "analysis/fits.json",
        "analysis/profile.csv",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let read = |f: &str| std::fs::read_to_string(out.join(f)).unwrap();
    Run {
        scene: read("scene.toml"),
        summary: serde_json::from_str(&read("summary.json")).unwrap(),
        fits: serde_json::from_str(&read("analysis/fits.json")).unwrap(),
    }
}

/// The smooth-walled run, shared by the tests that compare with it.
fn smooth_run() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| simulate(&[]))
}

#[test]
fn simulate_then_analyze_tiny_base_case() {
    let run = smooth_run();
    let a = run.fits["A_fitted"].as_f64().unwrap();
    let r2 = run.fits["A_r_squared"].as_f64().unwrap();
    let mdot = run.fits["mdot_g_per_s"].as_f64().unwrap();
    assert!(a > 0.0 && r2 > 0.95, "A = {a}, R^2 = {r2}");
    // The engine's own flow rate (mass deleted over the collection) and the analysis's (from
    // count.txt over the detected window) measure the same discharge.
    let engine = run.summary["mass_flow_rate"].as_f64().unwrap();
    assert!(
        (mdot / engine - 1.0).abs() < 0.15,
        "analysis {mdot} g/s, engine {engine} g/s"
    );
}

#[test]
fn frictional_side_walls_slow_the_discharge_on_the_same_seed() {
    // Its own run first: the smooth one is then running beside it in the other test.
    let rough = simulate(&["--mu-w", "0.5"]);
    let smooth = smooth_run();
    assert!(rough.scene.contains("mu_w = 0.5"), "{}", rough.scene);
    let rate = |run: &Run| run.summary["mass_flow_rate"].as_f64().unwrap();
    let (m0, m5) = (rate(smooth), rate(&rough));
    eprintln!(
        "mdot: smooth {m0:.2} g/s, mu_w = 0.5 {m5:.2} g/s ({:+.1} %); A = {} and {} cm^2/s",
        100.0 * (m5 / m0 - 1.0),
        smooth.fits["A_fitted"],
        rough.fits["A_fitted"]
    );
    // Seed 1 gave 18.58 against 13.11 g/s (-29 %), far beyond the seed spread.
    assert!(m5 < 0.9 * m0, "mu_w = 0.5: {m5} g/s, smooth {m0} g/s");
    assert!(rough.fits["A_fitted"].as_f64().unwrap() > 0.0);
}
