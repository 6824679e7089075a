//! `pipov plan`, `plan --next`, `task`, `assemble` and `status`: each reads (or writes) the plan,
//! re-reads the job, and runs the render loop with the [`Farm`] executor in its role.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::SystemTime;

use super::FarmError;
use super::failed::Failed;
use super::farm_executor::{Farm, Role, Stop};
use super::{FORMAT, PlanFile, VERSION, identity, not_a_task_dir, trust};
use crate::options::Environment;
use crate::plan::Mode;
use crate::plan::marks::Marks;
use crate::render::RenderError;
use crate::render::event::{RenderEvent, RenderSummary};
use crate::render::job::{Job, RenderConfig, Resume};
use crate::render::{self, manifest::JobRecord};
use crate::run::result_store::{self, HEARTBEAT, Unusable};
use crate::run::{povray_program, povray_version};
use crate::scene::analysis::Overrides;

/// What `pipov plan` is asked for.
#[derive(Debug, Clone)]
pub struct PlanRequest {
    /// The task directory (`--tasks`).
    pub dir: PathBuf,
    /// The tasks the farm runs at once (`--count`).
    pub count: usize,
    /// The pipov binary the command lines name (`--pipov`; default: this one).
    pub pipov: Option<PathBuf>,
    pub mode: Mode,
    pub marks: Marks,
    pub overrides: Overrides,
    pub povray: PathBuf,
    pub attempts: u32,
    /// POV-Ray's arguments.
    pub args: Vec<String>,
}

fn farm_err(e: impl std::fmt::Display) -> FarmError {
    FarmError::Refused(e.to_string())
}

fn current_dir() -> Result<PathBuf, FarmError> {
    (std::env::current_dir().and_then(|d| d.canonicalize())).map_err(FarmError::CurrentDir)
}

/// A plan read again and checked, with what this machine derives for it.
struct Opened {
    dir: PathBuf,
    plan: PlanFile,
    job: Job,
    povray: PathBuf,
    /// The plan's identity, from the job derived here ([`identity`]).
    binding: String,
}

/// What a task directory holds of a plan: a new plan is not made where any of it is.
const PLAN_PARTS: [&str; 4] = [super::PLAN_FILE, "results", "failed", "running"];

/// Ok if `dir` holds a plan (its plan.json), else why it is no task directory.
pub fn task_dir(dir: &Path) -> Result<(), FarmError> {
    let path = PlanFile::path(dir);
    match std::fs::metadata(&path) {
        Ok(m) if m.is_file() => Ok(()),
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(farm_err(format!("{}: {e}", path.display())))
        }
        _ => Err(farm_err(not_a_task_dir(dir))),
    }
}

/// `pipov plan ARGS --tasks DIR`: the plan and its first stage's tasks. Returns what to tell
/// the user.
pub fn plan(req: &PlanRequest) -> Result<String, FarmError> {
    let cwd = current_dir()?;
    let pipov = trust::pipov_command(req.pipov.as_deref(), &cwd).map_err(farm_err)?;
    if PlanFile::path(&req.dir).exists() {
        return Err(farm_err(format!(
            "{} holds a plan already: `pipov plan --next {}` plans its next stage; a new plan \
             needs a new directory",
            req.dir.display(),
            req.dir.display()
        )));
    }
    // Another plan's results and failures are bound to it: every command of the new plan
    // would refuse them, so it needs a directory without them.
    let held: Vec<&str> = (PLAN_PARTS.iter().copied())
        .filter(|p| std::fs::symlink_metadata(req.dir.join(p)).is_ok())
        .collect();
    if !held.is_empty() {
        return Err(farm_err(format!(
            "{} holds {} of another plan: a new plan needs a directory without them (remove \
             them, or give another directory)",
            req.dir.display(),
            held.join(", ")
        )));
    }
    std::fs::create_dir_all(&req.dir)
        .map_err(|e| farm_err(format!("{}: {e}", req.dir.display())))?;
    let dir =
        (req.dir.canonicalize()).map_err(|e| farm_err(format!("{}: {e}", req.dir.display())))?;
    let job = Job::read(&req.args, req.overrides.clone())?;
    let povray = povray_program(&req.povray).map_err(RenderError::from)?;
    let plan = PlanFile {
        format: FORMAT.into(),
        version: VERSION,
        pipov,
        dir: dir.clone(),
        cwd: cwd.clone(),
        args: req.args.clone(),
        mode: req.mode,
        marks: req.marks,
        overrides: req.overrides.clone(),
        count: req.count.max(1),
        attempts: req.attempts.max(1),
        nonce: crate::passes::reach_nonce(),
        job: record(&job, req.mode, req.marks, &povray),
        stages: Vec::new(),
        complete: false,
    };
    // What a task would refuse is refused here first.
    trust::check_plan(&plan, &dir, &cwd).map_err(farm_err)?;
    trust::check_job(&job, &dir, &cwd).map_err(farm_err)?;
    if !plan.job.unlisted.is_empty() {
        eprintln!(
            "pipov: warning: tasks cannot prove these inputs the same as here (the scan cannot \
             list them): {}",
            plan.job.unlisted.join("; ")
        );
    }
    plan.write(&dir).map_err(farm_err)?;
    let binding = identity(&plan.job, &plan.nonce);
    step(&Opened {
        dir,
        plan,
        job,
        povray,
        binding,
    })
}

/// `pipov plan --next DIR`: the results of the last stage replayed, and the next stage written,
/// its command lines naming `pipov` (`--pipov`) or this binary, never the plan's field.
pub fn next(dir: &Path, pipov: Option<&Path>) -> Result<String, FarmError> {
    step(&open(dir, pipov)?)
}

/// Run the loop in the plan role: the stage it stops at written, or the plan marked complete.
fn step(o: &Opened) -> Result<String, FarmError> {
    let dir = o.dir.as_path();
    let (result, farm) = drive(o, Role::Plan, &mut |_| {});
    let mut plan = farm.plan.lock().expect("not poisoned").clone();
    let stop = farm.stop.lock().expect("not poisoned").take();
    match (result, stop) {
        (Ok(_), _) => {
            plan.complete = true;
            plan.write(dir).map_err(farm_err)?;
            Ok(format!(
                "every stage's results are in: `pipov assemble {}` writes the frames",
                dir.display()
            ))
        }
        (Err(RenderError::Interrupted), Some(Stop::Stage { number, new, left })) => {
            let stage = &plan.stages[number - 1];
            if new {
                plan.write(dir).map_err(farm_err)?;
                return Ok(format!(
                    "stage {number} ({}): {} task(s) in {}/tasks-{number}.txt (and tasks.txt); \
                     once they are done, `pipov plan --next {}`",
                    stage.phase,
                    stage.tasks.len(),
                    dir.display(),
                    dir.display()
                ));
            }
            Err(FarmError::NotReady(format!(
                "stage {number} ({}) is not done: {}",
                stage.phase,
                listed(&plan, &left)
            )))
        }
        (Err(RenderError::Interrupted), Some(stop)) => Err(stopped(&plan, stop)),
        (Err(e), _) => Err(e.into()),
    }
}

/// `pipov task DIR K`: task K derived from the plan's job, run here, its result kept in DIR.
pub fn task(dir: &Path, id: usize) -> Result<String, FarmError> {
    let o = open(dir, None)?;
    let (dir, plan) = (&o.dir, &o.plan);
    if plan.stage_of(id).is_none() && plan.complete {
        return Err(farm_err(format!(
            "the plan in {} has no task {id}",
            dir.display()
        )));
    }
    if plan.stage_of(id).is_none() {
        let planned = plan.stages.iter().map(|s| s.tasks.len()).sum::<usize>();
        return Err(FarmError::NotReady(format!(
            "task {id} is in no stage planned yet ({planned} task(s) in {} stage(s)); \
             `pipov plan --next {}` plans the next stage",
            plan.stages.len(),
            dir.display()
        )));
    }
    let already = format!(
        "task {id}: its result is in {}/results already",
        dir.display()
    );
    // A whole result of this plan is done whatever the plan's state (later stages planned
    // or not): a farm manager that runs the task again must not requeue it.
    if let Some(listed) = (plan.stage_of(id).into_iter())
        .flat_map(|s| s.tasks.iter())
        .find(|t| t.task.id == id)
    {
        match result_store::load(&result_store::result_dir(dir, id), listed, &o.binding) {
            Ok(Some(_)) => return Ok(already),
            Err(why @ Unusable::Foreign { .. }) => {
                return Err(farm_err(format!(
                    "task {id}: {why}: a task directory holds one plan's results; remove it to \
                     run the task"
                )));
            }
            _ => {}
        }
    }
    let (result, farm) = drive(&o, Role::Task(id), &mut |_| {});
    let plan = farm.plan.lock().expect("not poisoned").clone();
    let stop = farm.stop.lock().expect("not poisoned").take();
    match (result, stop) {
        (Err(RenderError::Interrupted), Some(Stop::Ran { already: true, .. })) => Ok(already),
        (Ok(_), _) => Err(farm_err(format!(
            "task {id} is not among the tasks the plan's job gives: make a new plan"
        ))),
        (
            Err(RenderError::Interrupted),
            Some(Stop::Ran {
                stage, error: None, ..
            }),
        ) => Ok(format!("task {id} (stage {stage}) done")),
        (Err(RenderError::Interrupted), Some(stop)) => Err(stopped(&plan, stop)),
        (Err(e), _) => Err(e.into()),
    }
}

/// `pipov assemble DIR`: every result checked, then replayed with the frames written.
pub fn assemble(
    dir: &Path,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<(Job, RenderSummary), FarmError> {
    let o = open(dir, None)?;
    let (dir, plan) = (&o.dir, &o.plan);
    // First without writing anything: a missing or bad result, or a stage not planned yet,
    // is found before a frame is written.
    let (result, farm) = drive(&o, Role::Plan, &mut |_| {});
    let stop = farm.stop.lock().expect("not poisoned").take();
    match (result, stop) {
        (Ok(_), _) => {}
        (Err(RenderError::Interrupted), Some(Stop::Stage { number, new, left })) => {
            return Err(farm_err(if new {
                format!(
                    "stage {number} is not planned yet: `pipov plan --next {}`",
                    dir.display()
                )
            } else {
                format!(
                    "stage {number} is not done, no frame written: {}",
                    listed(plan, &left)
                )
            }));
        }
        (Err(RenderError::Interrupted), Some(stop)) => return Err(stopped(plan, stop)),
        (Err(e), _) => return Err(e.into()),
    }
    let (result, _) = drive(&o, Role::Assemble, on_event);
    Ok((o.job, result?))
}

/// What `pipov status` prints, and why it exits 1 after printing it.
pub struct Status {
    pub text: String,
    /// Tasks failed with an error in the scene: the plan cannot be done.
    pub error: Option<FarmError>,
}

/// `pipov status DIR`: every stage's tasks done, running, failed and left.
pub fn status(dir: &Path) -> Result<Status, FarmError> {
    task_dir(dir)?;
    let plan = PlanFile::read(dir).map_err(farm_err)?;
    let mut scene = Vec::new();
    let now = SystemTime::now();
    let mut out = format!(
        "{}: mode {:?}, {} stage(s) planned{}\n",
        dir.display(),
        plan.mode,
        plan.stages.len(),
        if plan.complete {
            "; every result is in: `pipov assemble` is next"
        } else {
            ""
        }
    );
    for stage in &plan.stages {
        let (mut done, mut running, mut failed, mut left) = (0, Vec::new(), Vec::new(), 0);
        for t in &stage.tasks {
            let id = t.task.id;
            let beat = result_store::heartbeat_path(dir, id);
            let age = (std::fs::metadata(&beat).and_then(|m| m.modified()))
                .ok()
                .and_then(|m| now.duration_since(m).ok());
            if result_store::has_result(dir, id) {
                done += 1;
            } else if let Some(age) = age.filter(|a| *a < 3 * HEARTBEAT) {
                let who = std::fs::read_to_string(&beat).unwrap_or_default();
                running.push(format!("{id} ({}, {}s ago)", who.trim(), age.as_secs()));
            } else if let Some(f) = Failed::read(dir, id) {
                // The plan's own listing of the task, as status derives nothing.
                if f.is_scene_error_listed(t) {
                    scene.push((id, f.message.clone()));
                }
                failed.push(format!("{id}: {}", f.message));
            } else if let Ok(why) = std::fs::read_to_string(result_store::failure_path(dir, id)) {
                failed.push(format!("{id}: {}", why.trim()));
            } else {
                left += 1;
            }
        }
        out += &format!(
            "stage {} ({}): {} task(s): {done} done, {} running, {} failed, {left} left\n",
            stage.number,
            stage.phase,
            stage.tasks.len(),
            running.len(),
            failed.len()
        );
        for r in running {
            out += &format!("  running {r}\n");
        }
        for f in failed {
            out += &format!("  failed {f}\n");
        }
    }
    let error = (!scene.is_empty()).then(|| farm_err(scene_errors(&scene)));
    Ok(Status { text: out, error })
}

/// Tasks that failed with an error in the scene, each with POV-Ray's message.
fn scene_errors(failed: &[(usize, String)]) -> String {
    let lines: Vec<String> = (failed.iter())
        .map(|(id, why)| format!("task {id}: {why}"))
        .collect();
    format!(
        "{} task(s) failed with an error in the scene, which every run of them gets again (fix \
         the scene and make a new plan):\n  {}",
        failed.len(),
        lines.join("\n  ")
    )
}

/// The ids of the last stage's tasks without a result, comma-separated (`sbatch --array`).
pub fn ids_left(dir: &Path) -> Result<String, FarmError> {
    task_dir(dir)?;
    let plan = PlanFile::read(dir).map_err(farm_err)?;
    let ids: Vec<String> = (plan.stages.last().iter())
        .flat_map(|s| s.tasks.iter())
        .map(|t| t.task.id)
        .filter(|&id| !result_store::has_result(dir, id))
        .map(|id| id.to_string())
        .collect();
    Ok(ids.join(","))
}

/// The plan in `dir` and its job, read again and checked ([`trust`]), its command lines naming
/// `pipov` (or this binary).
fn open(dir: &Path, pipov: Option<&Path>) -> Result<Opened, FarmError> {
    task_dir(dir)?;
    let cwd = current_dir()?;
    let pipov = trust::pipov_command(pipov, &cwd).map_err(farm_err)?;
    let dir = (dir.canonicalize()).map_err(|e| farm_err(format!("{}: {e}", dir.display())))?;
    let mut plan = PlanFile::read(&dir).map_err(farm_err)?;
    trust::check_plan(&plan, &dir, &cwd).map_err(farm_err)?;
    plan.pipov = pipov;
    let env = Environment::from_process().map_err(FarmError::CurrentDir)?;
    let job = Job::read_in(&plan.args, plan.overrides.clone(), env)?;
    trust::check_job(&job, &dir, &cwd).map_err(farm_err)?;
    let povray = povray_program(Path::new("povray")).map_err(RenderError::from)?;
    let here = record(&job, plan.mode, plan.marks, &povray);
    let changed = here.changes_since(&plan.job);
    if !changed.is_empty() {
        return Err(farm_err(format!(
            "{}: job: not the job this machine reads: {}",
            PlanFile::path(&dir).display(),
            changed.join("; ")
        )));
    }
    let binding = identity(&here, &plan.nonce);
    Ok(Opened {
        dir,
        plan,
        job,
        povray,
        binding,
    })
}

fn record(job: &Job, mode: Mode, marks: Marks, povray: &Path) -> JobRecord {
    let version = povray_version(povray).unwrap_or_else(|e| e);
    JobRecord::of(job, &format!("{mode:?}"), &format!("{marks:?}"), &version)
}

/// The render loop over the farm executor in `role`.
fn drive(
    o: &Opened,
    role: Role,
    on_event: &mut dyn FnMut(RenderEvent),
) -> (Result<RenderSummary, RenderError>, Arc<Farm>) {
    let plan = o.plan.clone();
    let (mode, marks, count, attempts) = (plan.mode, plan.marks, plan.count, plan.attempts);
    let nonce = plan.nonce.clone();
    let farm = Arc::new(Farm::new(o.dir.clone(), plan, role, o.binding.clone()));
    let backend = crate::run::Backend {
        executor: farm.clone(),
        deployment: farm.deployment(),
    };
    let cfg = RenderConfig {
        jobs: Some(count),
        marks,
        max_attempts: attempts,
        resume: Resume::Off,
        reach_nonce: Some(nonce),
        ..RenderConfig::new(mode, o.povray.clone(), backend)
    };
    let result = render::render(&cfg, &o.job, &mut |e| {
        if let RenderEvent::Planned { phase, .. } = &e {
            *farm.phase.lock().expect("not poisoned") = phase.name().to_string();
        }
        on_event(e)
    });
    (result, farm)
}

/// The tasks left, each with why its result does not count and the command that runs it.
fn listed(plan: &PlanFile, left: &[(usize, Option<String>)]) -> String {
    let lines: Vec<String> = left
        .iter()
        .map(|(id, why)| {
            format!(
                "task {id}: {} (run: {})",
                why.as_deref().unwrap_or("no result"),
                plan.command(*id)
            )
        })
        .collect();
    format!("{} task(s) left:\n  {}", left.len(), lines.join("\n  "))
}

fn stopped(plan: &PlanFile, stop: Stop) -> FarmError {
    match stop {
        Stop::Ran {
            id,
            error: Some(why),
            scene: true,
            ..
        } => farm_err(format!(
            "task {id} failed with an error in the scene, which every run of it gets again \
             (fix the scene and make a new plan): {why}"
        )),
        Stop::Ran {
            id,
            error: Some(why),
            ..
        } => farm_err(format!(
            "task {id} failed: {why} (run again: {})",
            plan.command(id)
        )),
        Stop::SceneError { number, failed } => farm_err(format!(
            "stage {number} cannot be done: {}",
            scene_errors(&failed)
        )),
        Stop::NotReady { id, waiting } => FarmError::NotReady(format!(
            "task {id} cannot start yet: {waiting}; run it again later"
        )),
        Stop::Refused(why) => farm_err(why),
        Stop::Stage { number, left, .. } => farm_err(format!(
            "stage {number} is not done: {}",
            listed(plan, &left)
        )),
        Stop::Ran { id, .. } => farm_err(format!("task {id} stopped")),
        Stop::Interrupted => FarmError::Render(RenderError::Interrupted),
    }
}
