//! Pure planning: the tasks for each mode, as plain serde values (a render farm or an MPI transport
//! carries the same values). Knows nothing of processes; unit-tested without POV-Ray.

pub mod auto;
mod complete;
pub mod cost;
mod error;
pub mod incremental;
pub mod incremental_planner;
pub mod marks;
mod mode;
pub mod phases;
pub mod probes;
mod single;
pub mod supersampling;

use serde::{Deserialize, Serialize};

pub use complete::{CompletePlan, PlanInput, plan_complete, split_rows};
pub use cost::{CostModel, Rate, Took, core_seconds};
pub use error::PassError;
pub use incremental::cover;
pub use mode::Mode;
pub use single::{plan_rows, plan_single};

/// A run of frames rendered by one POV-Ray process (`+SF{first} +EF{last}`); a still has none.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct FrameRange {
    pub first: i64,
    pub last: i64,
}

/// A window of rows and columns, 1-based and inclusive, as passed to POV-Ray (`+SR +ER +SC +EC`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Window {
    pub start_row: u32,
    pub end_row: u32,
    pub start_col: u32,
    pub end_col: u32,
}

impl Window {
    pub fn pixels(&self) -> u64 {
        u64::from(self.end_row + 1 - self.start_row) * u64::from(self.end_col + 1 - self.start_col)
    }
}

/// One unit of work for one POV-Ray worker.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Task {
    /// Unique over the run's phases (a plan numbers its tasks from 0; [`TaskIds::renumber`]
    /// moves them after the phases before it).
    pub id: usize,
    /// The frames this run renders; None for a still.
    pub frames: Option<FrameRange>,
    /// The window it renders; the user's whole render window when None.
    pub window: Option<Window>,
    /// Relative cost used to hand out the largest tasks first (pixels x frames).
    pub weight: u64,
}

/// Hands out task ids, unique over every phase of one run (the reach probe, `auto`'s estimate,
/// the incremental passes, complete rendering): the progress display and the report key tasks
/// by id.
#[derive(Debug, Default)]
pub struct TaskIds {
    next: usize,
}

impl TaskIds {
    /// The next unused id.
    pub fn next_id(&mut self) -> usize {
        self.next += 1;
        self.next - 1
    }

    /// How many ids were handed out.
    pub fn used(&self) -> usize {
        self.next
    }

    /// Give `tasks` (a plan's, numbered from 0 in order) the next ids, in their order.
    pub fn renumber(&mut self, tasks: &mut [Task]) {
        for t in tasks {
            t.id = self.next_id();
        }
    }
}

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
    Approximate { marks: marks::Marks, why: String },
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

/// `items` cut into `parts` consecutive runs of nearly equal length.
pub fn split_evenly<T>(items: &[T], parts: usize) -> Vec<&[T]> {
    let parts = parts.clamp(1, items.len().max(1));
    let mut out = Vec::with_capacity(parts);
    let mut start = 0;
    for k in 0..parts {
        let end = (items.len() * (k + 1)) / parts;
        if end > start {
            out.push(&items[start..end]);
        }
        start = end;
    }
    out
}

/// Frame numbers as runs: "1-3, 7".
pub fn list(frames: &[i64]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < frames.len() {
        let mut j = i;
        while j + 1 < frames.len() && frames[j + 1] == frames[j] + 1 {
            j += 1;
        }
        out.push(if i == j {
            frames[i].to_string()
        } else {
            format!("{}-{}", frames[i], frames[j])
        });
        i = j + 1;
    }
    out.join(", ")
}

/// Helpers for the planners' unit tests.
#[cfg(test)]
mod testing {
    use std::path::PathBuf;

    use super::Window;
    use super::cost::CostModel;
    use super::phases::Animation;
    use crate::passes::{Extents, FrameExtents};
    use crate::scene::Aabb;

    pub fn counter() -> impl FnMut() -> usize {
        let mut next = 0;
        move || {
            next += 1;
            next - 1
        }
    }

    pub fn image(rows: u32, cols: u32) -> Window {
        Window {
            start_row: 1,
            end_row: rows,
            start_col: 1,
            end_col: cols,
        }
    }

    /// `frames` of `window`: 32-pixel blocks, 2 cores, 6 workers (8 for the passes), with
    /// antialiasing, the extents scene at `/s/extents/main.pov`.
    pub fn animation(frames: &[i64], window: Window) -> Animation {
        Animation {
            frames: frames.to_vec(),
            window,
            block_size: 32,
            cores: 2,
            jobs: 6,
            pass_jobs: 8,
            antialias: true,
            extents_main: PathBuf::from("/s/extents/main.pov"),
            spread: None,
        }
    }

    /// Every frame with one box from `min` to 1 on each axis, and the views of frame `f` from
    /// `view(f)`.
    pub fn extents(frames: &[i64], view: impl Fn(i64) -> usize, min: f64) -> Extents {
        frames
            .iter()
            .map(|&f| {
                let b = Aabb {
                    min: [min; 3],
                    max: [1.0; 3],
                };
                let e = FrameExtents {
                    boxes: vec![(0, b)],
                    views: vec![view(f)],
                    debug: format!("frame {f}\n"),
                };
                (f, e)
            })
            .collect()
    }

    /// A cost model where a probe costs `probe` final renders (per pixel).
    pub fn measured(probe: f64) -> CostModel {
        let mut cost = CostModel::default();
        cost.final_px.add(1.0, 1000);
        cost.probe_px.add(probe, 1000);
        cost
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_continue_over_phases() {
        let mut ids = TaskIds::default();
        let first: Vec<usize> = (0..3).map(|_| ids.next_id()).collect();
        let task = |id| Task {
            id,
            frames: None,
            window: None,
            weight: 1,
        };
        let mut plan: Vec<Task> = (0..4).map(task).collect();
        ids.renumber(&mut plan);
        assert_eq!(first, [0, 1, 2]);
        assert_eq!(plan.iter().map(|t| t.id).collect::<Vec<_>>(), [3, 4, 5, 6]);
        assert_eq!(ids.used(), 7);
        assert_eq!(ids.next_id(), 7);
    }

    #[test]
    fn runs_split_evenly() {
        let frames = [1, 2, 3, 4, 5, 6, 7];
        assert_eq!(split_evenly(&frames, 3), [&[1, 2][..], &[3, 4], &[5, 6, 7]]);
        assert_eq!(split_evenly(&frames, 10).len(), 7);
        assert_eq!(split_evenly(&frames, 0), [&frames[..]]);
        assert!(split_evenly::<i64>(&[], 3).is_empty());
    }

    #[test]
    fn frames_are_listed_as_runs() {
        assert_eq!(list(&[1, 2, 3, 7]), "1-3, 7");
        assert_eq!(list(&[-1, 0, 2, 4, 5]), "-1-0, 2, 4-5");
        assert_eq!(list(&[]), "");
    }
}
