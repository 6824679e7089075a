//! What ends a render: each stage's own error carried up (options, scene, executor, passes), a
//! task that failed for good, a frame that cannot be committed, the state directory, and where
//! the frames go. Every error that comes from the file system names the path it is about.

use std::path::PathBuf;

use crate::options;
use crate::plan::PassError;
use crate::run::{Failure, RunError};
use crate::scene;

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(transparent)]
    Options(#[from] options::OptionsError),
    #[error(transparent)]
    Scene(#[from] scene::SceneError),
    #[error(transparent)]
    Run(#[from] RunError),
    #[error("cannot find the current directory: {0}")]
    CurrentDir(std::io::Error),
    #[error("{}: {failure}", frame_label(*.frame))]
    Frame {
        frame: Option<i64>,
        failure: Failure,
    },
    #[error(transparent)]
    Commit(#[from] CommitError),
    #[error(transparent)]
    State(#[from] StateError),
    #[error(transparent)]
    Pass(#[from] PassError),
    #[error("cannot composite a frame: {0}")]
    Composite(crate::image::ImageError),
    #[error("{}: the worker handed back no image {name}", frame_label(*.frame))]
    ImageMissing { name: String, frame: Option<i64> },
    #[error("{} was never completed", frame_label(*.frame))]
    NeverCompleted { frame: Option<i64> },
    #[error("cannot write {what}: {source}")]
    WritePass {
        what: &'static str,
        source: std::io::Error,
    },
    #[error("{what}: {why}")]
    PassOutput { what: &'static str, why: String },
    #[error("{0}")]
    TooLarge(String),
    /// `--resume` cannot go on: the job changed, or the manifest cannot be read or written.
    #[error("{0}")]
    Resume(String),
    /// The machines of a distributed run disagree (their POV-Ray, the files they read).
    #[error("across machines: {0}")]
    Machines(String),
    #[error("cannot write to standard output: {0}")]
    Stdout(std::io::Error),
    #[error("interrupted")]
    Interrupted,
}

impl RenderError {
    /// Whether nothing can follow this error in the run: an interrupt, or standard output that
    /// cannot be written (a closed pipe). Rendering completely in its place would only render
    /// what nobody can receive.
    pub fn ends_run(&self) -> bool {
        matches!(self, RenderError::Interrupted | RenderError::Stdout(_))
    }
}

fn frame_label(frame: Option<i64>) -> String {
    match frame {
        Some(n) => format!("frame {n}"),
        None => "image".into(),
    }
}

/// A frame that cannot be put under its name.
#[derive(Debug, thiserror::Error)]
#[error("cannot write frame {path}: {source}")]
pub struct CommitError {
    /// The frame's key (`i64::MIN` for a still).
    pub frame: i64,
    pub path: PathBuf,
    pub source: std::io::Error,
}

/// The state directory `.pipov/` beside the frames, and its lock.
#[derive(Debug, thiserror::Error)]
pub enum StateError {
    #[error("cannot write frames into {dir}: {source}")]
    FramesDir {
        dir: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot use the state directory {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(
        "the state directory {path} is not a directory of this user's (a link, a file or another user's); pipov will not use it: remove it"
    )]
    NotOurs { path: PathBuf },
    #[error(
        "another pipov run (process {pid} on host {host}) is writing frames into {dir}; wait for it to end, or remove {lock} if that run is gone"
    )]
    Locked {
        dir: PathBuf,
        pid: u32,
        host: String,
        lock: PathBuf,
    },
    #[error(
        "the lock {lock} does not say which run holds it; remove it if no pipov run writes there"
    )]
    BadLock { lock: PathBuf },
}

/// Where the frames go, checked before anything is rendered.
#[derive(Debug, thiserror::Error)]
pub enum DestinationError {
    #[error("cannot write frames in {dir}: no such directory (povray does not create it either)")]
    Missing { dir: PathBuf },
    #[error("cannot write frames in {dir}: not a directory")]
    NotADirectory { dir: PathBuf },
    #[error("cannot write frames in {dir}: {source}")]
    Unwritable {
        dir: PathBuf,
        source: std::io::Error,
    },
}
