//! What the scale model is given: the work (phases of tasks, each its CPU seconds at speed 1
//! and the bytes of its result), the cluster (worker slots on ranks that may share a host's
//! cores) and the costs of a distributed run. Plain values, read from a run report or a
//! scene's measured tasks by [`super::fit`].

use serde::{Deserialize, Serialize};

/// One task as the model sees it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimTask {
    /// CPU seconds at speed index 1, POV-Ray's start-up idle excluded.
    pub work: f64,
    /// Bytes of its result (images and text), sent from the worker to the manager.
    pub bytes: f64,
}

/// A pool: its tasks in the planner's hand-out order. A phase's tasks start only when the
/// previous phase has ended (each phase is a pool of its own, as in `render::phase`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimPhase {
    pub name: String,
    pub tasks: Vec<SimTask>,
}

/// Everything a run renders.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Workload {
    pub phases: Vec<SimPhase>,
}

impl Workload {
    /// CPU seconds at speed 1 of every task.
    pub fn work(&self) -> f64 {
        self.tasks().map(|t| t.work).sum()
    }

    pub fn tasks(&self) -> impl Iterator<Item = &SimTask> {
        self.phases.iter().flat_map(|p| p.tasks.iter())
    }
}

/// A worker rank: its POV-Ray processes at once (`--jobs`), its speed index, and the host whose
/// cores it runs on (ranks on one host share its cores).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RankSpec {
    pub slots: usize,
    pub speed: f64,
    pub host: usize,
}

/// The worker ranks and the cores of each host they run on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cluster {
    pub ranks: Vec<RankSpec>,
    /// Cores of host k; a host's running POV-Ray processes (single-threaded, `+WT1`) share
    /// them equally when there are more of them than cores.
    pub host_cores: Vec<f64>,
    /// CPU-bound processes of other users on host k, sharing its cores with the workers' (the
    /// check on a shared machine); none when missing.
    #[serde(default)]
    pub host_background: Vec<f64>,
}

impl Cluster {
    /// One host per rank, each with as many cores as the rank has slots: no sharing.
    pub fn dedicated(speeds: &[f64], slots: usize) -> Cluster {
        Cluster {
            ranks: (speeds.iter().enumerate())
                .map(|(host, &speed)| RankSpec { slots, speed, host })
                .collect(),
            host_cores: vec![slots as f64; speeds.len()],
            host_background: Vec::new(),
        }
    }

    /// `ranks` ranks of `slots` slots at speed 1 on one host of `cores` cores (the check on
    /// one machine).
    pub fn shared(ranks: usize, slots: usize, cores: f64) -> Cluster {
        Cluster {
            ranks: (0..ranks)
                .map(|_| RankSpec {
                    slots,
                    speed: 1.0,
                    host: 0,
                })
                .collect(),
            host_cores: vec![cores],
            host_background: Vec::new(),
        }
    }

    /// The summed speed index of the workers' POV-Ray processes (a rank of two slots counts
    /// twice), the efficiency's denominator.
    pub fn summed_speed(&self) -> f64 {
        self.ranks.iter().map(|r| r.speed * r.slots as f64).sum()
    }

    pub fn slots(&self) -> usize {
        self.ranks.iter().map(|r| r.slots).sum()
    }
}

/// The network between the workers and the manager.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Network {
    /// One message's latency, seconds.
    pub latency: f64,
    /// Bytes per second into the manager (one link: results arrive one after another).
    pub bandwidth: f64,
}

impl Network {
    /// Gigabit Ethernet: 1 Gbit/s, 50 µs.
    pub const GIGABIT: Network = Network {
        latency: 50e-6,
        bandwidth: 125e6,
    };
    /// 10 Gbit/s Ethernet: 10 Gbit/s, 20 µs.
    pub const TEN_GIGABIT: Network = Network {
        latency: 20e-6,
        bandwidth: 1.25e9,
    };
}

/// What a distributed run costs beyond its tasks' CPU time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Costs {
    /// Seconds from the launch (`mpirun`) to the first pool's start: MPI, the hellos, the
    /// version checks, reading and planning the job.
    pub launch: f64,
    /// Seconds from the last pool's end to the run's end (the last frames written, MPI ended).
    pub finish: f64,
    /// Seconds between one phase's end and the next one's start (the manager plans it).
    pub between_phases: f64,
    /// The manager's time per message, seconds: once to hand a task out, once to take its
    /// result in. The manager is one thread: its messages are served one after another.
    pub per_message: f64,
    /// Bytes of a task's message to its worker.
    pub attempt_bytes: f64,
    /// POV-Ray's idle at start, seconds of wall time (it uses almost no CPU).
    pub povray_idle: f64,
    /// Worker k of a pool asks for its first task k times this late (`PoolConfig::stagger`).
    pub stagger: f64,
    pub network: Network,
}

impl Costs {
    /// No costs at all: the ideal machine.
    pub const ZERO: Costs = Costs {
        launch: 0.0,
        finish: 0.0,
        between_phases: 0.0,
        per_message: 0.0,
        attempt_bytes: 0.0,
        povray_idle: 0.0,
        stagger: 0.0,
        network: Network {
            latency: 0.0,
            bandwidth: f64::INFINITY,
        },
    };
}

/// The costs measured on this machine (2 cores, OpenMPI over loopback and shared memory,
/// POV-Ray 3.7), docs/SCALE.md "Parameters": `launch` and `finish` are set from the run being
/// modelled; the network is replaced by the one asked for.
pub const MEASURED_HERE: Costs = Costs {
    launch: 0.0,
    finish: 0.0,
    between_phases: 0.05,
    per_message: 3.5e-3,
    attempt_bytes: 2.0e3,
    povray_idle: 0.69,
    stagger: 0.7,
    // Both sides poll every 500 µs when idle (`run::mpi`): a quarter of a millisecond each way
    // on average, and shared memory for the bytes.
    network: Network {
        latency: 0.5e-3,
        bandwidth: 1.0e9,
    },
};
