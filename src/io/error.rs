//! Errors of the LAMMPS readers and writers. Every read error names the file and, where the
//! content is at fault, the 1-based line and what was expected there.

use std::path::{Path, PathBuf};

/// A failure to read a LAMMPS output file.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be opened. The reason is part of the message and not also a
    /// `source()`, so that a chain printed whole (`{:#}`) names it once.
    #[error("{}: cannot open: {reason}", file.display())]
    Open {
        /// The file.
        file: PathBuf,
        /// The operating system's reason.
        reason: std::io::Error,
    },
    /// Reading failed part way (an I/O error, or a corrupt or cut-off gzip stream).
    #[error("{}:{line}: read error: {reason}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The line being read when it failed (1-based).
        line: u64,
        /// The underlying error (in the message, not also a `source()`).
        reason: std::io::Error,
    },
    /// The content does not follow the format.
    #[error("{}:{line}: {message}", file.display())]
    Format {
        /// The file.
        file: PathBuf,
        /// The offending line (1-based).
        line: u64,
        /// What was expected and what was found.
        message: String,
    },
    /// The file ends inside a frame. The complete frames before it were delivered first.
    #[error("{}:{line}: truncated frame: {message}", file.display())]
    Truncated {
        /// The file.
        file: PathBuf,
        /// The last line of the file (1-based).
        line: u64,
        /// What was expected and what was found.
        message: String,
    },
    /// A frame written one file per processor (`%` in the dump's file name) whose part in
    /// `file` does not fit the parts before it (other columns, another box, a repeated atom).
    #[error("{}: timestep {timestep}: {message}", file.display())]
    Join {
        /// The file of the part that does not fit.
        file: PathBuf,
        /// The frame's timestep.
        timestep: u64,
        /// What differs.
        message: String,
    },
    /// A file pattern matched no file.
    #[error("`{pattern}` matches no file")]
    NoFiles {
        /// The pattern as given.
        pattern: String,
    },
}

impl ReadError {
    /// The file the error is about, if any.
    pub fn file(&self) -> Option<&Path> {
        match self {
            ReadError::Open { file, .. }
            | ReadError::Io { file, .. }
            | ReadError::Format { file, .. }
            | ReadError::Truncated { file, .. }
            | ReadError::Join { file, .. } => Some(file),
            ReadError::NoFiles { .. } => None,
        }
    }

    /// The 1-based line the error is about, if the content is at fault.
    pub fn line(&self) -> Option<u64> {
        match self {
            ReadError::Io { line, .. }
            | ReadError::Format { line, .. }
            | ReadError::Truncated { line, .. } => Some(*line),
            ReadError::Open { .. } | ReadError::Join { .. } | ReadError::NoFiles { .. } => None,
        }
    }

    /// True for a frame cut off by the end of the file.
    pub fn is_truncation(&self) -> bool {
        matches!(self, ReadError::Truncated { .. })
    }

    pub(crate) fn format(file: &Path, line: u64, message: impl Into<String>) -> Self {
        ReadError::Format {
            file: file.to_path_buf(),
            line,
            message: message.into(),
        }
    }

    pub(crate) fn truncated(file: &Path, line: u64, message: impl Into<String>) -> Self {
        ReadError::Truncated {
            file: file.to_path_buf(),
            line,
            message: message.into(),
        }
    }

    /// Turns a format error into a truncation (the bad line was the file's unterminated last
    /// line, so the file was cut there rather than written wrong).
    pub(crate) fn into_truncation(self) -> Self {
        match self {
            ReadError::Format {
                file,
                line,
                message,
            } => ReadError::Truncated {
                file,
                line,
                message,
            },
            other => other,
        }
    }
}

/// A failure to write a LAMMPS output file.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The operating system refused the write.
    #[error("{}: write error: {source}", file.display())]
    Io {
        /// The file being written.
        file: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The frame cannot be written as it is.
    #[error("{}: timestep {timestep}: {message}", file.display())]
    Frame {
        /// The file being written.
        file: PathBuf,
        /// The frame's timestep.
        timestep: u64,
        /// What is wrong with the frame.
        message: String,
    },
}

/// Shortens a piece of offending input for an error message.
pub(crate) fn excerpt(bytes: &[u8]) -> String {
    const MAX: usize = 60;
    let s = String::from_utf8_lossy(bytes);
    let s = s.trim_end_matches(['\r', '\n']);
    if s.chars().count() > MAX {
        let cut: String = s.chars().take(MAX).collect();
        format!("{cut}...")
    } else {
        s.to_string()
    }
}
