//! `hopper-fit predict`: A from the paper's correlation (Eq. 29) against Table II's fitted A
//! for every system, and the mu-I profile that follows.

use std::process::Command;

const TABLE2: &str = include_str!("../reference_data/table2_paper.csv");

#[test]
fn correlation_tracks_table_two_fitted_a() {
    let mut worst = (String::new(), 0.0f64);
    for line in TABLE2.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (system, a_fitted): (&str, f64) = (f[0], f[4].parse().unwrap());
        let o = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
            .args(["predict", "--system", system, "--json", "--points", "3"])
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{system}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let first = String::from_utf8_lossy(&o.stdout)
            .lines()
            .next()
            .unwrap()
            .to_string();
        let v: serde_json::Value = serde_json::from_str(&first).unwrap();
        let a = v["A_eq29"].as_f64().unwrap();
        let rel = a / a_fitted - 1.0;
        if rel.abs() > worst.1.abs() {
            worst = (system.to_string(), rel);
        }
    }
    eprintln!(
        "Eq. 29 vs Table II A_fitted: worst {} {:+.2} %",
        worst.0,
        100.0 * worst.1
    );
    // Eq. 29 is the paper's own fit to these values (5 constants for 31 systems).
    assert!(
        worst.1.abs() < 0.10,
        "worst {} {:+.2} %",
        worst.0,
        100.0 * worst.1
    );
}

fn hopper_fit(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .args(args)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

/// The closed mu-I model with the paper's rheology and the built-in shift-law calibration:
/// S2's prediction as docs/theory.md prints it (106.22 cm^2/s, 71.51 g/s), and every Table I system predicted (the hard
/// cases among them: S10 with mu_p = 0, S19's stiff grains, S31's d0/d_p = 2.7).
#[test]
fn the_closed_model_predicts_every_system_with_the_built_in_calibration() {
    let s2: serde_json::Value = serde_json::from_str(&hopper_fit(&[
        "predict",
        "--system",
        "S2",
        "--closure",
        "shift_law",
        "--json",
    ]))
    .unwrap();
    assert_eq!(s2["closure"], "shift_law");
    assert_eq!(s2["rheology_source"], "paper");
    let (a, mdot) = (
        s2["A_predicted"].as_f64().unwrap(),
        s2["mdot_g_per_s"].as_f64().unwrap(),
    );
    assert!(
        (a - 106.22).abs() < 0.005 && (mdot - 71.51).abs() < 0.005,
        "A {a}, mdot {mdot}"
    );
    let all: Vec<serde_json::Value> = serde_json::from_str(&hopper_fit(&[
        "predict",
        "--closure",
        "shift_law",
        "--all",
        "--json",
    ]))
    .unwrap();
    assert_eq!(all.len(), 31);
    for row in &all {
        let a = row["A_predicted"].as_f64().unwrap();
        let t2 = row["A_table2"].as_f64().unwrap();
        assert!(a.is_finite() && (a / t2 - 1.0).abs() < 0.25, "{row}");
        assert!(row["mdot_g_per_s"].as_f64().unwrap() > 0.0, "{row}");
    }
    // Without a hopper run the rheology does not see mu_p: S10 (mu_p = 0) is S2's prediction,
    // 21.8 % above Table II's.
    let s10 = all.iter().find(|r| r["system"] == "S10").unwrap();
    assert_eq!(s10["A_predicted"], s2["A_predicted"]);
}

/// The built-in calibration is what `predict --calibrate` makes from the committed full-height
/// study: regenerated when the study grows, never edited by hand.
#[test]
fn the_built_in_calibration_is_reproduced_from_the_full_height_study() {
    let made = hopper_fit(&["predict", "--calibrate", "reference_data/native/full-ly5"]);
    let committed = include_str!("../reference_data/native/full-ly5/shift_law_paper.json");
    assert_eq!(made, committed);
}

/// docs/theory.md prints `predict --closure shift_law --all --runs` of the full-height study as
/// it is.
#[test]
fn the_docs_print_the_prediction_table_as_the_command_gives_it() {
    let table = hopper_fit(&[
        "predict",
        "--closure",
        "shift_law",
        "--all",
        "--runs",
        "reference_data/native/full-ly5",
    ]);
    let docs = include_str!("../docs/theory.md");
    assert!(
        docs.contains(table.trim()),
        "docs/theory.md: the table is stale:\n{table}"
    );
}
