//! Running POV-Ray: the one pure function that builds every worker command line, and the
//! manager/worker pool that keeps `jobs` POV-Ray processes busy, hands out tasks in plan order
//! (largest first), retries crashed, hung or garbled attempts, and stops every child on SIGINT or
//! SIGTERM. It emits events and prints nothing; tokio lives here and nowhere else.

mod buffer;
mod command;
mod console;
mod failure;
mod one;
pub(crate) mod owner;
pub mod pool;
mod program;
pub(crate) mod scratch;

pub use buffer::{CHILDREN_FILE, remove_image_buffer};
pub use command::{
    DEBUG_FILE, Invocation, WARNING_FILE, WorkerArgs, stock_invocation, worker_invocation,
};
pub use failure::{Failure, PovrayMessage, parse_povray_message, parse_warnings};
pub use one::run_one;
pub use pool::{Control, Event, PoolConfig, PoolOutcome, Validator, run_pool};
pub use program::{POVRAY_STARTUP, cores, find_program, povray_program};
pub use scratch::{pass_image, scratch_dir};
