//! `hopper-fit deck` end to end (no LAMMPS needed): one deck, the refusal to overwrite, the
//! whole study with its job list, the chute, and bad input.

use std::process::Command;

fn hopper_fit(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .args(args)
        .output()
        .expect("hopper-fit runs")
}

#[test]
fn renders_a_deck_and_refuses_to_overwrite_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("S7");
    let o = out.to_str().unwrap();
    let args = [
        "deck", "--system", "S7", "--scale", "ci", "--seed", "3", "--out", o,
    ];
    assert!(hopper_fit(&args).status.success());
    for f in ["wedge.in", "contact.in", "params.in", "scene.toml"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let scene = std::fs::read_to_string(out.join("scene.toml")).unwrap();
    assert!(scene.contains("name = \"S7-ci\"") && scene.contains("seed = 3"));
    let again = hopper_fit(&args);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    let mut forced = args.to_vec();
    forced.push("--force");
    assert!(hopper_fit(&forced).status.success());
}

#[test]
fn writes_the_whole_study_with_a_job_list() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().join("study");
    let o = o.to_str().unwrap();
    let r = hopper_fit(&[
        "deck", "--all", "--seeds", "2", "--scale", "tiny", "--out", o,
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let jobs = std::fs::read_to_string(dir.path().join("study/jobs.txt")).unwrap();
    assert_eq!(jobs.lines().count(), 62);
    for line in jobs.lines() {
        let f: Vec<&str> = line.split(' ').collect();
        assert_eq!(f.len(), 5, "{line}");
        assert!(
            dir.path()
                .join("study")
                .join(f[0])
                .join("params.in")
                .is_file()
        );
        assert!(f[3].parse::<u64>().unwrap() > 100 && f[4].parse::<u64>().unwrap() > 1000);
    }
}

#[test]
fn renders_the_chute_and_refuses_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().join("chute");
    let o = o.to_str().unwrap();
    assert!(
        hopper_fit(&["deck", "--chute", "--angle", "22", "--out", o])
            .status
            .success()
    );
    let params = std::fs::read_to_string(dir.path().join("chute/params.in")).unwrap();
    assert!(params.contains("variable        angle            equal 2.2000000000e1"));
    let bad = hopper_fit(&["deck", "--chute", "--angle", "95", "--out", o, "--force"]);
    assert!(String::from_utf8_lossy(&bad.stderr).contains("between 0 and 90"));
    let none = hopper_fit(&["deck", "--out", o]);
    assert!(String::from_utf8_lossy(&none.stderr).contains("--system"));
    let unknown = hopper_fit(&["deck", "--system", "S99", "--out", o, "--force"]);
    assert!(String::from_utf8_lossy(&unknown.stderr).contains("S99"));
}
