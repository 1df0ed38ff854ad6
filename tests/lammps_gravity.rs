//! The radial body force of `wedge.in` (paper Sec. III: (-m g sin theta, 0, -m g cos theta),
//! toward the apex) and the lattice fill, from a `run 0` force dump of the real deck
//! (`-var stop_after fill`).

mod lammps_support;

use hopper_fit::deck::write_wedge_deck;
use hopper_fit::scene::{Scale, system};
use lammps_support::{lammps_venv, read_dump, run_lmp};

#[test]
fn body_force_points_at_the_apex_and_the_fill_has_no_overlaps() {
    let Some(venv) = lammps_venv("lammps_gravity") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let scene = system("S2").unwrap().at_scale(Scale::Tiny);
    let p = write_wedge_deck(&scene, dir.path(), false).unwrap();
    run_lmp(
        &venv,
        dir.path(),
        "wedge.in",
        &["-var", "stop_after", "fill"],
    );
    let frames = read_dump(&dir.path().join("dumps/fill_forces.dump"));
    assert_eq!(frames.len(), 1);
    let f = &frames[0];
    let [ix, iy, iz, ifx, ify, ifz, im, ir] =
        ["x", "y", "z", "fx", "fy", "fz", "mass", "radius"].map(|c| f.col(c));
    assert!(f.rows.len() > 1000, "only {} grains", f.rows.len());
    let tan_a = p.sin_a / p.cos_a;
    for row in &f.rows {
        let (x, z) = (row[ix], row[iz]);
        let r = x.hypot(z);
        let force = (row[ifx].powi(2) + row[ify].powi(2) + row[ifz].powi(2)).sqrt();
        // The dump prints 6 significant digits.
        let cos = -(row[ifx] * x + row[ifz] * z) / (force * r);
        assert!(
            1.0 - cos < 1e-8,
            "force at ({x}, {z}) is off the apex direction: cos {cos}"
        );
        assert!(row[ify].abs() <= 1e-6 * force, "fy = {}", row[ify]);
        let mg = row[im] * scene.g;
        assert!((force / mg - 1.0).abs() < 2e-5, "|F| = {force}, m g = {mg}");
        // Inside the wedge, clear of both walls, above the orifice.
        let rad = row[ir];
        assert!(
            x.abs() + rad / p.cos_a < z * tan_a,
            "grain at ({x}, {z}) touches a wall"
        );
        assert!(z - rad > p.z_exit, "grain at z = {z} is below the orifice");
        assert!((0.45 * scene.particles.d_p..=0.55 * scene.particles.d_p).contains(&rad));
    }
    // No overlaps, across the periodic y boundary too.
    let l_y = scene.geometry.l_y;
    for (a, ra) in f.rows.iter().enumerate() {
        for rb in &f.rows[a + 1..] {
            let dy = (ra[iy] - rb[iy]).abs();
            let dy = dy.min(l_y - dy);
            let d2 = (ra[ix] - rb[ix]).powi(2) + dy * dy + (ra[iz] - rb[iz]).powi(2);
            let contact = ra[ir] + rb[ir];
            assert!(d2 > contact * contact, "overlap in the lattice fill");
        }
    }
}
