//! Turning render events into output: text for people (plan notes, retries, warnings, `#debug`
//! text, a progress bar on a terminal or periodic lines elsewhere, a summary) and the JSON run
//! report. The run itself never prints; this is the only place that writes pipov's own messages.

pub mod analysis;
pub mod json;

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::plan::{PlanNote, Task};
use crate::render::{RenderEvent, RenderSummary};
use crate::run::Event;

/// How often plain progress lines are printed when stderr is not a terminal.
const PLAIN_EVERY: Duration = Duration::from_secs(5);

pub struct Reporter {
    quiet: bool,
    tasks: Vec<Task>,
    bar: Option<ProgressBar>,
    started: Instant,
    last_line: Instant,
    pixels_total: u64,
    pixels_done: u64,
    frames_total: usize,
    frames_done: usize,
    busy: usize,
}

impl Reporter {
    pub fn new(quiet: bool) -> Reporter {
        Reporter {
            quiet,
            tasks: Vec::new(),
            bar: None,
            started: Instant::now(),
            last_line: Instant::now(),
            pixels_total: 0,
            pixels_done: 0,
            frames_total: 0,
            frames_done: 0,
            busy: 0,
        }
    }

    fn say(&self, text: &str) {
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(bar) => bar.println(format!("pipov: {text}")),
            None => eprintln!("pipov: {text}"),
        }
    }

    /// Text that is shown whatever `--quiet` says (the scene's own output and errors).
    fn show(&self, text: &str) {
        let write = || {
            let mut err = std::io::stderr().lock();
            let _ = err.write_all(text.as_bytes());
        };
        match &self.bar {
            Some(bar) => bar.suspend(write),
            None => write(),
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
                self.tasks.extend(tasks.iter().cloned());
                self.frames_total = *frames;
                self.pixels_total += tasks.iter().map(|t| t.weight).sum::<u64>();
                if !tasks.is_empty() {
                    self.say(&format!(
                        "{frames} frame(s): {} {phase} task(s) on {jobs} worker(s), {mode:?} mode",
                        tasks.len()
                    ));
                }
                for n in notes.iter() {
                    match n {
                        PlanNote::InOrder { why } => self.say(&format!(
                            "rendering the frames in order on one worker: {why}"
                        )),
                        PlanNote::WholeFrames { why } => {
                            self.say(&format!("rendering whole frames only: {why}"))
                        }
                        PlanNote::NotIncremental { why } => {
                            self.say(&format!("rendering completely, not incrementally: {why}"))
                        }
                        PlanNote::Auto { why } => {
                            self.say(&format!("rendering incrementally: {why}"))
                        }
                        PlanNote::FewerWorkers { why } => self.say(why),
                    }
                }
                if self.bar.is_some() {
                    if let Some(bar) = &self.bar {
                        bar.set_length(self.pixels_total);
                    }
                } else if !self.quiet && std::io::stderr().is_terminal() {
                    let bar = ProgressBar::with_draw_target(
                        Some(self.pixels_total),
                        ProgressDrawTarget::stderr(),
                    );
                    bar.set_style(
                        ProgressStyle::with_template(
                            "{bar:30} {percent:>3}% of pixels  {msg}  ETA {eta}",
                        )
                        .expect("a valid template"),
                    );
                    self.bar = Some(bar);
                }
            }
            RenderEvent::Skipped { frame, path } => {
                self.say(&format!(
                    "frame {frame}: {} exists (Continue_Trace), skipped",
                    path.display()
                ));
            }
            RenderEvent::Pool(Event::Started { .. }) => self.busy += 1,
            RenderEvent::Pool(Event::Succeeded { task, .. }) => {
                self.busy = self.busy.saturating_sub(1);
                self.pixels_done += self
                    .tasks
                    .iter()
                    .find(|t| t.id == *task)
                    .map_or(0, |t| t.weight);
            }
            RenderEvent::Pool(Event::Failed {
                task,
                attempt,
                failure,
                will_retry,
                ..
            }) => {
                self.busy = self.busy.saturating_sub(1);
                if *will_retry {
                    self.say(&format!(
                        "{} (attempt {attempt}): {failure}; retrying",
                        self.task_label(*task)
                    ));
                }
            }
            RenderEvent::FrameWritten { .. } => self.frames_done += 1,
            // The scene's own output is shown even with --quiet, as povray shows it.
            RenderEvent::Warning { text } => self.show(&format!("pipov: povray warning: {text}\n")),
            RenderEvent::Debug { text } => self.show(text),
            RenderEvent::RunNote {
                note: PlanNote::FewerWorkers { why },
            } => self.say(why),
            RenderEvent::Note { text } => self.say(text),
            _ => {}
        }
        self.progress();
    }

    fn progress(&mut self) {
        let status = format!(
            "{}/{} frames, {} worker(s) busy",
            self.frames_done, self.frames_total, self.busy
        );
        if let Some(bar) = &self.bar {
            bar.set_position(self.pixels_done);
            bar.set_message(status);
        } else if !self.quiet && self.pixels_total > 0 && self.last_line.elapsed() >= PLAIN_EVERY {
            self.last_line = Instant::now();
            let done = self.pixels_done as f64 / self.pixels_total as f64;
            let eta = if done > 0.0 {
                format!(
                    "{:.0} s",
                    self.started.elapsed().as_secs_f64() * (1.0 - done) / done
                )
            } else {
                "unknown".into()
            };
            eprintln!(
                "pipov: progress: {status}, {:.0}% of pixels, ETA {eta}",
                done * 100.0
            );
        }
    }

    pub fn summary(&mut self, s: &RenderSummary) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
        self.say(&format!(
            "wrote {} frame(s) in {:.2} s ({} task(s), {} worker(s))",
            s.frames_written, s.seconds, s.tasks, s.jobs
        ));
    }

    /// The run ended without a summary (an error): clear the bar.
    pub fn abandon(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}
