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
