//! plan.json: a farm plan's stages and tasks, and what binds a result to its plan.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::plan::Mode;
use crate::plan::marks::Marks;
use crate::render::manifest::JobRecord;
use crate::run::WorkTask;
use crate::scene::analysis::Overrides;

/// The plan's file in the task directory.
pub const PLAN_FILE: &str = "plan.json";

/// What `format` says in every plan.
pub const FORMAT: &str = "pipov farm plan";

/// The plan format's version; another is refused.
pub const VERSION: u32 = 1;

/// `DIR/plan.json` (docs/plan-schema.json).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanFile {
    pub format: String,
    pub version: u32,
    /// The pipov binary the command lines name, as the command that wrote them was told
    /// (`--pipov`, or itself); never read back into a command line.
    pub pipov: PathBuf,
    /// The task directory, absolute.
    pub dir: PathBuf,
    /// The directory the plan was made in, where every task runs.
    pub cwd: PathBuf,
    /// POV-Ray's arguments, as given to `pipov plan`.
    pub args: Vec<String>,
    pub mode: Mode,
    pub marks: Marks,
    pub overrides: Overrides,
    /// The tasks the farm runs at once, which the planner plans for (`--count`).
    pub count: usize,
    /// Attempts per task on the machine that runs it.
    pub attempts: u32,
    /// The reach probe's marker nonce, the same for every machine (hex).
    pub nonce: String,
    /// The job as `--resume` records it: the resolved options, POV-Ray's version, the SHA-256
    /// of every input the scan lists.
    pub job: JobRecord,
    /// The stages planned so far, in order.
    pub stages: Vec<Stage>,
    /// Every stage is planned and the results are in: `pipov assemble` is next.
    pub complete: bool,
}

/// One stage: the tasks of one phase of the render loop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stage {
    /// From 1.
    pub number: usize,
    /// The phase (`complete`, `single`, `extents`, `reference`, `probes`, `windows`, ...).
    pub phase: String,
    /// POV-Ray's arguments every task of the stage starts from.
    pub user_args: Vec<String>,
    /// The tasks, in the order the planner hands them out (largest first); pass files named
    /// under [`SCRATCH`].
    pub tasks: Vec<WorkTask>,
}

impl PlanFile {
    pub fn path(dir: &Path) -> PathBuf {
        dir.join(PLAN_FILE)
    }

    /// Read and check the format (not the contents: [`trust`] does that).
    pub fn read(dir: &Path) -> Result<PlanFile, String> {
        let path = PlanFile::path(dir);
        let bytes = std::fs::read(&path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => not_a_task_dir(dir),
            _ => format!("{}: {e}", path.display()),
        })?;
        let plan: PlanFile =
            serde_json::from_slice(&bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        if plan.format != FORMAT || plan.version != VERSION {
            return Err(format!(
                "{}: not a version {VERSION} pipov plan (format {:?}, version {})",
                path.display(),
                plan.format,
                plan.version
            ));
        }
        Ok(plan)
    }

    /// Write the plan, `tasks-S.txt` of every stage and `tasks.txt` (the last stage's), each
    /// under a temporary name renamed into place.
    pub fn write(&self, dir: &Path) -> Result<(), String> {
        let mut text = serde_json::to_string_pretty(self).expect("plans serialise");
        text.push('\n');
        write_atomic(&PlanFile::path(dir), text.as_bytes())?;
        for stage in &self.stages {
            write_atomic(
                &dir.join(format!("tasks-{}.txt", stage.number)),
                self.commands(stage).as_bytes(),
            )?;
        }
        let last = self
            .stages
            .last()
            .map_or(String::new(), |s| self.commands(s));
        write_atomic(&dir.join("tasks.txt"), last.as_bytes())
    }

    /// The stage's command lines, one per task.
    pub fn commands(&self, stage: &Stage) -> String {
        stage
            .tasks
            .iter()
            .map(|t| self.command(t.task.id) + "\n")
            .collect()
    }

    /// The command line that runs task `id`.
    pub fn command(&self, id: usize) -> String {
        format!(
            "{} task {} {id}",
            quoted(&self.pipov.to_string_lossy()),
            quoted(&self.dir.to_string_lossy())
        )
    }

    /// The stage task `id` belongs to.
    pub fn stage_of(&self, id: usize) -> Option<&Stage> {
        self.stages
            .iter()
            .find(|s| s.tasks.iter().any(|t| t.task.id == id))
    }
}

/// Why `dir` is refused where a task directory is wanted.
pub(crate) fn not_a_task_dir(dir: &Path) -> String {
    format!("{} is not a task directory (no {PLAN_FILE})", dir.display())
}

/// The identity of a plan, to which its results and failures are bound: the job as this
/// machine derives it (what [`JobRecord::changes_since`] compares, so that every machine that
/// accepts the plan computes the same) and the plan's nonce, which no other plan has.
pub(crate) fn identity(job: &JobRecord, nonce: &str) -> String {
    let bound = (
        FORMAT,
        &job.mode,
        &job.marks,
        &job.povray,
        &job.options,
        &job.inputs,
        nonce,
    );
    let bytes = serde_json::to_vec(&bound).expect("jobs serialise");
    format!("plan {}", crate::run::digest::sha256_hex(&bytes))
}

/// A word of a command line, quoted for a POSIX shell where it needs it (farm managers run the
/// task lists through one; pipov never does).
fn quoted(word: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "/._-+=:,@%".contains(c);
    if !word.is_empty() && word.chars().all(plain) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

/// Write `bytes` at `path` under a temporary name in the same directory, then rename it.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let err = |e: std::io::Error| format!("{}: {e}", path.display());
    let mut tmp = tempfile::Builder::new()
        .prefix(".new.")
        .tempfile_in(dir)
        .map_err(err)?;
    use std::io::Write;
    tmp.write_all(bytes)
        .and_then(|_| tmp.as_file().sync_all())
        .map_err(err)?;
    tmp.persist(path).map_err(|e| err(e.error))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_words_are_quoted_only_where_a_shell_needs_it() {
        assert_eq!(quoted("/usr/bin/pipov"), "/usr/bin/pipov");
        assert_eq!(quoted("/tmp/my farm"), "'/tmp/my farm'");
        assert_eq!(quoted("it's"), r"'it'\''s'");
        assert_eq!(quoted(""), "''");
    }
}
