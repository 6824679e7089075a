//! Running POV-Ray: the one pure function that builds every worker command line, the executor
//! seam (a trait for "carry out these tasks", with serde task and output values), and the
//! manager/worker pool that keeps `jobs` workers busy, hands out tasks in plan order (largest
//! first), retries crashed, hung or garbled attempts, and stops every child on SIGINT or
//! SIGTERM. The local executor runs POV-Ray processes; a fake one makes up outputs for unit
//! tests. It emits events and prints nothing; tokio lives here and nowhere else.

mod buffer;
pub mod cache;
mod command;
mod console;
mod deployment;
pub mod digest;
pub mod dirfd;
mod error;
mod executor;
mod failure;
pub mod fake;
#[cfg(feature = "mpi")]
pub mod mpi;
pub(crate) mod owner;
pub mod pool;
mod program;
pub mod replay;
pub mod result_store;
pub(crate) mod scratch;
mod work;

pub use buffer::{CHILDREN_FILE, remove_image_buffer};
pub use command::{
    DEBUG_FILE, Invocation, WARNING_FILE, WorkerArgs, stock_invocation, worker_invocation,
};
pub use deployment::{Backend, Capacity, Deployment, Machines, WorkerMachine};
pub use error::{POVRAY_PACKAGE, RunError};
pub use executor::{Executor, Local, local, run_invocation};
pub use failure::{Failure, PovrayMessage, parse_povray_message, parse_warnings};
pub use pool::{Control, Event, Place, Pool, PoolConfig, PoolOutcome, TaskFilter};
pub use program::{POVRAY_STARTUP, cores, find_program, povray_program, povray_version};
pub use scratch::scratch_dir;
pub use work::{Expect, FrameFile, ImageFile, WorkOutput, WorkTask, collect};
