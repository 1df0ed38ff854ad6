//! End-to-end tests of the `dump custom` reader and writer on small generated files.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

use hopper_fit::frame::{ParticleFrame, SimBox};
use hopper_fit::io::{DumpCustomReader, DumpCustomWriter, ReadError};

/// A deterministic frame with awkward values (tiny, huge, negative, many digits).
fn frame(timestep: u64, n: usize, triclinic: bool) -> ParticleFrame {
    let v = |k: usize, c: usize| {
        let x = ((k * 7919 + c * 104_729 + timestep as usize) % 10_007) as f64 / 10_007.0;
        (x - 0.5) * 10f64.powi((c % 5) as i32 * 3 - 6) * std::f64::consts::PI
    };
    let mut extra = BTreeMap::new();
    extra.insert("c_stress[1]".to_string(), (0..n).map(|k| v(k, 9)).collect());
    extra.insert("omegax".to_string(), (0..n).map(|k| v(k, 10)).collect());
    ParticleFrame {
        timestep,
        time: Some(timestep as f64 * 1e-6),
        sim_box: SimBox {
            lo: [-2.5, -0.5, 0.0],
            hi: [2.5, 0.5, 7.25],
            tilt: triclinic.then_some([0.5, -0.25, 0.125]),
            boundary: ["ff".into(), "pp".into(), "fm".into()],
        },
        id: (0..n as u64).map(|k| k * 3 + 1).collect(),
        atom_type: Some((0..n).map(|k| (k % 2) as u32 + 1).collect()),
        radius: Some((0..n).map(|k| 0.05 + 0.01 * v(k, 0)).collect()),
        mass: Some((0..n).map(|k| 1e-3 * (1.0 + v(k, 0))).collect()),
        pos: (0..n).map(|k| [v(k, 1), v(k, 2), v(k, 3)]).collect(),
        vel: Some((0..n).map(|k| [v(k, 4), v(k, 5), v(k, 6)]).collect()),
        extra,
    }
}

fn write(path: &Path, frames: &[ParticleFrame]) {
    let mut w = DumpCustomWriter::create(path).unwrap().with_units("cgs");
    for f in frames {
        w.write_frame(f).unwrap();
    }
    w.finish().unwrap();
}

fn read_all(r: DumpCustomReader) -> Vec<ParticleFrame> {
    r.collect::<Result<Vec<_>, _>>().unwrap()
}

#[test]
fn round_trip_plain_gzip_parallel() {
    let dir = tempfile::tempdir().unwrap();
    let frames: Vec<_> = [(0, 40), (100, 37), (200, 0), (300, 12)]
        .iter()
        .map(|&(t, n)| frame(t, n, false))
        .collect();
    for name in ["a.dump", "a.dump.gz"] {
        let p = dir.path().join(name);
        write(&p, &frames);
        let r = DumpCustomReader::open(&p).unwrap();
        assert_eq!(r.units(), Some("cgs"));
        assert_eq!(read_all(r), frames, "{name}");
        assert_eq!(
            read_all(DumpCustomReader::open(&p).unwrap().threads(3)),
            frames
        );
    }
}

#[test]
fn round_trip_triclinic() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("tri.dump");
    let frames = vec![frame(5, 9, true), frame(6, 3, true)];
    write(&p, &frames);
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.contains("ITEM: BOX BOUNDS xy xz yz ff pp fm\n"));
    // LAMMPS's own layout: bounding box of the tilted cell, %.16e.
    assert!(
        text.contains("-2.7500000000000000e+00 3.0000000000000000e+00 5.0000000000000000e-01\n")
    );
    assert_eq!(read_all(DumpCustomReader::open(&p).unwrap()), frames);
}

fn header(t: u64, n: usize, cols: &str) -> String {
    format!(
        "ITEM: TIMESTEP\n{t}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS pp pp ff\n\
         0 2\n0 1\n-1 3\nITEM: ATOMS {cols}\n"
    )
}

fn read_text(text: &str) -> Vec<Result<ParticleFrame, ReadError>> {
    DumpCustomReader::from_reader(std::io::Cursor::new(text.as_bytes().to_vec()), "t.dump")
        .collect()
}

#[test]
fn columns_in_any_order_scaled_and_extra() {
    let text =
        header(7, 2, "c_s[1] zs ys id xs mass") + "5.5 0.5 0.25 2 0.5 1e-3\n-1 0 1 1 1 2e-3\n";
    let f = read_text(&text).pop().unwrap().unwrap();
    assert_eq!(f.id, vec![2, 1]);
    assert_eq!(f.pos, vec![[1.0, 0.25, 1.0], [2.0, 1.0, -1.0]]);
    assert_eq!(f.mass, Some(vec![1e-3, 2e-3]));
    assert_eq!(f.extra["c_s[1]"], vec![5.5, -1.0]);
    assert!(f.vel.is_none() && f.radius.is_none() && f.atom_type.is_none());
}

#[test]
fn triclinic_scaled_coordinates_unscale_with_tilt() {
    let text = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS xy xz yz pp pp pp\n\
                0 3 1\n0 2 0\n0 4 0\nITEM: ATOMS id xs ys zs\n1 0.5 1 0\n";
    let f = read_text(text).pop().unwrap().unwrap();
    // Bounding box 0..3 with xy = 1: the cell is x in 0..2; x = 0.5*2 + 1*1 = 2.
    assert_eq!(f.sim_box.lo, [0.0, 0.0, 0.0]);
    assert_eq!(f.sim_box.hi, [2.0, 2.0, 4.0]);
    assert_eq!(f.pos, vec![[2.0, 2.0, 0.0]]);
}

#[test]
fn diameter_gives_radius_and_wrapped_wins_over_unwrapped() {
    let text = header(0, 1, "id x y z xu yu zu diameter") + "1 0.1 0.2 0.3 2.1 0.2 0.3 0.1\n";
    let f = read_text(&text).pop().unwrap().unwrap();
    assert_eq!(f.pos, vec![[0.1, 0.2, 0.3]]);
    assert_eq!(f.radius, Some(vec![0.05]));
    assert_eq!(f.extra["xu"], vec![2.1]);
}

#[test]
fn crlf_and_changing_atom_counts() {
    let text = (header(0, 2, "id x y z")
        + "1 0 0 0\n2 1 1 1\n"
        + &header(10, 1, "id x y z")
        + "2 1 1 1\n")
        .replace('\n', "\r\n");
    let frames: Vec<_> = read_text(&text).into_iter().map(Result::unwrap).collect();
    assert_eq!(frames.len(), 2);
    assert_eq!((frames[0].len(), frames[1].len()), (2, 1));
    assert_eq!(frames[1].timestep, 10);
}

#[test]
fn truncated_last_frame_keeps_the_frames_before() {
    let full = header(0, 2, "id x y z") + "1 0 0 0\n2 1 1 1\n" + &header(5, 3, "id x y z");
    // Cut inside the second frame's atoms, then inside its last line, then in its header.
    for (text, line) in [
        (full.clone() + "1 0 0 0\n", 21),
        (full.clone() + "1 0 0 0\n2 0 0 0\n3 0 0", 23),
        (full[..full.len() - 20].to_string(), 20),
    ] {
        let items = read_text(&text);
        assert_eq!(items.len(), 2, "{text}");
        assert_eq!(items[0].as_ref().unwrap().len(), 2);
        let e = items[1].as_ref().unwrap_err();
        assert!(e.is_truncation(), "{e}");
        assert_eq!(e.line(), Some(line), "{e}");
        assert!(
            e.to_string()
                .starts_with(&format!("t.dump:{line}: truncated frame")),
            "{e}"
        );
    }
}

#[test]
fn errors_name_file_line_and_expectation() {
    let ok = header(0, 2, "id x y z") + "1 0 0 0\n2 1 1 1\n";
    let cases = [
        (
            String::new(),
            "t.dump:1: empty file: expected `ITEM: TIMESTEP`",
        ),
        (
            header(0, 2, "id x y z") + "1 0 0\n2 1 1 1\n",
            "t.dump:10: expected 4 columns, found 3",
        ),
        (
            header(0, 2, "id x y z") + "1 0 0 0 9\n2 1 1 1\n",
            "t.dump:10: expected 4 columns, found 5",
        ),
        (
            header(0, 2, "id x y z") + "1 0 abc 0\n2 1 1 1\n",
            "t.dump:10: column `y`: expected a number, found `abc`",
        ),
        (
            header(0, 2, "id x y z") + "1 0 0 0\n2 1 NaN 1\n",
            "t.dump:11: column `y`: expected a finite number, found `NaN`",
        ),
        (
            header(0, 3, "id x y z") + "1 0 0 0\n2 1 1 1\n" + &ok,
            "t.dump:12: timestep 0: expected 3 atom lines (the count on line 4, `ITEM: NUMBER OF ATOMS`), found 2",
        ),
        (
            header(0, 1, "id x y z") + "1 0 0 0\n2 1 1 1\n" + &ok,
            "t.dump:11: expected `ITEM: TIMESTEP`, found `2 1 1 1`",
        ),
        (
            header(0, 1, "id x y") + "1 0 0\n",
            "t.dump:9: expected position columns `x y z`",
        ),
        (
            header(0, 1, "x y z") + "0 0 0\n",
            "t.dump:9: expected an `id` column",
        ),
        (
            "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n1\n".to_string(),
            "t.dump:3: expected `ITEM: NUMBER OF ATOMS` (a dump custom file)",
        ),
    ];
    for (text, want) in cases {
        let items = read_text(&text);
        let e = items
            .iter()
            .find_map(|r| r.as_ref().err())
            .unwrap_or_else(|| panic!("no error for {want}"));
        assert!(e.to_string().starts_with(want), "got `{e}`, want `{want}`");
        assert!(items.last().unwrap().is_err(), "the error ends the stream");
    }
}

#[test]
fn many_files_and_globs_in_timestep_order_gzip_by_content() {
    let dir = tempfile::tempdir().unwrap();
    // Unpadded numbers sort wrongly by name (10 < 9); the reader orders by first timestep.
    for t in [9u64, 10, 100] {
        let p = dir.path().join(format!("dump.{t}"));
        write(&p, &[frame(t, 3, false)]);
    }
    // A gzip file without a .gz name.
    let gz = dir.path().join("dump.5.gz");
    write(&gz, &[frame(5, 2, false)]);
    std::fs::rename(&gz, dir.path().join("dump.5")).unwrap();
    let pattern = dir.path().join("dump.*").display().to_string();
    let r = DumpCustomReader::open_many(&[pattern]).unwrap().threads(2);
    let steps: Vec<u64> = r.map(|f| f.unwrap().timestep).collect();
    assert_eq!(steps, vec![5, 9, 10, 100]);
    let none = dir.path().join("nothing.*").display().to_string();
    assert!(matches!(
        DumpCustomReader::open_many(&[none]),
        Err(ReadError::NoFiles { .. })
    ));
}

#[test]
fn corrupt_gzip_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("a.dump.gz");
    write(&p, &[frame(0, 200, false), frame(1, 200, false)]);
    let mut bytes = std::fs::read(&p).unwrap();
    bytes.truncate(bytes.len() * 2 / 3);
    let cut = dir.path().join("cut.dump.gz");
    std::fs::File::create(&cut)
        .unwrap()
        .write_all(&bytes)
        .unwrap();
    let items: Vec<_> = DumpCustomReader::open(&cut).unwrap().collect();
    let e = items.last().unwrap().as_ref().unwrap_err();
    assert!(e.to_string().contains("cut.dump.gz:"), "{e}");
}

/// `plain` compressed in `parts` pieces one after another (LAMMPS's `dump custom/zstd` writes
/// a zstd frame per flush; `cat a.xz b.xz` or `bzip2` of a stream gives several streams).
fn compressed(codec: &str, plain: &[u8], parts: usize) -> Vec<u8> {
    let mut out = Vec::new();
    for part in plain.chunks(plain.len().div_ceil(parts)) {
        let bytes = match codec {
            "zstd" => zstd::stream::encode_all(part, 3).unwrap(),
            "xz" => {
                let mut e = liblzma::write::XzEncoder::new(Vec::new(), 1);
                e.write_all(part).unwrap();
                e.finish().unwrap()
            }
            _ => {
                let mut e = bzip2::write::BzEncoder::new(Vec::new(), bzip2::Compression::fast());
                e.write_all(part).unwrap();
                e.finish().unwrap()
            }
        };
        out.extend(bytes);
    }
    out
}

#[test]
fn zstd_xz_and_bzip2_by_content_read_as_the_plain_file_and_cut_ones_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let plain = dir.path().join("a.dump");
    let frames = [frame(0, 300, false), frame(100, 250, true)];
    write(&plain, &frames);
    let bytes = std::fs::read(&plain).unwrap();
    let want = read_all(DumpCustomReader::open(&plain).unwrap());
    assert_eq!(want.len(), 2);
    for codec in ["zstd", "xz", "bzip2"] {
        // No telling name: recognised by the magic bytes, three pieces one after another.
        let packed = compressed(codec, &bytes, 3);
        let file = dir.path().join(format!("{codec}.dump"));
        std::fs::write(&file, &packed).unwrap();
        assert_eq!(
            read_all(DumpCustomReader::open(&file).unwrap()),
            want,
            "{codec}"
        );
        let cut = dir.path().join(format!("cut-{codec}.dump"));
        std::fs::write(&cut, &packed[..packed.len() * 2 / 3]).unwrap();
        let items: Vec<_> = DumpCustomReader::open(&cut).unwrap().collect();
        let e = items.last().unwrap().as_ref().unwrap_err();
        assert!(
            e.to_string().contains(&format!("cut-{codec}.dump:")),
            "{codec}: {e}"
        );
    }
}
