//! `hopper-fit study DIR --engine native|lammps` end to end on a tiny study of three systems
//! (S2, S3, S10) times two seeds, as `hopper-fit deck --all` writes it: every job run and
//! analysed into its folder, a study interrupted and resumed (finished jobs skipped, the
//! unfinished one restarted from a clean folder), a failing job named with its log, and
//! `table2 --runs` on the study reading the jobs' analyses, which give the same rows as the
//! dumps analysed together. The native half takes about a minute on 2 cores, the LAMMPS half
//! about four.

mod lammps_support;

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Three systems of different grains' friction and orifice. Not S1: at tiny scale its
/// d0 = 0.6 cm lets too few grains out for the steady-window rule (300 grains per local-slope
/// span), and whether a window is found turns on the seed's trajectory.
const SYSTEMS: [&str; 3] = ["S2", "S3", "S10"];
const SEEDS: u64 = 2;

fn hopper_fit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .args(args)
        .output()
        .unwrap()
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `deck --all` of the three systems at tiny scale into `dir`.
fn write_study(dir: &Path) {
    ok(&hopper_fit(&[
        "deck",
        "--all",
        "--scale",
        "tiny",
        "--seeds",
        &SEEDS.to_string(),
        "--systems",
        &SYSTEMS.join(","),
        "--out",
        dir.to_str().unwrap(),
    ]));
}

fn jobs() -> Vec<String> {
    SYSTEMS
        .iter()
        .flat_map(|s| (1..=SEEDS).map(move |k| format!("{s}/{k}")))
        .collect()
}

/// `table2 --runs DIR --json`, rows by system.
fn table2(dir: &Path) -> Vec<serde_json::Value> {
    let out = ok(&hopper_fit(&[
        "table2",
        "--runs",
        dir.to_str().unwrap(),
        "--json",
        "--quiet",
    ]));
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(json["failures"].as_array().unwrap().is_empty(), "{json}");
    json["rows"].as_array().unwrap().clone()
}

fn value(row: &serde_json::Value, col: &str) -> f64 {
    row[col]["value"].as_f64().unwrap()
}

/// Every job finished and analysed; `table2` on the study has the three systems with two
/// runs each, and the same numbers when the jobs' analyses are removed and the dumps are
/// analysed instead.
fn check_finished(dir: &Path, engine: &str) {
    for job in jobs() {
        let j = dir.join(&job);
        let done: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(j.join("done.json")).unwrap()).unwrap();
        assert_eq!(
            (done["engine"].as_str(), done["analysed"].as_bool()),
            (Some(engine), Some(true))
        );
        assert!(
            j.join("analysis/fits.json").is_file() && j.join("dumps").is_dir(),
            "{job}"
        );
    }
    let from_analyses = table2(dir);
    assert_eq!(from_analyses.len(), 3);
    for (row, name) in from_analyses.iter().zip(SYSTEMS) {
        assert_eq!(
            (row["system"].as_str(), row["runs"].as_u64()),
            (Some(name), Some(SEEDS))
        );
        for col in ["A_fitted", "k_fitted", "mdot_g_per_s"] {
            assert!(value(row, col) > 0.0, "{name} {col}: {row}");
        }
    }
    // The same study with the analyses moved away: every seed read from its dumps.
    let copy = tempfile::tempdir().unwrap();
    for job in jobs() {
        let (from, to) = (dir.join(&job), copy.path().join(&job));
        std::fs::create_dir_all(&to).unwrap();
        for f in ["scene.toml", "count.txt"] {
            std::fs::copy(from.join(f), to.join(f)).unwrap();
        }
        std::os::unix::fs::symlink(from.join("dumps"), to.join("dumps")).unwrap();
    }
    let from_dumps = table2(copy.path());
    for (a, d) in from_analyses.iter().zip(&from_dumps) {
        for col in ["A_fitted", "k_fitted", "A_savage", "mdot_g_per_s"] {
            let (x, y) = (value(a, col), value(d, col));
            assert!(
                (x / y - 1.0).abs() < 1e-12,
                "{} {col}: {x} from the jobs' analyses, {y} from the dumps",
                a["system"]
            );
            let (sx, sy) = (
                a[col]["se"].as_f64().unwrap(),
                d[col]["se"].as_f64().unwrap(),
            );
            assert!(
                (sx / sy - 1.0).abs() < 1e-9,
                "{} {col} se: {sx} vs {sy}",
                a["system"]
            );
        }
    }
}

#[test]
fn native_study_runs_resumes_and_reports_a_failed_job() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    write_study(&dir);
    let d = dir.to_str().unwrap();

    // Interrupted: killed once the first job has finished.
    let mut child = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .args([
            "study",
            d,
            "--engine",
            "native",
            "--parallel",
            "1",
            "--quiet",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !dir.join("S2/1/done.json").is_file() {
        assert!(
            t0.elapsed() < Duration::from_secs(300),
            "S2/1 never finished"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the study ended before S2/1 was done"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    // Let the second job start writing, then kill the runner mid-run.
    std::thread::sleep(Duration::from_millis(1500));
    child.kill().unwrap();
    child.wait().unwrap();
    let first = std::fs::read_to_string(dir.join("S2/1/done.json")).unwrap();
    assert!(!dir.join("S2/2/done.json").is_file());
    assert!(
        dir.join("S2/2/count.txt").is_file(),
        "the killed job had started writing"
    );

    let out = ok(&hopper_fit(&["study", d, "--engine", "native", "--quiet"]));
    assert!(
        out.contains(": 5 run, 1 finished earlier, 0 interrupted, 0 failed, of 6 jobs"),
        "{out}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("S2/1/done.json")).unwrap(),
        first
    );
    check_finished(&dir, "native");

    // Nothing left to do.
    let out = ok(&hopper_fit(&["study", d, "--engine", "native", "--quiet"]));
    assert!(out.contains(": 0 run, 6 finished earlier"), "{out}");

    // A job that cannot run: named with its log, the others unaffected.
    std::fs::remove_file(dir.join("S2/2/done.json")).unwrap();
    std::fs::write(dir.join("S2/2/scene.toml"), "name = 3\n").unwrap();
    let o = hopper_fit(&["study", d, "--engine", "native", "--quiet"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("1 job(s) failed") && err.contains("S2/2: ") && err.contains("S2/2/run.log"),
        "{err}"
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains(": 0 run, 5 finished earlier"));
    assert!(!dir.join("S2/2/analysis").exists() && !dir.join("S2/2/done.json").exists());
}

#[test]
fn lammps_study_runs_and_names_a_failed_job() {
    let Some(venv) = lammps_support::lammps_venv("lammps_study_runs_and_names_a_failed_job") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    write_study(&dir);
    let d = dir.to_str().unwrap();
    let v = venv.to_str().unwrap();
    // A broken deck fails at once, with its job and log named; the others run.
    std::fs::write(dir.join("S10/2/wedge.in"), "no_such_command 1\n").unwrap();
    let o = hopper_fit(&[
        "study",
        d,
        "--engine",
        "lammps",
        "--lammps-venv",
        v,
        "--parallel",
        "2",
        "--quiet",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("S10/2: LAMMPS exited") && err.contains("S10/2/run.log"),
        "{err}"
    );
    let log = std::fs::read_to_string(dir.join("S10/2/run.log")).unwrap();
    assert!(log.contains("no_such_command"), "{log}");
    // The deck repaired, the rerun runs that job alone.
    write_study(&tmp.path().join("fresh"));
    std::fs::copy(
        tmp.path().join("fresh/S10/2/wedge.in"),
        dir.join("S10/2/wedge.in"),
    )
    .unwrap();
    let out = ok(&hopper_fit(&[
        "study",
        d,
        "--engine",
        "lammps",
        "--lammps-venv",
        v,
        "--quiet",
    ]));
    assert!(out.contains(": 1 run, 5 finished earlier"), "{out}");
    check_finished(&dir, "lammps");
}
