//! The animation a planner plans for: its frames and the machines' counts.

use std::path::PathBuf;

use super::Window;

/// What every planner of an animation's phases plans from, decided by the caller.
#[derive(Debug, Clone)]
pub struct Animation {
    /// The frames to render, in order.
    pub frames: Vec<i64>,
    /// The render window.
    pub window: Window,
    pub block_size: u32,
    pub cores: usize,
    /// Workers of the phases that fill the cores (complete rendering's, the probe levels').
    pub jobs: usize,
    /// Workers of the latency-bound phases, extents and windows (`cost::pass_jobs`).
    pub pass_jobs: usize,
    /// The user antialiases (the probes trace at threshold 0).
    pub antialias: bool,
    /// The extents pass's main file, written before the first phase.
    pub extents_main: PathBuf,
    /// What the tasks are spread over when that is more than this machine (every MPI worker
    /// rank's slots and every host's cores); None on one machine. The phases' own `jobs` stay
    /// this machine's counts, which the executor maps onto the ranks.
    pub spread: Option<Spread>,
}

impl Animation {
    /// The cores, jobs and pass jobs that tasks are split for: every machine's.
    pub fn spread(&self) -> Spread {
        self.spread.unwrap_or(Spread {
            cores: self.cores,
            jobs: self.jobs,
            pass_jobs: self.pass_jobs,
        })
    }
}

/// The counts of [`Animation`] over every machine the executor runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Spread {
    pub cores: usize,
    pub jobs: usize,
    pub pass_jobs: usize,
}
