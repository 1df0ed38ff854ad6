//! `hopper-fit bench analysis` end to end on a dump small enough for a second (S2 at ci
//! scale, 20 frames): the main job
//! and its reader timed on the same generated discharge, one row per thread count with both
//! throughputs and their ratio.

use std::process::Command;

#[test]
fn the_main_job_is_timed_against_its_reader_on_the_same_dump() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .args(["bench", "analysis", "--scale", "ci", "--size-mb", "2"])
        .args(["--repeat", "1", "--json"])
        .arg("--dir")
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(report["bytes"].as_u64().unwrap() >= 2_000_000);
    assert_eq!(report["frames"], 20);
    assert!(report["scene"].as_str().unwrap().starts_with("S2 ci"));
    let rows = report["rows"].as_array().unwrap();
    assert_eq!(rows[0]["threads"], 1);
    for row in rows {
        let (reader, main) = (
            row["reader_mb_per_s"].as_f64().unwrap(),
            row["main_job_mb_per_s"].as_f64().unwrap(),
        );
        assert!(reader > 0.0 && main > 0.0, "{row}");
        let ratio = row["ratio"].as_f64().unwrap();
        assert!((ratio - main / reader).abs() < 1e-9 * ratio, "{row}");
    }
    // The scratch folder is removed: nothing is left in the given directory.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
