//! Speed-against-error benchmarks, apart from the tool's pipelines (which they call): the
//! reader's throughput against the Python readers ([`reader`]), the main job's against its
//! reader's ([`analysis`]), the theory solvers' error
//! against time ([`theory`]), the native DEM against LAMMPS on the same scene ([`dem`]), and
//! the DEM's model settings against their statistical error ([`settings`]). Each prints
//! ratios against an anchor measured in the same run; `hopper-fit bench ...` parses their
//! flags.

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
