//! Incremental planning, pure: the tasks of each phase of incremental rendering (the extents
//! pass, the reference frame's row windows, the window runs; the probes' are in
//! [`super::probes`]), and the rectangles that cover a frame's marked render blocks (one
//! POV-Ray run each), on the block grid, clipped to the render window. Takes measurements
//! (leaves, times) as plain values; never runs POV-Ray nor reads an image
//! (docs/INCREMENTAL.md).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::cost::CostModel;
use super::probes::Leaf;
use super::{FrameRange, PlanNote, Task, Window, list, split_evenly};

/// `windows` (on the block grid, disjoint) with pairs merged into their bounding rectangle
/// where the pixels it adds cost less than the runs' frames it saves (`more_pixels_pay`, per
/// window merged away); a merge whose rectangle would overlap a window it does not hold is
/// not made (no pixel is rendered twice). The bounding rectangle of block-aligned windows is
/// block-aligned.
pub fn merge_windows(windows: &[Window], cost: &CostModel) -> Vec<Window> {
    let mut out = windows.to_vec();
    let bound = |a: &Window, b: &Window| Window {
        start_row: a.start_row.min(b.start_row),
        end_row: a.end_row.max(b.end_row),
        start_col: a.start_col.min(b.start_col),
        end_col: a.end_col.max(b.end_col),
    };
    let inside = |w: &Window, b: &Window| {
        b.start_row <= w.start_row
            && w.end_row <= b.end_row
            && b.start_col <= w.start_col
            && w.end_col <= b.end_col
    };
    let meets = |w: &Window, b: &Window| {
        w.start_row <= b.end_row
            && b.start_row <= w.end_row
            && w.start_col <= b.end_col
            && b.start_col <= w.end_col
    };
    loop {
        // The merge that adds the fewest pixels per window it saves, among those that pay.
        let mut best: Option<(f64, Window)> = None;
        for (i, a) in out.iter().enumerate() {
            for b in &out[i + 1..] {
                let m = bound(a, b);
                if out.iter().any(|w| meets(w, &m) && !inside(w, &m)) {
                    continue;
                }
                let held: Vec<&Window> = out.iter().filter(|w| inside(w, &m)).collect();
                let added = m.pixels() - held.iter().map(|w| w.pixels()).sum::<u64>();
                let saved = held.len() as u64 - 1;
                let per = added as f64 / saved as f64;
                if cost.more_pixels_pay(added.div_ceil(saved))
                    && best.as_ref().is_none_or(|(p, _)| per < *p)
                {
                    best = Some((per, m));
                }
            }
        }
        let Some((_, m)) = best else { return out };
        out.retain(|w| !inside(w, &m));
        out.push(m);
        out.sort_by_key(|w| (w.start_row, w.start_col));
    }
}

/// A pass task: the task, and the pass's own POV-Ray arguments (its scene file, its image
/// settings), appended to the worker's command line.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PassTask {
    pub task: Task,
    pub args: Vec<String>,
}

/// The extents pass over `frames`: a 1x1 render per frame of the scene `extents_main`, in one
/// run per worker (`jobs` runs at most).
pub fn extents_tasks(
    frames: &[i64],
    jobs: usize,
    extents_main: &Path,
    id: &mut dyn FnMut() -> usize,
) -> Vec<PassTask> {
    let chunk = frames.len().div_ceil(jobs.max(1)).max(1);
    frames
        .chunks(chunk)
        .map(|c| {
            let task = Task {
                id: id(),
                frames: Some(FrameRange {
                    first: c[0],
                    last: *c.last().expect("chunks are not empty"),
                }),
                window: None,
                weight: c.len() as u64,
            };
            let args = [
                &format!("+I{}", extents_main.display()),
                "+W1",
                "+H1",
                "-A",
                "+SR1",
                "+ER1",
                "+SC1",
                "+EC1",
            ];
            PassTask {
                task,
                args: args.iter().map(|s| s.to_string()).collect(),
            }
        })
        .collect()
}

/// The reference frame (`frame`, the static scene) in single-image mode: a row window per
/// core, on the block grid.
pub fn reference_tasks(
    window: Window,
    block: u32,
    cores: usize,
    frame: i64,
    id: &mut dyn FnMut() -> usize,
) -> Vec<Task> {
    let rows = window.end_row + 1 - window.start_row;
    super::plan_rows(window, block, cores, rows / cores as u32)
        .into_iter()
        .map(|w| Task {
            id: id(),
            frames: Some(FrameRange {
                first: frame,
                last: frame,
            }),
            window: Some(w),
            weight: w.pixels(),
        })
        .collect()
}

/// The first phase's hand-out order: the extents runs and the reference windows, together,
/// in reverse (the reference windows first).
pub fn first_phase_order(extents: &[PassTask], reference: &[Task]) -> Vec<Task> {
    let tasks: Vec<&Task> = extents.iter().map(|p| &p.task).chain(reference).collect();
    tasks.into_iter().rev().cloned().collect()
}

/// The frames rendered incrementally (those whose cameras and lights, `view`, are the first
/// frame's), those rendered completely, and the note that names the latter.
pub fn split_by_view<V: PartialEq>(
    frames: &[i64],
    view: impl Fn(i64) -> V,
) -> (Vec<i64>, Vec<i64>, Option<PlanNote>) {
    let Some(&first) = frames.first() else {
        return (Vec::new(), Vec::new(), None);
    };
    let reference = view(first);
    let (incremental, whole): (Vec<i64>, Vec<i64>) =
        frames.iter().partition(|&&f| view(f) == reference);
    let note = (!whole.is_empty()).then(|| PlanNote::NotIncremental {
        why: format!(
            "frames {} rendered completely: their camera or lights differ from frame {first}'s",
            list(&whole)
        ),
    });
    (incremental, whole, note)
}

/// The last phase's tasks, and what they render.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct WindowPlan {
    /// In hand-out order: the longest estimated first.
    pub tasks: Vec<Task>,
    /// Pixels marked, over all frames.
    pub marked_pixels: u64,
    /// Pixels of the windows, over all frames.
    pub rendered_pixels: u64,
}

/// The window runs of every leaf, and the frames rendered `whole` (one task each). The frames
/// of a leaf share their marks: one POV-Ray run renders a window in a run of them (`+SFn
/// +EFm`), paying start-up once; a run never spans a frame of `frames` it does not hold (a
/// run renders every frame from its first to its last). Runs are cut so that none holds more
/// than a share of the estimated work that keeps every one of `jobs` workers busy to the end.
pub fn window_tasks(
    leaves: &[Leaf],
    frames: &[i64],
    whole: &[i64],
    window: Window,
    cost: &CostModel,
    jobs: usize,
    id: &mut dyn FnMut() -> usize,
) -> WindowPlan {
    let estimate = |frames: usize, px: u64| cost.window_seconds(frames, px);
    let merged: Vec<Vec<Window>> = (leaves.iter())
        .map(|leaf| merge_windows(&leaf.windows, cost))
        .collect();
    let total: f64 = leaves
        .iter()
        .zip(&merged)
        .map(|(leaf, windows)| {
            (windows.iter())
                .map(|r| estimate(leaf.frames.len(), r.pixels()))
                .sum::<f64>()
        })
        .sum::<f64>()
        + estimate(whole.len(), window.pixels());
    let share = total / (2 * jobs) as f64;
    let mut tasks = Vec::new();
    // The estimated time of each task, to start the longest first.
    let mut order_by: Vec<f64> = Vec::new();
    let (mut marked_pixels, mut rendered_pixels) = (0, 0);
    for (leaf, windows) in leaves.iter().zip(&merged) {
        let n = leaf.frames.len() as u64;
        marked_pixels += leaf.marks.count() * n;
        for r in windows {
            rendered_pixels += r.pixels() * n;
            for run in contiguous(&leaf.frames, frames).into_iter().flat_map(|c| {
                let parts = if share > 0.0 {
                    (estimate(c.len(), r.pixels()) / share).ceil() as usize
                } else {
                    1
                };
                split_evenly(c, parts)
            }) {
                tasks.push(Task {
                    id: id(),
                    frames: Some(FrameRange {
                        first: run[0],
                        last: run[run.len() - 1],
                    }),
                    window: Some(*r),
                    weight: r.pixels() * run.len() as u64,
                });
                order_by.push(estimate(run.len(), r.pixels()));
            }
        }
    }
    for &f in whole {
        tasks.push(Task {
            id: id(),
            frames: Some(FrameRange { first: f, last: f }),
            window: None,
            weight: window.pixels(),
        });
        order_by.push(estimate(1, window.pixels()));
    }
    let mut order: Vec<usize> = (0..tasks.len()).collect();
    order.sort_by(|&a, &b| order_by[b].total_cmp(&order_by[a]));
    WindowPlan {
        tasks: order.iter().map(|&i| tasks[i].clone()).collect(),
        marked_pixels,
        rendered_pixels,
    }
}

/// `seg` cut where it skips a frame of `frames` (a run of a POV-Ray process renders every frame
/// from its first to its last).
pub fn contiguous<'a>(seg: &'a [i64], frames: &[i64]) -> Vec<&'a [i64]> {
    let pos = |f: &i64| frames.iter().position(|g| g == f);
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=seg.len() {
        let breaks = i == seg.len() || pos(&seg[i]) != pos(&seg[i - 1]).map(|p| p + 1);
        if breaks {
            out.push(&seg[start..i]);
            start = i;
        }
    }
    out
}

/// The arguments of a render of the static scene's samples (`antialiased`: with the user's
/// antialiasing, else without): 16 bits per channel, linear, RGB.
pub(super) fn sample_args(static_main: &std::path::Path, antialiased: bool) -> Vec<String> {
    let mut args = vec![
        format!("+I{}", static_main.display()),
        "+FN16".to_string(),
        "File_Gamma=1.0".to_string(),
        "Grayscale_Output=off".to_string(),
    ];
    if !antialiased {
        args.push("-A".into());
    }
    args
}

#[cfg(test)]
mod tests {
    use super::super::testing::{counter, image, measured};
    use super::*;
    use crate::image::BlockMask;
    use crate::image::Mask;
    use crate::plan::cover;

    fn win(start_col: u32, end_col: u32, start_row: u32, end_row: u32) -> Window {
        Window {
            start_row,
            end_row,
            start_col,
            end_col,
        }
    }

    /// A pixel costs 1e-5 core seconds, a frame of a run 0.28 s of wall time (0.07 of it
    /// the CPU's, at four processes a core): a window merged away pays for 7,000 pixels.
    fn priced() -> CostModel {
        let mut cost = CostModel::default();
        cost.final_px.add(1.0, 100_000);
        cost.frame_wall.add(2.8, 10);
        cost
    }

    #[test]
    fn a_staircase_of_windows_merges_where_the_pixels_cost_less_than_the_runs() {
        // Two blocks of 32 rows, the lower a block wider: 1,024 pixels added, one window saved.
        let stairs = [win(1, 64, 1, 32), win(1, 96, 33, 64)];
        assert_eq!(merge_windows(&stairs, &priced()), [win(1, 96, 1, 64)]);
        // Far apart, the box between them costs more than a run's frame.
        let apart = [win(1, 32, 1, 32), win(289, 320, 289, 320)];
        assert_eq!(merge_windows(&apart, &priced()), apart);
        // A merge over a window it would not hold whole is not made.
        let across = [win(1, 32, 1, 32), win(33, 64, 33, 64), win(40, 200, 10, 20)];
        let merged = merge_windows(&across, &priced());
        assert!(!merged.contains(&win(1, 64, 1, 64)), "{merged:?}");
        // Nothing measured, nothing merged.
        assert_eq!(merge_windows(&stairs, &CostModel::default()), stairs);
    }

    fn mask(cols: u32, rows: u32, marked: &[(u32, u32)]) -> BlockMask {
        let mut cells = vec![false; (cols * rows) as usize];
        for &(c, r) in marked {
            cells[(r * cols + c) as usize] = true;
        }
        BlockMask {
            block: 32,
            columns: cols,
            rows,
            cells,
        }
    }

    #[test]
    fn covers_every_marked_block_exactly() {
        let whole = Window {
            start_row: 1,
            end_row: 100,
            start_col: 1,
            end_col: 90,
        };
        let m = mask(3, 4, &[(0, 0), (1, 0), (0, 1), (1, 1), (2, 3)]);
        let rects = cover(&m, whole);
        assert_eq!(
            rects,
            vec![
                Window {
                    start_row: 1,
                    end_row: 64,
                    start_col: 1,
                    end_col: 64
                },
                Window {
                    start_row: 97,
                    end_row: 100,
                    start_col: 65,
                    end_col: 90
                }
            ]
        );
        assert!(cover(&mask(3, 4, &[]), whole).is_empty());
    }

    #[test]
    fn clipped_to_the_render_window() {
        let w = Window {
            start_row: 10,
            end_row: 50,
            start_col: 5,
            end_col: 60,
        };
        let rects = cover(&mask(2, 2, &[(0, 0), (1, 0), (0, 1), (1, 1)]), w);
        assert_eq!(rects, vec![w]);
    }

    #[test]
    fn the_extents_pass_covers_every_frame_once() {
        let frames: Vec<i64> = (3..=12).collect();
        for jobs in [1, 3, 4, 10, 16] {
            let mut id = counter();
            let tasks = extents_tasks(&frames, jobs, Path::new("s/extents.pov"), &mut id);
            assert!(tasks.len() <= jobs);
            let covered: Vec<i64> = tasks
                .iter()
                .flat_map(|t| {
                    let r = t.task.frames.unwrap();
                    r.first..=r.last
                })
                .collect();
            assert_eq!(covered, frames, "{jobs} jobs");
            for (i, t) in tasks.iter().enumerate() {
                assert_eq!(t.task.id, i);
                let r = t.task.frames.unwrap();
                assert_eq!(t.task.weight, (r.last - r.first + 1) as u64);
                assert_eq!(t.args[0], "+Is/extents.pov");
                assert_eq!(
                    t.args[1..],
                    ["+W1", "+H1", "-A", "+SR1", "+ER1", "+SC1", "+EC1"]
                );
            }
        }
    }

    #[test]
    fn the_reference_is_row_windows_of_its_frame_handed_out_after_the_extents() {
        let w = image(100, 64);
        let mut id = counter();
        let extents = extents_tasks(&[1, 2, 3], 2, Path::new("e.pov"), &mut id);
        let reference = reference_tasks(w, 32, 2, 1, &mut id);
        let mut rows: Vec<(u32, u32)> = reference
            .iter()
            .map(|t| {
                assert_eq!(t.frames, Some(FrameRange { first: 1, last: 1 }));
                let r = t.window.unwrap();
                assert_eq!((r.start_col, r.end_col), (1, 64));
                assert_eq!(t.weight, r.pixels());
                assert!(
                    r.start_row == 1 || (r.start_row - 1) % 32 == 0,
                    "on the grid"
                );
                (r.start_row, r.end_row)
            })
            .collect();
        rows.sort();
        assert_eq!(rows.first().unwrap().0, 1);
        assert_eq!(rows.last().unwrap().1, 100);
        assert!(rows.windows(2).all(|p| p[1].0 == p[0].1 + 1), "{rows:?}");
        let order: Vec<usize> = first_phase_order(&extents, &reference)
            .iter()
            .map(|t| t.id)
            .collect();
        let n = extents.len() + reference.len();
        assert_eq!(order, (0..n).rev().collect::<Vec<_>>());
    }

    #[test]
    fn frames_whose_view_differs_from_the_first_are_rendered_whole() {
        let view = |f: i64| if (3..=5).contains(&f) { 'b' } else { 'a' };
        let (inc, whole, note) = split_by_view(&[1, 2, 3, 4, 5, 6], view);
        assert_eq!(inc, [1, 2, 6]);
        assert_eq!(whole, [3, 4, 5]);
        assert_eq!(
            note,
            Some(PlanNote::NotIncremental {
                why: "frames 3-5 rendered completely: their camera or lights differ from \
                      frame 1's"
                    .into()
            })
        );
        let (inc, whole, note) = split_by_view(&[1, 2], |_| 0);
        assert_eq!((inc, whole, note), (vec![1, 2], vec![], None));
    }

    #[test]
    fn window_runs_never_span_a_frame_rendered_elsewhere_and_go_longest_first() {
        let w = image(64, 64);
        let frames: Vec<i64> = (1..=10).collect();
        // Frames 4 and 5 rendered whole; the leaves hold 1-3, 6-10 and nothing marked in 9-10.
        let whole = [4, 5];
        let leaf = |frames: Vec<i64>, windows: Vec<Window>| Leaf {
            frames,
            marks: Mask::new(64, 64),
            windows,
        };
        let big = Window { end_row: 32, ..w };
        let small = Window {
            start_row: 49,
            start_col: 49,
            ..w
        };
        let leaves = [
            leaf(vec![1, 2, 3, 6, 7, 8], vec![big, small]),
            leaf(vec![9, 10], vec![]),
        ];
        let mut cost = measured(1.0);
        cost.frame_wall.add(1.0, 10);
        let mut id = counter();
        let plan = window_tasks(&leaves, &frames, &whole, w, &cost, 1, &mut id);
        assert_eq!(plan.rendered_pixels, 6 * (2048 + 256));
        let mut ids: Vec<usize> = plan.tasks.iter().map(|t| t.id).collect();
        ids.sort();
        assert_eq!(ids, (0..plan.tasks.len()).collect::<Vec<_>>());
        let estimate = |t: &Task| {
            let r = t.frames.unwrap();
            let px = t.window.map_or(w.pixels(), |w| w.pixels());
            cost.window_seconds((r.last - r.first + 1) as usize, px)
        };
        assert!(
            plan.tasks
                .windows(2)
                .all(|p| estimate(&p[0]) >= estimate(&p[1])),
            "longest first"
        );
        for t in &plan.tasks {
            let r = t.frames.unwrap();
            match t.window {
                None => assert!(r.first == r.last && whole.contains(&r.first)),
                Some(_) => assert!(
                    (r.first..=r.last).all(|f| !whole.contains(&f)),
                    "{r:?} spans a frame rendered whole"
                ),
            }
            assert_eq!(
                t.weight,
                t.window.map_or(w.pixels(), |w| w.pixels()) * (r.last - r.first + 1) as u64
            );
        }
        // Every frame of a leaf is rendered once in each of its windows.
        for win in [big, small] {
            let mut covered: Vec<i64> = plan
                .tasks
                .iter()
                .filter(|t| t.window == Some(win))
                .flat_map(|t| {
                    let r = t.frames.unwrap();
                    r.first..=r.last
                })
                .collect();
            covered.sort();
            assert_eq!(covered, [1, 2, 3, 6, 7, 8]);
        }
        // One worker, so a share is half the work: the big window's runs (3 frames of 2048
        // pixels of 7.9 s in all) are cut into halves of the share or less.
        let share = {
            let all: f64 = plan.tasks.iter().map(&estimate).sum();
            all / 2.0
        };
        assert!(plan.tasks.iter().all(|t| estimate(t) <= share + 1e-9));
    }

    #[test]
    fn runs_split_at_gaps() {
        let frames = [1, 2, 3, 4, 5, 6, 7];
        // Frames 3 and 4 are rendered completely elsewhere: a run may not span them.
        let seg = [1, 2, 5, 6];
        assert_eq!(contiguous(&seg, &frames), [&[1, 2][..], &[5, 6]]);
        assert_eq!(contiguous(&frames, &frames), [&frames[..]]);
        assert!(contiguous(&[], &frames).is_empty());
    }
}
