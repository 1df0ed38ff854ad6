//! `dump local` (tables and contacts), `fix ave/time`, `fix ave/chunk` and log thermo tables.

use hopper_fit::frame::{Contact, ContactFrame, SimBox};
use hopper_fit::io::{
    AveFile, ContactColumns, DumpLocalReader, DumpLocalWriter, FileKind, detect_kind, read_ave,
    read_log, read_log_settings,
};

const LOCAL: &str = "ITEM: TIMESTEP\n500\nITEM: NUMBER OF ENTRIES\n2\nITEM: BOX BOUNDS ff pp ff\n\
-1 1\n0 1\n0 3\nITEM: ENTRIES c_cp[1] c_cp[2] c_cf[1] c_cf[2] c_cf[3] c_cf[4] c_cf[5] c_cf[6] \
c_cf[7] c_cf[8] c_cf[9] c_cf[10]\n\
3 7 0.1 0.06 0 -0.08 12 0 -16 0.5 0.25 0.375\n\
7 9 0.1 0 0.1 0 0 3 0 -1 0 2\n";

#[test]
fn dump_local_table_and_default_contact_spec() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("contacts.local");
    std::fs::write(&p, LOCAL).unwrap();
    assert_eq!(detect_kind(&p).unwrap(), FileKind::DumpLocal);
    let frames: Vec<_> = DumpLocalReader::open(&p)
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(frames.len(), 1);
    assert_eq!(frames[0].len(), 2);
    assert_eq!(frames[0].column("c_cf[1]"), Some(&[0.1, 0.1][..]));
    let c = frames[0].contacts(&ContactColumns::default()).unwrap();
    assert_eq!(c.timestep, 500);
    assert_eq!(
        c.contacts[0],
        Contact {
            i: 3,
            j: 7,
            branch: [0.06, 0.0, -0.08],
            force: [12.5, 0.25, -15.625],
        }
    );
    assert_eq!(c.contacts[1].force, [-1.0, 3.0, 2.0]);
    // A spec naming a column the file lacks: the error names the ENTRIES line.
    let mut spec = ContactColumns::default();
    spec.forces[1][2] = "c_cf[11]".into();
    let e = frames[0].contacts(&spec).unwrap_err();
    assert!(
        e.to_string()
            .contains("contacts.local:9: expected column `c_cf[11]`"),
        "{e}"
    );
}

#[test]
fn dump_local_round_trip_native_layout() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("c.local.gz");
    let frames = vec![
        ContactFrame {
            timestep: 1,
            contacts: vec![
                Contact {
                    i: 1,
                    j: 2,
                    branch: [0.1, -1e-9, 0.3],
                    force: [1e5 / 3.0, 0.0, -2.5],
                },
                Contact {
                    i: 40_000,
                    j: 3,
                    branch: [0.0; 3],
                    force: [f64::MIN_POSITIVE, 1e300, -0.1],
                },
            ],
        },
        ContactFrame {
            timestep: 2,
            contacts: vec![],
        },
    ];
    let sim_box = SimBox {
        lo: [0.0; 3],
        hi: [1.0; 3],
        tilt: None,
        boundary: ["pp".into(), "pp".into(), "ff".into()],
    };
    let mut w = DumpLocalWriter::create(&p).unwrap();
    for f in &frames {
        w.write_frame(f, &sim_box).unwrap();
    }
    w.finish().unwrap();
    let back: Vec<_> = DumpLocalReader::open(&p)
        .unwrap()
        .threads(2)
        .contacts(ContactColumns::native())
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(back, frames);
}

#[test]
fn fix_ave_time_scalar_and_vector_modes() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("flow.ave");
    std::fs::write(
        &p,
        "# Time-averaged data for fix flow\n# TimeStep v_n v_mdot\n1000 4000 0.5\n2000 3990 0.75\n",
    )
    .unwrap();
    assert_eq!(detect_kind(&p).unwrap(), FileKind::AveTime);
    let AveFile::Series(s) = read_ave(&p).unwrap() else {
        panic!("expected a series")
    };
    assert_eq!(s.timesteps, vec![1000, 2000]);
    assert_eq!(s.column("v_mdot"), Some(&[0.5, 0.75][..]));

    let q = dir.path().join("vec.ave");
    std::fs::write(
        &q,
        "# Time-averaged data for fix v\n# TimeStep Number-of-rows\n# Row c_a[1] c_a[2]\n\
         100 2\n1 1.5 2.5\n2 3.5 4.5\n200 1\n1 5 6\n",
    )
    .unwrap();
    let AveFile::Blocks(b) = read_ave(&q).unwrap() else {
        panic!("expected blocks")
    };
    assert_eq!(b.blocks.len(), 2);
    assert_eq!(b.blocks[0].data[2], vec![2.5, 4.5]);
    assert_eq!(b.blocks[1].timestep, 200);
    assert_eq!(b.column_index("c_a[1]"), Some(1));
}

#[test]
fn fix_ave_chunk_blocks_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("chunk.ave");
    let text = "# Chunk-averaged data for fix cc and group all\n\
                # Timestep Number-of-chunks Total-count\n\
                # Chunk Coord1 Ncount density/mass\n\
                100 2 10\n  1 0.5 4 2.5\n  2 1.5 6 2.4\n200 2 9\n  1 0.5 4 2.5\n  2 1.5 5 2.3\n";
    std::fs::write(&p, text).unwrap();
    assert_eq!(detect_kind(&p).unwrap(), FileKind::AveChunk);
    let AveFile::Blocks(b) = read_ave(&p).unwrap() else {
        panic!("expected blocks")
    };
    assert_eq!(
        b.block_columns,
        ["Timestep", "Number-of-chunks", "Total-count"]
    );
    assert_eq!(b.blocks[1].header, vec![2.0, 9.0]);
    assert_eq!(b.blocks[1].data[3], vec![2.5, 2.3]);

    std::fs::write(&p, &text[..text.len() - 12]).unwrap();
    let e = read_ave(&p).unwrap_err();
    assert!(e.is_truncation(), "{e}");
    std::fs::write(&p, text.replace("1.5 5 2.3", "1.5 5")).unwrap();
    let e = read_ave(&p).unwrap_err();
    assert!(
        e.to_string().ends_with(
            "chunk.ave:9: expected 4 columns (Chunk Coord1 Ncount density/mass), found 3"
        ),
        "{e}"
    );
}

#[test]
fn log_thermo_runs_warnings_and_cut_off() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("log.lammps");
    let text = "LAMMPS (22 Jul 2025)\nunits cgs\n\
        Per MPI rank memory allocation (min/avg/max) = 5.1 | 5.1 | 5.1 Mbytes\n\
        Step Atoms KinEng c_n\n0 4000 0 0\n100 4000 1.5e-3 12\n\
        WARNING: Fix addforce ... (src/fix_addforce.cpp:10)\n200 4000 2.5e-3 13\n\
        Loop time of 3.5 on 1 procs for 200 steps with 4000 atoms\n\n\
        Per MPI rank memory allocation (min/avg/max) = 5.1 | 5.1 | 5.1 Mbytes\n\
        Step Time Atoms\n200 0.0002 4000\n300 0.0003 3990\n400 0.00";
    std::fs::write(&p, text).unwrap();
    assert_eq!(detect_kind(&p).unwrap(), FileKind::Log);
    let runs = read_log(&p).unwrap();
    assert_eq!(runs.len(), 2);
    assert!(runs[0].complete && !runs[1].complete);
    assert_eq!(runs[0].column("Step"), Some(&[0.0, 100.0, 200.0][..]));
    assert_eq!(runs[0].skipped_lines, 1);
    assert_eq!(runs[1].column("Atoms"), Some(&[4000.0, 3990.0][..]));
    assert_eq!(runs[1].skipped_lines, 1, "the cut-off last line is skipped");
    std::fs::write(&p, "LAMMPS (22 Jul 2025)\nunits cgs\n").unwrap();
    assert!(
        read_log(&p)
            .unwrap_err()
            .to_string()
            .contains("log.lammps:2: expected a thermo table")
    );
}

#[test]
fn log_settings_are_the_echoed_commands_with_their_values() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("log.lammps");
    std::fs::write(
        &p,
        "LAMMPS (22 Jul 2025)\nvariable dt string 1e-6\nunits ${u}\nunits cgs\n\
         timestep ${dt}\ntimestep 1e-6\nrun 10\nStep Atoms\n0 5\ntimestep 5e-7 # later\n",
    )
    .unwrap();
    let s = read_log_settings(&p).unwrap();
    let units = s.units.unwrap();
    assert_eq!((units.value.as_str(), units.line), ("cgs", 4));
    let dt = s.timestep.unwrap();
    assert_eq!((dt.value, dt.line), (5e-7, 10));
    std::fs::write(&p, "LAMMPS (22 Jul 2025)\n").unwrap();
    assert_eq!(read_log_settings(&p).unwrap(), Default::default());
}
