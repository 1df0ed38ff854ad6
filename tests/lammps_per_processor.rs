//! Dumps written one file per processor, as a cluster run writes them with `%` in the dump's
//! file name, read as the same snapshots as the one-file dump of the same run
//! (`lammps_inputs/checks/per_processor.in` on 2 MPI ranks): `dump custom` as one file per
//! snapshot and rank (`atoms.*.%`) and as one file per rank (`atoms.%`), `dump local` per
//! snapshot and rank, including the empty files LAMMPS writes for a rank without entries.

mod lammps_support;

use std::path::Path;

use hopper_fit::frame::ParticleFrame;
use hopper_fit::io::{DumpCustomReader, DumpLocalReader, LocalFrame};
use lammps_support::{lammps_venv, repo, run_lmp_ranks};

/// Every atom's values (id first, then type, radius, mass, position, velocity and the extra
/// columns by name), sorted by id: a frame's content whatever the order of its rows.
fn atoms_by_id(f: &ParticleFrame) -> Vec<Vec<f64>> {
    let mut rows: Vec<Vec<f64>> = (0..f.len())
        .map(|k| {
            let mut row = vec![f.id[k] as f64];
            row.extend(f.atom_type.as_ref().map(|t| f64::from(t[k])));
            row.extend(f.radius.as_ref().map(|r| r[k]));
            row.extend(f.mass.as_ref().map(|m| m[k]));
            row.extend(f.pos[k]);
            row.extend(f.vel.as_ref().map_or([f64::NAN; 3], |v| v[k]));
            row.extend(f.extra.values().map(|c| c[k]));
            row
        })
        .collect();
    rows.sort_by(|a, b| a[0].total_cmp(&b[0]));
    rows
}

/// A local frame's rows, sorted.
fn entries_sorted(f: &LocalFrame) -> Vec<Vec<f64>> {
    let mut rows: Vec<Vec<f64>> = (0..f.len())
        .map(|k| f.data.iter().map(|c| c[k]).collect())
        .collect();
    rows.sort_by(|a, b| {
        a.iter()
            .zip(b)
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    rows
}

fn particle_frames(patterns: &[&Path], threads: usize) -> Vec<ParticleFrame> {
    let patterns: Vec<String> = patterns.iter().map(|p| p.display().to_string()).collect();
    DumpCustomReader::open_many(&patterns)
        .unwrap()
        .threads(threads)
        .collect::<Result<_, _>>()
        .unwrap()
}

fn local_frames(pattern: &Path, threads: usize) -> Vec<LocalFrame> {
    DumpLocalReader::open_many(&[pattern.display().to_string()])
        .unwrap()
        .threads(threads)
        .collect::<Result<_, _>>()
        .unwrap()
}

#[test]
fn snapshots_written_one_file_per_processor_read_as_the_one_file_dump() {
    let Some(venv) = lammps_venv("lammps_per_processor") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for sub in ["single", "per_step", "per_rank"] {
        std::fs::create_dir(d.join(sub)).unwrap();
    }
    std::fs::copy(
        repo().join("lammps_inputs/checks/per_processor.in"),
        d.join("per_processor.in"),
    )
    .unwrap();
    let out = run_lmp_ranks(&venv, d, "per_processor.in", &[], 2);
    // "Loop time of ... on 2 procs for 600 steps with 1800 atoms"
    let loop_line = out.lines().find(|l| l.starts_with("Loop time")).unwrap();
    assert!(loop_line.contains("on 2 procs"), "{loop_line}");
    let words: Vec<&str> = loop_line.split_whitespace().collect();
    let atoms: usize = words[words.len() - 2].parse().unwrap();

    let single = particle_frames(&[&d.join("single/atoms.dump")], 1);
    assert_eq!(single.len(), 4, "snapshots at steps 0, 200, 400, 600");
    // Each rank's file holds part of the atoms, so the files are parts, not copies.
    let part = particle_frames(&[&d.join("per_step/atoms.200.0")], 1);
    assert!(
        !part[0].is_empty() && part[0].len() < atoms,
        "{}",
        part[0].len()
    );
    for (pattern, threads) in [
        ("per_step/atoms.*", 1),
        ("per_step/atoms.*", 2),
        ("per_rank/atoms.*", 1),
        ("per_rank/atoms.*", 2),
    ] {
        let joined = particle_frames(&[&d.join(pattern)], threads);
        assert_eq!(joined.len(), single.len(), "{pattern}");
        for (j, s) in joined.iter().zip(&single) {
            assert_eq!(j.timestep, s.timestep, "{pattern}");
            assert_eq!(j.len(), atoms, "{pattern}, step {}", j.timestep);
            assert_eq!(j.sim_box, s.sim_box);
            assert!(
                atoms_by_id(j) == atoms_by_id(s),
                "{pattern} with {threads} threads, step {}: other atoms than the one-file dump",
                j.timestep
            );
        }
    }

    for (name, some_empty) in [("contacts", false), ("corner", true)] {
        let single = local_frames(&d.join(format!("single/{name}.dump")), 1);
        assert_eq!(single.len(), 4);
        let empty = std::fs::read_dir(d.join("per_step"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with(name))
            .any(|p| std::fs::metadata(p).unwrap().len() == 0);
        assert_eq!(empty, some_empty, "{name}: a rank's file is empty");
        for threads in [1, 2] {
            let joined = local_frames(&d.join(format!("per_step/{name}.*")), threads);
            assert_eq!(joined.len(), single.len(), "{name}");
            for (j, s) in joined.iter().zip(&single) {
                assert_eq!(j.timestep, s.timestep);
                assert_eq!(j.columns, s.columns);
                assert!(s.len() > 100, "{name}: {} entries", s.len());
                assert!(
                    entries_sorted(j) == entries_sorted(s),
                    "{name}, step {}: other entries than the one-file dump",
                    j.timestep
                );
            }
        }
    }
}
