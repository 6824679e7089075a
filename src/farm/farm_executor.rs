//! The farm executor: the render loop's phases carried out by what is in the task directory.
//! A phase whose every task has a result there is replayed (its results handed back as a pool's
//! events, in plan order, with the seconds the tasks took, so that every choice the planner
//! makes from them comes out as it did); the first phase without is where the loop stops: the
//! plan writes it as the next stage, `pipov task` runs its one task of it, `pipov assemble`
//! lists what is missing. Every result is read and written under the plan's identity (the
//! binding), so that a result of another plan is refused, not replayed; a task that failed with
//! a scene error stops whatever waits for it.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Mutex;

use super::failed::{self, Failed, Kind};
use super::{PlanFile, Stage};
use crate::run::cache::scratch_named;
use crate::run::replay::replay;
use crate::run::result_store::{self, Loaded, Unusable};
use crate::run::{
    Deployment, Event, Executor, Machines, Pool, PoolConfig, PoolOutcome, WorkTask, local,
};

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
    /// Task K ran here: None if it succeeded (or had a result already), else why it failed
    /// (`scene`: with an error in the scene, which every run of it gets again).
    Ran {
        id: usize,
        stage: usize,
        already: bool,
        error: Option<String>,
        scene: bool,
    },
    /// Tasks of the stage failed with an error in the scene: it can never be done.
    SceneError {
        number: usize,
        failed: Vec<(usize, String)>,
    },
    /// Task K was stopped by SIGINT or SIGTERM (its POV-Ray with it).
    Interrupted,
    /// Task K's stage is not the first without results.
    NotReady { id: usize, waiting: String },
    /// The plan does not hold the tasks its job gives.
    Refused(String),
}

impl Stop {
    /// Task `id` of stage `stage` has its whole result already.
    fn already(id: usize, stage: usize) -> Stop {
        Stop::Ran {
            id,
            stage,
            already: true,
            error: None,
            scene: false,
        }
    }
}

#[derive(Debug)]
pub(super) struct Farm {
    dir: PathBuf,
    count: usize,
    role: Role,
    /// The plan's identity, which its results are bound to.
    binding: String,
    pub(super) plan: Mutex<PlanFile>,
    /// The phase the render loop announced last (its `Planned` event).
    pub(super) phase: Mutex<String>,
    pub(super) stop: Mutex<Option<Stop>>,
}

impl Farm {
    pub(super) fn new(dir: PathBuf, plan: PlanFile, role: Role, binding: String) -> Farm {
        Farm {
            dir,
            count: plan.count.max(1),
            role,
            binding,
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
        let _beat = result_store::heartbeat(&self.dir, id);
        let pool = local().start(vec![work], PoolConfig { jobs: 1, ..config });
        let mut error = Some(("the task did not run".to_string(), Kind::Transient));
        for event in pool.events.iter() {
            match event {
                Event::Succeeded {
                    output, seconds, ..
                } => {
                    let target = result_store::result_dir(&self.dir, id);
                    error = result_store::write(&target, kept, &self.binding, &output, seconds)
                        .err()
                        .map(|why| (why, Kind::Transient));
                }
                Event::Failed {
                    failure,
                    will_retry: false,
                    ..
                } => {
                    let kind = match failure.is_scene_error() {
                        true => Kind::Scene,
                        false => Kind::Transient,
                    };
                    error = Some((failure.to_string(), kind));
                }
                _ => {}
            }
        }
        if let PoolOutcome::Interrupted(_) = pool.join() {
            return Stop::Interrupted;
        }
        match &error {
            Some((why, kind)) => {
                Failed::new(*kind, why.clone(), &self.binding, kept).write(&self.dir, id)
            }
            None => Failed::remove(&self.dir, id),
        }
        Stop::Ran {
            id,
            stage,
            already: false,
            scene: matches!(error, Some((_, Kind::Scene))),
            error: error.map(|(why, _)| why),
        }
    }
}

/// Why task `id` (of stage `its`) cannot run while the loop stops at stage `number`: 75 while
/// that stage (planned, since it comes before the task's) can still be done, else why not.
fn waiting(
    id: usize,
    its: usize,
    number: usize,
    left: &[(usize, Option<String>)],
    scene: &[(usize, String)],
) -> Stop {
    if number > its {
        // Its stage was passed without it: the stages no longer follow as they were planned.
        return Stop::Refused(format!(
            "task {id} is no longer among the tasks its job gives (stage {its} follows otherwise \
             from the results before it, which were run again or changed): make a new plan"
        ));
    }
    if let Some((failed, why)) = scene.first() {
        return Stop::Refused(format!(
            "task {id} waits for stage {number}, whose task {failed} failed with an error in \
             the scene, which every run of it gets again: {why}"
        ));
    }
    Stop::NotReady {
        id,
        waiting: format!("stage {number} has {} task(s) to finish", left.len()),
    }
}

/// The refusal of results of another plan in this plan's task directory.
fn refused_foreign(foreign: &[(usize, String)]) -> String {
    let lines: Vec<String> = (foreign.iter())
        .map(|(id, why)| format!("task {id}: {why}"))
        .collect();
    format!(
        "{} result(s) in the task directory are not this plan's (a task directory holds one \
         plan; remove them, and then run the tasks again):\n  {}",
        foreign.len(),
        lines.join("\n  ")
    )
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

/// What the farm's directory holds for the tasks of a stage.
struct StageResults {
    /// The whole results, by task id.
    loaded: BTreeMap<usize, Loaded>,
    /// The tasks left to run, each with why its result cannot be used, if it has one.
    left: Vec<(usize, Option<String>)>,
    /// The tasks whose results are another job's (`binding` names this one), with why.
    foreign: Vec<(usize, String)>,
}

/// The results in the farm's `dir` of the `derived` tasks.
fn load_results(dir: &std::path::Path, binding: &str, derived: &[WorkTask]) -> StageResults {
    let mut loaded: BTreeMap<usize, Loaded> = BTreeMap::new();
    let mut left: Vec<(usize, Option<String>)> = Vec::new();
    let mut foreign: Vec<(usize, String)> = Vec::new();
    for w in derived {
        let id = w.task.id;
        match result_store::load(&result_store::result_dir(dir, id), w, binding) {
            Ok(Some(l)) => {
                loaded.insert(id, l);
            }
            Ok(None) => left.push((id, None)),
            Err(u @ Unusable::Foreign { .. }) => {
                foreign.push((id, u.to_string()));
                left.push((id, Some(u.to_string())));
            }
            Err(Unusable::Bad(why)) => left.push((id, Some(why))),
        }
    }
    StageResults {
        loaded,
        left,
        foreign,
    }
}

impl Executor for Farm {
    fn start(&self, tasks: Vec<WorkTask>, config: PoolConfig) -> Pool {
        let scratch = config.scratch.to_string_lossy().into_owned();
        let derived: Vec<WorkTask> = tasks.iter().map(|w| scratch_named(w, &scratch)).collect();
        let StageResults {
            loaded,
            left,
            foreign,
        } = load_results(&self.dir, &self.binding, &derived);
        let mut plan = self.plan.lock().expect("not poisoned");
        let first = derived[0].task.id;
        let known = (plan.stages.iter()).find(|s| s.tasks.iter().any(|t| t.task.id == first));
        if left.is_empty() {
            if let Role::Task(id) = self.role
                && loaded.contains_key(&id)
            {
                // Its result is whole and its stage follows: done, whatever comes after.
                let stage = known.map_or(0, |s| s.number);
                drop(plan);
                return self.stopped(Stop::already(id, stage));
            }
            return replay(derived, loaded, config.jobs);
        }
        let user_args = config.worker.user_args.clone();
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
        // A scene error comes back on every run: what waits for its task waits for ever.
        let scene: Vec<(usize, String)> = (derived.iter())
            .filter(|w| left.iter().any(|(id, _)| *id == w.task.id))
            .filter_map(|w| {
                failed::scene_error(&self.dir, w, &self.binding).map(|m| (w.task.id, m))
            })
            .collect();
        let number = known.unwrap_or(plan.stages.len() + 1);
        match self.role {
            Role::Plan | Role::Assemble => {
                if !foreign.is_empty() {
                    drop(plan);
                    return self.stopped(Stop::Refused(refused_foreign(&foreign)));
                }
                if !scene.is_empty() {
                    drop(plan);
                    return self.stopped(Stop::SceneError {
                        number,
                        failed: scene,
                    });
                }
                let new = known.is_none() && self.role == Role::Plan;
                if new {
                    plan.stages.push(Stage {
                        number,
                        phase: self.phase.lock().expect("not poisoned").clone(),
                        user_args,
                        tasks: derived,
                    });
                }
                drop(plan);
                self.stopped(Stop::Stage { number, new, left })
            }
            Role::Task(id) => {
                let Some(i) = derived.iter().position(|w| w.task.id == id) else {
                    let its = plan.stage_of(id).map_or(0, |s| s.number);
                    drop(plan);
                    return self.stopped(waiting(id, its, number, &left, &scene));
                };
                drop(plan);
                if let Some((_, why)) = foreign.iter().find(|(f, _)| *f == id) {
                    return self.stopped(Stop::Refused(refused_foreign(&[(id, why.clone())])));
                }
                let Some(stage) = known else {
                    return self.stopped(Stop::NotReady {
                        id,
                        waiting: "its stage is not planned: run `pipov plan --next`".into(),
                    });
                };
                if loaded.contains_key(&id) {
                    return self.stopped(Stop::already(id, stage));
                }
                let work = tasks.into_iter().nth(i).expect("the task is derived");
                let stop = self.run_here(work, &derived[i], config, stage);
                self.stopped(stop)
            }
        }
    }
}

impl Farm {
    /// Where its tasks run: each on a farm node, planned for the cores the plan recorded; frames
    /// are written only when the results are assembled.
    pub fn deployment(&self) -> Deployment {
        Deployment {
            cores: self.count,
            machines: Machines::One,
            writes_frames: self.role == Role::Assemble,
            sized_here: false,
        }
    }
}
