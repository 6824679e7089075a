//! What stops the executor before any task runs: no POV-Ray to run, no private place for its
//! files. A task's own failures are [`super::Failure`]s, handed back as events.

use std::path::PathBuf;

/// The Debian package that provides `povray`.
pub const POVRAY_PACKAGE: &str = "povray";

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("povray not found ({program}): install it with `apt-get install {POVRAY_PACKAGE}`")]
    PovrayMissing { program: PathBuf },
    #[error("cannot create a private temporary directory in {}: {_0}", std::env::temp_dir().display())]
    Scratch(std::io::Error),
}
