//! The ways `pipov bench` can fail, each naming what it is about (the contender, the file).

use std::path::{Path, PathBuf};
use std::process::ExitStatus;

use crate::verify::VerifyError;

#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Verify(#[from] VerifyError),
    #[error("povray not found ({0}): install it with `apt-get install povray`")]
    PovrayMissing(PathBuf),
    #[error("--against {path}: {why}: give another pipov binary")]
    Against { path: PathBuf, why: String },
    #[error("cannot find pipov's own binary: {0}")]
    OwnBinary(std::io::Error),
    #[error("cannot start {program}: {source}")]
    Spawn {
        program: PathBuf,
        source: std::io::Error,
    },
    #[error("{contender} failed ({status}); its standard error ({log}) ends:\n{tail}")]
    Failed {
        contender: String,
        status: String,
        log: PathBuf,
        tail: String,
    },
    /// `during`: what the bench was doing ("the run of stock-wt1").
    #[error("interrupted during {during}")]
    Interrupted { during: String },
    #[error("cannot create the directory {path}: {source}")]
    Dir {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot compare {contender}'s frame {path}: {why}")]
    Frame {
        contender: String,
        path: PathBuf,
        why: String,
    },
    #[error("cannot read {contender}'s run report {path}: {why}")]
    Report {
        contender: String,
        path: PathBuf,
        why: String,
    },
    #[error("cannot draw the charts: {0}")]
    Chart(String),
    #[error("cannot read the current directory: {0}")]
    Cwd(std::io::Error),
    /// A scene of the matrix that cannot be read.
    #[error("{scene}: {why}")]
    Scene { scene: PathBuf, why: String },
}

impl BenchError {
    /// A contender's process that ended badly, with the end of what it printed on `log`.
    pub fn failed(contender: &str, status: ExitStatus, log: &Path) -> BenchError {
        use std::os::unix::process::ExitStatusExt;
        // POV-Ray and pipov exit 2 when interrupted; a signal ends a child the same way.
        if status.code() == Some(2) || status.signal() == Some(libc::SIGINT) {
            return BenchError::Interrupted {
                during: format!("the run of {contender}"),
            };
        }
        let text = std::fs::read_to_string(log).unwrap_or_default();
        let lines: Vec<&str> = text.lines().collect();
        let tail = lines[lines.len().saturating_sub(15)..].join("\n");
        BenchError::Failed {
            contender: contender.into(),
            status: status.to_string(),
            log: log.to_path_buf(),
            tail,
        }
    }

    pub fn is_interrupted(&self) -> bool {
        matches!(self, BenchError::Interrupted { .. })
    }
}
