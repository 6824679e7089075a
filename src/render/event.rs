//! What a run tells its reporters: the events it emits as it goes and the summary at its end. The
//! run never prints; `report` turns these into text and JSON.
//!
//! Must not: hold anything but plain values.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::plan::Mode;
use crate::plan::{PhaseKind, PlanNote, Task};
use crate::run::Event;

/// What happened, for the reporters.
#[derive(Debug)]
pub enum RenderEvent<'a> {
    Planned {
        phase: PhaseKind,
        mode: Mode,
        frames: usize,
        tasks: &'a [Task],
        jobs: usize,
        notes: &'a [PlanNote],
    },
    /// `auto`'s choice, made mid-estimate: the mode the frames left are rendered in.
    Chosen {
        mode: Mode,
        frames: usize,
        jobs: usize,
        notes: &'a [PlanNote],
    },
    Skipped {
        frame: i64,
        path: &'a Path,
        /// Kept because the manifest recorded this file (`--resume`), not only because it
        /// exists (`+C`).
        recorded: bool,
    },
    Pool(&'a Event),
    FrameWritten {
        frame: Option<i64>,
        path: Option<&'a Path>,
    },
    /// `#debug` text of one or more frames, once each, in frame order.
    Debug {
        text: &'a str,
    },
    /// A warning POV-Ray gave, the first time it gave it.
    Warning {
        text: &'a str,
    },
    /// Something pipov did that the user should know of (clean-up after a killed run).
    Note {
        text: &'a str,
    },
    /// What an incremental run measured.
    Incremental {
        stats: &'a IncrementalStats,
    },
    /// A frame written earlier in the run was put back as it was before the run (the run
    /// failed at or before it).
    RolledBack {
        frame: Option<i64>,
    },
    /// A plan note on the whole run (not one phase's plan), reported with the plans' notes.
    RunNote {
        note: &'a PlanNote,
    },
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RenderSummary {
    pub frames_written: usize,
    pub tasks: usize,
    pub jobs: usize,
    pub seconds: f64,
}

/// What the incremental run measured (marked against truly changed).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct IncrementalStats {
    /// The marking strategy (`--marks`).
    pub marks: crate::plan::marks::Marks,
    pub frames: usize,
    pub pixels_per_frame: u64,
    /// Pixels marked for re-rendering, over all frames.
    pub marked_pixels: u64,
    /// Pixels that truly differ from the reference frame, over all frames.
    pub changed_pixels: u64,
    /// 32x32 blocks that truly differ from the reference, over all frames.
    pub changed_blocks: u64,
    /// Pixels re-rendered (the windows' area), over all frames.
    pub rendered_pixels: u64,
    pub blocks_per_frame: u64,
    /// Seconds per phase.
    pub phase_seconds: BTreeMap<String, f64>,
}
