//! LAMMPS against the native engine on one scene, in distribution: the same small wedge
//! discharge (S2 at tiny scale, the whole Sec. III protocol), five seeds per engine, each
//! seed starting both engines from the same initial bed: the native lattice fill of that seed
//! (`WedgeLayout::fill`), written as a data file (`hopper-fit deck --native-fill`) that
//! `wedge.in` reads in
//! place of its own lattice fill (`-var fill_from data`). Both engines' dumps go through the same analysis
//! (`analysis::analyse_run` + `analysis::analyse`, what `hopper-fit --dumps` runs).
//!
//! Criterion (stated before measuring): for mdot, A and k,
//! `|x_lammps - x_native| <= max(2 sqrt(se_lammps^2 + se_native^2), 0.03 |x_lammps|)`,
//! i.e. the combined standard error at the conventional two-sigma (95 %) level, or 3 %,
//! whichever is looser (at one sigma two identical engines would fail one time in three).
//! For the sigma_rr profile, the same per-bin tolerance over the central region
//! `[r1 + w, r2 - w]` (the fits' region), and the RMS over its bins of
//! `(difference / tolerance)` must not exceed 1.
//!
//! The LAMMPS runs are also checked on their own (what `lammps_wedge_tiny` checked, folded in
//! here so that CI runs the tiny LAMMPS wedge once per seed and not once more): no lost atoms,
//! N constant while the orifice is closed and non-increasing while it is open, every grain
//! inside the wedge in every frame, grains disappear only near the orifice, the contact dump
//! lists touching pairs once.
//!
//! The lattice itself is also compared: LAMMPS's own fill (`-var stop_after fill`) occupies
//! exactly the sites of the native fill.
//!
//! Cost (2 cores): the LAMMPS runs (one core) and the native runs (`--threads 1`) go in
//! parallel, five seeds each in sequence. With three seeds (1-3) the sigma_rr criterion failed
//! at RMS 1.04, LAMMPS 8 % above native in every bin, mdot, A and k agreeing; seeds 4 and 5
//! brought the RMS to 0.17: three seeds estimate the seed-to-seed spread of a profile too
//! poorly (two degrees of freedom, and the bins of one run move together).

mod lammps_support;

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::process::Command;

use hopper_fit::analysis::{Analysis, RunOptions, analyse, analyse_run, discover};
use hopper_fit::deck::write_wedge_deck;
use hopper_fit::dem::wedge::WedgeLayout;
use hopper_fit::fit::CentralRegion;
use hopper_fit::scene::WedgeParams;
use hopper_fit::scene::{HopperScene, Scale, system};
use lammps_support::{Frame, lammps_venv, read_dump, run_lmp};

const SEEDS: [u64; 5] = [1, 2, 3, 4, 5];

fn scene(seed: u64) -> HopperScene {
    let mut s = system("S2").unwrap().at_scale(Scale::Tiny);
    s.seed = seed;
    s
}

/// The native run of one seed through the CLI, one worker thread.
fn run_native(scene: &HopperScene, dir: &Path) -> f64 {
    let t0 = std::time::Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .args([
            "simulate",
            "--system",
            "S2",
            "--scale",
            "tiny",
            "--threads",
            "1",
        ])
        .args(["--seed", &scene.seed.to_string(), "--quiet", "--force"])
        .arg("--out")
        .arg(dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "native seed {}: {}",
        scene.seed,
        String::from_utf8_lossy(&o.stderr)
    );
    // The CLI's scene is the one whose fill LAMMPS reads.
    let written: HopperScene =
        toml::from_str(&std::fs::read_to_string(dir.join("scene.toml")).unwrap()).unwrap();
    assert_eq!(&written, scene, "the CLI ran another scene");
    t0.elapsed().as_secs_f64()
}

/// The LAMMPS run of one seed from the native fill (`hopper-fit deck --native-fill`).
fn run_lammps(venv: &Path, scene: &HopperScene, dir: &Path) -> f64 {
    let o = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .args(["deck", "--system", "S2", "--scale", "tiny", "--native-fill"])
        .args(["--seed", &scene.seed.to_string(), "--force"])
        .arg("--out")
        .arg(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let written: HopperScene =
        toml::from_str(&std::fs::read_to_string(dir.join("scene.toml")).unwrap()).unwrap();
    assert_eq!(&written, scene, "the deck is of another scene");
    let p = WedgeParams::from_scene(scene).unwrap();
    let t0 = std::time::Instant::now();
    let out = run_lmp(venv, dir, "wedge.in", &["-var", "fill_from", "data"]);
    let seconds = t0.elapsed().as_secs_f64();
    check_lammps_run(&out, scene, &p, dir);
    seconds
}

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
            x.hypot(z) < p.r_cut + p.grains.d_p,
            "step {}: grain above the cut",
            f.step
        );
    }
}

/// The whole-protocol checks of a LAMMPS wedge run from its own output.
fn check_lammps_run(out: &str, scene: &HopperScene, p: &WedgeParams, dir: &Path) {
    assert!(!out.contains("ERROR") && !out.to_lowercase().contains("lost atoms"));
    assert!(
        out.contains("hopper-fit: done at"),
        "the run did not reach its end"
    );
    // N(t): constant with the orifice closed, falling while it is open.
    let count = read_count(&dir.join("count.txt"));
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
    let flow_frames = dumps(dir, "flow.", "particles");
    let static_frames = dumps(dir, "static.", "particles");
    assert!(flow_frames.len() >= 5 && static_frames.len() >= 3);
    let expected = "id type radius mass x y z vx vy vz omegax omegay omegaz \
                    c_sa[1] c_sa[2] c_sa[3] c_sa[4] c_sa[5] c_sa[6]";
    assert_eq!(flow_frames[0].columns.join(" "), expected);
    for f in flow_frames.iter().chain(&static_frames) {
        assert_inside(f, p);
    }
    let (iid, iz) = (flow_frames[0].col("id"), flow_frames[0].col("z"));
    let mut gone = 0;
    for w in flow_frames.windows(2) {
        let later: HashSet<u64> = w[1].rows.iter().map(|r| r[iid] as u64).collect();
        for row in &w[0].rows {
            if !later.contains(&(row[iid] as u64)) {
                gone += 1;
                assert!(
                    row[iz] < p.z_exit + 3.0 * p.grains.d_p,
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
    let contacts = dumps(dir, "flow.", "contacts");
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

/// LAMMPS's own lattice fill of `scene` occupies exactly the native fill's sites (lattice
/// indices recovered from the jittered positions: the jitter is below half a spacing).
fn check_same_lattice(venv: &Path, scene: &HopperScene, dir: &Path) -> usize {
    let p = write_wedge_deck(scene, dir, true).unwrap();
    run_lmp(venv, dir, "wedge.in", &["-var", "stop_after", "fill"]);
    let frame = read_dump(&dir.join("dumps/fill_forces.dump")).remove(0);
    let [ix, iy, iz] = ["x", "y", "z"].map(|c| frame.col(c));
    let site = |x: f64, y: f64, z: f64| {
        (
            (x / p.a_x).floor() as i64,
            (y / p.a_y).floor() as i64,
            (z / p.a_z).floor() as i64,
        )
    };
    let lammps: HashSet<_> = frame
        .rows
        .iter()
        .map(|r| site(r[ix], r[iy], r[iz]))
        .collect();
    let native: HashSet<_> = WedgeLayout::from_scene(scene)
        .unwrap()
        .fill(scene)
        .pos
        .iter()
        .map(|x| site(x[0], x[1], x[2]))
        .collect();
    assert_eq!(
        lammps.len(),
        frame.rows.len(),
        "two LAMMPS grains on one site"
    );
    assert_eq!(
        lammps,
        native,
        "the lattice fills differ: {} LAMMPS sites, {} native",
        lammps.len(),
        native.len()
    );
    lammps.len()
}

/// The analysis of a set of run folders, as `hopper-fit --dumps DIR/*/dumps/*` does it.
fn analyse_dirs(dirs: &[PathBuf], scene: &HopperScene) -> Analysis {
    let patterns: Vec<String> = dirs
        .iter()
        .map(|d| d.join("dumps/*").display().to_string())
        .collect();
    let runs = discover(&patterns).unwrap();
    assert_eq!(runs.len(), dirs.len());
    let opts = RunOptions {
        analysis: Default::default(),
        threads: 1,
        progress: false,
    };
    let results = runs
        .iter()
        .map(|r| analyse_run(r, scene, &opts).unwrap())
        .collect();
    analyse(results, scene).unwrap()
}

/// The tolerance of the module doc.
fn tolerance(reference: f64, se_a: f64, se_b: f64) -> f64 {
    let se = (se_a * se_a + se_b * se_b).sqrt();
    let se = if se.is_finite() { se } else { 0.0 };
    (2.0 * se).max(0.03 * reference.abs())
}

fn same_scene_same_statistics() {
    let Some(venv) = lammps_venv("consistency_statistics") else {
        return;
    };
    let t0 = std::time::Instant::now();
    let root = tempfile::tempdir().unwrap();
    let sites = check_same_lattice(&venv, &scene(1), &root.path().join("lattice"));
    eprintln!("lattice: LAMMPS create_atoms and the native fill occupy the same {sites} sites");

    let dir = |engine: &str, seed: u64| root.path().join(format!("{engine}/{seed}"));
    let (lammps_times, native_times) = std::thread::scope(|s| {
        let lammps = s.spawn(|| {
            SEEDS
                .iter()
                .map(|&seed| run_lammps(&venv, &scene(seed), &dir("lammps", seed)))
                .collect::<Vec<f64>>()
        });
        let native = s.spawn(|| {
            SEEDS
                .iter()
                .map(|&seed| run_native(&scene(seed), &dir("native", seed)))
                .collect::<Vec<f64>>()
        });
        (lammps.join().unwrap(), native.join().unwrap())
    });
    eprintln!("wall seconds per seed: LAMMPS {lammps_times:.0?}, native {native_times:.0?}");

    let sc = scene(1);
    let dirs = |engine: &str| SEEDS.map(|seed| dir(engine, seed)).to_vec();
    let lmp = analyse_dirs(&dirs("lammps"), &sc);
    let nat = analyse_dirs(&dirs("native"), &sc);
    let (l, n) = (&lmp.summary, &nat.summary);
    assert!(
        l.errors.is_empty() && n.errors.is_empty(),
        "fits failed: LAMMPS {:?}, native {:?}",
        l.errors,
        n.errors
    );

    // The bed drains during the window, so sigma_rr depends on where the window lies.
    eprintln!("| engine | seed | steady window (s) | N at its start, end | flow frames |");
    eprintln!("|---|---|---|---|---|");
    for (engine, a) in [("LAMMPS", &lmp), ("native", &nat)] {
        for (run, seed) in a.runs.iter().zip(SEEDS) {
            if let Some((w, _)) = &run.flow {
                eprintln!(
                    "| {engine} | {seed} | {:.4} .. {:.4} | {:.0}, {:.0} | {} |",
                    w.t_start, w.t_end, run.count.n[w.start], run.count.n[w.end], run.frames_used.0
                );
            }
        }
    }

    let mut failures = Vec::new();
    eprintln!("| quantity | LAMMPS | native | difference | tolerance |");
    eprintln!("|---|---|---|---|---|");
    let rows = [
        ("mdot (g/s)", l.mdot_g_per_s, n.mdot_g_per_s),
        ("A (cm^2/s)", l.a_fitted, n.a_fitted),
        ("k", l.k_fitted, n.k_fitted),
    ];
    for (name, el, en) in rows {
        let (el, en) = (el.unwrap(), en.unwrap());
        let (xl, xn) = (el.value, en.value);
        let (sl, sn) = (el.se.unwrap_or(f64::NAN), en.se.unwrap_or(f64::NAN));
        let tol = tolerance(xl, sl, sn);
        let diff = xl - xn;
        eprintln!(
            "| {name} | {xl:.4} +- {sl:.4} | {xn:.4} +- {sn:.4} | {diff:+.4} ({:+.1} %) | {tol:.4} |",
            100.0 * diff / xl
        );
        if diff.abs() > tol {
            failures.push(format!("{name}: {xl} vs {xn}, tolerance {tol}"));
        }
    }

    // sigma_rr over the central region.
    let (pl, pn) = (lmp.profile.as_ref().unwrap(), nat.profile.as_ref().unwrap());
    assert_eq!(pl.mean.r, pn.mean.r, "the two analyses binned differently");
    let r2 = l.r2_cm.min(n.r2_cm);
    let region = CentralRegion::between_boundary_layers(sc.geometry.r1(), r2, sc.particles.d_p);
    eprintln!(
        "sigma_rr (dyn/cm^2) over the central region [{:.3}, {:.3}] cm:",
        region.r_lo, region.r_hi
    );
    eprintln!("| r (cm) | LAMMPS | native | difference / tolerance |");
    eprintln!("|---|---|---|---|");
    let mut sum_sq = 0.0;
    let mut bins = 0;
    for k in 0..pl.mean.r.len() {
        let r = pl.mean.r[k];
        if !region.contains(r) {
            continue;
        }
        let (sl, sn) = (pl.mean.sigma_rr[k], pn.mean.sigma_rr[k]);
        let tol = tolerance(sl, pl.se.sigma_rr[k], pn.se.sigma_rr[k]);
        let q = (sl - sn) / tol;
        eprintln!(
            "| {r:.3} | {sl:.1} +- {:.1} | {sn:.1} +- {:.1} | {q:+.2} |",
            pl.se.sigma_rr[k], pn.se.sigma_rr[k]
        );
        sum_sq += q * q;
        bins += 1;
    }
    assert!(bins >= 5, "only {bins} bins in the central region");
    let rms = (sum_sq / bins as f64).sqrt();
    eprintln!("sigma_rr: RMS of difference / tolerance over {bins} bins = {rms:.2} (must be <= 1)");
    if rms > 1.0 {
        failures.push(format!("sigma_rr profile: RMS {rms}"));
    }
    eprintln!(
        "consistency_statistics: {:.0} s",
        t0.elapsed().as_secs_f64()
    );
    assert!(failures.is_empty(), "engines disagree: {failures:?}");
}

fn main() {
    lammps_support::run_checks(&[("same_scene_same_statistics", same_scene_same_statistics)]);
}
