//! `chute.in` runs on the PyPI LAMMPS: a few hundred steps of the paper's chute with the
//! phase lengths shortened in the rendered params.in (the physics lines untouched).

mod lammps_support;

use hopper_fit::deck::write_chute_deck;
use hopper_fit::scene::ChuteScene;
use lammps_support::{lammps_venv, read_dump, run_lmp};

fn set_steps(params: &str, name: &str, value: u64) -> String {
    params
        .lines()
        .map(|l| {
            if l.split_whitespace().nth(1) == Some(name) {
                format!("variable        {name} equal {value}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn chute_builds_its_base_and_flowing_grains_and_writes_profiles() {
    let Some(venv) = lammps_venv("lammps_chute") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let scene = ChuteScene::paper(22.0, 0.1);
    let p = write_chute_deck(&scene, dir.path(), false).unwrap();
    let path = dir.path().join("params.in");
    let mut params = std::fs::read_to_string(&path).unwrap();
    for (name, v) in [("n_startup", 200), ("n_collect", 200), ("n_sample", 100)] {
        params = set_steps(&params, name, v);
    }
    params = set_steps(&params, "n_every", 100);
    params = set_steps(&params, "n_repeat", 2);
    std::fs::write(&path, params + "\n").unwrap();
    let out = run_lmp(&venv, dir.path(), "chute.in", &[]);
    assert!(out.contains(&format!(
        "hopper-fit: {} base grains, 6000 flowing grains",
        p.n_base()
    )));
    let profile = std::fs::read_to_string(dir.path().join("profile.txt")).unwrap();
    assert!(profile.contains("Ncount vx vz density/mass c_sa[1]"));
    let frames = read_dump(&dir.path().join("dumps/chute.0000000400.particles.gz"));
    let f = &frames[0];
    assert_eq!(f.rows.len(), 6000);
    // Gravity (sin nu, 0, -cos nu): 400 steps from rest, before any grain reaches the base
    // (the lattice has no contacts), so every grain has vx = g sin(nu) t.
    let ivx = f.col("vx");
    let mean_vx: f64 = f.rows.iter().map(|r| r[ivx]).sum::<f64>() / 6000.0;
    let expected = scene.g * 22f64.to_radians().sin() * 400.0 * scene.dt;
    assert!(
        (mean_vx / expected - 1.0).abs() < 1e-3,
        "mean vx {mean_vx} vs {expected}"
    );
}
