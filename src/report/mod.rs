//! Turning render events into output: text for people (plan notes, retries, warnings, `#debug`
//! text, a progress bar on a terminal or periodic lines elsewhere, a summary) and the JSON run
//! report. The run itself never prints; this is the only place that writes pipov's own messages.
//! `chart` is the drawing stack under every chart (bench's, the scale model's): bytes, no files.

pub mod analysis_report;
pub mod chart;
pub mod json;
pub mod progress;

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::plan::Mode;
use crate::plan::{PhaseKind, PlanNote, Task};
use crate::render::event::{IncrementalStats, RenderEvent, RenderSummary};
use crate::run::Event;
use progress::{Progress, eta_text};

/// How often plain progress lines are printed when stderr is not a terminal.
const PLAIN_EVERY: Duration = Duration::from_secs(5);

/// Steps of the bar (its position is the run's fraction, in thousandths).
const BAR_STEPS: u64 = 1000;

pub struct Reporter {
    quiet: bool,
    tasks: Vec<Task>,
    bar: Option<ProgressBar>,
    started: Instant,
    last_line: Instant,
    progress: Progress,
    /// Whether a phase has been planned (a stock run under `verify` plans none: no progress).
    planned: bool,
    busy: usize,
}

/// What an incremental run measured, in a line: marked, truly changed and re-rendered pixels as
/// percentages of the frames it rendered, and each phase's wall time.
pub fn incremental_line(s: &IncrementalStats) -> String {
    let all = (s.frames as u64 * s.pixels_per_frame).max(1) as f64;
    let pc = |n: u64| 100.0 * n as f64 / all;
    let phases: Vec<String> = s
        .phase_seconds
        .iter()
        .map(|(k, v)| format!("{k} {v:.1} s"))
        .collect();
    let marks = match s.marks.is_exact() {
        true => String::new(),
        false => format!(" (marks: {}, approximate)", s.marks),
    };
    format!(
        "incremental{marks}: {} frame(s), marked {:.1}% of pixels, truly changed {:.1}%, \
         re-rendered {:.1}%; phases: {}",
        s.frames,
        pc(s.marked_pixels),
        pc(s.changed_pixels),
        pc(s.rendered_pixels),
        phases.join("; ")
    )
}

/// What a planner's note says to the user.
fn note_line(n: &PlanNote) -> String {
    match n {
        PlanNote::InOrder { why } => {
            format!("rendering the frames in order on one worker: {why}")
        }
        PlanNote::WholeFrames { why } => format!("rendering whole frames only: {why}"),
        PlanNote::NotIncremental { why } => {
            format!("rendering completely, not incrementally: {why}")
        }
        PlanNote::Auto { why } => format!("rendering incrementally: {why}"),
        PlanNote::Approximate { marks, why } => format!(
            "marking with `{marks}`, an approximation: frames may differ from \
             stock's where it misses {why}"
        ),
        PlanNote::Probes { why } => format!("exact marks: {why}"),
        PlanNote::Paths { why } => format!("exact marks, paths: {why}"),
        PlanNote::FewerWorkers { why } | PlanNote::Reach { why, .. } => why.clone(),
    }
}

/// The progress bar shown on a terminal.
fn progress_bar() -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(BAR_STEPS), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {percent:>3}%  {msg}").expect("a valid template"),
    );
    // Redraw between events, so that the last message shows.
    bar.enable_steady_tick(Duration::from_millis(250));
    bar
}

/// One line for a planned phase, with the number of workers that will actually run: the pool
/// starts no more workers than it has tasks.
pub fn plan_line(frames: usize, tasks: usize, phase: PhaseKind, jobs: usize, mode: Mode) -> String {
    format!(
        "{frames} frame(s): {tasks} {phase} task(s) on {} worker(s), {mode:?} mode",
        jobs.min(tasks)
    )
}

/// The status after the bar: frames written (as they land on disk), busy workers, the ETA.
pub fn status_line(written: usize, frames: usize, busy: usize, eta: Option<f64>) -> String {
    format!(
        "{written}/{frames} frames written, {busy} worker(s) busy, {}",
        eta_text(eta)
    )
}

/// Write to stderr, ignoring errors: a closed stderr must not end (or panic) a run.
fn err_line(text: &str) {
    let mut err = std::io::stderr().lock();
    let _ = err.write_all(text.as_bytes());
}

impl Reporter {
    pub fn new(quiet: bool) -> Reporter {
        Reporter {
            quiet,
            tasks: Vec::new(),
            bar: None,
            started: Instant::now(),
            last_line: Instant::now(),
            progress: Progress::new(1, 1),
            planned: false,
            busy: 0,
        }
    }

    /// What the run renders: `frames` frames (1 for a still) of `frame_pixels` pixels each.
    pub fn start(&mut self, frames: usize, frame_pixels: u64) {
        self.progress = Progress::new(frames, frame_pixels);
        self.started = Instant::now();
    }

    fn say(&self, text: &str) {
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(bar) => bar.println(format!("pipov: {text}")),
            None => err_line(&format!("pipov: {text}\n")),
        }
    }

    /// Text that is shown whatever `--quiet` says (the scene's own output and errors).
    fn show(&self, text: &str) {
        match &self.bar {
            Some(bar) => bar.suspend(|| err_line(text)),
            None => err_line(text),
        }
    }

    fn task_label(&self, id: usize) -> String {
        match self
            .tasks
            .iter()
            .find(|t| t.id == id)
            .and_then(|t| t.frames)
        {
            Some(r) if r.first == r.last => format!("frame {}", r.first),
            Some(r) => format!("frames {}-{}", r.first, r.last),
            None => "the image".into(),
        }
    }

    fn notes_and_bar(&mut self, notes: &[PlanNote]) {
        for n in notes {
            self.say(&note_line(n));
        }
        if self.bar.is_none() && !self.quiet && std::io::stderr().is_terminal() {
            self.bar = Some(progress_bar());
        }
    }

    pub fn event(&mut self, e: &RenderEvent) {
        match e {
            RenderEvent::Planned {
                phase,
                mode,
                frames,
                tasks,
                jobs,
                notes,
            } => {
                // The labels are the current phase's tasks (ids are unique over the run).
                self.tasks = tasks.to_vec();
                self.planned = true;
                self.progress.phase(*phase, tasks);
                self.say(&plan_line(*frames, tasks.len(), *phase, *jobs, *mode));
                self.notes_and_bar(notes);
            }
            // `auto`'s choice plans nothing and changes no label.
            RenderEvent::Chosen { notes, .. } => self.notes_and_bar(notes),
            RenderEvent::Skipped {
                frame,
                path,
                recorded,
            } => {
                self.progress.skipped();
                let why = match recorded {
                    true => "is the frame the manifest recorded (--resume), kept",
                    false => "exists (Continue_Trace), skipped",
                };
                self.say(&format!("frame {frame}: {} {why}", path.display()));
            }
            RenderEvent::Pool(Event::Started { task, .. }) => {
                self.busy += 1;
                // The pool's clock starts with each phase; the progress counts from the run's.
                self.progress
                    .task_started(*task, self.started.elapsed().as_secs_f64());
            }
            RenderEvent::Pool(Event::Succeeded { task, seconds, .. }) => {
                self.busy = self.busy.saturating_sub(1);
                self.progress.task_took(*task, *seconds);
                self.progress.task_done(*task);
            }
            RenderEvent::Pool(Event::Failed {
                task,
                attempt,
                failure,
                will_retry,
                ..
            }) => {
                self.busy = self.busy.saturating_sub(1);
                self.progress.task_stopped(*task);
                if *will_retry {
                    self.say(&format!(
                        "{} (attempt {attempt}): {failure}; retrying",
                        self.task_label(*task)
                    ));
                }
            }
            RenderEvent::FrameWritten { frame, .. } => self.progress.frame_written(*frame),
            RenderEvent::RolledBack { frame } => self.progress.frame_rolled_back(*frame),
            // The scene's own output is shown even with --quiet, as povray shows it.
            RenderEvent::Warning { text } => self.show(&format!("pipov: povray warning: {text}\n")),
            RenderEvent::Debug { text } => self.show(text),
            RenderEvent::RunNote {
                note: PlanNote::FewerWorkers { why },
            } => self.say(why),
            RenderEvent::RunNote {
                note: PlanNote::Reach { why, millis, .. },
            } => self.say(&format!(
                "reach probe, {:.1} s: {why}",
                *millis as f64 / 1000.0
            )),
            RenderEvent::Note { text } => self.say(text),
            RenderEvent::Incremental { stats } => self.say(&incremental_line(stats)),
            _ => {}
        }
        self.update();
    }

    fn update(&mut self) {
        let fraction = self.progress.fraction(self.started.elapsed().as_secs_f64());
        let (written, frames) = self.progress.frames();
        let status = status_line(written, frames, self.busy, self.progress.eta());
        if let Some(bar) = &self.bar {
            bar.set_position((fraction * BAR_STEPS as f64) as u64);
            bar.set_message(status);
        } else if !self.quiet && self.planned && self.last_line.elapsed() >= PLAIN_EVERY {
            self.last_line = Instant::now();
            err_line(&format!(
                "pipov: progress: {:.0}%, {status}\n",
                fraction * 100.0
            ));
        }
    }

    pub fn summary(&mut self, s: &RenderSummary) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
        self.say(&format!(
            "wrote {} frame(s) in {:.2} s ({} task(s), {} worker(s))",
            s.frames_written,
            s.seconds,
            s.tasks,
            s.jobs.min(s.tasks)
        ));
    }

    /// The run ended without a summary (an error): clear the bar.
    pub fn abandon(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plan_line_counts_the_workers_that_run() {
        assert_eq!(
            plan_line(7, 7, PhaseKind::Complete, 100000, Mode::Complete),
            "7 frame(s): 7 complete task(s) on 7 worker(s), Complete mode"
        );
        assert!(
            plan_line(60, 90, PhaseKind::Windows, 8, Mode::Incremental).contains("on 8 worker(s)")
        );
    }

    #[test]
    fn the_incremental_line_gives_percentages_of_the_frames_rendered() {
        let s = IncrementalStats {
            marks: crate::plan::marks::Marks::Exact,
            frames: 2,
            pixels_per_frame: 1000,
            marked_pixels: 500,
            changed_pixels: 100,
            changed_blocks: 3,
            rendered_pixels: 640,
            blocks_per_frame: 4,
            phase_seconds: [("extents".to_string(), 1.25), ("windows".to_string(), 3.0)]
                .into_iter()
                .collect(),
        };
        assert_eq!(
            incremental_line(&s),
            "incremental: 2 frame(s), marked 25.0% of pixels, truly changed 5.0%, re-rendered \
             32.0%; phases: extents 1.2 s; windows 3.0 s"
        );
    }

    #[test]
    fn the_status_says_eta_unknown_until_there_is_a_rate() {
        assert_eq!(
            status_line(0, 60, 6, None),
            "0/60 frames written, 6 worker(s) busy, ETA unknown"
        );
        assert!(status_line(32, 60, 6, Some(12.2)).ends_with("ETA 13 s"));
    }
}
