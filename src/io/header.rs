//! The frame header shared by `dump custom` and `dump local`:
//! `[ITEM: UNITS] [ITEM: TIME] ITEM: TIMESTEP, ITEM: NUMBER OF ATOMS|ENTRIES, ITEM: BOX BOUNDS`,
//! then `ITEM: ATOMS|ENTRIES <column names>`. LAMMPS writes UNITS once, before the first frame,
//! and TIME before each TIMESTEP (`dump_modify units/time yes`); any order before the column
//! line is accepted here.

use std::path::Path;

use crate::frame::SimBox;

use super::error::{ReadError, excerpt};
use super::input::ByteLines;

/// Which dump style a header belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Section {
    /// `dump custom`: `NUMBER OF ATOMS` and `ATOMS`.
    Atoms,
    /// `dump local`: `NUMBER OF ENTRIES` and `ENTRIES`.
    Entries,
}

impl Section {
    fn word(self) -> &'static str {
        match self {
            Section::Atoms => "ATOMS",
            Section::Entries => "ENTRIES",
        }
    }
    fn style(self) -> &'static str {
        match self {
            Section::Atoms => "dump custom",
            Section::Entries => "dump local",
        }
    }
}

/// A parsed frame header.
#[derive(Debug, Clone)]
pub(crate) struct Header {
    pub units: Option<String>,
    pub time: Option<f64>,
    pub timestep: u64,
    pub count: u64,
    pub count_line: u64,
    pub sim_box: SimBox,
    pub columns: Vec<String>,
    pub columns_line: u64,
}

fn value_line(lines: &mut ByteLines, item: &str, what: &str) -> Result<(u64, String), ReadError> {
    match lines.next_line()? {
        Some((n, text)) => Ok((n, text)),
        None => Err(ReadError::truncated(
            &lines.file,
            lines.line().saturating_sub(1).max(1),
            format!("expected {what} after `ITEM: {item}`, found end of file"),
        )),
    }
}

fn parse_u64(file: &Path, line: u64, text: &str, what: &str) -> Result<u64, ReadError> {
    text.trim().parse::<u64>().map_err(|_| {
        ReadError::format(
            file,
            line,
            format!(
                "expected {what} (a non-negative integer), found `{}`",
                excerpt(text.as_bytes())
            ),
        )
    })
}

pub(crate) fn parse_finite(
    file: &Path,
    line: u64,
    tok: &str,
    what: &str,
) -> Result<f64, ReadError> {
    match tok.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(ReadError::format(
            file,
            line,
            format!(
                "expected {what}, found `{tok}`: non-finite values (nan, inf) are refused, \
                 they mean the simulation had blown up"
            ),
        )),
        Err(_) => Err(ReadError::format(
            file,
            line,
            format!(
                "expected {what} (a number), found `{}`",
                excerpt(tok.as_bytes())
            ),
        )),
    }
}

/// Reads the box: the flags line (`ITEM: BOX BOUNDS [xy xz yz] pp pp ff`) and three lines.
/// A triclinic box's lines hold the bounding box and a tilt factor; the origin cell's lo/hi
/// are recovered as LAMMPS's `read_dump` does.
fn read_box(lines: &mut ByteLines, line_no: u64, flags: &str) -> Result<SimBox, ReadError> {
    let file = lines.file.clone();
    let toks: Vec<&str> = flags.split_whitespace().collect();
    if toks.first() == Some(&"abc") {
        return Err(ReadError::format(
            &file,
            line_no,
            "expected an orthogonal or restricted triclinic box, found a general triclinic \
             box (`abc origin`), which is not supported",
        ));
    }
    let triclinic = toks.len() >= 3 && toks[..3] == ["xy", "xz", "yz"];
    let flag_toks = if triclinic { &toks[3..] } else { &toks[..] };
    let mut boundary: [String; 3] = Default::default();
    if !flag_toks.is_empty() {
        if flag_toks.len() != 3 {
            return Err(ReadError::format(
                &file,
                line_no,
                format!(
                    "expected three boundary flags after `ITEM: BOX BOUNDS`, found `{}`",
                    excerpt(flags.as_bytes())
                ),
            ));
        }
        for (b, t) in boundary.iter_mut().zip(flag_toks) {
            *b = t.to_string();
        }
    }
    let mut bound = [[0.0; 2]; 3];
    let mut tilt = [0.0; 3];
    let want = if triclinic { 3 } else { 2 };
    for d in 0..3 {
        let (n, text) = value_line(lines, "BOX BOUNDS", "three lines of box bounds")?;
        let vals: Vec<&str> = text.split_whitespace().collect();
        if vals.len() != want {
            return Err(ReadError::format(
                &file,
                n,
                format!(
                    "expected {want} numbers on a box-bounds line ({}), found `{}`",
                    if triclinic { "lo hi tilt" } else { "lo hi" },
                    excerpt(text.as_bytes())
                ),
            ));
        }
        bound[d][0] = parse_finite(&file, n, vals[0], "a box bound")?;
        bound[d][1] = parse_finite(&file, n, vals[1], "a box bound")?;
        if triclinic {
            tilt[d] = parse_finite(&file, n, vals[2], "a tilt factor")?;
        }
    }
    let mut sim_box = SimBox {
        lo: [bound[0][0], bound[1][0], bound[2][0]],
        hi: [bound[0][1], bound[1][1], bound[2][1]],
        tilt: None,
        boundary,
    };
    if triclinic {
        let [xy, xz, yz] = tilt;
        sim_box.lo[0] -= 0f64.min(xy).min(xz).min(xy + xz);
        sim_box.hi[0] -= 0f64.max(xy).max(xz).max(xy + xz);
        sim_box.lo[1] -= 0f64.min(yz);
        sim_box.hi[1] -= 0f64.max(yz);
        sim_box.tilt = Some(tilt);
    }
    Ok(sim_box)
}

/// Reads one frame header. `Ok(None)` at a clean end of input (blank lines only). An error on
/// a last line without its newline is reported as a truncation.
pub(crate) fn read_header(
    lines: &mut ByteLines,
    section: Section,
    first: bool,
) -> Result<Option<Header>, ReadError> {
    read_header_lines(lines, section, first).map_err(|e| {
        if lines.unterminated_line.is_some() && e.line() == lines.unterminated_line {
            e.into_truncation()
        } else {
            e
        }
    })
}

fn read_header_lines(
    lines: &mut ByteLines,
    section: Section,
    first: bool,
) -> Result<Option<Header>, ReadError> {
    let file = lines.file.clone();
    let mut units = None;
    let mut time = None;
    let mut timestep = None;
    let mut count = None;
    let mut sim_box = None;
    let mut started = false;
    loop {
        let Some((n, text)) = lines.next_line()? else {
            if !started {
                if first {
                    return Err(ReadError::format(
                        &file,
                        lines.line(),
                        format!(
                            "empty file: expected `ITEM: TIMESTEP` (a {} file)",
                            section.style()
                        ),
                    ));
                }
                return Ok(None);
            }
            return Err(ReadError::truncated(
                &file,
                lines.line().saturating_sub(1).max(1),
                format!(
                    "expected `ITEM: {}` and the rest of the frame header, found end of file",
                    section.word()
                ),
            ));
        };
        if !started && text.trim().is_empty() {
            continue;
        }
        started = true;
        let Some(item) = text.strip_prefix("ITEM:") else {
            return Err(ReadError::format(
                &file,
                n,
                format!(
                    "expected `ITEM: {}`, found `{}`{}",
                    if timestep.is_none() {
                        "TIMESTEP"
                    } else if count.is_none() {
                        "NUMBER OF ..."
                    } else {
                        "BOX BOUNDS"
                    },
                    excerpt(text.as_bytes()),
                    if timestep.is_none() && !first {
                        " (more data lines than the previous frame's count?)"
                    } else {
                        ""
                    }
                ),
            ));
        };
        let item = item.trim();
        let duplicate = |what: &str| {
            ReadError::format(
                &file,
                n,
                format!("expected one `ITEM: {what}` per frame, found a second one"),
            )
        };
        if item == "UNITS" {
            let (_, v) = value_line(lines, "UNITS", "a unit style")?;
            units = Some(v.trim().to_string());
        } else if item == "TIME" {
            if time.is_some() {
                return Err(duplicate("TIME"));
            }
            let (m, v) = value_line(lines, "TIME", "the time")?;
            time = Some(parse_finite(&file, m, v.trim(), "the time")?);
        } else if item == "TIMESTEP" {
            if timestep.is_some() {
                return Err(duplicate("TIMESTEP"));
            }
            let (m, v) = value_line(lines, "TIMESTEP", "the timestep")?;
            timestep = Some(parse_u64(&file, m, &v, "the timestep")?);
        } else if let Some(rest) = item.strip_prefix("NUMBER OF") {
            let rest = rest.trim();
            if rest != section.word() {
                return Err(ReadError::format(
                    &file,
                    n,
                    format!(
                        "expected `ITEM: NUMBER OF {}` (a {} file), found `ITEM: NUMBER OF {rest}`",
                        section.word(),
                        section.style()
                    ),
                ));
            }
            if count.is_some() {
                return Err(duplicate("NUMBER OF ..."));
            }
            let (m, v) = value_line(lines, "NUMBER OF ...", "a count")?;
            count = Some((parse_u64(&file, m, &v, "the number of rows")?, m));
        } else if let Some(flags) = item.strip_prefix("BOX BOUNDS") {
            if sim_box.is_some() {
                return Err(duplicate("BOX BOUNDS"));
            }
            sim_box = Some(read_box(lines, n, flags)?);
        } else if let Some(cols) = item
            .strip_prefix(section.word())
            .filter(|r| r.is_empty() || r.starts_with([' ', '\t']))
        {
            let missing = |what: &str| {
                ReadError::format(
                    &file,
                    n,
                    format!("expected `ITEM: {what}` before `ITEM: {}`", section.word()),
                )
            };
            let timestep = timestep.ok_or_else(|| missing("TIMESTEP"))?;
            let (count, count_line) = count.ok_or_else(|| {
                missing(match section {
                    Section::Atoms => "NUMBER OF ATOMS",
                    Section::Entries => "NUMBER OF ENTRIES",
                })
            })?;
            let sim_box = sim_box.ok_or_else(|| missing("BOX BOUNDS"))?;
            let columns: Vec<String> = cols.split_whitespace().map(str::to_string).collect();
            if columns.is_empty() {
                return Err(ReadError::format(
                    &file,
                    n,
                    format!(
                        "expected column names after `ITEM: {}`, found none",
                        section.word()
                    ),
                ));
            }
            for (k, c) in columns.iter().enumerate() {
                if columns[..k].contains(c) {
                    return Err(ReadError::format(
                        &file,
                        n,
                        format!("expected distinct column names, found `{c}` twice"),
                    ));
                }
            }
            return Ok(Some(Header {
                units,
                time,
                timestep,
                count,
                count_line,
                sim_box,
                columns,
                columns_line: n,
            }));
        } else {
            let other = match section {
                Section::Atoms => Section::Entries,
                Section::Entries => Section::Atoms,
            };
            let hint = if item.starts_with(other.word()) {
                format!(" (a {} file?)", other.style())
            } else {
                String::new()
            };
            return Err(ReadError::format(
                &file,
                n,
                format!(
                    "expected `ITEM: TIMESTEP`, `NUMBER OF {}`, `BOX BOUNDS` or `{}`, found `ITEM: {}`{hint}",
                    section.word(),
                    section.word(),
                    excerpt(item.as_bytes())
                ),
            ));
        }
    }
}
