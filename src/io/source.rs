//! Where frames come from: one stream, one file, or many files and glob patterns put in
//! timestep order. The splitter reads a frame's header and takes its data lines in one block;
//! parsing the block is left to the caller (or to worker threads).

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::error::ReadError;
use super::header::{Header, Section, read_header};
use super::input::{Block, ByteLines, Stream};

/// One frame's header and its unparsed data lines.
#[derive(Debug)]
pub(crate) struct RawFrame {
    pub file: Arc<Path>,
    pub header: Header,
    pub block: Block,
}

/// An input not yet opened.
pub(crate) enum Input {
    Path(PathBuf),
    Stream(Stream, Arc<Path>),
}

/// Expands file names and glob patterns (`*`, `?`, `[`) into files, in the order given, each
/// pattern's matches sorted by name. A pattern that matches nothing is an error.
pub(crate) fn expand_patterns<P: AsRef<str>>(patterns: &[P]) -> Result<Vec<PathBuf>, ReadError> {
    let mut files: Vec<PathBuf> = Vec::new();
    for pat in patterns {
        let pat = pat.as_ref();
        if pat.contains(['*', '?', '[']) {
            let paths = glob::glob(pat).map_err(|e| ReadError::NoFiles {
                pattern: format!("{pat} ({e})"),
            })?;
            let mut found: Vec<PathBuf> = paths.filter_map(Result::ok).collect();
            if found.is_empty() {
                return Err(ReadError::NoFiles {
                    pattern: pat.to_string(),
                });
            }
            found.sort();
            files.extend(found);
        } else {
            files.push(PathBuf::from(pat));
        }
    }
    let mut seen = std::collections::HashSet::new();
    files.retain(|f| seen.insert(f.clone()));
    if files.is_empty() {
        return Err(ReadError::NoFiles {
            pattern: String::new(),
        });
    }
    Ok(files)
}

/// First header of a file (for ordering files and for the unit style).
pub(crate) fn peek_header(path: &Path, section: Section) -> Result<Header, ReadError> {
    let mut lines = ByteLines::open(path)?;
    match read_header(&mut lines, section, true)? {
        Some(h) => Ok(h),
        None => Err(ReadError::format(path, 1, "empty file")),
    }
}

/// Orders files by the timestep of their first frame (ties keep the given order), so that
/// `dump.*.gz` with unpadded numbers, or restarts written to several files, read in time order.
/// Returns each file with that timestep, and the first header of the first file in that order.
/// Among several files, empty ones are left out: LAMMPS writes an empty `dump local` file for
/// a processor with no entries when the file name has `%` (one file per processor). A lone
/// empty file, or a set of only empty files, is an error.
pub(crate) fn sort_by_first_timestep(
    files: Vec<PathBuf>,
    section: Section,
) -> Result<(Vec<(u64, PathBuf)>, Header), ReadError> {
    let many = files.len() > 1;
    let mut keyed = Vec::with_capacity(files.len());
    let mut first_empty = None;
    for f in files {
        let mut lines = ByteLines::open(&f)?;
        match read_header(&mut lines, section, !many)? {
            Some(h) => keyed.push((h, f)),
            None => {
                first_empty.get_or_insert(f);
            }
        }
    }
    if keyed.is_empty()
        && let Some(empty) = first_empty
    {
        return Err(peek_header(&empty, section)
            .err()
            .unwrap_or_else(|| ReadError::format(&empty, 1, "empty file")));
    }
    keyed.sort_by_key(|(h, _)| h.timestep);
    let out = keyed.iter().map(|(h, f)| (h.timestep, f.clone())).collect();
    match keyed.into_iter().next() {
        Some((h, _)) => Ok((out, h)),
        None => Err(ReadError::NoFiles {
            pattern: String::new(),
        }),
    }
}

/// Splits inputs into raw frames, one input after the other. Stops after the first error.
pub(crate) struct Splitter {
    inputs: VecDeque<Input>,
    current: Option<(ByteLines, bool)>,
    section: Section,
    done: bool,
}

impl Splitter {
    pub(crate) fn new(inputs: Vec<Input>, section: Section) -> Self {
        Splitter {
            inputs: inputs.into(),
            current: None,
            section,
            done: false,
        }
    }

    fn step(&mut self) -> Result<Option<RawFrame>, ReadError> {
        loop {
            if self.current.is_none() {
                match self.inputs.pop_front() {
                    None => return Ok(None),
                    Some(Input::Path(p)) => self.current = Some((ByteLines::open(&p)?, true)),
                    Some(Input::Stream(s, name)) => {
                        self.current = Some((ByteLines::new(s, name), true));
                    }
                }
            }
            let Some((lines, first)) = self.current.as_mut() else {
                continue;
            };
            match read_header(lines, self.section, *first)? {
                None => self.current = None,
                Some(header) => {
                    *first = false;
                    let block = lines.take_lines(header.count)?;
                    return Ok(Some(RawFrame {
                        file: lines.file.clone(),
                        header,
                        block,
                    }));
                }
            }
        }
    }
}

impl Iterator for Splitter {
    type Item = Result<RawFrame, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        match self.step() {
            Ok(Some(f)) => Some(Ok(f)),
            Ok(None) => {
                self.done = true;
                None
            }
            Err(e) => {
                self.done = true;
                Some(Err(e))
            }
        }
    }
}

/// Checks that a raw frame holds as many data lines as its header announced.
pub(crate) fn check_count(raw: &RawFrame, what: &str) -> Result<(), ReadError> {
    let (h, b) = (&raw.header, &raw.block);
    if b.lines == h.count {
        return Ok(());
    }
    let item = match what {
        "atom" => "NUMBER OF ATOMS",
        _ => "NUMBER OF ENTRIES",
    };
    if b.stopped_at_item {
        Err(ReadError::format(
            &raw.file,
            b.first_line + b.lines,
            format!(
                "timestep {}: expected {} {what} lines (the count on line {}, `ITEM: {item}`), \
                 found {} before this `ITEM:` line",
                h.timestep, h.count, h.count_line, b.lines
            ),
        ))
    } else {
        Err(ReadError::truncated(
            &raw.file,
            (b.first_line + b.lines)
                .saturating_sub(1)
                .max(h.columns_line),
            format!(
                "timestep {}: expected {} {what} lines, found {} before the end of the file",
                h.timestep, h.count, b.lines
            ),
        ))
    }
}
