//! One validated job: what the user asked for, checked and read once before anything runs. A
//! [`Job`] is POV-Ray's options resolved from the user's arguments, the scene read and scanned
//! once (the [`SceneModel`]), and the user's overrides of the time-dependence analysis; a
//! [`RenderConfig`] is how to render it (mode, workers, attempts). Every subcommand that takes a
//! scene builds one `Job` and hands it on; nothing after [`Job::read`] reads a scene file or
//! resolves an option again, and nothing changes a `Job` after it is built (the reach probe makes
//! a new one, [`Job::with_facts`]).
//!
//! Must not: run POV-Ray or print.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use serde::{Deserialize, Serialize};

use super::RenderError;
use crate::options::{self, Environment, Options};
use crate::plan::Mode;
use crate::run;
use crate::scene::analysis::{Overrides, Unfollowed};
use crate::scene::{Finding, SceneFacts, SceneModel};

/// What pipov learnt about an invocation before rendering; every subcommand that takes a scene
/// (`render`, `verify`, `analyze`, `options`, `bound`) builds one.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Job {
    pub env: Environment,
    pub options: Options,
    /// The scene's files, read and lexed once, what the scan found in them, and the
    /// time-dependence analysis once it is asked for: everything after [`Job::read`] takes the
    /// scene from here. Shared by every copy of this value (a clone is cheap).
    #[serde(skip)]
    pub scene: Arc<SceneModel>,
    /// What the scan found (`scene.facts`), less the statements the reach probe proved never
    /// run (`render::reach_probe`): what rendering goes by.
    pub facts: SceneFacts,
    /// Why a window of this scene can differ from the same window of a full render (empty: it
    /// cannot, and plain stock `povray` is the reference; otherwise stock with `+WT1` is).
    pub not_window_invariant: Vec<String>,
    /// Frame numbers to render in order (empty for a still).
    pub frames: Vec<i64>,
    /// The user's overrides of the time-dependence analysis.
    pub overrides: Overrides,
}

impl Job {
    /// The job for `povray_args` in this process's directory and environment.
    pub fn read(povray_args: &[String], overrides: Overrides) -> Result<Job, RenderError> {
        let env = Environment::from_process().map_err(RenderError::CurrentDir)?;
        Job::read_in(povray_args, overrides, env)
    }

    /// The job for `povray_args` as POV-Ray would see them in `env`: the options resolved, the
    /// scene read, resolved and scanned once.
    pub fn read_in(
        povray_args: &[String],
        overrides: Overrides,
        env: Environment,
    ) -> Result<Job, RenderError> {
        let options = options::resolve(povray_args, &env)?;
        let declared: Vec<String> = options.declares.iter().map(|(n, _)| n.clone()).collect();
        let scene = SceneModel::read(
            &options.input_file,
            options.include_header.as_deref(),
            &env.cwd,
            &options.library_paths,
            &declared,
        )?;
        let facts = scene.facts.clone();
        Ok(judge(env, options, Arc::new(scene), facts, overrides))
    }

    /// The same job with other facts (the reach probe's: what it proved never runs left out),
    /// and what they mean for rendering.
    pub fn with_facts(&self, facts: SceneFacts) -> Job {
        judge(
            self.env.clone(),
            self.options.clone(),
            self.scene.clone(),
            facts,
            self.overrides.clone(),
        )
    }

    pub fn window_invariant(&self) -> bool {
        self.not_window_invariant.is_empty()
    }

    /// The final file of a frame, absolute.
    pub fn final_path(&self, frame: Option<i64>) -> Option<PathBuf> {
        self.options
            .output_path(frame)
            .map(|p| self.env.cwd.join(p))
    }

    /// Whether the reach probe proved that this include, which the analysis did not follow,
    /// never runs in any frame: the scan could not follow it either (the scene's facts list it),
    /// and the job's facts do not (the probe asked about every such include on its line, and
    /// none ran).
    pub fn never_runs(&self, include: &Unfollowed) -> bool {
        let at = |f: &&Finding| f.place == include.place;
        include.why.scan_cannot_follow()
            && self.scene.facts.unresolved_includes.iter().any(|f| at(&f))
            && !self.facts.unresolved_includes.iter().any(|f| at(&f))
    }

    /// The frame keys in order: the frames of an animation, or the one image of a still.
    pub fn frame_keys(&self) -> Vec<Option<i64>> {
        if self.frames.is_empty() {
            vec![None]
        } else {
            self.frames.iter().map(|&f| Some(f)).collect()
        }
    }

    /// Pixels of the window rendered in each frame.
    pub fn window_pixels(&self) -> u64 {
        let w = &self.options.window;
        u64::from(w.end_row + 1 - w.start_row) * u64::from(w.end_col + 1 - w.start_col)
    }
}

/// What the options and the scene's facts mean for rendering.
fn judge(
    env: Environment,
    options: Options,
    scene: Arc<SceneModel>,
    facts: SceneFacts,
    overrides: Overrides,
) -> Job {
    let mut not_window_invariant: Vec<String> = facts
        .not_window_invariant
        .iter()
        .map(|f| f.to_string())
        .collect();
    if options.dither {
        not_window_invariant.push("dithering (Dither=on)".into());
    }
    // What the scan cannot follow may hold anything (motion, radiosity, file writes): such a
    // scene takes the safe path in every mode, as if it held all of them.
    not_window_invariant.extend(unfollowed(&facts));
    let frames = if options.is_animation() {
        options.frames().iter().map(|f| f.number).collect()
    } else {
        Vec::new()
    };
    Job {
        env,
        options,
        scene,
        facts,
        not_window_invariant,
        frames,
        overrides,
    }
}

/// The includes the scan could not follow, as reasons for the safe path.
pub fn unfollowed(facts: &SceneFacts) -> Vec<String> {
    facts
        .unresolved_includes
        .iter()
        .map(|f| format!("{f}: not followed, so what it adds is unknown"))
        .collect()
}

/// Attempts per task when POV-Ray crashes, hangs or writes garbage, unless the user says.
pub const DEFAULT_ATTEMPTS: u32 = 3;

/// How to render a [`Job`] (the CLI builds it; nothing here knows clap).
#[derive(Debug, Clone)]
pub struct RenderConfig {
    /// Worker processes; None: [`default_jobs`].
    pub jobs: Option<usize>,
    pub mode: Mode,
    /// The POV-Ray binary (a name is looked up on PATH).
    pub povray: PathBuf,
    pub max_attempts: u32,
    pub task_timeout: Option<Duration>,
    /// Incremental: halve probed frame ranges at least this many times (tests).
    pub probe_levels: usize,
    /// The incremental mode's marking strategy (`--marks`).
    pub marks: crate::plan::marks::Marks,
    /// At most this many POV-Ray processes at once in any phase (set by `render` from what
    /// the machine has free; None: no limit).
    pub worker_cap: Option<usize>,
    /// What carries the tasks out ([`crate::run::local`]: POV-Ray processes on this machine).
    pub executor: std::sync::Arc<dyn crate::run::Executor>,
    /// Where the tasks run: the facts the plan and the run go by.
    pub deployment: crate::run::Deployment,
    /// `--resume` (and `--restart`): keep the frames the manifest proves good.
    pub resume: Resume,
    /// The reach probe's marker nonce (None: a fresh random one); a farm plan's own, so that
    /// every machine derives the same probe and reads its markers.
    pub reach_nonce: Option<String>,
}

/// Whether a run keeps the frames of an earlier run of the same job (`--resume`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Resume {
    /// Stock's rules (`+C` skips non-empty frames; with a manifest it means `Keep`).
    Off,
    /// Keep the frames the manifest recorded whose files are unchanged; refuse a changed job.
    Keep,
    /// As `Keep`, but a changed job renders every frame again.
    Restart,
}

impl RenderConfig {
    /// Rendering in `mode` with `povray` on `backend`, and the defaults for the rest: the
    /// default number of workers, [`DEFAULT_ATTEMPTS`], no time-out.
    pub fn new(mode: Mode, povray: PathBuf, backend: run::Backend) -> RenderConfig {
        RenderConfig {
            jobs: None,
            mode,
            povray,
            max_attempts: DEFAULT_ATTEMPTS,
            task_timeout: None,
            probe_levels: 0,
            marks: crate::plan::marks::Marks::Exact,
            worker_cap: None,
            executor: backend.executor,
            deployment: backend.deployment,
            resume: Resume::Off,
            reach_nonce: None,
        }
    }
}

/// Three POV-Ray processes per core, one thread each: each process spends ~0.7 s of its life
/// idle in start-up, so one per core leaves cores idle between tasks. (Single-image mode once
/// ran one process per core with a thread per core; several threads are not repeatable.)
pub fn default_jobs(_mode: Mode) -> usize {
    3 * run::cores()
}

/// Jobs for unit tests: a scene written into a directory of its own, read as `Job::read` would,
/// with no povray.ini, home or system ini.
#[cfg(test)]
pub(crate) mod testing {
    use super::*;

    /// An environment in `dir` that sees no POV-Ray ini file.
    pub(crate) fn env_in(dir: &std::path::Path) -> Environment {
        Environment {
            cwd: dir.to_path_buf(),
            povini: None,
            home: None,
            system_ini: dir.join("no-povray.ini"),
        }
    }

    /// The job of `scene` (written as s.pov) with `args`, in a temporary directory of its own.
    pub(crate) fn job_in(scene: &str, args: &[&str]) -> (tempfile::TempDir, Job) {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(d.path().join("s.pov"), scene).unwrap();
        let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        let job = Job::read_in(&args, Overrides::default(), env_in(d.path())).unwrap();
        (d, job)
    }
}

#[cfg(test)]
mod tests {
    use super::testing::env_in;
    use super::*;

    #[test]
    fn a_job_carries_its_overrides_from_the_start() {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(d.path().join("s.pov"), "sphere { <clock, 0, 5>, 1 }\n").unwrap();
        let args: Vec<String> = ["+Is.pov", "+W16", "+H16", "+KFI1", "+KFF3"]
            .map(String::from)
            .to_vec();
        let overrides = Overrides {
            dynamic: vec!["x".into()],
            constant: vec!["clock".into()],
        };
        let job = Job::read_in(&args, overrides.clone(), env_in(d.path())).unwrap();
        assert_eq!(job.overrides.constant, overrides.constant);
        assert_eq!(job.frames, [1, 2, 3]);
        assert_eq!(job.window_pixels(), 256);
        // The scene is not read again: a copy with other facts shares the model.
        std::fs::remove_file(d.path().join("s.pov")).unwrap();
        let again = job.with_facts(job.facts.clone());
        assert!(Arc::ptr_eq(&job.scene, &again.scene));
        assert_eq!(again.overrides.dynamic, overrides.dynamic);
    }

    #[test]
    fn a_missing_scene_is_an_error_before_anything_runs() {
        let d = tempfile::tempdir().unwrap();
        let args = vec!["+Inone.pov".to_string()];
        assert!(Job::read_in(&args, Overrides::default(), env_in(d.path())).is_err());
    }

    #[test]
    fn the_config_s_defaults() {
        let c = RenderConfig::new(Mode::Complete, "povray".into(), run::Backend::local());
        assert_eq!(c.max_attempts, DEFAULT_ATTEMPTS);
        assert_eq!(c.jobs, None);
        assert!(c.task_timeout.is_none());
        assert!(default_jobs(Mode::Auto) >= 3);
    }
}
