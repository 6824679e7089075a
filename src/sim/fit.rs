//! The model's work read from a run report (`pipov render --report`): each phase's tasks in the
//! planner's order with their CPU seconds and result bytes, and the time the run spent outside
//! its pools. A task's CPU seconds are its last successful attempt's time less what the model
//! adds around the tracing (the manager's two messages, two trips, POV-Ray's idle), at the
//! tracing speed the reference run had (1 when it ran no more POV-Ray processes than cores).

use serde::{Deserialize, Serialize};

use super::model_input::{Costs, SimPhase, SimTask, Workload};
use crate::report::json::{AttemptStatus, RunReport};

/// What a report says about its run, beside its tasks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// The report's wall time (from reading the job to writing the report).
    pub wall: f64,
    /// Each phase's pool, from its start to its last result, in order.
    pub pools: Vec<(String, f64)>,
    /// Worker slots the run used (the highest worker number plus one).
    pub workers: usize,
    pub tasks: usize,
    /// Tasks with no result bytes in the report (an older report): counted as 0 bytes.
    pub without_bytes: usize,
}

impl Measured {
    /// The report's time outside its pools: reading, planning, the last frames written.
    pub fn outside_pools(&self) -> f64 {
        self.wall - self.pools.iter().map(|p| p.1).sum::<f64>()
    }
}

/// The work of `report`'s run, its tasks measured at tracing speed `rate`, with the costs that
/// the model adds around each task taken off.
pub fn workload(report: &RunReport, costs: &Costs, rate: f64) -> (Workload, Measured) {
    let mut phases: Vec<SimPhase> = Vec::new();
    let mut pools: Vec<(String, f64)> = Vec::new();
    let mut workers = 0;
    let mut without_bytes = 0;
    let n = costs.network;
    let around = 2.0 * costs.per_message
        + 2.0 * n.latency
        + costs.attempt_bytes / n.bandwidth
        + costs.povray_idle;
    for t in &report.tasks {
        let ok = t
            .attempts
            .iter()
            .rev()
            .find(|a| a.status == AttemptStatus::Ok);
        let Some(a) = ok else { continue };
        let seconds = a.seconds.unwrap_or(0.0);
        let bytes = match a.result_bytes {
            Some(b) => b as f64,
            None => {
                without_bytes += 1;
                0.0
            }
        };
        workers = workers.max(a.worker + 1);
        let work = ((seconds - around - bytes / n.bandwidth) * rate).max(0.0);
        // Phases come in the order they ran; a pool's tasks are listed together.
        if phases.last().is_none_or(|p| p.name != t.phase) {
            phases.push(SimPhase {
                name: t.phase.clone(),
                tasks: Vec::new(),
            });
            pools.push((t.phase.clone(), 0.0));
        }
        phases
            .last_mut()
            .expect("pushed")
            .tasks
            .push(SimTask { work, bytes });
        let pool = pools.last_mut().expect("pushed");
        pool.1 = pool.1.max(a.start + seconds);
    }
    let measured = Measured {
        wall: report.totals.wall_seconds,
        tasks: phases.iter().map(|p| p.tasks.len()).sum(),
        pools,
        workers,
        without_bytes,
    };
    (Workload { phases }, measured)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::json::{AttemptRecord, TaskRecord, TaskStatus, Totals};

    fn task(id: usize, phase: &str, start: f64, attempts: &[(f64, AttemptStatus)]) -> TaskRecord {
        TaskRecord {
            id,
            phase: phase.into(),
            kind: "frames".into(),
            frames: None,
            window: None,
            weight: 1,
            worker: Some(0),
            start: Some(start),
            seconds: attempts.last().map(|a| a.0),
            exit_status: TaskStatus::Ok,
            retries: 0,
            attempts: (attempts.iter().enumerate())
                .map(|(k, &(seconds, status))| AttemptRecord {
                    attempt: k as u32 + 1,
                    worker: k,
                    start,
                    seconds: Some(seconds),
                    result_bytes: Some(1000),
                    status,
                    failure: None,
                    args: Vec::new(),
                    place: None,
                })
                .collect(),
        }
    }

    #[test]
    fn tasks_are_read_phase_by_phase_with_the_costs_around_them_taken_off() {
        let report = RunReport {
            schema: "pipov-report".into(),
            version: 1,
            pipov_version: String::new(),
            povray_args: Vec::new(),
            options: None,
            mode: None,
            jobs: Some(1),
            notes: Vec::new(),
            tasks: vec![
                task(0, "reference", 0.0, &[(2.0, AttemptStatus::Ok)]),
                task(
                    1,
                    "windows",
                    0.0,
                    &[(1.0, AttemptStatus::Failed), (3.0, AttemptStatus::Ok)],
                ),
                task(2, "windows", 1.5, &[(1.5, AttemptStatus::Ok)]),
            ],
            workers: Vec::new(),
            hosts: Vec::new(),
            frames: Vec::new(),
            kept: Vec::new(),
            warnings: Vec::new(),
            totals: Totals {
                wall_seconds: 10.0,
                ..Totals::default()
            },
            incremental: None,
            outcome: crate::report::json::Outcome::Ok,
            error: None,
        };
        let costs = Costs {
            povray_idle: 0.5,
            per_message: 0.25,
            network: crate::sim::Network {
                latency: 0.0,
                bandwidth: 1000.0,
            },
            ..Costs::ZERO
        };
        let (work, m) = workload(&report, &costs, 1.0);
        let names: Vec<&str> = work.phases.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["reference", "windows"]);
        // Each less 0.5 idle, 2 x 0.25 messages and 1000 bytes at 1000 B/s.
        let works: Vec<f64> = work.tasks().map(|t| t.work).collect();
        assert_eq!(works, [0.0, 1.0, 0.0]);
        assert_eq!(
            m.pools,
            [("reference".into(), 2.0), ("windows".into(), 3.0)]
        );
        assert_eq!((m.workers, m.tasks, m.without_bytes), (2, 3, 0));
        assert_eq!(m.outside_pools(), 5.0);
    }
}
