//! A farm task's failure, kept in `DIR/failed/K` (JSON) by the `pipov task` that failed: POV-Ray's
//! message, and whether it is the scene's own error. A scene error (POV-Ray's parse error or
//! `#error`) comes back on every machine and every attempt, so the plan cannot go on and the
//! commands that wait for the task say so (exit 1); any other failure (a full disk, a POV-Ray
//! that could not start, crashed or hung) is the machine's, and the task can be run again.
//! The record names the plan (its binding) and the task as derived, so that a failure counts
//! only for the task it was the failure of.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::run::WorkTask;
use crate::run::result_store::{self, FAILED, failure_path};

/// The version of a failure record.
const VERSION: u32 = 1;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(super) enum Kind {
    /// The scene's: fix it and make a new plan.
    Scene,
    /// The machine's: run the task again.
    Transient,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Failed {
    version: u32,
    pub(super) kind: Kind,
    /// What POV-Ray (or pipov) said, with file and line for a parse error.
    pub(super) message: String,
    /// The plan's identity ([`super::identity`]).
    binding: String,
    /// The task as `pipov task` derived it.
    work: WorkTask,
    /// Where it ran.
    host: String,
}

impl Failed {
    pub(super) fn new(kind: Kind, message: String, binding: &str, work: &WorkTask) -> Failed {
        Failed {
            version: VERSION,
            kind,
            message,
            binding: binding.to_string(),
            work: work.clone(),
            host: crate::run::owner::Owner::current().host,
        }
    }

    /// Write it as task `id`'s failure in `dir` (best effort: the task's exit status and
    /// message say the same).
    pub(super) fn write(&self, dir: &Path, id: usize) {
        let mut text = serde_json::to_string_pretty(self).expect("failures serialise");
        text.push('\n');
        let _ = result_store::put_in(dir, FAILED, &id.to_string(), text.as_bytes());
    }

    /// Task `id`'s failure in `dir`, if there is one that this pipov reads.
    pub(super) fn read(dir: &Path, id: usize) -> Option<Failed> {
        let bytes = std::fs::read(failure_path(dir, id)).ok()?;
        serde_json::from_slice::<Failed>(&bytes)
            .ok()
            .filter(|f| f.version == VERSION)
    }

    pub(super) fn remove(dir: &Path, id: usize) {
        let _ = result_store::remove_in(dir, FAILED, &id.to_string());
    }

    /// Whether this is a scene error of `work` as derived under `binding`.
    pub(super) fn is_scene_error_of(&self, work: &WorkTask, binding: &str) -> bool {
        self.kind == Kind::Scene && self.binding == binding && self.work == *work
    }

    /// Whether this is a scene error of `work` as the plan lists it (`pipov status`, which
    /// derives nothing).
    pub(super) fn is_scene_error_listed(&self, work: &WorkTask) -> bool {
        self.kind == Kind::Scene && self.work == *work
    }
}

/// The scene error of `work` (derived under `binding`) recorded in `dir`, if there is one.
pub(super) fn scene_error(dir: &Path, work: &WorkTask, binding: &str) -> Option<String> {
    Failed::read(dir, work.task.id)
        .filter(|f| f.is_scene_error_of(work, binding))
        .map(|f| f.message)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::Task;
    use crate::run::Expect;

    fn work(id: usize) -> WorkTask {
        WorkTask {
            task: Task {
                id,
                frames: None,
                window: None,
                weight: 1,
            },
            pass_args: vec![],
            expect: Expect::OneImage,
            idle: false,
        }
    }

    #[test]
    fn a_scene_error_counts_only_for_its_task_and_plan() {
        let d = tempfile::tempdir().unwrap();
        let msg = "File 'e.pov' line 4: Parse Error: boom".to_string();
        Failed::new(Kind::Scene, msg.clone(), "plan A", &work(2)).write(d.path(), 2);
        assert_eq!(scene_error(d.path(), &work(2), "plan A"), Some(msg));
        assert_eq!(scene_error(d.path(), &work(2), "plan B"), None);
        let mut other = work(2);
        other.pass_args.push("+W2".into());
        assert_eq!(scene_error(d.path(), &other, "plan A"), None);
        Failed::new(Kind::Transient, "full".into(), "plan A", &work(2)).write(d.path(), 2);
        assert_eq!(scene_error(d.path(), &work(2), "plan A"), None);
        // The plain text of an older pipov is no record.
        std::fs::write(failure_path(d.path(), 2), "cannot start povray\n").unwrap();
        assert!(Failed::read(d.path(), 2).is_none());
        Failed::remove(d.path(), 2);
        assert!(!failure_path(d.path(), 2).exists());
    }
}
