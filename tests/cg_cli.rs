//! `hopper-fit analyze`: refuses bad inputs with a clear message; on the reference run (when
//! present, see `cg_reference.rs`) prints the JSON summary with the documented keys.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
}

#[test]
fn missing_dumps_are_named() {
    let out = bin()
        .args([
            "analyze",
            "--system",
            "S2",
            "--dumps",
            "/nonexistent/run/*.gz",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("/nonexistent/run/*.gz") && err.contains("matches no file"),
        "{err}"
    );
}

#[test]
fn reference_run_json_summary() {
    let dir = std::env::var_os("HOPPER_FIT_REFERENCE_RUN")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("reference_data/lammps/S2-ci")
        });
    if !dir.join("scene.toml").is_file() {
        eprintln!(
            "SKIPPED: no reference run (set HOPPER_FIT_REFERENCE_RUN or add reference_data/lammps/S2-ci)"
        );
        return;
    }
    let out_dir = tempfile::tempdir().unwrap();
    let out = bin()
        .arg("analyze")
        .arg("--dumps")
        .arg(dir.join("dumps/*.gz"))
        .arg("--scene")
        .arg(dir.join("scene.toml"))
        .arg("--out")
        .arg(out_dir.path())
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "A_fitted",
        "A_fitted_se",
        "k_fitted",
        "A_savage",
        "mdot_g_per_s",
        "mdot_se",
        "exit_stress_fraction",
        "mu_s",
        "a",
        "phi0",
        "c",
        "steady_window_s",
        "frames_used",
    ] {
        assert!(v.get(key).is_some(), "missing {key} in {v}");
    }
    for f in [
        "profile.csv",
        "profile.parquet",
        "map.csv",
        "fits.json",
        "series_run0.csv",
    ] {
        assert!(out_dir.path().join(f).is_file(), "{f} not written");
    }
}
