//! Snapshots written one file per processor (`%` in a dump's file name), from files made here
//! in the layouts LAMMPS writes (`tests/lammps_per_processor.rs` checks them on real LAMMPS
//! output): the parts are joined by timestep, a rank's headerless `dump local` rows take rank
//! 0's header, empty files are left out, and what cannot be one snapshot is refused by name.

use std::path::Path;

use hopper_fit::io::{DumpCustomReader, DumpLocalReader};

const BOX: &str = "ITEM: BOX BOUNDS pp pp ff\n0 2\n0 1\n0 1\n";

fn atoms(step: u64, rows: &[&str]) -> String {
    format!(
        "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{}\n{BOX}ITEM: ATOMS id x y z\n{}",
        rows.len(),
        rows.iter().map(|r| format!("{r}\n")).collect::<String>()
    )
}

fn entries(step: u64, rows: &[&str]) -> String {
    format!(
        "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ENTRIES\n{}\n{BOX}ITEM: ENTRIES i j f\n{}",
        rows.len(),
        rows.iter().map(|r| format!("{r}\n")).collect::<String>()
    )
}

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

fn pattern(dir: &Path, p: &str) -> Vec<String> {
    vec![dir.join(p).display().to_string()]
}

#[test]
fn per_atom_files_of_each_rank_join_into_snapshots_in_timestep_order() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // `atoms.%`: each rank's file holds all its snapshots; rank 1's grains have all left by
    // step 20 (its file says so with a count of 0).
    write(
        d,
        "atoms.0",
        &(atoms(10, &["1 0 0 0", "2 1 0 0"]) + &atoms(20, &["1 0 0 1"])),
    );
    write(d, "atoms.1", &(atoms(10, &["3 1.5 0 0"]) + &atoms(20, &[])));
    for threads in [1, 2] {
        let frames: Vec<_> = DumpCustomReader::open_many(&pattern(d, "atoms.*"))
            .unwrap()
            .threads(threads)
            .collect::<Result<_, _>>()
            .unwrap();
        let ids: Vec<(u64, Vec<u64>)> = frames.iter().map(|f| (f.timestep, f.id.clone())).collect();
        assert_eq!(ids, [(10, vec![1, 2, 3]), (20, vec![1])]);
        assert_eq!(frames[0].pos[2], [1.5, 0.0, 0.0]);
    }
}

#[test]
fn headerless_contact_rows_take_rank_0s_header_and_empty_files_are_left_out() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for step in [100, 200] {
        write(
            d,
            &format!("c.{step}.0"),
            &entries(step, &["1 2 0.5", "2 3 0.25"]),
        );
        write(d, &format!("c.{step}.1"), "7 8 1.5\n");
        write(d, &format!("c.{step}.2"), "");
    }
    let frames: Vec<_> = DumpLocalReader::open_many(&pattern(d, "c.*"))
        .unwrap()
        .threads(2)
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(frames.len(), 2);
    for (f, step) in frames.iter().zip([100, 200]) {
        assert_eq!(f.timestep, step);
        assert_eq!(f.columns, ["i", "j", "f"]);
        assert_eq!(
            f.data,
            [
                vec![1.0, 2.0, 7.0],
                vec![2.0, 3.0, 8.0],
                vec![0.5, 0.25, 1.5]
            ]
        );
    }
    // A bad id in rank 1's rows is reported at its own file and line.
    write(d, "c.200.1", "7 8 1.5\n0 9 1.0\n");
    let spec = hopper_fit::io::ContactColumns {
        id_i: "i".into(),
        id_j: "j".into(),
        branch: ["f".into(), "f".into(), "f".into()],
        forces: vec![["f".into(), "f".into(), "f".into()]],
    };
    let err = DumpLocalReader::open_many(&pattern(d, "c.*"))
        .unwrap()
        .contacts(spec)
        .find_map(Result::err)
        .expect("an error");
    assert_eq!(err.file(), Some(d.join("c.200.1").as_path()));
    assert_eq!(err.line(), Some(2), "{err}");
}

#[test]
fn headerless_rows_of_a_whole_run_are_refused_as_unsplittable() {
    // `contacts.%`: rank 1's rows of both snapshots run together with nothing between them.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(
        d,
        "contacts.0",
        &(entries(100, &["1 2 0.5"]) + &entries(200, &["1 2 0.6"])),
    );
    write(d, "contacts.1", "7 8 1.5\n7 8 1.4\n");
    let err = DumpLocalReader::open_many(&pattern(d, "contacts.*"))
        .unwrap()
        .find_map(Result::err)
        .expect("an error");
    assert_eq!(err.file(), Some(d.join("contacts.1").as_path()));
    assert!(err.to_string().contains("more than one snapshot"), "{err}");
    // Rows with no file to take a header from.
    std::fs::remove_file(d.join("contacts.0")).unwrap();
    write(d, "pairs.0", &entries(100, &["1 2 0.5"]));
    let err = DumpLocalReader::open_many(&pattern(d, "*"))
        .err()
        .expect("an error");
    assert!(
        err.to_string()
            .contains("contacts.1:1: expected `ITEM: TIMESTEP`"),
        "{err}"
    );
}

#[test]
fn two_runs_in_one_folder_are_not_taken_for_the_ranks_of_one() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "seed1.dump", &atoms(0, &["1 0 0 0", "2 1 0 0"]));
    write(d, "seed2.dump", &atoms(0, &["1 0 0 0.5", "2 1 0 0.5"]));
    let err = DumpCustomReader::open_many(&pattern(d, "*.dump"))
        .unwrap()
        .find_map(Result::err)
        .expect("an error");
    let text = err.to_string();
    assert!(
        text.contains("timestep 0: atom 1 is in more than one of the 2 files")
            && text.contains("seed2.dump"),
        "{text}"
    );
    // Parts with other columns.
    write(
        d,
        "seed2.dump",
        "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp ff\n0 2\n0 1\n0 1\n\
         ITEM: ATOMS id x y z vx vy vz\n3 0 0 0.5 1 1 1\n",
    );
    let err = DumpCustomReader::open_many(&pattern(d, "*.dump"))
        .unwrap()
        .find_map(Result::err)
        .expect("an error");
    assert_eq!(err.file(), Some(d.join("seed2.dump").as_path()));
    assert!(
        err.to_string()
            .contains("columns `vx vy vz`, where the snapshot's parts before it have ``"),
        "{err}"
    );
}
