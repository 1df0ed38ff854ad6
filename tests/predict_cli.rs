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

/// S2's predicted A (cm^2/s) and mdot (g/s), as docs/theory.md prints them.
const S2_A: f64 = 102.01;
const S2_MDOT: f64 = 77.57;

/// The closed mu-I model with the built-in chute rheology and shift-law calibration: S2's
/// prediction as docs/theory.md prints it ([`S2_A`], [`S2_MDOT`]), every Table I system
/// predicted within 15 % of Table II (the hard cases among them: S10 with mu_p = 0, S19's
/// stiff grains, S31's d0/d_p = 2.7), and the paper's rheology blind to mu_p.
#[test]
fn the_closed_model_predicts_every_system_with_the_built_in_calibration() {
    let predict = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["predict", "--closure", "shift_law", "--json"];
        args.extend_from_slice(extra);
        serde_json::from_str(&hopper_fit(&args)).unwrap()
    };
    let s2 = predict(&["--system", "S2"]);
    assert_eq!(s2["closure"], "shift_law");
    assert_eq!(s2["rheology_source"], "chute");
    assert_eq!(s2["rheology_note"], "measured");
    let (a, mdot) = (
        s2["A_predicted"].as_f64().unwrap(),
        s2["mdot_g_per_s"].as_f64().unwrap(),
    );
    assert!(
        (a - S2_A).abs() < 0.005 && (mdot - S2_MDOT).abs() < 0.005,
        "A {a}, mdot {mdot}"
    );
    let all = predict(&["--all"]);
    let all = all.as_array().unwrap();
    assert_eq!(all.len(), 31);
    for row in all {
        let a = row["A_predicted"].as_f64().unwrap();
        let t2 = row["A_table2"].as_f64().unwrap();
        assert!(a.is_finite() && (a / t2 - 1.0).abs() < 0.15, "{row}");
        assert!(row["mdot_g_per_s"].as_f64().unwrap() > 0.0, "{row}");
    }
    let note = |s: &str| all.iter().find(|r| r["system"] == s).unwrap()["rheology_note"].clone();
    assert_eq!(note("S10"), "measured");
    assert!(
        note("S19").as_str().unwrap().contains("at stiffness"),
        "{}",
        note("S19")
    );
    // The paper's rheology does not see mu_p: S10 (mu_p = 0) is S2's prediction.
    let paper = |s: &str| predict(&["--system", s, "--rheology", "paper"])["A_predicted"].clone();
    assert_eq!(paper("S10"), paper("S2"));
    assert_ne!(
        all.iter().find(|r| r["system"] == "S10").unwrap()["A_predicted"],
        s2["A_predicted"]
    );
}

/// The built-in calibrations are what `predict --calibrate` makes from the committed
/// full-height study: regenerated when the study grows, never edited by hand.
#[test]
fn the_built_in_calibrations_are_reproduced_from_the_full_height_study() {
    for (rheology, committed) in [
        (
            "paper",
            include_str!("../reference_data/native/full-ly5/shift_law_paper.json"),
        ),
        (
            "chute",
            include_str!("../reference_data/native/full-ly5/shift_law_chute.json"),
        ),
    ] {
        let made = hopper_fit(&[
            "predict",
            "--calibrate",
            "reference_data/native/full-ly5",
            "--rheology",
            rheology,
        ]);
        assert_eq!(made, committed, "{rheology}");
    }
}

/// The built-in chute rheology is what `hopper-fit rheology --chute ... --json` makes from the
/// committed inclined-plane runs, whatever order the folders come in.
#[test]
fn the_built_in_chute_rheology_is_reproduced_from_the_committed_runs() {
    let root = std::path::Path::new("reference_data/native/chute-ci");
    let mut runs: Vec<String> = std::fs::read_dir(root)
        .unwrap()
        .flat_map(|kind| {
            std::fs::read_dir(kind.unwrap().path())
                .into_iter()
                .flatten()
        })
        .map(|run| run.unwrap().path())
        .filter(|run| run.join("profile.txt").is_file())
        .map(|run| run.display().to_string())
        .collect();
    runs.sort();
    runs.reverse();
    let mut args = vec!["rheology", "--json", "--chute"];
    args.extend(runs.iter().map(String::as_str));
    let made = hopper_fit(&args);
    let committed = include_str!("../reference_data/native/chute-ci/rheology.json");
    assert_eq!(made.trim(), committed.trim());
    let table: serde_json::Value = serde_json::from_str(&made).unwrap();
    let kinds = table["kinds"].as_array().unwrap();
    assert!(kinds.len() >= 3, "{} kinds of grain", kinds.len());
    // Friction between grains raises mu_s well above the frictionless grains' (the paper's
    // Fig. 11: from about 0.15 to 0.37).
    let mu_s: Vec<f64> = kinds.iter().map(|k| k["mu_s"].as_f64().unwrap()).collect();
    assert!(mu_s[0] < mu_s[mu_s.len() - 1] - 0.15, "{mu_s:?}");
    // Its figure, with the full-height hopper runs' fits beside.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let mut fig = vec![
        "rheology",
        "--figure",
        out,
        "--runs",
        "reference_data/native/full-ly5",
        "--chute",
    ];
    fig.extend(runs.iter().map(String::as_str));
    hopper_fit(&fig);
    for ext in ["png", "svg"] {
        let f = dir.path().join(format!("fig_chute_rheology.{ext}"));
        assert!(
            std::fs::metadata(&f).unwrap().len() > 1000,
            "{}",
            f.display()
        );
    }
}

/// A chute run at one angle cannot give a rheology: refused, naming the runs.
#[test]
fn a_chute_rheology_from_one_angle_is_refused() {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .args([
            "rheology",
            "--chute",
            "reference_data/native/chute-ci-dt50/mu_p0.5/21",
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("mu_p0.5/21") && err.contains("two angles"),
        "{err}"
    );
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
