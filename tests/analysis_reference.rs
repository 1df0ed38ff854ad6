//! The main command on the committed LAMMPS reference run (reference_data/lammps/S2-ci): the
//! Savage assumptions hold where the paper says they do.

use std::path::Path;
use std::process::Command;

use hopper_fit::analysis::{AnalysisOptions, Estimate, RunOptions, analyse, analyse_run, discover};
use hopper_fit::fit::CentralRegion;
use hopper_fit::scene::HopperScene;

const RUN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/reference_data/lammps/S2-ci");

fn analysis() -> hopper_fit::analysis::Analysis {
    let runs = discover(&[format!("{RUN}/dumps")]).unwrap();
    assert_eq!(runs.len(), 1, "one run folder");
    let scene_path = runs[0].scene.clone().expect("scene.toml next to the dumps");
    let scene = HopperScene::load(&scene_path).unwrap();
    let opts = RunOptions {
        analysis: AnalysisOptions::default(),
        threads: 2,
        progress: false,
    };
    let result = analyse_run(&runs[0], &scene, &opts).unwrap();
    analyse(vec![result], &scene).unwrap()
}

#[test]
fn savage_assumptions_hold_on_the_lammps_reference_run() {
    let a = analysis();
    let s = &a.summary;
    eprintln!("{}", serde_json::to_string_pretty(s).unwrap());
    // v_r = -A/r in the central region.
    assert!(s.a_r_squared.unwrap() > 0.98, "R^2 = {:?}", s.a_r_squared);
    assert!(s.a_fitted.unwrap().value > 0.0);
    // k flat there.
    assert_eq!(s.k_flat, Some(true));
    let k = s.k_fitted.unwrap().value;
    assert!((1.5..3.0).contains(&k), "k = {k}");
    // sigma_rr peaks at intermediate r, with a non-zero exit stress.
    let p = &a.profile.as_ref().unwrap().mean;
    let (imax, _) = p
        .sigma_rr
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    let region = CentralRegion::between_boundary_layers(s.r1_cm, s.r2_cm, 0.1);
    assert!(
        region.contains(p.r[imax]),
        "max of sigma_rr at r = {}",
        p.r[imax]
    );
    let Estimate { value: f, se: fse } = s.exit_stress_fraction.unwrap();
    assert!(f > 0.05 && f < 0.9, "exit stress fraction {f}");
    // One run: the per-bin errors come from its time blocks, and say so.
    let avg = a.profile.as_ref().unwrap();
    assert_eq!(
        avg.se_source,
        hopper_fit::cg::ErrorSource::TimeBlocks {
            n: s.frames_used as usize
        }
    );
    assert!(
        s.profile_se_source.contains("time blocks"),
        "{}",
        s.profile_se_source
    );
    assert!(avg.se.sigma_rr[imax] > 0.0 && avg.se.sigma_rr[imax] < 0.2 * p.sigma_rr[imax]);
    let fse = fse.unwrap();
    assert!(
        fse.is_finite() && fse > 0.0 && fse < f,
        "exit fraction se {fse}"
    );
    // Steady discharge found, static bed found, mass flow rate positive with an error bar.
    assert_eq!(s.steady_window_s.len(), 1);
    // Several flow frames for the time-block errors: the reference's collection has 14, of
    // which the steady window keeps 7 (the run of 2026-12-15; 17 of 17 in the run before the
    // deletion moved to the orifice plane).
    assert!(s.frames_used >= 5 && s.static_frames_used >= 1);
    let mdot = s.mdot_g_per_s.unwrap();
    assert!(mdot.value > 0.0 && mdot.se.unwrap() > 0.0);
    // Savage with the fitted k overpredicts A (the paper: by 36-100 %).
    assert!(s.a_savage.unwrap() > s.a_fitted.unwrap().value);
}

#[test]
fn main_command_writes_tables_and_json() {
    let out = tempfile::tempdir().unwrap();
    let dumps: Vec<String> = std::fs::read_dir(Path::new(RUN).join("dumps"))
        .unwrap()
        .map(|e| e.unwrap().path().display().to_string())
        .collect();
    let run = |force: bool| {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_hopper-fit"));
        cmd.arg("--dumps")
            .args(&dumps)
            .arg("--out")
            .arg(out.path())
            .arg("--json");
        if force {
            cmd.arg("--force");
        }
        cmd.output().unwrap()
    };
    let o = run(false);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "A_fitted",
        "A_fitted_se",
        "k_fitted",
        "A_savage",
        "mdot_g_per_s",
        "mdot_se",
        "exit_stress_fraction",
        "mu_s",
        "a",
        "phi0",
        "c",
        "steady_window_s",
        "frames_used",
    ] {
        assert!(json.get(key).is_some(), "JSON lacks `{key}`");
    }
    for f in [
        "fits.json",
        "profile.csv",
        "profile.parquet",
        "map.csv",
        "count.csv",
    ] {
        assert!(out.path().join(f).is_file(), "{f} not written");
    }
    // A second run does not overwrite the results without --force.
    let again = run(false);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    assert!(run(true).status.success());
}

#[test]
fn main_command_refuses_dumps_without_a_scene() {
    let dir = tempfile::tempdir().unwrap();
    let src = Path::new(RUN).join("dumps/flow.0000220000.particles.gz");
    std::fs::copy(&src, dir.path().join("a.dump.gz")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .arg("--dumps")
        .arg(dir.path().join("a.dump.gz"))
        .arg("--out")
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no scene"));
}

/// The table of the reference run in docs/analysis.md, at the precision it is printed.
#[test]
fn the_documented_numbers_of_the_reference_run() {
    let a = analysis();
    let s = &a.summary;
    let f = |x: Option<f64>, digits: usize| format!("{:.*}", digits, x.unwrap());
    let v = |e: Option<Estimate>, digits: usize| f(e.map(|e| e.value), digits);
    let pm = |e: Option<Estimate>, digits: usize| {
        let (x, se) = Estimate::split(e);
        format!("{} +- {}", f(x, digits), f(se, digits))
    };
    let doc =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/analysis.md")).unwrap();
    let rows = [
        format!(
            "| A fitted (Eq. 4) | {} cm^2/s, R^2 = {} |",
            pm(s.a_fitted, 2),
            f(s.a_r_squared, 3)
        ),
        format!(
            "| k fitted (central region) | {}, flat (Table II S2: 2.28) |",
            pm(s.k_fitted, 3)
        ),
        format!("| A Savage (Eq. 8, fitted k) | {} cm^2/s", f(s.a_savage, 1)),
        format!("| mdot | {} g/s |", pm(s.mdot_g_per_s, 2)),
        format!("| exit stress / max | {} (", pm(s.exit_stress_fraction, 2)),
        format!(
            "| mu(I), phi(I) | mu = {} + {} I, phi = {} - {} I |",
            v(s.mu_s, 3),
            v(s.a, 2),
            v(s.phi0, 3),
            v(s.c, 2)
        ),
        format!(
            "| mu-I (Eq. 18) vs data, RMS relative | sigma_rr {}, phi {}, k {} |",
            f(s.mu_i_sigma_rr_rms, 3),
            f(s.mu_i_phi_rms, 3),
            f(s.mu_i_k_rms, 3)
        ),
        format!(
            "| Savage (Eq. 11, fitted k) vs data | sigma_rr {} |",
            f(s.savage_sigma_rr_rms, 3)
        ),
        format!(
            "| steady window | t = {} .. {} s ({} of the",
            s.steady_window_s[0][0], s.steady_window_s[0][1], s.frames_used
        ),
    ];
    for row in rows {
        assert!(doc.contains(&row), "docs/analysis.md lacks `{row}`");
    }
    assert_eq!(s.k_flat, Some(true));
}
