//! The base case at the paper's own scale on LAMMPS: S2 at full fill height (10 cm), L_y =
//! 5 d_p, Table I's time step (1e-6 s), started from the native engine's fill of seed 1
//! (`hopper-fit deck --native-fill`), its saved analysis in `reference_data/lammps/S2-full`.
//! Compared, from the committed analyses (no run here), with
//!
//! (a) the native engine on the same scene (`reference_data/native/full-ly5/S2`, dt =
//!     t_col/15), by the criterion of `tests/consistency_statistics.rs`, stated before the
//!     LAMMPS run was made: for mdot, A and k, `|x_L - x_N| <= max(2 sqrt(se_L^2 + se_N^2),
//!     0.03 |x_L|)`, and for sigma_rr the RMS over the central region's bins of difference /
//!     (the same tolerance per bin) at most 1;
//! (b) Table II: A and mdot (at the run's thickness, Eq. 10) within 5 %, k within 6 %.

use std::path::Path;

use hopper_fit::analysis::saved::load_saved;
use hopper_fit::fit::CentralRegion;
use hopper_fit::theory::table_two::table_two_row;

const LAMMPS: &str = "reference_data/lammps/S2-full";
const NATIVE: &str = "reference_data/native/full-ly5/S2";

fn tolerance(reference: f64, se_a: f64, se_b: f64) -> f64 {
    let se = (se_a * se_a + se_b * se_b).sqrt();
    let se = if se.is_finite() { se } else { 0.0 };
    (2.0 * se).max(0.03 * reference.abs())
}

#[test]
fn lammps_at_table_one_settings_agrees_with_native_and_table_two() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (scene, lmp) = load_saved(&root.join(LAMMPS)).unwrap();
    let (native_scene, nat) = load_saved(&root.join(NATIVE)).unwrap();
    assert_eq!((scene.name.as_str(), scene.scale.name()), ("S2", "full"));
    assert_eq!(scene.dt, 1e-6, "LAMMPS at Table I's time step");
    assert_eq!(scene.geometry.l_y, 5.0 * scene.particles.d_p);
    let mut same = native_scene.clone();
    same.dt = scene.dt;
    same.seed = scene.seed;
    assert_eq!(same, scene, "the native run is of another scene");
    let (l, n) = (&lmp.summary, &nat.summary);

    let mut failures = Vec::new();
    for (name, el, en) in [
        ("mdot", l.mdot_g_per_s, n.mdot_g_per_s),
        ("A", l.a_fitted, n.a_fitted),
        ("k", l.k_fitted, n.k_fitted),
    ] {
        let (el, en) = (el.unwrap(), en.unwrap());
        let (xl, xn) = (el.value, en.value);
        let tol = tolerance(xl, el.se.unwrap(), en.se.unwrap());
        eprintln!(
            "{name}: LAMMPS {xl:.4}, native {xn:.4}, difference {:+.4}, tolerance {tol:.4}",
            xl - xn
        );
        if (xl - xn).abs() > tol {
            failures.push(format!("{name}: {xl} vs {xn}, tolerance {tol}"));
        }
    }
    let (pl, pn) = (lmp.profile.as_ref().unwrap(), nat.profile.as_ref().unwrap());
    // The same bins; a centre averaged over seeds may differ from one run's in the last bit.
    let binned_alike = pl.mean.r.len() == pn.mean.r.len()
        && pl
            .mean
            .r
            .iter()
            .zip(&pn.mean.r)
            .all(|(a, b)| (a - b).abs() <= 1e-12 * a.abs());
    assert!(binned_alike, "the two analyses binned differently");
    let region = CentralRegion::between_boundary_layers(
        scene.geometry.r1(),
        l.r2_cm.min(n.r2_cm),
        scene.particles.d_p,
    );
    let q: Vec<f64> = (0..pl.mean.r.len())
        .filter(|&k| region.contains(pl.mean.r[k]))
        .map(|k| {
            let (a, b) = (pl.mean.sigma_rr[k], pn.mean.sigma_rr[k]);
            (a - b) / tolerance(a, pl.se.sigma_rr[k], pn.se.sigma_rr[k])
        })
        .collect();
    assert!(q.len() >= 5, "only {} bins in the central region", q.len());
    let rms = (q.iter().map(|x| x * x).sum::<f64>() / q.len() as f64).sqrt();
    eprintln!(
        "sigma_rr: RMS of difference / tolerance over {} bins = {rms:.2}",
        q.len()
    );
    if rms > 1.0 {
        failures.push(format!("sigma_rr profile: RMS {rms}"));
    }
    assert!(failures.is_empty(), "engines disagree: {failures:?}");

    // Table II (A at any thickness, mdot scaled to the run's L_y by Eq. 10).
    let paper = table_two_row("S2").unwrap().unwrap();
    let paper_l_y = 10.0 * scene.particles.d_p;
    for (name, x, paper, tol) in [
        ("A", l.a_fitted.unwrap().value, paper.a_fitted, 0.05),
        (
            "mdot",
            l.mdot_g_per_s.unwrap().value,
            paper.mdot * scene.geometry.l_y / paper_l_y,
            0.05,
        ),
        ("k", l.k_fitted.unwrap().value, paper.k_fitted, 0.06),
    ] {
        let d = x / paper - 1.0;
        eprintln!(
            "{name}: {x:.4} against Table II's {paper:.4}: {:+.2} %",
            100.0 * d
        );
        assert!(d.abs() <= tol, "{name} {:+.2} % from Table II", 100.0 * d);
    }
}
