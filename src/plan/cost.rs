//! The cost model, pure: what a run measures of a scene (core seconds per pixel of a final
//! render and of a probe, POV-Ray's wall time per frame of a run) and the decisions taken from
//! it (halving a probed node, cutting window runs). Fitted from the run's own passes; knows
//! nothing of processes (docs/INCREMENTAL.md, "Cost model").

use std::collections::BTreeMap;

use super::Task;

/// Window runs at once per core: each frame of a run idles between frames (measured: ~0.27 s
/// per frame on a 1x1 image), which other runs fill.
pub const WINDOW_JOBS_PER_CORE: usize = 4;

/// Until a split was seen: a child's marked area over its parent's.
pub const PRIOR_RATIO: f64 = 0.75;

/// How many POV-Ray processes the latency-bound passes (extents, windows, `auto`'s probes) run
/// at once: more than cores, since POV-Ray idles between the frames of a run and at start-up,
/// unless the user chose how many (`user`).
pub fn pass_jobs(user: Option<usize>, jobs: usize, cores: usize) -> usize {
    user.unwrap_or_else(|| jobs.max(WINDOW_JOBS_PER_CORE * cores))
}

/// Seconds per unit, summed over finished tasks (each task's share of the cores).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Rate {
    pub seconds: f64,
    pub units: u64,
}

impl Rate {
    pub fn add(&mut self, seconds: f64, units: u64) {
        self.seconds += seconds;
        self.units += units;
    }

    /// Seconds per unit; None before anything took time.
    pub fn per_unit(&self) -> Option<f64> {
        (self.units > 0 && self.seconds > 0.0).then(|| self.seconds / self.units as f64)
    }
}

/// How long a task took: wall seconds, and its share of the cores while it ran.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Took {
    pub wall: f64,
    pub core: f64,
}

/// Each succeeded task's [`Took`] from the spans `(task, start, end, succeeded)` of every
/// attempt: its share of the cores is its wall time, counted at `cores / running` for the
/// stretches when more tasks than cores ran at once.
pub fn core_seconds(spans: &[(usize, f64, f64, bool)], cores: usize) -> BTreeMap<usize, Took> {
    let mut times: Vec<f64> = spans.iter().flat_map(|s| [s.1, s.2]).collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let mut out = BTreeMap::new();
    for &(task, start, end, ok) in spans {
        if !ok {
            continue;
        }
        let mut total = 0.0;
        for w in times.windows(2) {
            let (t0, t1) = (w[0], w[1]);
            if t0 < start || t1 > end {
                continue;
            }
            let running = spans.iter().filter(|s| s.1 <= t0 && s.2 >= t1).count();
            total += (t1 - t0) * (cores as f64 / running.max(1) as f64).min(1.0);
        }
        out.insert(
            task,
            Took {
                wall: end - start,
                core: total,
            },
        );
    }
    out
}

/// What pipov learns about a scene as it renders it, and the decisions it takes from that.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CostModel {
    /// Extents runs: wall seconds per frame beyond start-up (parse, and POV-Ray's idle time
    /// between the frames of a run; the image is 1x1).
    pub frame_wall: Rate,
    /// Reference windows: core seconds per pixel of a final render.
    pub final_px: Rate,
    /// Probe windows: core seconds per pixel of a probe.
    pub probe_px: Rate,
    /// Each split's marked area over its parent's.
    pub ratios: Vec<f64>,
}

impl CostModel {
    /// Fit the per-frame wall time from the extents runs that finished (a task's weight is its
    /// frames), less each run's start-up (`startup` seconds).
    pub fn fit_extents(&mut self, tasks: &[Task], took: &BTreeMap<usize, Took>, startup: f64) {
        for t in tasks {
            if let Some(took) = took.get(&t.id) {
                self.frame_wall
                    .add((took.wall - startup).max(0.0), t.weight);
            }
        }
    }

    /// Fit the core seconds per pixel of a final render from the reference windows that
    /// finished (a task's weight is its pixels).
    pub fn fit_final(&mut self, tasks: &[Task], took: &BTreeMap<usize, Took>) {
        for t in tasks {
            if let Some(took) = took.get(&t.id) {
                self.final_px.add(took.core, t.weight);
            }
        }
    }

    /// Fit the core seconds per pixel of a probe from the probe windows that finished.
    pub fn fit_probes(&mut self, tasks: &[Task], took: &BTreeMap<usize, Took>) {
        for t in tasks {
            if let Some(took) = took.get(&t.id) {
                self.probe_px.add(took.core, t.weight);
            }
        }
    }

    /// Probe tasks whose core time counts towards the probes' cost per pixel while their
    /// pixels do not (the threshold-0 probes of the supersampled pixels within a node's
    /// windows: their cost is part of probing the node's windows).
    pub fn fit_probe_time(&mut self, tasks: &[Task], took: &BTreeMap<usize, Took>) {
        for t in tasks {
            if let Some(took) = took.get(&t.id) {
                self.probe_px.add(took.core, 0);
            }
        }
    }

    /// Does probing the two halves of a node (`frames` frames, windows of `area` pixels
    /// marked) save more final rendering than the four probes cost? Each half is expected to
    /// mark the fraction of the area seen in earlier splits. (Start-up is idle time, hidden
    /// by running more processes than cores.)
    pub fn split_pays(&self, frames: usize, area: u64) -> bool {
        let (Some(fin), Some(probe)) = (self.final_px.per_unit(), self.probe_px.per_unit()) else {
            return false;
        };
        if frames < 2 || area == 0 {
            return false;
        }
        let ratio = if self.ratios.is_empty() {
            PRIOR_RATIO
        } else {
            self.ratios.iter().sum::<f64>() / self.ratios.len() as f64
        };
        let cost = 4.0 * area as f64 * probe;
        let saving = frames as f64 * area as f64 * fin * (1.0 - ratio);
        saving > cost
    }

    /// Whether rendering `pixels` more in a frame costs less than the frame of a run of one
    /// more window: POV-Ray parses the scene and sets the frame up once per frame of each
    /// run (its CPU share of the wall time between frames, the idle rest overlapped by the
    /// other processes of these latency-bound passes). False before anything was measured.
    pub fn more_pixels_pay(&self, pixels: u64) -> bool {
        let (Some(px), Some(frame)) = (self.final_px.per_unit(), self.run_frame_cpu()) else {
            return false;
        };
        pixels as f64 * px < frame
    }

    /// The CPU seconds a frame of a POV-Ray run costs besides its pixels: its share of the wall
    /// time between frames (parse, set-up), the idle rest overlapped by the other processes of
    /// these latency-bound passes (measured: 0.063 of 0.28 s). None before the extents runs.
    pub fn run_frame_cpu(&self) -> Option<f64> {
        (self.frame_wall.per_unit()).map(|f| f / WINDOW_JOBS_PER_CORE as f64)
    }

    /// The estimated wall time of one POV-Ray run rendering a window of `pixels` pixels in
    /// `frames` frames: each frame costs POV-Ray's idle time between frames besides the tracing
    /// (0 before anything was measured).
    pub fn window_seconds(&self, frames: usize, pixels: u64) -> f64 {
        let per_px = self.final_px.per_unit().unwrap_or(0.0);
        let per_frame = self.frame_wall.per_unit().unwrap_or(0.0);
        frames as f64 * (per_frame + pixels as f64 * per_px)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn task(id: usize, weight: u64) -> Task {
        Task {
            id,
            frames: None,
            window: None,
            weight,
        }
    }

    #[test]
    fn core_seconds_share_the_cores_between_running_tasks() {
        // Two cores; tasks 1 and 2 alone for 2 s, then 4 tasks at once for 2 s.
        let spans = [
            (1, 0.0, 4.0, true),
            (2, 0.0, 4.0, true),
            (3, 2.0, 4.0, true),
            (4, 2.0, 4.0, false),
        ];
        let took = core_seconds(&spans, 2);
        assert!((took[&1].core - 3.0).abs() < 1e-9, "{:?}", took[&1]);
        assert!((took[&1].wall - 4.0).abs() < 1e-9);
        assert!((took[&3].core - 1.0).abs() < 1e-9);
        assert!(!took.contains_key(&4), "failed attempts are not measured");
    }

    #[test]
    fn halving_pays_only_when_the_saving_beats_four_probes() {
        let mut cost = CostModel::default();
        assert!(!cost.split_pays(50, 1000), "nothing measured yet");
        cost.final_px.add(1.0, 1000);
        cost.probe_px.add(4.0, 1000);
        // 50 frames x (1 - 0.75) = 12.5 frame-areas saved < 16 of probes.
        assert!(!cost.split_pays(50, 1000));
        // With children seen to mark a quarter of their parent: 37.5 > 16.
        cost.ratios.push(0.25);
        assert!(cost.split_pays(50, 1000));
        assert!(!cost.split_pays(1, 1000), "one frame cannot be halved");
        assert!(!cost.split_pays(50, 0), "nothing marked");
    }

    #[test]
    fn a_rate_needs_time_and_units() {
        let mut r = Rate::default();
        assert_eq!(r.per_unit(), None);
        r.add(0.0, 10);
        assert_eq!(r.per_unit(), None, "nothing took time");
        r.add(5.0, 0);
        assert_eq!(r.per_unit(), Some(0.5));
    }

    #[test]
    fn fitting_takes_finished_tasks_by_weight() {
        let took: BTreeMap<usize, Took> = [
            (
                0,
                Took {
                    wall: 3.0,
                    core: 2.0,
                },
            ),
            (
                1,
                Took {
                    wall: 0.5,
                    core: 0.5,
                },
            ),
        ]
        .into();
        let mut cost = CostModel::default();
        // Task 2 did not finish: not measured.
        cost.fit_extents(&[task(0, 10), task(1, 5), task(2, 7)], &took, 0.7);
        assert_eq!(cost.frame_wall.units, 15);
        assert!(
            (cost.frame_wall.seconds - 2.3).abs() < 1e-9,
            "start-up off, never below 0"
        );
        cost.fit_final(&[task(0, 100)], &took);
        cost.fit_probes(&[task(1, 50)], &took);
        assert_eq!(cost.final_px.per_unit(), Some(0.02));
        assert_eq!(cost.probe_px.per_unit(), Some(0.01));
        // 3 frames of 100 pixels: 3 x (2.3 / 15 + 100 x 0.02).
        let want = 3.0 * (2.3 / 15.0 + 2.0);
        assert!((cost.window_seconds(3, 100) - want).abs() < 1e-9);
        assert_eq!(CostModel::default().window_seconds(3, 100), 0.0);
    }

    #[test]
    fn passes_run_four_processes_per_core_unless_the_user_chose() {
        assert_eq!(pass_jobs(None, 6, 2), 8);
        assert_eq!(pass_jobs(None, 12, 2), 12);
        assert_eq!(pass_jobs(Some(3), 12, 2), 3);
    }
}
