//! The errors, one enum per stage, and the one top-level error with its exit code (POV-Ray's: 0
//! done, 1 failure, 2 interrupted; 3 for a `verify` mismatch; 141 when standard output is a
//! closed pipe). Every error that comes from the file system names the path it is about. Only the
//! definitions live here; the code that raises them stays in its stage.
//!
//! Must not: import `render` (tests/module_rules.rs).

use std::path::PathBuf;

use crate::bench::BenchError;
use crate::options;
use crate::report::json::ReportError;
use crate::run::Failure;
use crate::scene;
use crate::verify::VerifyError;
use crate::verify::bound::BoundError;

/// The status a shell gives a program that SIGPIPE ended (128 + 13), as `cat` or `yes` have when
/// the reader of their output goes away.
pub const BROKEN_PIPE_EXIT: i32 = 128 + libc::SIGPIPE;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{0}")]
    Usage(String),
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error(transparent)]
    Verify(#[from] VerifyError),
    #[error(transparent)]
    Report(#[from] ReportError),
    #[error(transparent)]
    Bound(#[from] BoundError),
    #[error(transparent)]
    Bench(#[from] BenchError),
    #[error(transparent)]
    Destination(#[from] DestinationError),
    /// `pipov simulate`: a file it could not read or write, with its path.
    #[error("{0}")]
    Simulate(String),
    #[error("{bad} of {total} frames differ from the reference")]
    Mismatch { bad: usize, total: usize },
    #[error("cannot find the current directory: {0}")]
    CurrentDir(std::io::Error),
    #[error("cannot write to standard output: {0}")]
    Stdout(std::io::Error),
    /// A farm plan (`pipov plan`, `task`, `assemble`, `status`) refused, or its files.
    #[error("{0}")]
    Farm(String),
    /// A farm task whose stage is not ready: exit 75 (EX_TEMPFAIL), so that the farm manager
    /// requeues it.
    #[error("{0}")]
    NotReady(String),
    /// Standard output is a pipe whose reader has gone: pipov ends quietly.
    #[error("standard output is a closed pipe")]
    BrokenPipe,
}

impl Error {
    /// An error writing standard output; a closed pipe is [`Error::BrokenPipe`].
    pub fn stdout(e: std::io::Error) -> Error {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            Error::BrokenPipe
        } else {
            Error::Stdout(e)
        }
    }

    /// Whether the reader of standard output went away (also while writing images with `+O-`).
    pub fn is_broken_pipe(&self) -> bool {
        match self {
            Error::BrokenPipe => true,
            Error::Render(RenderError::Stdout(e))
            | Error::Verify(VerifyError::Render(RenderError::Stdout(e))) => {
                e.kind() == std::io::ErrorKind::BrokenPipe
            }
            _ => false,
        }
    }

    pub fn exit_code(&self) -> i32 {
        match self {
            _ if self.is_broken_pipe() => BROKEN_PIPE_EXIT,
            Error::Render(RenderError::Interrupted)
            | Error::Verify(VerifyError::Render(RenderError::Interrupted))
            | Error::Bound(BoundError::Render(RenderError::Interrupted)) => 2,
            Error::Bench(e) if e.is_interrupted() => 2,
            Error::Mismatch { .. } => 3,
            Error::NotReady(_) => EX_TEMPFAIL,
            _ => 1,
        }
    }
}

/// sysexits.h's "temporary failure; the user is invited to retry".
pub const EX_TEMPFAIL: i32 = 75;

/// The debian package that provides `povray`.
pub const POVRAY_PACKAGE: &str = "povray";

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(transparent)]
    Options(#[from] options::OptionsError),
    #[error(transparent)]
    Scene(#[from] scene::SceneError),
    #[error("povray not found ({program}): install it with `apt-get install {POVRAY_PACKAGE}`")]
    PovrayMissing { program: PathBuf },
    #[error("cannot find the current directory: {0}")]
    CurrentDir(std::io::Error),
    #[error("cannot create a private temporary directory in {}: {_0}", std::env::temp_dir().display())]
    Scratch(std::io::Error),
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

/// What can go wrong in pipov's own passes (the extents pass, the reference frame, the probes,
/// `auto`'s estimate), with its own output, before POV-Ray's failures (those are
/// [`RenderError::Frame`]).
#[derive(Debug, thiserror::Error)]
pub enum PassError {
    #[error("cannot write a pass: {0}")]
    Write(std::io::Error),
    /// A pass's attempt directory does not hold its one image (the message names it).
    #[error("{0}")]
    Output(String),
    /// A pass's image cannot be decoded, or two of them do not match.
    #[error(transparent)]
    Image(#[from] crate::image::ImageError),
    #[error("no reference frame")]
    NoReference,
    #[error("a bright probe window is missing")]
    NoBrightWindow,
    #[error("a dynamic object is unbounded in frames {frames}")]
    Unbounded { frames: String },
    /// The extents pass's debug stream does not parse (the message says where).
    #[error("{0}")]
    Extents(String),
    #[error("the extents pass printed nothing for frame {0}")]
    NoExtents(i64),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_closed_pipe_ends_quietly_with_sigpipe_s_status() {
        let pipe = || std::io::Error::from(std::io::ErrorKind::BrokenPipe);
        assert!(matches!(Error::stdout(pipe()), Error::BrokenPipe));
        assert_eq!(Error::BrokenPipe.exit_code(), 141);
        // Frames written to a closed pipe with +O-.
        let e = Error::Render(RenderError::Stdout(pipe()));
        assert!(e.is_broken_pipe());
        assert_eq!(e.exit_code(), 141);
        let full = Error::stdout(std::io::Error::from_raw_os_error(libc::ENOSPC));
        assert!(!full.is_broken_pipe());
        assert_eq!(full.exit_code(), 1);
    }
}
