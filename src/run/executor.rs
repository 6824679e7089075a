//! The executor seam: "carry out these tasks and hand back each one's output or its failure".
//! Whatever carries the tasks out (local POV-Ray processes here, MPI workers, farm tasks), the
//! manager sees the same [`Pool`]: events in plan order of completion, and
//! [`Control`](super::Control) requests to cancel or drop tasks.

use std::sync::Arc;

use super::command::{Invocation, worker_invocation};
use super::pool::{Builder, Pool, PoolConfig, Processes};
use super::work::WorkTask;

/// Carries out tasks: hands them out in the order given (largest first, as planned) to
/// `config.jobs` workers as each becomes free, retries crashed, hung or garbled attempts up to
/// `config.max_attempts`, honours cancel and drop requests and time-outs, and stops every
/// worker on SIGINT or SIGTERM.
pub trait Executor: Send + Sync + std::fmt::Debug {
    fn start(&self, tasks: Vec<WorkTask>, config: PoolConfig) -> Pool;

    /// What a phase that asks for `jobs` POV-Ray processes has to run on: what the planner
    /// plans for (complete mode's split tail frames, single-image mode's equal chunks).
    fn capacity(&self, jobs: usize) -> Capacity {
        Capacity {
            workers: jobs,
            cores: super::cores(),
        }
    }

    /// Whether every machine that renders reads `files` (the scene's inputs, its INI files)
    /// as this one does: an error naming the file and the machine where one differs. Called
    /// once a job is read, before anything renders.
    fn check_inputs(&self, _files: &[std::path::PathBuf]) -> Result<(), String> {
        Ok(())
    }

    /// The cores the planner plans for (the cost model's share of the cores, the default
    /// numbers of processes): this machine's, or what a farm plan recorded.
    fn cores(&self) -> usize {
        super::cores()
    }

    /// Whether the run writes its frames (and locks their directory): false where a farm
    /// plan's results are only replayed to plan the next stage or to derive a task.
    fn writes_frames(&self) -> bool {
        true
    }

    /// Whether the processes run on this machine, so that its free memory and /tmp bound how
    /// many run at once.
    fn sized_here(&self) -> bool {
        true
    }
}

/// The POV-Ray processes a phase runs at once, and the cores they share, over every machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Capacity {
    pub workers: usize,
    pub cores: usize,
}

/// The local executor: each attempt is a stock POV-Ray process on this machine, started with
/// `run::worker_invocation`'s command line.
#[derive(Debug, Clone, Copy, Default)]
pub struct Local;

impl Executor for Local {
    fn start(&self, tasks: Vec<WorkTask>, config: PoolConfig) -> Pool {
        Pool::start(
            tasks,
            config.clone(),
            worker_builder(&config),
            Arc::new(Processes),
        )
    }
}

/// Every worker's command line, from the run's [`WorkerArgs`](super::WorkerArgs) and the task.
pub(super) fn worker_builder(config: &PoolConfig) -> Builder {
    let worker = config.worker.clone();
    Arc::new(move |w: &WorkTask, dir: &std::path::Path| {
        worker_invocation(&worker, &w.task, &w.pass_args, dir)
    })
}

/// The local executor.
pub fn local() -> Arc<dyn Executor> {
    Arc::new(Local)
}

static DEFAULT: std::sync::OnceLock<Arc<dyn Executor>> = std::sync::OnceLock::new();

/// What pipov's commands carry their tasks out with: the local executor, unless the process
/// set another at its start ([`set_default_executor`]: the MPI manager's).
pub fn default_executor() -> Arc<dyn Executor> {
    DEFAULT.get().cloned().unwrap_or_else(local)
}

/// Make `executor` the default for the rest of the process (once; false if one was set).
pub fn set_default_executor(executor: Arc<dyn Executor>) -> bool {
    DEFAULT.set(executor).is_ok()
}

/// Run one given command line (a stock reference run) as the one task of a local pool, so that
/// SIGINT and SIGTERM stop it too.
pub fn run_invocation(invocation: Invocation, config: PoolConfig) -> Pool {
    let task = crate::plan::Task {
        id: 0,
        frames: None,
        window: None,
        weight: 1,
    };
    let build: Builder = Arc::new(move |_: &WorkTask, _: &std::path::Path| invocation.clone());
    Pool::start(
        vec![WorkTask::frames(task, super::Expect::Exit)],
        config,
        build,
        Arc::new(Processes),
    )
}
