//! Shared by the `tests/lammps_*.rs` checks: finds the PyPI LAMMPS installed by
//! `lammps_inputs/install_lammps.sh` and runs a deck with the environment it needs.
//!
//! Without LAMMPS the checks are skipped with a loud message, unless `CI` is set: then a
//! missing LAMMPS is a failure (CI installs it).

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The venv holding `bin/lmp`, if LAMMPS is installed; `None` (after a loud message) when it
/// is not and `CI` is unset; panics when it is not and `CI` is set.
pub fn lammps_venv(test: &str) -> Option<PathBuf> {
    let venv = std::env::var_os("HOPPER_FIT_LAMMPS_VENV")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join(".venv-lammps"));
    if venv.join("bin/lmp").is_file() {
        return Some(venv);
    }
    let msg = format!(
        "{test}: LAMMPS is not installed at {} (run lammps_inputs/install_lammps.sh)",
        venv.display()
    );
    if std::env::var_os("CI").is_some() {
        panic!("{msg}; CI is set, so this is a failure");
    }
    eprintln!("\n!!!!!!!! SKIPPED {msg} !!!!!!!!\n");
    None
}

/// Runs `lmp -in deck args...` in `dir`; panics with the tail of the output on failure.
/// Returns the standard output.
pub fn run_lmp(venv: &Path, dir: &Path, deck: &str, args: &[&str]) -> String {
    run_lmp_ranks(venv, dir, deck, args, 1)
}

/// [`run_lmp`] on `ranks` MPI ranks (`mpirun -np ranks lmp ...`, the venv's mpich) when
/// `ranks` > 1.
pub fn run_lmp_ranks(venv: &Path, dir: &Path, deck: &str, args: &[&str], ranks: usize) -> String {
    let lib = venv.join("lib");
    let path = format!(
        "{}:{}",
        venv.join("bin").display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let ld = match std::env::var("LD_LIBRARY_PATH") {
        Ok(old) if !old.is_empty() => format!("{}:{old}", lib.display()),
        _ => lib.display().to_string(),
    };
    let mut command = if ranks > 1 {
        let mut c = Command::new(venv.join("bin/mpirun"));
        c.args(["-np", &ranks.to_string()])
            .arg(venv.join("bin/lmp"));
        c
    } else {
        Command::new(venv.join("bin/lmp"))
    };
    let out = command
        .current_dir(dir)
        .env("PATH", path)
        .env("LD_LIBRARY_PATH", ld)
        .env("OMP_NUM_THREADS", "1")
        .args(["-in", deck, "-log", "log.lammps", "-nocite"])
        .args(args)
        .output()
        .expect("lmp starts");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    if !out.status.success() {
        let tail: Vec<&str> = stdout.lines().rev().take(30).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        panic!(
            "lmp -in {deck} in {} failed ({}):\n{}\n{}",
            dir.display(),
            out.status,
            tail.join("\n"),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    stdout
}

/// The number after `key` on the line of `text` that contains `key` (first match).
pub fn value_after(text: &str, key: &str) -> f64 {
    let line = text
        .lines()
        .find(|l| l.contains(key))
        .unwrap_or_else(|| panic!("no line with `{key}` in the LAMMPS output"));
    let rest = &line[line.find(key).unwrap() + key.len()..];
    rest.split_whitespace()
        .next()
        .and_then(|w| w.parse().ok())
        .unwrap_or_else(|| panic!("no number after `{key}` in `{line}`"))
}

/// One frame of a `dump custom` or `dump local` text file: timestep, column names, rows.
/// A minimal parser for these checks only (the crate's reader lives in `src/io`).
pub struct Frame {
    /// Timestep.
    pub step: u64,
    /// Column names.
    pub columns: Vec<String>,
    /// Rows of values.
    pub rows: Vec<Vec<f64>>,
}

impl Frame {
    /// Index of a column by name.
    pub fn col(&self, name: &str) -> usize {
        self.columns
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.columns))
    }
}

/// Parses every frame of a dump text (plain or already decompressed).
pub fn parse_dump(text: &str) -> Vec<Frame> {
    let mut frames = Vec::new();
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        if line != "ITEM: TIMESTEP" {
            continue;
        }
        let step: u64 = lines.next().unwrap().trim().parse().unwrap();
        assert!(lines.next().unwrap().starts_with("ITEM: NUMBER OF"));
        let n: usize = lines.next().unwrap().trim().parse().unwrap();
        assert!(lines.next().unwrap().starts_with("ITEM: BOX BOUNDS"));
        for _ in 0..3 {
            lines.next();
        }
        let header = lines.next().unwrap();
        let columns: Vec<String> = header
            .split_whitespace()
            .skip(2)
            .map(String::from)
            .collect();
        let rows = (0..n)
            .map(|_| {
                lines
                    .next()
                    .unwrap()
                    .split_whitespace()
                    .map(|w| w.parse().unwrap())
                    .collect()
            })
            .collect();
        frames.push(Frame {
            step,
            columns,
            rows,
        });
    }
    frames
}

/// Reads a `.gz` or plain dump file.
pub fn read_dump(path: &Path) -> Vec<Frame> {
    use std::io::Read;
    let bytes = std::fs::read(path).unwrap();
    let text = if path.extension().is_some_and(|e| e == "gz") {
        let mut s = String::new();
        flate2::read::MultiGzDecoder::new(&bytes[..])
            .read_to_string(&mut s)
            .unwrap();
        s
    } else {
        String::from_utf8(bytes).unwrap()
    };
    parse_dump(&text)
}

/// `main` of a check built with `harness = false` (Cargo.toml), so that what it measures is
/// printed in every run, passing or not, instead of being captured by the test harness.
/// Honours what `cargo test` and `cargo nextest` pass: a name filter (substring, as libtest),
/// `--exact`, and `--list` (one `name: test` line per check). A failing check panics and the
/// process exits non-zero.
pub fn run_checks(checks: &[(&str, fn())]) {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let exact = args.iter().any(|a| a == "--exact");
    let filters: Vec<&String> = args.iter().filter(|a| !a.starts_with('-')).collect();
    let selected = |name: &str| {
        filters.is_empty()
            || filters.iter().any(|f| {
                if exact {
                    name == *f
                } else {
                    name.contains(f.as_str())
                }
            })
    };
    if args.iter().any(|a| a == "--list") {
        for (name, _) in checks.iter().filter(|(n, _)| selected(n)) {
            println!("{name}: test");
        }
        return;
    }
    for (name, check) in checks.iter().filter(|(n, _)| selected(n)) {
        eprintln!("check {name} ...");
        check();
        eprintln!("check {name} ... ok");
    }
}
