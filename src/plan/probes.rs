//! The probe hierarchy, pure: which frames are probed together in which windows, level by
//! level, and whether a node is halved, from its marks and the cost model
//! (docs/INCREMENTAL.md, "The passes" 4-6). Takes the probes' differences as masks; never runs
//! POV-Ray nor reads an image.

use serde::{Deserialize, Serialize};

use super::cost::CostModel;
use super::{FrameRange, Task, Window, cover};
use crate::image::Mask;

/// Which of a node's two probes a task renders.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Probe {
    /// Opaque black boxes, casting shadows (`dob-dark.inc`).
    Dark,
    /// Boxes far brighter than anything, casting no shadow (`dob-bright.inc`).
    Bright,
}

impl Probe {
    pub const BOTH: [Probe; 2] = [Probe::Dark, Probe::Bright];
}

/// A run of frames probed together, in the windows its parent marked.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ProbeNode {
    pub frames: Vec<i64>,
    pub windows: Vec<Window>,
    /// The area of the parent's windows (None for the root).
    pub parent_area: Option<u64>,
}

/// One probe render: a window of one of a node's probes.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ProbeTask {
    pub task: Task,
    /// The node's index in its level.
    pub node: usize,
    pub probe: Probe,
}

/// A leaf of the probe hierarchy: frames that share their marks, and the windows covering the
/// marked blocks.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Leaf {
    pub frames: Vec<i64>,
    pub marks: Mask,
    pub windows: Vec<Window>,
}

/// The probes, level by level. A node is a run of frames with the windows its parent marked
/// (the whole image for the root); its dark and bright probes render the boxes of all its
/// frames in those windows only: a child's boxes are some of its parent's, so what they can
/// influence lies inside what the parent's could. The cost model decides whether halving a
/// node pays; the first `forced` levels are halved whatever it says (`--probe-levels`).
#[derive(Debug, Clone)]
pub struct ProbeHierarchy {
    level: Vec<ProbeNode>,
    leaves: Vec<Leaf>,
    depth: usize,
    forced: usize,
    window: Window,
    block: u32,
}

impl ProbeHierarchy {
    /// The root: every frame of `frames` (none: nothing to probe), over the whole `window`.
    pub fn new(frames: Vec<i64>, window: Window, block: u32, forced: usize) -> ProbeHierarchy {
        let level = if frames.is_empty() {
            Vec::new()
        } else {
            vec![ProbeNode {
                frames,
                windows: vec![window],
                parent_area: None,
            }]
        };
        ProbeHierarchy {
            level,
            leaves: Vec::new(),
            depth: 0,
            forced,
            window,
            block,
        }
    }

    /// A hierarchy with nothing to probe and these leaves (marks found without probes).
    pub fn finished(leaves: Vec<Leaf>, window: Window, block: u32) -> ProbeHierarchy {
        ProbeHierarchy {
            leaves,
            ..ProbeHierarchy::new(Vec::new(), window, block, 0)
        }
    }

    /// The root probed only in `windows`: where a model of the scene says its dynamic objects
    /// can change pixels at all (before any level is probed).
    pub fn restrict_root(&mut self, windows: Vec<Window>) {
        assert_eq!(self.depth, 0, "the root, before it is probed");
        if let Some(root) = self.level.first_mut() {
            root.windows = windows;
        }
    }

    /// The nodes to probe next; empty when the hierarchy is complete.
    pub fn level(&self) -> &[ProbeNode] {
        &self.level
    }

    /// The current level's depth (0: the root).
    pub fn depth(&self) -> usize {
        self.depth
    }

    pub fn is_done(&self) -> bool {
        self.level.is_empty()
    }

    /// The current level's probe tasks, largest first: for each node that has boxes to probe
    /// (`probed[node]`), its dark then its bright probe in each of its windows, at `frame`
    /// (the static scene's; the boxes are in the probe's scene).
    pub fn tasks(
        &self,
        probed: &[bool],
        frame: i64,
        id: &mut dyn FnMut() -> usize,
    ) -> Vec<ProbeTask> {
        let mut tasks = Vec::new();
        for (node, n) in self.level.iter().enumerate() {
            if !probed.get(node).copied().unwrap_or(false) {
                continue;
            }
            for probe in Probe::BOTH {
                for w in &n.windows {
                    tasks.push(ProbeTask {
                        task: Task {
                            id: id(),
                            frames: Some(FrameRange {
                                first: frame,
                                last: frame,
                            }),
                            window: (*w != self.window).then_some(*w),
                            weight: w.pixels(),
                        },
                        node,
                        probe,
                    });
                }
            }
        }
        // Stable: equal weights keep their order.
        tasks.sort_by_key(|t| std::cmp::Reverse(t.task.weight));
        tasks
    }

    /// Take the current level's probe differences (per node, in order: the pixels where its
    /// dark and bright probes differ; empty for a node without boxes) and decide each node:
    /// its marks are the difference dilated by one pixel, covered by windows; it is halved
    /// (both halves probed in those windows) when forced or when the cost model says halving
    /// pays, and is a leaf otherwise. Each split's area ratio is fed back to `cost`.
    pub fn marked(&mut self, differences: Vec<Mask>, cost: &mut CostModel) {
        assert_eq!(differences.len(), self.level.len(), "one mask per node");
        let mut next = Vec::new();
        for (node, difference) in std::mem::take(&mut self.level).into_iter().zip(differences) {
            let marks = difference.dilate(1);
            let windows = cover(&marks.blocks(self.block), self.window);
            let area: u64 = windows.iter().map(Window::pixels).sum();
            if let Some(parent) = node.parent_area {
                cost.ratios.push(area as f64 / parent.max(1) as f64);
            }
            let forced = self.depth < self.forced && node.frames.len() >= 2 && area > 0;
            if forced || cost.split_pays(node.frames.len(), area) {
                let (a, b) = node.frames.split_at(node.frames.len() / 2);
                for half in [a, b] {
                    next.push(ProbeNode {
                        frames: half.to_vec(),
                        windows: windows.clone(),
                        parent_area: Some(area),
                    });
                }
            } else {
                self.leaves.push(Leaf {
                    frames: node.frames,
                    marks,
                    windows,
                });
            }
        }
        self.level = next;
        self.depth += 1;
    }

    /// The leaves, once [`is_done`](Self::is_done).
    pub fn into_leaves(self) -> Vec<Leaf> {
        self.leaves
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{counter, image, measured};
    use super::*;

    /// A 64x64 difference marking the `x` x `y` pixels.
    fn difference(x: std::ops::Range<u32>, y: std::ops::Range<u32>) -> Mask {
        let mut m = Mask::new(64, 64);
        for yy in y {
            for xx in x.clone() {
                m.set(xx, yy);
            }
        }
        m
    }

    #[test]
    fn the_root_probes_every_frame_over_the_whole_image() {
        let w = image(64, 64);
        let h = ProbeHierarchy::new((1..=4).collect(), w, 16, 0);
        assert_eq!(h.depth(), 0);
        assert_eq!(
            h.level(),
            [ProbeNode {
                frames: vec![1, 2, 3, 4],
                windows: vec![w],
                parent_area: None
            }]
        );
        let tasks = h.tasks(&[true], 1, &mut counter());
        let probes: Vec<(Probe, Option<Window>)> =
            tasks.iter().map(|t| (t.probe, t.task.window)).collect();
        assert_eq!(probes, [(Probe::Dark, None), (Probe::Bright, None)]);
        assert!(h.tasks(&[false], 1, &mut counter()).is_empty(), "no boxes");
        assert!(ProbeHierarchy::new(Vec::new(), w, 16, 0).is_done());
    }

    #[test]
    fn a_node_is_halved_only_when_forced_or_when_halving_pays() {
        let w = image(64, 64);
        // A 3x3 mark (a 5x5 one dilated) in the first 16x16 block: a 16x16 window.
        let small = || difference(4..7, 4..7);
        // Nothing measured, nothing forced: a leaf.
        let mut h = ProbeHierarchy::new((1..=8).collect(), w, 16, 0);
        h.marked(vec![small()], &mut CostModel::default());
        assert!(h.is_done());
        let leaves = h.into_leaves();
        assert_eq!(leaves.len(), 1);
        assert_eq!(leaves[0].frames, (1..=8).collect::<Vec<_>>());
        assert_eq!(leaves[0].marks.count(), 25, "dilated by one pixel");
        assert_eq!(
            leaves[0].windows,
            [Window {
                end_row: 16,
                end_col: 16,
                ..w
            }]
        );

        // Forced: halved whatever the cost, down to the forced depth.
        let mut h = ProbeHierarchy::new((1..=8).collect(), w, 16, 1);
        h.marked(vec![small()], &mut CostModel::default());
        let window = Window {
            end_row: 16,
            end_col: 16,
            ..w
        };
        assert_eq!(
            h.level(),
            [
                ProbeNode {
                    frames: vec![1, 2, 3, 4],
                    windows: vec![window],
                    parent_area: Some(256)
                },
                ProbeNode {
                    frames: vec![5, 6, 7, 8],
                    windows: vec![window],
                    parent_area: Some(256)
                }
            ]
        );
        // The children are probed only in the parent's window.
        let tasks = h.tasks(&[true, true], 1, &mut counter());
        assert_eq!(tasks.len(), 4);
        assert!(tasks.iter().all(|t| t.task.window == Some(window)));
        let mut cost = CostModel::default();
        h.marked(vec![small(), Mask::new(64, 64)], &mut cost);
        assert_eq!(
            cost.ratios,
            [1.0, 0.0],
            "each child's area over its parent's"
        );
        assert!(h.is_done(), "past the forced depth, nothing measured");
        let leaves = h.into_leaves();
        assert_eq!(leaves.len(), 2);
        assert!(leaves[1].windows.is_empty() && leaves[1].marks.count() == 0);

        // Measured: 8 frames x (1 - 0.75) = 2 frame-areas saved; halving pays against a probe
        // of 0.25 (4 x 0.25 = 1), not of 1 (4).
        let mut h = ProbeHierarchy::new((1..=8).collect(), w, 16, 0);
        h.marked(vec![small()], &mut measured(1.0));
        assert!(h.is_done());
        let mut h = ProbeHierarchy::new((1..=8).collect(), w, 16, 0);
        h.marked(vec![small()], &mut measured(0.25));
        assert_eq!(h.level().len(), 2);
        assert_eq!(h.depth(), 1);
        // Nothing marked, or one frame: never halved, even when forced.
        let mut h = ProbeHierarchy::new(vec![1, 2], w, 16, 5);
        h.marked(vec![Mask::new(64, 64)], &mut measured(0.25));
        assert!(h.is_done());
        let mut h = ProbeHierarchy::new(vec![1], w, 16, 5);
        h.marked(vec![small()], &mut measured(0.25));
        assert!(h.is_done());
    }

    #[test]
    fn probe_tasks_are_handed_out_largest_first() {
        let w = image(64, 64);
        let mut h = ProbeHierarchy::new((1..=4).collect(), w, 16, 1);
        // Two marked areas: a 32x32 window and a 16x16 one.
        let mut marks = difference(1..30, 1..30);
        marks.union_with(&difference(49..62, 49..62));
        h.marked(vec![marks], &mut CostModel::default());
        let tasks = h.tasks(&[true, true], 7, &mut counter());
        let weights: Vec<u64> = tasks.iter().map(|t| t.task.weight).collect();
        assert_eq!(weights, [1024, 1024, 1024, 1024, 256, 256, 256, 256]);
        // Equal weights keep their order: node 0 dark, node 0 bright, node 1 dark, ...
        let order: Vec<(usize, Probe)> = tasks[..4].iter().map(|t| (t.node, t.probe)).collect();
        assert_eq!(
            order,
            [
                (0, Probe::Dark),
                (0, Probe::Bright),
                (1, Probe::Dark),
                (1, Probe::Bright)
            ]
        );
        assert!(
            tasks
                .iter()
                .all(|t| t.task.frames == Some(FrameRange { first: 7, last: 7 }))
        );
    }
}
