//! The one top-level error and its exit code (POV-Ray's: 0 done, 1 failure, 2 interrupted; 3 for a
//! `verify` mismatch; 141 when standard output is a closed pipe). Every error that comes from the
//! file system names the path it is about.

use crate::render::{DestinationError, RenderError};
use crate::report::json::ReportError;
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
    Destination(#[from] DestinationError),
    #[error("{bad} of {total} frames differ from the reference")]
    Mismatch { bad: usize, total: usize },
    #[error("cannot find the current directory: {0}")]
    CurrentDir(std::io::Error),
    #[error("cannot write to standard output: {0}")]
    Stdout(std::io::Error),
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
            Error::Mismatch { .. } => 3,
            _ => 1,
        }
    }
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
