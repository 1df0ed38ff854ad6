//! Where frames go: to the analysis in memory ([`MemorySink`]), to LAMMPS-format files
//! ([`DumpSink`]: `dump custom/gz` and `dump local/gz` files named as the deck names them,
//! plus `count.txt` in the `fix ave/time` layout), or nowhere ([`NullSink`]).
//!
//! Each dump file is written to a temporary name and renamed when complete, so an interrupted
//! run leaves only whole files.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use flate2::Compression;
use flate2::write::GzEncoder;

use super::contact::ContactRecord;
use super::error::DemError;
use super::phase::Phase;
use crate::frame::{Contact, ContactFrame, ParticleFrame, SimBox};

/// One record of the particle count N(t) (the deck's `fix count ... file count.txt`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CountRecord {
    /// Timestep.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// All grains in the simulation.
    pub n_all: usize,
    /// Grains above the orifice plane.
    pub n_hopper: usize,
    /// Protocol phase.
    pub phase: Phase,
}

/// Receives the frames and counts of a run.
pub trait FrameSink {
    /// A sampled frame: particles (sorted by id) and contacts (each pair once).
    fn frame(
        &mut self,
        phase: Phase,
        particles: &ParticleFrame,
        contacts: &[ContactRecord],
    ) -> Result<(), DemError>;
    /// A particle-count record.
    fn count(&mut self, record: &CountRecord) -> Result<(), DemError>;
    /// Called once at the end (also after an interruption).
    fn finish(&mut self) -> Result<(), DemError> {
        Ok(())
    }
    /// Puts everything received so far where it goes, before a restart file is written.
    fn flush(&mut self) -> Result<(), DemError> {
        Ok(())
    }
}

/// Discards everything.
#[derive(Debug, Default)]
pub struct NullSink;

impl FrameSink for NullSink {
    fn frame(&mut self, _: Phase, _: &ParticleFrame, _: &[ContactRecord]) -> Result<(), DemError> {
        Ok(())
    }
    fn count(&mut self, _: &CountRecord) -> Result<(), DemError> {
        Ok(())
    }
}

/// Keeps all frames in memory for the coarse-graining.
#[derive(Debug, Default)]
pub struct MemorySink {
    /// Sampled frames with their phase.
    pub frames: Vec<(Phase, ParticleFrame, ContactFrame)>,
    /// N(t).
    pub counts: Vec<CountRecord>,
}

impl FrameSink for MemorySink {
    fn frame(
        &mut self,
        phase: Phase,
        p: &ParticleFrame,
        c: &[ContactRecord],
    ) -> Result<(), DemError> {
        self.frames
            .push((phase, p.clone(), contact_frame(p.timestep, c)));
        Ok(())
    }
    fn count(&mut self, r: &CountRecord) -> Result<(), DemError> {
        self.counts.push(*r);
        Ok(())
    }
}

/// The shared frame type of a contact list (total force on i = normal + tangential).
pub fn contact_frame(timestep: u64, records: &[ContactRecord]) -> ContactFrame {
    ContactFrame {
        timestep,
        contacts: records
            .iter()
            .map(|r| Contact {
                i: r.id_i,
                j: r.id_j,
                branch: r.branch,
                force: std::array::from_fn(|k| r.normal[k] + r.tangential[k]),
            })
            .collect(),
    }
}

/// Writes a run folder as the deck does: `dumps/<phase>.<step>.particles.gz`,
/// `dumps/<phase>.<step>.contacts.gz` and `count.txt`.
#[derive(Debug)]
pub struct DumpSink {
    dir: PathBuf,
    count: BufWriter<File>,
    /// Dump files written so far.
    pub files_written: usize,
}

/// Per-atom columns of the deck's `dump custom` (before the stress columns).
pub const PARTICLE_COLUMNS: &str = "id type radius mass x y z vx vy vz omegax omegay omegaz";
/// Columns of the deck's `dump local`.
pub const CONTACT_COLUMNS: &str = "c_cp[1] c_cp[2] c_cf[1] c_cf[2] c_cf[3] c_cf[4] c_cf[5] c_cf[6] c_cf[7] c_cf[8] c_cf[9] c_cf[10]";

pub(crate) fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> DemError + '_ {
    move |source| DemError::Io {
        path: path.display().to_string(),
        source,
    }
}

impl DumpSink {
    /// Creates `dir/dumps` and `dir/count.txt`.
    pub fn create(dir: &Path) -> Result<Self, DemError> {
        let dumps = dir.join("dumps");
        std::fs::create_dir_all(&dumps).map_err(io_err(&dumps))?;
        let path = dir.join("count.txt");
        let file = File::create(&path).map_err(io_err(&path))?;
        let mut count = BufWriter::new(file);
        write!(
            count,
            "# Time-averaged data for fix count\n# TimeStep v_t v_n_all v_n_hopper v_phase\n"
        )
        .map_err(io_err(&path))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            count,
            files_written: 0,
        })
    }

    /// Continues the run folder `dir` of a run resumed at `step`: the dumps stay, and
    /// `count.txt` keeps its records up to `step` (a run stopped after its restart file was
    /// written has counted beyond it) and is appended to.
    pub fn resume(dir: &Path, step: u64) -> Result<Self, DemError> {
        let path = dir.join("count.txt");
        let text = std::fs::read_to_string(&path).map_err(io_err(&path))?;
        let mut kept = String::with_capacity(text.len());
        for (n, line) in text.lines().enumerate() {
            let first = line.split_whitespace().next().unwrap_or("");
            if !line.starts_with('#') {
                let at: u64 = first.parse().map_err(|_| {
                    DemError::Invalid(format!(
                        "{}: line {}: expected a record starting with its timestep, found {line:?}",
                        path.display(),
                        n + 1
                    ))
                })?;
                if at > step {
                    break;
                }
            }
            kept.push_str(line);
            kept.push('\n');
        }
        std::fs::write(&path, kept).map_err(io_err(&path))?;
        let file = File::options()
            .append(true)
            .open(&path)
            .map_err(io_err(&path))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            count: BufWriter::new(file),
            files_written: 0,
        })
    }

    fn write_gz(
        &mut self,
        name: &str,
        body: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
    ) -> Result<(), DemError> {
        write_gz_file(&self.dir.join("dumps").join(name), body)?;
        self.files_written += 1;
        Ok(())
    }
}

/// Writes a gzip file under a `.part` name and renames it when complete, so that an
/// interrupted run leaves only whole files.
pub(crate) fn write_gz_file(
    path: &Path,
    body: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), DemError> {
    let tmp = path.with_extension("gz.part");
    let result = (|| {
        let mut gz = GzEncoder::new(BufWriter::new(File::create(&tmp)?), Compression::fast());
        body(&mut gz)?;
        gz.finish()?.flush()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(io_err(path))
}

impl FrameSink for DumpSink {
    fn frame(
        &mut self,
        phase: Phase,
        p: &ParticleFrame,
        c: &[ContactRecord],
    ) -> Result<(), DemError> {
        let stem = format!("{}.{:010}", phase.name(), p.timestep);
        self.write_gz(&format!("{stem}.particles.gz"), |w| write_dump_custom(w, p))?;
        self.write_gz(&format!("{stem}.contacts.gz"), |w| {
            write_dump_local(w, p.timestep, &p.sim_box, c)
        })
    }

    fn count(&mut self, r: &CountRecord) -> Result<(), DemError> {
        writeln!(
            self.count,
            "{} {} {} {} {}",
            r.step, r.time, r.n_all, r.n_hopper, r.phase as u8
        )
        .map_err(io_err(&self.dir.join("count.txt")))
    }

    fn finish(&mut self) -> Result<(), DemError> {
        self.flush()
    }

    fn flush(&mut self) -> Result<(), DemError> {
        let path = self.dir.join("count.txt");
        self.count.flush().map_err(io_err(&path))
    }
}

fn write_box(w: &mut dyn Write, b: &SimBox) -> std::io::Result<()> {
    writeln!(
        w,
        "ITEM: BOX BOUNDS {} {} {}",
        b.boundary[0], b.boundary[1], b.boundary[2]
    )?;
    for k in 0..3 {
        writeln!(w, "{} {}", b.lo[k], b.hi[k])?;
    }
    Ok(())
}

/// Writes one `dump custom` frame with [`PARTICLE_COLUMNS`] and, when the frame has them,
/// the per-atom stress columns `c_sa[1]`..`c_sa[6]` (stress times volume, dyn cm).
pub fn write_dump_custom(w: &mut dyn Write, p: &ParticleFrame) -> std::io::Result<()> {
    let missing = || std::io::Error::new(std::io::ErrorKind::InvalidInput, "frame lacks a column");
    let radius = p.radius.as_ref().ok_or_else(missing)?;
    let mass = p.mass.as_ref().ok_or_else(missing)?;
    let vel = p.vel.as_ref().ok_or_else(missing)?;
    let col = |name: &str| p.extra.get(name).ok_or_else(missing);
    let omega = [col("omegax")?, col("omegay")?, col("omegaz")?];
    let stress: Vec<&Vec<f64>> = (1..=6)
        .filter_map(|k| p.extra.get(&format!("c_sa[{k}]")))
        .collect();
    writeln!(w, "ITEM: TIMESTEP\n{}", p.timestep)?;
    writeln!(w, "ITEM: NUMBER OF ATOMS\n{}", p.len())?;
    write_box(w, &p.sim_box)?;
    write!(w, "ITEM: ATOMS {PARTICLE_COLUMNS}")?;
    if stress.len() == 6 {
        write!(w, " c_sa[1] c_sa[2] c_sa[3] c_sa[4] c_sa[5] c_sa[6]")?;
    }
    writeln!(w)?;
    let types = p.atom_type.as_ref();
    for i in 0..p.len() {
        let (x, v) = (p.pos[i], vel[i]);
        write!(
            w,
            "{} {} {} {} {} {} {} {} {} {} {} {} {}",
            p.id[i],
            types.map_or(1, |t| t[i]),
            radius[i],
            mass[i],
            x[0],
            x[1],
            x[2],
            v[0],
            v[1],
            v[2],
            omega[0][i],
            omega[1][i],
            omega[2][i]
        )?;
        if stress.len() == 6 {
            for s in &stress {
                write!(w, " {}", s[i])?;
            }
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Writes one `dump local` frame with [`CONTACT_COLUMNS`]: ids, distance, branch r_i - r_j,
/// normal force on i, tangential force on i.
pub fn write_dump_local(
    w: &mut dyn Write,
    step: u64,
    b: &SimBox,
    c: &[ContactRecord],
) -> std::io::Result<()> {
    writeln!(w, "ITEM: TIMESTEP\n{step}")?;
    writeln!(w, "ITEM: NUMBER OF ENTRIES\n{}", c.len())?;
    write_box(w, b)?;
    writeln!(w, "ITEM: ENTRIES {CONTACT_COLUMNS}")?;
    for r in c {
        writeln!(
            w,
            "{} {} {} {} {} {} {} {} {} {} {} {}",
            r.id_i,
            r.id_j,
            r.dist,
            r.branch[0],
            r.branch[1],
            r.branch[2],
            r.normal[0],
            r.normal[1],
            r.normal[2],
            r.tangential[0],
            r.tangential[1],
            r.tangential[2]
        )?;
    }
    Ok(())
}

/// Adds the deck's per-atom stress columns `c_sa[1..6]` (xx yy zz xy xz yz) to a frame, as
/// LAMMPS `compute stress/atom NULL` computes them: `-(m v_a v_b + 1/2 sum_j del_a F_b)`,
/// stress times volume (dyn cm), raw velocities, pair forces only (no walls, no gravity).
pub fn add_stress_columns(p: &mut ParticleFrame, contacts: &[ContactRecord]) {
    let n = p.len();
    let index: std::collections::HashMap<u64, usize> =
        p.id.iter().enumerate().map(|(k, &id)| (id, k)).collect();
    let mut s = vec![[0.0f64; 6]; n];
    const AB: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
    if let (Some(mass), Some(vel)) = (&p.mass, &p.vel) {
        for i in 0..n {
            for (c, (a, b)) in AB.iter().enumerate() {
                s[i][c] -= mass[i] * vel[i][*a] * vel[i][*b];
            }
        }
    }
    for r in contacts {
        let f: [f64; 3] = std::array::from_fn(|k| r.normal[k] + r.tangential[k]);
        for (c, (a, b)) in AB.iter().enumerate() {
            let w = 0.5 * r.branch[*a] * f[*b];
            for id in [r.id_i, r.id_j] {
                if let Some(&k) = index.get(&id) {
                    s[k][c] -= w;
                }
            }
        }
    }
    for c in 0..6 {
        p.extra.insert(
            format!("c_sa[{}]", c + 1),
            s.iter().map(|row| row[c]).collect(),
        );
    }
}
