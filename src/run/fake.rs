//! A stand-in executor for unit tests of everything above `run`: no POV-Ray, the same pool
//! (hand-out order, retries, cancel and drop, events), each attempt's output made up by a
//! function of the task and the attempt number, so that a test can inject any failure.
//! [`FakeScene`] makes up the output of frame tasks: images of the right size for each task's
//! frames and window, `#debug` text and statistics.

use std::future::Future;
use std::pin::Pin;
use std::sync::Arc;

use super::executor::{Executor, worker_builder};
use super::failure::Failure;
use super::pool::{Attempt, Attempted, Attempter, Pool, PoolConfig};
use super::work::{Expect, ImageFile, WorkOutput, WorkTask};
use crate::plan::Window;

/// A window as (x0, y0, x1, y1), 0-based, end exclusive.
fn rect(window: Option<Window>, width: u32, height: u32) -> (u32, u32, u32, u32) {
    window.map_or((0, 0, width, height), |w| {
        (w.start_col - 1, w.start_row - 1, w.end_col, w.end_row)
    })
}

/// What an attempt hands back: its output, and its failure if it failed (the output is then
/// what it finished).
#[derive(Debug, Clone)]
pub struct FakeResult {
    pub output: WorkOutput,
    pub failure: Option<Failure>,
}

impl FakeResult {
    pub fn ok(output: WorkOutput) -> FakeResult {
        FakeResult {
            output,
            failure: None,
        }
    }

    pub fn failed(failure: Failure, output: WorkOutput) -> FakeResult {
        FakeResult {
            output,
            failure: Some(failure),
        }
    }
}

type Answer = dyn Fn(&WorkTask, u32) -> FakeResult + Send + Sync;

/// The fake executor: `answer(task, attempt)` is each attempt's result (attempts count from 1).
#[derive(Clone)]
pub struct Fake {
    answer: Arc<Answer>,
}

impl Fake {
    pub fn new(answer: impl Fn(&WorkTask, u32) -> FakeResult + Send + Sync + 'static) -> Fake {
        Fake {
            answer: Arc::new(answer),
        }
    }
}

impl std::fmt::Debug for Fake {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Fake")
    }
}

impl Executor for Fake {
    fn start(&self, tasks: Vec<WorkTask>, config: PoolConfig) -> Pool {
        // The command lines are the local executor's, so that events carry them.
        let build = worker_builder(&config);
        Pool::start(tasks, config, build, Arc::new(self.clone()))
    }
}

impl Attempter for Fake {
    fn attempt(&self, a: Attempt) -> Pin<Box<dyn Future<Output = Attempted> + Send>> {
        let answer = self.answer.clone();
        Box::pin(async move {
            // Let the pool hand out other tasks and read control requests in between.
            tokio::task::yield_now().await;
            let r = answer(&a.work, a.number);
            Attempted {
                output: r.output,
                result: r.failure.map_or(Ok(()), Err),
            }
        })
    }
}

/// A made-up animation: every frame `width` x `height`, pixel (x, y) of frame f (0-based,
/// None for a still) is `pixel(f, x, y)`.
#[derive(Clone)]
pub struct FakeScene {
    pub width: u32,
    pub height: u32,
    pub pixel: fn(Option<i64>, u32, u32) -> [u8; 3],
}

impl FakeScene {
    /// The whole frame, as a PNG file's bytes.
    pub fn frame(&self, frame: Option<i64>) -> Vec<u8> {
        self.png(frame, (0, 0, self.width, self.height))
    }

    /// A PNG of the image's size with `frame`'s pixels inside `window` (the whole image if
    /// None) and black outside, as POV-Ray writes a window.
    pub fn window(&self, frame: Option<i64>, window: Option<Window>) -> Vec<u8> {
        self.png(frame, rect(window, self.width, self.height))
    }

    /// A PNG of the image's size with `frame`'s pixels inside `rect` (x0, y0, x1, y1; 0-based,
    /// end exclusive) and black outside.
    fn png(&self, frame: Option<i64>, rect: (u32, u32, u32, u32)) -> Vec<u8> {
        let (x0, y0, x1, y1) = rect;
        let img = ::image::RgbImage::from_fn(self.width, self.height, |x, y| {
            let inside = x >= x0 && x < x1 && y >= y0 && y < y1;
            ::image::Rgb(if inside {
                (self.pixel)(frame, x, y)
            } else {
                [0, 0, 0]
            })
        });
        let mut bytes = Vec::new();
        img.write_to(
            &mut std::io::Cursor::new(&mut bytes),
            ::image::ImageFormat::Png,
        )
        .expect("a PNG encodes in memory");
        bytes
    }

    /// The output of a task that renders frames (`Expect::Frames`): an image per frame with
    /// the task's window rendered, `#debug` text `frame N` per frame, and POV-Ray's statistics
    /// (a microsecond a pixel). Other tasks get empty output.
    pub fn render(&self, work: &WorkTask) -> WorkOutput {
        let Expect::Frames { files, .. } = &work.expect else {
            return WorkOutput::default();
        };
        let rect = work
            .task
            .window
            .map_or((0, 0, self.width, self.height), |w| {
                (w.start_col - 1, w.start_row - 1, w.end_col, w.end_row)
            });
        let pixels = u64::from(rect.2 - rect.0) * u64::from(rect.3 - rect.1);
        let mut out = WorkOutput::default();
        for f in files {
            out.images.push(ImageFile {
                name: f.name.clone(),
                frame: f.frame,
                bytes: self.png(f.frame, rect),
            });
            out.debug
                .push_str(&format!("frame {}\n", f.frame.map_or(0, |n| n)));
            out.stderr.push_str(&format!(
                "  Trace Time:       0 hours  0 minutes  0 seconds (0.001 seconds)\n\
                 \x20             using 1 thread(s) with {:.6} CPU-seconds total\n",
                pixels as f64 * 1e-6
            ));
        }
        out
    }
}
