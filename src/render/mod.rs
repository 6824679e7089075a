//! The manager: resolve the options, scan the scene, plan, run the pool, and assemble and commit
//! each frame as soon as its parts are in. Image work happens here, on the calling thread; the
//! pool runs on a thread of its own with its own tokio runtime and talks in events.

mod assemble;
mod commit;
mod destination;
mod incremental;
mod owner;
mod phase;
mod reach;
pub mod resources;
mod scratch;
mod state;

use std::cell::RefCell;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use crate::options::{self, Environment, FileType, Options};
use crate::plan::{self, PlanNote, Task, TaskIds, Window};
use crate::run::{self, Event, Failure, PoolConfig, PoolOutcome, WorkTask, WorkerArgs};
use crate::scene::analysis::Unfollowed;
use crate::scene::{self, Finding, SceneFacts, SceneModel};
use phase::{Phase, run_phase};

pub use assemble::Assembler;
pub use commit::{CommitError, Committer};
pub use destination::{DestinationError, check_destination};
pub use incremental::{
    IncrementalStats, auto_declines, eligibility, frame_views, render_incremental,
};
pub use reach::{Reach, ask as ask_reach};
pub use state::{STATE_DIR, StateError};

/// The debian package that provides `povray`.
pub const POVRAY_PACKAGE: &str = "povray";

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(transparent)]
    Options(#[from] options::OptionsError),
    #[error(transparent)]
    Scene(#[from] scene::SceneError),
    #[error("povray not found ({program}): install it with `apt-get install {POVRAY_PACKAGE}`")]
    PovrayMissing { program: PathBuf },
    #[error("cannot find the current directory: {0}")]
    CurrentDir(std::io::Error),
    #[error("cannot create a private temporary directory in {}: {_0}", std::env::temp_dir().display())]
    Scratch(std::io::Error),
    #[error("{}: {failure}", frame_label(*.frame))]
    Frame {
        frame: Option<i64>,
        failure: Failure,
    },
    #[error(transparent)]
    Commit(#[from] CommitError),
    #[error(transparent)]
    State(#[from] StateError),
    #[error("{0}")]
    Assemble(String),
    #[error("cannot composite a frame: {0}")]
    Composite(crate::image::ImageError),
    #[error("{}: the worker handed back no image {name}", frame_label(*.frame))]
    ImageMissing { name: String, frame: Option<i64> },
    #[error("{} was never completed", frame_label(*.frame))]
    NeverCompleted { frame: Option<i64> },
    #[error("cannot write {what}: {source}")]
    WritePass {
        what: &'static str,
        source: std::io::Error,
    },
    #[error("{what}: {why}")]
    PassOutput { what: &'static str, why: String },
    #[error("{0}")]
    TooLarge(String),
    #[error("cannot write to standard output: {0}")]
    Stdout(std::io::Error),
    #[error("interrupted")]
    Interrupted,
}

fn frame_label(frame: Option<i64>) -> String {
    match frame {
        Some(n) => format!("frame {n}"),
        None => "image".into(),
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mode {
    /// The best mode for the scene: single-image mode for a still, incremental rendering for
    /// animations (complete where the scene does not allow it).
    Auto,
    /// The paper's complete-animation mode.
    Complete,
    /// The paper's single-image mode (adaptive recursive subdivision), frame after frame.
    Single,
    /// Incremental rendering where the scene allows it (the rest completely, with the reason).
    Incremental,
}

/// A validated render request (the CLI builds it; nothing here knows clap).
#[derive(Debug, Clone)]
pub struct RenderConfig {
    /// The POV-Ray arguments, verbatim.
    pub povray_args: Vec<String>,
    /// Worker processes; None: [`default_jobs`].
    pub jobs: Option<usize>,
    pub mode: Mode,
    /// The POV-Ray binary (a name is looked up on PATH).
    pub povray: PathBuf,
    pub max_attempts: u32,
    pub task_timeout: Option<Duration>,
    /// Incremental: halve probed frame ranges at least this many times (tests).
    pub probe_levels: usize,
    /// At most this many POV-Ray processes at once in any phase (set by [`render`] from what
    /// the machine has free; None: no limit).
    pub worker_cap: Option<usize>,
    /// What carries the tasks out ([`run::local`]: POV-Ray processes on this machine).
    pub executor: Arc<dyn run::Executor>,
}

/// Three POV-Ray processes per core, one thread each: each process spends ~0.7 s of its life
/// idle in start-up, so one per core leaves cores idle between tasks. (Single-image mode once
/// ran one process per core with a thread per core; several threads are not repeatable.)
pub fn default_jobs(_mode: Mode) -> usize {
    3 * cores()
}

/// The idle start-up time of one POV-Ray process (measured: ../shared/povray-notes.md).
pub const POVRAY_STARTUP: Duration = Duration::from_millis(700);

pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// What pipov learnt about an invocation before rendering; `verify` uses it too.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Prepared {
    pub env: Environment,
    pub options: Options,
    /// The scene's files, read and lexed once, what the scan found in them, and the
    /// time-dependence analysis once it is asked for: everything after `prepare` takes the
    /// scene from here. Shared by every copy of this value (a clone is cheap).
    #[serde(skip)]
    pub scene: Arc<SceneModel>,
    /// What the scan found (`scene.facts`), less the statements the reach probe proved never
    /// run (`render::reach`): what rendering goes by.
    pub facts: SceneFacts,
    /// Why a window of this scene can differ from the same window of a full render (empty: it
    /// cannot, and plain stock `povray` is the reference; otherwise stock with `+WT1` is).
    pub not_window_invariant: Vec<String>,
    /// Frame numbers to render in order (empty for a still).
    pub frames: Vec<i64>,
    /// The user's overrides of the time-dependence analysis.
    pub overrides: crate::scene::analysis::Overrides,
}

impl Prepared {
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
    /// never runs in any frame: the scan could not follow it either, and it is no longer among
    /// what the scene's facts cannot follow (the probe asked about every such include on its
    /// line, and none ran).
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
}

pub fn prepare(povray_args: &[String]) -> Result<Prepared, RenderError> {
    let env = Environment::from_process().map_err(RenderError::CurrentDir)?;
    prepare_in(povray_args, env)
}

pub fn prepare_in(povray_args: &[String], env: Environment) -> Result<Prepared, RenderError> {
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
    Ok(judge(env, options, Arc::new(scene), facts))
}

/// What the options and the scene's facts mean for rendering.
fn judge(
    env: Environment,
    options: Options,
    scene: Arc<SceneModel>,
    facts: SceneFacts,
) -> Prepared {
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
    Prepared {
        env,
        options,
        scene,
        facts,
        not_window_invariant,
        frames,
        overrides: Default::default(),
    }
}

/// What happened, for the reporters.
#[derive(Debug)]
pub enum RenderEvent<'a> {
    Planned {
        /// "complete", "single", or an incremental phase ("extents", "probes", "windows").
        phase: &'a str,
        mode: Mode,
        frames: usize,
        tasks: &'a [Task],
        jobs: usize,
        notes: &'a [PlanNote],
    },
    Skipped {
        frame: i64,
        path: &'a Path,
    },
    Pool(&'a Event),
    FrameWritten {
        frame: Option<i64>,
        path: Option<&'a Path>,
    },
    /// `#debug` text of one or more frames, once each, in frame order.
    Debug {
        text: &'a str,
    },
    /// A warning POV-Ray gave, the first time it gave it.
    Warning {
        text: &'a str,
    },
    /// Something pipov did that the user should know of (clean-up after a killed run).
    Note {
        text: &'a str,
    },
    /// What an incremental run measured.
    Incremental {
        stats: &'a IncrementalStats,
    },
    /// A frame written earlier in the run was put back as it was before the run (the run
    /// failed at or before it).
    RolledBack {
        frame: Option<i64>,
    },
    /// A plan note on the whole run (not one phase's plan), reported with the plans' notes.
    RunNote {
        note: &'a PlanNote,
    },
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RenderSummary {
    pub frames_written: usize,
    pub tasks: usize,
    pub jobs: usize,
    pub seconds: f64,
}

/// A private temporary directory (mode 0700) for one run's worker files.
pub(crate) fn scratch_dir() -> Result<tempfile::TempDir, RenderError> {
    tempfile::Builder::new()
        .prefix("pipov-")
        .permissions(std::os::unix::fs::PermissionsExt::from_mode(0o700))
        .tempdir()
        .and_then(|mut t| {
            let keep = std::env::var_os("PIPOV_KEEP").is_some();
            if keep {
                t.disable_cleanup(true);
                // Never a panic on a closed stderr.
                let _ = writeln!(std::io::stderr(), "scratch {}", t.path().display());
            }
            // So that a later run cleans up after this one if it is killed.
            scratch::mark_scratch(t.path(), keep)?;
            Ok(t)
        })
        .map_err(RenderError::Scratch)
}

/// The POV-Ray binary `cfg` names, looked up; a clear error naming the package if missing.
pub(crate) fn povray_program(cfg: &RenderConfig) -> Result<PathBuf, RenderError> {
    find_program(&cfg.povray).ok_or_else(|| RenderError::PovrayMissing {
        program: cfg.povray.clone(),
    })
}

/// Look `program` up as a shell would (without running one).
pub fn find_program(program: &Path) -> Option<PathBuf> {
    if program.components().count() > 1 {
        return program.is_file().then(|| program.to_path_buf());
    }
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join(program))
            .find(|p| p.is_file())
    })
}

/// The includes the scan could not follow, as reasons for the safe path.
fn unfollowed(facts: &SceneFacts) -> Vec<String> {
    facts
        .unresolved_includes
        .iter()
        .map(|f| format!("{f}: not followed, so what it adds is unknown"))
        .collect()
}

/// How many POV-Ray processes fit on this machine for this image (at most `most`, the most
/// any phase would start), and why that is fewer, if it is; an error if not even one fits.
fn fit_workers(p: &Job, most: usize) -> Result<(usize, Option<String>), RenderError> {
    let o = &p.options;
    let need = resources::Need::new(o.width, o.height, if o.output.alpha { 4 } else { 3 });
    let Some(machine) = resources::machine() else {
        return Ok((most, None));
    };
    match resources::workers_that_fit(&need, &machine, most) {
        Ok(n) if n >= most => Ok((most, None)),
        Ok(n) => Ok((
            n,
            Some(format!(
                "at most {n} POV-Ray processes at once: each keeps a {} buffer in /tmp (20 bytes \
                 a pixel of the whole image), /tmp has {} free and {} of memory is available",
                resources::size(need.per_worker_tmp),
                resources::size(machine.tmp_free),
                resources::size(machine.memory_available)
            )),
        )),
        Err(why) => Err(RenderError::TooLarge(why)),
    }
}

/// Why the frames must be rendered in order in one POV-Ray run, if they must.
fn in_order_reason(p: &Job) -> Option<String> {
    let unknown = unfollowed(&p.facts);
    if !unknown.is_empty() {
        return Some(format!("the scene may write files: {}", unknown.join(", ")));
    }
    if !p.facts.writes_files.is_empty() {
        let places: Vec<String> = p.facts.writes_files.iter().map(|f| f.to_string()).collect();
        return Some(format!("the scene writes files: {}", places.join(", ")));
    }
    // Measured: with photons, frame k of a stock run depends on the frames the same process
    // rendered before it (frame 2 alone differed from frame 2 of a run of frames 1-5 in 350 of
    // 3072 pixels, with +WT1).
    let photons: Vec<String> = p
        .facts
        .not_window_invariant
        .iter()
        .filter(|f| f.what == "photons")
        .map(|f| f.to_string())
        .collect();
    if !photons.is_empty() {
        return Some(format!(
            "photons: a stock frame depends on the frames rendered before it in the same run ({})",
            photons.join(", ")
        ));
    }
    None
}

/// Can pipov composite windows of this output into a frame identical to stock's?
fn compositable(o: &Options) -> Result<(), String> {
    match o.output.file_type {
        FileType::Png | FileType::Tga | FileType::TgaCompressed | FileType::Ppm | FileType::Bmp => {
            Ok(())
        }
        other => Err(format!(
            "{} output cannot be composited exactly",
            other.extension()
        )),
    }
}

pub fn render(
    cfg: &RenderConfig,
    prepared: &Job,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<RenderSummary, RenderError> {
    let started = Instant::now();
    let povray = povray_program(cfg)?;
    let o = &prepared.options;
    // Held to the end of the run: no other run writes these frames meanwhile.
    let _locks = state::begin_run(prepared, on_event)?;
    // `auto`: single-image mode for a still; for an animation, incremental rendering where
    // the scene allows it and the cost model expects it to pay, else complete.
    let mode = match cfg.mode {
        Mode::Auto if prepared.frames.is_empty() => Mode::Single,
        m => m,
    };
    let jobs = cfg.jobs.unwrap_or_else(|| default_jobs(mode)).max(1);
    // Every phase runs at most as many POV-Ray processes as the machine has room for.
    let capped;
    // The incremental phases may start up to four processes per core by default.
    let most = cfg.jobs.unwrap_or_else(|| jobs.max(4 * cores()));
    let cfg = match fit_workers(prepared, most)? {
        (_, None) => cfg,
        (cap, Some(why)) => {
            on_event(RenderEvent::RunNote {
                note: &PlanNote::FewerWorkers { why },
            });
            capped = RenderConfig {
                worker_cap: Some(cap),
                ..cfg.clone()
            };
            &capped
        }
    };
    let jobs = cfg.worker_cap.map_or(jobs, |c| jobs.min(c));

    // Continue_Trace: like stock, skip frames whose file exists and is not empty.
    let mut frames = prepared.frames.clone();
    if o.continue_trace && o.output.to_file && !o.output.to_stdout {
        frames.retain(|&f| {
            let done = prepared
                .final_path(Some(f))
                .filter(|p| std::fs::metadata(p).is_ok_and(|m| m.len() > 0));
            if let Some(p) = &done {
                on_event(RenderEvent::Skipped { frame: f, path: p });
            }
            done.is_none()
        });
        if frames.is_empty() && !prepared.frames.is_empty() {
            return Ok(RenderSummary {
                frames_written: 0,
                tasks: 0,
                jobs,
                seconds: started.elapsed().as_secs_f64(),
            });
        }
    }

    // A directory at a frame's name is refused before anything is rendered, never moved.
    state::check_destinations(prepared, &frames)?;

    // Where statements that may or may not run hold the scene to the in-order path, POV-Ray
    // is asked first whether they do.
    let cleared;
    // Task ids are unique over every phase of the run: the progress display and the report
    // key tasks by id.
    let mut ids = TaskIds::default();
    let prepared = match reach::ask(cfg, prepared, &frames, jobs, &mut ids, on_event)?.cleared {
        Some(c) => {
            cleared = c;
            &cleared
        }
        None => prepared,
    };

    let mut incremental_note = None;
    let mut written_before = 0;
    let mut mode = if mode == Mode::Auto {
        match eligibility(prepared) {
            Err(why) => {
                incremental_note = Some(why);
                Mode::Complete
            }
            Ok(analysis) => {
                let choice = incremental::auto_choice(
                    cfg, prepared, &analysis, jobs, &frames, &mut ids, on_event,
                )?;
                written_before = choice.done.len();
                frames.retain(|f| !choice.done.contains(f));
                if frames.is_empty() {
                    return Ok(RenderSummary {
                        frames_written: written_before,
                        tasks: ids.used(),
                        jobs,
                        seconds: started.elapsed().as_secs_f64(),
                    });
                }
                if choice.incremental {
                    // Announced by the estimate.
                    Mode::Incremental
                } else {
                    incremental_note = (!choice.announced).then(|| format!("auto: {}", choice.why));
                    Mode::Complete
                }
            }
        }
    } else {
        mode
    };
    if mode == Mode::Incremental {
        match incremental_path(cfg, prepared, jobs, &frames, &mut ids, on_event) {
            Ok(summary) => {
                return Ok(RenderSummary {
                    frames_written: summary.frames_written + written_before,
                    tasks: ids.used(),
                    ..summary
                });
            }
            Err(Fallback::Fail(e)) => return Err(e),
            Err(Fallback::Complete(why)) => {
                // The header and the report name the mode actually used.
                mode = Mode::Complete;
                incremental_note = Some(why);
            }
        }
    }
    let split = if !prepared.window_invariant() {
        Err(format!(
            "not window-invariant: {}",
            prepared.not_window_invariant.join(", ")
        ))
    } else if o.animation.field_render {
        Err("field rendering".into())
    } else {
        compositable(o)
    };
    let in_order = in_order_reason(prepared);
    let window = Window {
        start_row: o.window.start_row,
        end_row: o.window.end_row,
        start_col: o.window.start_col,
        end_col: o.window.end_col,
    };
    let input = plan::PlanInput {
        frames: frames.clone(),
        window,
        block_size: o.render_block_size,
        workers: jobs,
        split,
        in_order,
    };
    let mut plan = match mode {
        // The paper's adaptive recursive subdivision, down to half an equal share.
        Mode::Single => plan::plan_single(
            &input,
            (window.end_row + 1 - window.start_row) / (2 * jobs as u32),
        ),
        // The paper's `w` is the number of processors: halving the last frames pays only when
        // fewer frames than cores are left (more processes than cores already share them).
        _ => plan::plan_complete(&plan::PlanInput {
            workers: jobs.min(cores()),
            ..input
        }),
    };
    if let Some(why) = incremental_note {
        plan.notes.insert(0, PlanNote::NotIncremental { why });
    }
    // After the ids of the phases before this one.
    ids.renumber(&mut plan.tasks);

    let scratch = scratch_dir()?;
    // One thread per process (`run::worker_invocation`): more processes than cores fill the
    // cores instead.
    let worker = WorkerArgs {
        povray,
        cwd: prepared.env.cwd.clone(),
        user_args: o.args.clone(),
        animation: !prepared.frames.is_empty(),
    };
    let tasks = plan
        .tasks
        .iter()
        .map(|t| WorkTask::frames(t.clone(), assemble::expect(prepared, t)))
        .collect();
    let phase = Phase {
        name: if mode == Mode::Single {
            "single"
        } else {
            "complete"
        },
        tasks,
        notes: plan.notes,
        worker,
        drop_queued: None,
    };
    let assembler = RefCell::new(Assembler::new(prepared, &frames, &plan.tasks));
    let result = run_phase(
        cfg,
        jobs,
        frames.len().max(1),
        phase,
        scratch.path(),
        on_event,
        &mut |task, output, ev| assembler.borrow_mut().task_done(task, output, ev),
        // A run of frames in one process: keep the frames it finished, as stock would.
        Some(&mut |task, _, output, ev| assembler.borrow_mut().salvage(task, output, ev)),
    );
    let mut assembler = assembler.into_inner();
    match result {
        Ok(_) => {}
        // The frames written before the interrupt stay.
        Err(RenderError::Interrupted) => return Err(RenderError::Interrupted),
        Err(e) => {
            assembler.roll_back_from(phase::error_from(&e), on_event);
            return Err(e);
        }
    }
    let frames_written = assembler.finish()? + written_before;
    Ok(RenderSummary {
        frames_written,
        tasks: ids.used(),
        jobs,
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// Why the incremental path did not produce the frames.
enum Fallback {
    /// Render completely instead, for this reason.
    Complete(String),
    /// A real failure (interrupt, or after frames were written).
    Fail(RenderError),
}

fn incremental_path(
    cfg: &RenderConfig,
    prepared: &Job,
    jobs: usize,
    frames: &[i64],
    ids: &mut TaskIds,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<RenderSummary, Fallback> {
    let analysis = eligibility(prepared).map_err(Fallback::Complete)?;
    if frames.is_empty() {
        return Err(Fallback::Complete("no frames left to render".into()));
    }
    let mut wrote = false;
    let mut events = |e: RenderEvent| {
        if let RenderEvent::FrameWritten { .. } = e {
            wrote = true;
        }
        on_event(e)
    };
    match render_incremental(cfg, prepared, &analysis, jobs, frames, ids, &mut events) {
        Ok(s) => Ok(s),
        Err(RenderError::Interrupted) => Err(Fallback::Fail(RenderError::Interrupted)),
        Err(e) if wrote => Err(Fallback::Fail(e)),
        // Nothing written yet: the complete path reproduces stock's behaviour (parse errors...).
        Err(e) => Err(Fallback::Complete(format!(
            "the incremental passes failed: {e}"
        ))),
    }
}

/// Run one POV-Ray process to the end under the pool (so that SIGINT and SIGTERM stop it too).
pub fn run_one(
    invocation: run::Invocation,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<(), RenderError> {
    let scratch = scratch_dir()?;
    let config = PoolConfig {
        jobs: 1,
        max_attempts: 1,
        task_timeout: None,
        scratch: scratch.path().to_path_buf(),
        stagger: Duration::ZERO,
        worker: WorkerArgs {
            povray: invocation.program.clone(),
            cwd: invocation.cwd.clone(),
            user_args: Vec::new(),
            animation: false,
        },
    };
    let pool = run::run_invocation(invocation, config);
    let mut failure = None;
    for event in pool.events.iter() {
        on_event(RenderEvent::Pool(&event));
        if let Event::Failed { failure: f, .. } = &event {
            failure = Some(f.clone());
        }
    }
    if let PoolOutcome::Interrupted(_) = pool.join() {
        return Err(RenderError::Interrupted);
    }
    match failure {
        Some(failure) => Err(RenderError::Frame {
            frame: None,
            failure,
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests;
