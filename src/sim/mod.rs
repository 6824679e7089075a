//! The scale model: a discrete-event simulation of the manager/worker pool over MPI
//! ([`engine`]), given a run's tasks and the measured costs of a distributed run ([`model_input`]),
//! the tasks and costs read from a run report ([`fit`]), and what it predicts for more workers.
//! Pure but for [`workflow`] (no clocks, no processes): `pipov simulate`'s reading of the files
//! and writing of the results lives there, so the model itself can be tested without them.
//! docs/SCALE.md describes the model, its parameters and its check against real runs.

pub mod chart;
pub mod engine;
pub mod fit;
pub mod model_input;
pub mod paper;
mod point;
pub mod workflow;

pub use engine::{Outcome, PhaseOutcome, simulate};
pub use model_input::{Cluster, Costs, Network, RankSpec, SimPhase, SimTask, Workload};
pub use point::{Point, point};

#[cfg(test)]
mod tests;
