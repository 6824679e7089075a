//! The one top-level error and its exit code (POV-Ray's: 0 done, 1 failure, 2 interrupted; 3 for a
//! `verify` mismatch; 75 for a farm task whose stage is not ready; 141 when standard output is a
//! closed pipe). Each stage owns its error type (`run::RunError`, `plan::PassError`,
//! `render::RenderError`, `verify::VerifyError`, `farm::FarmError`, ...); this one gathers them
//! for `main`, and only `cli` knows it.

use crate::bench::BenchError;
use crate::farm::FarmError;
use crate::render::{DestinationError, RenderError};
use crate::report::json::ReportError;
use crate::sim::workflow::SimulateError;
use crate::verify::VerifyError;
use crate::verify::bound::BoundError;

/// The status a shell gives a program that SIGPIPE ended (128 + 13), as `cat` or `yes` have when
/// the reader of their output goes away.
pub const BROKEN_PIPE_EXIT: i32 = 128 + libc::SIGPIPE;

/// sysexits.h's "temporary failure; the user is invited to retry".
pub const EX_TEMPFAIL: i32 = 75;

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
    #[error(transparent)]
    Simulate(#[from] SimulateError),
    #[error("{bad} of {total} frames differ from the reference")]
    Mismatch { bad: usize, total: usize },
    #[error("cannot find the current directory: {0}")]
    CurrentDir(std::io::Error),
    #[error("cannot write to standard output: {0}")]
    Stdout(std::io::Error),
    /// A farm plan (`pipov plan`, `task`, `assemble`, `status`) refused, or its files.
    #[error(transparent)]
    Farm(#[from] FarmError),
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

    /// The rendering error this one carries, whichever stage handed it up.
    fn render_error(&self) -> Option<&RenderError> {
        match self {
            Error::Render(e)
            | Error::Verify(VerifyError::Render(e))
            | Error::Bound(BoundError::Render(e))
            | Error::Farm(FarmError::Render(e)) => Some(e),
            _ => None,
        }
    }

    /// Whether the reader of standard output went away (also while writing images with `+O-`).
    pub fn is_broken_pipe(&self) -> bool {
        match self {
            Error::BrokenPipe => true,
            _ => matches!(self.render_error(), Some(RenderError::Stdout(e))
                if e.kind() == std::io::ErrorKind::BrokenPipe),
        }
    }

    pub fn exit_code(&self) -> i32 {
        match self {
            _ if self.is_broken_pipe() => BROKEN_PIPE_EXIT,
            _ if matches!(self.render_error(), Some(RenderError::Interrupted)) => 2,
            Error::Bench(e) if e.is_interrupted() => 2,
            Error::Mismatch { .. } => 3,
            Error::Farm(FarmError::NotReady(_)) => EX_TEMPFAIL,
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

    #[test]
    fn an_interrupt_exits_2_from_every_stage_and_a_farm_task_not_ready_75() {
        assert_eq!(Error::Render(RenderError::Interrupted).exit_code(), 2);
        assert_eq!(
            Error::Verify(VerifyError::Render(RenderError::Interrupted)).exit_code(),
            2
        );
        assert_eq!(
            Error::Farm(FarmError::Render(RenderError::Interrupted)).exit_code(),
            2
        );
        assert_eq!(
            Error::Farm(FarmError::NotReady("wait".into())).exit_code(),
            75
        );
        assert_eq!(Error::Farm(FarmError::Refused("no".into())).exit_code(), 1);
    }
}
