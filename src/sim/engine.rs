//! The discrete-event simulation of the manager/worker pool: an event queue over f64 seconds,
//! no clocks and no I/O. It follows `run::pool` and `run::mpi` step by step:
//!
//! - each phase is a pool of its own: its tasks start when the previous phase has ended (and
//!   the manager has spent `between_phases` on the next plan);
//! - the agenda is the planner's order; a free worker takes the front task, the last worker
//!   freed first (the pool's free list is a stack); worker k of a pool joins k x `stagger` late;
//! - the manager is one server: handing a task out costs `per_message`, taking a result in
//!   costs `per_message` plus its bytes over the manager's link (the MPI thread receives one
//!   result after another), in the order they arrive;
//! - a task reaches its worker one latency (and its message's bytes) later, POV-Ray idles
//!   `povray_idle`, then traces its CPU seconds at the rank's speed; processes on one host share
//!   its cores equally (with other users' CPU-bound processes, `host_background`) when there
//!   are more of them than cores; its result leaves one latency
//!   before it reaches the manager's queue;
//! - a worker is free again when the manager has taken its result in.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, VecDeque};

use serde::{Deserialize, Serialize};

use super::model_input::{Cluster, Costs, SimPhase, Workload};

/// What the simulated run did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Seconds from the launch to the end, `launch` and `finish` included.
    pub wall: f64,
    pub phases: Vec<PhaseOutcome>,
    /// Per worker slot (rank by rank, as the pool numbers them): seconds from its tasks'
    /// hand-outs to their results taken in, and the tasks it carried out.
    pub slot_busy: Vec<f64>,
    pub slot_tasks: Vec<usize>,
    /// Seconds the manager spent on messages (its utilisation is this over the pools' time).
    pub manager_busy: f64,
    /// Bytes of results the manager took in.
    pub result_bytes: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhaseOutcome {
    pub name: String,
    /// Seconds from the launch.
    pub start: f64,
    pub end: f64,
    /// Seconds from the last task's hand-out to the phase's end: workers run out of tasks.
    pub tail: f64,
    /// Worker-seconds idle in the tail: the phase's end minus each worker's last result.
    pub tail_idle: f64,
}

impl Outcome {
    /// Seconds the pools ran (the phases, without launch, finish and the gaps between them).
    pub fn pool_seconds(&self) -> f64 {
        self.phases.iter().map(|p| p.end - p.start).sum()
    }

    /// The tails of every phase, summed.
    pub fn tail(&self) -> f64 {
        self.phases.iter().map(|p| p.tail).sum()
    }
}

/// Simulate `work` on `cluster` at `costs`.
pub fn simulate(work: &Workload, cluster: &Cluster, costs: &Costs) -> Outcome {
    let slots: Vec<Slot> = (cluster.ranks.iter())
        .flat_map(|r| {
            std::iter::repeat_n(
                Slot {
                    speed: r.speed,
                    host: r.host,
                },
                r.slots,
            )
        })
        .collect();
    let mut out = Outcome {
        wall: 0.0,
        phases: Vec::new(),
        slot_busy: vec![0.0; slots.len()],
        slot_tasks: vec![0; slots.len()],
        manager_busy: 0.0,
        result_bytes: 0.0,
    };
    let mut now = costs.launch;
    for (k, phase) in work.phases.iter().enumerate() {
        if phase.tasks.is_empty() {
            continue;
        }
        if k > 0 && !out.phases.is_empty() {
            now += costs.between_phases;
        }
        let p = Pool::new(
            &slots,
            &cluster.host_cores,
            &cluster.host_background,
            costs,
            phase,
            now,
        )
        .run(&mut out);
        now = p.end;
        out.phases.push(p);
    }
    out.wall = now + costs.finish;
    out
}

#[derive(Debug, Clone, Copy)]
struct Slot {
    speed: f64,
    host: usize,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Ev {
    Join(usize),
    /// POV-Ray starts tracing (after the message's trip and its idle).
    Trace(usize),
    /// The result reaches the manager's queue.
    Arrive(usize),
    /// The manager is done with its current message.
    ManagerDone,
}

#[derive(Debug, Clone, Copy)]
struct Timed {
    at: f64,
    /// Ties go in the order the events were made.
    seq: u64,
    ev: Ev,
}

impl PartialEq for Timed {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Timed {}
impl PartialOrd for Timed {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Timed {
    // Reversed: the heap's top is the earliest.
    fn cmp(&self, o: &Self) -> Ordering {
        (o.at.total_cmp(&self.at)).then(o.seq.cmp(&self.seq))
    }
}

#[derive(Debug, Clone, Copy)]
enum Job {
    HandOut(usize),
    TakeIn(usize),
}

struct Pool<'a> {
    slots: &'a [Slot],
    host_cores: &'a [f64],
    background: &'a [f64],
    costs: &'a Costs,
    phase: &'a SimPhase,
    start: f64,
    now: f64,
    seq: u64,
    events: BinaryHeap<Timed>,
    agenda: VecDeque<usize>,
    free: Vec<usize>,
    /// The task each slot holds.
    holds: Vec<Option<usize>>,
    /// Tracing: (slot, CPU seconds left at speed 1).
    tracing: Vec<(usize, f64)>,
    host_busy: Vec<usize>,
    manager: VecDeque<Job>,
    manager_busy: bool,
    /// When each slot's current task was handed out (for its busy time).
    handed_at: Vec<f64>,
    last_result: Vec<f64>,
    last_hand_out: f64,
    done: usize,
}

impl<'a> Pool<'a> {
    fn new(
        slots: &'a [Slot],
        host_cores: &'a [f64],
        background: &'a [f64],
        costs: &'a Costs,
        phase: &'a SimPhase,
        start: f64,
    ) -> Pool<'a> {
        let mut pool = Pool {
            slots,
            host_cores,
            background,
            costs,
            phase,
            start,
            now: start,
            seq: 0,
            events: BinaryHeap::new(),
            agenda: (0..phase.tasks.len()).collect(),
            free: Vec::new(),
            holds: vec![None; slots.len()],
            tracing: Vec::new(),
            host_busy: vec![0; host_cores.len().max(1)],
            manager: VecDeque::new(),
            manager_busy: false,
            handed_at: vec![start; slots.len()],
            last_result: vec![start; slots.len()],
            last_hand_out: start,
            done: 0,
        };
        if !slots.is_empty() {
            pool.free.push(0);
        }
        for k in 1..slots.len() {
            pool.at(start + costs.stagger * k as f64, Ev::Join(k));
        }
        pool
    }

    fn at(&mut self, at: f64, ev: Ev) {
        self.seq += 1;
        self.events.push(Timed {
            at,
            seq: self.seq,
            ev,
        });
    }

    /// The speed at which slot `s` traces now.
    fn rate(&self, s: usize) -> f64 {
        let slot = self.slots[s];
        let other = self.background.get(slot.host).copied().unwrap_or(0.0);
        let busy = self.host_busy[slot.host] as f64 + other;
        let cores = self
            .host_cores
            .get(slot.host)
            .copied()
            .unwrap_or(f64::INFINITY);
        slot.speed * (cores / busy).min(1.0)
    }

    fn run(mut self, out: &mut Outcome) -> PhaseOutcome {
        let n = self.phase.tasks.len();
        if self.slots.is_empty() {
            // No worker: the phase never ends; the model says so with an infinite time.
            return self.outcome(f64::INFINITY);
        }
        loop {
            self.hand_out();
            if self.done == n {
                break;
            }
            let next_trace = (0..self.tracing.len())
                .map(|i| {
                    let (s, left) = self.tracing[i];
                    (i, self.now + left / self.rate(s))
                })
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let next_event = self.events.peek().map(|t| t.at);
            let t = match (next_trace, next_event) {
                (Some((_, a)), Some(b)) => a.min(b),
                (Some((_, a)), None) => a,
                (None, Some(b)) => b,
                (None, None) => unreachable!("tasks left with nothing to wait for"),
            };
            let dt = t - self.now;
            for i in 0..self.tracing.len() {
                let s = self.tracing[i].0;
                let r = self.rate(s);
                self.tracing[i].1 -= dt * r;
            }
            self.now = t;
            match (next_trace, next_event) {
                (Some((i, a)), b) if b.is_none_or(|b| a <= b) => {
                    let (s, _) = self.tracing.swap_remove(i);
                    self.host_busy[self.slots[s].host] -= 1;
                    let latency = self.costs.network.latency;
                    self.at(self.now + latency, Ev::Arrive(s));
                }
                _ => {
                    let ev = self.events.pop().expect("an event").ev;
                    self.event(ev, out);
                }
            }
        }
        let end = self.now;
        self.outcome(end)
    }

    fn outcome(&self, end: f64) -> PhaseOutcome {
        PhaseOutcome {
            name: self.phase.name.clone(),
            start: self.start,
            end,
            tail: end - self.last_hand_out,
            tail_idle: self.last_result.iter().map(|r| end - r).sum(),
        }
    }

    fn hand_out(&mut self) {
        while !self.agenda.is_empty() && !self.free.is_empty() {
            let task = self.agenda.pop_front().expect("not empty");
            let s = self.free.pop().expect("not empty");
            self.holds[s] = Some(task);
            self.handed_at[s] = self.now;
            self.last_hand_out = self.now;
            self.manager_job(Job::HandOut(s));
        }
    }

    fn manager_job(&mut self, job: Job) {
        self.manager.push_back(job);
        if !self.manager_busy {
            self.manager_next();
        }
    }

    fn manager_next(&mut self) {
        let Some(job) = self.manager.front().copied() else {
            self.manager_busy = false;
            return;
        };
        self.manager_busy = true;
        let c = self.costs;
        let cost = match job {
            Job::HandOut(_) => c.per_message,
            Job::TakeIn(s) => c.per_message + self.task(s).bytes / c.network.bandwidth,
        };
        self.at(self.now + cost, Ev::ManagerDone);
    }

    fn task(&self, s: usize) -> super::model_input::SimTask {
        self.phase.tasks[self.holds[s].expect("the slot holds a task")]
    }

    fn event(&mut self, ev: Ev, out: &mut Outcome) {
        match ev {
            Ev::Join(k) => {
                if !self.agenda.is_empty() {
                    self.free.push(k);
                }
                // A worker that joins when the agenda is empty is never used: the pool stops
                // waiting for joins then.
            }
            Ev::Trace(s) => {
                self.host_busy[self.slots[s].host] += 1;
                self.tracing.push((s, self.task(s).work));
            }
            Ev::Arrive(s) => self.manager_job(Job::TakeIn(s)),
            Ev::ManagerDone => {
                let job = self.manager.pop_front().expect("the manager had a job");
                let c = self.costs;
                let cost = match job {
                    Job::HandOut(_) => c.per_message,
                    Job::TakeIn(s) => c.per_message + self.task(s).bytes / c.network.bandwidth,
                };
                out.manager_busy += cost;
                match job {
                    Job::HandOut(s) => {
                        let trip = c.network.latency + c.attempt_bytes / c.network.bandwidth;
                        self.at(self.now + trip + c.povray_idle, Ev::Trace(s));
                    }
                    Job::TakeIn(s) => {
                        out.result_bytes += self.task(s).bytes;
                        out.slot_busy[s] += self.now - self.handed_at[s];
                        out.slot_tasks[s] += 1;
                        self.last_result[s] = self.now;
                        self.holds[s] = None;
                        self.done += 1;
                        self.free.push(s);
                    }
                }
                self.manager_next();
            }
        }
    }
}
