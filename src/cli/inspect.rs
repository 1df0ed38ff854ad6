//! `hopper-fit inspect FILE... [--json]`: what a LAMMPS output file holds (kind, frame count,
//! first and last timestep, atoms or entries in the first and last frame, column names).

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use clap::Args;
use serde::Serialize;

use crate::io::{
    AveFile, DumpCustomReader, DumpLocalReader, FileKind, ReadError, detect_kind, read_ave,
    read_log,
};

/// Arguments of `inspect`.
#[derive(Debug, Args)]
pub struct InspectArgs {
    /// Files to inspect: dump custom, dump local, fix ave/time or ave/chunk, log.lammps
    /// (plain or gzip).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Print a JSON array with one object per file.
    #[arg(long)]
    pub json: bool,
    /// Parsing threads for dumps (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

/// What `inspect` reports about one file.
#[derive(Debug, Serialize)]
pub struct FileSummary {
    /// The file.
    pub file: String,
    /// Its kind (`dump_custom`, `dump_local`, `ave_time`, `ave_chunk`, `ave_histo`, `log`).
    pub kind: FileKind,
    /// Frames (dumps), outputs (fix ave files) or thermo rows (logs).
    pub frames: usize,
    /// Timestep of the first frame.
    pub first_timestep: Option<u64>,
    /// Timestep of the last frame.
    pub last_timestep: Option<u64>,
    /// Atoms (dump custom), entries (dump local), rows (block fix ave files) or the `Atoms`
    /// thermo column (logs) in the first frame.
    pub atoms_first: Option<u64>,
    /// The same in the last frame.
    pub atoms_last: Option<u64>,
    /// Column names (of the first frame, block rows, or first thermo run).
    pub columns: Vec<String>,
    /// Thermo runs (logs only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub runs: Option<usize>,
}

fn summary(path: &Path, kind: FileKind) -> FileSummary {
    FileSummary {
        file: path.display().to_string(),
        kind,
        frames: 0,
        first_timestep: None,
        last_timestep: None,
        atoms_first: None,
        atoms_last: None,
        columns: Vec::new(),
        runs: None,
    }
}

fn note_frame(s: &mut FileSummary, timestep: u64, count: u64) {
    if s.frames == 0 {
        s.first_timestep = Some(timestep);
        s.atoms_first = Some(count);
    }
    s.frames += 1;
    s.last_timestep = Some(timestep);
    s.atoms_last = Some(count);
}

/// Summarises one file; reads every frame, so any error in the file is reported.
pub fn inspect_file(path: &Path, threads: usize) -> Result<FileSummary, ReadError> {
    let kind = detect_kind(path)?;
    let mut s = summary(path, kind);
    match kind {
        FileKind::DumpCustom => {
            let reader = DumpCustomReader::open(path)?.threads(threads);
            s.columns = reader.columns().to_vec();
            for f in reader {
                let f = f?;
                note_frame(&mut s, f.timestep, f.len() as u64);
            }
        }
        FileKind::DumpLocal => {
            for f in DumpLocalReader::open(path)?.threads(threads) {
                let f = f?;
                if s.frames == 0 {
                    s.columns = f.columns.clone();
                }
                note_frame(&mut s, f.timestep, f.len() as u64);
            }
        }
        FileKind::AveTime | FileKind::AveChunk | FileKind::AveHisto => match read_ave(path)? {
            AveFile::Series(t) => {
                s.columns = t.columns.clone();
                s.frames = t.timesteps.len();
                s.first_timestep = t.timesteps.first().copied();
                s.last_timestep = t.timesteps.last().copied();
            }
            AveFile::Blocks(b) => {
                s.columns = b.columns.clone();
                for blk in &b.blocks {
                    note_frame(&mut s, blk.timestep, blk.len() as u64);
                }
            }
        },
        FileKind::Log => {
            let runs = read_log(path)?;
            s.runs = Some(runs.len());
            s.columns = runs[0].columns.clone();
            let as_u64 = |v: f64| (v >= 0.0).then_some(v as u64);
            for run in &runs {
                let steps = run.column("Step");
                let atoms = run.column("Atoms");
                for k in 0..run.len() {
                    let t = steps.and_then(|c| as_u64(c[k]));
                    let a = atoms.and_then(|c| as_u64(c[k]));
                    if s.frames == 0 {
                        s.first_timestep = t;
                        s.atoms_first = a;
                    }
                    s.frames += 1;
                    s.last_timestep = t;
                    s.atoms_last = a;
                }
            }
        }
    }
    Ok(s)
}

/// Runs `inspect`: a summary per file on stdout; errors on stderr, exit code 1 if any.
pub fn run(a: InspectArgs) -> Result<()> {
    let mut out = Vec::new();
    let mut failed = 0;
    for f in &a.files {
        match inspect_file(f, a.threads) {
            Ok(s) => {
                if !a.json {
                    print_text(&s);
                }
                out.push(s);
            }
            Err(e) => {
                eprintln!("error: {e}");
                failed += 1;
            }
        }
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    }
    if failed > 0 {
        bail!("{failed} of {} files could not be read", a.files.len());
    }
    Ok(())
}

fn print_text(s: &FileSummary) {
    let opt = |v: Option<u64>| v.map_or_else(|| "-".to_string(), |v| v.to_string());
    let what = match s.kind {
        FileKind::DumpCustom => "atoms",
        FileKind::DumpLocal => "entries",
        FileKind::Log => "atoms (thermo)",
        _ => "rows",
    };
    let frames = match s.kind {
        FileKind::Log => format!("{} thermo rows in {} runs", s.frames, s.runs.unwrap_or(0)),
        FileKind::AveTime | FileKind::AveChunk | FileKind::AveHisto => {
            format!("{} outputs", s.frames)
        }
        _ => format!("{} frames", s.frames),
    };
    println!("{}: {}, {frames}", s.file, s.kind.name());
    println!(
        "  timesteps {} .. {}, {what} first {} last {}",
        opt(s.first_timestep),
        opt(s.last_timestep),
        opt(s.atoms_first),
        opt(s.atoms_last)
    );
    println!("  columns: {}", s.columns.join(" "));
}
