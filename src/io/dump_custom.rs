//! `dump custom` reader: streams [`ParticleFrame`]s frame by frame, with bounded memory.
//!
//! Columns are found by name, in any order and any subset. Required: `id` and a full position
//! triple, taken by preference from `x y z`, then unwrapped `xu yu zu`, then scaled `xs ys zs`,
//! then `xsu ysu zsu` (scaled ones are unscaled with the frame's box, triclinic included).
//! Optional: `type`, `radius` (or `diameter`, halved), `mass`, `vx vy vz`. Every other column
//! (including unused position variants) goes to `extra` under its LAMMPS name, unless
//! [`DumpCustomReader::only_columns`] leaves it out (then it is checked to be on the line, not
//! parsed).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::frame::{ParticleFrame, SimBox};

use super::ahead::ManyFiles;
use super::error::ReadError;
use super::header::{Header, Section};
use super::input::Stream;
use super::join::{FileFrames, OpenFile, written_per_processor};
use super::pipeline::FrameState;
use super::rows::{Kind, parse_rows};
use super::source::{
    Input, RawFrame, Splitter, check_count, expand_patterns, sort_by_first_timestep,
};

/// Which position columns a file gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Coords {
    Wrapped,
    Unwrapped,
    Scaled,
    ScaledUnwrapped,
}

const POSITION_SETS: [(Coords, [&str; 3]); 4] = [
    (Coords::Wrapped, ["x", "y", "z"]),
    (Coords::Unwrapped, ["xu", "yu", "zu"]),
    (Coords::Scaled, ["xs", "ys", "zs"]),
    (Coords::ScaledUnwrapped, ["xsu", "ysu", "zsu"]),
];

/// Where each named column goes.
#[derive(Debug)]
struct AtomLayout {
    kinds: Vec<Kind>,
    id: usize,
    atom_type: Option<usize>,
    coords: Coords,
    pos: [usize; 3],
    vel: Option<[usize; 3]>,
    radius: Option<(usize, f64)>,
    mass: Option<usize>,
    extra: Vec<(String, usize)>,
}

impl AtomLayout {
    /// `only`: the columns to parse besides `id` and the position triple (all when `None`);
    /// the others become `Kind::Skip`.
    fn new(
        names: &[String],
        only: Option<&[String]>,
        file: &Path,
        line: u64,
    ) -> Result<Self, ReadError> {
        let found = || names.join(" ");
        let position_set = POSITION_SETS
            .iter()
            .map(|(_, set)| set)
            .find(|set| set.iter().all(|c| names.iter().any(|n| n == c)));
        if let Some(only) = only {
            if let Some(missing) = only.iter().find(|c| !names.contains(c)) {
                return Err(ReadError::format(
                    file,
                    line,
                    format!(
                        "expected a column `{missing}` in `ITEM: ATOMS` (asked for with \
                         `only_columns`), found `{}`",
                        found()
                    ),
                ));
            }
        }
        let wanted = |name: &str| {
            only.is_none_or(|o| o.iter().any(|c| c == name))
                || name == "id"
                || position_set.is_some_and(|set| set.contains(&name))
        };
        let mut kinds = Vec::with_capacity(names.len());
        let (mut nint, mut nfloat) = (0, 0);
        let mut id = None;
        let mut atom_type = None;
        let mut float_of = std::collections::HashMap::new();
        for name in names {
            if !wanted(name) {
                kinds.push(Kind::Skip);
            } else if name == "id" || name == "type" {
                if name == "id" {
                    id = Some(nint);
                } else {
                    atom_type = Some(nint);
                }
                kinds.push(Kind::Int(nint));
                nint += 1;
            } else {
                float_of.insert(name.as_str(), nfloat);
                kinds.push(Kind::Float(nfloat));
                nfloat += 1;
            }
        }
        let id = id.ok_or_else(|| {
            ReadError::format(
                file,
                line,
                format!(
                    "expected an `id` column in `ITEM: ATOMS`, found `{}`",
                    found()
                ),
            )
        })?;
        let mut used = std::collections::HashSet::new();
        let triple = |set: [&str; 3]| -> Option<[usize; 3]> {
            Some([
                *float_of.get(set[0])?,
                *float_of.get(set[1])?,
                *float_of.get(set[2])?,
            ])
        };
        let (coords, pos, set) = POSITION_SETS
            .iter()
            .find_map(|(c, set)| triple(*set).map(|p| (*c, p, set)))
            .ok_or_else(|| {
                ReadError::format(
                    file,
                    line,
                    format!(
                        "expected position columns `x y z` (or `xu yu zu`, `xs ys zs`, \
                         `xsu ysu zsu`) in `ITEM: ATOMS`, found `{}`",
                        found()
                    ),
                )
            })?;
        used.extend(set.iter().copied());
        let vel = triple(["vx", "vy", "vz"]);
        if vel.is_some() {
            used.extend(["vx", "vy", "vz"]);
        }
        let radius = if let Some(&r) = float_of.get("radius") {
            used.insert("radius");
            Some((r, 1.0))
        } else if let Some(&d) = float_of.get("diameter") {
            used.insert("diameter");
            Some((d, 0.5))
        } else {
            None
        };
        let mass = float_of.get("mass").copied();
        if mass.is_some() {
            used.insert("mass");
        }
        let extra = names
            .iter()
            .filter_map(|n| {
                let k = *float_of.get(n.as_str())?;
                (!used.contains(n.as_str())).then(|| (n.clone(), k))
            })
            .collect();
        Ok(AtomLayout {
            kinds,
            id,
            atom_type,
            coords,
            pos,
            vel,
            radius,
            mass,
            extra,
        })
    }
}

/// Maps scaled coordinates (fractions of the box edge vectors) to positions.
fn unscale(b: &SimBox, s: [f64; 3]) -> [f64; 3] {
    let l = b.lengths();
    let [xy, xz, yz] = b.tilt.unwrap_or([0.0; 3]);
    [
        b.lo[0] + s[0] * l[0] + s[1] * xy + s[2] * xz,
        b.lo[1] + s[1] * l[1] + s[2] * yz,
        b.lo[2] + s[2] * l[2],
    ]
}

/// Parses one raw frame into a [`ParticleFrame`]; `only` as in [`AtomLayout::new`].
fn parse_frame(raw: RawFrame, only: Option<&[String]>) -> Result<ParticleFrame, ReadError> {
    check_count(&raw, "atom")?;
    let h = &raw.header;
    let layout = AtomLayout::new(&h.columns, only, &raw.file, h.columns_line)?;
    let parsed = parse_rows(&raw.file, &raw.block, &layout.kinds, &h.columns);
    let mut parsed = if raw.block.unterminated {
        parsed.map_err(ReadError::into_truncation)?
    } else {
        parsed?
    };
    let id = std::mem::take(&mut parsed.ints[layout.id]);
    let atom_type = match layout.atom_type {
        None => None,
        Some(t) => {
            let types = &parsed.ints[t];
            if let Some(k) = types.iter().position(|&v| v > u64::from(u32::MAX)) {
                return Err(ReadError::format(
                    &raw.file,
                    raw.block.first_line + k as u64,
                    format!(
                        "column `type`: expected an atom type below 2^32, found {}",
                        types[k]
                    ),
                ));
            }
            Some(types.iter().map(|&v| v as u32).collect())
        }
    };
    let fl = &mut parsed.floats;
    let [ix, iy, iz] = layout.pos;
    let mut pos: Vec<[f64; 3]> = fl[ix]
        .iter()
        .zip(&fl[iy])
        .zip(&fl[iz])
        .map(|((&x, &y), &z)| [x, y, z])
        .collect();
    if matches!(layout.coords, Coords::Scaled | Coords::ScaledUnwrapped) {
        for p in &mut pos {
            *p = unscale(&h.sim_box, *p);
        }
    }
    let vel = layout.vel.map(|[a, b, c]| {
        fl[a]
            .iter()
            .zip(&fl[b])
            .zip(&fl[c])
            .map(|((&x, &y), &z)| [x, y, z])
            .collect()
    });
    let radius = layout.radius.map(|(r, factor)| {
        let mut v = std::mem::take(&mut fl[r]);
        if factor != 1.0 {
            v.iter_mut().for_each(|x| *x *= factor);
        }
        v
    });
    let mass = layout.mass.map(|m| std::mem::take(&mut fl[m]));
    let extra = layout
        .extra
        .into_iter()
        .map(|(name, k)| (name, std::mem::take(&mut fl[k])))
        .collect();
    Ok(ParticleFrame {
        timestep: h.timestep,
        time: h.time,
        sim_box: raw.header.sim_box,
        id,
        atom_type,
        radius,
        mass,
        pos,
        vel,
        extra,
    })
}

/// Streaming `dump custom` reader: an iterator of `Result<ParticleFrame, ReadError>`, one item
/// per frame, in timestep order across files. After an error (for instance a truncated last
/// frame) the iterator ends; the frames before it have already been delivered intact.
///
/// ```no_run
/// use hopper_fit::io::DumpCustomReader;
/// for frame in DumpCustomReader::open_many(&["run/dump.*.gz"])?.threads(0) {
///     let frame = frame?;
///     println!("{} {}", frame.timestep, frame.len());
/// }
/// # Ok::<(), hopper_fit::io::ReadError>(())
/// ```
pub struct DumpCustomReader {
    state: FrameState<ParticleFrame>,
    /// Files that hold the parts of snapshots written one file per processor, with their
    /// first timesteps (read joined).
    parts: Option<Vec<(u64, PathBuf)>>,
    /// How the files are read, chosen at the first frame.
    many: Option<ManyFiles<ParticleFrame>>,
    threads: usize,
    only: Option<Arc<[String]>>,
    files: Vec<PathBuf>,
    units: Option<String>,
    columns: Vec<String>,
}

impl DumpCustomReader {
    /// Reads one file (plain or gzip, recognised by content).
    pub fn open(path: impl AsRef<Path>) -> Result<Self, ReadError> {
        let path = path.as_ref().to_path_buf();
        let (files, first) = sort_by_first_timestep(vec![path], Section::Atoms)?;
        Ok(Self::from_files(files, first))
    }

    /// Reads many files: names and glob patterns, put in order of their first timestep.
    pub fn open_many<P: AsRef<str>>(patterns: &[P]) -> Result<Self, ReadError> {
        let files = expand_patterns(patterns)?;
        let (files, first) = sort_by_first_timestep(files, Section::Atoms)?;
        Ok(Self::from_files(files, first))
    }

    /// Reads a stream (already decompressed); `name` is used in error messages.
    pub fn from_reader(reader: impl std::io::Read + Send + 'static, name: &str) -> Self {
        let stream: Stream = Box::new(reader);
        DumpCustomReader {
            state: FrameState::Ready(Splitter::new(
                vec![Input::Stream(stream, Arc::from(Path::new(name)))],
                Section::Atoms,
            )),
            parts: None,
            many: None,
            threads: 1,
            only: None,
            files: vec![PathBuf::from(name)],
            units: None,
            columns: Vec::new(),
        }
    }

    fn from_files(files: Vec<(u64, PathBuf)>, first: Header) -> Self {
        let per_processor = written_per_processor(&files);
        let (parts, files): (Option<Vec<(u64, PathBuf)>>, Vec<PathBuf>) = if per_processor {
            (
                Some(files.clone()),
                files.into_iter().map(|f| f.1).collect(),
            )
        } else {
            (None, files.into_iter().map(|f| f.1).collect())
        };
        let inputs = match parts {
            Some(_) => Vec::new(),
            None => files.iter().cloned().map(Input::Path).collect(),
        };
        DumpCustomReader {
            state: FrameState::Ready(Splitter::new(inputs, Section::Atoms)),
            parts,
            many: None,
            threads: 1,
            only: None,
            files,
            units: first.units,
            columns: first.columns,
        }
    }

    /// Number of parsing threads: 1 (the default) parses in the calling thread; 0 means one per
    /// available core. With more than one, the threads take turns at splitting off the next frame
    /// and each parses the one it took; frames still come out in order (for snapshots written
    /// one file per processor, the threads parse different files). Takes effect if set before
    /// the first frame is read.
    pub fn threads(mut self, threads: usize) -> Self {
        self.threads = if threads == 0 {
            std::thread::available_parallelism().map_or(1, usize::from)
        } else {
            threads
        };
        self
    }

    /// Parses only these columns (LAMMPS names) besides `id` and the position triple, which are
    /// always read: for a consumer that needs a few columns of a wide dump (each skipped field
    /// costs a scan to the next blank instead of a number parse). Every column of the file must
    /// still be on every line, so a short or long line is still an error, but a skipped field's
    /// text is not checked to be a number. A name the file does not have is an error naming the
    /// `ITEM: ATOMS` line. Takes effect if set before the first frame is read.
    pub fn only_columns<S: AsRef<str>>(mut self, names: &[S]) -> Self {
        self.only = Some(names.iter().map(|n| n.as_ref().to_string()).collect());
        self
    }

    /// The files read, in reading order.
    pub fn files(&self) -> &[PathBuf] {
        &self.files
    }

    /// Column names of the first frame (`ITEM: ATOMS`) in file order; empty for a stream.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// The unit style of the first file (`ITEM: UNITS`), if it records one.
    pub fn units(&self) -> Option<&str> {
        self.units.as_deref()
    }
}

impl Iterator for DumpCustomReader {
    type Item = Result<ParticleFrame, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        let only = self.only.clone();
        let one_file = || -> OpenFile<ParticleFrame> {
            Box::new(move |path: &Path| {
                let reader = DumpCustomReader {
                    state: FrameState::Ready(Splitter::new(
                        vec![Input::Path(path.to_path_buf())],
                        Section::Atoms,
                    )),
                    parts: None,
                    many: None,
                    threads: 1,
                    only: only.clone(),
                    files: vec![path.to_path_buf()],
                    units: None,
                    columns: Vec::new(),
                };
                Ok(Box::new(reader) as FileFrames<ParticleFrame>)
            })
        };
        let many = self.many.get_or_insert_with(|| {
            ManyFiles::choose(self.parts.take(), &self.files, self.threads, one_file)
        });
        if let Some(frame) = many.next_frame() {
            return frame;
        }
        let only = self.only.clone();
        self.state
            .next_frame(self.threads, move |raw| parse_frame(raw, only.as_deref()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DUMP: &str = "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n\
                        0 1\n0 1\n0 1\nITEM: ATOMS id type x y z vx vy vz c_s[1] fx\n\
                        1 1 0.1 0.2 0.3 1 2 3 -4.5 7\n2 2 0.4 0.5 0.6 4 5 6 8e-3 not_a_number\n";

    fn read(text: &str, only: &[&str]) -> Vec<Result<ParticleFrame, ReadError>> {
        let bytes = text.as_bytes().to_vec();
        DumpCustomReader::from_reader(std::io::Cursor::new(bytes), "t.dump")
            .only_columns(only)
            .collect()
    }

    #[test]
    fn only_columns_parses_the_asked_columns_and_skips_the_rest() {
        let frames = read(DUMP, &["vx", "vy", "vz", "c_s[1]"]);
        let f = frames[0].as_ref().unwrap();
        assert_eq!(f.id, vec![1, 2]);
        assert_eq!(f.pos, vec![[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]]);
        assert_eq!(f.vel, Some(vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]));
        assert_eq!(f.atom_type, None);
        assert_eq!(f.extra.keys().collect::<Vec<_>>(), ["c_s[1]"]);
        assert_eq!(f.extra["c_s[1]"], vec![-4.5, 8e-3]);
        // All columns: the non-numeric `fx` is an error naming the line.
        let e = read(DUMP, &["vx", "vy", "vz", "c_s[1]", "fx"])
            .remove(0)
            .unwrap_err();
        assert!(e.to_string().starts_with("t.dump:11: column `fx`"), "{e}");
    }

    #[test]
    fn only_columns_still_checks_every_line_and_name() {
        let short = DUMP.replace("not_a_number\n", "\n");
        let e = read(&short, &["vx"]).remove(0).unwrap_err();
        assert_eq!(e.to_string(), "t.dump:11: expected 10 columns, found 9");
        let e = read(DUMP, &["omegax"]).remove(0).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("t.dump:9: expected a column `omegax` in `ITEM: ATOMS`"),
            "{e}"
        );
    }
}
