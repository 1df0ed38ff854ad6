//! End-to-end checks of `hopper-fit theory savage|mu-i` and `bench theory`'s command line.

use std::process::{Command, Output};

use serde_json::Value;

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .args(args)
        .output()
        .unwrap()
}

fn json(args: &[&str]) -> Value {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn savage_json_has_the_agreed_keys_and_table_two_k() {
    let v = json(&["theory", "savage", "--system", "S2", "--json"]);
    for key in ["k", "r1_cm", "r2_cm", "A", "B", "mdot_g_per_s"] {
        assert!(!v[key].is_null(), "missing {key}");
    }
    assert_eq!(v["k"].as_f64().unwrap(), 2.28);
    let a = v["A"].as_f64().unwrap();
    assert!((a / 140.674 - 1.0).abs() < 0.005, "A = {a}");
    let mdot = v["mdot_g_per_s"].as_f64().unwrap();
    assert!((mdot - 1.43 * a * 30f64.to_radians() * 1.0).abs() < 1e-9 * mdot);
    let profile = v["profile"].as_array().unwrap();
    assert_eq!(profile.len(), 21);
    assert_eq!(profile.last().unwrap()["sigma_rr"].as_f64().unwrap(), 0.0);
}

#[test]
fn savage_overrides_and_k_flag() {
    let v = json(&[
        "theory", "savage", "--system", "S2", "--k", "2", "--d0", "1.2", "--json",
    ]);
    assert_eq!(v["k"].as_f64().unwrap(), 2.0);
    assert!(v["B"].is_null(), "B is undefined at k = 2");
    let r1 = 1.2 / (2.0 * 15f64.to_radians().sin());
    assert!((v["r1_cm"].as_f64().unwrap() - r1).abs() < 1e-12);
    assert!((v["r2_cm"].as_f64().unwrap() - (r1 + 10.0)).abs() < 1e-12);
}

#[test]
fn savage_writes_csv() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.csv");
    let out = run(&[
        "theory",
        "savage",
        "--system",
        "S7",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("r_cm,sigma_rr,sigma_thetatheta,sigma_rr_static"));
    assert_eq!(text.lines().count(), 22);
}

#[test]
fn bad_input_is_a_clear_error() {
    let out = run(&["theory", "savage", "--system", "S2", "--k", "0.5"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("k") && err.contains(">= 1"), "{err}");
    let out = run(&["theory", "savage", "--system", "S2", "--theta-w", "200"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("theta_w"));
    let out = run(&[
        "theory", "mu-i", "--system", "S2", "--A", "103.3", "--phi0", "0.6", "--c", "0.3",
    ]);
    assert!(!out.status.success(), "a friction law is required");
}

#[test]
fn mu_i_linear_and_jop() {
    let v = json(&[
        "theory", "mu-i", "--system", "S2", "--A", "103.315", "--mu-s", "0.36", "--a", "0.7",
        "--phi0", "0.60", "--c", "0.3", "--json",
    ]);
    let p = v["profile"].as_array().unwrap();
    let exit = &p[0];
    let top = p.last().unwrap();
    assert!(exit["sigma_rr"].as_f64().unwrap() > 0.0);
    assert_eq!(top["sigma_rr"].as_f64().unwrap(), 0.0);
    assert!((top["mu"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    assert!(
        top["k_d"].is_null(),
        "k_d is infinite at the free surface (JSON null)"
    );
    assert!(v["stats"]["num_eval"].as_u64().unwrap() > 0);
    let j = json(&[
        "theory",
        "mu-i",
        "--system",
        "S2",
        "--A",
        "103.315",
        "--jop",
        "0.364,0.968,0.875",
        "--phi0",
        "0.60",
        "--c",
        "0.3",
        "--method",
        "approx",
        "--json",
    ]);
    let pj = j["profile"].as_array().unwrap();
    // Eq. 19 is clipped at 0 at the exit (no compressive self-consistent state there).
    assert_eq!(pj[0]["sigma_rr"].as_f64().unwrap(), 0.0);
    assert!(pj[10]["sigma_rr"].as_f64().unwrap() > 1000.0);
    let out = run(&[
        "theory",
        "mu-i",
        "--system",
        "S2",
        "--A",
        "103.315",
        "--jop",
        "0.364,1.2,0.875",
        "--phi0",
        "0.60",
        "--c",
        "0.3",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("mu_m"));
}
