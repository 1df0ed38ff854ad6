//! `hopper-fit bench reader`: throughput of the `dump custom` reader on a generated wedge-like
//! dump, on one thread and on all, optionally side by side with OVITO and MDAnalysis.
//!
//! The generated dump has 16 columns (`id type radius mass x y z vx vy vz c_s[1..6]`, the
//! per-atom stress times volume) and frames whose atom count falls from 40000 to 4000 as in a
//! discharge, then restarts, until the file reaches `--size-mb`. Floats carry 6 significant
//! digits, as LAMMPS's default `%g` dump format prints them. For MDAnalysis, which refuses a
//! changing atom count, a second file of the same size with 4173 atoms in every frame is made.
//!
//! hopper-fit is timed twice per thread count: parsing all 16 columns (what OVITO does, and
//! what the analysis needs), and parsing only the 7 that MDAnalysis parses (`id x y z vx vy
//! vz`) with the other 9 skipped ([`DumpCustomReader::only_columns`]: still counted on every
//! line, not parsed). The rows say which. With `--ranks N` the changing dump is also written
//! as a cluster run with `%` in the dump's name writes it, one file per frame and rank, and
//! read back joined; the ratio to the one-file read in the same run is the cost of the layout.
//! With `--gzip-series` it is also written as one gzip file per frame (LAMMPS's `dump.*.gz`)
//! and read as a series, the files decompressed several at a time.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Args;
use serde::Serialize;

use super::wedge_dump::{WedgeShape, generate};
use super::{ScratchDir, cpu_seconds};
use crate::frame::ParticleFrame;
use crate::io::{DumpCustomReader, DumpCustomWriter};

/// Arguments of `bench reader`.
#[derive(Debug, Args)]
pub struct BenchReaderArgs {
    /// Size of the generated dump (MB, 10^6 bytes); at least 200 for the reported figures.
    #[arg(long, default_value_t = 200.0)]
    pub size_mb: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also time OVITO and MDAnalysis (needs `benches/setup_python.sh` run first).
    #[arg(long)]
    pub against_python: bool,
    /// Python interpreter with ovito and MDAnalysis.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/.venv-bench/bin/python"))]
    pub python: PathBuf,
    /// The Python benchmark script.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/python_readers.py"))]
    pub python_script: PathBuf,
    /// Directory for the generated dumps (a fresh temporary directory inside it, removed at
    /// the end).
    #[arg(long)]
    pub dir: Option<PathBuf>,
    /// Keep the generated dumps (their paths are printed) instead of removing them, e.g. to
    /// profile the reader on them with `hopper-fit inspect`.
    #[arg(long)]
    pub keep: bool,
    /// Timed repetitions of each Rust read (the best and the median are reported).
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// Also write the changing dump as one file per frame and rank for this many ranks (as
    /// `dump ... dump.*.%` on that many MPI ranks writes it) and time reading it joined; 0: no.
    #[arg(long, default_value_t = 4)]
    pub ranks: usize,
    /// Also write the changing dump as one gzip file per frame (as `dump ... dump.*.gz` writes
    /// it) and time reading that series.
    #[arg(long)]
    pub gzip_series: bool,
}

/// The columns MDAnalysis's LAMMPS DumpReader parses from this dump (it splits every line but
/// converts only ids, positions and velocities).
const MDANALYSIS_COLUMNS: &[&str] = &["x", "y", "z", "vx", "vy", "vz"];

/// One timed reader on one file.
#[derive(Debug, Clone, Serialize)]
pub struct ReaderResult {
    /// Reader name.
    pub reader: String,
    /// Columns the reader parses into numbers (`None`: all of them).
    pub columns_parsed: Option<String>,
    /// `changing` (atom count changes between frames) or `constant`.
    pub file: String,
    /// File size (bytes).
    pub bytes: u64,
    /// Wall time (s), best of the repetitions.
    pub seconds: Option<f64>,
    /// Median wall time (s) over the repetitions.
    pub seconds_median: Option<f64>,
    /// Throughput (MB/s, 10^6 bytes) from the best time.
    pub mb_per_s: Option<f64>,
    /// Frames per second from the best time.
    pub frames_per_s: Option<f64>,
    /// Frames read.
    pub frames: Option<u64>,
    /// CPU time of the read, all threads (s; Rust readers only, smallest of the repetitions).
    pub cpu_seconds: Option<f64>,
    /// Throughput per CPU-second (MB/s per core busy): bytes over CPU time.
    pub mb_per_cpu_s: Option<f64>,
    /// Why the reader failed, if it did.
    pub error: Option<String>,
}

/// Rows `range` of a frame.
fn frame_rows(f: &ParticleFrame, range: std::ops::Range<usize>) -> ParticleFrame {
    let cut = |v: &Option<Vec<f64>>| v.as_ref().map(|v| v[range.clone()].to_vec());
    ParticleFrame {
        timestep: f.timestep,
        time: f.time,
        sim_box: f.sim_box.clone(),
        id: f.id[range.clone()].to_vec(),
        atom_type: f.atom_type.as_ref().map(|v| v[range.clone()].to_vec()),
        radius: cut(&f.radius),
        mass: cut(&f.mass),
        pos: f.pos[range.clone()].to_vec(),
        vel: f.vel.as_ref().map(|v| v[range.clone()].to_vec()),
        extra: f
            .extra
            .iter()
            .map(|(k, v)| (k.clone(), v[range.clone()].to_vec()))
            .collect(),
    }
}

/// Writes every frame of `dump` as `ranks` files `<dir>/wedge.<timestep>.<rank><suffix>`
/// (gzip when `suffix` is `.gz`), each with a contiguous share of the atoms; returns the bytes
/// written.
fn split_into_ranks(dump: &Path, dir: &Path, ranks: usize, suffix: &str) -> Result<u64> {
    std::fs::create_dir_all(dir)?;
    let mut bytes = 0;
    for frame in DumpCustomReader::open(dump)? {
        let frame = frame?;
        let n = frame.len();
        for rank in 0..ranks {
            let path = dir.join(format!("wedge.{}.{rank}{suffix}", frame.timestep));
            let mut w = DumpCustomWriter::create(&path)?;
            w.write_frame(&frame_rows(
                &frame,
                n * rank / ranks..n * (rank + 1) / ranks,
            ))?;
            w.finish()?;
            bytes += std::fs::metadata(&path)?.len();
        }
    }
    Ok(bytes)
}

/// Wall times (sorted) and the CPU time of the fastest-CPU repetition.
fn time_rust(
    files: &[String],
    threads: usize,
    only: Option<&[&str]>,
    repeat: usize,
    expect: (u64, u64),
) -> Result<(Vec<f64>, Option<f64>)> {
    let mut times = Vec::new();
    let mut cpu_best: Option<f64> = None;
    for _ in 0..repeat.max(1) {
        let c0 = cpu_seconds();
        let t0 = Instant::now();
        let (mut frames, mut atoms) = (0u64, 0u64);
        let mut reader = DumpCustomReader::open_many(files)?.threads(threads);
        if let Some(only) = only {
            reader = reader.only_columns(only);
        }
        for f in reader {
            let f = f?;
            frames += 1;
            atoms += f.len() as u64;
        }
        times.push(t0.elapsed().as_secs_f64());
        if let (Some(a), Some(b)) = (c0, cpu_seconds()) {
            cpu_best = Some(cpu_best.map_or(b - a, |c: f64| c.min(b - a)));
        }
        if (frames, atoms) != expect {
            bail!(
                "read {frames} frames / {atoms} atoms from {}, wrote {} / {}",
                files.join(" "),
                expect.0,
                expect.1
            );
        }
    }
    times.sort_by(f64::total_cmp);
    Ok((times, cpu_best))
}

/// A hopper-fit configuration: threads, the columns parsed (`None`: all), its name.
type Config = (usize, Option<&'static [&'static str]>, String);

/// Times every configuration on generated files (names or a pattern) holding `bytes` bytes
/// and `expect` (frames, atoms).
fn time_configs(
    configs: &[Config],
    files: &[String],
    bytes: u64,
    file: &str,
    expect: (u64, u64),
    repeat: usize,
) -> Result<Vec<ReaderResult>> {
    configs
        .iter()
        .map(|(threads, only, name)| {
            let times = time_rust(files, *threads, *only, repeat, expect)?;
            let columns = only.map(|o| format!("id {}", o.join(" ")));
            Ok(rust_result(
                name.clone(),
                columns,
                file,
                bytes,
                expect.0,
                &times,
            ))
        })
        .collect()
}

fn rust_result(
    name: String,
    columns_parsed: Option<String>,
    file: &str,
    bytes: u64,
    frames: u64,
    (times, cpu): &(Vec<f64>, Option<f64>),
) -> ReaderResult {
    let best = times[0];
    ReaderResult {
        cpu_seconds: *cpu,
        mb_per_cpu_s: cpu.filter(|&c| c > 0.0).map(|c| bytes as f64 / 1e6 / c),
        reader: name,
        columns_parsed,
        file: file.into(),
        bytes,
        seconds: Some(best),
        seconds_median: Some(times[times.len() / 2]),
        mb_per_s: Some(bytes as f64 / 1e6 / best),
        frames_per_s: Some(frames as f64 / best),
        frames: Some(frames),
        error: None,
    }
}

#[derive(serde::Deserialize)]
struct PyRow {
    reader: String,
    version: String,
    file: String,
    bytes: u64,
    seconds: f64,
    frames: Option<u64>,
    cpu_seconds: Option<f64>,
    error: Option<String>,
}

fn run_python(a: &BenchReaderArgs, changing: &Path, constant: &Path) -> Result<Vec<ReaderResult>> {
    if !a.python.exists() {
        bail!(
            "{} not found: run benches/setup_python.sh first (a venv with ovito and MDAnalysis)",
            a.python.display()
        );
    }
    let out = Command::new(&a.python)
        .arg(&a.python_script)
        .arg("--file")
        .arg(changing)
        .arg("--constant-file")
        .arg(constant)
        .arg("--json")
        .output()
        .with_context(|| format!("running {}", a.python_script.display()))?;
    if !out.status.success() {
        bail!(
            "{} failed: {}",
            a.python_script.display(),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let mut rows = Vec::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let Ok(r) = serde_json::from_str::<PyRow>(line) else {
            continue;
        };
        let ok = r.error.is_none();
        rows.push(ReaderResult {
            reader: format!("{} {}", r.reader, r.version),
            columns_parsed: (r.reader == "mdanalysis").then(|| "id x y z vx vy vz".to_string()),
            file: r.file,
            bytes: r.bytes,
            seconds: Some(r.seconds),
            seconds_median: None,
            mb_per_s: ok.then(|| r.bytes as f64 / 1e6 / r.seconds),
            frames_per_s: r.frames.filter(|_| ok).map(|f| f as f64 / r.seconds),
            frames: r.frames,
            cpu_seconds: r.cpu_seconds,
            mb_per_cpu_s: r
                .cpu_seconds
                .filter(|&c| c > 0.0 && ok)
                .map(|c| r.bytes as f64 / 1e6 / c),
            error: r.error,
        });
    }
    Ok(rows)
}

#[derive(Serialize)]
struct Report {
    cores: usize,
    size_mb: f64,
    frames_changing: u64,
    frames_constant: Option<u64>,
    results: Vec<ReaderResult>,
    ratios: Vec<Ratio>,
}

#[derive(Serialize)]
struct Ratio {
    rust: String,
    other: String,
    file: String,
    /// Ratio of wall-clock throughputs.
    speedup: f64,
    /// Ratio of throughputs per CPU-second.
    speedup_cpu: Option<f64>,
}

impl Ratio {
    /// `r` against `o` on the same file, when both have a throughput.
    fn of(r: &ReaderResult, o: &ReaderResult) -> Option<Ratio> {
        let (x, y) = (r.mb_per_s?, o.mb_per_s?);
        Some(Ratio {
            rust: r.reader.clone(),
            other: o.reader.clone(),
            file: r.file.clone(),
            speedup: x / y,
            speedup_cpu: r.mb_per_cpu_s.zip(o.mb_per_cpu_s).map(|(a, b)| a / b),
        })
    }
}

/// Runs the benchmark.
pub fn run(a: BenchReaderArgs) -> Result<()> {
    let base = a.dir.clone().unwrap_or_else(std::env::temp_dir);
    let tmp = ScratchDir::create(&base, "reader", a.keep)?;
    let bytes = (a.size_mb * 1e6) as u64;
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let changing = tmp.path().join("wedge_changing.dump");
    let t0 = Instant::now();
    let discharge = |k: usize| 40_000 - (k * 1_500) % 36_000;
    let (frames_c, atoms_c) = generate(&changing, &WedgeShape::READER, (bytes, 0), discharge)?;
    let size_c = std::fs::metadata(&changing)?.len();
    eprintln!(
        "generated {} ({:.1} MB, {frames_c} frames, 40000 -> 4000 atoms) in {:.1} s",
        changing.display(),
        size_c as f64 / 1e6,
        t0.elapsed().as_secs_f64()
    );
    let mut results = Vec::new();
    let mut configs: Vec<Config> = Vec::new();
    for only in [None, Some(MDANALYSIS_COLUMNS)] {
        for threads in [1, cores] {
            if threads == 1 || cores > 1 {
                let mut name = format!(
                    "hopper-fit {threads} thread{}",
                    if threads > 1 { "s" } else { "" }
                );
                if only.is_some() {
                    name.push_str(", 7 cols");
                }
                configs.push((threads, only, name));
            }
        }
    }
    let one_file = |p: &Path| vec![p.display().to_string()];
    results.extend(time_configs(
        &configs,
        &one_file(&changing),
        size_c,
        "changing",
        (frames_c, atoms_c),
        a.repeat,
    )?);
    if a.ranks > 1 {
        let dir = tmp.path().join("ranks");
        let bytes = split_into_ranks(&changing, &dir, a.ranks, "")?;
        eprintln!(
            "wrote the changing dump as {} files of {} ranks ({:.1} MB)",
            frames_c as usize * a.ranks,
            a.ranks,
            bytes as f64 / 1e6
        );
        let per_rank: Vec<Config> = configs
            .iter()
            .filter(|c| c.1.is_none())
            .map(|(threads, only, name)| (*threads, *only, format!("{name}, {} ranks", a.ranks)))
            .collect();
        results.extend(time_configs(
            &per_rank,
            &[dir.join("wedge.*").display().to_string()],
            bytes,
            "changing",
            (frames_c, atoms_c),
            a.repeat,
        )?);
    }
    if a.gzip_series {
        let dir = tmp.path().join("gzip");
        let t0 = Instant::now();
        let bytes = split_into_ranks(&changing, &dir, 1, ".gz")?;
        eprintln!(
            "wrote the changing dump as {frames_c} gzip files ({:.1} MB) in {:.1} s",
            bytes as f64 / 1e6,
            t0.elapsed().as_secs_f64()
        );
        let series: Vec<Config> = configs
            .iter()
            .filter(|c| c.1.is_none())
            .map(|(threads, only, name)| (*threads, *only, format!("{name}, gzip series")))
            .collect();
        // Throughput in bytes of text, as in the other rows.
        results.extend(time_configs(
            &series,
            &[dir.join("wedge.*.gz").display().to_string()],
            size_c,
            "changing",
            (frames_c, atoms_c),
            a.repeat,
        )?);
    }
    let mut frames_k = None;
    if a.against_python {
        let constant = tmp.path().join("wedge_constant.dump");
        let (frames, atoms) = generate(&constant, &WedgeShape::READER, (bytes, 0), |_| 4173)?;
        let size = std::fs::metadata(&constant)?.len();
        frames_k = Some(frames);
        eprintln!(
            "generated {} ({:.1} MB, {frames} frames of 4173 atoms, for MDAnalysis)",
            constant.display(),
            size as f64 / 1e6
        );
        results.extend(time_configs(
            &configs,
            &one_file(&constant),
            size,
            "constant",
            (frames, atoms),
            a.repeat,
        )?);
        eprintln!("running {} ...", a.python_script.display());
        results.extend(run_python(&a, &changing, &constant)?);
    }
    let mut ratios = Vec::new();
    for r in results
        .iter()
        .filter(|r| r.reader.starts_with("hopper-fit"))
    {
        for o in results
            .iter()
            .filter(|o| !o.reader.starts_with("hopper-fit") && o.file == r.file)
        {
            ratios.extend(Ratio::of(r, o));
        }
    }
    // The per-rank and gzip layouts against the one plain file, same threads and file.
    for r in results
        .iter()
        .filter(|r| r.reader.ends_with(" ranks") || r.reader.ends_with(" gzip series"))
    {
        let anchor = r.reader.rsplit_once(", ").map_or("", |(head, _)| head);
        let one_file = results
            .iter()
            .find(|o| o.reader == anchor && o.file == r.file);
        ratios.extend(one_file.and_then(|o| Ratio::of(r, o)));
    }
    let report = Report {
        cores,
        size_mb: size_c as f64 / 1e6,
        frames_changing: frames_c,
        frames_constant: frames_k,
        results,
        ratios,
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    Ok(())
}

fn print_table(r: &Report) {
    let f = |v: Option<f64>, p: usize| v.map_or_else(|| "-".into(), |v| format!("{v:.p$}"));
    println!(
        "dump custom read throughput ({} cores; MB = 10^6 bytes; Rust: best of repeats)",
        r.cores
    );
    println!(
        "hopper-fit parses all 16 columns except in the `7 cols` rows, which parse only \
         id x y z vx vy vz (the columns MDAnalysis parses) and skip the other 9 (still counted \
         on every line); OVITO parses all 16"
    );
    println!(
        "{:<30} {:<9} {:>7} {:>8} {:>8} {:>8} {:>9} {:>9}",
        "reader", "file", "MB", "s", "s median", "MB/s", "frames/s", "MB/cpu-s"
    );
    for x in &r.results {
        println!(
            "{:<30} {:<9} {:>7.1} {:>8} {:>8} {:>8} {:>9} {:>9}",
            x.reader,
            x.file,
            x.bytes as f64 / 1e6,
            f(x.seconds, 3),
            f(x.seconds_median, 3),
            f(x.mb_per_s, 1),
            f(x.frames_per_s, 1),
            f(x.mb_per_cpu_s, 1)
        );
        if let Some(e) = &x.error {
            println!("    failed: {e}");
        }
    }
    if !r.ratios.is_empty() {
        println!("speed-ups (same file; wall-clock MB/s ratio, and per CPU-second):");
        for q in &r.ratios {
            println!(
                "  {:<30} / {:<18} ({:<8}) = {:>6.1}x wall, {}x cpu",
                q.rust,
                q.other,
                q.file,
                q.speedup,
                f(q.speedup_cpu, 1)
            );
        }
    }
}
