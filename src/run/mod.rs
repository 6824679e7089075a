//! Running POV-Ray: the one pure function that builds every worker command line, and the
//! manager/worker pool that keeps `jobs` POV-Ray processes busy, hands out tasks in plan order
//! (largest first), retries crashed, hung or garbled attempts, and stops every child on SIGINT or
//! SIGTERM. It emits events and prints nothing; tokio lives here and nowhere else.

mod buffer;
mod command;
mod console;
mod failure;
pub mod pool;

pub use buffer::{CHILDREN_FILE, remove_image_buffer};
pub use command::{
    DEBUG_FILE, Invocation, WARNING_FILE, WorkerArgs, stock_invocation, worker_invocation,
};
pub use failure::{Failure, PovrayMessage, parse_povray_message, parse_warnings};
pub use pool::{Control, Event, PoolConfig, PoolOutcome, Validator, run_pool};
