//! Turning render events into text for people: plan notes, retries, `#debug` text, a summary.
//! The run itself never prints; this is the only place that writes pipov's own messages.

use std::io::Write;

use crate::plan::{PlanNote, Task};
use crate::render::{RenderEvent, RenderSummary};
use crate::run::Event;

pub struct Reporter {
    quiet: bool,
    tasks: Vec<Task>,
}

impl Reporter {
    pub fn new(quiet: bool) -> Reporter {
        Reporter {
            quiet,
            tasks: Vec::new(),
        }
    }

    fn say(&self, text: &str) {
        if !self.quiet {
            eprintln!("pipov: {text}");
        }
    }

    fn task_label(&self, id: usize) -> String {
        match self.tasks.get(id).and_then(|t| t.frames) {
            Some(r) if r.first == r.last => format!("frame {}", r.first),
            Some(r) => format!("frames {}-{}", r.first, r.last),
            None => "the image".into(),
        }
    }

    pub fn event(&mut self, e: &RenderEvent) {
        match e {
            RenderEvent::Planned {
                mode,
                frames,
                tasks,
                jobs,
                notes,
            } => {
                self.tasks = tasks.to_vec();
                self.say(&format!(
                    "{frames} frame(s) in {} task(s) on {jobs} worker(s), {mode:?} mode",
                    tasks.len()
                ));
                for n in notes.iter() {
                    match n {
                        PlanNote::InOrder { why } => self.say(&format!(
                            "rendering the frames in order on one worker: {why}"
                        )),
                        PlanNote::WholeFrames { why } => {
                            self.say(&format!("rendering whole frames only: {why}"))
                        }
                    }
                }
            }
            RenderEvent::Skipped { frame, path } => {
                self.say(&format!(
                    "frame {frame}: {} exists (Continue_Trace), skipped",
                    path.display()
                ));
            }
            RenderEvent::Pool(Event::Failed {
                task,
                attempt,
                failure,
                will_retry: true,
                ..
            }) => {
                self.say(&format!(
                    "{} (attempt {attempt}): {failure}; retrying",
                    self.task_label(*task)
                ));
            }
            // The scene's own output is shown even with --quiet, as povray shows it.
            RenderEvent::Warning { text } => eprintln!("pipov: povray warning: {text}"),
            RenderEvent::Debug { text } => {
                let mut err = std::io::stderr().lock();
                let _ = err.write_all(text.as_bytes());
            }
            _ => {}
        }
    }

    pub fn summary(&self, s: &RenderSummary) {
        self.say(&format!(
            "wrote {} frame(s) in {:.2} s ({} task(s), {} worker(s))",
            s.frames_written, s.seconds, s.tasks, s.jobs
        ));
    }
}
