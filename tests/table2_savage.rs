//! Table II's A_savage column recomputed from k_fitted and the Table I geometry with the
//! exit radius r1 + d_p/2 (`HopperScene::savage_exit_radius`): within 1 % for S1-S21 and
//! S25-S27; the worst row over all 31 is printed.

use std::process::Command;

use serde_json::Value;

#[test]
fn savage_column_of_table_two() {
    let out = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .args(["table2", "--savage-only", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: Vec<Value> = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(rows.len(), 31);
    let mut worst = (String::new(), 0.0f64);
    for row in &rows {
        let name = row["system"].as_str().unwrap().to_string();
        for key in [
            "k_fitted",
            "r1_cm",
            "r2_cm",
            "A_savage",
            "A_savage_paper",
            "rel_diff",
        ] {
            assert!(row[key].is_f64(), "{name}: {key} missing");
        }
        let rel = row["rel_diff"].as_f64().unwrap();
        let a = row["A_savage"].as_f64().unwrap();
        let paper = row["A_savage_paper"].as_f64().unwrap();
        assert!((a / paper - 1.0 - rel).abs() < 1e-12);
        let n: u32 = name[1..].parse().unwrap();
        if (1..=21).contains(&n) || (25..=27).contains(&n) {
            assert!(rel.abs() < 0.01, "{name}: rel_diff = {rel}");
        }
        if rel.abs() > worst.1.abs() {
            worst = (name, rel);
        }
    }
    println!(
        "max |rel_diff| over S1-S31: {:.3} % ({})",
        100.0 * worst.1.abs(),
        worst.0
    );
    assert!(worst.1.abs() < 0.05, "worst {worst:?}");
}

#[test]
fn plain_r1_would_miss_the_table() {
    // The convention matters: with the geometric r1 the base case is several percent low.
    use hopper_fit::scene::system;
    use hopper_fit::theory::SavageModel;
    let s2 = system("S2").unwrap();
    let plain = SavageModel::new(2.28, s2.geometry.r1(), s2.geometry.r2, 1.43, 981.0).unwrap();
    let shifted =
        SavageModel::new(2.28, s2.savage_exit_radius(), s2.geometry.r2, 1.43, 981.0).unwrap();
    assert!(plain.velocity_constant() / 140.674 - 1.0 < -0.02);
    assert!((shifted.velocity_constant() / 140.674 - 1.0).abs() < 0.005);
}
