//! The manager: take a [`Job`], plan, run the pool, and assemble and commit each frame as soon
//! as its parts are in. Image work happens here, on the calling thread; the
//! pool runs on a thread of its own with its own tokio runtime and talks in events.

mod assemble;
mod commit;
mod destination;
mod eligibility;
mod error;
pub mod event;
mod incremental_run;
pub mod job;
pub mod manifest;
mod order;
mod phase;
mod reach_probe;
pub mod resources;
mod state;

use std::cell::RefCell;
use std::time::Instant;

use crate::plan::{self, PhaseKind, PlanNote, TaskIds, Window};
use crate::run::{WorkTask, WorkerArgs};
use phase::{Phase, PhaseHandlers, run_phase};

pub use assemble::Assembler;
pub use commit::Committer;
pub use destination::check_destination;
pub use eligibility::{auto_declines, eligibility};
pub use error::{CommitError, DestinationError, RenderError, StateError};
use incremental_run::Then;
pub use incremental_run::frame_views;
use order::{compositable, in_order_reason};
pub use reach_probe::{Reach, ask as ask_reach};
pub use state::STATE_DIR;

use crate::plan::Mode;
use crate::render::event::{RenderEvent, RenderSummary};
use crate::render::job::{Job, RenderConfig, Resume, default_jobs};
use crate::run::cache::{self, Cache};
use crate::run::{povray_program, scratch_dir};

/// How many POV-Ray processes fit on this machine for this image (at most `most`, the most
/// any phase would start), and why that is fewer, if it is; an error if not even one fits.
fn fit_workers(job: &Job, most: usize) -> Result<(usize, Option<String>), RenderError> {
    let o = &job.options;
    let need = resources::Need::new(o.width, o.height, if o.output.alpha { 4 } else { 3 });
    let Some(machine) = resources::machine() else {
        return Ok((most, None));
    };
    match resources::workers_that_fit(&need, &machine, most) {
        Ok(n) if n >= most => Ok((most, None)),
        Ok(n) => Ok((
            n,
            Some(format!(
                "at most {n} POV-Ray processes at once: each keeps a {} buffer in /tmp (20 bytes \
                 a pixel of the whole image), /tmp has {} free and {} of memory is available",
                resources::size(need.per_worker_tmp),
                resources::size(machine.tmp_free),
                resources::size(machine.memory_available)
            )),
        )),
        Err(why) => Err(RenderError::TooLarge(why)),
    }
}

pub fn render(
    cfg: &RenderConfig,
    job: &Job,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<RenderSummary, RenderError> {
    let started = Instant::now();
    let povray = povray_program(&cfg.povray)?;
    let o = &job.options;
    // Across machines, every one must read the scene's files as this one does.
    let inputs: Vec<_> = (o.ini_files.iter().cloned())
        .chain(job.scene.paths())
        .chain(job.scene.data_files().0)
        .collect();
    (cfg.executor.check_inputs(&inputs)).map_err(RenderError::Machines)?;
    // Held to the end of the run: no other run writes these frames meanwhile.
    let _locks = match cfg.deployment.writes_frames {
        true => state::begin_run(job, on_event)?,
        false => Vec::new(),
    };
    // Every run that writes frames keeps a manifest while it runs, so that however it ends it
    // can be resumed; under `--resume` (or `+C` where a `--resume` run left a manifest) the
    // frames it proves good stay. Dropped (and written) before the locks.
    let mut frames = job.frames.clone();
    let mut still_kept = false;
    let recorder =
        resume(cfg, job, &povray, &mut frames, &mut still_kept, on_event)?.map(RefCell::new);
    // Under `--resume`, what the frames it commits cannot give back is kept until the run
    // ends (`run::cache`), so that a run interrupted again keeps its reference, probes and the
    // windows of the frames it had not finished, for this job alone.
    let cache = (recorder.as_ref().map(|r| r.borrow()))
        .filter(|r| r.resumes())
        .map(|r| {
            let dir = r.tasks_dir();
            std::sync::Arc::new(Cache::new(cfg.executor.clone(), dir, r.job_digest()))
        });
    let cached;
    let cfg = match &cache {
        Some(c) => {
            cached = RenderConfig {
                executor: c.clone(),
                ..cfg.clone()
            };
            &cached
        }
        None => cfg,
    };
    let kept = Kept {
        frames,
        still: still_kept,
        recorder: &recorder,
        cache: cache.as_deref(),
    };
    let result = render_frames(cfg, job, &povray, kept, started, on_event);
    if result.is_ok() {
        if let Some(c) = &cache {
            c.clear();
        }
        if let Some(r) = recorder {
            r.into_inner().succeeded();
        }
    }
    result
}

/// What `--resume` left to render: the frames, whether a still's image is kept, the
/// manifest's recorder, and the cache of task results (which lets go of a frame's windows once
/// the frame is committed).
struct Kept<'a> {
    frames: Vec<i64>,
    still: bool,
    recorder: &'a Option<RefCell<manifest::Recorder>>,
    cache: Option<&'a Cache>,
}

/// [`render`] once the frames to render are known.
fn render_frames(
    cfg: &RenderConfig,
    job: &Job,
    povray: &std::path::Path,
    kept: Kept,
    started: Instant,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<RenderSummary, RenderError> {
    let Kept {
        mut frames,
        still: still_kept,
        recorder,
        cache,
    } = kept;
    let o = &job.options;
    let mut recording = |e: RenderEvent| {
        if let Some(r) = &recorder {
            match e {
                RenderEvent::FrameWritten { frame, path } => {
                    r.borrow_mut().observe(frame, path, None);
                    if let Some(c) = cache {
                        c.committed(frame);
                    }
                }
                RenderEvent::RolledBack { frame } => {
                    let path = job.final_path(frame);
                    r.borrow_mut().observe(frame, None, path.as_deref());
                }
                _ => {}
            }
        }
        on_event(e)
    };
    let on_event: &mut dyn FnMut(RenderEvent) = &mut recording;
    // `auto`: single-image mode for a still; for an animation, incremental rendering where
    // the scene allows it and the cost model expects it to pay, else complete.
    let mode = match cfg.mode {
        Mode::Auto if job.frames.is_empty() => Mode::Single,
        m => m,
    };
    let jobs = cfg.jobs.unwrap_or_else(|| default_jobs(mode)).max(1);
    // Every phase runs at most as many POV-Ray processes as the machine has room for.
    let capped = cap_to_machine(cfg, job, jobs, on_event)?;
    let cfg = capped.as_ref().unwrap_or(cfg);
    let jobs = cfg.worker_cap.map_or(jobs, |c| jobs.min(c));

    // Continue_Trace without a `--resume` run's manifest: like stock, skip frames whose file
    // exists and is not empty.
    let resumed = recorder.as_ref().is_some_and(|r| r.borrow().resumes());
    if !resumed && o.continue_trace && o.output.to_file && !o.output.to_stdout {
        skip_existing(job, &mut frames, on_event);
    }
    // Every frame is there already.
    if (frames.is_empty() && !job.frames.is_empty()) || still_kept {
        return Ok(summary(0, 0, jobs, started));
    }

    // A directory at a frame's name is refused before anything is rendered, never moved.
    state::check_destinations(job, &frames)?;

    // Where statements that may or may not run hold the scene to the in-order path, POV-Ray
    // is asked first whether they do.
    // Task ids are unique over every phase of the run: the progress display and the report
    // key tasks by id.
    let mut ids = TaskIds::default();
    let cleared = reach_probe::ask(cfg, job, &frames, jobs, &mut ids, on_event)?.cleared;
    let job = cleared.as_ref().unwrap_or(job);

    // `auto` and the incremental mode: the planned phases, which may leave the frames (or
    // those they did not write) to complete rendering, and why.
    let mut written_before = 0;
    let (analysis, mut incremental_note) =
        match incremental_analysis(mode, job, &frames, cfg.deployment.cores) {
            Ok(analysis) => (analysis, None),
            Err(why) => (None, Some(why)),
        };
    if let Some(analysis) = analysis {
        let request = incremental_run::Request {
            mode,
            jobs,
            frames: &frames,
        };
        let handover =
            incremental_run::render_planned(cfg, job, &analysis, request, &mut ids, on_event)?;
        written_before = handover.frames_written;
        match handover.then {
            Then::Done => return Ok(summary(written_before, ids.used(), jobs, started)),
            Then::Complete { note } => {
                frames.retain(|f| !handover.done.contains(f));
                if frames.is_empty() {
                    return Ok(summary(written_before, ids.used(), jobs, started));
                }
                incremental_note = note;
            }
        }
    }
    // The header and the report name the mode actually used.
    let mode = match mode {
        Mode::Single => Mode::Single,
        _ => Mode::Complete,
    };
    let mut plan = plan_last(cfg, job, &frames, mode, jobs);
    if let Some(why) = incremental_note {
        plan.notes.insert(0, PlanNote::NotIncremental { why });
    }
    // After the ids of the phases before this one.
    ids.renumber(&mut plan.tasks);

    let last = LastPhase { mode, jobs, plan };
    let frames_written = run_last(cfg, job, povray, &frames, last, on_event)? + written_before;
    Ok(summary(frames_written, ids.used(), jobs, started))
}

/// The run's summary, its time counted from `started`.
fn summary(frames_written: usize, tasks: usize, jobs: usize, started: Instant) -> RenderSummary {
    RenderSummary {
        frames_written,
        tasks,
        jobs,
        seconds: started.elapsed().as_secs_f64(),
    }
}

/// The configuration capped to the POV-Ray processes this machine has room for, announced,
/// when that is fewer than any phase would start; None when it is not.
fn cap_to_machine(
    cfg: &RenderConfig,
    job: &Job,
    jobs: usize,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<Option<RenderConfig>, RenderError> {
    // The incremental phases may start up to four processes per core by default.
    let most = cfg
        .jobs
        .unwrap_or_else(|| jobs.max(4 * cfg.deployment.cores));
    let fit = match cfg.deployment.sized_here {
        true => fit_workers(job, most)?,
        false => (most, None),
    };
    match fit {
        (_, None) => Ok(None),
        (cap, Some(why)) => {
            on_event(RenderEvent::RunNote {
                note: &PlanNote::FewerWorkers { why },
            });
            Ok(Some(RenderConfig {
                worker_cap: Some(cap),
                ..cfg.clone()
            }))
        }
    }
}

/// Stock's Continue_Trace: the frames whose file exists and is not empty are taken out of
/// `frames` and reported as skipped.
fn skip_existing(job: &Job, frames: &mut Vec<i64>, on_event: &mut dyn FnMut(RenderEvent)) {
    frames.retain(|&f| {
        let done = job
            .final_path(Some(f))
            .filter(|p| std::fs::metadata(p).is_ok_and(|m| m.len() > 0));
        if let Some(p) = &done {
            on_event(RenderEvent::Skipped {
                frame: f,
                path: p,
                recorded: false,
            });
        }
        done.is_none()
    });
}

/// The analysis the planned phases of `auto` and the incremental mode start from; None for
/// the modes that plan no such phases, and why not where they would have.
fn incremental_analysis(
    mode: Mode,
    job: &Job,
    frames: &[i64],
    cores: usize,
) -> Result<Option<std::sync::Arc<crate::scene::analysis::Analysis>>, String> {
    match mode {
        Mode::Auto | Mode::Incremental => match eligibility(job) {
            Err(why) => Err(why),
            Ok(_) if frames.is_empty() => Err("no frames left to render".into()),
            Ok(analysis) => match auto_declines(job, frames.len(), cores) {
                Some(why) if mode == Mode::Auto => Err(format!("auto: {why}")),
                _ => Ok(Some(analysis)),
            },
        },
        Mode::Single | Mode::Complete => Ok(None),
    }
}

/// The plan of the phase that renders the frames left: whole frames (halved at the end) or,
/// for a still, the adaptive subdivision of its window.
fn plan_last(
    cfg: &RenderConfig,
    job: &Job,
    frames: &[i64],
    mode: Mode,
    jobs: usize,
) -> plan::CompletePlan {
    let o = &job.options;
    let split = if !job.window_invariant() {
        Err(format!(
            "not window-invariant: {}",
            job.not_window_invariant.join(", ")
        ))
    } else if o.animation.field_render {
        Err("field rendering".into())
    } else {
        compositable(o)
    };
    let in_order = in_order_reason(job);
    let window = Window {
        start_row: o.window.start_row,
        end_row: o.window.end_row,
        start_col: o.window.start_col,
        end_col: o.window.end_col,
    };
    // Over every machine the executor runs on (the worker ranks' under MPI).
    let capacity = cfg.deployment.capacity(jobs);
    let input = plan::PlanInput {
        frames: frames.to_vec(),
        window,
        block_size: o.render_block_size,
        workers: capacity.workers,
        split,
        in_order,
    };
    match mode {
        // The paper's adaptive recursive subdivision, down to half an equal share.
        Mode::Single => plan::plan_single(
            &input,
            (window.end_row + 1 - window.start_row) / (2 * capacity.workers as u32),
        ),
        // The paper's `w` is the number of processors: halving the last frames pays only when
        // fewer frames than cores are left (more processes than cores already share them).
        _ => plan::plan_complete(&plan::PlanInput {
            workers: capacity.workers.min(capacity.cores),
            ..input
        }),
    }
}

/// The last phase of a run, complete or single-image: its mode, its processes at once and
/// its plan (numbered after the phases before it).
struct LastPhase {
    mode: Mode,
    jobs: usize,
    plan: plan::CompletePlan,
}

/// Runs the last phase, each frame assembled and committed as soon as its parts are in; on
/// a failure other than an interrupt, the frames it cannot vouch for are rolled back. The
/// frames it wrote.
fn run_last(
    cfg: &RenderConfig,
    job: &Job,
    povray: &std::path::Path,
    frames: &[i64],
    last: LastPhase,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<usize, RenderError> {
    let LastPhase { mode, jobs, plan } = last;
    let o = &job.options;
    let scratch = scratch_dir()?;
    // One thread per process (`run::worker_invocation`): more processes than cores fill the
    // cores instead.
    let worker = WorkerArgs {
        povray: povray.to_path_buf(),
        cwd: job.env.cwd.clone(),
        user_args: o.args.clone(),
        animation: !job.frames.is_empty(),
    };
    let tasks = plan
        .tasks
        .iter()
        .map(|t| WorkTask::frames(t.clone(), assemble::expect(job, t)))
        .collect();
    let phase = Phase {
        kind: if mode == Mode::Single {
            PhaseKind::Single
        } else {
            PhaseKind::Complete
        },
        tasks,
        notes: plan.notes,
        worker,
        droppable: None,
    };
    let assembler = RefCell::new(
        Assembler::new(job, frames, &plan.tasks).writing(cfg.deployment.writes_frames),
    );
    let result = run_phase(
        cfg,
        jobs,
        frames.len().max(1),
        phase,
        scratch.path(),
        PhaseHandlers {
            on_event,
            done: &mut |task, output, ev| {
                assembler
                    .borrow_mut()
                    .task_done(task, output, ev)
                    .map(|()| None)
            },
            // A run of frames in one process: keep the frames it finished, as stock would.
            failed: Some(&mut |task, _, output, ev| {
                assembler.borrow_mut().salvage(task, output, ev)
            }),
        },
    );
    let mut assembler = assembler.into_inner();
    match result {
        Ok(_) => {}
        // The frames written before the interrupt stay.
        Err(RenderError::Interrupted) => return Err(RenderError::Interrupted),
        Err(e) => {
            assembler.roll_back_from(phase::error_from(&e), on_event);
            return Err(e);
        }
    }
    assembler.finish()
}

/// This run's manifest, and under `--resume` (or `+C` where a `--resume` run left a manifest)
/// what the earlier one proves: the job's record against the manifest's (a changed job is
/// refused, listing what changed, unless `--restart`), and the frames it recorded whose files
/// are unchanged taken out of `frames` (reported as skipped; a still's image kept sets
/// `still_kept`). A manifest that cannot be read is moved aside with a warning, and refused by
/// `--resume` without `--restart`. None when the run writes no frame files here.
fn resume(
    cfg: &RenderConfig,
    job: &Job,
    povray: &std::path::Path,
    frames: &mut Vec<i64>,
    still_kept: &mut bool,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<Option<manifest::Recorder>, RenderError> {
    let o = &job.options;
    let to_files = o.output.to_file && !o.output.to_stdout;
    let first = job.frame_keys().into_iter().next().flatten();
    let state_dir = (job.final_path(first))
        .and_then(|f| f.parent().map(|d| d.join(state::STATE_DIR)))
        .filter(|_| to_files);
    let Some(state_dir) = state_dir else {
        return match cfg.resume {
            Resume::Off => Ok(None),
            _ => Err(RenderError::Resume(
                "--resume keeps frames written to files; this run writes none".into(),
            )),
        };
    };
    // A run that only replays results writes no frame here and holds no lock.
    if cfg.resume == Resume::Off && !cfg.deployment.writes_frames {
        return Ok(None);
    }
    let (earlier, moved_aside) = match manifest::Manifest::read(&state_dir) {
        Ok(m) => (m, None),
        Err(why) if cfg.resume == Resume::Keep => {
            return Err(RenderError::Resume(format!(
                "{why}; without its manifest no frame can be proved: --resume --restart \
                 starts over, rendering every frame again"
            )));
        }
        Err(why) => {
            let aside = manifest::move_aside(&state_dir).map_err(|e| {
                RenderError::Resume(format!("{why}; it cannot be moved aside: {e}"))
            })?;
            on_event(RenderEvent::Warning {
                text: &format!(
                    "{why}: moved it aside to {} and rendering as without a manifest",
                    aside.display()
                ),
            });
            (None, Some(aside))
        }
    };
    let resumes = cfg.resume != Resume::Off
        || (o.continue_trace && earlier.as_ref().is_some_and(|m| m.resume));
    let asked = {
        let povray = povray.to_path_buf();
        std::thread::spawn(move || crate::run::povray_version(&povray).unwrap_or_else(|e| e))
    };
    // A resume compares the version now; any other run records it when it first writes.
    let (version, asked) = match resumes {
        true => (asked.join().unwrap_or_else(|_| "unknown".into()), None),
        false => (String::new(), Some(asked)),
    };
    let record = manifest::JobRecord::of(
        job,
        &format!("{:?}", cfg.mode),
        &format!("{:?}", cfg.marks),
        &version,
    );
    if resumes && !record.unlisted.is_empty() {
        on_event(RenderEvent::Warning {
            text: &format!(
                "--resume cannot prove these inputs unchanged (the scan cannot list them): {}",
                record.unlisted.join("; ")
            ),
        });
    }
    let mut m = next_manifest(cfg, earlier, record, resumes, &state_dir)?;
    if resumes {
        keep_recorded(job, &mut m, frames, still_kept, on_event);
    }
    let write = |e: std::io::Error| {
        RenderError::Resume(format!(
            "cannot write {}: {e}",
            state_dir.join(manifest::MANIFEST).display()
        ))
    };
    let recorder =
        manifest::Recorder::new(state_dir.clone(), m, moved_aside, asked).map_err(write)?;
    Ok(Some(recorder))
}

/// The manifest this run keeps: the earlier one's under a resume of an unchanged job, else a
/// new one (the task results kept under the old one cleared); a changed job is refused under
/// a resume, unless `--restart`.
fn next_manifest(
    cfg: &RenderConfig,
    earlier: Option<manifest::Manifest>,
    record: manifest::JobRecord,
    resumes: bool,
    state_dir: &std::path::Path,
) -> Result<manifest::Manifest, RenderError> {
    let kept_results = state_dir.join(state::TASKS);
    Ok(match earlier {
        Some(m) if resumes => {
            let changed = record.changes_since(&m.job);
            match (changed.is_empty(), cfg.resume) {
                (true, _) => manifest::Manifest {
                    job: record,
                    resume: true,
                    ..m
                },
                (false, Resume::Restart) => {
                    cache::clear(&kept_results);
                    manifest::Manifest::new(record, true)
                }
                (false, _) => {
                    return Err(RenderError::Resume(format!(
                        "the job changed since the frames in {} were rendered: {}; \
                         --resume --restart renders every frame again",
                        state_dir.display(),
                        changed.join("; ")
                    )));
                }
            }
        }
        // The manifest is replaced: results kept under it are not this run's.
        _ => {
            cache::clear(&kept_results);
            manifest::Manifest::new(record, resumes)
        }
    })
}

/// The frames (or the still's image) `m` recorded whose files are unchanged, taken out of
/// `frames` and reported as skipped; the others forgotten, to be rendered again.
fn keep_recorded(
    job: &Job,
    m: &mut manifest::Manifest,
    frames: &mut Vec<i64>,
    still_kept: &mut bool,
    on_event: &mut dyn FnMut(RenderEvent),
) {
    if job.frames.is_empty()
        && let Some(path) = job.final_path(None)
    {
        *still_kept = m.keeps(&path);
        if *still_kept {
            on_event(RenderEvent::Note {
                text: &format!(
                    "kept {}: the image the manifest recorded (--resume)",
                    path.display()
                ),
            });
        } else {
            m.forget(&path);
        }
    }
    frames.retain(|&f| {
        let Some(path) = job.final_path(Some(f)) else {
            return true;
        };
        let kept = m.keeps(&path);
        if kept {
            on_event(RenderEvent::Skipped {
                frame: f,
                path: &path,
                recorded: true,
            });
        } else {
            m.forget(&path);
        }
        !kept
    });
}

#[cfg(test)]
mod tests;
