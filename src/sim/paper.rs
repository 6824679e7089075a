//! The paper's experiments in the model: its Table 1 (run times in seconds on 1, 12, 15 and 18
//! DEC Alpha workstations, 768x576, complete and incremental), its speed index (12, 15 and 18
//! workstations summing to 12.7, 15.7 and 18.7), and the work of each of its scenes for
//! pipov's planners at any number of workers: complete mode (one task per frame, the last `w`
//! frames as `2w` halves), the paper's incremental mode (the reference frame in single-image
//! mode, then each frame's changes as complete mode plans them) and single-image mode (one
//! frame by adaptive recursive subdivision).
//!
//! A frame's CPU seconds at speed 1 are the paper's sequential time over its frames, spread
//! over the frame's rows evenly, plus a parse that every task pays (`Scene::parse`, measured
//! with POV-Ray 3.7 here as a share of a frame). Everything here is an assumption stated in
//! docs/SCALE.md; nothing is measured by this module.

use serde::{Deserialize, Serialize};

use super::model_input::{SimPhase, SimTask, Workload};
use crate::plan::{PlanInput, Window, plan_complete, plan_rows};

/// One row of the paper's Table 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TableRow {
    pub scene: &'static str,
    pub frames: usize,
    /// Seconds on the speed-1 workstation: complete, incremental.
    pub one: [f64; 2],
    /// Seconds on 12, 15 and 18 workstations: complete, incremental.
    pub many: [[f64; 2]; 3],
}

/// The paper's Table 1.
pub const TABLE1: [TableRow; 9] = [
    row(
        "balls",
        50,
        [6245., 1224.],
        [[538., 102.], [436., 89.], [384., 87.]],
    ),
    row(
        "balls",
        150,
        [18942., 3061.],
        [[1468., 261.], [1229., 216.], [1104., 225.]],
    ),
    row(
        "balls",
        250,
        [33754., 5353.],
        [[2511., 433.], [2035., 357.], [1845., 303.]],
    ),
    row(
        "magglass",
        50,
        [9896., 5964.],
        [[869., 525.], [738., 463.], [633., 432.]],
    ),
    row(
        "magglass",
        150,
        [29838., 17783.],
        [[2504., 1410.], [2094., 1119.], [1749., 985.]],
    ),
    row(
        "magglass",
        250,
        [49807., 29585.],
        [[4145., 2311.], [3438., 2062.], [2886., 1560.]],
    ),
    row(
        "swing",
        50,
        [17968., 5911.],
        [[1487., 537.], [1257., 461.], [1090., 412.]],
    ),
    row(
        "swing",
        150,
        [53823., 18305.],
        [[4375., 1537.], [3586., 1260.], [3040., 1053.]],
    ),
    row(
        "swing",
        250,
        [90208., 30204.],
        [[7248., 2429.], [5913., 1963.], [4958., 1726.]],
    ),
];

const fn row(scene: &'static str, frames: usize, one: [f64; 2], many: [[f64; 2]; 3]) -> TableRow {
    TableRow {
        scene,
        frames,
        one,
        many,
    }
}

/// The paper's parallel configurations.
pub const WORKSTATIONS: [usize; 3] = [12, 15, 18];
/// Their summed speed indexes.
pub const SUMMED_SPEED: [f64; 3] = [12.7, 15.7, 18.7];

/// Speed indexes of `n` workstations as the paper's sum: the paper gives only the sums, so the
/// first 12 are three generations (three at 1.3, eight at 1.0, one at 0.8: 12.7) and every
/// further one is at 1.0 (15.7, 18.7). Fewer than 12: the first `n` of those.
pub fn speed_index(n: usize) -> Vec<f64> {
    let first: Vec<f64> = [1.3; 3].into_iter().chain([1.0; 8]).chain([0.8]).collect();
    (0..n)
        .map(|k| first.get(k).copied().unwrap_or(1.0))
        .collect()
}

/// How rendering a scene goes, as the model sees it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    pub width: u32,
    pub height: u32,
    /// `Render_Block_Size`: windows are cut on this grid of rows.
    pub block: u32,
    /// CPU seconds of one whole frame at speed 1.
    pub frame: f64,
    /// What every task pays before its first pixel (parsing the scene), a share of `frame`.
    pub parse: f64,
    /// Bytes of one whole frame's result (a PNG file).
    pub frame_bytes: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    Complete,
    Incremental,
    Single,
}

impl Mode {
    pub const ALL: [Mode; 3] = [Mode::Complete, Mode::Incremental, Mode::Single];

    pub fn name(self) -> &'static str {
        match self {
            Mode::Complete => "complete",
            Mode::Incremental => "incremental",
            Mode::Single => "single",
        }
    }
}

impl Scene {
    fn window(&self) -> Window {
        Window {
            start_row: 1,
            end_row: self.height,
            start_col: 1,
            end_col: self.width,
        }
    }

    /// A task that renders `share` of a frame whose pixels cost `scale` of a complete frame's.
    fn task(&self, share: f64, scale: f64) -> SimTask {
        SimTask {
            work: self.frame * (self.parse + (1.0 - self.parse) * share * scale),
            bytes: self.frame_bytes * share * scale.min(1.0),
        }
    }

    /// Complete mode's tasks for `frames` frames on `workers` workers, each frame's pixels at
    /// `scale` of a complete frame's cost.
    fn complete(&self, frames: usize, workers: usize, scale: f64) -> Vec<SimTask> {
        let full = self.window().pixels() as f64;
        let plan = plan_complete(&PlanInput {
            frames: (1..=frames as i64).collect(),
            window: self.window(),
            block_size: self.block,
            workers,
            split: Ok(()),
            in_order: None,
        });
        (plan.tasks.iter())
            .map(|t| self.task(t.weight as f64 / full, scale))
            .collect()
    }

    /// Single-image mode's tasks for one frame on `workers` workers (as `render` plans them:
    /// down to half an equal share of the rows).
    fn single(&self, workers: usize) -> Vec<SimTask> {
        let full = self.window().pixels() as f64;
        let min_rows = self.height / (2 * workers.max(1) as u32);
        (plan_rows(self.window(), self.block, workers, min_rows).iter())
            .map(|w| self.task(w.pixels() as f64 / full, 1.0))
            .collect()
    }

    /// The work of `mode` for `frames` frames on `workers` workers; `incremental`: the seconds
    /// of the whole incremental run at speed 1 (the reference frame included).
    pub fn workload(
        &self,
        mode: Mode,
        frames: usize,
        workers: usize,
        incremental: f64,
    ) -> Workload {
        let phase = |name: &str, tasks| SimPhase {
            name: name.into(),
            tasks,
        };
        let phases = match mode {
            Mode::Complete => vec![phase("complete", self.complete(frames, workers, 1.0))],
            Mode::Single => vec![phase("single", self.single(workers))],
            Mode::Incremental => {
                // What each frame's changes cost, beside a complete frame.
                let changes = ((incremental / self.frame - 1.0) / frames as f64).max(0.0);
                vec![
                    phase("reference", self.single(workers)),
                    phase("changes", self.complete(frames, workers, changes)),
                ]
            }
        };
        Workload { phases }
    }
}

/// What POV-Ray 3.7 measured here for each of the paper's scenes at 768x576 (frame 1, `+WT1`,
/// docs/SCALE.md): the parse (a 2-row window's CPU time) as a share of a whole frame's, and the
/// bytes of the frame's PNG.
pub const MEASURED: [(&str, f64, f64); 3] = [
    ("balls", 0.06 / 3.9, 160e3),
    ("magglass", 0.06 / 5.7, 160e3),
    ("swing", 0.05 / 5.4, 164e3),
];

impl TableRow {
    /// The scene as the model sees it: a frame's CPU seconds from the sequential complete run.
    pub fn scene(&self) -> Scene {
        let (_, parse, frame_bytes) = (MEASURED.iter())
            .find(|m| m.0 == self.scene)
            .copied()
            .unwrap_or(("", 0.0, 0.0));
        Scene {
            width: 768,
            height: 576,
            block: 32,
            frame: self.one[0] / self.frames as f64,
            parse,
            frame_bytes,
        }
    }

    /// The paper's times for a mode: sequential, then on 12, 15 and 18 workstations; None for
    /// single-image mode, which Table 1 does not measure.
    pub fn times(&self, mode: Mode) -> Option<(f64, [f64; 3])> {
        let k = match mode {
            Mode::Complete => 0,
            Mode::Incremental => 1,
            Mode::Single => return None,
        };
        Some((self.one[k], self.many.map(|m| m[k])))
    }
}

/// One prediction beside the paper's measurement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    pub scene: String,
    pub frames: usize,
    pub mode: Mode,
    /// "index" (the paper's speed index) or "uniform" (every worker at 1).
    pub speeds: String,
    pub network: String,
    /// The model's one-worker time (the speed-up's reference) and its point.
    pub one: f64,
    pub point: super::Point,
    /// The paper's: wall seconds, speed-up T1/Tn, efficiency over the summed speed index.
    pub paper: Option<(f64, f64, f64)>,
}

/// The costs for `workers` workers: the pool's stagger is POV-Ray's idle over the workers.
fn costs_for(costs: &super::Costs, workers: usize) -> super::Costs {
    super::Costs {
        stagger: costs.povray_idle / workers.max(1) as f64,
        ..*costs
    }
}

/// `row`'s scene in `mode` on workers of these speeds (one slot each, a host each).
pub fn predict(
    row: &TableRow,
    mode: Mode,
    speeds: &[f64],
    costs: &super::Costs,
) -> (f64, super::Point) {
    let scene = row.scene();
    let frames = if mode == Mode::Single { 1 } else { row.frames };
    let inc = row.one[1];
    let one_work = scene.workload(mode, frames, 1, inc);
    let one = super::simulate(
        &one_work,
        &super::Cluster::dedicated(&[1.0], 1),
        &costs_for(costs, 1),
    )
    .wall;
    let work = scene.workload(mode, frames, speeds.len(), inc);
    let cluster = super::Cluster::dedicated(speeds, 1);
    (
        one,
        super::point(&work, &cluster, &costs_for(costs, speeds.len()), one),
    )
}

/// Every row of Table 1 in every mode at 12, 15 and 18 workers, with the speed index and
/// without, on `network`.
pub fn table(costs: &super::Costs, network: &str) -> Vec<Prediction> {
    let mut out = Vec::new();
    for row in &TABLE1 {
        for mode in Mode::ALL {
            for (k, &n) in WORKSTATIONS.iter().enumerate() {
                for (speeds, label) in [(speed_index(n), "index"), (vec![1.0; n], "uniform")] {
                    let (one, point) = predict(row, mode, &speeds, costs);
                    let paper = row
                        .times(mode)
                        .filter(|_| label == "index")
                        .map(|(t1, tn)| {
                            let s = t1 / tn[k];
                            (tn[k], s, s / SUMMED_SPEED[k])
                        });
                    out.push(Prediction {
                        scene: row.scene.into(),
                        frames: row.frames,
                        mode,
                        speeds: label.into(),
                        network: network.into(),
                        one,
                        point,
                        paper,
                    });
                }
            }
        }
    }
    out
}

/// Worker counts of the sweep up to 1,000.
pub const SWEEP: [usize; 17] = [
    1, 2, 4, 8, 12, 15, 18, 25, 50, 100, 150, 200, 250, 300, 500, 750, 1000,
];

/// `row`'s scene in `mode` at every count of [`SWEEP`], every worker at speed 1.
pub fn sweep(row: &TableRow, mode: Mode, costs: &super::Costs) -> Vec<super::Point> {
    (SWEEP.iter())
        .map(|&n| predict(row, mode, &vec![1.0; n], costs).1)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_speed_index_sums_to_the_papers() {
        for (n, sum) in WORKSTATIONS.iter().zip(SUMMED_SPEED) {
            let s: f64 = speed_index(*n).iter().sum();
            assert!((s - sum).abs() < 1e-9, "{n}: {s}");
        }
    }

    #[test]
    fn each_mode_plans_the_papers_tasks() {
        let scene = Scene {
            width: 768,
            height: 576,
            block: 32,
            frame: 100.0,
            parse: 0.0,
            frame_bytes: 1000.0,
        };
        // 50 frames on 12 workers: 38 whole frames and 24 halves, all of the work.
        let w = scene.workload(Mode::Complete, 50, 12, 0.0);
        assert_eq!(w.phases[0].tasks.len(), 38 + 24);
        assert!((w.work() - 5000.0).abs() < 1e-6);
        // Incremental: the reference frame, then 50 frames' changes (1500 s in all).
        let w = scene.workload(Mode::Incremental, 50, 12, 1500.0);
        assert_eq!(w.phases.len(), 2);
        assert!((w.work() - 1500.0).abs() < 1e-6, "{}", w.work());
        // Single image: no more tasks than the 18 block rows of 576.
        let w = scene.workload(Mode::Single, 1, 1000, 0.0);
        assert!(w.phases[0].tasks.len() <= 18);
        assert!((w.work() - 100.0).abs() < 1e-6);
    }
}
