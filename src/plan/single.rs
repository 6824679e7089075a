//! Single-image mode (the paper's adaptive recursive subdivision): the first half of the rows in
//! equal chunks, one per worker, handed out at once; the second half becomes an agenda built by
//! recursion (its first half in equal chunks, its second half subdivided again) down to a
//! threshold. Every cut lies on the render-block grid, so each window is exact.

use super::complete::plan_in_order;
use super::{CompletePlan, PlanInput, PlanNote, Task, Window};

/// Single-image mode for every frame (a still is one frame): each frame's rows by
/// [`plan_rows`] down to `min_rows`, frame after frame.
pub fn plan_single(input: &PlanInput, min_rows: u32) -> CompletePlan {
    if let Some(plan) = plan_in_order(input) {
        return plan;
    }
    let mut notes = Vec::new();
    let workers = input.workers.max(1);
    let windows: Vec<Option<Window>> = match &input.split {
        Ok(()) => plan_rows(input.window, input.block_size, workers, min_rows)
            .into_iter()
            .map(Some)
            .collect(),
        Err(why) => {
            notes.push(PlanNote::WholeFrames { why: why.clone() });
            vec![None]
        }
    };
    let frames = input.frame_ranges();
    let mut tasks = Vec::new();
    for frames in frames {
        for w in &windows {
            tasks.push(Task {
                id: tasks.len(),
                frames,
                window: *w,
                weight: w.map_or(input.window.pixels(), |w| w.pixels()),
            });
        }
    }
    CompletePlan { tasks, notes }
}

/// Row windows covering `window`, in hand-out order (largest first).
///
/// `workers` chunks per level; recursion stops when a level's chunks would be smaller than
/// `min_rows` (rounded up to whole blocks), and the rest is cut into chunks of about that size.
pub fn plan_rows(window: Window, block_size: u32, workers: usize, min_rows: u32) -> Vec<Window> {
    let block = block_size.max(1);
    let workers = workers.max(1) as u32;
    let min_blocks = min_rows.div_ceil(block).max(1);
    // Work in block rows: grid lines are at multiples of `block` counted from the image's row 1.
    let first_line = (window.start_row - 1) / block; // block index holding the first row
    let last_line = (window.end_row - 1) / block; // block index holding the last row
    let blocks = last_line - first_line + 1;
    let row_of = |b: u32| -> u32 {
        // First row (1-based) of block index b, clamped to the window.
        (b * block + 1).max(window.start_row)
    };
    let window_of = |b0: u32, b1: u32| Window {
        start_row: row_of(first_line + b0),
        end_row: ((first_line + b1) * block).min(window.end_row),
        ..window
    };
    let mut out = Vec::new();
    let mut start = 0u32; // block offset of the part still to plan
    let mut remaining = blocks;
    loop {
        // Each level: half of what is left, one chunk per worker.
        let half = remaining.div_ceil(2);
        let chunk = half / workers;
        if chunk < min_blocks || remaining <= min_blocks {
            // Below the threshold: the rest in chunks of min_blocks.
            let mut b = start;
            while b < start + remaining {
                let e = (b + min_blocks).min(start + remaining);
                out.push(window_of(b, e));
                b = e;
            }
            break;
        }
        // `workers` chunks of equal size (the first few one block larger when it does not divide).
        let extra = half - chunk * workers;
        let mut b = start;
        for i in 0..workers {
            let size = chunk + u32::from(i < extra);
            out.push(window_of(b, b + size));
            b += size;
        }
        start += half;
        remaining -= half;
        if remaining == 0 {
            break;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(h: u32) -> Window {
        Window {
            start_row: 1,
            end_row: h,
            start_col: 1,
            end_col: 100,
        }
    }

    fn check_cover(w: Window, parts: &[Window], block: u32) {
        let mut sorted = parts.to_vec();
        sorted.sort_by_key(|p| p.start_row);
        assert_eq!(sorted[0].start_row, w.start_row);
        assert_eq!(sorted.last().unwrap().end_row, w.end_row);
        for p in sorted.windows(2) {
            assert_eq!(p[1].start_row, p[0].end_row + 1, "no gap, no overlap");
            assert_eq!(p[0].end_row % block, 0, "cuts on the grid");
        }
    }

    #[test]
    fn the_papers_scheme_for_three_workers() {
        // 48 blocks of 8 rows: level 1 = 24 blocks in 3 chunks of 8; level 2 = 12 in 3 of 4;
        // level 3 = 6 in 3 of 2; then the last 6 blocks in chunks of the 2-block threshold.
        let parts = plan_rows(rows(384), 8, 3, 16);
        let sizes: Vec<u32> = parts
            .iter()
            .map(|p| (p.end_row - p.start_row + 1) / 8)
            .collect();
        assert_eq!(sizes, [8, 8, 8, 4, 4, 4, 2, 2, 2, 2, 2, 2]);
        check_cover(rows(384), &parts, 8);
        assert!(sizes.windows(2).all(|s| s[0] >= s[1]), "largest first");
    }

    #[test]
    fn single_mode_plans_each_frame_and_falls_back_to_whole_frames() {
        let mut input = PlanInput {
            frames: vec![],
            window: rows(600),
            block_size: 32,
            workers: 2,
            split: Ok(()),
            in_order: None,
        };
        let plan = plan_single(&input, 64);
        assert!(plan.tasks.len() > 2);
        assert!(plan.tasks.iter().all(|t| t.frames.is_none()));
        check_cover(
            rows(600),
            &plan
                .tasks
                .iter()
                .map(|t| t.window.unwrap())
                .collect::<Vec<_>>(),
            32,
        );
        input.frames = vec![1, 2];
        let n = plan_single(&input, 64).tasks.len();
        assert_eq!(n, 2 * plan.tasks.len());
        input.split = Err("radiosity".into());
        let plan = plan_single(&input, 64);
        assert_eq!(plan.tasks.len(), 2);
        assert!(plan.tasks.iter().all(|t| t.window.is_none()));
    }

    #[test]
    fn ragged_edges_and_windows() {
        let w = Window {
            start_row: 10,
            end_row: 300,
            start_col: 5,
            end_col: 60,
        };
        let parts = plan_rows(w, 32, 4, 32);
        check_cover(w, &parts, 32);
        assert!(parts.iter().all(|p| p.start_col == 5 && p.end_col == 60));
        let small = plan_rows(rows(20), 32, 4, 32);
        assert_eq!(small, vec![rows(20)]);
    }
}
