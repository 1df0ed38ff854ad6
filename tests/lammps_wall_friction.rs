//! `hopper-fit deck --mu-w 0.5` on the PyPI LAMMPS: the tiny-scale deck of the base case with
//! frictional side walls is accepted and its side walls carry the tangential history model
//! with mu_w = 0.5 and the rendered kt (the expanded fix lines of `log.lammps`), the orifice
//! plate stays smooth. That the law is the native engine's is `tests/consistency_forces.rs`.

mod lammps_support;

use std::process::Command;

use lammps_support::{lammps_venv, run_lmp};

#[test]
fn a_frictional_deck_runs_with_history_walls_of_mu_w() {
    let Some(venv) = lammps_venv("lammps_wall_friction") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("deck");
    let o = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .args(["deck", "--system", "S2", "--scale", "tiny", "--mu-w", "0.5"])
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    run_lmp(&venv, &dir, "wedge.in", &["-var", "stop_after", "fill"]);
    let log = std::fs::read_to_string(dir.join("log.lammps")).unwrap();
    let fix = |id: &str| {
        log.lines()
            .rfind(|l| l.starts_with(&format!("fix             {id} all wall/gran/region")))
            .unwrap_or_else(|| panic!("no fix {id} in log.lammps"))
            .to_string()
    };
    let kt = format!("{:.16e}", 2.0 / 7.0 * 2.568e6);
    for side in ["wall_l", "wall_r"] {
        let line = fix(side);
        assert!(
            line.contains(&format!(
                "tangential linear_history {kt} 0.0 5.0000000000000000e-1"
            )),
            "{line}"
        );
    }
    let plate = fix("orifice");
    assert!(
        plate.contains(" hooke ") && plate.ends_with("0.0 0.0 0 region plate"),
        "{plate}"
    );
}
