//! Restitution from the deck's own contact and wall lines (paper Sec. III: e = 0.88 for
//! grain-grain and grain-wall impacts), run in the PyPI LAMMPS with
//! `lammps_inputs/checks/restitution.in` inside a deck folder rendered by `hopper-fit deck`.

mod lammps_support;

use hopper_fit::deck::write_wedge_deck;
use hopper_fit::scene::system;
use lammps_support::{lammps_venv, repo, run_lmp, value_after};

fn check_restitution(name: &str) {
    let Some(venv) = lammps_venv("lammps_restitution") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let scene = system(name).unwrap();
    write_wedge_deck(&scene, dir.path(), false).unwrap();
    std::fs::copy(
        repo().join("lammps_inputs/checks/restitution.in"),
        dir.path().join("restitution.in"),
    )
    .unwrap();
    let out = run_lmp(&venv, dir.path(), "restitution.in", &[]);
    for impact in ["pair", "plate", "wall"] {
        let e = value_after(&out, &format!("hopper-fit check: {impact} e = "));
        eprintln!("{name} {impact}: e = {e}");
        assert!(
            (e - 0.88).abs() <= 0.01,
            "{name}: {impact} restitution {e}, expected 0.88 +- 0.01"
        );
    }
}

#[test]
fn base_case_impacts_rebound_with_e_088() {
    check_restitution("S2");
}

#[test]
fn stiff_and_large_grain_systems_keep_e_088() {
    // Table I rescales gamma_n and dt with kn (S19) and with d_p (S31).
    check_restitution("S19");
    check_restitution("S31");
}
