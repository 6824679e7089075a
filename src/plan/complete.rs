//! Complete-animation mode (the paper's): one task per frame, the last `w` frames as `2w` half-frame
//! tasks split on the render-block grid, largest tasks first.

use serde::{Deserialize, Serialize};

use super::{FrameRange, PlanNote, Task, Window};

/// What the complete-mode planner needs to know, already decided by the caller.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PlanInput {
    /// Frame numbers to render, in order; empty for a still.
    pub frames: Vec<i64>,
    /// The render window of every frame (the whole image unless the user gave one).
    pub window: Window,
    /// `Render_Block_Size`: split rows must lie on this grid, counted from the image's first row.
    pub block_size: u32,
    /// Number of workers `w`.
    pub workers: usize,
    /// Whether frames may be split into windows (window-invariant scene, compositable format).
    pub split: Result<(), String>,
    /// Whether frames must be rendered in order in one run (scene side effects), and why.
    pub in_order: Option<String>,
}

impl PlanInput {
    /// One `+SFn +EFn` range per frame; a single None for a still.
    pub fn frame_ranges(&self) -> Vec<Option<FrameRange>> {
        if self.frames.is_empty() {
            vec![None]
        } else {
            self.frames
                .iter()
                .map(|&f| Some(FrameRange { first: f, last: f }))
                .collect()
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CompletePlan {
    /// Tasks in hand-out order (largest first).
    pub tasks: Vec<Task>,
    pub notes: Vec<PlanNote>,
}

/// The plan for a scene with side effects: every frame in order in one POV-Ray run.
pub(super) fn plan_in_order(input: &PlanInput) -> Option<CompletePlan> {
    let why = input.in_order.as_ref()?;
    let mut notes = Vec::new();
    let full = input.window.pixels();
    {
        notes.push(PlanNote::InOrder { why: why.clone() });
        let frames = match (input.frames.first(), input.frames.last()) {
            (Some(&first), Some(&last)) => Some(FrameRange { first, last }),
            _ => None,
        };
        let weight = full * input.frames.len().max(1) as u64;
        let tasks = vec![Task {
            id: 0,
            frames,
            window: None,
            weight,
        }];
        Some(CompletePlan { tasks, notes })
    }
}

pub fn plan_complete(input: &PlanInput) -> CompletePlan {
    if let Some(plan) = plan_in_order(input) {
        return plan;
    }
    let mut notes = Vec::new();
    let full = input.window.pixels();
    if let Err(why) = &input.split {
        notes.push(PlanNote::WholeFrames { why: why.clone() });
    }
    let ranges = input.frame_ranges();
    let halves = if input.split.is_ok() {
        split_rows(input.window, input.block_size)
    } else {
        None
    };
    let split_from = match halves {
        Some(_) => ranges.len().saturating_sub(input.workers.max(1)),
        None => ranges.len(),
    };
    let mut tasks = Vec::new();
    for range in &ranges[..split_from] {
        tasks.push(Task {
            id: tasks.len(),
            frames: *range,
            window: None,
            weight: full,
        });
    }
    if let Some((top, bottom)) = halves {
        // Both halves of a frame before the next frame's, so that frames complete in order.
        for range in &ranges[split_from..] {
            for half in [top, bottom] {
                tasks.push(Task {
                    id: tasks.len(),
                    frames: *range,
                    window: Some(half),
                    weight: half.pixels(),
                });
            }
        }
    }
    // Largest first; a stable sort keeps frame order among equals.
    tasks.sort_by_key(|t| std::cmp::Reverse(t.weight));
    for (id, task) in tasks.iter_mut().enumerate() {
        task.id = id;
    }
    CompletePlan { tasks, notes }
}

/// Split a window into a top and a bottom half at a row on the block grid (counted from row 1 of
/// the image), as near the middle as the grid allows; None when no grid line falls inside.
pub fn split_rows(window: Window, block_size: u32) -> Option<(Window, Window)> {
    let block = block_size.max(1);
    let rows = window.end_row + 1 - window.start_row;
    let middle = window.start_row - 1 + rows / 2; // 0-based index of the first row of the bottom half
    // The grid lines strictly inside the window (0-based row indices that are multiples of block).
    let first_line = (window.start_row - 1) / block * block + block;
    let last_line = (window.end_row - 1) / block * block;
    if first_line > last_line || first_line >= window.end_row {
        return None;
    }
    let below = (middle / block * block).clamp(first_line, last_line);
    let above = (middle.div_ceil(block) * block).clamp(first_line, last_line);
    let cut = if middle - below.min(middle) <= above.saturating_sub(middle) {
        below
    } else {
        above
    };
    // A cut after row 1 would need `+ER1`, which POV-Ray reads as "the last row".
    if cut < window.start_row || cut < 2 || cut >= window.end_row {
        return None;
    }
    let top = Window {
        end_row: cut,
        ..window
    };
    let bottom = Window {
        start_row: cut + 1,
        ..window
    };
    Some((top, bottom))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn whole(width: u32, height: u32) -> Window {
        Window {
            start_row: 1,
            end_row: height,
            start_col: 1,
            end_col: width,
        }
    }

    fn input(frames: usize, workers: usize) -> PlanInput {
        PlanInput {
            frames: (1..=frames as i64).collect(),
            window: whole(64, 48),
            block_size: 32,
            workers,
            split: Ok(()),
            in_order: None,
        }
    }

    #[test]
    fn last_w_frames_become_2w_halves() {
        let plan = plan_complete(&input(10, 3));
        assert_eq!(plan.tasks.len(), 7 + 6);
        let whole_frames: Vec<i64> = plan.tasks[..7]
            .iter()
            .map(|t| t.frames.unwrap().first)
            .collect();
        assert_eq!(whole_frames, (1..=7).collect::<Vec<_>>());
        let mut halves: Vec<(i64, u32, u32)> = plan.tasks[7..]
            .iter()
            .map(|t| {
                let w = t.window.unwrap();
                (t.frames.unwrap().first, w.start_row, w.end_row)
            })
            .collect();
        halves.sort();
        let expected: Vec<(i64, u32, u32)> =
            (8..=10).flat_map(|f| [(f, 1, 32), (f, 33, 48)]).collect();
        assert_eq!(halves, expected);
        assert!(plan.tasks.windows(2).all(|p| p[0].weight >= p[1].weight));
        assert!(plan.tasks.iter().enumerate().all(|(i, t)| t.id == i));
    }

    #[test]
    fn fewer_frames_than_workers_are_all_halved() {
        let plan = plan_complete(&input(2, 4));
        assert_eq!(plan.tasks.len(), 4);
        assert!(plan.tasks.iter().all(|t| t.window.is_some()));
    }

    #[test]
    fn no_split_renders_whole_frames_and_says_why() {
        let mut i = input(5, 2);
        i.split = Err("radiosity".into());
        let plan = plan_complete(&i);
        assert_eq!(plan.tasks.len(), 5);
        assert!(plan.tasks.iter().all(|t| t.window.is_none()));
        assert_eq!(
            plan.notes,
            vec![PlanNote::WholeFrames {
                why: "radiosity".into()
            }]
        );
    }

    #[test]
    fn side_effects_give_one_in_order_task() {
        let mut i = input(5, 2);
        i.in_order = Some("writes a file".into());
        let plan = plan_complete(&i);
        assert_eq!(plan.tasks.len(), 1);
        assert_eq!(plan.tasks[0].frames, Some(FrameRange { first: 1, last: 5 }));
    }

    #[test]
    fn a_still_is_one_task_or_two_halves() {
        let mut i = input(0, 1);
        assert_eq!(plan_complete(&i).tasks.len(), 2);
        i.split = Err("jpeg".into());
        let plan = plan_complete(&i);
        assert_eq!(plan.tasks.len(), 1);
        assert_eq!(plan.tasks[0].frames, None);
    }

    #[test]
    fn halves_lie_on_the_block_grid() {
        // 100 rows with block 32: the middle (50) is nearest the line at 64? no: 32 is 18 away,
        // 64 is 14 away, so the cut is after row 64.
        let (top, bottom) = split_rows(whole(10, 100), 32).unwrap();
        assert_eq!((top.start_row, top.end_row), (1, 64));
        assert_eq!((bottom.start_row, bottom.end_row), (65, 100));
        // A window that starts off the grid still cuts on it.
        let w = Window {
            start_row: 20,
            end_row: 90,
            start_col: 1,
            end_col: 10,
        };
        let (top, bottom) = split_rows(w, 32).unwrap();
        assert_eq!(top.end_row % 32, 0);
        assert_eq!(bottom.start_row, top.end_row + 1);
        // No grid line inside: no split.
        assert_eq!(split_rows(whole(10, 32), 32), None);
        assert_eq!(split_rows(whole(10, 20), 32), None);
    }
}
