//! What `pipov bench` tells the person running it, on standard error: a progress bar over its
//! steps on a terminal, a line per step elsewhere, nothing with `--quiet`. The bench itself only
//! emits [`BenchEvent`]s.

use std::io::{IsTerminal, Write};
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// What the bench is doing.
#[derive(Debug, Clone, PartialEq)]
pub enum BenchEvent {
    /// The bench has `steps` steps (renders, comparisons, the charts).
    Started { steps: usize },
    /// Step `what` begins.
    Step { what: String },
    /// Every step is done.
    Finished,
}

pub struct BenchProgress {
    bar: Option<ProgressBar>,
    lines: bool,
    step: usize,
    steps: usize,
}

impl BenchProgress {
    pub fn new(quiet: bool) -> BenchProgress {
        let terminal = std::io::stderr().is_terminal();
        let bar = (!quiet && terminal).then(|| {
            let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template("{bar:30} {pos}/{len} {elapsed_precise} {msg}")
                    .expect("a valid template"),
            );
            bar.enable_steady_tick(Duration::from_millis(250));
            bar
        });
        BenchProgress {
            bar,
            lines: !quiet && !terminal,
            step: 0,
            steps: 0,
        }
    }

    pub fn event(&mut self, e: &BenchEvent) {
        match e {
            // A matrix starts a bench per scene: each counts its own steps.
            BenchEvent::Started { steps } => {
                (self.step, self.steps) = (0, *steps);
                if let Some(bar) = &self.bar {
                    bar.set_length(*steps as u64);
                }
            }
            BenchEvent::Step { what } => {
                self.step += 1;
                if let Some(bar) = &self.bar {
                    bar.set_position(self.step.saturating_sub(1) as u64);
                    bar.set_message(what.clone());
                }
                if self.lines {
                    let _ = writeln!(
                        std::io::stderr(),
                        "bench [{}/{}] {what}",
                        self.step,
                        self.steps
                    );
                }
            }
            BenchEvent::Finished => self.finish(),
        }
    }

    /// Clear the bar (also when the bench failed).
    pub fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}
