//! A whole tiny-scale wedge run of `wedge.in` in the PyPI LAMMPS (fill, cut, open, flow,
//! close, static bed), checked from its own output: no lost atoms, grains leave only through
//! the orifice, the count is constant while the orifice is closed and falls while it is
//! open, and the dumps carry the columns the reader contract names.

mod lammps_support;

use std::collections::HashMap;
use std::path::Path;

use hopper_fit::deck::{WedgeParams, write_wedge_deck};
use hopper_fit::scene::{Scale, system};
use lammps_support::{Frame, lammps_venv, read_dump, run_lmp};

/// Rows of count.txt: step, time, N(all), N(above the orifice), phase.
fn read_count(path: &Path) -> Vec<[f64; 5]> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|w| w.parse().unwrap()).collect();
            assert_eq!(v.len(), 5, "count.txt line `{l}`");
            [v[0], v[1], v[2], v[3], v[4]]
        })
        .collect()
}

fn dumps(dir: &Path, prefix: &str, kind: &str) -> Vec<Frame> {
    let mut paths: Vec<_> = std::fs::read_dir(dir.join("dumps"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy().into_owned();
            n.starts_with(prefix) && n.ends_with(&format!("{kind}.gz"))
        })
        .collect();
    paths.sort();
    paths.iter().flat_map(|p| read_dump(p)).collect()
}

/// Every grain of a frame inside the wedge (overlap with a wall below 5 % of its radius) and
/// below the cut arc.
fn assert_inside(f: &Frame, p: &WedgeParams) {
    let [ix, iz, ir] = ["x", "z", "radius"].map(|c| f.col(c));
    for row in &f.rows {
        let (x, z, rad) = (row[ix], row[iz], row[ir]);
        let left = x * p.cos_a + z * p.sin_a;
        let right = -x * p.cos_a + z * p.sin_a;
        assert!(
            left > 0.95 * rad && right > 0.95 * rad,
            "step {}: grain at ({x}, {z}) is through a wall",
            f.step
        );
        assert!(
            x.hypot(z) < p.r_cut + p.d_p,
            "step {}: grain above the cut",
            f.step
        );
    }
}

#[test]
fn tiny_wedge_runs_and_grains_leave_only_through_the_orifice() {
    let Some(venv) = lammps_venv("lammps_wedge_tiny") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let scene = system("S2").unwrap().at_scale(Scale::Tiny);
    let p = write_wedge_deck(&scene, dir.path(), false).unwrap();
    let t0 = std::time::Instant::now();
    let out = run_lmp(&venv, dir.path(), "wedge.in", &[]);
    eprintln!("tiny wedge: {:.1} s", t0.elapsed().as_secs_f64());
    assert!(!out.contains("ERROR") && !out.to_lowercase().contains("lost atoms"));
    assert!(
        out.contains("hopper-fit: done at"),
        "the run did not reach its end"
    );

    // N(t): constant with the orifice closed, falling while it is open.
    let count = read_count(&dir.path().join("count.txt"));
    let by_phase =
        |ph: f64| -> Vec<f64> { count.iter().filter(|r| r[4] == ph).map(|r| r[2]).collect() };
    for ph in [0.0, 4.0, 5.0] {
        let n = by_phase(ph);
        // A phase's first row is one count interval after the cut or the close.
        assert!(!n.is_empty(), "no count.txt rows in phase {ph}");
        assert!(
            n.iter().all(|&v| v == n[0]),
            "N changes in closed phase {ph}: {n:?}"
        );
    }
    let cut = by_phase(1.0);
    assert!(
        cut.iter().all(|&v| v == cut[cut.len() - 1]),
        "N changes after the cut: {cut:?}"
    );
    let flow = by_phase(3.0);
    assert!(
        flow.windows(2).all(|w| w[1] <= w[0]),
        "N grows during the flow"
    );
    let static_n = by_phase(5.0);
    let left = cut[cut.len() - 1] - static_n[static_n.len() - 1];
    assert!(
        left >= scene.protocol.collect_exit_particles as f64,
        "only {left} grains left"
    );

    // Dumps: the reader contract's columns, grains inside the wedge, and every grain that
    // disappears between two frames was near the orifice in the earlier one.
    let flow_frames = dumps(dir.path(), "flow.", "particles");
    let static_frames = dumps(dir.path(), "static.", "particles");
    assert!(flow_frames.len() >= 5 && static_frames.len() >= 3);
    let expected = "id type radius mass x y z vx vy vz omegax omegay omegaz \
                    c_sa[1] c_sa[2] c_sa[3] c_sa[4] c_sa[5] c_sa[6]";
    assert_eq!(flow_frames[0].columns.join(" "), expected);
    for f in flow_frames.iter().chain(&static_frames) {
        assert_inside(f, &p);
    }
    let (iid, iz) = (flow_frames[0].col("id"), flow_frames[0].col("z"));
    let mut gone = 0;
    for w in flow_frames.windows(2) {
        let later: std::collections::HashSet<u64> =
            w[1].rows.iter().map(|r| r[iid] as u64).collect();
        for row in &w[0].rows {
            if !later.contains(&(row[iid] as u64)) {
                gone += 1;
                assert!(
                    row[iz] < p.z_exit + 3.0 * p.d_p,
                    "grain {} vanished from z = {} (orifice at {})",
                    row[iid],
                    row[iz],
                    p.z_exit
                );
            }
        }
    }
    assert!(gone > 0, "no grain left between flow frames");

    // Contacts: one row per touching pair, ids of existing grains, dist = |branch vector|.
    let contacts = dumps(dir.path(), "flow.", "contacts");
    assert_eq!(contacts.len(), flow_frames.len());
    let radius: HashMap<u64, f64> = flow_frames[0]
        .rows
        .iter()
        .map(|r| (r[iid] as u64, r[flow_frames[0].col("radius")]))
        .collect();
    // Each contact once (newton off lists pairs across periodic y and across ranks on both
    // sides; LAMMPS keeps one of them).
    for c in &contacts {
        let mut pairs: Vec<(u64, u64)> = c
            .rows
            .iter()
            .map(|r| (r[0].min(r[1]) as u64, r[0].max(r[1]) as u64))
            .collect();
        let n = pairs.len();
        pairs.sort_unstable();
        pairs.dedup();
        assert_eq!(pairs.len(), n, "step {}: a contact is listed twice", c.step);
        assert!(
            pairs.iter().all(|(i, j)| i != j),
            "step {}: self contact",
            c.step
        );
    }
    let c = &contacts[0];
    assert_eq!(c.columns.len(), 12);
    assert!(!c.rows.is_empty(), "no contacts in the flowing bed");
    for row in &c.rows {
        let (i, j) = (row[0] as u64, row[1] as u64);
        let d = (row[3] * row[3] + row[4] * row[4] + row[5] * row[5]).sqrt();
        assert!(
            (d / row[2] - 1.0).abs() < 1e-4,
            "dist {} vs |dx| {d}",
            row[2]
        );
        let touch = radius[&i] + radius[&j];
        assert!(
            row[2] < touch * (1.0 + 1e-5),
            "pair {i}-{j} listed but not touching"
        );
    }
}
