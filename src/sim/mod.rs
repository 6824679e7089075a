//! The scale model: a discrete-event simulation of the manager/worker pool over MPI
//! ([`engine`]), given a run's tasks and the measured costs of a distributed run ([`model`]),
//! the tasks and costs read from a run report ([`fit`]), and what it predicts for more workers.
//! Pure but for [`workflow`] (no clocks, no processes): `pipov simulate`'s reading of the files
//! and writing of the results lives there, so the model itself can be tested without them.
//! docs/SCALE.md describes the model, its parameters and its check against real runs.

pub mod chart;
pub mod engine;
pub mod fit;
pub mod model;
pub mod paper;
pub mod workflow;

use serde::{Deserialize, Serialize};

pub use engine::{Outcome, PhaseOutcome, simulate};
pub use model::{Cluster, Costs, Network, RankSpec, SimPhase, SimTask, Workload};
pub use workflow::SimulateError;

/// One point of a scaling curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Worker processes (slots over every rank).
    pub workers: usize,
    pub summed_speed: f64,
    pub wall: f64,
    /// The reference's wall time over this one's.
    pub speedup: f64,
    /// Speed-up over the summed speed index.
    pub efficiency: f64,
    /// Seconds of the run's phases after their last hand-out.
    pub tail: f64,
    /// The manager's busy share of the pools' time: near 1, it is the bottleneck.
    pub manager_load: f64,
    /// The share of the manager's link the results filled over the pools' time.
    pub link_load: f64,
}

/// `work` on `cluster` at `costs`, against a run that took `reference` seconds.
pub fn point(work: &Workload, cluster: &Cluster, costs: &Costs, reference: f64) -> Point {
    let o = simulate(work, cluster, costs);
    let pools = o.pool_seconds().max(f64::MIN_POSITIVE);
    let speedup = reference / o.wall;
    Point {
        workers: cluster.slots(),
        summed_speed: cluster.summed_speed(),
        wall: o.wall,
        speedup,
        efficiency: speedup / cluster.summed_speed(),
        tail: o.tail(),
        manager_load: o.manager_busy / pools,
        link_load: o.result_bytes / costs.network.bandwidth / pools,
    }
}

#[cfg(test)]
mod tests;
