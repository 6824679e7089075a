//! One POV-Ray process run to the end under the pool, so that SIGINT and SIGTERM stop it too
//! (`verify`'s stock run).

use std::path::Path;
use std::time::Duration;

use super::pool::{self, Pool};
use super::{Event, Invocation, PoolConfig, PoolOutcome, Validator, scratch_dir};
use crate::error::RenderError;
use crate::event::RenderEvent;
use crate::plan::Task;

/// Run one POV-Ray process to the end under the pool (so that SIGINT and SIGTERM stop it too).
pub fn run_one(
    invocation: Invocation,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<(), RenderError> {
    let scratch = scratch_dir()?;
    let task = Task {
        id: 0,
        frames: None,
        window: None,
        weight: 1,
    };
    let build: pool::Builder = std::sync::Arc::new(move |_: &Task, _: &Path| invocation.clone());
    let validate: Validator = std::sync::Arc::new(|_: &Task, _: &Path| Ok(()));
    let config = PoolConfig {
        jobs: 1,
        max_attempts: 1,
        task_timeout: None,
        scratch: scratch.path().to_path_buf(),
        stagger: Duration::ZERO,
    };
    let pool = Pool::start(vec![task], config, build, validate);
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
