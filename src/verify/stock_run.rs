//! One POV-Ray process run to the end under the pool, so that SIGINT and SIGTERM stop it too
//! (`verify`'s stock run).

use std::time::Duration;

use crate::render::RenderError;
use crate::render::event::RenderEvent;
use crate::run::{
    Event, Invocation, PoolConfig, PoolOutcome, WorkerArgs, run_invocation, scratch_dir,
};

/// Run one POV-Ray process to the end under the pool (so that SIGINT and SIGTERM stop it too).
pub fn run_one(
    invocation: Invocation,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<(), RenderError> {
    let scratch = scratch_dir()?;
    let config = PoolConfig {
        jobs: 1,
        max_attempts: 1,
        task_timeout: None,
        scratch: scratch.path().to_path_buf(),
        stagger: Duration::ZERO,
        worker: WorkerArgs {
            povray: invocation.program.clone(),
            cwd: invocation.cwd.clone(),
            user_args: Vec::new(),
            animation: false,
        },
    };
    let pool = run_invocation(invocation, config);
    let mut failure = None;
    for event in pool.events.iter() {
        on_event(RenderEvent::Pool(&event));
        if let Event::Failed { failure: f, .. } = &event {
            failure = Some(f.clone());
        }
    }
    if let PoolOutcome::Interrupted(_) = pool.join() {
        return Err(RenderError::Interrupted);
    }
    match failure {
        Some(failure) => Err(RenderError::Frame {
            frame: None,
            failure,
        }),
        None => Ok(()),
    }
}
