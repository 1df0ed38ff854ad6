//! The contact-dump contract that the reader and the coarse-graining rely on, measured on a
//! real LAMMPS run (`lammps_inputs/checks/contact_signs.in`): for a row (i, j) = (c_cp[1],
//! c_cp[2]), dx dy dz = x_i - x_j (minimum image), fx fy fz = the normal force on i, and
//! p1 p2 p3 = the tangential force on i, so the total contact force on i is f + p.

mod lammps_support;

use hopper_fit::deck::write_wedge_deck;
use hopper_fit::scene::system;
use lammps_support::{lammps_venv, read_dump, repo, run_lmp};

#[test]
fn branch_vector_is_xi_minus_xj_and_forces_act_on_i() {
    let Some(venv) = lammps_venv("lammps_contact_signs") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    write_wedge_deck(&system("S2").unwrap(), dir.path(), false).unwrap();
    std::fs::copy(
        repo().join("lammps_inputs/checks/contact_signs.in"),
        dir.path().join("contact_signs.in"),
    )
    .unwrap();
    run_lmp(&venv, dir.path(), "contact_signs.in", &[]);
    let contacts = read_dump(&dir.path().join("dumps/pair.contacts"));
    let atoms = read_dump(&dir.path().join("dumps/pair.atoms"));
    let (c, a) = (contacts.last().unwrap(), atoms.last().unwrap());
    assert_eq!(c.rows.len(), 1, "one touching pair");
    let row = &c.rows[0];
    let (i, j) = (row[0] as usize, row[1] as usize);
    let atom = |id: usize| a.rows.iter().find(|r| r[0] as usize == id).unwrap();
    let (ai, aj) = (atom(i), atom(j));
    // Branch vector and distance.
    for k in 0..3 {
        assert!(
            (row[3 + k] - (ai[1 + k] - aj[1 + k])).abs() < 1e-9,
            "d{k} != x_i - x_j"
        );
    }
    let d = (row[3].powi(2) + row[4].powi(2) + row[5].powi(2)).sqrt();
    assert!((row[2] - d).abs() < 1e-9);
    // Normal force on i: along +(x_i - x_j), repulsive.
    let fn_dot_d = row[6] * row[3] + row[7] * row[4] + row[8] * row[5];
    let fn_norm = (row[6].powi(2) + row[7].powi(2) + row[8].powi(2)).sqrt();
    assert!(
        (fn_dot_d / (fn_norm * d) - 1.0).abs() < 1e-9,
        "f is not along +(x_i - x_j)"
    );
    // Tangential force on i: perpendicular to the branch vector, and f + p is the total
    // force on i. The per-atom force was computed with the half-step velocity, the dump
    // with the full-step one, so the normal damping differs by a little (0.3 % here); the
    // tangential part is compared exactly, the normal part to 1 %.
    let p = [row[9], row[10], row[11]];
    let p_dot_d = p[0] * row[3] + p[1] * row[4] + p[2] * row[5];
    let p_norm = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    assert!(p_norm > 1.0, "no tangential force built up: {p:?}");
    assert!(p_dot_d.abs() < 1e-6 * p_norm * d, "p is not tangential");
    let total = [ai[4], ai[5], ai[6]];
    let n_hat = [row[3] / d, row[4] / d, row[5] / d];
    let total_n: f64 = (0..3).map(|k| total[k] * n_hat[k]).sum();
    let tang: Vec<f64> = (0..3).map(|k| total[k] - total_n * n_hat[k]).collect();
    for k in 0..3 {
        assert!(
            (tang[k] - p[k]).abs() < 1e-6 * p_norm,
            "p{k} = {} vs {}",
            p[k],
            tang[k]
        );
    }
    assert!(
        (total_n / fn_norm - 1.0).abs() < 0.01,
        "normal {total_n} vs {fn_norm}"
    );
    // Newton's third law in the per-atom forces.
    for k in 0..3 {
        assert!((ai[4 + k] + aj[4 + k]).abs() < 1e-9 * fn_norm);
    }
}
