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
//! So a pixel that can change differs from the probe reference in one of the two probes, or has a
//! neighbour that does (antialiasing decides from neighbours): marks are that difference, dilated
//! by one pixel.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::assemble::{self, Assembler};
use super::{
    POVRAY_STARTUP, Prepared, RenderConfig, RenderError, RenderEvent, RenderSummary, cores,
    find_program, scratch_dir,
};
use crate::image::{self, Mask};
use crate::options::FileType;
use crate::passes::{self, Aabb, Extents, Variant};
use crate::plan::{self, FrameRange, Task, Window};
use crate::run::{self, Control, Event, Failure, PoolConfig, PoolOutcome, WorkerArgs};
use crate::scene::analysis::{self, Analysis, Kind};

/// What the incremental run measured (marked against truly changed).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct IncrementalStats {
    pub frames: usize,
    pub pixels_per_frame: u64,
    /// Pixels marked for re-rendering, over all frames.
    pub marked_pixels: u64,
    /// Pixels that truly differ from the reference frame, over all frames.
    pub changed_pixels: u64,
    /// 32x32 blocks that truly differ from the reference, over all frames.
    pub changed_blocks: u64,
    /// Pixels re-rendered (the windows' area), over all frames.
    pub rendered_pixels: u64,
    pub blocks_per_frame: u64,
    /// Seconds per phase.
    pub phase_seconds: BTreeMap<String, f64>,
}

/// Whether the whole animation can be rendered incrementally; the analysis if so.
pub fn eligibility(p: &Prepared) -> Result<Analysis, String> {
    if p.frames.is_empty() {
        return Err("a still has nothing to reuse".into());
    }
    if !p.window_invariant() {
        return Err(format!(
            "not window-invariant: {}",
            p.not_window_invariant.join(", ")
        ));
    }
    if !p.facts.writes_files.is_empty() {
        return Err("the scene writes files".into());
    }
    match p.options.output.file_type {
        FileType::Png | FileType::Tga | FileType::TgaCompressed | FileType::Ppm | FileType::Bmp => {
        }
        other => {
            return Err(format!(
                "{} output cannot be composited exactly",
                other.extension()
            ));
        }
    }
    if p.options.animation.field_render {
        return Err("field rendering".into());
    }
    if p.options.include_header.is_some() {
        return Err("an Include_Header is not analysed yet".into());
    }
    let a = analysis::analyze_with(
        &p.options.input_file,
        None,
        &p.env.cwd,
        &p.options.library_paths,
        &p.overrides,
    )
    .map_err(|e| e.to_string())?;
    for s in &a.statements {
        let Some(why) = &s.dynamic else { continue };
        let at = format!("{} line {}", s.file.display(), s.line);
        // A camera or light that is only chosen by a time-dependent condition (a camera cut)
        // is checked frame by frame from the extents pass; one whose own values depend on time
        // changes every frame.
        let chosen_only = why.text.starts_with("inside");
        match &s.kind {
            Kind::Camera if chosen_only => {}
            Kind::Light { .. } if chosen_only => {}
            Kind::Camera => return Err(format!("the camera moves ({at}: {})", why.text)),
            Kind::Light { .. } => return Err(format!("a light changes ({at}: {})", why.text)),
            Kind::Global { keyword } => {
                return Err(format!("{keyword} changes ({at}: {})", why.text));
            }
            Kind::Object { keyword } => {
                if s.unbounded {
                    return Err(format!("an unbounded {keyword} changes ({at})"));
                }
                if s.contains_light {
                    return Err(format!("a light inside a {keyword} changes ({at})"));
                }
            }
        }
    }
    Ok(a)
}

/// One phase: its tasks, how to start each, how to check its output.
struct Phase {
    name: &'static str,
    tasks: Vec<Task>,
    notes: Vec<plan::PlanNote>,
    build: run::pool::Builder,
    validate: run::Validator,
}

/// What a phase does with each finished task (its directory holds the images).
type TaskDone<'a> =
    dyn FnMut(&Task, &Path, &mut dyn FnMut(RenderEvent)) -> Result<(), RenderError> + 'a;

/// Run a phase over the pool; `done` gets each finished task and its directory.
fn run_phase(
    cfg: &RenderConfig,
    jobs: usize,
    frames: usize,
    phase: Phase,
    scratch: &Path,
    on_event: &mut dyn FnMut(RenderEvent),
    done: &mut TaskDone,
) -> Result<BTreeMap<usize, f64>, RenderError> {
    if phase.tasks.is_empty() {
        return Ok(BTreeMap::new());
    }
    on_event(RenderEvent::Planned {
        phase: phase.name,
        mode: super::Mode::Incremental,
        frames,
        tasks: &phase.tasks,
        jobs,
        notes: &phase.notes,
    });
    let config = PoolConfig {
        jobs,
        max_attempts: cfg.max_attempts.max(1),
        task_timeout: cfg.task_timeout,
        scratch: scratch.join(phase.name),
        stagger: POVRAY_STARTUP / jobs as u32,
    };
    let pool = run::pool::Pool::start(phase.tasks.clone(), config, phase.build, phase.validate);
    let control_tx = pool.control.clone();
    let mut error: Option<RenderError> = None;
    // (task, start, end, succeeded) of every attempt, for the cost model.
    let mut starts: BTreeMap<(usize, usize), f64> = BTreeMap::new();
    let mut spans: Vec<(usize, f64, f64, bool)> = Vec::new();
    for event in pool.events.iter() {
        on_event(RenderEvent::Pool(&event));
        match &event {
            Event::Started {
                task, worker, at, ..
            } => {
                starts.insert((*task, *worker), *at);
            }
            Event::Succeeded {
                task, worker, at, ..
            }
            | Event::Failed {
                task, worker, at, ..
            } => {
                let ok = matches!(event, Event::Succeeded { .. });
                if let Some(start) = starts.remove(&(*task, *worker)) {
                    spans.push((*task, start, *at, ok));
                }
            }
            _ => {}
        }
        match &event {
            Event::Succeeded { task, dir, .. } if error.is_none() => {
                let task = phase
                    .tasks
                    .iter()
                    .find(|t| t.id == *task)
                    .expect("a task of this phase");
                if let Err(e) = done(task, dir, on_event) {
                    error = Some(e);
                    let _ = control_tx.send(Control::Cancel(Box::new(|_| true)));
                }
            }
            Event::Failed {
                task,
                failure,
                will_retry: false,
                ..
            } if *failure != Failure::Cancelled && error.is_none() => {
                let task = phase
                    .tasks
                    .iter()
                    .find(|t| t.id == *task)
                    .expect("a task of this phase");
                error = Some(RenderError::Frame {
                    frame: task.frames.map(|r| r.first),
                    failure: failure.clone(),
                });
                let _ = control_tx.send(Control::Cancel(Box::new(|_| true)));
            }
            _ => {}
        }
    }
    drop(control_tx);
    if let PoolOutcome::Interrupted(_) = pool.join() {
        return Err(RenderError::Interrupted);
    }
    error.map_or(Ok(core_seconds(&spans, cores())), Err)
}

/// Each succeeded task's share of the cores while it ran: its wall time, counted at
/// `cores / running` for the stretches when more tasks than cores ran at once.
fn core_seconds(spans: &[(usize, f64, f64, bool)], cores: usize) -> BTreeMap<usize, f64> {
    let mut times: Vec<f64> = spans.iter().flat_map(|s| [s.1, s.2]).collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let mut out = BTreeMap::new();
    for &(task, start, end, ok) in spans {
        if !ok {
            continue;
        }
        let mut total = 0.0;
        for w in times.windows(2) {
            let (t0, t1) = (w[0], w[1]);
            if t0 < start || t1 > end {
                continue;
            }
            let running = spans.iter().filter(|s| s.1 <= t0 && s.2 >= t1).count();
            total += (t1 - t0) * (cores as f64 / running.max(1) as f64).min(1.0);
        }
        out.insert(task, total);
    }
    out
}

/// The one image file a pass wrote into its attempt directory.
fn pass_image(dir: &Path) -> Result<PathBuf, String> {
    let mut found = std::fs::read_dir(dir)
        .map_err(|e| e.to_string())?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x != "txt"));
    match (found.next(), found.next()) {
        (Some(p), None) => Ok(p),
        _ => Err(format!("{}: expected exactly one image", dir.display())),
    }
}

/// Render incrementally; `analysis` from [`eligibility`].
pub fn render_incremental(
    cfg: &RenderConfig,
    p: &Prepared,
    analysis: &Analysis,
    jobs: usize,
    frames: &[i64],
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<RenderSummary, RenderError> {
    let started = Instant::now();
    let povray = find_program(&cfg.povray).ok_or_else(|| RenderError::PovrayMissing {
        program: cfg.povray.clone(),
    })?;
    let o = &p.options;
    let scratch = scratch_dir()?;
    let s = scratch.path();
    let io = |e: std::io::Error| RenderError::Assemble(format!("cannot write a pass: {e}"));
    let static_main = passes::write_variant(
        analysis,
        &Variant::Static,
        &p.env.cwd,
        &o.library_paths,
        &s.join("static"),
    )
    .map_err(io)?;
    let extents_main = passes::write_variant(
        analysis,
        &Variant::Extents,
        &p.env.cwd,
        &o.library_paths,
        &s.join("extents"),
    )
    .map_err(io)?;
    let worker = WorkerArgs {
        povray,
        cwd: p.env.cwd.clone(),
        user_args: o.args.clone(),
        threads: 1,
        animation: true,
    };
    let window = Window {
        start_row: o.window.start_row,
        end_row: o.window.end_row,
        start_col: o.window.start_col,
        end_col: o.window.end_col,
    };
    let first = frames[0];
    let mut next_id = 0usize;
    let mut id = || {
        next_id += 1;
        next_id - 1
    };
    let mut stats = IncrementalStats {
        frames: frames.len(),
        pixels_per_frame: window.pixels(),
        blocks_per_frame: u64::from(o.width.div_ceil(assemble::CHANGE_BLOCK))
            * u64::from(o.height.div_ceil(assemble::CHANGE_BLOCK)),
        ..Default::default()
    };
    // Probe settings: every sample position the final render may trace, 16 bits per channel.
    let mut probe_args = vec!["+FN16".to_string()];
    if o.antialias.enabled {
        probe_args.push("Antialias_Threshold=0".into());
    }

    // Phase 1: extents of every dynamic object in every frame, the reference frame, and the
    // probe reference, all at once.
    let (mut tasks, mut specs): (Vec<Task>, Vec<Vec<String>>) =
        extents_tasks(frames, jobs, &extents_main, &mut id)
            .into_iter()
            .unzip();
    let n_extents = tasks.len();
    let at_first = Some(FrameRange { first, last: first });
    // The reference frame in single-image mode: a row window per core.
    let rows = window.end_row + 1 - window.start_row;
    let mut reference_ids = Vec::new();
    for w in plan::plan_rows(window, o.render_block_size, cores(), rows / cores() as u32) {
        let t = Task {
            id: id(),
            frames: at_first,
            window: Some(w),
            weight: w.pixels(),
        };
        reference_ids.push(t.id);
        tasks.push(t);
        specs.push(vec![format!("+I{}", static_main.display())]);
    }
    // Largest first.
    let order: Vec<usize> = (0..tasks.len()).rev().collect();
    let by_id: BTreeMap<usize, Vec<String>> = tasks.iter().map(|t| t.id).zip(specs).collect();
    let build = pass_builder(&worker, by_id);
    let validate = debug_stream_validator();
    let mut reference_parts: Vec<(PathBuf, Window)> = Vec::new();
    let extents_ids: Vec<usize> = tasks[..n_extents].iter().map(|t| t.id).collect();
    let mut extents_by_task: BTreeMap<usize, String> = BTreeMap::new();
    let mut cost = CostModel::default();
    let t0 = Instant::now();
    let took = run_phase(
        cfg,
        jobs,
        frames.len(),
        Phase {
            name: "extents",
            tasks: order.iter().map(|&i| tasks[i].clone()).collect(),
            notes: Vec::new(),
            build,
            validate,
        },
        s,
        on_event,
        &mut |task, dir, _| {
            if extents_ids.contains(&task.id) {
                let text = std::fs::read(dir.join(run::DEBUG_FILE)).unwrap_or_default();
                extents_by_task.insert(task.id, String::from_utf8_lossy(&text).into_owned());
            } else if reference_ids.contains(&task.id) {
                let img = pass_image(dir).map_err(RenderError::Assemble)?;
                reference_parts.push((img, task.window.expect("reference windows")));
            }
            Ok(())
        },
    )?;
    for t in &tasks {
        let Some(&secs) = took.get(&t.id) else {
            continue;
        };
        if extents_ids.contains(&t.id) {
            cost.runs.add(secs, t.weight);
        } else {
            cost.final_px.add(secs, t.weight);
        }
    }
    stats
        .phase_seconds
        .insert("extents, reference".into(), t0.elapsed().as_secs_f64());
    let extents = parse_frame_extents(extents_by_task.values(), frames)?;
    // Frames whose cameras and lights are not the reference frame's are rendered completely.
    let view = |f: &i64| extents[f].views.clone();
    let reference_view = view(&first);
    let (frames_inc, frames_full): (Vec<i64>, Vec<i64>) =
        frames.iter().partition(|f| view(f) == reference_view);
    let mut notes = Vec::new();
    if !frames_full.is_empty() {
        notes.push(plan::PlanNote::NotIncremental {
            why: format!(
                "frames {} rendered completely: their camera or lights differ from frame {first}'s",
                list(&frames_full)
            ),
        });
    }
    let err = |e: image::ImageError| RenderError::Assemble(e.to_string());
    reference_parts.sort_by_key(|(_, w)| w.start_row);
    let (first_part, rest) = reference_parts
        .split_first()
        .ok_or_else(|| RenderError::Assemble("no reference frame".into()))?;
    let mut reference = image::read_frame(&first_part.0).map_err(err)?;
    for (file, w) in rest {
        let part = image::read_frame(file).map_err(err)?;
        reference
            .copy_rect_from(&part, assemble::rect(*w))
            .map_err(err)?;
    }

    // Phase 2: probes, level by level. A node is a run of frames with the windows its parent
    // marked (the whole image for the root); its dark and bright probes render the boxes of
    // all its frames in those windows only: a child's boxes are some of its parent's, so what
    // they can influence lies inside what the parent's could. The cost model decides whether
    // halving a node pays (docs/INCREMENTAL.md).
    let mut level: Vec<ProbeNode> = if frames_inc.is_empty() {
        Vec::new()
    } else {
        vec![ProbeNode {
            frames: frames_inc.clone(),
            windows: vec![window],
            parent_area: None,
        }]
    };
    let mut leaves: Vec<(Vec<i64>, Mask)> = Vec::new();
    let t0 = Instant::now();
    let mut depth = 0usize;
    while !level.is_empty() {
        let mut probe_tasks = Vec::new();
        let mut probe_specs = BTreeMap::new();
        // task id -> (node, dark/bright)
        let mut probe_of_task: BTreeMap<usize, (usize, usize)> = BTreeMap::new();
        for (ni, node) in level.iter().enumerate() {
            let boxes: Vec<Aabb> = node
                .frames
                .iter()
                .flat_map(|f| extents[f].boxes.iter().map(|(_, b)| b.padded()))
                .collect();
            if boxes.iter().any(Aabb::is_unbounded) {
                return Err(RenderError::Assemble(format!(
                    "a dynamic object is unbounded in frames {}",
                    list(&node.frames)
                )));
            }
            if boxes.is_empty() {
                continue;
            }
            for (k, template) in [passes::templates::DOB_DARK, passes::templates::DOB_BRIGHT]
                .iter()
                .enumerate()
            {
                let dir = s.join(format!("probe-{depth}-{ni}-{k}"));
                std::fs::create_dir_all(&dir).map_err(io)?;
                let dobs = dir.join("dobs.inc");
                let text: String = boxes
                    .iter()
                    .map(|b| {
                        template
                            .replace("{MIN}", &Aabb::sdl(b.min))
                            .replace("{MAX}", &Aabb::sdl(b.max))
                    })
                    .collect();
                std::fs::write(&dobs, text).map_err(io)?;
                let main = passes::write_variant(
                    analysis,
                    &Variant::Probe { dobs },
                    &p.env.cwd,
                    &o.library_paths,
                    &dir,
                )
                .map_err(io)?;
                for w in &node.windows {
                    let t = Task {
                        id: id(),
                        frames: at_first,
                        window: (*w != window).then_some(*w),
                        weight: w.pixels(),
                    };
                    let mut spec = vec![format!("+I{}", main.display())];
                    spec.extend(probe_args.iter().cloned());
                    probe_specs.insert(t.id, spec);
                    probe_of_task.insert(t.id, (ni, k));
                    probe_tasks.push(t);
                }
            }
        }
        probe_tasks.sort_by_key(|t| std::cmp::Reverse(t.weight));
        let probe_tasks_weights: Vec<(usize, u64)> =
            probe_tasks.iter().map(|t| (t.id, t.weight)).collect();
        // Per node, its dark and bright images, window by window (same order for both).
        let mut images: BTreeMap<(usize, usize), Vec<(Window, PathBuf)>> = BTreeMap::new();
        let took = run_phase(
            cfg,
            jobs,
            frames.len(),
            Phase {
                name: "probes",
                tasks: probe_tasks,
                notes: Vec::new(),
                build: pass_builder(&worker, probe_specs),
                validate: Arc::new(|_: &Task, dir: &Path| pass_image(dir).map(|_| ())),
            },
            s,
            on_event,
            &mut |task, dir, _| {
                let img = pass_image(dir).map_err(RenderError::Assemble)?;
                images
                    .entry(probe_of_task[&task.id])
                    .or_default()
                    .push((task.window.unwrap_or(window), img));
                Ok(())
            },
        )?;
        for t in &probe_tasks_weights {
            if let Some(&secs) = took.get(&t.0) {
                cost.probe_px.add(secs, t.1);
            }
        }
        let mut next = Vec::new();
        for (ni, node) in level.into_iter().enumerate() {
            // Marks: where the dark and the bright probe differ, dilated by one pixel.
            let mut marks = Mask::new(o.width, o.height);
            if let (Some(dark), Some(bright)) = (images.get(&(ni, 0)), images.get(&(ni, 1))) {
                let by_window = |v: &Vec<(Window, PathBuf)>| -> BTreeMap<(u32, u32), PathBuf> {
                    v.iter()
                        .map(|(w, f)| ((w.start_row, w.start_col), f.clone()))
                        .collect()
                };
                let (dark, bright) = (by_window(dark), by_window(bright));
                for (key, d) in &dark {
                    let b = bright.get(key).ok_or_else(|| {
                        RenderError::Assemble("a bright probe window is missing".into())
                    })?;
                    let d = image::read_frame(d).map_err(err)?;
                    let b = image::read_frame(b).map_err(err)?;
                    marks.union_with(&Mask::from_difference(&d, &b).map_err(err)?);
                }
            }
            let marks = marks.dilate(1);
            let windows = plan::cover(&marks.blocks(o.render_block_size), window);
            let area: u64 = windows.iter().map(Window::pixels).sum();
            if let Some(parent) = node.parent_area {
                cost.ratios.push(area as f64 / parent.max(1) as f64);
            }
            let forced = depth < cfg.probe_levels && node.frames.len() >= 2 && area > 0;
            if forced || cost.split_pays(node.frames.len(), area, windows.len()) {
                let (a, b) = node.frames.split_at(node.frames.len() / 2);
                for half in [a, b] {
                    next.push(ProbeNode {
                        frames: half.to_vec(),
                        windows: windows.clone(),
                        parent_area: Some(area),
                    });
                }
            } else {
                leaves.push((node.frames, marks));
            }
        }
        level = next;
        depth += 1;
    }
    stats
        .phase_seconds
        .insert("probes".into(), t0.elapsed().as_secs_f64());

    // Phase 3: the marked windows of every frame, with the full scene, composited on the
    // reference.
    let mut window_tasks = Vec::new();
    for (seg, marks) in &leaves {
        let rects = plan::cover(&marks.blocks(o.render_block_size), window);
        let n = seg.len() as u64;
        stats.marked_pixels += marks.count() * n;
        // The frames of a leaf share their marks: one POV-Ray run renders a window in all of
        // them (`+SFn +EFm`), paying start-up once.
        for r in &rects {
            stats.rendered_pixels += r.pixels() * n;
            window_tasks.push(Task {
                id: id(),
                frames: Some(FrameRange {
                    first: seg[0],
                    last: seg[seg.len() - 1],
                }),
                window: Some(*r),
                weight: r.pixels() * n,
            });
        }
    }
    for &f in &frames_full {
        window_tasks.push(Task {
            id: id(),
            frames: Some(FrameRange { first: f, last: f }),
            window: None,
            weight: window.pixels(),
        });
    }
    window_tasks.sort_by_key(|t| std::cmp::Reverse(t.weight));
    let mut assembler = Assembler::new(p, frames, &window_tasks);
    let debug: BTreeMap<i64, String> = extents.iter().map(|(f, e)| (*f, e.debug.clone())).collect();
    assembler.set_base(reference, &debug, on_event)?;
    let build: run::pool::Builder = {
        let worker = WorkerArgs {
            threads: (cores() / jobs).max(1) as u32,
            ..worker.clone()
        };
        Arc::new(move |task: &Task, dir: &Path| run::worker_invocation(&worker, task, dir))
    };
    let validate: run::Validator = {
        let p = p.clone();
        Arc::new(move |task: &Task, dir: &Path| assemble::validate(&p, task, dir))
    };
    let t0 = Instant::now();
    let result = run_phase(
        cfg,
        jobs,
        frames.len(),
        Phase {
            name: "windows",
            tasks: window_tasks,
            notes,
            build,
            validate,
        },
        s,
        on_event,
        &mut |task, dir, ev| assembler.task_done(task, dir, ev),
    );
    stats
        .phase_seconds
        .insert("windows".into(), t0.elapsed().as_secs_f64());
    if let Err(e) = result {
        assembler.roll_back_from(i64::MIN);
        return Err(e);
    }
    let frames_written = assembler.finish()?;
    stats.changed_pixels = assembler.changed.pixels;
    stats.changed_blocks = assembler.changed.blocks;
    on_event(RenderEvent::Incremental { stats: &stats });
    Ok(RenderSummary {
        frames_written,
        tasks: next_id,
        jobs,
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// A run of frames probed together, in the windows its parent marked.
struct ProbeNode {
    frames: Vec<i64>,
    windows: Vec<Window>,
    /// The area of the parent's windows (None for the root).
    parent_area: Option<u64>,
}

/// Seconds per unit, summed over finished tasks (each task's share of the cores).
#[derive(Debug, Clone, Copy, Default)]
struct Rate {
    seconds: f64,
    units: u64,
}

impl Rate {
    fn add(&mut self, seconds: f64, units: u64) {
        self.seconds += seconds;
        self.units += units;
    }

    fn per_unit(&self) -> Option<f64> {
        (self.units > 0 && self.seconds > 0.0).then(|| self.seconds / self.units as f64)
    }
}

/// What pipov learns about a scene as it renders it, and the decisions it takes from that.
#[derive(Debug, Clone, Default)]
struct CostModel {
    /// Extents runs: core seconds per frame (start-up and parse; the image is 1x1).
    runs: Rate,
    /// Reference windows: core seconds per pixel of a final render.
    final_px: Rate,
    /// Probe windows: core seconds per pixel of a probe.
    probe_px: Rate,
    /// Each split's marked area over its parent's.
    ratios: Vec<f64>,
}

/// Until a split was seen: a child's marked area over its parent's.
const PRIOR_RATIO: f64 = 0.75;

impl CostModel {
    /// Does probing the two halves of a node (`frames` frames, `windows` windows of `area`
    /// pixels marked) save more final rendering than the four probes cost? Each half is
    /// expected to mark the fraction of the area seen in earlier splits.
    fn split_pays(&self, frames: usize, area: u64, windows: usize) -> bool {
        let (Some(fin), Some(probe)) = (self.final_px.per_unit(), self.probe_px.per_unit()) else {
            return false;
        };
        if frames < 2 || area == 0 {
            return false;
        }
        let ratio = if self.ratios.is_empty() {
            PRIOR_RATIO
        } else {
            self.ratios.iter().sum::<f64>() / self.ratios.len() as f64
        };
        let run = self.runs.per_unit().unwrap_or(0.0);
        let cost = 4.0 * (area as f64 * probe + windows as f64 * run);
        let saving = frames as f64 * area as f64 * fin * (1.0 - ratio);
        saving > cost
    }
}

/// The extents pass over `frames`: a 1x1 render per frame, in one run per worker.
fn extents_tasks(
    frames: &[i64],
    jobs: usize,
    extents_main: &Path,
    id: &mut dyn FnMut() -> usize,
) -> Vec<(Task, Vec<String>)> {
    let chunk = frames.len().div_ceil(jobs.max(1)).max(1);
    frames
        .chunks(chunk)
        .map(|c| {
            let task = Task {
                id: id(),
                frames: Some(FrameRange {
                    first: c[0],
                    last: *c.last().expect("chunks are not empty"),
                }),
                window: None,
                weight: c.len() as u64,
            };
            let spec = [
                &format!("+I{}", extents_main.display()),
                "+W1",
                "+H1",
                "-A",
                "+SR1",
                "+ER1",
                "+SC1",
                "+EC1",
            ];
            (task, spec.iter().map(|s| s.to_string()).collect())
        })
        .collect()
}

/// The boxes, views and debug text of every frame from the extents pass's debug streams.
fn parse_frame_extents<'a>(
    texts: impl Iterator<Item = &'a String>,
    frames: &[i64],
) -> Result<Extents, RenderError> {
    let text: String = texts.map(String::as_str).collect();
    let extents = passes::parse_extents(&text).map_err(RenderError::Assemble)?;
    match frames.iter().find(|f| !extents.contains_key(f)) {
        Some(f) => Err(RenderError::Assemble(format!(
            "the extents pass printed nothing for frame {f}"
        ))),
        None => Ok(extents),
    }
}

/// Which camera and light statements each frame executes, from an extents pass alone (for
/// `pipov analyze`, which decides per frame as rendering would).
pub fn frame_views(
    cfg: &RenderConfig,
    p: &Prepared,
    analysis: &Analysis,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<BTreeMap<i64, Vec<usize>>, RenderError> {
    let povray = find_program(&cfg.povray).ok_or_else(|| RenderError::PovrayMissing {
        program: cfg.povray.clone(),
    })?;
    let o = &p.options;
    let scratch = scratch_dir()?;
    let s = scratch.path();
    let main = passes::write_variant(
        analysis,
        &Variant::Extents,
        &p.env.cwd,
        &o.library_paths,
        &s.join("extents"),
    )
    .map_err(|e| RenderError::Assemble(format!("cannot write a pass: {e}")))?;
    let worker = WorkerArgs {
        povray,
        cwd: p.env.cwd.clone(),
        user_args: o.args.clone(),
        threads: 1,
        animation: true,
    };
    let jobs = cfg.jobs.unwrap_or_else(cores).max(1);
    let mut next = 0;
    let mut id = || {
        next += 1;
        next - 1
    };
    let (tasks, specs): (Vec<Task>, Vec<Vec<String>>) =
        extents_tasks(&p.frames, jobs, &main, &mut id)
            .into_iter()
            .unzip();
    let by_id = tasks.iter().map(|t| t.id).zip(specs).collect();
    let mut texts: BTreeMap<usize, String> = BTreeMap::new();
    run_phase(
        cfg,
        jobs,
        p.frames.len(),
        Phase {
            name: "extents",
            tasks,
            notes: Vec::new(),
            build: pass_builder(&worker, by_id),
            validate: debug_stream_validator(),
        },
        s,
        on_event,
        &mut |task, dir, _| {
            let text = std::fs::read(dir.join(run::DEBUG_FILE)).unwrap_or_default();
            texts.insert(task.id, String::from_utf8_lossy(&text).into_owned());
            Ok(())
        },
    )?;
    let extents = parse_frame_extents(texts.values(), &p.frames)?;
    Ok(extents.into_iter().map(|(f, e)| (f, e.views)).collect())
}

/// A pass run is good when POV-Ray wrote its debug stream.
fn debug_stream_validator() -> run::Validator {
    Arc::new(|_: &Task, dir: &Path| {
        if dir.join(run::DEBUG_FILE).exists() {
            Ok(())
        } else {
            Err("no debug stream".into())
        }
    })
}

/// "1-3, 7".
fn list(frames: &[i64]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < frames.len() {
        let mut j = i;
        while j + 1 < frames.len() && frames[j + 1] == frames[j] + 1 {
            j += 1;
        }
        out.push(if i == j {
            frames[i].to_string()
        } else {
            format!("{}-{}", frames[i], frames[j])
        });
        i = j + 1;
    }
    out.join(", ")
}

/// Builds pass invocations: the worker's command line for the task, then the pass's arguments.
fn pass_builder(worker: &WorkerArgs, specs: BTreeMap<usize, Vec<String>>) -> run::pool::Builder {
    let worker = worker.clone();
    Arc::new(move |task: &Task, dir: &Path| {
        let mut inv = run::worker_invocation(&worker, task, dir);
        inv.args
            .extend(specs.get(&task.id).cloned().unwrap_or_default());
        inv
    })
}
