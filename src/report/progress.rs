//! The arithmetic of the progress display, pure (no clock, no terminal): one fraction over the
//! whole run that never goes back, and an ETA only once a rate has been measured.
//!
//! A run is a sequence of phases (complete rendering has one; an incremental run has the
//! extents pass, the probes and the windows; `auto` first renders the first frames while it
//! estimates), and no phase knows the ones after it. So the work still ahead is estimated as the
//! current phase's unfinished tasks plus, for every frame that no task of the current phase will
//! write, one whole frame's pixels: what complete rendering would trace. When a later phase
//! turns out cheaper the fraction moves up; when it costs more than that estimate, the fraction
//! holds where it was instead of going back.

use std::collections::{BTreeMap, BTreeSet};

use crate::plan::{PhaseKind, Task};

#[derive(Debug, Clone, Default)]
pub struct Progress {
    /// Pixels of one frame (the rendered window).
    frame_pixels: u64,
    /// Frames this run renders.
    frames_total: usize,
    frames_written: usize,
    /// Work of the phases that are over (what they did, not what they planned: tasks a phase
    /// dropped never ran).
    closed: u64,
    /// The current phase's tasks: id -> (weight, frames it writes).
    pending: BTreeMap<usize, (u64, Vec<i64>)>,
    /// Work done in the current phase.
    done: u64,
    /// The current phase's running attempts: task id -> when it started (seconds from the
    /// start of the run).
    running: BTreeMap<usize, f64>,
    /// Seconds and weight of the current phase's finished tasks: how long a unit of work takes.
    took: (f64, u64),
    /// Frames written so far.
    written: BTreeSet<i64>,
    /// The largest fraction shown so far.
    shown: f64,
    /// When (seconds from the start) and at what fraction the current phase's rate is measured
    /// from: its first sample, or the first work done.
    first: Option<(f64, f64)>,
    /// Tasks done since `first`: one completion is a step, not a rate (the workers all start
    /// together, and the first tasks end together).
    since_first: usize,
    /// The latest sample.
    last: Option<(f64, f64)>,
}

impl Progress {
    /// `frames`: how many frames the run renders (1 for a still); `frame_pixels`: the pixels of
    /// one of them.
    pub fn new(frames: usize, frame_pixels: u64) -> Progress {
        Progress {
            frames_total: frames.max(1),
            frame_pixels: frame_pixels.max(1),
            ..Default::default()
        }
    }

    /// A frame that needs no rendering (Continue_Trace found it).
    pub fn skipped(&mut self) {
        self.frames_total = self.frames_total.saturating_sub(1).max(1);
    }

    /// A new phase: the one before it is over. Its rate is measured afresh: phases differ in
    /// how much wall time a pixel costs (the extents pass is nearly all POV-Ray start-up).
    pub fn phase(&mut self, kind: PhaseKind, tasks: &[Task]) {
        self.first = None;
        self.since_first = 0;
        self.closed += self.done;
        self.done = 0;
        self.running.clear();
        self.took = (0.0, 0);
        self.pending.clear();
        for t in tasks {
            self.pending
                .insert(t.id, (t.weight, self.frames_of(kind, t)));
        }
    }

    /// The frames `t` writes: none for a pass, the frames of its range for a frame's window or
    /// a whole frame. (`auto`'s estimate phase runs the extents pass and the probes among the
    /// first frames: those are whole-image tasks smaller than a frame.)
    fn frames_of(&self, kind: PhaseKind, t: &Task) -> Vec<i64> {
        let Some(r) = t.frames else {
            return vec![i64::MIN];
        };
        let n = (r.last - r.first + 1).max(1) as u64;
        let is_frame =
            kind.renders_frames() && (t.window.is_some() || t.weight >= self.frame_pixels * n);
        if is_frame {
            (r.first..=r.last).collect()
        } else {
            Vec::new()
        }
    }

    pub fn task_started(&mut self, id: usize, at: f64) {
        self.running.insert(id, at);
    }

    /// An attempt that ended without its task's images (it may be retried).
    pub fn task_stopped(&mut self, id: usize) {
        self.running.remove(&id);
    }

    /// How long the attempt that did task `id` took (before [`Progress::task_done`]).
    pub fn task_took(&mut self, id: usize, seconds: f64) {
        if let Some((w, _)) = self.pending.get(&id) {
            self.took.0 += seconds;
            self.took.1 += w;
        }
    }

    /// Credit for the running attempts, at the phase's measured pace: between completions the
    /// fraction moves, and the first completions (the workers start together) are not all the
    /// evidence of the rate. Never more than most of a task: one that runs long does not fill
    /// the bar.
    fn in_flight(&self, now: f64) -> f64 {
        if self.took.1 == 0 || self.took.0 <= 0.0 {
            return 0.0;
        }
        let per_unit = self.took.0 / self.took.1 as f64;
        self.running
            .iter()
            .filter_map(|(id, at)| {
                let (w, _) = self.pending.get(id)?;
                let expected = per_unit * *w as f64;
                (expected > 0.0).then(|| *w as f64 * ((now - at) / expected).clamp(0.0, 0.9))
            })
            .sum()
    }

    pub fn task_done(&mut self, id: usize) {
        self.running.remove(&id);
        if let Some((w, _)) = self.pending.remove(&id) {
            self.done += w;
            if self.first.is_some() {
                self.since_first += 1;
            }
        }
    }

    pub fn frame_written(&mut self, frame: Option<i64>) {
        self.frames_written += 1;
        self.written.insert(frame.unwrap_or(i64::MIN));
    }

    /// A frame written earlier was put back as it was before the run: it is not on disk.
    pub fn frame_rolled_back(&mut self, frame: Option<i64>) {
        if self.written.remove(&frame.unwrap_or(i64::MIN)) {
            self.frames_written -= 1;
        }
    }

    pub fn frames(&self) -> (usize, usize) {
        (self.frames_written, self.frames_total)
    }

    /// The estimated work still ahead.
    fn left(&self) -> u64 {
        let covered: BTreeSet<i64> = self
            .pending
            .values()
            .flat_map(|(_, f)| f.iter().copied())
            .filter(|f| !self.written.contains(f))
            .collect();
        let unplanned = self
            .frames_total
            .saturating_sub(self.frames_written)
            .saturating_sub(covered.len());
        self.pending.values().map(|(w, _)| w).sum::<u64>() + unplanned as u64 * self.frame_pixels
    }

    /// The fraction of the run done, at `now` seconds from its start: never less than before.
    pub fn fraction(&mut self, now: f64) -> f64 {
        let done = (self.closed + self.done) as f64;
        let estimate = (done + self.in_flight(now)) / (done + self.left() as f64).max(1.0);
        // Not 100% while a frame is still to come (a small window over many frames can be the
        // last task).
        let cap = if self.frames_written < self.frames_total {
            0.99
        } else {
            1.0
        };
        self.shown = self.shown.max(estimate.clamp(0.0, cap));
        if self.shown > 0.0 {
            self.first.get_or_insert((now, self.shown));
            self.last = Some((now, self.shown));
        }
        self.shown
    }

    /// Seconds left, from the rate measured in the current phase (from its start, or for the
    /// first phase from the first work done: the time before it is POV-Ray's start-up, which
    /// says nothing of the rate); None until there is a rate.
    pub fn eta(&self) -> Option<f64> {
        let ((t0, f0), (t, f)) = (self.first?, self.last?);
        (self.since_first >= 2 && t > t0 && f > f0).then(|| (1.0 - f) * (t - t0) / (f - f0))
    }
}

/// "ETA 12 s", "ETA 3 min", or "ETA unknown".
pub fn eta_text(eta: Option<f64>) -> String {
    match eta {
        None => "ETA unknown".into(),
        Some(s) if s < 90.0 => format!("ETA {:.0} s", s.ceil()),
        Some(s) => format!("ETA {:.0} min", (s / 60.0).ceil()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::{FrameRange, Window};

    fn frame(id: usize, f: i64, px: u64) -> Task {
        Task {
            id,
            frames: Some(FrameRange { first: f, last: f }),
            window: None,
            weight: px,
        }
    }

    fn window(id: usize, f: i64, px: u64) -> Task {
        Task {
            window: Some(Window {
                start_row: 1,
                end_row: 1,
                start_col: 1,
                end_col: 1,
            }),
            ..frame(id, f, px)
        }
    }

    #[test]
    fn nothing_done_is_zero_with_no_eta() {
        let mut p = Progress::new(4, 100);
        p.phase(
            PhaseKind::Complete,
            &(0..4)
                .map(|i| frame(i, i as i64 + 1, 100))
                .collect::<Vec<_>>(),
        );
        assert_eq!(p.fraction(0.0), 0.0);
        assert_eq!(p.fraction(0.7), 0.0);
        assert_eq!(p.eta(), None);
        assert_eq!(eta_text(p.eta()), "ETA unknown");
        // One sample is no rate either.
        p.task_done(0);
        p.frame_written(Some(1));
        assert_eq!(p.fraction(1.0), 0.25);
        assert_eq!(p.eta(), None);
        // Nor are two: the first tasks end together.
        p.task_done(1);
        p.frame_written(Some(2));
        assert_eq!(p.fraction(2.0), 0.5);
        assert_eq!(p.eta(), None);
        // From then on: a quarter a second, a quarter left.
        p.task_done(2);
        p.frame_written(Some(3));
        assert_eq!(p.fraction(3.0), 0.75);
        assert_eq!(p.eta(), Some(1.0));
        assert_eq!(eta_text(p.eta()), "ETA 1 s");
        assert_eq!(p.frames(), (3, 4));
    }

    #[test]
    fn incremental_phases_make_one_monotone_bar() {
        // 10 frames of 100 pixels: extents (tiny) and the reference, probes, then windows of
        // 20 pixels a frame.
        let mut p = Progress::new(10, 100);
        let mut seen = vec![0.0];
        let mut t = 0.0;
        let mut step = |p: &mut Progress| {
            t += 1.0;
            let f = p.fraction(t);
            assert!(f >= *seen.last().unwrap(), "{f} after {seen:?}");
            seen.push(f);
        };
        p.phase(
            PhaseKind::Extents,
            &[frame(0, 1, 10), window(1, 1, 50), window(2, 1, 50)],
        );
        for id in 0..3 {
            p.task_done(id);
            step(&mut p);
        }
        p.phase(PhaseKind::Probes, &[frame(3, 1, 100), frame(4, 1, 100)]);
        step(&mut p);
        p.task_done(3);
        step(&mut p);
        p.task_done(4);
        step(&mut p);
        let windows: Vec<Task> = (0..10).map(|i| window(5 + i, i as i64 + 1, 20)).collect();
        p.phase(PhaseKind::Windows, &windows);
        step(&mut p);
        for i in 0..10 {
            p.task_done(5 + i);
            p.frame_written(Some(i as i64 + 1));
            step(&mut p);
        }
        assert_eq!(*seen.last().unwrap(), 1.0);
        assert_eq!(p.frames(), (10, 10));
    }

    #[test]
    fn dropped_tasks_of_an_earlier_phase_are_not_waited_for() {
        // auto: the estimate phase plans every frame, renders two and drops the rest when
        // incremental rendering wins.
        let mut p = Progress::new(4, 100);
        let tasks: Vec<Task> = (0..4).map(|i| frame(i, i as i64 + 1, 100)).collect();
        p.phase(PhaseKind::Estimate, &tasks);
        for i in 0..2 {
            p.task_done(i);
            p.frame_written(Some(i as i64 + 1));
        }
        let before = p.fraction(1.0);
        assert_eq!(before, 0.5);
        p.phase(PhaseKind::Windows, &[window(10, 3, 10), window(11, 4, 10)]);
        let after = p.fraction(2.0);
        assert!(after > before, "cheaper windows: {after}");
        p.task_done(10);
        p.frame_written(Some(3));
        p.task_done(11);
        p.frame_written(Some(4));
        assert_eq!(p.fraction(3.0), 1.0);
    }

    #[test]
    fn each_phase_measures_its_own_rate() {
        let mut p = Progress::new(3, 100);
        p.phase(
            PhaseKind::Extents,
            &[frame(0, 1, 1), frame(1, 2, 1), frame(2, 3, 1)],
        );
        for (id, t) in [(0, 1.0), (1, 5.0), (2, 9.0)] {
            p.task_done(id);
            p.fraction(t);
        }
        assert!(p.eta().is_some());
        let windows: Vec<Task> = (0..3).map(|i| window(3 + i, i as i64 + 1, 10)).collect();
        p.phase(PhaseKind::Windows, &windows);
        let start = p.fraction(9.0);
        assert_eq!(p.eta(), None, "no rate in this phase yet");
        for i in 0..2 {
            p.task_done(3 + i);
            p.frame_written(Some(i as i64 + 1));
        }
        let f = p.fraction(10.0);
        assert!(f > start);
        let eta = p.eta().unwrap();
        assert!((eta - (1.0 - f) / (f - start)).abs() < 1e-9, "{eta}");
    }

    #[test]
    fn running_tasks_count_at_the_measured_pace() {
        let mut p = Progress::new(4, 100);
        let tasks: Vec<Task> = (0..4).map(|i| frame(i, i as i64 + 1, 100)).collect();
        p.phase(PhaseKind::Complete, &tasks);
        p.task_started(0, 0.0);
        p.task_started(1, 0.0);
        // No pace yet: running tasks count for nothing.
        assert_eq!(p.fraction(1.0), 0.0);
        p.task_took(0, 2.0);
        p.task_done(0);
        p.frame_written(Some(1));
        // Task 1 has run as long as task 0 took: most of it, not all.
        assert!((p.fraction(2.0) - 190.0 / 400.0).abs() < 1e-9);
        p.task_started(2, 2.0);
        assert!((p.fraction(3.0) - 240.0 / 400.0).abs() < 1e-9);
        // A failed attempt is not work done.
        p.task_stopped(2);
        assert!(
            (p.fraction(3.0) - 240.0 / 400.0).abs() < 1e-9,
            "held, not back"
        );
    }

    #[test]
    fn not_all_done_while_a_frame_is_to_come() {
        // A big task done, and a small window over the last frame running.
        let mut p = Progress::new(2, 1000);
        p.phase(PhaseKind::Windows, &[window(0, 1, 1000), window(1, 2, 1)]);
        p.task_started(0, 0.0);
        p.task_started(1, 0.0);
        p.task_took(0, 1.0);
        p.task_done(0);
        p.frame_written(Some(1));
        assert_eq!(p.fraction(50.0), 0.99);
        p.task_done(1);
        p.frame_written(Some(2));
        assert_eq!(p.fraction(51.0), 1.0);
    }

    #[test]
    fn skipped_frames_are_not_counted() {
        let mut p = Progress::new(3, 100);
        p.skipped();
        p.phase(PhaseKind::Complete, &[frame(0, 3, 100), frame(1, 2, 100)]);
        p.task_done(0);
        p.frame_written(Some(3));
        assert_eq!(p.frames(), (1, 2));
        assert_eq!(p.fraction(1.0), 0.5);
    }
}
