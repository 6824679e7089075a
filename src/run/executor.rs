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
/// worker on SIGINT or SIGTERM. Where they run is the [`Deployment`](super::Deployment) passed
/// beside it.
pub trait Executor: Send + Sync + std::fmt::Debug {
    fn start(&self, tasks: Vec<WorkTask>, config: PoolConfig) -> Pool;

    /// Whether every machine that renders reads `files` (the scene's inputs, its INI files)
    /// as this one does: an error naming the file and the machine where one differs. Called
    /// once a job is read, before anything renders. An exchange with the machines the executor
    /// reaches (the files are the job's), so it is the executor's, not a fact of the
    /// deployment.
    fn check_inputs(&self, _files: &[std::path::PathBuf]) -> Result<(), String> {
        Ok(())
    }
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
