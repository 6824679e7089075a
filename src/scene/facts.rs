//! What the scan finds in a scene's files, and where: the facts rendering goes by, and the errors
//! of reading a scene.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("cannot read scene file {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// A place in a scene file, for messages.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Place {
    pub file: PathBuf,
    pub line: u32,
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} line {}", self.file.display(), self.line)
    }
}

/// A feature found in the scene, with where it was found.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Finding {
    pub what: String,
    pub place: Place,
}

impl std::fmt::Display for Finding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({})", self.what, self.place)
    }
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct SceneFacts {
    /// Every scene file read, the input first.
    pub files: Vec<PathBuf>,
    /// Features that make a stock render of a window differ from the same window of a full render.
    pub not_window_invariant: Vec<Finding>,
    /// Statements that write files.
    pub writes_files: Vec<Finding>,
    /// `#include`s whose file name is computed or was not found (not followed).
    pub unresolved_includes: Vec<Finding>,
    /// Findings left out because they are in the body of a macro that cannot run, or (features,
    /// not directives) in a declaration the scene never uses.
    #[serde(default)]
    pub unreached: Vec<Finding>,
}

impl Finding {
    /// This finding, left out for `why`.
    pub(super) fn with(self, why: &str) -> Finding {
        Finding {
            what: format!("{} {why}", self.what),
            place: self.place,
        }
    }
}
