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
use std::rc::Rc;
use std::time::Instant;

use super::assemble::{self, Assembler};
use super::in_order_reason;
use super::phase::{DropQueued, Phase, run_phase};
use crate::error::{PassError, RenderError};
use crate::event::IncrementalStats;
use crate::event::{RenderEvent, RenderSummary};
use crate::image::{self, FrameImage, Mask};
use crate::job::{Job, Mode, RenderConfig};
use crate::passes::{self, Aabb, Extents, Variant};
use crate::plan::auto::{AutoInput, AutoPlanner, AutoStep, Choice, EstimatePlan};
use crate::plan::cost;
use crate::plan::eligibility::auto_declines;
use crate::plan::incremental as planned;
use crate::plan::incremental_planner::{
    AfterFailure, Assembly, IncrementalInput, IncrementalPlanner, OnFailure, Output, Step,
};
use crate::plan::probes::Probe;
use crate::plan::{self, Task, TaskIds, Window};
use crate::run::{Expect, ImageFile, WorkOutput, WorkTask, WorkerArgs};
use crate::run::{POVRAY_STARTUP, cores, povray_program, scratch_dir};
use crate::scene::analysis::Analysis;

/// Render incrementally; `analysis` from [`eligibility`]: the phases the incremental planner
/// names, each run over the phase loop, its measurements handed back, until it is done.
pub fn render_incremental(
    cfg: &RenderConfig,
    p: &Job,
    analysis: &Analysis,
    jobs: usize,
    frames: &[i64],
    ids: &mut TaskIds,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<RenderSummary, RenderError> {
    let started = Instant::now();
    let first_id = ids.used();
    let o = &p.options;
    let passes = Passes::new(cfg, p, analysis)?;
    let static_main = passes.write_static(p, analysis)?;
    let window = passes.window;
    let mut stats = IncrementalStats {
        frames: frames.len(),
        pixels_per_frame: window.pixels(),
        blocks_per_frame: u64::from(o.width.div_ceil(assemble::CHANGE_BLOCK))
            * u64::from(o.height.div_ceil(assemble::CHANGE_BLOCK)),
        ..Default::default()
    };
    let mut planner = IncrementalPlanner::new(IncrementalInput {
        frames: frames.to_vec(),
        window,
        block_size: o.render_block_size,
        cores: cores(),
        jobs,
        pass_jobs: cost::pass_jobs(cfg.jobs, jobs, cores()),
        probe_levels: cfg.probe_levels,
        antialias: o.antialias.enabled,
        extents_main: passes.extents.clone(),
        static_main,
    });
    // What the extents phase measured, for the assembler: every frame's `#debug` text, and
    // the reference frame.
    let mut debug: BTreeMap<i64, String> = BTreeMap::new();
    let mut reference: Option<FrameImage> = None;
    let mut assembler: Option<Assembler> = None;
    while let Step::Run(spec) = planner.next(&mut || ids.next_id())? {
        let t0 = Instant::now();
        let mains = spec
            .scenes
            .iter()
            .map(|sc| passes.write_probe(p, analysis, &sc.boxes, sc.probe, &sc.name))
            .collect::<Result<Vec<PathBuf>, RenderError>>()?;
        let outputs: BTreeMap<usize, Output> =
            spec.tasks.iter().map(|t| (t.task.id, t.output)).collect();
        let work: Vec<WorkTask> = spec
            .tasks
            .into_iter()
            .map(|t| {
                let expect = match t.output {
                    Output::Extents => Expect::DebugStream,
                    Output::Reference | Output::Probe { .. } => Expect::OneImage,
                    Output::Frames => assemble::expect(p, &t.task),
                };
                let mut pass_args: Vec<String> = t
                    .scene
                    .map(|k| format!("+I{}", mains[k].display()))
                    .into_iter()
                    .collect();
                pass_args.extend(t.args);
                WorkTask {
                    task: t.task,
                    pass_args,
                    expect,
                }
            })
            .collect();
        if spec.assembly == Assembly::OnReference {
            let tasks: Vec<Task> = work.iter().map(|w| w.task.clone()).collect();
            let mut a = Assembler::new(p, frames, &tasks);
            a.set_base(
                reference.take().ok_or(PassError::NoReference)?,
                &debug,
                on_event,
            )?;
            assembler = Some(a);
        }
        let mut texts: BTreeMap<usize, String> = BTreeMap::new();
        let mut reference_parts: Vec<(ImageFile, Window)> = Vec::new();
        // Per node, its dark and bright images, window by window (same order for both).
        let mut images: BTreeMap<(usize, Probe), Vec<(Window, ImageFile)>> = BTreeMap::new();
        let result = run_phase(
            cfg,
            spec.jobs,
            frames.len(),
            Phase {
                notes: spec.notes,
                ..passes.phase(spec.name, work)
            },
            passes.dir(),
            on_event,
            &mut |task, mut output, ev| match outputs[&task.id] {
                Output::Extents => {
                    texts.insert(task.id, output.debug);
                    Ok(())
                }
                Output::Reference => {
                    let img = only_image(&mut output)?;
                    reference_parts.push((img, task.window.expect("reference windows")));
                    Ok(())
                }
                Output::Probe { node, probe } => {
                    let img = only_image(&mut output)?;
                    images
                        .entry((node, probe))
                        .or_default()
                        .push((task.window.unwrap_or(window), img));
                    Ok(())
                }
                Output::Frames => assembler
                    .as_mut()
                    .expect("the assembler of a phase of frames")
                    .task_done(task, output, ev),
            },
            None,
        );
        let took = match result {
            Ok(took) => took,
            // No phase of the incremental mode falls back on its own: `render` renders
            // completely when nothing was written.
            Err(e) => {
                put_back(spec.on_failure, assembler.as_mut(), &e, on_event);
                return Err(e);
            }
        };
        planner.took(&took, POVRAY_STARTUP.as_secs_f64());
        match spec.name {
            "extents" => {
                stats
                    .phase_seconds
                    .insert("extents, reference".into(), t0.elapsed().as_secs_f64());
                // The probe levels' times add up here (none: no frame to probe).
                stats.phase_seconds.insert("probes".into(), 0.0);
                let extents = parse_frame_extents(texts.values(), frames)?;
                debug = extents.iter().map(|(f, e)| (*f, e.debug.clone())).collect();
                planner.extents(extents);
                reference = Some(read_reference(reference_parts)?);
            }
            "probes" => {
                let differences = (0..spec.nodes)
                    .map(|ni| {
                        let dark = images.get(&(ni, Probe::Dark));
                        let bright = images.get(&(ni, Probe::Bright));
                        probe_difference(dark, bright, o.width, o.height)
                    })
                    .collect::<Result<Vec<Mask>, RenderError>>()?;
                planner.marked(differences);
                *stats.phase_seconds.entry("probes".into()).or_default() +=
                    t0.elapsed().as_secs_f64();
            }
            name => {
                stats
                    .phase_seconds
                    .insert(name.into(), t0.elapsed().as_secs_f64());
            }
        }
    }
    let mut assembler = assembler.expect("the windows phase ran");
    let frames_written = assembler.finish()?;
    (stats.marked_pixels, stats.rendered_pixels) = planner.pixels();
    stats.changed_pixels = assembler.changed.pixels;
    stats.changed_blocks = assembler.changed.blocks;
    on_event(RenderEvent::Incremental { stats: &stats });
    Ok(RenderSummary {
        frames_written,
        tasks: ids.used() - first_id,
        jobs,
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// After a phase failed with `e`, put back the frames its failure policy says
/// ([`OnFailure::after`]); returns what follows.
fn put_back(
    policy: OnFailure,
    assembler: Option<&mut Assembler>,
    e: &RenderError,
    on_event: &mut dyn FnMut(RenderEvent),
) -> AfterFailure {
    let after = policy.after(matches!(e, RenderError::Interrupted));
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
    fn new(cfg: &RenderConfig, p: &Job, analysis: &Analysis) -> Result<Passes, RenderError> {
        let povray = povray_program(cfg)?;
        let o = &p.options;
        let scratch = scratch_dir()?;
        let extents = passes::write_variant(
            &p.scene,
            analysis,
            &Variant::Extents,
            &scratch.path().join("extents"),
        )
        .map_err(PassError::Write)?;
        Ok(Passes {
            scratch,
            worker: WorkerArgs {
                povray,
                cwd: p.env.cwd.clone(),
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
    fn write_static(&self, p: &Job, analysis: &Analysis) -> Result<PathBuf, RenderError> {
        let dir = self.dir().join("static");
        let main = passes::write_variant(&p.scene, analysis, &Variant::Static, &dir);
        Ok(main.map_err(PassError::Write)?)
    }

    /// Write, under `name` in the scratch directory, a probe scene (`write_probe`).
    fn write_probe(
        &self,
        p: &Job,
        analysis: &Analysis,
        boxes: &[Aabb],
        probe: Probe,
        name: &str,
    ) -> Result<PathBuf, RenderError> {
        let main = write_probe(p, analysis, boxes, probe, &self.dir().join(name));
        Ok(main.map_err(PassError::Write)?)
    }

    /// A phase of `tasks` over this worker, without notes.
    fn phase(&self, name: &'static str, tasks: Vec<WorkTask>) -> Phase {
        Phase {
            name,
            tasks,
            notes: Vec::new(),
            worker: self.worker.clone(),
            drop_queued: None,
        }
    }
}

/// The extents pass's arguments, by task id.
fn extents_specs(extents: &[planned::PassTask]) -> BTreeMap<usize, Vec<String>> {
    extents
        .iter()
        .map(|e| (e.task.id, e.args.clone()))
        .collect()
}

/// Write into `dir` a probe of the static scene with a box of `probe`'s template (dark or
/// bright) for each of `boxes`; returns its main file.
fn write_probe(
    p: &Job,
    analysis: &Analysis,
    boxes: &[Aabb],
    probe: Probe,
    dir: &Path,
) -> std::io::Result<PathBuf> {
    let template = match probe {
        Probe::Dark => passes::templates::DOB_DARK,
        Probe::Bright => passes::templates::DOB_BRIGHT,
    };
    let at = |e: std::io::Error, p: &Path| {
        std::io::Error::new(e.kind(), format!("{}: {e}", p.display()))
    };
    std::fs::create_dir_all(dir).map_err(|e| at(e, dir))?;
    let dobs = dir.join("dobs.inc");
    let text: String = boxes
        .iter()
        .map(|b| {
            template
                .replace("{MIN}", &Aabb::sdl(b.min))
                .replace("{MAX}", &Aabb::sdl(b.max))
        })
        .collect();
    std::fs::write(&dobs, text).map_err(|e| at(e, &dobs))?;
    passes::write_variant(&p.scene, analysis, &Variant::Probe { dobs }, dir)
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
    p: &Job,
    analysis: &Analysis,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<BTreeMap<i64, Vec<usize>>, RenderError> {
    let passes = Passes::new(cfg, p, analysis)?;
    let jobs = cfg.jobs.unwrap_or_else(cores).max(1);
    let mut ids = TaskIds::default();
    let extents_tasks =
        planned::extents_tasks(&p.frames, jobs, &passes.extents, &mut || ids.next_id());
    let specs = extents_specs(&extents_tasks);
    let tasks = extents_tasks.into_iter().map(|e| e.task);
    let mut texts: BTreeMap<usize, String> = BTreeMap::new();
    run_phase(
        cfg,
        jobs,
        p.frames.len(),
        passes.phase("extents", pass_work(tasks, &specs, |_| Expect::DebugStream)),
        passes.dir(),
        on_event,
        &mut |task, output, _| {
            texts.insert(task.id, output.debug);
            Ok(())
        },
        None,
    )?;
    let extents = parse_frame_extents(texts.values(), &p.frames)?;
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

/// What `--mode auto` chose for an animation the method applies to.
pub struct AutoChoice {
    /// Frames already rendered completely (and written) while choosing.
    pub done: Vec<i64>,
    pub incremental: bool,
    /// The estimate behind the choice.
    pub why: String,
    /// Whether the choice was already announced (a `Planned` event with its note).
    pub announced: bool,
}

/// `--mode auto`: estimate whether incremental rendering pays, while rendering the first
/// frames completely (real output, so the estimate costs little): the extents pass, then dark
/// and bright probes at a quarter of the resolution give the marked fraction and a probe's
/// cost against a final frame's, measured by POV-Ray itself.
pub fn auto_choice(
    cfg: &RenderConfig,
    p: &Job,
    analysis: &Analysis,
    jobs: usize,
    frames: &[i64],
    ids: &mut TaskIds,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<AutoChoice, RenderError> {
    let o = &p.options;
    let complete = |why: String| AutoChoice {
        done: Vec::new(),
        incremental: false,
        why,
        announced: false,
    };
    if let Some(why) = auto_declines(p, frames.len()) {
        return Ok(complete(why));
    }
    let passes = Passes::new(cfg, p, analysis)?;
    let (s, window) = (passes.dir(), passes.window);
    let pass_jobs = cost::pass_jobs(cfg.jobs, jobs, cores());
    let mut id = || ids.next_id();
    // Phase 1: the extents pass (POV-Ray mostly idles in it), and the first frames in bands,
    // the extents runs first, each on a worker of its own (`plan::auto::EstimatePlan`). The
    // planner takes the times and the probes' difference and makes the choice.
    let mut planner = AutoPlanner::new(
        &AutoInput {
            frames: frames.to_vec(),
            window,
            block_size: o.render_block_size,
            cores: cores(),
            jobs,
            pass_jobs,
            in_order: in_order_reason(p),
            size: (o.width, o.height),
        },
        &passes.extents,
        &mut id,
    );
    let estimate_plan = planner.plan();
    let early = estimate_plan.early;
    let specs = extents_specs(&estimate_plan.extents);
    let order = estimate_plan.first_phase();
    let first_jobs = estimate_plan.first_jobs(cfg.jobs, cores());
    let rest_tasks = estimate_plan.rest.clone();
    let assembler_tasks = estimate_plan.frame_tasks();
    let mut assembler = Assembler::new(p, frames, &assembler_tasks);
    // A phase of pass tasks (`specs`) and frame tasks, in `tasks`' order.
    let phase = |specs: &BTreeMap<usize, Vec<String>>, tasks: Vec<Task>| -> Phase {
        let tasks = pass_work(tasks, specs, |t| match specs.contains_key(&t.id) {
            true => Expect::DebugStreamOrOneImage,
            false => assemble::expect(p, t),
        });
        passes.phase("estimate", tasks)
    };
    let mut texts: BTreeMap<usize, String> = BTreeMap::new();
    let frame_ids: Vec<usize> = assembler_tasks.iter().map(|t| t.id).collect();
    let result = run_phase(
        cfg,
        first_jobs,
        frames.len(),
        phase(&specs, order),
        s,
        on_event,
        &mut |task, output, ev| {
            if frame_ids.contains(&task.id) {
                planner.frame_done(task, output.cpu_seconds());
                assembler.task_done(task, output, ev)
            } else {
                texts.insert(task.id, output.debug);
                Ok(())
            }
        },
        None,
    );
    let fail =
        |assembler: &mut Assembler, e: RenderError, on_event: &mut dyn FnMut(RenderEvent)| {
            match put_back(EstimatePlan::ON_FAILURE, Some(assembler), &e, on_event) {
                AfterFailure::RollBackAllAndComplete => {
                    Ok(complete(format!("the estimate failed: {e}")))
                }
                _ => Err(e),
            }
        };
    if let Err(e) = result {
        return fail(&mut assembler, e, on_event);
    }
    let extents = match parse_frame_extents(texts.values(), &frames[early..]) {
        Ok(e) => e,
        Err(e) => return fail(&mut assembler, e, on_event),
    };
    let rest = &frames[early..];
    let boxes: Vec<Aabb> = rest
        .iter()
        .filter(|f| extents[f].views == extents[&rest[0]].views)
        .flat_map(|f| extents[f].boxes.iter().map(|(_, b)| b.padded()))
        .collect();
    let (probe_tasks, low) =
        match planner.first_phase_done(boxes.iter().any(Aabb::is_unbounded), &mut id) {
            AutoStep::Probes { probes, low } => (probes, low),
            AutoStep::Complete(why) => {
                assembler.roll_back_from(i64::MIN, on_event);
                return Ok(complete(why));
            }
        };

    // Phase 2: dark and bright probes of every remaining frame's boxes at a quarter of the
    // resolution, then the other frames. When the probes are in, the estimate is made; if
    // incremental rendering wins, the frames not yet started are dropped and left to it.
    let probe_args = planned::probe_args(o.antialias.enabled, Some(low));
    let mut mains = Vec::new();
    for (k, probe) in Probe::BOTH.into_iter().enumerate() {
        mains.push(passes.write_probe(p, analysis, &boxes, probe, &format!("estimate-{k}"))?);
    }
    let mut specs = BTreeMap::new();
    for (t, main) in probe_tasks.iter().zip(&mains) {
        let mut spec = vec![format!("+I{}", main.display())];
        spec.extend(probe_args.iter().cloned());
        specs.insert(t.id, spec);
    }
    let probe_ids: Vec<usize> = probe_tasks.iter().map(|t| t.id).collect();
    let mut order: Vec<Task> = probe_tasks;
    order.extend(rest_tasks.iter().cloned());
    let mut probes: BTreeMap<usize, ImageFile> = BTreeMap::new();
    let mut choice: Option<Result<Choice, String>> = None;
    let stop = Rc::new(Cell::new(false));
    let rest_ids: Vec<usize> = rest_tasks.iter().map(|t| t.id).collect();
    let mut phase2 = phase(&specs, order);
    phase2.drop_queued = Some(DropQueued {
        when: stop.clone(),
        which: Box::new(move |t| rest_ids.contains(&t.id)),
    });
    let result = run_phase(
        cfg,
        pass_jobs,
        frames.len(),
        phase2,
        s,
        on_event,
        &mut |task, mut output, ev| {
            if probe_ids.contains(&task.id) {
                planner.probe_done(task, output.cpu_seconds());
                probes.insert(task.id, only_image(&mut output)?);
                if probes.len() == probe_ids.len() {
                    let left = assembler.frames_left(&frames[early..]);
                    let (dark, bright) = (&probes[&probe_ids[0]], &probes[&probe_ids[1]]);
                    let c = planner.choose(&low_difference(dark, bright)?, left);
                    let (mode, note) = match &c {
                        Ok(Choice {
                            incremental: true,
                            why,
                        }) => {
                            stop.set(true);
                            (Mode::Incremental, plan::PlanNote::Auto { why: why.clone() })
                        }
                        Ok(Choice { why, .. }) | Err(why) => (
                            Mode::Complete,
                            plan::PlanNote::NotIncremental {
                                why: format!("auto: {why}"),
                            },
                        ),
                    };
                    ev(RenderEvent::Planned {
                        phase: "auto",
                        mode,
                        frames: frames.len(),
                        tasks: &[],
                        jobs: pass_jobs,
                        notes: &[note],
                    });
                    choice = Some(c);
                }
                Ok(())
            } else {
                planner.frame_done(task, output.cpu_seconds());
                assembler.task_done(task, output, ev)
            }
        },
        None,
    );
    if let Err(e) = result {
        return fail(&mut assembler, e, on_event);
    }
    let done = assembler.finish_done(on_event)?;
    Ok(match choice {
        Some(Ok(Choice { incremental, why })) => AutoChoice {
            done,
            incremental,
            why,
            announced: true,
        },
        Some(Err(why)) => AutoChoice {
            done,
            incremental: false,
            why,
            announced: true,
        },
        None => AutoChoice {
            done,
            incremental: false,
            why: "the estimate's probes are missing".into(),
            announced: false,
        },
    })
}
