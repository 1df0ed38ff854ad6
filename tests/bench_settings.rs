//! `hopper-fit bench settings` end to end on a scene small enough for seconds: S2 with a 2 cm
//! fill, L_y = 3 d_p (about 810 grains), 0.2x kn (dt at t_col/50 of that) and phases cut to
//! 0.15 s; the base with two seeds and dt = t_col/15 with one (about 10 CPU-seconds in all). Checks the tables'
//! shape and columns, positive wall times, zero differences of the base from itself, the
//! printed verdict rule, and that a second call reuses the complete runs.

use std::path::Path;
use std::process::Command;

use hopper_fit::scene::{Scale, SceneOverrides, system};

const SETTINGS_COLUMNS: &str = "setting,dt_over_tcol,tcol_over_dt,kn_factor,ly_over_dp,seeds,\
particles,wall_s,particle_steps,mdot_g_per_s,mdot_se,A,A_se,k,k_se,d_mdot,d_A,d_k,z_mdot,z_A,\
z_k,inside,status";
const RUNS_COLUMNS: &str = "setting,dt_over_tcol,tcol_over_dt,kn_factor,ly_over_dp,seed,\
particles,steps,wall_s,particle_steps,mdot_g_per_s,mdot_se,A,A_se,k,k_se,status";

fn quick_scene(path: &Path) {
    let mut s = system("S2")
        .unwrap()
        .at_scale(Scale::Tiny)
        .with_overrides(&SceneOverrides {
            kn_factor: Some(0.2),
            fill_height: Some(2.0),
            l_y: Some(0.3),
            ..Default::default()
        })
        .unwrap();
    let p = &mut s.protocol;
    p.settle_fill_s = 0.05;
    p.settle_cut_s = 0.02;
    p.startup_s = 0.03;
    p.collect_exit_particles = 200;
    p.collect_max_s = 0.06;
    p.settle_closed_s = 0.015;
    p.collect_static_s = 0.006;
    std::fs::write(path, toml::to_string(&s).unwrap()).unwrap();
}

fn bench(scene: &Path, out: &Path, settings: &str) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_hopper-fit"))
        .args(["bench", "settings", "--scene"])
        .arg(scene)
        .args(["--settings", settings, "--seeds", "1", "--base-seeds", "2"])
        .args(["--threads", "2", "--json", "--quiet", "--out"])
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

fn column(csv: &str, name: &str) -> Vec<String> {
    let mut lines = csv.lines();
    let k = lines
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    lines
        .map(|l| l.split(',').nth(k).unwrap().to_string())
        .collect()
}

#[test]
fn settings_sweep_tables_on_a_quick_scene() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("quick.toml");
    quick_scene(&scene);
    let out = dir.path().join("sweep");
    let report = bench(&scene, &out, "base,dt15");

    let settings = std::fs::read_to_string(out.join("settings.csv")).unwrap();
    let runs = std::fs::read_to_string(out.join("settings_runs.csv")).unwrap();
    assert_eq!(settings.lines().next().unwrap(), SETTINGS_COLUMNS);
    assert_eq!(runs.lines().next().unwrap(), RUNS_COLUMNS);
    assert_eq!(column(&settings, "setting"), ["base", "dt15"]);
    assert_eq!(column(&runs, "setting"), ["base", "base", "dt15"]);
    assert_eq!(column(&runs, "status"), ["ok", "ok", "ok"], "{runs}");
    for w in column(&runs, "wall_s")
        .iter()
        .chain(&column(&settings, "wall_s"))
    {
        assert!(w.parse::<f64>().unwrap() > 0.0, "wall time {w}");
    }
    let tcol_over_dt: Vec<f64> = column(&settings, "tcol_over_dt")
        .iter()
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((tcol_over_dt[0] - 50.0).abs() < 0.5 && (tcol_over_dt[1] - 15.0).abs() < 1e-9);

    let rows = report["settings"].as_array().unwrap();
    let base = &rows[0];
    assert_eq!(base["setting"]["name"], "base");
    assert_eq!(base["seeds"], 2);
    for i in 0..3 {
        assert_eq!(base["diff"][i].as_f64(), Some(0.0), "{base}");
        assert_eq!(base["z"][i].as_f64(), Some(0.0), "{base}");
    }
    for key in ["mdot_g_per_s", "A", "k", "mdot_se", "A_se", "k_se"] {
        let v = base["values"][key].as_f64().unwrap();
        assert!(v.is_finite() && v > 0.0, "base {key} = {v}");
    }
    // dt15 is 0.3x the base's steps per simulated time.
    let ratio =
        rows[1]["particle_steps"].as_f64().unwrap() / base["particle_steps"].as_f64().unwrap();
    assert!(ratio > 0.2 && ratio < 0.45, "particle-steps ratio {ratio}");
    assert!(
        std::fs::read_to_string(out.join("settings.md"))
            .unwrap()
            .contains("Verdict rule")
    );
    assert_eq!(report["verdict"][0]["axis"], "dt");

    // A second call finds the complete runs and does not simulate them again.
    let again = bench(&scene, &out, "base");
    assert_eq!(
        again["runs"][0]["wall_s"], report["runs"][0]["wall_s"],
        "the run was not reused"
    );
}
