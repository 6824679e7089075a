//! Tasks as every planner hands them out: frame ranges, row windows, their ids and weights.

use serde::{Deserialize, Serialize};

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
