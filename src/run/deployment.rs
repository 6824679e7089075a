//! Where a run's tasks are carried out, as a value passed beside the executor: the facts the
//! planner and the engine go by (the cores planned for, how many POV-Ray processes a phase
//! gets, whether frames are written here, whether this machine's memory bounds the
//! processes). Whoever starts a run says where it runs; nothing is a process-wide default.

use std::collections::BTreeMap;
use std::sync::Arc;

use super::executor::{Executor, Local};

/// The POV-Ray processes a phase runs at once, and the cores they share, over every machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Capacity {
    pub workers: usize,
    pub cores: usize,
}

/// One worker machine of a distributed run, as it introduced itself.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WorkerMachine {
    pub host: String,
    pub cores: usize,
    /// The user's `--jobs` for it; None: as many per core as the phase asks per core here.
    pub jobs: Option<usize>,
}

impl WorkerMachine {
    /// Its POV-Ray processes for a phase that asks for `jobs` on a machine of `here` cores.
    pub fn slots(&self, jobs: usize, here: usize) -> usize {
        (self.jobs)
            .unwrap_or_else(|| (jobs * self.cores).div_ceil(here.max(1)))
            .max(1)
    }
}

/// Where the processes run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Machines {
    /// One machine (this one, or each farm node): a phase runs the processes it asks for.
    One,
    /// Worker ranks of an MPI run: each its own share; `here`: the manager's cores.
    Ranks {
        here: usize,
        workers: Vec<WorkerMachine>,
    },
}

/// The facts of where a run's tasks are carried out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Deployment {
    /// The cores the planner plans for (the cost model's share of the cores, the default
    /// numbers of processes): this machine's, every worker host's once, or what a farm plan
    /// recorded.
    pub cores: usize,
    pub machines: Machines,
    /// Whether the run writes its frames (and locks their directory): false where a farm
    /// plan's results are only replayed to plan the next stage or to derive a task.
    pub writes_frames: bool,
    /// Whether the processes run on this machine, so that its free memory and /tmp bound how
    /// many run at once.
    pub sized_here: bool,
}

impl Deployment {
    /// POV-Ray processes on this machine.
    pub fn here() -> Deployment {
        Deployment {
            cores: super::cores(),
            machines: Machines::One,
            writes_frames: true,
            sized_here: true,
        }
    }

    /// The worker ranks of an MPI run, whose manager has `here` cores.
    pub fn ranks(here: usize, workers: Vec<WorkerMachine>) -> Deployment {
        let hosts: BTreeMap<&str, usize> = (workers.iter())
            .map(|w| (w.host.as_str(), w.cores))
            .collect();
        let cores = hosts.values().sum::<usize>().max(1);
        Deployment {
            cores,
            machines: Machines::Ranks { here, workers },
            writes_frames: true,
            sized_here: false,
        }
    }

    /// What a phase that asks for `jobs` POV-Ray processes has to run on: what the planner
    /// plans for (complete mode's split tail frames, single-image mode's equal chunks).
    pub fn capacity(&self, jobs: usize) -> Capacity {
        let workers = match &self.machines {
            Machines::One => jobs,
            Machines::Ranks { here, workers } => workers.iter().map(|w| w.slots(jobs, *here)).sum(),
        };
        Capacity {
            workers,
            cores: self.cores,
        }
    }
}

/// What carries a run's tasks out, and the facts of where.
#[derive(Debug, Clone)]
pub struct Backend {
    pub executor: Arc<dyn Executor>,
    pub deployment: Deployment,
}

impl Backend {
    /// POV-Ray processes on this machine.
    pub fn local() -> Backend {
        Backend {
            executor: Arc::new(Local),
            deployment: Deployment::here(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_machine_runs_what_a_phase_asks_for() {
        let d = Deployment {
            cores: 2,
            ..Deployment::here()
        };
        assert_eq!(
            d.capacity(6),
            Capacity {
                workers: 6,
                cores: 2
            }
        );
    }

    #[test]
    fn worker_ranks_share_by_their_cores_unless_given_jobs_and_count_each_host_once() {
        let w = |host: &str, cores, jobs| WorkerMachine {
            host: host.into(),
            cores,
            jobs,
        };
        // Two ranks on one 4-core host, one on an 8-core host; the manager has 2 cores.
        let d = Deployment::ranks(
            2,
            vec![w("a", 4, None), w("a", 4, None), w("b", 8, Some(3))],
        );
        assert_eq!(d.cores, 12);
        // 6 per 2 cores here: 12 on each 4-core rank, 3 where the user said so.
        assert_eq!(
            d.capacity(6),
            Capacity {
                workers: 27,
                cores: 12
            }
        );
        assert!(!d.sized_here && d.writes_frames);
    }
}
