//! One point of a scale curve: the model's time, speed-up and efficiency for one cluster.

use serde::{Deserialize, Serialize};

use super::engine::simulate;
use super::model_input::{Cluster, Costs, Workload};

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
