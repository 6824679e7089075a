//! The paper's modes, as the user names them (`--mode`): which planner a job gets.

use serde::{Deserialize, Serialize};

/// The mode a run is asked for; `Auto` decides between the others per scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mode {
    /// The best mode for the scene: single-image mode for a still, incremental rendering for
    /// animations (complete where the scene does not allow it).
    Auto,
    /// The paper's complete-animation mode.
    Complete,
    /// The paper's single-image mode (adaptive recursive subdivision), frame after frame.
    Single,
    /// Incremental rendering where the scene allows it (the rest completely, with the reason).
    Incremental,
}
