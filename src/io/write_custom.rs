//! `dump custom` writer, in LAMMPS's layout: `ITEM: TIMESTEP`, `NUMBER OF ATOMS`,
//! `BOX BOUNDS` (`%.16e`, as LAMMPS prints them), `ATOMS` with one line per atom. Values are
//! printed in the shortest form that reads back to the same f64 (ryu), so a written frame reads
//! back identical. The native DEM writes its dumps with this.
//!
//! Columns: `id`, then `type`, `radius`, `mass`, `x y z`, `vx vy vz` when present, then the
//! `extra` columns in name order. An empty boundary flag is written as `pp`.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use flate2::Compression;
use flate2::write::GzEncoder;

use crate::frame::{ParticleFrame, SimBox};

use super::error::WriteError;

/// Formats numbers into a line buffer without allocating.
#[derive(Default)]
pub(crate) struct NumberFormat {
    float: ryu::Buffer,
    int: itoa::Buffer,
}

impl NumberFormat {
    /// Appends the shortest round-trip form of `v` (finite only).
    pub(crate) fn float(&mut self, out: &mut Vec<u8>, v: f64) {
        out.extend_from_slice(self.float.format_finite(v).as_bytes());
    }
    pub(crate) fn int(&mut self, out: &mut Vec<u8>, v: u64) {
        out.extend_from_slice(self.int.format(v).as_bytes());
    }
}

/// The output file, plain or gzip.
pub(crate) enum Sink {
    Plain(BufWriter<File>),
    Gzip(Box<GzEncoder<BufWriter<File>>>),
}

impl Sink {
    /// Creates `path`; gzip (level 1: the DEM writes often, and level 6 saves little on
    /// numeric text) when the name ends in `.gz`.
    pub(crate) fn create(path: &Path) -> Result<Self, WriteError> {
        let file = File::create(path).map_err(|source| WriteError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        let w = BufWriter::with_capacity(1 << 20, file);
        Ok(if path.extension().is_some_and(|e| e == "gz") {
            Sink::Gzip(Box::new(GzEncoder::new(w, Compression::fast())))
        } else {
            Sink::Plain(w)
        })
    }

    pub(crate) fn write_all(&mut self, b: &[u8]) -> std::io::Result<()> {
        match self {
            Sink::Plain(w) => w.write_all(b),
            Sink::Gzip(w) => w.write_all(b),
        }
    }

    pub(crate) fn finish(self) -> std::io::Result<()> {
        match self {
            Sink::Plain(mut w) => w.flush(),
            Sink::Gzip(w) => w.finish()?.flush(),
        }
    }
}

/// `%.16e` as C prints it (`-5.0000000000000000e+00`); Rust's `{:e}` writes `e0`.
fn c_exp(v: f64) -> String {
    let s = format!("{v:.16e}");
    match s.split_once('e') {
        Some((mant, exp)) => {
            let (sign, digits) = match exp.strip_prefix('-') {
                Some(d) => ('-', d),
                None => ('+', exp),
            };
            format!("{mant}e{sign}{digits:0>2}")
        }
        None => s,
    }
}

/// Appends the `ITEM: BOX BOUNDS` section. A triclinic box is written as LAMMPS does: the
/// bounding box of the tilted cell and the tilt factors.
pub(crate) fn write_box(out: &mut Vec<u8>, b: &SimBox) {
    let flags: Vec<&str> = b
        .boundary
        .iter()
        .map(|f| if f.is_empty() { "pp" } else { f.as_str() })
        .collect();
    match b.tilt {
        None => {
            let _ = writeln!(out, "ITEM: BOX BOUNDS {}", flags.join(" "));
            for d in 0..3 {
                let _ = writeln!(out, "{} {}", c_exp(b.lo[d]), c_exp(b.hi[d]));
            }
        }
        Some([xy, xz, yz]) => {
            let _ = writeln!(out, "ITEM: BOX BOUNDS xy xz yz {}", flags.join(" "));
            let xlo = b.lo[0] + 0f64.min(xy).min(xz).min(xy + xz);
            let xhi = b.hi[0] + 0f64.max(xy).max(xz).max(xy + xz);
            let ylo = b.lo[1] + 0f64.min(yz);
            let yhi = b.hi[1] + 0f64.max(yz);
            let rows = [(xlo, xhi, xy), (ylo, yhi, xz), (b.lo[2], b.hi[2], yz)];
            for (lo, hi, t) in rows {
                let _ = writeln!(out, "{} {} {}", c_exp(lo), c_exp(hi), c_exp(t));
            }
        }
    }
}

/// Writes [`ParticleFrame`]s as a LAMMPS `dump custom` file.
pub struct DumpCustomWriter {
    sink: Option<Sink>,
    path: PathBuf,
    units: Option<String>,
    line: Vec<u8>,
    fmt: NumberFormat,
}

impl DumpCustomWriter {
    /// Creates `path` (gzip when it ends in `.gz`).
    pub fn create(path: impl AsRef<Path>) -> Result<Self, WriteError> {
        let path = path.as_ref().to_path_buf();
        Ok(DumpCustomWriter {
            sink: Some(Sink::create(&path)?),
            path,
            units: None,
            line: Vec::with_capacity(1 << 16),
            fmt: NumberFormat::default(),
        })
    }

    /// Records a unit style (`ITEM: UNITS`, e.g. `cgs`) before the first frame, as
    /// `dump_modify units yes` does.
    pub fn with_units(mut self, units: &str) -> Self {
        self.units = Some(units.to_string());
        self
    }

    fn frame_error(&self, f: &ParticleFrame, message: String) -> WriteError {
        WriteError::Frame {
            file: self.path.clone(),
            timestep: f.timestep,
            message,
        }
    }

    fn check(&self, f: &ParticleFrame) -> Result<(), WriteError> {
        let n = f.id.len();
        let mut lens = vec![("pos", f.pos.len())];
        if let Some(v) = &f.atom_type {
            lens.push(("atom_type", v.len()));
        }
        if let Some(v) = &f.radius {
            lens.push(("radius", v.len()));
        }
        if let Some(v) = &f.mass {
            lens.push(("mass", v.len()));
        }
        if let Some(v) = &f.vel {
            lens.push(("vel", v.len()));
        }
        for (name, v) in &f.extra {
            if name.is_empty() || name.contains(char::is_whitespace) {
                return Err(self.frame_error(
                    f,
                    format!("extra column name `{name}` is empty or has whitespace"),
                ));
            }
            lens.push((name.as_str(), v.len()));
        }
        if let Some((name, len)) = lens.iter().find(|(_, l)| *l != n) {
            return Err(self.frame_error(
                f,
                format!("`{name}` has {len} entries but there are {n} ids"),
            ));
        }
        let finite = f.pos.iter().flatten().all(|v| v.is_finite())
            && f.vel.iter().flatten().flatten().all(|v| v.is_finite())
            && f.radius.iter().flatten().all(|v| v.is_finite())
            && f.mass.iter().flatten().all(|v| v.is_finite())
            && f.extra.values().flatten().all(|v| v.is_finite())
            && f.time.is_none_or(f64::is_finite)
            && f.sim_box
                .lo
                .iter()
                .chain(&f.sim_box.hi)
                .all(|v| v.is_finite());
        if !finite {
            return Err(self.frame_error(
                f,
                "non-finite value (nan or inf): refused, the reader would refuse it too".into(),
            ));
        }
        Ok(())
    }

    /// Appends one frame.
    pub fn write_frame(&mut self, f: &ParticleFrame) -> Result<(), WriteError> {
        self.check(f)?;
        let out = &mut self.line;
        out.clear();
        if let Some(u) = self.units.take() {
            let _ = writeln!(out, "ITEM: UNITS\n{u}");
        }
        if let Some(t) = f.time {
            out.extend_from_slice(b"ITEM: TIME\n");
            self.fmt.float(out, t);
            out.push(b'\n');
        }
        let _ = writeln!(
            out,
            "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}",
            f.timestep,
            f.id.len()
        );
        write_box(out, &f.sim_box);
        out.extend_from_slice(b"ITEM: ATOMS id");
        for (present, name) in [
            (f.atom_type.is_some(), " type"),
            (f.radius.is_some(), " radius"),
            (f.mass.is_some(), " mass"),
            (true, " x y z"),
            (f.vel.is_some(), " vx vy vz"),
        ] {
            if present {
                out.extend_from_slice(name.as_bytes());
            }
        }
        for name in f.extra.keys() {
            out.push(b' ');
            out.extend_from_slice(name.as_bytes());
        }
        out.push(b'\n');
        let extras: Vec<&Vec<f64>> = f.extra.values().collect();
        for k in 0..f.id.len() {
            self.fmt.int(out, f.id[k]);
            if let Some(t) = &f.atom_type {
                out.push(b' ');
                self.fmt.int(out, u64::from(t[k]));
            }
            let scalars = [f.radius.as_ref(), f.mass.as_ref()];
            for v in scalars.into_iter().flatten() {
                out.push(b' ');
                self.fmt.float(out, v[k]);
            }
            for v in f.pos[k]
                .iter()
                .chain(f.vel.iter().flat_map(|v| v[k].iter()))
            {
                out.push(b' ');
                self.fmt.float(out, *v);
            }
            for e in &extras {
                out.push(b' ');
                self.fmt.float(out, e[k]);
            }
            out.push(b'\n');
            if out.len() > 1 << 16 {
                Self::flush_line(&mut self.sink, &self.path, out)?;
            }
        }
        Self::flush_line(&mut self.sink, &self.path, out)
    }

    fn flush_line(
        sink: &mut Option<Sink>,
        path: &Path,
        out: &mut Vec<u8>,
    ) -> Result<(), WriteError> {
        if let Some(s) = sink.as_mut() {
            s.write_all(out).map_err(|source| WriteError::Io {
                file: path.to_path_buf(),
                source,
            })?;
        }
        out.clear();
        Ok(())
    }

    /// Flushes and closes the file (ends the gzip stream). Dropping the writer without calling
    /// this may lose the end of the file.
    pub fn finish(mut self) -> Result<(), WriteError> {
        match self.sink.take() {
            Some(s) => s.finish().map_err(|source| WriteError::Io {
                file: self.path.clone(),
                source,
            }),
            None => Ok(()),
        }
    }
}
