//! The one phase loop: hand a planned phase's tasks to the executor, pass each finished task's
//! output to the phase's consumer (the assembler, a pass's reader), measure each attempt for
//! the cost model, and stop what a failure makes useless: after a failure at frame k, tasks of
//! frames before k go on (stock writes the frames before its failure), the rest are cancelled.
//! Every mode's phases run here (complete, single, the reach probe, `auto`'s estimate, the
//! incremental passes).

use std::collections::BTreeMap;
use std::path::Path;

use super::RenderError;
use crate::plan::cost::{Took, core_seconds};
use crate::plan::{self, PhaseKind, Task};
use crate::render::event::RenderEvent;
use crate::render::job::RenderConfig;
use crate::run::POVRAY_STARTUP;
use crate::run::{
    Control, Event, Failure, PoolConfig, PoolOutcome, WorkOutput, WorkTask, WorkerArgs,
};

/// One phase: its tasks (each with its pass's arguments and the output to expect), and the
/// command line every worker starts from.
pub(super) struct Phase {
    pub(super) kind: PhaseKind,
    pub(super) tasks: Vec<WorkTask>,
    pub(super) notes: Vec<plan::PlanNote>,
    pub(super) worker: WorkerArgs,
    /// Tasks left to what the phase's `done` chooses mid-phase ([`Droppable`]).
    pub(super) droppable: Option<crate::run::TaskFilter>,
}

/// What a choice made inside a phase does with the phase's droppable tasks, which run idle
/// until it is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Droppable {
    /// Dropped from the queue, stopped where they run: another mode renders their frames.
    Cancel,
    /// Kept, at the usual priority from then on.
    Keep,
}

/// What a phase does with each finished task's output; a choice about the droppable tasks, the
/// first time it is made.
pub(super) type TaskDone<'a> = dyn FnMut(&Task, WorkOutput, &mut dyn FnMut(RenderEvent)) -> Result<Option<Droppable>, RenderError>
    + 'a;

/// What a phase does with a task that failed for good (not cancelled), and what it finished:
/// returns the frame the failure counts from (None: the task's whole still), after keeping the
/// frames a run of several finished, as stock would. Without one, a failure counts from the
/// task's first frame.
pub(super) type TaskFailed<'a> = dyn FnMut(
        &Task,
        &Failure,
        WorkOutput,
        &mut dyn FnMut(RenderEvent),
    ) -> Result<Option<i64>, RenderError>
    + 'a;

/// What a phase's caller does with what the phase hands back as it runs.
pub(super) struct PhaseHandlers<'a> {
    /// Every event of the phase, pool events included.
    pub on_event: &'a mut dyn FnMut(RenderEvent),
    /// Each finished task and its output.
    pub done: &'a mut TaskDone<'a>,
    /// Each task that failed for good, if given (see [`TaskFailed`]).
    pub failed: Option<&'a mut TaskFailed<'a>>,
}

fn phase_task(tasks: &[Task], id: usize) -> &Task {
    tasks
        .iter()
        .find(|t| t.id == id)
        .expect("a task of this phase")
}

/// The first frame an error ends the run at: frames from it on are cancelled (and put back),
/// those before it are completed and kept.
pub(super) fn error_from(e: &RenderError) -> i64 {
    match e {
        RenderError::Commit(c) => c.frame,
        RenderError::Frame { frame, .. } => frame.unwrap_or(i64::MIN),
        _ => i64::MIN,
    }
}

/// Run a phase with the configured executor; the handlers' `done` gets each finished task and
/// its output, `failed` (if given) each task that failed for good. Returns each succeeded task's
/// [`Took`], or the error at the earliest frame.
pub(super) fn run_phase(
    cfg: &RenderConfig,
    jobs: usize,
    frames: usize,
    phase: Phase,
    scratch: &Path,
    handlers: PhaseHandlers,
) -> Result<BTreeMap<usize, Took>, RenderError> {
    let PhaseHandlers {
        on_event,
        done,
        mut failed,
    } = handlers;
    if phase.tasks.is_empty() {
        return Ok(BTreeMap::new());
    }
    let jobs = cfg.worker_cap.map_or(jobs, |c| jobs.min(c));
    let tasks: Vec<Task> = phase.tasks.iter().map(|w| w.task.clone()).collect();
    on_event(RenderEvent::Planned {
        phase: phase.kind,
        mode: phase.kind.mode(cfg.mode),
        frames,
        tasks: &tasks,
        // The POV-Ray processes the executor runs at once for it (over every worker rank).
        jobs: cfg.deployment.capacity(jobs).workers,
        notes: &phase.notes,
    });
    let config = PoolConfig {
        jobs,
        max_attempts: cfg.max_attempts.max(1),
        task_timeout: cfg.task_timeout,
        // Task ids are unique over the run, so attempts of every phase share the scratch
        // directory, whose `children` file a later run reads after a `kill -9`.
        scratch: scratch.to_path_buf(),
        stagger: POVRAY_STARTUP / jobs as u32,
        worker: phase.worker,
    };
    let pool = cfg.executor.start(phase.tasks, config);
    let control_tx = pool.control.clone();
    let mut droppable = phase.droppable;
    let mut error: Option<RenderError> = None;
    // Frames from this one on are not assembled any more (a failure there, or everything
    // after an assembly error).
    let mut stop_from = i64::MAX;
    let stop = |e: RenderError, error: &mut Option<RenderError>, stop_from: &mut i64| {
        let from = error_from(&e);
        if from < *stop_from || error.is_none() {
            *error = Some(e);
            *stop_from = (*stop_from).min(from);
            // Tasks of earlier frames go on, so that the frames before the failure are
            // written, as stock writes them.
            let _ = control_tx.send(Control::Cancel(Box::new(move |t: &Task| {
                t.frames.is_none_or(|r| r.last >= from)
            })));
        }
    };
    let mut attempts = Attempts::default();
    for event in pool.events.iter() {
        on_event(RenderEvent::Pool(&event));
        attempts.observe(&event);
        match event {
            // After a failure at frame k, tasks of frames before k still count.
            Event::Succeeded { task, output, .. }
                if phase_task(&tasks, task).frames.map_or(i64::MIN, |r| r.last) < stop_from =>
            {
                let task = phase_task(&tasks, task);
                match done(task, output, on_event) {
                    Err(e) => stop(e, &mut error, &mut stop_from),
                    Ok(Some(choice)) => {
                        if let Some(which) = droppable.take() {
                            let _ = control_tx.send(match choice {
                                Droppable::Cancel => Control::Cancel(which),
                                Droppable::Keep => Control::Unidle(which),
                            });
                        }
                    }
                    Ok(None) => {}
                }
            }
            Event::Failed {
                task,
                failure,
                will_retry: false,
                output,
                ..
            } if failure != Failure::Cancelled => {
                let task = phase_task(&tasks, task);
                let frame = match failed.as_mut() {
                    Some(failed) => failed(task, &failure, output, on_event),
                    None => Ok(task.frames.map(|r| r.first)),
                };
                let e = match frame {
                    Ok(frame) => RenderError::Frame { frame, failure },
                    Err(e) => e,
                };
                if error_from(&e) < stop_from {
                    stop(e, &mut error, &mut stop_from);
                }
            }
            _ => {}
        }
    }
    drop(control_tx);
    if let PoolOutcome::Interrupted(_) = pool.join() {
        return Err(RenderError::Interrupted);
    }
    error.map_or(Ok(core_seconds(&attempts.spans, cfg.deployment.cores)), Err)
}

/// The span of every attempt, from the pool's events, for the cost model.
#[derive(Default)]
struct Attempts {
    /// When each running attempt, by (task, worker), started.
    starts: BTreeMap<(usize, usize), f64>,
    /// (task, start, end, succeeded) of every attempt that ended.
    spans: Vec<(usize, f64, f64, bool)>,
}

impl Attempts {
    fn observe(&mut self, event: &Event) {
        match event {
            Event::Started {
                task, worker, at, ..
            } => {
                self.starts.insert((*task, *worker), *at);
            }
            Event::Succeeded {
                task, worker, at, ..
            }
            | Event::Failed {
                task, worker, at, ..
            } => {
                let ok = matches!(event, Event::Succeeded { .. });
                if let Some(start) = self.starts.remove(&(*task, *worker)) {
                    self.spans.push((*task, start, *at, ok));
                }
            }
            _ => {}
        }
    }
}
