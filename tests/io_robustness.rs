//! Robustness of the readers on corrupted input: a property test mutates valid dumps
//! (truncation, deleted or duplicated fields, garbage, CRLF, NaN) and checks that reading never
//! panics and either succeeds or fails with an error naming the file and a line inside it.
//! The case count is bounded so the test takes seconds.

use std::path::Path;

use hopper_fit::io::{DumpCustomReader, DumpLocalReader, ReadError, read_ave, read_log};
use proptest::prelude::*;

const NAME: &str = "mutated.dump";

fn dump_custom(frames: &[(u64, usize)]) -> String {
    let mut s = String::new();
    for (k, &(t, n)) in frames.iter().enumerate() {
        if k == 0 {
            s.push_str("ITEM: UNITS\ncgs\n");
        }
        s.push_str(&format!(
            "ITEM: TIME\n{}\nITEM: TIMESTEP\n{t}\nITEM: NUMBER OF ATOMS\n{n}\n\
             ITEM: BOX BOUNDS ff pp ff\n-1.5 1.5\n0 1\n-0.1 3.2\n\
             ITEM: ATOMS id type radius x y z vx vy vz c_s[1]\n",
            t as f64 * 1e-6
        ));
        for i in 0..n {
            let v = (i as f64 + 1.0) * 0.37 + t as f64 * 1e-3;
            s.push_str(&format!(
                "{} {} 0.05 {v} {} {} -{v} 1e-3 {} 12.5\n",
                i + 1,
                1 + i % 2,
                v * 0.5,
                v * 2.0,
                v * 1e-7
            ));
        }
    }
    s
}

fn dump_local(frames: &[(u64, usize)]) -> String {
    let mut s = String::new();
    for &(t, n) in frames {
        s.push_str(&format!(
            "ITEM: TIMESTEP\n{t}\nITEM: NUMBER OF ENTRIES\n{n}\nITEM: BOX BOUNDS pp pp ff\n\
             0 1\n0 1\n0 2\nITEM: ENTRIES c_cp[1] c_cp[2] c_cf[1] c_cf[2] c_cf[3] c_cf[4] \
             c_cf[5] c_cf[6] c_cf[7] c_cf[8] c_cf[9] c_cf[10]\n"
        ));
        for i in 0..n {
            s.push_str(&format!(
                "{} {} 0.1 0.05 0.0 -0.08 1.5 0 -2.4 0.1 0.2 {}\n",
                i + 1,
                i + 2,
                i as f64 * 0.01
            ));
        }
    }
    s
}

/// The mutations.
#[derive(Debug, Clone)]
enum Mutation {
    Truncate(usize),
    DeleteField(usize),
    DuplicateField(usize),
    InsertGarbage(usize, String),
    Crlf,
    NanField(usize),
    ReplaceByte(usize, u8),
    DeleteLine(usize),
    DuplicateLine(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::Truncate),
        any::<usize>().prop_map(Mutation::DeleteField),
        any::<usize>().prop_map(Mutation::DuplicateField),
        (any::<usize>(), "[ -~\n\t]{1,12}").prop_map(|(p, g)| Mutation::InsertGarbage(p, g)),
        Just(Mutation::Crlf),
        any::<usize>().prop_map(Mutation::NanField),
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Mutation::ReplaceByte(p, b)),
        any::<usize>().prop_map(Mutation::DeleteLine),
        any::<usize>().prop_map(Mutation::DuplicateLine),
    ]
}

/// Byte ranges of whitespace-separated fields.
fn fields(b: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, &c) in b.iter().enumerate() {
        let ws = c.is_ascii_whitespace();
        match (start, ws) {
            (None, false) => start = Some(i),
            (Some(s), true) => {
                out.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, b.len()));
    }
    out
}

fn line_starts(b: &[u8]) -> Vec<usize> {
    std::iter::once(0)
        .chain(
            b.iter()
                .enumerate()
                .filter(|(_, c)| **c == b'\n')
                .map(|(i, _)| i + 1),
        )
        .filter(|&i| i < b.len())
        .collect()
}

fn apply(mut b: Vec<u8>, m: &Mutation) -> Vec<u8> {
    let f = fields(&b);
    let ls = line_starts(&b);
    match m {
        Mutation::Truncate(p) => b.truncate(p % (b.len() + 1)),
        Mutation::DeleteField(k) if !f.is_empty() => {
            let (s, e) = f[k % f.len()];
            b.drain(s..e);
        }
        Mutation::DuplicateField(k) if !f.is_empty() => {
            let (s, e) = f[k % f.len()];
            let mut dup = b[s..e].to_vec();
            dup.push(b' ');
            b.splice(s..s, dup);
        }
        Mutation::InsertGarbage(p, g) => {
            let p = p % (b.len() + 1);
            b.splice(p..p, g.bytes());
        }
        Mutation::Crlf => {
            b = b
                .iter()
                .flat_map(|&c| {
                    if c == b'\n' {
                        vec![b'\r', b'\n']
                    } else {
                        vec![c]
                    }
                })
                .collect();
        }
        Mutation::NanField(k) if !f.is_empty() => {
            let (s, e) = f[k % f.len()];
            b.splice(s..e, *b"nan");
        }
        Mutation::ReplaceByte(p, c) if !b.is_empty() => {
            let p = p % b.len();
            b[p] = *c;
        }
        Mutation::DeleteLine(k) if !ls.is_empty() => {
            let s = ls[k % ls.len()];
            let e = b[s..]
                .iter()
                .position(|&c| c == b'\n')
                .map_or(b.len(), |i| s + i + 1);
            b.drain(s..e);
        }
        Mutation::DuplicateLine(k) if !ls.is_empty() => {
            let s = ls[k % ls.len()];
            let e = b[s..]
                .iter()
                .position(|&c| c == b'\n')
                .map_or(b.len(), |i| s + i + 1);
            let dup = b[s..e].to_vec();
            b.splice(s..s, dup);
        }
        _ => {}
    }
    b
}

/// An error must name the file and a line within it (or one past the end, for truncation).
fn check_error(e: &ReadError, bytes: &[u8]) -> Result<(), TestCaseError> {
    let newlines = bytes.iter().filter(|&&c| c == b'\n').count() as u64;
    let lines = newlines + u64::from(!bytes.is_empty() && !bytes.ends_with(b"\n"));
    prop_assert_eq!(e.file(), Some(Path::new(NAME)), "{}", e);
    let line = e.line().unwrap_or(0);
    prop_assert!(
        line >= 1 && line <= lines + 1,
        "line {} of {}: {}",
        line,
        lines,
        e
    );
    prop_assert!(
        e.to_string().starts_with(&format!("{NAME}:{line}: ")),
        "{}",
        e
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn dump_custom_mutations_never_panic(
        ms in prop::collection::vec(mutation(), 1..4),
        threads in 1usize..3,
    ) {
        let mut b = dump_custom(&[(0, 5), (100, 3), (200, 4)]).into_bytes();
        for m in &ms {
            b = apply(b, m);
        }
        let reader = DumpCustomReader::from_reader(std::io::Cursor::new(b.clone()), NAME)
            .threads(threads);
        for item in reader {
            match item {
                Ok(f) => {
                    prop_assert_eq!(f.pos.len(), f.id.len());
                    prop_assert!(f.pos.iter().flatten().all(|v| v.is_finite()));
                }
                Err(e) => check_error(&e, &b)?,
            }
        }
    }

    #[test]
    fn dump_local_mutations_never_panic(ms in prop::collection::vec(mutation(), 1..4)) {
        let mut b = dump_local(&[(0, 4), (10, 2)]).into_bytes();
        for m in &ms {
            b = apply(b, m);
        }
        let reader = DumpLocalReader::from_reader(std::io::Cursor::new(b.clone()), NAME);
        for item in reader.contacts(Default::default()) {
            if let Err(e) = item {
                check_error(&e, &b)?;
            }
        }
    }
}

/// Regression (found by the property test in CI): a file cut inside its first line and then
/// stripped of its first field is one blank line without a newline. The reader calls it empty
/// at line 2, one past its end; the check counted a last line without a newline as past the
/// end and allowed only line 1.
#[test]
fn an_unterminated_blank_line_is_an_empty_file_ending_at_line_2() {
    let mut b = dump_local(&[(0, 4), (10, 2)]).into_bytes();
    for m in [
        Mutation::Truncate(17040307005247005266),
        Mutation::DeleteField(0),
    ] {
        b = apply(b, &m);
    }
    assert!(!b.contains(&b'\n') && !b.is_empty(), "{b:?}");
    let e = DumpLocalReader::from_reader(std::io::Cursor::new(b.clone()), NAME)
        .contacts(Default::default())
        .find_map(Result::err)
        .expect("an error");
    assert!(
        e.to_string().starts_with(&format!("{NAME}:2: empty file")),
        "{e}"
    );
    check_error(&e, &b).unwrap();
}

#[test]
fn unmutated_inputs_read() {
    let frames: Vec<_> = DumpCustomReader::from_reader(
        std::io::Cursor::new(dump_custom(&[(0, 5), (100, 3)]).into_bytes()),
        NAME,
    )
    .collect::<Result<_, _>>()
    .unwrap();
    assert_eq!(frames.len(), 2);
    let contacts: Vec<_> = DumpLocalReader::from_reader(
        std::io::Cursor::new(dump_local(&[(0, 4)]).into_bytes()),
        NAME,
    )
    .contacts(Default::default())
    .collect::<Result<_, _>>()
    .unwrap();
    assert_eq!(contacts[0].contacts.len(), 4);
}

#[test]
fn fix_ave_and_log_readers_survive_truncation() {
    let dir = tempfile::tempdir().unwrap();
    let ave = "# Chunk-averaged data for fix cc and group all\n# Timestep Number-of-chunks Total-count\n\
               # Chunk Coord1 Ncount density/mass\n100 2 10\n1 0.5 4 2.5\n2 1.5 6 2.4\n200 2 9\n1 0.5 4 2.5\n2 1.5 5 2.3\n";
    let log = "LAMMPS (22 Jul 2025)\nPer MPI rank memory allocation (min/avg/max) = 5 | 5 | 5 Mbytes\n\
               Step Atoms KinEng\n0 100 0.5\n100 99 0.6\nWARNING: something (src/x.cpp:1)\n200 98 0.7\n\
               Loop time of 1.0 on 1 procs for 200 steps with 98 atoms\n";
    for (name, text) in [("a.ave", ave), ("log.lammps", log)] {
        for cut in 0..text.len() {
            let p = dir.path().join(name);
            std::fs::write(&p, &text.as_bytes()[..cut]).unwrap();
            let r = if name == "a.ave" {
                read_ave(&p).map(|_| ())
            } else {
                read_log(&p).map(|_| ())
            };
            if let Err(e) = r {
                assert_eq!(e.file(), Some(p.as_path()), "{e}");
                assert!(e.line().is_some(), "{e}");
            }
        }
    }
}
