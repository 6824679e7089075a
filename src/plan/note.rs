//! What a planner tells the user about its plan, and the reach probe it asked for.

use serde::{Deserialize, Serialize};

/// Why a plan renders some frames differently from the default; shown to the user and reported.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum PlanNote {
    /// The scene writes files: its frames render in order in one POV-Ray run.
    InOrder { why: String },
    /// Frames are rendered whole (no split windows), and why.
    WholeFrames { why: String },
    /// Frames are rendered completely, not incrementally, and why.
    NotIncremental { why: String },
    /// `--mode auto` chose incremental rendering, and why.
    Auto { why: String },
    /// The incremental mode marks with an approximate strategy (`--marks`): its frames may
    /// differ from stock's, and `why`, what the strategy may miss.
    Approximate {
        marks: super::marks::Marks,
        why: String,
    },
    /// Which samples the exact marks' probes trace in this scene, and why
    /// (docs/INCREMENTAL.md, "Cheap probes, exact under antialiasing").
    Probes { why: String },
    /// Which paths the exact marks follow in this scene (the shadow-volume model or the
    /// probes of every path), and why (docs/INCREMENTAL.md, "The shadow-volume model").
    Paths { why: String },
    /// Fewer POV-Ray processes run at once than asked, and why (the machine's memory, `/tmp`).
    FewerWorkers { why: String },
    /// The reach probe asked POV-Ray whether statements that would render the frames in order
    /// run in any frame (docs/DESIGN.md, "Asking POV-Ray").
    Reach {
        /// The answer and what the run does with it, in a line.
        why: String,
        /// Each statement asked about, and the frames it was reached in.
        asked: Vec<ReachAsked>,
        /// None of them runs in any frame (and the probe ended well): rendered as if they were
        /// absent.
        none_ran: bool,
        /// The probe's wall time, milliseconds.
        millis: u64,
    },
}

/// One statement the reach probe asked about.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ReachAsked {
    /// The statement and its place.
    pub statement: String,
    /// The frames POV-Ray reached it in (0 for a still); empty: never, or the probe failed.
    pub ran_in: Vec<i64>,
}
