//! The reader on files LAMMPS itself wrote (reference_data/lammps/S2-ci): every frame's atom
//! count and kinetic energy agree with what LAMMPS reported for the same step in its thermo
//! output and its `fix ave/time` count file.

use std::collections::BTreeMap;

use hopper_fit::io::{AveFile, DumpCustomReader, DumpLocalReader, read_ave, read_log};

const RUN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/reference_data/lammps/S2-ci");

#[test]
fn frames_agree_with_lammps_thermo_and_count_file() {
    // Step -> (Atoms, KinEng) rows from every thermo table of the log. A step can be printed
    // twice, at the end of one run and the start of the next, with grains deleted in between
    // (the orifice closing): the dump matches one of those rows.
    let mut thermo: BTreeMap<u64, Vec<(f64, f64)>> = BTreeMap::new();
    for run in read_log(format!("{RUN}/log.lammps")).unwrap() {
        let (Some(step), Some(atoms), Some(ke)) = (
            run.column("Step"),
            run.column("Atoms"),
            run.column("KinEng"),
        ) else {
            continue;
        };
        for i in 0..run.len() {
            thermo
                .entry(step[i] as u64)
                .or_default()
                .push((atoms[i], ke[i]));
        }
    }
    let AveFile::Series(count) = read_ave(format!("{RUN}/count.txt")).unwrap() else {
        panic!("count.txt is a scalar fix ave/time file");
    };
    let n_all = count.column("v_n_all").unwrap();
    let by_step: BTreeMap<u64, f64> = count
        .timesteps
        .iter()
        .copied()
        .zip(n_all.iter().copied())
        .collect();

    let frames = DumpCustomReader::open_many(&[format!("{RUN}/dumps/*.particles.gz")])
        .unwrap()
        .threads(2);
    let (mut n_frames, mut checked_thermo) = (0, 0);
    let mut last = 0;
    for f in frames {
        let f = f.unwrap();
        assert!(f.timestep > last, "frames in timestep order");
        last = f.timestep;
        n_frames += 1;
        assert_eq!(
            f.len() as f64,
            by_step[&f.timestep],
            "count.txt at step {}",
            f.timestep
        );
        if let Some(rows) = thermo.get(&f.timestep) {
            let &(_, ke) = rows
                .iter()
                .find(|(atoms, _)| *atoms == f.len() as f64)
                .unwrap_or_else(|| {
                    panic!("step {}: {} atoms, thermo {rows:?}", f.timestep, f.len())
                });
            let m = f.mass.as_ref().unwrap();
            let v = f.vel.as_ref().unwrap();
            let sum: f64 = m
                .iter()
                .zip(v)
                .map(|(m, v)| 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]))
                .sum();
            // The dump prints 6 significant digits; thermo's KinEng is sum m v^2 / 2.
            assert!(
                (sum / ke - 1.0).abs() < 1e-4,
                "step {}: sum 1/2 m v^2 = {sum}, KinEng = {ke}",
                f.timestep
            );
            checked_thermo += 1;
        }
    }
    let files = glob::glob(&format!("{RUN}/dumps/*.particles.gz"))
        .unwrap()
        .count();
    assert!(files >= 10, "{files} particle dumps");
    assert_eq!(n_frames, files, "one frame per particle dump");
    assert!(
        checked_thermo >= 4,
        "only {checked_thermo} frames coincide with thermo output"
    );
}

#[test]
fn contact_dumps_pair_with_particle_dumps() {
    let particles: Vec<u64> = DumpCustomReader::open_many(&[format!("{RUN}/dumps/*.particles.gz")])
        .unwrap()
        .map(|f| f.unwrap().timestep)
        .collect();
    let contacts = DumpLocalReader::open_many(&[format!("{RUN}/dumps/*.contacts.gz")])
        .unwrap()
        .contacts(Default::default());
    let mut steps = Vec::new();
    for c in contacts {
        let c = c.unwrap();
        assert!(!c.contacts.is_empty());
        // The branch vector of a contact is shorter than the largest diameter (0.11 cm).
        for k in &c.contacts {
            let d = (k.branch[0].powi(2) + k.branch[1].powi(2) + k.branch[2].powi(2)).sqrt();
            assert!(
                d > 0.0 && d < 0.11,
                "branch length {d} at step {}",
                c.timestep
            );
        }
        steps.push(c.timestep);
    }
    assert_eq!(steps, particles);
}
