//! Pure planning: the tasks for each mode, as plain serde values (a render farm or an MPI transport
//! carries the same values). Knows nothing of processes; unit-tested without POV-Ray.

mod animation;
pub mod auto;
mod complete;
pub mod cost;
mod cover;
mod error;
pub mod incremental_planner;
pub mod incremental_tasks;
pub mod marks;
mod mode;
mod note;
pub mod phases;
mod planner;
pub mod probes;
mod single;
pub mod supersampling;
mod task;

pub use animation::Animation;
pub use complete::{CompletePlan, PlanInput, plan_complete, split_rows};
pub use cost::{CostModel, Rate, Took, core_seconds};
pub use cover::cover;
pub use error::PassError;
pub use mode::Mode;
pub use note::{PlanNote, ReachAsked};
pub use phases::PhaseKind;
pub use planner::Planner;
pub use single::{plan_rows, plan_single};
pub use task::{FrameRange, Task, TaskIds, Window, list, split_evenly};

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
