//! Farm tasks (docs/FARM.md): a render as a directory of plain commands that any farm manager
//! can run (Slurm arrays, `xargs -P`, an ssh loop). `pipov plan` runs the one render loop with
//! the [`Farm`](farm_executor::Farm) executor, which writes each phase the planner asks for as a
//! stage of tasks instead of running it; `pipov task DIR K` renders task K wherever it runs, into
//! `DIR/results/K`; `pipov plan --next` replays the results in to plan the next stage (the
//! incremental phases depend on the ones before); `pipov assemble` replays every result and
//! commits the frames. Because the planner is a function of the job and of what the phases
//! handed back, every command re-derives the tasks from the plan's job: a task file edited by
//! hand is refused, not run. Every result and failure is bound to its plan's [`identity`].

mod commands;
mod error;
mod failed;
mod farm_executor;
mod plan_file;
mod trust;

pub use commands::{PlanRequest, Status, assemble, ids_left, next, plan, status, task, task_dir};
pub use error::FarmError;
pub use plan_file::{FORMAT, PLAN_FILE, PlanFile, Stage, VERSION};
pub(crate) use plan_file::{identity, not_a_task_dir};

/// In a stage's tasks' arguments: where the scratch directory of whoever derives them is.
pub use crate::run::cache::SCRATCH;
