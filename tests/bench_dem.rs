//! `hopper-fit bench dem` end to end on the tiny S2 lattice fill (20 steps): one row per core
//! count with the best of `--repeat` native runs and the stages of the step.

use std::process::Command;

#[test]
fn the_native_engine_is_timed_as_the_best_of_its_repeats_with_the_stages_of_the_step() {
    let out = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .args(["bench", "dem", "--scale", "tiny", "--steps", "20"])
        .args(["--repeat", "2", "--threads", "1", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 1);
    let row = &rows[0];
    assert_eq!(
        (row["threads"].as_u64(), row["repeats"].as_u64()),
        (Some(1), Some(2))
    );
    assert_eq!(row["steps"], 20);
    assert!(row["particles"].as_u64().unwrap() > 100, "{row}");
    assert!(row["native_particle_steps_per_s"].as_f64().unwrap() > 0.0);
    // Without --against-lammps there is no LAMMPS rate and no ratio.
    assert!(row["lammps_particle_steps_per_s"].is_null() && row["ratio"].is_null());
    let phases = row["native"]["phase_seconds"].as_object().unwrap();
    let names: Vec<&str> = phases.keys().map(String::as_str).collect();
    for stage in [
        "integrate_first",
        "neighbor",
        "pairs",
        "walls_gravity_and_kick",
    ] {
        assert!(names.contains(&stage), "{names:?}");
    }
    assert!(phases.values().all(|s| s.as_f64().unwrap() >= 0.0));
    assert!(phases["pairs"].as_f64().unwrap() > 0.0);
}
