//! Incremental rendering (the paper's third mode, adapted to stock POV-Ray): render the static
//! scene once as the reference frame; find, with probe renders, every pixel a dynamic object can
//! influence in each frame; re-render only the render blocks holding such pixels; composite them
//! onto the reference.
//!
//! Why the marks are conservative: a probe renders the static scene with every dynamic object
//! replaced by its bounding box (DOB), with the final antialiasing method, depth and jitter but
//! threshold 0, so that it traces every sample position the final render may trace. A pixel's
//! final value is a monotone function of the radiance of each of its samples; a dynamic object
//! changes the radiance of a sample only along paths that reach its box. The dark probe (boxes
//! opaque black, casting shadows) lowers every such path at least as much as any object can; the
//! bright probe (boxes far brighter than anything, casting no shadow) raises it at least as much.
//! Both trace the same samples, so dark <= static <= bright, and a pixel that can change is one
//! where the two probes differ. Antialiasing decisions cascade along a render block (a pixel is
//! compared with its neighbours' averages), never out of it: marks are that difference dilated
//! by one pixel, and whole render blocks holding a mark are re-rendered (docs/INCREMENTAL.md).

use std::cell::Cell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::RenderError;
use super::assemble::{self, Assembler};
use super::in_order_reason;
use super::phase::{Droppable, Phase, PhaseHandlers, run_phase};
use crate::image::{self, FrameImage, Mask};
use crate::passes::{self, Extents, Variant};
use crate::plan::Mode;
use crate::plan::PassError;
use crate::plan::auto::AutoInput;
use crate::plan::cost;
use crate::plan::incremental_planner::{IncrementalInput, IncrementalPlanner};
use crate::plan::incremental_tasks;
use crate::plan::phases::{
    AfterFailure, Animation, Assembly, Finish, OnFailure, Output, PhaseSpec, ProbeScene, Spread,
    Step,
};
use crate::plan::probes::Probe;
use crate::plan::supersampling::Method1;
use crate::plan::{PhaseKind, Planner};
use crate::plan::{Task, TaskIds, Window};
use crate::render::event::{IncrementalStats, RenderEvent};
use crate::render::job::{Job, RenderConfig};
use crate::run::{Expect, ImageFile, WorkOutput, WorkTask, WorkerArgs};
use crate::run::{POVRAY_STARTUP, cores, povray_program, scratch_dir};
use crate::scene::Aabb;
use crate::scene::analysis::{Analysis, Kind, SceneStatement};
use crate::scene::camera;

/// What the planned phases hand over to `render`: the frames they wrote and what follows.
pub struct Handover {
    pub frames_written: usize,
    /// The frames written before the planner left the others to complete rendering.
    pub done: Vec<i64>,
    pub then: Then,
}

/// What follows the planned phases.
#[derive(Debug, PartialEq)]
pub enum Then {
    /// Every frame is written.
    Done,
    /// Render the frames not in [`Handover::done`] completely; `note`: why, unless announced.
    Complete { note: Option<String> },
}

/// What the planned phases are asked to render.
#[derive(Debug, Clone, Copy)]
pub struct Request<'a> {
    /// `Auto` (the estimate, then incremental rendering of the frames left or complete
    /// rendering) or `Incremental`.
    pub mode: Mode,
    /// POV-Ray processes at once.
    pub jobs: usize,
    /// The frames to render.
    pub frames: &'a [i64],
}

/// Render the frames `request` names in its mode; `analysis` from [`eligibility`]. The one driver
/// of the planned phases: each phase the planner names runs over the phase loop, and what it
/// measured goes back to the planner, until it is done or leaves the frames to complete
/// rendering (also when the incremental mode fails before writing a frame: complete rendering
/// reproduces stock's behaviour, parse errors...).
///
/// [`eligibility`]: crate::render::eligibility
pub fn render_planned(
    cfg: &RenderConfig,
    job: &Job,
    analysis: &Analysis,
    request: Request,
    ids: &mut TaskIds,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<Handover, RenderError> {
    let Request { mode, .. } = request;
    let o = &job.options;
    let fallback = |why: String| Handover {
        frames_written: 0,
        done: Vec::new(),
        then: Then::Complete { note: Some(why) },
    };
    let setup = Passes::new(cfg, job, analysis).and_then(|passes| {
        let static_main = passes.write_static(job, analysis)?;
        Ok((passes, static_main))
    });
    let (passes, static_main) = match setup {
        Ok(s) => s,
        Err(e) if mode == Mode::Auto => return Ok(fallback(format!("auto: {e}"))),
        Err(e) => return Ok(fallback(format!("the incremental passes failed: {e}"))),
    };
    let input = incremental_input(cfg, job, analysis, &passes, static_main, request);
    let mut planner = match mode {
        Mode::Auto => Planner::auto(
            input,
            &AutoInput {
                in_order: in_order_reason(job),
                size: (o.width, o.height),
                user_jobs: cfg.jobs,
            },
            &mut || ids.next_id(),
        ),
        _ => Planner::incremental(input),
    };
    // Frames written, counted from the events: the incremental mode falls back to complete
    // rendering only if it wrote none.
    let seen = Cell::new(0usize);
    let mut events = |e: RenderEvent| {
        if let RenderEvent::FrameWritten { .. } = e {
            seen.set(seen.get() + 1);
        }
        on_event(e)
    };
    let mut run = Run {
        cfg,
        job,
        analysis,
        passes: &passes,
        debug: BTreeMap::new(),
        reference: None,
        assembler: None,
        handover: Handover {
            frames_written: 0,
            done: Vec::new(),
            then: Then::Done,
        },
        phase_seconds: BTreeMap::new(),
    };
    let mut seen_before_incremental = None;
    loop {
        if planner.incremental_planner().is_some() && seen_before_incremental.is_none() {
            seen_before_incremental = Some(seen.get());
        }
        let (step, policy) = match planner.next(&mut || ids.next_id()) {
            Ok(Step::Run(spec)) => {
                let policy = spec.on_failure;
                (run.phase(&mut planner, spec, &mut events), policy)
            }
            Ok(Step::Complete { note }) => {
                if let Some(mut a) = run.assembler.take() {
                    let done = a.finish_done(&mut events)?;
                    run.handover.frames_written += done.len();
                    run.handover.done.extend(done);
                }
                run.handover.then = Then::Complete { note };
                return Ok(run.handover);
            }
            Ok(Step::Done) => return Ok(run.handover),
            Err(e) => (Err(e.into()), OnFailure::Propagate),
        };
        let Err(e) = step else { continue };
        let interrupted = e.ends_run();
        let wrote = seen_before_incremental.is_some_and(|before| seen.get() > before);
        match put_back(policy, run.assembler.as_mut(), &e, &mut events) {
            AfterFailure::RollBackAllAndComplete => {
                let why = planner.failed(&e);
                return Ok(fallback(why));
            }
            AfterFailure::Fail | AfterFailure::RollBackUnfinished if interrupted || wrote => {
                return Err(e);
            }
            AfterFailure::Fail | AfterFailure::RollBackUnfinished => {
                run.handover.then = Then::Complete {
                    note: Some(planner.failed(&e)),
                };
                return Ok(run.handover);
            }
        }
    }
}

/// The incremental planner's input: the animation and its passes, and what pipov models of
/// the scene's cameras, lights and supersampling.
fn incremental_input(
    cfg: &RenderConfig,
    job: &Job,
    analysis: &Analysis,
    passes: &Passes,
    static_main: PathBuf,
    request: Request,
) -> IncrementalInput {
    let Request { jobs, frames, .. } = request;
    let o = &job.options;
    let cameras: BTreeMap<usize, Result<camera::View, String>> = (analysis.statements.iter())
        .filter(|s| s.kind == Kind::Camera)
        .map(|s| (s.id, camera_view(job, s)))
        .collect();
    let lights = camera::light::every_light_read(&job.scene, &analysis.statements).map(|()| {
        (analysis.statements.iter())
            .filter(|s| matches!(s.kind, Kind::Light { .. }))
            .map(|s| (s.id, camera::light::light(&job.scene, s, o.width, o.height)))
            .collect()
    });
    IncrementalInput {
        animation: Animation {
            frames: frames.to_vec(),
            window: passes.window,
            block_size: o.render_block_size,
            cores: cfg.deployment.cores,
            jobs,
            pass_jobs: cost::pass_jobs(cfg.jobs, jobs, cfg.deployment.cores),
            antialias: o.antialias.enabled,
            extents_main: passes.extents.clone(),
            spread: spread(
                cfg,
                jobs,
                cost::pass_jobs(cfg.jobs, jobs, cfg.deployment.cores),
            ),
        },
        probe_levels: cfg.probe_levels,
        marks: cfg.marks,
        size: (o.width, o.height),
        cameras: cameras.clone(),
        static_main,
        supersampling: supersampling(job, &cameras),
        lights,
        no_shadow: (analysis.statements.iter())
            .filter(|s| s.dynamic.is_some() && matches!(s.kind, Kind::Object { .. }))
            .filter(|s| camera::light::casts_no_shadow(&job.scene, s))
            .map(|s| s.id)
            .collect(),
    }
}

/// The driver's state between phases: what the phases measured for those after them.
struct Run<'a> {
    cfg: &'a RenderConfig,
    job: &'a Job,
    analysis: &'a Analysis,
    passes: &'a Passes,
    /// Every frame's `#debug` text and the reference frame, from the extents phase.
    debug: BTreeMap<i64, String>,
    reference: Option<FrameImage>,
    /// The assembler of the phases that write frames.
    assembler: Option<Assembler<'a>>,
    handover: Handover,
    /// The incremental mode's phases' seconds, for its statistics.
    phase_seconds: BTreeMap<String, f64>,
}

impl Run<'_> {
    /// Run `spec` and hand what it measured back to `planner`.
    fn phase(
        &mut self,
        planner: &mut Planner,
        spec: PhaseSpec,
        on_event: &mut dyn FnMut(RenderEvent),
    ) -> Result<(), RenderError> {
        let (job, passes) = (self.job, self.passes);
        let t0 = Instant::now();
        let mains = (spec.scenes.iter())
            .map(|sc| passes.write_probe(job, self.analysis, sc))
            .collect::<Result<Vec<PathBuf>, RenderError>>()?;
        let frames = planner.frames().len();
        let mut gathering = Gathering::new(&spec, passes.window, frames);
        let droppable = spec.droppable;
        let work = phase_work(job, spec.tasks, &mains, &gathering.runs, &droppable);
        self.assemble(spec.assembly, &work, &gathering.outputs, on_event)?;
        let droppable = (!droppable.is_empty())
            .then(|| Box::new(move |t: &Task| droppable.contains(&t.id)) as Box<_>);
        let assembler = &mut self.assembler;
        let took = run_phase(
            self.cfg,
            spec.jobs,
            frames,
            Phase {
                notes: spec.notes,
                droppable,
                ..passes.phase(spec.kind, work)
            },
            passes.dir(),
            PhaseHandlers {
                on_event,
                done: &mut |task, output, ev| {
                    gathering.done(planner, assembler, task, output, ev)?;
                    Ok(gathering.chosen.take())
                },
                failed: None,
            },
        )?;
        planner.took(&took, POVRAY_STARTUP.as_secs_f64());
        self.measured(planner, gathering, spec.nodes)?;
        let seconds = t0.elapsed().as_secs_f64();
        match spec.kind {
            PhaseKind::Extents => {
                self.phase_seconds
                    .insert("extents, reference".into(), seconds);
                // The probe levels' times add up here (none: no frame to probe).
                self.phase_seconds
                    .insert(PhaseKind::Probes.name().into(), 0.0);
            }
            PhaseKind::Probes => {
                *self
                    .phase_seconds
                    .entry(spec.kind.name().into())
                    .or_default() += seconds;
            }
            PhaseKind::Estimate => {}
            kind => {
                self.phase_seconds.insert(kind.name().into(), seconds);
            }
        }
        self.finish(planner, spec.finish, on_event)
    }

    /// The assembler the phase's frames are written with, as `assembly` says: kept from the
    /// phase before, new, or new over the reference frame the extents phase rendered.
    fn assemble(
        &mut self,
        assembly: Assembly,
        work: &[WorkTask],
        outputs: &BTreeMap<usize, Output>,
        on_event: &mut dyn FnMut(RenderEvent),
    ) -> Result<(), RenderError> {
        let job = self.job;
        match assembly {
            Assembly::None | Assembly::Same => {}
            Assembly::New { frames, tasks } => {
                self.assembler = Some(
                    Assembler::new(job, &frames, &tasks).writing(self.cfg.deployment.writes_frames),
                );
            }
            Assembly::OnReference { frames } => {
                let tasks: Vec<Task> = (work.iter())
                    .filter(|w| outputs[&w.task.id] == Output::Frames)
                    .map(|w| w.task.clone())
                    .collect();
                let mut a =
                    Assembler::new(job, &frames, &tasks).writing(self.cfg.deployment.writes_frames);
                let reference = self.reference.take().ok_or(PassError::NoReference)?;
                a.set_base(reference, &self.debug, on_event)?;
                self.assembler = Some(a);
            }
        }
        Ok(())
    }

    /// Hand what the phase's passes gathered to `planner`: the frames' extents, the reference
    /// frame, the static scene's samples and each probe node's marks.
    fn measured(
        &mut self,
        planner: &mut Planner,
        mut got: Gathering,
        nodes: usize,
    ) -> Result<(), RenderError> {
        if !got.texts.is_empty() {
            let text: String = got.texts.values().map(String::as_str).collect();
            let extents = passes::parse_extents(&text).map_err(PassError::Extents)?;
            self.debug = extents.iter().map(|(f, e)| (*f, e.debug.clone())).collect();
            planner.extents(extents)?;
        }
        if !got.reference_parts.is_empty() {
            self.reference = Some(read_reference(got.reference_parts)?);
        }
        if let (Some(centres), Some(finals)) = (
            got.sample_parts.remove(&false),
            got.sample_parts.remove(&true),
        ) {
            let (centres, finals) = (read_reference(centres)?, read_reference(finals)?);
            planner.samples(centres.samples(), finals.samples());
        }
        if nodes > 0 {
            let o = &self.job.options;
            let differences = (0..nodes)
                .map(|ni| {
                    let dark = got.images.get(&(ni, Probe::Dark));
                    let bright = got.images.get(&(ni, Probe::Bright));
                    probe_difference(dark, bright, o.width, o.height)
                })
                .collect::<Result<Vec<Mask>, RenderError>>()?;
            planner.marked(differences);
        }
        Ok(())
    }

    /// What becomes of the phase's assembler once the phase is over, as `finish` says.
    fn finish(
        &mut self,
        planner: &mut Planner,
        finish: Finish,
        on_event: &mut dyn FnMut(RenderEvent),
    ) -> Result<(), RenderError> {
        match finish {
            Finish::Keep => {}
            Finish::Done => {
                let a = self.assembler.as_mut().expect("a phase of frames");
                let done = a.finish_done(on_event)?;
                self.assembler = None;
                self.handover.frames_written += done.len();
                self.handover.done.extend(done.iter().copied());
                planner.written(done);
            }
            Finish::All => {
                let a = self.assembler.as_mut().expect("a phase of frames");
                self.handover.frames_written += a.finish()?;
                let a = self.assembler.take().expect("a phase of frames");
                if let Some(inc) = planner.incremental_planner() {
                    on_event(RenderEvent::Incremental {
                        stats: &self.stats(inc, &a),
                    });
                }
            }
        }
        Ok(())
    }

    /// The incremental mode's statistics, after its windows were assembled by `a`.
    fn stats(&self, planner: &IncrementalPlanner, a: &Assembler) -> IncrementalStats {
        let o = &self.job.options;
        let (marked_pixels, rendered_pixels) = planner.pixels();
        IncrementalStats {
            marks: planner.marks(),
            frames: planner.frames().len(),
            pixels_per_frame: planner.window().pixels(),
            blocks_per_frame: u64::from(o.width.div_ceil(assemble::CHANGE_BLOCK))
                * u64::from(o.height.div_ceil(assemble::CHANGE_BLOCK)),
            phase_seconds: self.phase_seconds.clone(),
            marked_pixels,
            rendered_pixels,
            changed_pixels: a.changed.pixels,
            changed_blocks: a.changed.blocks,
        }
    }
}

/// The pool's tasks of a phase: each with its probe scene's main file (of `mains`) and what it
/// must hand back (a probe run: one image per entry of its `runs`).
fn phase_work(
    job: &Job,
    tasks: Vec<crate::plan::phases::PhaseTask>,
    mains: &[PathBuf],
    runs: &[Vec<(usize, Probe)>],
    droppable: &[usize],
) -> Vec<WorkTask> {
    (tasks.into_iter())
        .map(|t| {
            let expect = match t.output {
                Output::Extents => Expect::DebugStream,
                Output::Reference
                | Output::Samples { .. }
                | Output::Probe { .. }
                | Output::Estimate { .. }
                | Output::EstimateSamples { .. } => Expect::OneImage,
                Output::ProbeRun { scene } => Expect::Images(runs[scene].len()),
                Output::Frames => assemble::expect(job, &t.task),
            };
            let mut pass_args: Vec<String> = (t.scene)
                .map(|k| format!("+I{}", mains[k].display()))
                .into_iter()
                .collect();
            pass_args.extend(t.args);
            WorkTask {
                // Frames the choice may leave to the incremental mode yield the cores to
                // the probes it is made from.
                idle: droppable.contains(&t.task.id),
                task: t.task,
                pass_args,
                expect,
            }
        })
        .collect()
}

/// What a phase's passes hand back, gathered as their tasks finish, for the planner once the
/// phase is over ([`Run::measured`]); `auto` chooses from the estimate's as soon as they are in.
struct Gathering {
    /// What each task hands back, by task id.
    outputs: BTreeMap<usize, Output>,
    /// The probes of each run's frames, by scene.
    runs: Vec<Vec<(usize, Probe)>>,
    window: Window,
    /// The frames the planner renders.
    frames: usize,
    /// `auto`'s choice for the phase's droppable tasks, until the phase loop takes it.
    chosen: Option<Droppable>,
    texts: BTreeMap<usize, String>,
    reference_parts: Vec<(ImageFile, Window)>,
    /// The static scene's samples, by whether antialiased.
    sample_parts: BTreeMap<bool, Vec<(ImageFile, Window)>>,
    /// Per node, its dark and bright images, window by window (same order for both).
    images: BTreeMap<(usize, Probe), Vec<(Window, ImageFile)>>,
    /// The estimate's low-resolution probes, and its renders of the static scene (by
    /// whether antialiased), which the choice waits for too.
    low: BTreeMap<Probe, ImageFile>,
    low_samples: BTreeMap<bool, ImageFile>,
    low_samples_expected: usize,
}

impl Gathering {
    /// Nothing gathered yet of the phase `spec`'s tasks.
    fn new(spec: &PhaseSpec, window: Window, frames: usize) -> Self {
        let outputs: BTreeMap<usize, Output> =
            spec.tasks.iter().map(|t| (t.task.id, t.output)).collect();
        Gathering {
            runs: (spec.scenes.iter())
                .map(|sc| sc.run.iter().map(|(n, p, _)| (*n, *p)).collect())
                .collect(),
            window,
            frames,
            chosen: None,
            texts: BTreeMap::new(),
            reference_parts: Vec::new(),
            sample_parts: BTreeMap::new(),
            images: BTreeMap::new(),
            low: BTreeMap::new(),
            low_samples: BTreeMap::new(),
            low_samples_expected: (outputs.values())
                .filter(|o| matches!(o, Output::EstimateSamples { .. }))
                .count(),
            outputs,
        }
    }

    /// Keep what `task` handed back, by the output it was asked for; what the planner reads
    /// as the tasks finish goes to it at once, a frame's windows to the `assembler`.
    fn done(
        &mut self,
        planner: &mut Planner,
        assembler: &mut Option<Assembler>,
        task: &Task,
        mut output: WorkOutput,
        ev: &mut dyn FnMut(RenderEvent),
    ) -> Result<(), RenderError> {
        let (window, frames) = (self.window, self.frames);
        match self.outputs[&task.id] {
            Output::Extents => {
                self.texts.insert(task.id, output.debug);
                Ok(())
            }
            Output::Reference => {
                planner.reference_traced(output.max_trace_level());
                let img = only_image(&mut output)?;
                (self.reference_parts).push((img, task.window.expect("reference windows")));
                Ok(())
            }
            Output::Samples { antialiased } => {
                let img = only_image(&mut output)?;
                (self.sample_parts.entry(antialiased).or_default())
                    .push((img, task.window.expect("sample windows")));
                Ok(())
            }
            Output::Probe { node, probe } => {
                let img = only_image(&mut output)?;
                (self.images)
                    .entry((node, probe))
                    .or_default()
                    .push((task.window.unwrap_or(window), img));
                Ok(())
            }
            Output::ProbeRun { scene } => self.probe_run(task, scene, output),
            Output::Estimate { probe } => {
                planner.probe_done(task, output.cpu_seconds());
                self.low.insert(probe, only_image(&mut output)?);
                let samples_in = self.low_samples.len() == self.low_samples_expected;
                let (low, chosen) = (&self.low, &mut self.chosen);
                choose_when_ready(planner, low, samples_in, assembler, chosen, frames, ev)
            }
            Output::EstimateSamples { antialiased } => {
                planner.estimate_sample_done(task, output.cpu_seconds(), antialiased);
                (self.low_samples).insert(antialiased, only_image(&mut output)?);
                if let (Some(centres), Some(finals)) =
                    (self.low_samples.get(&false), self.low_samples.get(&true))
                {
                    let (centres, finals) = (
                        decode(centres).map_err(PassError::from)?,
                        decode(finals).map_err(PassError::from)?,
                    );
                    planner.estimate_samples(centres.samples(), finals.samples());
                }
                let samples_in = self.low_samples.len() == self.low_samples_expected;
                let (low, chosen) = (&self.low, &mut self.chosen);
                choose_when_ready(planner, low, samples_in, assembler, chosen, frames, ev)
            }
            Output::Frames => {
                planner.frame_done(task, output.cpu_seconds());
                assembler
                    .as_mut()
                    .expect("the assembler of a phase of frames")
                    .task_done(task, output, ev)
            }
        }
    }

    /// Keep the images of a run of probes of `scene`, one per frame of its run.
    fn probe_run(
        &mut self,
        task: &Task,
        scene: usize,
        mut output: WorkOutput,
    ) -> Result<(), RenderError> {
        let run = &self.runs[scene];
        // One image per frame, in the order of their names, as the run lists them.
        let files = std::mem::take(&mut output.images);
        if files.len() != run.len() {
            return Err(PassError::Output(format!(
                "a run of {} probes wrote {} images",
                run.len(),
                files.len()
            ))
            .into());
        }
        for (img, key) in files.into_iter().zip(run) {
            (self.images.entry(*key).or_default()).push((task.window.unwrap_or(self.window), img));
        }
        Ok(())
    }
}

/// Once the estimate's two low-resolution probes (`low`) and, if it renders them, its renders of
/// the static scene (`samples_in`) are in: `auto`'s choice from the probes' difference, set to
/// cancel the droppable frames or keep them (`chosen`), and announced.
fn choose_when_ready(
    planner: &mut Planner,
    low: &BTreeMap<Probe, ImageFile>,
    samples_in: bool,
    assembler: &Option<Assembler>,
    chosen: &mut Option<Droppable>,
    frames: usize,
    ev: &mut dyn FnMut(RenderEvent),
) -> Result<(), RenderError> {
    let (Some(dark), Some(bright), true) =
        (low.get(&Probe::Dark), low.get(&Probe::Bright), samples_in)
    else {
        return Ok(());
    };
    let difference = low_difference(dark, bright)?;
    let a = assembler.as_ref().expect("the estimate's assembler");
    let announce = planner.choose(&difference, &|f| a.frames_left(f));
    *chosen = Some(match announce.drop {
        true => Droppable::Cancel,
        false => Droppable::Keep,
    });
    ev(RenderEvent::Chosen {
        mode: match announce.incremental {
            true => Mode::Incremental,
            false => Mode::Complete,
        },
        frames,
        jobs: announce.jobs,
        notes: &[announce.note],
    });
    Ok(())
}

/// What the phases' tasks are split for when the executor runs on more than this machine
/// (every worker rank's slots and every host's cores, `Executor::capacity`); None when it is
/// this machine's `jobs` and cores.
fn spread(cfg: &RenderConfig, jobs: usize, pass_jobs: usize) -> Option<Spread> {
    let (all, passes) = (
        cfg.deployment.capacity(jobs),
        cfg.deployment.capacity(pass_jobs),
    );
    let spread = Spread {
        cores: all.cores,
        jobs: all.workers,
        pass_jobs: passes.workers,
    };
    let here = Spread {
        cores: cfg.deployment.cores,
        jobs,
        pass_jobs,
    };
    (spread != here).then_some(spread)
}

/// The user's sampling method 1 settings if pipov may predict where the reference is
/// supersampled (docs/INCREMENTAL.md, "Cheap probes, exact under antialiasing"): method 1 with a
/// positive threshold and gamma, no alpha channel (pixel colours then have no transmit) and
/// every camera modelled (perspective or orthographic: they trace every pixel, where a fisheye
/// leaves some untraced, with transmit 1).
fn supersampling(
    job: &Job,
    cameras: &BTreeMap<usize, Result<camera::View, String>>,
) -> Option<Method1> {
    let (o, aa) = (&job.options, &job.options.antialias);
    let ok = aa.enabled
        && aa.method == 1
        && aa.threshold > 0.0
        && aa.gamma > 0.0
        && !o.output.alpha
        && cameras.values().all(|c| c.is_ok());
    ok.then_some(Method1 {
        threshold: aa.threshold,
        gamma: aa.gamma,
        block: o.render_block_size,
    })
}

/// The camera of statement `s` at the image's size, or why it is not modelled.
fn camera_view(job: &Job, s: &SceneStatement) -> Result<camera::View, String> {
    let o = &job.options;
    // The model reads the camera as the language of 3.5 and later does.
    if let Some(v) = o.version.filter(|v| *v < 3.5) {
        return Err(format!("the language version {v} set by an option"));
    }
    camera::camera(&job.scene, s).and_then(|c| c.view(o.width, o.height))
}

/// After a phase failed with `e`, put back the frames its failure policy says
/// ([`OnFailure::after`]); returns what follows.
fn put_back(
    policy: OnFailure,
    assembler: Option<&mut Assembler>,
    e: &RenderError,
    on_event: &mut dyn FnMut(RenderEvent),
) -> AfterFailure {
    let after = policy.after(e.ends_run());
    if let Some(assembler) = assembler {
        match after {
            AfterFailure::Fail => {}
            AfterFailure::RollBackUnfinished => assembler.roll_back_unfinished(on_event),
            AfterFailure::RollBackAllAndComplete => assembler.roll_back_from(i64::MIN, on_event),
        }
    }
    after
}

/// What every driver here starts from, built by [`Passes::new`]: the worker's command line, a
/// scratch directory for the pass scenes and the workers' outputs (removed when dropped), the
/// window the user renders, and the extents scene every driver's first phase runs.
struct Passes {
    scratch: tempfile::TempDir,
    worker: WorkerArgs,
    window: Window,
    /// The extents scene's main file.
    extents: PathBuf,
}

impl Passes {
    fn new(cfg: &RenderConfig, job: &Job, analysis: &Analysis) -> Result<Passes, RenderError> {
        let povray = povray_program(&cfg.povray)?;
        let o = &job.options;
        let scratch = scratch_dir()?;
        let extents = passes::write_variant(
            &job.scene,
            analysis,
            &Variant::Extents,
            &scratch.path().join("extents"),
        )
        .map_err(PassError::Write)?;
        Ok(Passes {
            scratch,
            worker: WorkerArgs {
                povray,
                cwd: job.env.cwd.clone(),
                user_args: o.args.clone(),
                animation: true,
            },
            window: Window {
                start_row: o.window.start_row,
                end_row: o.window.end_row,
                start_col: o.window.start_col,
                end_col: o.window.end_col,
            },
            extents,
        })
    }

    fn dir(&self) -> &Path {
        self.scratch.path()
    }

    /// Write the static scene (the reference frame's); returns its main file.
    fn write_static(&self, job: &Job, analysis: &Analysis) -> Result<PathBuf, RenderError> {
        let dir = self.dir().join("static");
        let main = passes::write_variant(&job.scene, analysis, &Variant::Static, &dir);
        Ok(main.map_err(PassError::Write)?)
    }

    /// Write, under `name` in the scratch directory, a probe scene (`write_probe`).
    fn write_probe(
        &self,
        job: &Job,
        analysis: &Analysis,
        scene: &ProbeScene,
    ) -> Result<PathBuf, RenderError> {
        let main = write_probe(job, analysis, scene, &self.dir().join(&scene.name));
        Ok(main.map_err(PassError::Write)?)
    }

    /// A phase of `tasks` over this worker, without notes.
    fn phase(&self, kind: PhaseKind, tasks: Vec<WorkTask>) -> Phase {
        Phase {
            kind,
            tasks,
            notes: Vec::new(),
            worker: self.worker.clone(),
            droppable: None,
        }
    }
}

/// The extents pass's arguments, by task id.
fn extents_specs(extents: &[incremental_tasks::PassTask]) -> BTreeMap<usize, Vec<String>> {
    extents
        .iter()
        .map(|e| (e.task.id, e.args.clone()))
        .collect()
}

/// Write into `dir` a probe of the static scene (or of its camera and global settings alone)
/// with a box of the probe's template (dark or bright) for each of its boxes; returns its main
/// file.
fn write_probe(
    job: &Job,
    analysis: &Analysis,
    scene: &ProbeScene,
    dir: &Path,
) -> std::io::Result<PathBuf> {
    let template = match scene.probe {
        Probe::Dark => passes::templates::DOB_DARK,
        Probe::Bright => passes::templates::DOB_BRIGHT,
    };
    let at = |e: std::io::Error, p: &Path| {
        std::io::Error::new(e.kind(), format!("{}: {e}", p.display()))
    };
    std::fs::create_dir_all(dir).map_err(|e| at(e, dir))?;
    let dobs = dir.join("dobs.inc");
    let boxes = |template: &str, boxes: &[Aabb]| -> String {
        (boxes.iter())
            .map(|b| {
                template
                    .replace("{MIN}", &Aabb::sdl(b.min))
                    .replace("{MAX}", &Aabb::sdl(b.max))
            })
            .collect()
    };
    let text = match scene.run.as_slice() {
        [] => boxes(template, &scene.boxes),
        run => {
            // Frame `first + i` renders the run's entry `i`.
            let mut text = String::from("#switch (frame_number)\n");
            for (i, (_, probe, b)) in run.iter().enumerate() {
                let template = match probe {
                    Probe::Dark => passes::templates::DOB_DARK,
                    Probe::Bright => passes::templates::DOB_BRIGHT,
                };
                text += &format!("#case ({})\n", scene.first + i as i64);
                text += &boxes(template, b);
                text += "#break\n";
            }
            text + "#end\n"
        }
    };
    std::fs::write(&dobs, text).map_err(|e| at(e, &dobs))?;
    let alone = scene.alone;
    passes::write_variant(&job.scene, analysis, &Variant::Probe { dobs, alone }, dir)
}

/// The reference frame, from its row windows.
fn read_reference(mut parts: Vec<(ImageFile, Window)>) -> Result<FrameImage, PassError> {
    parts.sort_by_key(|(_, w)| w.start_row);
    let (first_part, rest) = parts.split_first().ok_or(PassError::NoReference)?;
    let mut reference = decode(&first_part.0)?;
    for (file, w) in rest {
        let part = decode(file)?;
        reference.copy_rect_from(&part, assemble::rect(*w))?;
    }
    Ok(reference)
}

/// Where a node's dark and bright probes differ, window by window, in a `width` x `height`
/// mask (none marked when the node had nothing to probe).
fn probe_difference(
    dark: Option<&Vec<(Window, ImageFile)>>,
    bright: Option<&Vec<(Window, ImageFile)>>,
    width: u32,
    height: u32,
) -> Result<Mask, RenderError> {
    let mut marks = Mask::new(width, height);
    if let (Some(dark), Some(bright)) = (dark, bright) {
        let by_window = |v: &Vec<(Window, ImageFile)>| -> BTreeMap<(u32, u32), ImageFile> {
            v.iter()
                .map(|(w, f)| ((w.start_row, w.start_col), f.clone()))
                .collect()
        };
        let (dark, bright) = (by_window(dark), by_window(bright));
        for (key, d) in &dark {
            let b = bright.get(key).ok_or(PassError::NoBrightWindow)?;
            let d = decode(d).map_err(PassError::Image)?;
            let b = decode(b).map_err(PassError::Image)?;
            marks.union_with(&Mask::from_difference(&d, &b).map_err(PassError::Image)?);
        }
    }
    Ok(marks)
}

/// Where `auto`'s low-resolution dark and bright probes differ.
fn low_difference(dark: &ImageFile, bright: &ImageFile) -> Result<Mask, PassError> {
    Ok(Mask::from_difference(&decode(dark)?, &decode(bright)?)?)
}

/// The boxes, views and debug text of every frame from the extents pass's debug streams.
fn parse_frame_extents<'a>(
    texts: impl Iterator<Item = &'a String>,
    frames: &[i64],
) -> Result<Extents, RenderError> {
    let text: String = texts.map(String::as_str).collect();
    let extents = passes::parse_extents(&text).map_err(PassError::Extents)?;
    match frames.iter().find(|f| !extents.contains_key(f)) {
        Some(f) => Err(PassError::NoExtents(*f).into()),
        None => Ok(extents),
    }
}

/// Which camera and light statements each frame executes, from an extents pass alone (for
/// `pipov analyze`, which decides per frame as rendering would).
pub fn frame_views(
    cfg: &RenderConfig,
    job: &Job,
    analysis: &Analysis,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<BTreeMap<i64, Vec<usize>>, RenderError> {
    let passes = Passes::new(cfg, job, analysis)?;
    let jobs = cfg.jobs.unwrap_or_else(cores).max(1);
    let mut ids = TaskIds::default();
    let extents_tasks =
        incremental_tasks::extents_tasks(&job.frames, jobs, &passes.extents, &mut || ids.next_id());
    let specs = extents_specs(&extents_tasks);
    let tasks = extents_tasks.into_iter().map(|e| e.task);
    let mut texts: BTreeMap<usize, String> = BTreeMap::new();
    run_phase(
        cfg,
        jobs,
        job.frames.len(),
        passes.phase(
            PhaseKind::Extents,
            pass_work(tasks, &specs, |_| Expect::DebugStream),
        ),
        passes.dir(),
        PhaseHandlers {
            on_event,
            done: &mut |task, output, _| {
                texts.insert(task.id, output.debug);
                Ok(None)
            },
            failed: None,
        },
    )?;
    let extents = parse_frame_extents(texts.values(), &job.frames)?;
    Ok(extents.into_iter().map(|(f, e)| (f, e.views)).collect())
}

/// Pass tasks: each with its pass's arguments (`specs`, by task id) and what it must write.
pub(super) fn pass_work(
    tasks: impl IntoIterator<Item = Task>,
    specs: &BTreeMap<usize, Vec<String>>,
    expect: impl Fn(&Task) -> Expect,
) -> Vec<WorkTask> {
    tasks
        .into_iter()
        .map(|task| WorkTask {
            pass_args: specs.get(&task.id).cloned().unwrap_or_default(),
            expect: expect(&task),
            task,
            idle: false,
        })
        .collect()
}

/// The one image a pass handed back.
fn only_image(output: &mut WorkOutput) -> Result<ImageFile, RenderError> {
    output
        .take_only_image()
        .map_err(|why| RenderError::PassOutput {
            what: "a pass",
            why,
        })
}

/// Decode an image a worker handed back.
fn decode(file: &ImageFile) -> Result<FrameImage, image::ImageError> {
    FrameImage::from_bytes(&file.bytes, Path::new(&file.name))
}
