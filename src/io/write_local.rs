//! `dump local` writer for [`ContactFrame`]s, in LAMMPS's layout (`ITEM: TIMESTEP`,
//! `NUMBER OF ENTRIES`, `BOX BOUNDS`, `ENTRIES <names>`), shortest round-trip numbers.
//! Columns are named by a [`ContactColumns`] spec with a single force triple (a contact holds
//! only the total force), by default [`ContactColumns::native`].

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::frame::{ContactFrame, SimBox};

use super::dump_local::ContactColumns;
use super::error::WriteError;
use super::write_custom::{NumberFormat, Sink, write_box};

/// Writes contact frames as a LAMMPS `dump local` file.
pub struct DumpLocalWriter {
    sink: Option<Sink>,
    path: PathBuf,
    spec: ContactColumns,
    line: Vec<u8>,
    fmt: NumberFormat,
}

impl DumpLocalWriter {
    /// Creates `path` (gzip when it ends in `.gz`) with the native column names.
    pub fn create(path: impl AsRef<Path>) -> Result<Self, WriteError> {
        Self::with_columns(path, ContactColumns::native())
    }

    /// Creates `path` with the column names of `spec`, which must hold one force triple.
    pub fn with_columns(path: impl AsRef<Path>, spec: ContactColumns) -> Result<Self, WriteError> {
        let path = path.as_ref().to_path_buf();
        if spec.forces.len() != 1 {
            return Err(WriteError::Frame {
                file: path,
                timestep: 0,
                message: format!(
                    "a contact spec for writing needs exactly one force triple (the total \
                     force), found {}",
                    spec.forces.len()
                ),
            });
        }
        Ok(DumpLocalWriter {
            sink: Some(Sink::create(&path)?),
            path,
            spec,
            line: Vec::with_capacity(1 << 16),
            fmt: NumberFormat::default(),
        })
    }

    /// Appends one frame; `sim_box` is written as its box.
    pub fn write_frame(&mut self, f: &ContactFrame, sim_box: &SimBox) -> Result<(), WriteError> {
        let finite = f
            .contacts
            .iter()
            .all(|c| c.branch.iter().chain(&c.force).all(|v| v.is_finite()));
        if !finite {
            return Err(WriteError::Frame {
                file: self.path.clone(),
                timestep: f.timestep,
                message: "non-finite value (nan or inf) in a contact: refused".into(),
            });
        }
        let out = &mut self.line;
        out.clear();
        let _ = writeln!(
            out,
            "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ENTRIES\n{}",
            f.timestep,
            f.contacts.len()
        );
        write_box(out, sim_box);
        let s = &self.spec;
        let _ = writeln!(
            out,
            "ITEM: ENTRIES {} {} {} {}",
            s.id_i,
            s.id_j,
            s.branch.join(" "),
            s.forces[0].join(" ")
        );
        for c in &f.contacts {
            self.fmt.int(out, c.i);
            out.push(b' ');
            self.fmt.int(out, c.j);
            for v in c.branch.iter().chain(&c.force) {
                out.push(b' ');
                self.fmt.float(out, *v);
            }
            out.push(b'\n');
            if out.len() > 1 << 16 {
                flush(&mut self.sink, &self.path, out)?;
            }
        }
        flush(&mut self.sink, &self.path, out)
    }

    /// Flushes and closes the file.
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

fn flush(sink: &mut Option<Sink>, path: &Path, out: &mut Vec<u8>) -> Result<(), WriteError> {
    if let Some(s) = sink.as_mut() {
        s.write_all(out).map_err(|source| WriteError::Io {
            file: path.to_path_buf(),
            source,
        })?;
    }
    out.clear();
    Ok(())
}
