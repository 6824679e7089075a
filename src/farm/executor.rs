//! The farm executor: the render loop's phases carried out by what is in the task directory.
//! A phase whose every task has a result there is replayed (its results handed back as a pool's
//! events, in plan order, with the seconds the tasks took, so that every choice the planner
//! makes from them comes out as it did); the first phase without is where the loop stops: the
//! plan writes it as the next stage, `pipov task` runs its one task of it, `pipov assemble`
//! lists what is missing.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Mutex;

use super::{PlanFile, Stage};
use crate::run::cache::scratch_named;
use crate::run::replay::replay;
use crate::run::results::{self, Loaded};
use crate::run::{Capacity, Event, Executor, Pool, PoolConfig, PoolOutcome, WorkTask, local};

/// What the render loop is run for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Role {
    /// `pipov plan`, `plan --next`: write the first phase without results as the next stage.
    Plan,
    /// `pipov task DIR K`: run task K, once its stage is the first without results.
    Task(usize),
    /// `pipov assemble`: every phase replayed, the frames written.
    Assemble,
}

/// Why the render loop stopped at a phase.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Stop {
    /// The stage is planned (`new`: by this run) and these tasks have no result, or a bad one
    /// (with why).
    Stage {
        number: usize,
        new: bool,
        left: Vec<(usize, Option<String>)>,
    },
    /// Task K ran here: None if it succeeded (or had a result already), else why it failed.
    Ran {
        id: usize,
        stage: usize,
        already: bool,
        error: Option<String>,
    },
    /// Task K was stopped by SIGINT or SIGTERM (its POV-Ray with it).
    Interrupted,
    /// Task K's stage is not the first without results.
    NotReady { id: usize, waiting: String },
    /// The plan does not hold the tasks its job gives.
    Refused(String),
}

#[derive(Debug)]
pub(super) struct Farm {
    dir: PathBuf,
    count: usize,
    role: Role,
    pub(super) plan: Mutex<PlanFile>,
    /// The phase the render loop announced last (its `Planned` event).
    pub(super) phase: Mutex<String>,
    pub(super) stop: Mutex<Option<Stop>>,
}

impl Farm {
    pub(super) fn new(dir: PathBuf, plan: PlanFile, role: Role) -> Farm {
        Farm {
            dir,
            count: plan.count.max(1),
            role,
            plan: Mutex::new(plan),
            phase: Mutex::new(String::new()),
            stop: Mutex::new(None),
        }
    }

    fn stopped(&self, stop: Stop) -> Pool {
        *self.stop.lock().expect("not poisoned") = Some(stop);
        Pool::from_fn(|_, _| PoolOutcome::Interrupted(0))
    }

    /// Run task `work` (as derived here, with this process's scratch directory) on this
    /// machine, and keep its result.
    fn run_here(&self, work: WorkTask, kept: &WorkTask, config: PoolConfig, stage: usize) -> Stop {
        let id = work.task.id;
        let _beat = results::heartbeat(&self.dir, id);
        let pool = local().start(vec![work], PoolConfig { jobs: 1, ..config });
        let mut error = Some("the task did not run".to_string());
        for event in pool.events.iter() {
            match event {
                Event::Succeeded {
                    output, seconds, ..
                } => {
                    let target = results::result_dir(&self.dir, id);
                    error = results::write(&target, kept, &output, seconds).err();
                }
                Event::Failed {
                    failure,
                    will_retry: false,
                    ..
                } => error = Some(failure.to_string()),
                _ => {}
            }
        }
        if let PoolOutcome::Interrupted(_) = pool.join() {
            return Stop::Interrupted;
        }
        let failed = results::failure_path(&self.dir, id);
        match &error {
            Some(why) => {
                if let Some(d) = failed.parent() {
                    let _ = std::fs::create_dir_all(d);
                }
                let _ = std::fs::write(&failed, format!("{why}\n"));
            }
            None => {
                let _ = std::fs::remove_file(&failed);
            }
        }
        Stop::Ran {
            id,
            stage,
            already: false,
            error,
        }
    }
}

/// Where a stage and the tasks derived for it first differ, if they do.
fn mismatch(stage: &Stage, derived: &[WorkTask], user_args: &[String]) -> Option<String> {
    if stage.user_args != user_args {
        return Some("its POV-Ray arguments".into());
    }
    if stage.tasks.len() != derived.len() {
        return Some(format!(
            "{} tasks where the job gives {}",
            stage.tasks.len(),
            derived.len()
        ));
    }
    (stage.tasks.iter().zip(derived))
        .find(|(a, b)| a != b)
        .map(|(a, _)| format!("task {}", a.task.id))
}

impl Executor for Farm {
    fn start(&self, tasks: Vec<WorkTask>, config: PoolConfig) -> Pool {
        let scratch = config.scratch.to_string_lossy().into_owned();
        let derived: Vec<WorkTask> = tasks.iter().map(|w| scratch_named(w, &scratch)).collect();
        let mut loaded: BTreeMap<usize, Loaded> = BTreeMap::new();
        let mut left: Vec<(usize, Option<String>)> = Vec::new();
        for w in &derived {
            match results::load(&results::result_dir(&self.dir, w.task.id), w) {
                Ok(Some(l)) => {
                    loaded.insert(w.task.id, l);
                }
                Ok(None) => left.push((w.task.id, None)),
                Err(why) => left.push((w.task.id, Some(why))),
            }
        }
        if left.is_empty() {
            return replay(derived, loaded, config.jobs);
        }
        let user_args = config.worker.user_args.clone();
        let mut plan = self.plan.lock().expect("not poisoned");
        let first = derived[0].task.id;
        let known = (plan.stages.iter()).find(|s| s.tasks.iter().any(|t| t.task.id == first));
        if let Some(stage) = known
            && let Some(what) = mismatch(stage, &derived, &user_args)
        {
            let n = stage.number;
            drop(plan);
            return self.stopped(Stop::Refused(format!(
                "stage {n} of the plan is not what its job gives ({what} differs): the plan \
                 was changed, or the scene or POV-Ray since it was made, or a task of an \
                 earlier stage was run again after this stage was planned (the stages after \
                 it follow from its first result): make a new plan"
            )));
        }
        let known = known.map(|s| s.number);
        match self.role {
            Role::Plan | Role::Assemble => {
                let (number, new) = match known {
                    Some(n) => (n, false),
                    None if self.role == Role::Plan => {
                        let n = plan.stages.len() + 1;
                        plan.stages.push(Stage {
                            number: n,
                            phase: self.phase.lock().expect("not poisoned").clone(),
                            user_args,
                            tasks: derived,
                        });
                        (n, true)
                    }
                    None => (plan.stages.len() + 1, false),
                };
                drop(plan);
                self.stopped(Stop::Stage { number, new, left })
            }
            Role::Task(id) => {
                let Some(i) = derived.iter().position(|w| w.task.id == id) else {
                    let waiting = match known {
                        Some(n) => format!("stage {n} has {} task(s) to finish", left.len()),
                        None => "the next stage is not planned: run `pipov plan --next`".into(),
                    };
                    drop(plan);
                    return self.stopped(Stop::NotReady { id, waiting });
                };
                let Some(stage) = known else {
                    drop(plan);
                    return self.stopped(Stop::NotReady {
                        id,
                        waiting: "its stage is not planned: run `pipov plan --next`".into(),
                    });
                };
                drop(plan);
                if loaded.contains_key(&id) {
                    return self.stopped(Stop::Ran {
                        id,
                        stage,
                        already: true,
                        error: None,
                    });
                }
                let work = tasks.into_iter().nth(i).expect("the task is derived");
                let stop = self.run_here(work, &derived[i], config, stage);
                self.stopped(stop)
            }
        }
    }

    fn capacity(&self, jobs: usize) -> Capacity {
        Capacity {
            workers: jobs,
            cores: self.count,
        }
    }

    fn cores(&self) -> usize {
        self.count
    }

    fn writes_frames(&self) -> bool {
        self.role == Role::Assemble
    }

    fn sized_here(&self) -> bool {
        false
    }
}
