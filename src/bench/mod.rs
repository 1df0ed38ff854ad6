//! Speed-against-error benchmarks, apart from the tool's pipelines (which they call): the
//! reader's throughput against the Python readers ([`reader`]), the main job's against its
//! reader's ([`analysis`]), the theory solvers' error against time ([`theory`]), the native
//! DEM against LAMMPS on the same scene ([`dem`]), and the DEM's model settings against their
//! statistical error ([`settings`]). Each prints ratios against an anchor measured in the
//! same run; `hopper-fit bench ...` parses their flags. The helpers they share are here.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

pub mod analysis;
pub mod dem;
pub mod reader;
pub mod settings;
pub mod theory;
pub mod wedge_dump;

/// The machine a benchmark ran on: the CPU model (Linux `/proc/cpuinfo`) and the cores.
pub fn machine() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, m)| m.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    format!("{model}, {cores} cores")
}

/// CPU time of this process, user + system, all threads (s), from `/proc/self/stat` (in
/// USER_HZ = 100 ticks on Linux). On a shared machine wall time counts other processes' use of
/// the cores; CPU time gives the benchmarked code's own cost, hence its throughput per core.
pub fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// A scratch directory removed when dropped (also when the benchmark fails part way), unless
/// `keep` is set.
pub struct ScratchDir(PathBuf, bool);

impl ScratchDir {
    /// `base/hopper-fit-bench-<name>-<pid>`.
    pub fn create(base: &Path, name: &str, keep: bool) -> Result<Self> {
        let dir = base.join(format!("hopper-fit-bench-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        Ok(ScratchDir(dir, keep))
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for ScratchDir {
    fn drop(&mut self) {
        if self.1 {
            eprintln!("kept the generated dumps in {}", self.0.display());
            return;
        }
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
