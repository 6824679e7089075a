//! `pipov bound`: the best any marking could do for incremental rendering of a scene with stock
//! POV-Ray. Every STEP-th frame is rendered by stock POV-Ray (`+WT1`) and compared with the
//! static reference frame (pipov's incremental static pass); each 32x32 render block that truly
//! differs is then rendered alone, in a POV-Ray run of its own, and only POV-Ray's own trace CPU
//! time is counted (no start-up, no parsing, no marking pass, a perfect cover). The bound is
//! that, with the reference frame's share, against the same frames rendered whole. CPU seconds,
//! so that parallel runs do not skew it.
//!
//! It measures and writes nothing of the user's: every image goes to a private scratch
//! directory, removed at the end.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::image::{FrameImage, ImageError, Mask};
use crate::passes::{self, Variant};
use crate::plan::{FrameRange, Task, TaskIds, Window};
use crate::render::RenderError;
use crate::render::event::RenderEvent;
use crate::render::job::Job;
use crate::run::{
    Control, Event, Executor, Expect, Failure, ImageFile, POVRAY_STARTUP, PoolConfig, PoolOutcome,
    WorkOutput, WorkTask, WorkerArgs,
};

/// The side of the blocks counted as changed and rendered alone (POV-Ray's default render
/// block, and the measure the target is set in).
pub const BLOCK: u32 = 32;

/// What `bound` is asked to do.
#[derive(Debug, Clone)]
pub struct BoundConfig {
    pub povray: PathBuf,
    /// Measure every `step`-th frame (at least 1).
    pub step: usize,
    /// POV-Ray processes at once.
    pub jobs: usize,
    /// What carries the runs out (`run::local()`: POV-Ray processes here).
    pub executor: std::sync::Arc<dyn Executor>,
}

/// What `bound` measured, and the bound. CPU times are POV-Ray's trace stage only, in seconds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bound {
    /// The scene's input file.
    pub scene: PathBuf,
    pub step: usize,
    /// Frames of the animation.
    pub frames: usize,
    /// The frames measured.
    pub measured: Vec<i64>,
    pub blocks_per_frame: u64,
    /// Blocks that differ from the reference frame, over the measured frames.
    pub changed_blocks: u64,
    /// The measured frames rendered whole.
    pub frames_cpu: f64,
    /// The static reference frame, rendered once.
    pub reference_cpu: f64,
    /// Every changed block, each rendered alone.
    pub blocks_cpu: f64,
    /// Changed blocks as a fraction of the measured frames' blocks.
    pub changed_fraction: f64,
    /// (the reference's share of the measured frames + the blocks alone) / the frames whole.
    pub bound: f64,
    /// The target for incremental rendering: (changed fraction + 0.15) x complete.
    pub target: f64,
}

/// The trace CPU seconds `bound` measured, each in POV-Ray's own statistics.
#[derive(Debug, Clone, Copy)]
struct TraceCpu {
    /// The measured frames rendered whole.
    frames: f64,
    /// The static reference frame, rendered once.
    reference: f64,
    /// Every changed block, each rendered alone.
    blocks: f64,
}

impl Bound {
    /// The figures and what follows from them.
    fn new(
        scene: PathBuf,
        step: usize,
        frames: usize,
        measured: Vec<i64>,
        blocks_per_frame: u64,
        changed_blocks: u64,
        cpu: TraceCpu,
    ) -> Bound {
        let TraceCpu {
            frames: frames_cpu,
            reference: reference_cpu,
            blocks: blocks_cpu,
        } = cpu;
        let n = measured.len();
        let changed_fraction = changed_blocks as f64 / (n as u64 * blocks_per_frame).max(1) as f64;
        let bound =
            (reference_cpu * n as f64 / frames.max(1) as f64 + blocks_cpu) / frames_cpu.max(1e-9);
        Bound {
            scene,
            step,
            frames,
            measured,
            blocks_per_frame,
            changed_blocks,
            frames_cpu,
            reference_cpu,
            blocks_cpu,
            changed_fraction,
            bound,
            target: changed_fraction + 0.15,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum BoundError {
    #[error("bound needs an animation; {0} is a still")]
    Still(PathBuf),
    #[error("no static reference frame for this scene: {0}")]
    NoReference(String),
    #[error("cannot write the static scene in {dir}: {source}")]
    StaticScene {
        dir: PathBuf,
        source: std::io::Error,
    },
    #[error("{what}: {failure}")]
    Povray { what: String, failure: Failure },
    #[error("{what}: POV-Ray printed no trace time (are its statistics off? -GS)")]
    NoTraceTime { what: String },
    #[error("{what}: {why}")]
    Output { what: String, why: String },
    #[error(transparent)]
    Image(#[from] ImageError),
    #[error(transparent)]
    Render(#[from] RenderError),
}

/// Every `step`-th of `frames`: the `step`-th, the `2 step`-th, ... (frames 5, 10, ... of 1-50
/// for 5), so that frames spread over the animation; the first if there are fewer.
pub fn measured_frames(frames: &[i64], step: usize) -> Vec<i64> {
    let step = step.max(1);
    let picked: Vec<i64> = frames
        .iter()
        .skip(step - 1)
        .step_by(step)
        .copied()
        .collect();
    if picked.is_empty() {
        frames.first().copied().into_iter().collect()
    } else {
        picked
    }
}

/// POV-Ray's trace CPU seconds in its console text: the "using N thread(s) with X CPU-seconds
/// total" line after each "Trace Time:" (not parsing, bounding, photons or radiosity), summed
/// over frames; None if there is none.
pub fn trace_cpu_seconds(text: &str) -> Option<f64> {
    let mut total = None;
    let mut after_trace = false;
    for line in text.lines() {
        if line.contains("Trace Time:") {
            after_trace = true;
        }
        let Some(rest) = line.split(" with ").nth(1) else {
            continue;
        };
        let Some(v) = rest
            .trim_end()
            .strip_suffix("CPU-seconds total")
            .and_then(|v| v.trim().parse::<f64>().ok())
        else {
            continue;
        };
        if after_trace {
            *total.get_or_insert(0.0) += v;
        }
        after_trace = false;
    }
    total
}

/// The windows (1-based, inclusive, clipped to the image) of the blocks where `mask` is set.
pub fn changed_windows(mask: &Mask, width: u32, height: u32) -> Vec<Window> {
    let blocks = mask.blocks(BLOCK);
    let mut out = Vec::new();
    for row in 0..blocks.rows {
        for col in 0..blocks.columns {
            if blocks.get(col, row) {
                out.push(Window {
                    start_row: row * BLOCK + 1,
                    end_row: ((row + 1) * BLOCK).min(height),
                    start_col: col * BLOCK + 1,
                    end_col: ((col + 1) * BLOCK).min(width),
                });
            }
        }
    }
    out
}

/// Measure the bound for `job` (an animation whose static part pipov can write).
pub fn measure(
    job: &Job,
    cfg: &BoundConfig,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<Bound, BoundError> {
    let o = &job.options;
    if job.frames.is_empty() {
        return Err(BoundError::Still(o.input_file.clone()));
    }
    let analysis = crate::render::eligibility(job).map_err(BoundError::NoReference)?;
    let povray = crate::run::povray_program(&cfg.povray).map_err(RenderError::from)?;
    let scratch = crate::run::scratch_dir().map_err(RenderError::from)?;
    let s = scratch.path();
    let static_dir = s.join("static");
    let static_main = passes::write_variant(&job.scene, &analysis, &Variant::Static, &static_dir)
        .map_err(|source| BoundError::StaticScene {
        dir: static_dir.clone(),
        source,
    })?;
    let worker = WorkerArgs {
        povray,
        cwd: job.env.cwd.clone(),
        user_args: o.args.clone(),
        animation: true,
    };
    let measured = measured_frames(&job.frames, cfg.step);
    let mut ids = TaskIds::default();
    let whole = |ids: &mut TaskIds, f: i64| Task {
        id: ids.next_id(),
        frames: Some(FrameRange { first: f, last: f }),
        window: None,
        weight: 1,
    };

    // The reference frame (the static scene, as at the first frame) and the measured frames,
    // whole.
    let reference = whole(&mut ids, job.frames[0]);
    let mut tasks = vec![reference.clone()];
    tasks.extend(measured.iter().map(|&f| whole(&mut ids, f)));
    on_event(RenderEvent::Note {
        text: &format!(
            "bound: the static reference frame and {} of {} frames (every {}), stock +WT1",
            measured.len(),
            job.frames.len(),
            cfg.step
        ),
    });
    let work = whole_frames_work(&tasks, reference.id, &static_main);
    let mut cpu: BTreeMap<usize, f64> = BTreeMap::new();
    let images = render_whole(cfg, work, &worker, &s.join("frames"), on_event, &mut cpu)?;
    let decode = |f: &ImageFile| FrameImage::from_bytes(&f.bytes, Path::new(&f.name));
    let reference_image = decode(&images[&reference.id])?;
    let (width, height) = (reference_image.width(), reference_image.height());

    let block_tasks = changed_blocks(&tasks[1..], &images, &reference_image, &mut ids)?;
    drop(reference_image);
    on_event(RenderEvent::Note {
        text: &format!(
            "bound: {} changed {BLOCK}x{BLOCK} block(s), each rendered alone",
            block_tasks.len()
        ),
    });
    let work = block_tasks
        .iter()
        .map(|t| WorkTask::frames(t.clone(), Expect::OneImage))
        .collect();
    run_tasks(
        cfg.executor.as_ref(),
        work,
        cfg.jobs,
        &worker,
        &s.join("blocks"),
        on_event,
        // The blocks' images are not needed.
        &mut |t, out| {
            cpu.insert(t.id, trace_cpu(&out, &describe(t))?);
            Ok(())
        },
    )?;
    let frames_cpu = tasks[1..].iter().map(|t| cpu[&t.id]).sum();
    let blocks_cpu = block_tasks.iter().map(|t| cpu[&t.id]).sum();
    Ok(Bound::new(
        o.input_file.clone(),
        cfg.step,
        job.frames.len(),
        measured,
        u64::from(width.div_ceil(BLOCK)) * u64::from(height.div_ceil(BLOCK)),
        block_tasks.len() as u64,
        TraceCpu {
            frames: frames_cpu,
            reference: cpu[&reference.id],
            blocks: blocks_cpu,
        },
    ))
}

/// The tasks of the whole frames: the reference frame's (`reference`) renders the static
/// scene `static_main`, the measured frames' the scene itself.
fn whole_frames_work(tasks: &[Task], reference: usize, static_main: &Path) -> Vec<WorkTask> {
    let static_arg = format!("+I{}", static_main.display());
    tasks
        .iter()
        .map(|t| WorkTask {
            task: t.clone(),
            pass_args: match t.id == reference {
                true => vec![static_arg.clone()],
                false => Vec::new(),
            },
            expect: Expect::OneImage,
            idle: false,
        })
        .collect()
}

/// Render the whole frames of `work`, each to exactly one image, each task's trace CPU seconds
/// kept in `cpu`; the images, by task id.
fn render_whole(
    cfg: &BoundConfig,
    work: Vec<WorkTask>,
    worker: &WorkerArgs,
    scratch: &Path,
    on_event: &mut dyn FnMut(RenderEvent),
    cpu: &mut BTreeMap<usize, f64>,
) -> Result<BTreeMap<usize, ImageFile>, BoundError> {
    let mut images: BTreeMap<usize, ImageFile> = BTreeMap::new();
    run_tasks(
        cfg.executor.as_ref(),
        work,
        cfg.jobs,
        worker,
        scratch,
        on_event,
        &mut |t, mut out| {
            cpu.insert(t.id, trace_cpu(&out, &describe(t))?);
            match out.images.len() {
                1 => images.insert(t.id, out.images.remove(0)),
                n => return Err(output(t, format!("expected exactly one image, found {n}"))),
            };
            Ok(())
        },
    )?;
    Ok(images)
}

/// Each changed block of each measured frame (`frames`, their `images` by task id) against
/// the `reference`, as a task of its own, numbered by `ids`.
fn changed_blocks(
    frames: &[Task],
    images: &BTreeMap<usize, ImageFile>,
    reference: &FrameImage,
    ids: &mut TaskIds,
) -> Result<Vec<Task>, BoundError> {
    let decode = |f: &ImageFile| FrameImage::from_bytes(&f.bytes, Path::new(&f.name));
    let (width, height) = (reference.width(), reference.height());
    let mut block_tasks = Vec::new();
    for t in frames {
        let frame: FrameImage = decode(&images[&t.id])?;
        let mask = Mask::from_difference(&frame, reference)?;
        for w in changed_windows(&mask, width, height) {
            block_tasks.push(Task {
                id: ids.next_id(),
                frames: t.frames,
                window: Some(w),
                weight: w.pixels(),
            });
        }
    }
    Ok(block_tasks)
}

/// A task in words, for errors.
fn describe(t: &Task) -> String {
    let frame = t.frames.map_or(0, |r| r.first);
    match t.window {
        Some(w) => format!(
            "frame {frame}, block rows {}-{} columns {}-{}",
            w.start_row, w.end_row, w.start_col, w.end_col
        ),
        None => format!("frame {frame}"),
    }
}

fn output(t: &Task, why: String) -> BoundError {
    BoundError::Output {
        what: describe(t),
        why,
    }
}

fn trace_cpu(out: &WorkOutput, what: &str) -> Result<f64, BoundError> {
    trace_cpu_seconds(&out.stderr).ok_or_else(|| BoundError::NoTraceTime {
        what: what.to_string(),
    })
}

/// Run `tasks` on `executor`, `done` getting each finished one and its output; the
/// first task that fails for good stops the rest.
fn run_tasks(
    executor: &dyn Executor,
    tasks: Vec<WorkTask>,
    jobs: usize,
    worker: &WorkerArgs,
    scratch: &Path,
    on_event: &mut dyn FnMut(RenderEvent),
    done: &mut dyn FnMut(&Task, WorkOutput) -> Result<(), BoundError>,
) -> Result<(), BoundError> {
    if tasks.is_empty() {
        return Ok(());
    }
    let jobs = jobs.max(1);
    let by_id: BTreeMap<usize, Task> = tasks.iter().map(|t| (t.task.id, t.task.clone())).collect();
    let config = PoolConfig {
        jobs,
        max_attempts: 3,
        task_timeout: None,
        scratch: scratch.to_path_buf(),
        stagger: POVRAY_STARTUP / jobs as u32,
        worker: worker.clone(),
    };
    let pool = executor.start(tasks, config);
    let control = pool.control.clone();
    let mut error = None;
    for event in pool.events.iter() {
        on_event(RenderEvent::Pool(&event));
        let result = match event {
            Event::Succeeded { task, output, .. } if error.is_none() => done(&by_id[&task], output),
            Event::Failed {
                task,
                failure,
                will_retry: false,
                ..
            } if failure != Failure::Cancelled => Err(BoundError::Povray {
                what: describe(&by_id[&task]),
                failure,
            }),
            _ => Ok(()),
        };
        if let Err(e) = result {
            error.get_or_insert(e);
            let _ = control.send(Control::Cancel(Box::new(|_| true)));
        }
    }
    drop(control);
    if let PoolOutcome::Interrupted(_) = pool.join() {
        return Err(RenderError::Interrupted.into());
    }
    error.map_or(Ok(()), Err)
}

/// The bound in words.
pub fn format_bound(b: &Bound) -> String {
    format!(
        "{}: {} of {} frames measured (every {}); POV-Ray's trace CPU seconds: the frames whole \
         {:.2} s, the reference frame {:.2} s; changed {BLOCK}x{BLOCK} blocks {:.3} of the image, \
         rendered alone {:.2} s ({:.3} of whole)\nbound {:.3} x complete (the reference frame's \
         share and the changed blocks alone); target (changed blocks + 0.15) {:.3} x complete\n",
        b.scene.display(),
        b.measured.len(),
        b.frames,
        b.step,
        b.frames_cpu,
        b.reference_cpu,
        b.changed_fraction,
        b.blocks_cpu,
        b.blocks_cpu / b.frames_cpu.max(1e-9),
        b.bound,
        b.target,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_step_th_frame_is_measured() {
        let frames: Vec<i64> = (1..=12).collect();
        assert_eq!(measured_frames(&frames, 5), [5, 10]);
        assert_eq!(measured_frames(&frames, 1), frames);
        assert_eq!(measured_frames(&frames, 12), [12]);
        // Fewer frames than the step: the first.
        assert_eq!(measured_frames(&frames[..3], 5), [1]);
        assert_eq!(measured_frames(&[], 5), Vec::<i64>::new());
    }

    #[test]
    fn only_the_trace_stage_counts() {
        let text = "\
Parser Time
  Parse Time:       0 hours  0 minutes  0 seconds (0.101 seconds)
              using 1 thread(s) with 0.100 CPU-seconds total
  Bounding Time:    0 hours  0 minutes  0 seconds (0.000 seconds)
              using 1 thread(s) with 0.003 CPU-seconds total
Render Time:
  Photon Time:      No photons
  Radiosity Time:   No radiosity
  Trace Time:       0 hours  0 minutes  1 seconds (1.234 seconds)
              using 1 thread(s) with 1.250 CPU-seconds total
  Trace Time:       0 hours  0 minutes  0 seconds (0.500 seconds)
              using 1 thread(s) with 0.500 CPU-seconds total
";
        assert_eq!(trace_cpu_seconds(text), Some(1.75));
        assert_eq!(
            trace_cpu_seconds("Parse Time: ... with 0.1 CPU-seconds total"),
            None
        );
        assert_eq!(trace_cpu_seconds(""), None);
    }

    #[test]
    fn changed_blocks_become_clipped_windows() {
        let mut m = Mask::new(70, 40);
        m.set(0, 0);
        m.set(69, 39);
        m.set(40, 5);
        let w = changed_windows(&m, 70, 40);
        let rows = |w: &Window| (w.start_row, w.end_row, w.start_col, w.end_col);
        assert_eq!(
            w.iter().map(rows).collect::<Vec<_>>(),
            [(1, 32, 1, 32), (1, 32, 33, 64), (33, 40, 65, 70)]
        );
    }

    #[test]
    fn the_bound_counts_the_reference_s_share() {
        // 2 of 10 frames measured, 1 s each whole; the reference 1 s over 10 frames: 0.2 s for
        // the two; the blocks 0.3 s.
        let b = Bound::new(
            "s.ini".into(),
            5,
            10,
            vec![5, 10],
            20,
            4,
            TraceCpu {
                frames: 2.0,
                reference: 1.0,
                blocks: 0.3,
            },
        );
        assert!((b.bound - 0.25).abs() < 1e-9, "{b:?}");
        assert!((b.changed_fraction - 0.1).abs() < 1e-9);
        assert!((b.target - 0.25).abs() < 1e-9);
        assert!(format_bound(&b).contains("bound 0.250 x complete"));
    }
}
