//! What a farm command (`pipov plan`, `task`, `assemble`, `status`) reports: a refusal, a stage
//! not ready yet (the farm manager requeues the task), or a render's own error.

use crate::render::RenderError;

#[derive(Debug, thiserror::Error)]
pub enum FarmError {
    /// A plan, task or result refused, or a file of the task directory, named in the message.
    #[error("{0}")]
    Refused(String),
    /// A task whose stage is not ready: the farm manager should run it again later.
    #[error("{0}")]
    NotReady(String),
    #[error("cannot find the current directory: {0}")]
    CurrentDir(std::io::Error),
    #[error(transparent)]
    Render(#[from] RenderError),
}
