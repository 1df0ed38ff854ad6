//! The native engine end to end: `simulate --analyze` on the tiny base case writes a run folder
//! in the deck's layout and the analysis of it finds steady discharge with v_r = -A/r.

use std::process::Command;

#[test]
fn simulate_then_analyze_tiny_base_case() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("S2-tiny");
    let o = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .args([
            "simulate", "--system", "S2", "--scale", "tiny", "--seed", "3",
        ])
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
    let fits: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("analysis/fits.json")).unwrap())
            .unwrap();
    let a = fits["A_fitted"].as_f64().unwrap();
    let r2 = fits["A_r_squared"].as_f64().unwrap();
    let mdot = fits["mdot_g_per_s"].as_f64().unwrap();
    assert!(a > 0.0 && r2 > 0.95, "A = {a}, R^2 = {r2}");
    // The engine's own flow rate (mass deleted over the collection) and the analysis's (from
    // count.txt over the detected window) measure the same discharge.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let engine = summary["mass_flow_rate"].as_f64().unwrap();
    assert!(
        (mdot / engine - 1.0).abs() < 0.15,
        "analysis {mdot} g/s, engine {engine} g/s"
    );
}
