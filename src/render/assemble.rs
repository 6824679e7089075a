//! Turning finished tasks into frames: collect each frame's parts, composite split frames into the
//! container of their first part, commit each frame as soon as it is complete, and write `#debug`
//! text and `+O-` images in frame order.

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use super::RenderError;
use super::commit::Committer;
use crate::image::{self, Rect};
use crate::plan::{Task, Window};
use crate::render::event::RenderEvent;
use crate::render::job::Job;
use crate::run::{Expect, FrameFile, ImageFile, WorkOutput};

struct FrameState {
    expected: usize,
    parts: Vec<(ImageFile, Option<Window>)>,
    /// The task whose `#debug` text stands for this frame (the first part of it).
    debug_task: Option<usize>,
    debug: String,
    done: bool,
    /// The image bytes waiting for their turn on stdout.
    stdout: Option<Vec<u8>>,
}

pub struct Assembler<'a> {
    job: &'a Job,
    order: Vec<Option<i64>>,
    index: HashMap<Option<i64>, usize>,
    states: Vec<FrameState>,
    next_out: usize,
    committer: Committer,
    written: usize,
    warnings_seen: std::collections::HashSet<String>,
    /// Incremental frames are composited onto (a copy of) this reference frame.
    base: Option<image::FrameImage>,
    /// Pixels and 32x32 blocks that differ from the base, over all frames written on it.
    pub changed: Changed,
}

/// How much of the frames written on a reference frame truly differs from it.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Changed {
    pub pixels: u64,
    pub blocks: u64,
}

/// Block size of the changed-block measure (the target's, independent of Render_Block_Size).
pub const CHANGE_BLOCK: u32 = 32;

/// The frames a task renders, in order.
fn task_frames(task: &Task, order: &[Option<i64>]) -> Vec<Option<i64>> {
    match task.frames {
        None => vec![None],
        Some(r) => order
            .iter()
            .copied()
            .filter(|f| f.is_some_and(|n| n >= r.first && n <= r.last))
            .collect(),
    }
}

/// The name POV-Ray gives a frame's image in a worker's output directory.
fn image_name(job: &Job, frame: Option<i64>) -> String {
    let path = job.options.output_path_in(Path::new("."), frame);
    path.file_name()
        .map_or(String::new(), |n| n.to_string_lossy().into_owned())
}

pub(super) fn rect(w: Window) -> Rect {
    Rect {
        x0: w.start_col - 1,
        y0: w.start_row - 1,
        x1: w.end_col,
        y1: w.end_row,
    }
}

/// What a frame task must hand back: every frame's image, whole and of the image's size.
/// Checked by the worker, so that a garbled result is retried like a crash.
pub fn expect(job: &Job, task: &Task) -> Expect {
    let files = task_frames(task, &job.frame_keys())
        .into_iter()
        .map(|frame| FrameFile {
            frame,
            name: image_name(job, frame),
        })
        .collect();
    Expect::Frames {
        files,
        width: job.options.width,
        height: job.options.height,
    }
}

/// Decode a part a worker handed back.
fn decode(part: &ImageFile) -> Result<image::FrameImage, RenderError> {
    image::FrameImage::from_bytes(&part.bytes, Path::new(&part.name))
        .map_err(RenderError::Composite)
}

impl<'a> Assembler<'a> {
    pub fn new(job: &'a Job, frames: &[i64], tasks: &[Task]) -> Assembler<'a> {
        let order: Vec<Option<i64>> = if job.frames.is_empty() {
            vec![None]
        } else {
            frames.iter().map(|&f| Some(f)).collect()
        };
        let index = order.iter().enumerate().map(|(i, f)| (*f, i)).collect();
        let mut states: Vec<FrameState> = order
            .iter()
            .map(|_| FrameState {
                expected: 0,
                parts: Vec::new(),
                debug_task: None,
                debug: String::new(),
                done: false,
                stdout: None,
            })
            .collect();
        // The debug text of a frame comes from its top part; that of a run of frames from the
        // run, kept with its first frame.
        let mut debug_row: Vec<u32> = vec![u32::MAX; order.len()];
        for task in tasks {
            let covered = task_frames(task, &order);
            for (n, f) in covered.iter().enumerate() {
                let Some(i) = order.iter().position(|g| g == f) else {
                    continue;
                };
                let s = &mut states[i];
                s.expected += 1;
                let row = task.window.map_or(0, |w| w.start_row);
                if n == 0 && row < debug_row[i] {
                    debug_row[i] = row;
                    s.debug_task = Some(task.id);
                }
            }
        }
        Assembler {
            job,
            order,
            index,
            states,
            next_out: 0,
            committer: Committer::default(),
            written: 0,
            warnings_seen: Default::default(),
            base: None,
            changed: Changed::default(),
        }
    }

    /// Whether frames are written (false: assembled and counted only, as a farm plan's replay
    /// does).
    pub fn writing(mut self, write: bool) -> Assembler<'a> {
        self.committer.dry = !write;
        self
    }

    pub fn task_done(
        &mut self,
        task: &Task,
        mut output: WorkOutput,
        on_event: &mut dyn FnMut(RenderEvent),
    ) -> Result<(), RenderError> {
        for frame in task_frames(task, &self.order) {
            self.part_done(task, &mut output, frame, on_event)?;
        }
        self.flush(on_event)
    }

    fn part_done(
        &mut self,
        task: &Task,
        output: &mut WorkOutput,
        frame: Option<i64>,
        on_event: &mut dyn FnMut(RenderEvent),
    ) -> Result<(), RenderError> {
        let Some(&i) = self.index.get(&frame) else {
            return Ok(());
        };
        let name = image_name(self.job, frame);
        let part = output
            .take_image(&name)
            .ok_or(RenderError::ImageMissing { name, frame })?;
        let s = &mut self.states[i];
        if s.debug_task == Some(task.id) {
            s.debug = output.debug.clone();
            self.warnings(&output.warnings, on_event);
        }
        let s = &mut self.states[i];
        s.parts.push((part, task.window));
        if s.parts.len() == s.expected {
            self.finish_frame(i, on_event)?;
        }
        Ok(())
    }

    /// Composite every frame onto `base` (a reference frame); frames no task covers are the
    /// reference itself, and are written now, with `debug` as their `#debug` text.
    pub fn set_base(
        &mut self,
        base: image::FrameImage,
        debug: &std::collections::BTreeMap<i64, String>,
        on_event: &mut dyn FnMut(RenderEvent),
    ) -> Result<(), RenderError> {
        self.base = Some(base);
        for (i, f) in self.order.iter().enumerate() {
            self.states[i].debug_task = None;
            if let Some(text) = f.and_then(|n| debug.get(&n)) {
                self.states[i].debug = text.clone();
            }
        }
        for i in 0..self.order.len() {
            if self.states[i].expected == 0 {
                self.finish_frame(i, on_event)?;
            }
        }
        self.flush(on_event)
    }

    fn finish_frame(
        &mut self,
        i: usize,
        on_event: &mut dyn FnMut(RenderEvent),
    ) -> Result<(), RenderError> {
        let frame = self.order[i];
        let s = &mut self.states[i];
        let whole = s.parts.iter().position(|(_, w)| w.is_none());
        let parts = std::mem::take(&mut s.parts);
        let err = RenderError::Composite;
        let bytes = if let (Some(_), Some(i)) = (&self.base, whole) {
            // A frame rendered completely among incremental ones.
            parts.into_iter().nth(i).expect("the whole part").0.bytes
        } else if let Some(base) = &self.base {
            let mut img = base.clone();
            for (part, window) in &parts {
                let w = window.expect("incremental parts have windows");
                img.copy_rect_from(&decode(part)?, rect(w)).map_err(err)?;
            }
            let diff = image::Mask::from_difference(&img, base).map_err(err)?;
            self.changed.pixels += diff.count();
            self.changed.blocks += diff.blocks(CHANGE_BLOCK).count() as u64;
            img.encode().map_err(err)?
        } else if let [(_, None)] = parts.as_slice() {
            parts.into_iter().next().expect("one part").0.bytes
        } else {
            let mut parts = parts;
            parts.sort_by_key(|(_, w)| w.map(|w| (w.start_row, w.start_col)));
            let mut base = decode(&parts[0].0)?;
            for (part, window) in &parts[1..] {
                let w = window.expect("split frames have windows");
                base.copy_rect_from(&decode(part)?, rect(w)).map_err(err)?;
            }
            base.encode().map_err(err)?
        };
        s.done = true;
        let out = &self.job.options.output;
        if out.to_stdout {
            s.stdout = Some(bytes);
            on_event(RenderEvent::FrameWritten { frame, path: None });
        } else if out.to_file {
            let path = self.job.final_path(frame).expect("file output has a name");
            self.committer
                .commit_bytes(frame.unwrap_or(i64::MIN), &path, &bytes)?;
            // Stock deletes the frame's render state file when the frame is done; one left by
            // an interrupted stock `+C` run would otherwise stay.
            let _ = std::fs::remove_file(crate::options::render_state_path(&path));
            on_event(RenderEvent::FrameWritten {
                frame,
                path: Some(&path),
            });
        } else {
            on_event(RenderEvent::FrameWritten { frame, path: None });
        }
        self.written += 1;
        Ok(())
    }

    /// `#debug` text and stdout images go out in frame order.
    fn flush(&mut self, on_event: &mut dyn FnMut(RenderEvent)) -> Result<(), RenderError> {
        while self.next_out < self.states.len() && self.states[self.next_out].done {
            let s = &mut self.states[self.next_out];
            if self.job.options.debug_console && !s.debug.is_empty() {
                on_event(RenderEvent::Debug { text: &s.debug });
            }
            if let Some(bytes) = s.stdout.take() {
                let mut out = std::io::stdout().lock();
                out.write_all(&bytes)
                    .and_then(|_| out.flush())
                    .map_err(RenderError::Stdout)?;
            }
            self.next_out += 1;
        }
        Ok(())
    }

    /// A task failed for good. For a run of frames, keep the frames it completed (as stock
    /// would have) and return the first frame it did not complete.
    pub fn salvage(
        &mut self,
        task: &Task,
        mut output: WorkOutput,
        on_event: &mut dyn FnMut(RenderEvent),
    ) -> Result<Option<i64>, RenderError> {
        let frames = task_frames(task, &self.order);
        self.warnings(&output.warnings, on_event);
        if frames.len() > 1 {
            let debug = output.debug.clone();
            for &frame in &frames {
                // The worker handed back the frames the run finished, in order.
                if output.image(&image_name(self.job, frame)).is_none() {
                    self.flush(on_event)?;
                    if self.job.options.debug_console && !debug.is_empty() {
                        on_event(RenderEvent::Debug { text: &debug });
                    }
                    return Ok(frame);
                }
                if let Some(&i) = self.index.get(&frame) {
                    self.states[i].debug_task = None;
                }
                self.part_done(task, &mut output, frame, on_event)?;
            }
        }
        let first = frames.first().copied().flatten();
        Ok(if task.frames.is_some() { first } else { None })
    }

    /// Each warning POV-Ray gave, once per run (stock repeats them every frame).
    fn warnings(&mut self, text: &str, on_event: &mut dyn FnMut(RenderEvent)) {
        for w in crate::run::parse_warnings(text) {
            if self.warnings_seen.insert(w.clone()) {
                on_event(RenderEvent::Warning { text: &w });
            }
        }
    }

    /// Frames at and after `first` go back to what they were before this run (each reported,
    /// so that the report lists only what is on disk).
    pub fn roll_back_from(&mut self, first: i64, on_event: &mut dyn FnMut(RenderEvent)) {
        for f in self.committer.roll_back_from(first) {
            let frame = (f != i64::MIN || !self.job.frames.is_empty()).then_some(f);
            on_event(RenderEvent::RolledBack { frame });
        }
    }

    /// Keep the frames before the first one not written (stock keeps the frames before the one
    /// it failed at) and put back what the frames from there on replaced.
    pub fn roll_back_unfinished(&mut self, on_event: &mut dyn FnMut(RenderEvent)) {
        if let Some(i) = self.states.iter().position(|s| !s.done) {
            self.roll_back_from(self.order[i].unwrap_or(i64::MIN), on_event);
        }
    }

    /// How many of `frames` are not written yet.
    pub fn frames_left(&self, frames: &[i64]) -> usize {
        frames
            .iter()
            .filter(|&&f| {
                self.index
                    .get(&Some(f))
                    .is_none_or(|&i| !self.states[i].done)
            })
            .count()
    }

    /// The tasks that ran are in, and the others were dropped: keep the frames written and
    /// return them; the rest are left to another run. Their `#debug` text and stdout images
    /// still go out (in frame order as long as the frames left come last, as they do when
    /// the tasks dropped are the last ones queued).
    pub fn finish_done(
        &mut self,
        on_event: &mut dyn FnMut(RenderEvent),
    ) -> Result<Vec<i64>, RenderError> {
        // Every frame before `next_out` is done, so `next_out` still counts the frames flushed.
        let (order, states): (Vec<Option<i64>>, Vec<FrameState>) = self
            .order
            .drain(..)
            .zip(std::mem::take(&mut self.states))
            .filter(|(_, s)| s.done)
            .unzip();
        self.index = order.iter().enumerate().map(|(i, f)| (*f, i)).collect();
        self.order = order;
        self.states = states;
        self.flush(on_event)?;
        self.committer.finish();
        Ok(self.order.iter().flatten().copied().collect())
    }

    /// All tasks are in: check every frame was written; returns how many were.
    pub fn finish(&mut self) -> Result<usize, RenderError> {
        if let Some(i) = self.states.iter().position(|s| !s.done) {
            return Err(RenderError::NeverCompleted {
                frame: self.order[i],
            });
        }
        self.committer.finish();
        Ok(self.written)
    }
}
