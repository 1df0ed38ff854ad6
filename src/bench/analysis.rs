//! `hopper-fit bench analysis`: the main job (`hopper-fit --dumps`: coarse-graining, windows,
//! fits, tables) against its own reader on the same generated discharge, in the same run, on
//! one thread and on all: MB/s of each and the ratio of the main job's to the reader's.
//!
//! The dump is an S2 wedge (full scale by default; L_y = 5 d_p, as the full-height study) of
//! the 16 columns of [`super::wedge_dump`], with per-atom stress columns, so the stress comes
//! from them (no contact dumps); the grains fill the wedge to the cut radius and drain at a
//! steady rate to a tenth of the fill over about `--size-mb` of frames (at least 20). The
//! reader is timed parsing every column, as `bench reader` does; the main job is
//! [`crate::analysis::run()`] writing its tables to a scratch folder.

use std::time::Instant;

use anyhow::{Result, bail};
use clap::Args;
use serde::Serialize;

use super::wedge_dump::{WedgeShape, generate};
use super::{ScratchDir, cpu_seconds};
use crate::analysis::{MainJobOptions, RunOptions};
use crate::io::DumpCustomReader;
use crate::scene::{HopperScene, Scale, SceneOverrides};

/// Arguments of `bench analysis`.
#[derive(Debug, Args)]
pub struct BenchAnalysisArgs {
    /// Size of the generated dump (MB, 10^6 bytes; at least 20 frames are written).
    #[arg(long, default_value_t = 200.0)]
    pub size_mb: f64,
    /// Scale of the S2 scene the dump is of (full, ci or tiny).
    #[arg(long, default_value = "full", value_parser = parse_scale)]
    pub scale: Scale,
    /// Timed repetitions of each (the best is reported).
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// Directory for the generated dump (a fresh folder inside it, removed at the end).
    #[arg(long)]
    pub dir: Option<std::path::PathBuf>,
    /// Keep the generated dump and the main job's tables.
    #[arg(long)]
    pub keep: bool,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// The reader and the main job at one thread count.
#[derive(Debug, Clone, Serialize)]
pub struct AnalysisBenchRow {
    /// Parsing threads.
    pub threads: usize,
    /// Reader alone: best wall time (s) and MB/s (10^6 bytes).
    pub reader_s: f64,
    /// Reader throughput (MB/s).
    pub reader_mb_per_s: f64,
    /// Reader CPU time, all threads (s), of its fastest repetition.
    pub reader_cpu_s: Option<f64>,
    /// Main job: best wall time (s).
    pub main_job_s: f64,
    /// Main job throughput (MB/s).
    pub main_job_mb_per_s: f64,
    /// Main job CPU time, all threads (s), of its fastest repetition.
    pub main_job_cpu_s: Option<f64>,
    /// Main job's throughput over the reader's (wall).
    pub ratio: f64,
    /// The same from CPU times.
    pub cpu_ratio: Option<f64>,
}

/// What `bench analysis --json` prints.
#[derive(Debug, Clone, Serialize)]
pub struct AnalysisBenchReport {
    /// CPU and cores.
    pub machine: String,
    /// The scene the dump is of and the analysis uses.
    pub scene: String,
    /// Dump size (bytes).
    pub bytes: u64,
    /// Frames in the dump.
    pub frames: u64,
    /// Particle-frames in the dump.
    pub particle_frames: u64,
    /// One row per thread count.
    pub rows: Vec<AnalysisBenchRow>,
}

/// Fewest frames written, whatever `--size-mb`: the steady window needs ten points of the
/// count series inside it.
const MIN_FRAMES: u64 = 20;

fn parse_scale(s: &str) -> Result<Scale, String> {
    Scale::parse(s).ok_or_else(|| format!("unknown scale `{s}`: expected full, ci or tiny"))
}

/// The benchmark's scene: S2 at `scale`, L_y = 5 d_p.
fn scene(scale: Scale) -> Result<HopperScene> {
    let s = crate::scene::system("S2")?.at_scale(scale);
    let l_y = 5.0 * s.particles.d_p;
    Ok(s.with_overrides(&SceneOverrides {
        l_y: Some(l_y),
        ..Default::default()
    })?)
}

/// Best wall time, and the CPU time of the repetition with the least.
#[derive(Debug, Default)]
struct Timing {
    wall: Option<f64>,
    cpu: Option<f64>,
}

impl Timing {
    fn record(&mut self, wall: f64, cpu: Option<f64>) {
        self.wall = Some(self.wall.map_or(wall, |w| w.min(wall)));
        if let Some(c) = cpu {
            self.cpu = Some(self.cpu.map_or(c, |b| b.min(c)));
        }
    }
}

/// Times `f`, returning its wall and CPU seconds.
fn timed(f: impl FnOnce() -> Result<()>) -> Result<(f64, Option<f64>)> {
    let c0 = cpu_seconds();
    let t0 = Instant::now();
    f()?;
    let wall = t0.elapsed().as_secs_f64();
    let cpu = c0.zip(cpu_seconds()).map(|(a, b)| b - a);
    Ok((wall, cpu))
}

/// Runs the benchmark.
pub fn run(a: BenchAnalysisArgs) -> Result<()> {
    let scene = scene(a.scale)?;
    let shape = WedgeShape::of_scene(&scene);
    let base = a.dir.clone().unwrap_or_else(std::env::temp_dir);
    let tmp = ScratchDir::create(&base, "analysis", a.keep)?;
    let dump = tmp.path().join("discharge.dump");
    let fill = shape.grains_up_to(scene.cut_radius());
    // Drained to a tenth over the file: frames of 0.55 fill on average, ~150 bytes a grain.
    let frames_planned = (a.size_mb * 1e6 / (0.55 * fill as f64 * 150.0)).max(MIN_FRAMES as f64);
    let drain = ((0.9 * fill as f64 / frames_planned) as usize).max(1);
    let t0 = Instant::now();
    let (frames, particle_frames) =
        generate(&dump, &shape, ((a.size_mb * 1e6) as u64, MIN_FRAMES), |k| {
            fill.saturating_sub(k * drain).max(fill / 10)
        })?;
    let bytes = std::fs::metadata(&dump)?.len();
    eprintln!(
        "generated {} ({:.1} MB, {frames} frames, {fill} -> {} grains) in {:.1} s",
        dump.display(),
        bytes as f64 / 1e6,
        fill / 10,
        t0.elapsed().as_secs_f64()
    );
    let files = vec![dump.display().to_string()];
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let mut rows = Vec::new();
    let thread_counts = if cores > 1 { vec![1, cores] } else { vec![1] };
    for threads in thread_counts {
        let (mut reader, mut main) = (Timing::default(), Timing::default());
        for _ in 0..a.repeat.max(1) {
            let (wall, cpu) = timed(|| {
                let mut seen = 0u64;
                for f in DumpCustomReader::open_many(&files)?.threads(threads) {
                    seen += f?.len() as u64;
                }
                if seen != particle_frames {
                    bail!("read {seen} particle-frames, wrote {particle_frames}");
                }
                Ok(())
            })?;
            reader.record(wall, cpu);
            let options = MainJobOptions {
                run: RunOptions {
                    threads,
                    ..Default::default()
                },
                out: Some(tmp.path().join("analysis")),
                force: true,
            };
            let (wall, cpu) =
                timed(|| crate::analysis::run(&files, Some(scene.clone()), &options).map(|_| ()))?;
            main.record(wall, cpu);
        }
        let (r, m) = (reader.wall.expect("timed"), main.wall.expect("timed"));
        let mb = bytes as f64 / 1e6;
        rows.push(AnalysisBenchRow {
            threads,
            reader_s: r,
            reader_mb_per_s: mb / r,
            reader_cpu_s: reader.cpu,
            main_job_s: m,
            main_job_mb_per_s: mb / m,
            main_job_cpu_s: main.cpu,
            ratio: r / m,
            cpu_ratio: reader.cpu.zip(main.cpu).map(|(r, m)| r / m),
        });
    }
    let report = AnalysisBenchReport {
        machine: super::machine(),
        scene: format!("S2 {}, L_y = {} cm", a.scale.name(), scene.geometry.l_y),
        bytes,
        frames,
        particle_frames,
        rows,
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    Ok(())
}

fn print_table(r: &AnalysisBenchReport) {
    println!(
        "main job (hopper-fit --dumps) against its reader on one generated dump ({}; {:.1} MB, \
         {} frames, {} particle-frames; {}; best of repeats; MB = 10^6 bytes)",
        r.scene,
        r.bytes as f64 / 1e6,
        r.frames,
        r.particle_frames,
        r.machine
    );
    println!(
        "{:>7} {:>10} {:>12} {:>12} {:>10} {:>12} {:>12} {:>7} {:>9}",
        "threads",
        "reader s",
        "reader MB/s",
        "reader cpu",
        "main s",
        "main MB/s",
        "main cpu",
        "ratio",
        "cpu ratio"
    );
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
    for row in &r.rows {
        println!(
            "{:>7} {:>10.3} {:>12.1} {:>12} {:>10.3} {:>12.1} {:>12} {:>7.2} {:>9}",
            row.threads,
            row.reader_s,
            row.reader_mb_per_s,
            opt(row.reader_cpu_s),
            row.main_job_s,
            row.main_job_mb_per_s,
            opt(row.main_job_cpu_s),
            row.ratio,
            opt(row.cpu_ratio)
        );
    }
}
