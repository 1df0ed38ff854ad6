//! Thermo tables from `log.lammps` (`thermo_style one` or `custom`, one line per output).
//!
//! A run's table starts at its header line (`Step ...`; LAMMPS prints it right after
//! `Per MPI rank memory allocation`) and ends at `Loop time of ...`. A log may hold several
//! runs. Lines inside a table that are not rows of it (`WARNING: ...` and other messages) are
//! skipped and counted; a log cut off mid-run gives that run with `complete == false`.
//!
//! [`read_log_settings`] reads the `units` and `timestep` commands the log echoes, which the
//! analysis checks against its scene.

use std::path::Path;

use super::error::ReadError;
use super::header::parse_finite;
use super::input::ByteLines;

/// One run's thermo table.
#[derive(Debug, Clone, PartialEq)]
pub struct ThermoRun {
    /// Column names as printed (`Step`, `Time`, `Atoms`, `c_myke`, ...).
    pub columns: Vec<String>,
    /// Values, `data[column][row]`.
    pub data: Vec<Vec<f64>>,
    /// Line of the header (1-based).
    pub header_line: u64,
    /// True when the table ended with `Loop time of`; false for a log cut off mid-run.
    pub complete: bool,
    /// Lines inside the table that were not rows (warnings and other messages).
    pub skipped_lines: u64,
}

impl ThermoRun {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.data.first().map_or(0, Vec::len)
    }

    /// True when the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let k = self.columns.iter().position(|c| c == name)?;
        Some(&self.data[k])
    }
}

fn is_number(tok: &str) -> bool {
    tok.parse::<f64>().is_ok()
}

/// Reads every thermo table of a LAMMPS log (plain or gzip). A log with no table is an error.
pub fn read_log(path: impl AsRef<Path>) -> Result<Vec<ThermoRun>, ReadError> {
    let path = path.as_ref();
    let mut lines = ByteLines::open(path)?;
    let mut runs: Vec<ThermoRun> = Vec::new();
    let mut current: Option<ThermoRun> = None;
    let mut after_memory_line = false;
    while let Some((n, text)) = lines.next_line()? {
        let toks: Vec<&str> = text.split_whitespace().collect();
        if let Some(run) = current.as_mut() {
            if text.starts_with("Loop time of") {
                run.complete = true;
                runs.extend(current.take());
                continue;
            }
            if toks.len() == run.columns.len() && toks.iter().all(|t| is_number(t)) {
                for (col, (t, name)) in run.data.iter_mut().zip(toks.iter().zip(&run.columns)) {
                    col.push(parse_finite(
                        path,
                        n,
                        t,
                        &format!("thermo column `{name}`"),
                    )?);
                }
            } else {
                run.skipped_lines += 1;
            }
            continue;
        }
        let header = !toks.is_empty()
            && !toks.iter().any(|t| is_number(t))
            && (toks[0] == "Step" || after_memory_line);
        after_memory_line = text.starts_with("Per MPI rank memory allocation");
        if header {
            current = Some(ThermoRun {
                columns: toks.iter().map(|t| t.to_string()).collect(),
                data: vec![Vec::new(); toks.len()],
                header_line: n,
                complete: false,
                skipped_lines: 0,
            });
        }
    }
    runs.extend(current);
    if runs.is_empty() {
        return Err(ReadError::format(
            path,
            lines.line().saturating_sub(1).max(1),
            "expected a thermo table (a `Step ...` header line), found none in the log",
        ));
    }
    Ok(runs)
}

/// A run setting as the log echoes its command, with the line it is on.
#[derive(Debug, Clone, PartialEq)]
pub struct LogSetting<T> {
    /// The value.
    pub value: T,
    /// Line of the command in the log (1-based).
    pub line: u64,
}

/// The settings of a run that the analysis depends on, from the input commands the log echoes.
/// LAMMPS echoes a command with variables twice, as written (`timestep ${dt}`) and with the
/// values put in; the second is the one taken. When a setting is given more than once, the last
/// one is kept.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LogSettings {
    /// The `units` style (`cgs`, `si`, `lj`, ...).
    pub units: Option<LogSetting<String>>,
    /// The `timestep`, in the time unit of `units` (s for `cgs` and `si`).
    pub timestep: Option<LogSetting<f64>>,
}

/// Reads the `units` and `timestep` commands of a log (plain or gzip).
pub fn read_log_settings(path: impl AsRef<Path>) -> Result<LogSettings, ReadError> {
    let mut lines = ByteLines::open(path.as_ref())?;
    let mut settings = LogSettings::default();
    while let Some((line, text)) = lines.next_line()? {
        let mut toks = text.split_whitespace();
        let (Some(command), Some(value)) = (toks.next(), toks.next()) else {
            continue;
        };
        match command {
            "units" if !value.starts_with('$') => {
                settings.units = Some(LogSetting {
                    value: value.to_string(),
                    line,
                });
            }
            "timestep" => {
                if let Ok(value) = value.parse::<f64>() {
                    settings.timestep = Some(LogSetting { value, line });
                }
            }
            _ => {}
        }
    }
    Ok(settings)
}
