//! The committed LAMMPS reference run (`reference_data/lammps/S2-ci`, a real PyPI-LAMMPS run of
//! S2 at ci scale) through the whole analysis: v_r fits -A/r with R^2 > 0.98 in the central
//! region, k is flat there, sigma_rr peaks at intermediate r with a non-zero exit stress.
//!
//! The run directory is `$HOPPER_FIT_REFERENCE_RUN` or the repository's
//! `reference_data/lammps/S2-ci`; the test says loudly that it is skipped when neither exists
//! (a checkout without the reference data), and fails on any analysis error otherwise.

use std::path::PathBuf;

use hopper_fit::cg::{AnalysisOptions, Summary, analyze_dumps};
use hopper_fit::scene::HopperScene;

fn run_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("HOPPER_FIT_REFERENCE_RUN")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("reference_data/lammps/S2-ci")
        });
    dir.join("scene.toml").is_file().then_some(dir)
}

#[test]
fn reference_run_profiles_and_fits() {
    let Some(dir) = run_dir() else {
        eprintln!(
            "SKIPPED: no reference run (set HOPPER_FIT_REFERENCE_RUN or add reference_data/lammps/S2-ci)"
        );
        return;
    };
    let scene: HopperScene =
        toml::from_str(&std::fs::read_to_string(dir.join("scene.toml")).unwrap()).unwrap();
    let pats = [
        dir.join("dumps/*.particles.gz").display().to_string(),
        dir.join("dumps/*.contacts.gz").display().to_string(),
    ];
    let t0 = std::time::Instant::now();
    let res = analyze_dumps(&scene, &pats, &AnalysisOptions::default(), 0).unwrap();
    let secs = t0.elapsed().as_secs_f64();
    let summary = Summary::new(&scene, &res.runs, &res.average);
    eprintln!("{}", serde_json::to_string_pretty(&summary).unwrap());
    let run = &res.runs[0];
    eprintln!(
        "count file {:?}; window {:.4}-{:.4} s; {} frames used; static {:?}; {:.2} s",
        res.files[0].counts,
        run.steady_window.t_start,
        run.steady_window.t_end,
        run.frames_used,
        run.static_bed.as_ref().map(|s| (
            s.window.t_start,
            s.window.t_end,
            s.frames_used,
            s.stress_ratio.as_ref().map(|k| k.k)
        )),
        secs
    );
    let p = &res.average.profile.mean;
    for b in 0..p.len() {
        eprintln!(
            "r {:.3} n {:.1} phi {:.3} v_r {:.2} srr {:.1} stt {:.1} k {:.3} I {:.4} mu {:.3}",
            p.r[b],
            p.samples[b],
            p.phi[b],
            p.v_r[b],
            p.sigma_rr[b],
            p.sigma_tt[b],
            p.stress_ratio[b],
            p.inertial_number[b],
            p.friction[b]
        );
    }
    let f = &res.average.fits;
    assert!(f.velocity.r_squared > 0.98, "{:?}", f.velocity);
    assert!(f.stress_ratio.flat, "{:?}", f.stress_ratio);
    let e = &f.exit_stress;
    let d = scene.particles.d_p;
    assert!(e.fraction > 0.0 && e.fraction < 1.0, "{e:?}");
    assert!(
        e.r_max > e.r_exit + d && e.r_max < scene.geometry.r2 - d,
        "{e:?}"
    );
    assert!(summary.mdot_g_per_s > 0.0 && summary.A_savage.unwrap() > summary.A_fitted);
}
