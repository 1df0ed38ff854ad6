//! Restart files of a native wedge run: the scene, where the protocol is and the engine's
//! whole state, so that a run stopped (Ctrl-C, a batch system's time limit, a machine going
//! down) continues from its last file with the steps it would have taken, bit for bit.
//!
//! The file is MessagePack (`rmp-serde`): binary, so every `f64` comes back exactly, and
//! compact (about 400 bytes a grain with its lists: 9.4 MB for S19 at full height, 24 288
//! grains). It is written under a `.part` name and renamed when complete, so a run killed
//! while writing keeps the previous file.

use std::fs::File;
use std::io::{BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::engine::EngineState;
use super::error::DemError;
use crate::scene::HopperScene;

/// Name of the restart file in a run folder.
pub const RESTART_FILE_NAME: &str = "restart.msgpack";

/// Layout version of the file; a file of another version is refused.
pub const RESTART_FORMAT: u32 = 1;

/// When a run writes its restart file.
#[derive(Debug, Clone, PartialEq)]
pub struct RestartPolicy {
    /// The file.
    pub path: PathBuf,
    /// Wall-clock time between two files (checked every 1000 steps). A file is also written
    /// when the run is stopped by the caller.
    pub every: Duration,
}

/// What a restart file holds: the scene, the engine, and the driver's state `P` (for the
/// wedge, [`crate::dem::wedge::ProtocolState`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RestartFile<P> {
    /// [`RESTART_FORMAT`] of the program that wrote it.
    pub format: u32,
    /// Version of hopper-fit that wrote it: a later engine continues the run with its own
    /// arithmetic.
    pub written_by: String,
    /// The scene being run.
    pub scene: HopperScene,
    /// Where the protocol is.
    pub protocol: P,
    /// The engine.
    pub engine: EngineState,
}

impl<P: Serialize + DeserializeOwned> RestartFile<P> {
    /// The file of a run now.
    pub fn new(scene: &HopperScene, protocol: P, engine: EngineState) -> Self {
        Self {
            format: RESTART_FORMAT,
            written_by: env!("CARGO_PKG_VERSION").to_string(),
            scene: scene.clone(),
            protocol,
            engine,
        }
    }

    /// Writes it to `path` (through `path.part`, renamed when complete).
    pub fn write(&self, path: &Path) -> Result<(), DemError> {
        let tmp = path.with_extension("msgpack.part");
        let io = |source| DemError::Io {
            path: tmp.display().to_string(),
            source,
        };
        let mut w = BufWriter::new(File::create(&tmp).map_err(io)?);
        rmp_serde::encode::write_named(&mut w, self).map_err(|e| DemError::Io {
            path: tmp.display().to_string(),
            source: std::io::Error::other(e),
        })?;
        w.flush().map_err(io)?;
        drop(w);
        std::fs::rename(&tmp, path).map_err(|source| DemError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// Reads the file at `path`, refusing another format version.
    pub fn read(path: &Path) -> Result<Self, DemError> {
        let file = File::open(path).map_err(|source| DemError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let restart: Self = rmp_serde::decode::from_read(BufReader::new(file)).map_err(|e| {
            DemError::Invalid(format!(
                "{}: not a hopper-fit restart file of format {RESTART_FORMAT}: {e}",
                path.display()
            ))
        })?;
        if restart.format != RESTART_FORMAT {
            return Err(DemError::Invalid(format!(
                "{}: restart format {} (written by hopper-fit {}); this hopper-fit reads format \
                 {RESTART_FORMAT}",
                path.display(),
                restart.format,
                restart.written_by
            )));
        }
        Ok(restart)
    }
}
