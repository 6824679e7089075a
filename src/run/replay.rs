//! Results recorded earlier handed back as a pool's events, as if the tasks ran now: a farm
//! plan's results (`farm`), an interrupted run's kept results ([`super::cache`]).

use std::collections::BTreeMap;
use std::sync::mpsc::SyncSender;

use tokio::sync::mpsc::UnboundedReceiver;

use super::result_store::Loaded;
use super::{Control, Event, Failure, Pool, PoolOutcome, WorkOutput, WorkTask};
use crate::plan::Task;

/// Which tasks a request names.
pub type Which = Box<dyn Fn(&Task) -> bool + Send>;

/// The cancel and drop requests received so far.
#[derive(Default)]
pub struct Requests {
    cancelled: Vec<Which>,
    dropped: Vec<Which>,
}

impl Requests {
    /// Take every request sent so far.
    pub fn drain(&mut self, control: &mut UnboundedReceiver<Control>) {
        while let Ok(c) = control.try_recv() {
            match c {
                Control::Cancel(w) => self.cancelled.push(w),
                Control::Drop(w) => self.dropped.push(w),
                Control::Unidle(_) => {}
            }
        }
    }

    pub fn cancels(&self, t: &Task) -> bool {
        self.cancelled.iter().any(|f| f(t))
    }

    /// Whether a task not started yet is to be left out.
    pub fn leaves_out(&self, t: &Task) -> bool {
        self.cancels(t) || self.dropped.iter().any(|f| f(t))
    }
}

/// The recorded results handed back as a pool's events, in plan order: each task started when
/// the one before ended, taking the seconds it took when it ran. Cancel and drop requests the
/// consumer sends are honoured from the next task on, as a pool would: a cancelled task's
/// result is not handed back. `attempt`: the attempt number the events carry (0: a result of
/// an earlier run, kept). False if the consumer went away.
pub fn replay_into(
    events: &SyncSender<Event>,
    control: &mut UnboundedReceiver<Control>,
    requests: &mut Requests,
    tasks: &[WorkTask],
    loaded: &mut BTreeMap<usize, Loaded>,
    jobs: usize,
    attempt: u32,
) -> bool {
    let mut at = 0.0;
    for (i, w) in tasks.iter().enumerate() {
        let id = w.task.id;
        let Some(l) = loaded.remove(&id) else {
            continue;
        };
        requests.drain(control);
        if requests.leaves_out(&w.task) {
            continue;
        }
        let worker = i % jobs.max(1);
        let started = Event::Started {
            task: id,
            worker,
            attempt,
            at,
            args: Vec::new(),
            place: None,
        };
        // The consumer has handled every event before this one once it takes this.
        if events.send(started).is_err() {
            return false;
        }
        requests.drain(control);
        let end = at + l.seconds;
        let event = if requests.cancels(&w.task) {
            Event::Failed {
                task: id,
                worker,
                attempt,
                at: end,
                seconds: l.seconds,
                failure: Failure::Cancelled,
                will_retry: false,
                output: WorkOutput::default(),
            }
        } else {
            Event::Succeeded {
                task: id,
                worker,
                attempt,
                at: end,
                seconds: l.seconds,
                output: l.output,
            }
        };
        at = end;
        if events.send(event).is_err() {
            return false;
        }
    }
    true
}

/// A pool that hands back the recorded results of `tasks` ([`replay_into`]) and ends.
pub fn replay(tasks: Vec<WorkTask>, mut loaded: BTreeMap<usize, Loaded>, jobs: usize) -> Pool {
    Pool::from_fn(move |events, mut control| {
        let mut requests = Requests::default();
        replay_into(
            &events,
            &mut control,
            &mut requests,
            &tasks,
            &mut loaded,
            jobs,
            1,
        );
        PoolOutcome::Finished
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::{Expect, Pool};

    fn work(id: usize) -> WorkTask {
        WorkTask::frames(
            Task {
                id,
                frames: None,
                window: None,
                weight: 1,
            },
            Expect::Exit,
        )
    }

    fn loaded(ids: &[usize]) -> BTreeMap<usize, Loaded> {
        (ids.iter())
            .map(|&id| {
                let output = WorkOutput {
                    debug: format!("task {id}"),
                    ..WorkOutput::default()
                };
                (
                    id,
                    Loaded {
                        output,
                        seconds: 1.5,
                    },
                )
            })
            .collect()
    }

    /// Every result in plan order, each task starting when the one before ended; a cancel the
    /// consumer sends while it handles a task's result holds from the next task on.
    #[test]
    fn results_come_back_in_order_and_a_cancel_holds_from_the_next_task() {
        let pool: Pool = replay((0..4).map(work).collect(), loaded(&[0, 1, 2, 3]), 2);
        let mut seen = Vec::new();
        for event in pool.events.iter() {
            match event {
                Event::Started {
                    task, at, attempt, ..
                } => {
                    assert_eq!(at, 1.5 * task as f64);
                    assert_eq!(attempt, 1);
                }
                Event::Succeeded { task, output, .. } => {
                    assert_eq!(output.debug, format!("task {task}"));
                    seen.push(task);
                    if task == 1 {
                        let c = Control::Cancel(Box::new(|t: &Task| t.id >= 3));
                        assert!(pool.control.send(c).is_ok());
                    }
                }
                other => panic!("{other:?}"),
            }
        }
        assert_eq!(pool.join(), PoolOutcome::Finished);
        assert_eq!(
            seen,
            [0, 1, 2],
            "task 3 was cancelled after task 1's result"
        );
    }

    /// Tasks without a recorded result are not handed back at all.
    #[test]
    fn only_recorded_results_come_back() {
        let pool = replay((0..3).map(work).collect(), loaded(&[1]), 1);
        let ids: Vec<usize> = (pool.events.iter())
            .filter_map(|e| match e {
                Event::Succeeded { task, .. } => Some(task),
                _ => None,
            })
            .collect();
        assert_eq!(ids, [1]);
    }
}
