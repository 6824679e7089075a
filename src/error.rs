//! The one top-level error and its exit code (POV-Ray's: 0 done, 1 failure, 2 interrupted; 3 for a
//! `verify` mismatch).

use crate::render::RenderError;
use crate::verify::VerifyError;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{0}")]
    Usage(String),
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error(transparent)]
    Verify(#[from] VerifyError),
    #[error("{bad} of {total} frames differ from the reference")]
    Mismatch { bad: usize, total: usize },
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

impl Error {
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Render(RenderError::Interrupted)
            | Error::Verify(VerifyError::Render(RenderError::Interrupted)) => 2,
            Error::Mismatch { .. } => 3,
            _ => 1,
        }
    }
}
