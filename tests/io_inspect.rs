//! `hopper-fit inspect`: JSON keys and values, and errors on stderr with exit code 1.

use std::process::Command;

fn dump(frames: &[(u64, usize)]) -> String {
    let mut s = String::new();
    for &(t, n) in frames {
        s.push_str(&format!(
            "ITEM: TIMESTEP\n{t}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS pp pp pp\n\
             0 1\n0 1\n0 1\nITEM: ATOMS id type x y z vx\n"
        ));
        for i in 0..n {
            s.push_str(&format!("{} 1 0.5 0.5 0.{i} 0\n", i + 1));
        }
    }
    s
}

#[test]
fn inspect_json_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("wedge.dump");
    std::fs::write(&good, dump(&[(0, 5), (1000, 4), (2000, 3)])).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .arg("inspect")
        .arg("--json")
        .arg(&good)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let f = &v[0];
    assert_eq!(f["file"], good.display().to_string());
    assert_eq!(f["kind"], "dump_custom");
    assert_eq!(f["frames"], 3);
    assert_eq!(f["first_timestep"], 0);
    assert_eq!(f["last_timestep"], 2000);
    assert_eq!(f["atoms_first"], 5);
    assert_eq!(f["atoms_last"], 3);
    assert_eq!(
        f["columns"],
        serde_json::json!(["id", "type", "x", "y", "z", "vx"])
    );

    let bad = dir.path().join("bad.dump");
    std::fs::write(&bad, dump(&[(0, 2)]).replace("0.5 0.5 0.1", "0.5 0.1")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .arg("inspect")
        .arg(&good)
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!(
            "{}:11: expected 6 columns, found 5",
            bad.display()
        )),
        "{err}"
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("dump custom, 3 frames"));
}
