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
use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::assemble::{self, Assembler};
use super::phase::{DropQueued, Phase, Took, run_phase};
use super::{
    Job, POVRAY_STARTUP, RenderConfig, RenderError, RenderEvent, RenderSummary, cores,
    povray_program, scratch_dir,
};
use crate::image::{self, Mask};
use crate::options::FileType;
use crate::passes::{self, Aabb, Extents, Variant};
use crate::plan::{self, FrameRange, Task, TaskIds, Window};
use crate::run::{Expect, ImageFile, WorkOutput, WorkTask, WorkerArgs};
use crate::scene::analysis::{Analysis, Kind};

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
pub fn eligibility(p: &Job) -> Result<Arc<Analysis>, String> {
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
    let a = p.scene.analysis(&p.overrides);
    // An include the reach probe proved never runs in any frame adds nothing.
    if let Some(what) = a.unfollowed.iter().find(|u| !p.never_runs(u)) {
        return Err(format!(
            "the analysis cannot follow the whole scene: {what}"
        ));
    }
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

/// Each succeeded task's [`Took`]: its share of the cores is its wall time, counted at
/// `cores / running` for the stretches when more tasks than cores ran at once.
pub(super) fn core_seconds(
    spans: &[(usize, f64, f64, bool)],
    cores: usize,
) -> BTreeMap<usize, Took> {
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
        out.insert(
            task,
            Took {
                wall: end - start,
                core: total,
            },
        );
    }
    out
}

/// Render incrementally; `analysis` from [`eligibility`].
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
    let povray = povray_program(cfg)?;
    let o = &p.options;
    let scratch = scratch_dir()?;
    let s = scratch.path();
    let io = |e: std::io::Error| RenderError::Assemble(format!("cannot write a pass: {e}"));
    let static_main =
        passes::write_variant(&p.scene, analysis, &Variant::Static, &s.join("static"))
            .map_err(io)?;
    let extents_main =
        passes::write_variant(&p.scene, analysis, &Variant::Extents, &s.join("extents"))
            .map_err(io)?;
    let worker = WorkerArgs {
        povray,
        cwd: p.env.cwd.clone(),
        user_args: o.args.clone(),
        animation: true,
    };
    let window = Window {
        start_row: o.window.start_row,
        end_row: o.window.end_row,
        start_col: o.window.start_col,
        end_col: o.window.end_col,
    };
    let first = frames[0];
    let mut id = || ids.next_id();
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

    // Phase 1: extents of every dynamic object in every frame, and the reference frame, at
    // once.
    // POV-Ray idles between the frames of a run and at start-up: the latency-bound passes run
    // more processes than cores, unless the user chose how many.
    let window_jobs = cfg
        .jobs
        .unwrap_or_else(|| jobs.max(WINDOW_JOBS_PER_CORE * cores()));
    let (mut tasks, mut specs): (Vec<Task>, Vec<Vec<String>>) =
        extents_tasks(frames, window_jobs, &extents_main, &mut id)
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
    let mut reference_parts: Vec<(ImageFile, Window)> = Vec::new();
    let extents_ids: Vec<usize> = tasks[..n_extents].iter().map(|t| t.id).collect();
    let mut extents_by_task: BTreeMap<usize, String> = BTreeMap::new();
    let mut cost = CostModel::default();
    let t0 = Instant::now();
    let took =
        run_phase(
            cfg,
            window_jobs,
            frames.len(),
            Phase {
                name: "extents",
                tasks: pass_work(order.iter().map(|&i| tasks[i].clone()), &by_id, |t| {
                    match extents_ids.contains(&t.id) {
                        true => Expect::DebugStream,
                        false => Expect::OneImage,
                    }
                }),
                notes: Vec::new(),
                worker: worker.clone(),
                drop_queued: None,
            },
            s,
            on_event,
            &mut |task, mut output, _| {
                if extents_ids.contains(&task.id) {
                    extents_by_task.insert(task.id, output.debug);
                } else if reference_ids.contains(&task.id) {
                    let img = only_image(&mut output)?;
                    reference_parts.push((img, task.window.expect("reference windows")));
                }
                Ok(())
            },
            None,
        )?;
    for t in &tasks {
        let Some(took) = took.get(&t.id) else {
            continue;
        };
        if extents_ids.contains(&t.id) {
            let startup = POVRAY_STARTUP.as_secs_f64();
            cost.frame_wall
                .add((took.wall - startup).max(0.0), t.weight);
        } else {
            cost.final_px.add(took.core, t.weight);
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
    let mut reference = decode(&first_part.0).map_err(err)?;
    for (file, w) in rest {
        let part = decode(file).map_err(err)?;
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
                let main = write_probe(p, analysis, &boxes, template, &dir).map_err(io)?;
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
        let mut images: BTreeMap<(usize, usize), Vec<(Window, ImageFile)>> = BTreeMap::new();
        let took = run_phase(
            cfg,
            jobs,
            frames.len(),
            Phase {
                name: "probes",
                tasks: pass_work(probe_tasks, &probe_specs, |_| Expect::OneImage),
                notes: Vec::new(),
                worker: worker.clone(),
                drop_queued: None,
            },
            s,
            on_event,
            &mut |task, mut output, _| {
                let img = only_image(&mut output)?;
                images
                    .entry(probe_of_task[&task.id])
                    .or_default()
                    .push((task.window.unwrap_or(window), img));
                Ok(())
            },
            None,
        )?;
        for t in &probe_tasks_weights {
            if let Some(took) = took.get(&t.0) {
                cost.probe_px.add(took.core, t.1);
            }
        }
        let mut next = Vec::new();
        for (ni, node) in level.into_iter().enumerate() {
            // Marks: where the dark and the bright probe differ, dilated by one pixel.
            let mut marks = Mask::new(o.width, o.height);
            if let (Some(dark), Some(bright)) = (images.get(&(ni, 0)), images.get(&(ni, 1))) {
                let by_window = |v: &Vec<(Window, ImageFile)>| -> BTreeMap<(u32, u32), ImageFile> {
                    v.iter()
                        .map(|(w, f)| ((w.start_row, w.start_col), f.clone()))
                        .collect()
                };
                let (dark, bright) = (by_window(dark), by_window(bright));
                for (key, d) in &dark {
                    let b = bright.get(key).ok_or_else(|| {
                        RenderError::Assemble("a bright probe window is missing".into())
                    })?;
                    let d = decode(d).map_err(err)?;
                    let b = decode(b).map_err(err)?;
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
            if forced || cost.split_pays(node.frames.len(), area) {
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
    let covers: Vec<(&Vec<i64>, Vec<Window>)> = leaves
        .iter()
        .map(|(seg, marks)| (seg, plan::cover(&marks.blocks(o.render_block_size), window)))
        .collect();
    // The frames of a leaf share their marks: one POV-Ray run renders a window in a run of
    // them (`+SFn +EFm`), paying start-up once. Each frame of a run costs POV-Ray's idle time
    // between frames besides the tracing; runs are cut so that none holds more than a share
    // of the estimated work that keeps every worker busy to the end.
    let per_px = cost.final_px.per_unit().unwrap_or(0.0);
    let per_frame = cost.frame_wall.per_unit().unwrap_or(0.0);
    let estimate = |frames: usize, px: u64| frames as f64 * (per_frame + px as f64 * per_px);
    let total: f64 = covers
        .iter()
        .map(|(seg, rects)| {
            rects
                .iter()
                .map(|r| estimate(seg.len(), r.pixels()))
                .sum::<f64>()
        })
        .sum::<f64>()
        + estimate(frames_full.len(), window.pixels());
    let share = total / (2 * window_jobs) as f64;
    // The estimated time of each task, to start the longest first.
    let mut order_by: Vec<f64> = Vec::new();
    for ((seg, marks), (_, rects)) in leaves.iter().zip(&covers) {
        let n = seg.len() as u64;
        stats.marked_pixels += marks.count() * n;
        for r in rects {
            stats.rendered_pixels += r.pixels() * n;
            for run in contiguous(seg, frames).into_iter().flat_map(|c| {
                let parts = if share > 0.0 {
                    (estimate(c.len(), r.pixels()) / share).ceil() as usize
                } else {
                    1
                };
                split_evenly(c, parts)
            }) {
                window_tasks.push(Task {
                    id: id(),
                    frames: Some(FrameRange {
                        first: run[0],
                        last: run[run.len() - 1],
                    }),
                    window: Some(*r),
                    weight: r.pixels() * run.len() as u64,
                });
                order_by.push(estimate(run.len(), r.pixels()));
            }
        }
    }
    for &f in &frames_full {
        window_tasks.push(Task {
            id: id(),
            frames: Some(FrameRange { first: f, last: f }),
            window: None,
            weight: window.pixels(),
        });
        order_by.push(estimate(1, window.pixels()));
    }
    let mut order: Vec<usize> = (0..window_tasks.len()).collect();
    order.sort_by(|&a, &b| order_by[b].total_cmp(&order_by[a]));
    let window_tasks: Vec<Task> = order.iter().map(|&i| window_tasks[i].clone()).collect();
    let mut assembler = Assembler::new(p, frames, &window_tasks);
    let debug: BTreeMap<i64, String> = extents.iter().map(|(f, e)| (*f, e.debug.clone())).collect();
    assembler.set_base(reference, &debug, on_event)?;
    let t0 = Instant::now();
    let result = run_phase(
        cfg,
        window_jobs,
        frames.len(),
        Phase {
            name: "windows",
            tasks: frame_work(p, window_tasks),
            notes,
            worker,
            drop_queued: None,
        },
        s,
        on_event,
        &mut |task, output, ev| assembler.task_done(task, output, ev),
        None,
    );
    stats
        .phase_seconds
        .insert("windows".into(), t0.elapsed().as_secs_f64());
    if let Err(e) = result {
        // Interrupted: every frame written stays, as in complete mode. A failure: the frames
        // before the first one not written stay, as stock keeps those before its failure.
        if !matches!(e, RenderError::Interrupted) {
            assembler.roll_back_unfinished(on_event);
        }
        return Err(e);
    }
    let frames_written = assembler.finish()?;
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

/// Write into `dir` a probe of the static scene with a box from `template` (dark or bright)
/// for each of `boxes`; returns its main file.
fn write_probe(
    p: &Job,
    analysis: &Analysis,
    boxes: &[Aabb],
    template: &str,
    dir: &Path,
) -> std::io::Result<PathBuf> {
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
    /// Extents runs: wall seconds per frame beyond start-up (parse, and POV-Ray's idle time
    /// between the frames of a run; the image is 1x1).
    frame_wall: Rate,
    /// Reference windows: core seconds per pixel of a final render.
    final_px: Rate,
    /// Probe windows: core seconds per pixel of a probe.
    probe_px: Rate,
    /// Each split's marked area over its parent's.
    ratios: Vec<f64>,
}

/// Window runs at once per core: each frame of a run idles between frames (measured: ~0.27 s
/// per frame on a 1x1 image), which other runs fill.
const WINDOW_JOBS_PER_CORE: usize = 4;

/// Until a split was seen: a child's marked area over its parent's.
const PRIOR_RATIO: f64 = 0.75;

impl CostModel {
    /// Does probing the two halves of a node (`frames` frames, windows of `area` pixels
    /// marked) save more final rendering than the four probes cost? Each half is expected to
    /// mark the fraction of the area seen in earlier splits. (Start-up is idle time, hidden
    /// by running more processes than cores.)
    fn split_pays(&self, frames: usize, area: u64) -> bool {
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
        let cost = 4.0 * area as f64 * probe;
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
    p: &Job,
    analysis: &Analysis,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<BTreeMap<i64, Vec<usize>>, RenderError> {
    let povray = povray_program(cfg)?;
    let o = &p.options;
    let scratch = scratch_dir()?;
    let s = scratch.path();
    let main = passes::write_variant(&p.scene, analysis, &Variant::Extents, &s.join("extents"))
        .map_err(|e| RenderError::Assemble(format!("cannot write a pass: {e}")))?;
    let worker = WorkerArgs {
        povray,
        cwd: p.env.cwd.clone(),
        user_args: o.args.clone(),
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
            tasks: pass_work(tasks, &by_id, |_| Expect::DebugStream),
            notes: Vec::new(),
            worker,
            drop_queued: None,
        },
        s,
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

/// `seg` cut where it skips a frame of `frames` (a run of a POV-Ray process renders every frame
/// from its first to its last).
fn contiguous<'a>(seg: &'a [i64], frames: &[i64]) -> Vec<&'a [i64]> {
    let pos = |f: &i64| frames.iter().position(|g| g == f);
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=seg.len() {
        let breaks = i == seg.len() || pos(&seg[i]) != pos(&seg[i - 1]).map(|p| p + 1);
        if breaks {
            out.push(&seg[start..i]);
            start = i;
        }
    }
    out
}

/// `items` cut into `parts` consecutive runs of nearly equal length.
pub(super) fn split_evenly<T>(items: &[T], parts: usize) -> Vec<&[T]> {
    let parts = parts.clamp(1, items.len().max(1));
    let mut out = Vec::with_capacity(parts);
    let mut start = 0;
    for k in 0..parts {
        let end = (items.len() * (k + 1)) / parts;
        if end > start {
            out.push(&items[start..end]);
        }
        start = end;
    }
    out
}

/// "1-3, 7".
pub(super) fn list(frames: &[i64]) -> String {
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

/// Frame tasks: each must hand back its frames' images.
fn frame_work(p: &Job, tasks: Vec<Task>) -> Vec<WorkTask> {
    tasks
        .into_iter()
        .map(|t| {
            let expect = assemble::expect(p, &t);
            WorkTask::frames(t, expect)
        })
        .collect()
}

/// The one image a pass handed back.
fn only_image(output: &mut WorkOutput) -> Result<ImageFile, RenderError> {
    match output.images.len() {
        1 => Ok(output.images.remove(0)),
        n => Err(RenderError::PassOutput {
            what: "a pass",
            why: format!("expected exactly one image, found {n}"),
        }),
    }
}

/// Decode an image a worker handed back.
fn decode(file: &ImageFile) -> Result<image::FrameImage, image::ImageError> {
    image::FrameImage::from_bytes(&file.bytes, Path::new(&file.name))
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

/// Animations shorter than this are rendered completely by `auto` without estimating: with
/// antialiasing, the reference and the two whole-image probes (each ~4 final frames: every
/// pixel supersampled) cannot be paid back by fewer frames.
pub const AUTO_MIN_FRAMES_AA: usize = 40;
/// The same without antialiasing (a probe costs about a final frame).
pub const AUTO_MIN_FRAMES: usize = 10;
/// Incremental rendering is chosen when its estimate is below this fraction of complete's. The
/// estimate leaves out every run's start-up, the phases' tails and the cover's excess over the
/// marked blocks; measured, incremental rendering took 1.2-1.3 times its estimate (balls:
/// estimated 86%, took 100-103% of complete; bounce: 52%, took about 70%).
const AUTO_MARGIN: f64 = 0.7;
/// Within a band, marked blocks still cost more than the band's average (they hold the moving
/// objects, their shadows and reflections).
const MARKED_COST: f64 = 1.25;
/// Row bands of the first frames, timed separately.
const ESTIMATE_BANDS: u32 = 8;

/// Why `auto` renders `frames` frames of this scene completely without estimating, if it does
/// (`analyze` says the same).
pub fn auto_declines(p: &Job, frames: usize) -> Option<String> {
    let o = &p.options;
    let min = if o.antialias.enabled {
        AUTO_MIN_FRAMES_AA
    } else {
        AUTO_MIN_FRAMES
    };
    if frames < min {
        return Some(format!(
            "{frames} frames are too few to pay for the reference and the probes (at least {min})"
        ));
    }
    let w = &o.window;
    let pixels = u64::from(w.end_row + 1 - w.start_row) * u64::from(w.end_col + 1 - w.start_col);
    if pixels != u64::from(o.width) * u64::from(o.height) {
        return Some("a partial image is not estimated".into());
    }
    None
}

/// `window` cut into about `n` bands of whole block rows.
fn row_bands(window: Window, block: u32, n: u32) -> Vec<Window> {
    let block = block.max(1);
    let first = (window.start_row - 1) / block;
    let last = (window.end_row - 1) / block;
    let per = (last - first + 1).div_ceil(n.max(1)).max(1);
    let mut out = Vec::new();
    let mut b = first;
    while b <= last {
        let e = (b + per - 1).min(last);
        out.push(Window {
            start_row: (b * block + 1).max(window.start_row),
            end_row: ((e + 1) * block).min(window.end_row),
            ..window
        });
        b = e + 1;
    }
    out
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
    let window = Window {
        start_row: o.window.start_row,
        end_row: o.window.end_row,
        start_col: o.window.start_col,
        end_col: o.window.end_col,
    };
    let povray = povray_program(cfg)?;
    let scratch = scratch_dir()?;
    let s = scratch.path();
    let io = |e: std::io::Error| RenderError::Assemble(format!("cannot write a pass: {e}"));
    let extents_main =
        passes::write_variant(&p.scene, analysis, &Variant::Extents, &s.join("extents"))
            .map_err(io)?;
    let worker = WorkerArgs {
        povray,
        cwd: p.env.cwd.clone(),
        user_args: o.args.clone(),
        animation: true,
    };
    let pass_jobs = cfg
        .jobs
        .unwrap_or_else(|| jobs.max(WINDOW_JOBS_PER_CORE * cores()));
    let mut id = || ids.next_id();
    // Phase 1: the extents pass (POV-Ray mostly idles in it), and the first frames.
    let early = cores().min(frames.len());
    let mut specs: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    let mut tasks = Vec::new();
    for (t, spec) in extents_tasks(&frames[early..], pass_jobs, &extents_main, &mut id) {
        specs.insert(t.id, spec);
        tasks.push(t);
    }
    // The first frames in row bands, so that POV-Ray's CPU times tell where the image is
    // expensive (marked areas are mostly the expensive ones).
    let bands = row_bands(window, o.render_block_size, ESTIMATE_BANDS);
    let frame_tasks: Vec<Task> = frames[..early]
        .iter()
        .flat_map(|&f| bands.iter().map(move |b| (f, *b)))
        .map(|(f, b)| Task {
            id: id(),
            frames: Some(FrameRange { first: f, last: f }),
            window: Some(b),
            weight: b.pixels(),
        })
        .collect();
    // The extents runs first, each on a worker of its own: they mostly idle (POV-Ray waits
    // ~0.27 s between frames), and the bands fill the cores meanwhile on two workers per core.
    // (Sharing the workers, the extents runs would hold them all at the start or leave the
    // cores idle at the end of the phase.)
    let mut order = tasks.clone();
    order.extend(frame_tasks.iter().cloned());
    let first_jobs = cfg.jobs.unwrap_or(tasks.len() + 2 * cores());

    // The other frames, as complete rendering would render them: they keep the cores busy while
    // the probes run and, when complete rendering wins, they are all that is left to do.
    let rest_plan = plan::plan_complete(&plan::PlanInput {
        frames: frames[early..].to_vec(),
        window,
        block_size: o.render_block_size,
        workers: jobs.min(cores()),
        split: Ok(()),
        in_order: super::in_order_reason(p),
    });
    let rest_tasks: Vec<Task> = rest_plan
        .tasks
        .iter()
        .map(|t| Task { id: id(), ..*t })
        .collect();
    let mut assembler_tasks = frame_tasks.clone();
    assembler_tasks.extend(rest_tasks.iter().cloned());
    let mut assembler = Assembler::new(p, frames, &assembler_tasks);
    // A phase of pass tasks (`specs`) and frame tasks, in `tasks`' order.
    let phase = |specs: &BTreeMap<usize, Vec<String>>, tasks: Vec<Task>| -> Phase {
        let tasks = pass_work(tasks, specs, |t| match specs.contains_key(&t.id) {
            true => Expect::DebugStreamOrOneImage,
            false => assemble::expect(p, t),
        });
        Phase {
            name: "estimate",
            tasks,
            notes: Vec::new(),
            worker: worker.clone(),
            drop_queued: None,
        }
    };
    let mut times = FrameTimes::default();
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
                times.frame_done(task, &output);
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
            match e {
                // The frames written before the interrupt stay.
                RenderError::Interrupted => Err(RenderError::Interrupted),
                // The complete path renders every frame again and reproduces stock's behaviour
                // (parse errors...).
                e => {
                    assembler.roll_back_from(i64::MIN, on_event);
                    Ok(complete(format!("the estimate failed: {e}")))
                }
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
    if boxes.iter().any(Aabb::is_unbounded) {
        assembler.roll_back_from(i64::MIN, on_event);
        return Ok(complete("a dynamic object is unbounded".into()));
    }

    // Phase 2: dark and bright probes of every remaining frame's boxes at a quarter of the
    // resolution, then the other frames. When the probes are in, the estimate is made; if
    // incremental rendering wins, the frames not yet started are dropped and left to it.
    let (lw, lh) = (o.width.div_ceil(4).max(1), o.height.div_ceil(4).max(1));
    let mut probe_args = vec!["+FN16".to_string(), format!("+W{lw}"), format!("+H{lh}")];
    if o.antialias.enabled {
        probe_args.push("Antialias_Threshold=0".into());
    }
    let mut specs = BTreeMap::new();
    let mut probe_ids = Vec::new();
    let mut probe_tasks = Vec::new();
    for (k, template) in [passes::templates::DOB_DARK, passes::templates::DOB_BRIGHT]
        .iter()
        .enumerate()
    {
        let dir = s.join(format!("estimate-{k}"));
        let main = write_probe(p, analysis, &boxes, template, &dir).map_err(io)?;
        let t = Task {
            id: id(),
            frames: Some(FrameRange {
                first: frames[0],
                last: frames[0],
            }),
            window: None,
            weight: u64::from(lw) * u64::from(lh),
        };
        let mut spec = vec![format!("+I{}", main.display())];
        spec.extend(probe_args.iter().cloned());
        specs.insert(t.id, spec);
        probe_ids.push(t.id);
        probe_tasks.push(t);
    }
    let mut order: Vec<Task> = probe_tasks;
    order.extend(rest_tasks.iter().cloned());
    let mut probes: BTreeMap<usize, ImageFile> = BTreeMap::new();
    let mut probe_cpu = Rate::default();
    let mut choice: Option<Result<(bool, String), String>> = None;
    let stop = Rc::new(Cell::new(false));
    let rest_ids: Vec<usize> = rest_tasks.iter().map(|t| t.id).collect();
    let mut phase2 = phase(&specs, order);
    phase2.drop_queued = Some(DropQueued {
        when: stop.clone(),
        which: Box::new(move |t| rest_ids.contains(&t.id)),
    });
    let cost = EstimateInput {
        window,
        block: o.render_block_size,
        low: (lw, lh),
        bands: &bands,
    };
    let result = run_phase(
        cfg,
        pass_jobs,
        frames.len(),
        phase2,
        s,
        on_event,
        &mut |task, mut output, ev| {
            if probe_ids.contains(&task.id) {
                if let Some(cpu) = output.cpu_seconds() {
                    probe_cpu.add(cpu, task.weight);
                }
                probes.insert(task.id, only_image(&mut output)?);
                if probes.len() == probe_ids.len() {
                    let left = assembler.frames_left(&frames[early..]);
                    let err = |e: image::ImageError| RenderError::Assemble(e.to_string());
                    let dark = decode(&probes[&probe_ids[0]]).map_err(err)?;
                    let bright = decode(&probes[&probe_ids[1]]).map_err(err)?;
                    let c = cost.estimate(&dark, &bright, &times, probe_cpu, left)?;
                    let (mode, note) = match &c {
                        Ok((true, why)) => {
                            stop.set(true);
                            (
                                super::Mode::Incremental,
                                plan::PlanNote::Auto { why: why.clone() },
                            )
                        }
                        Ok((false, why)) | Err(why) => (
                            super::Mode::Complete,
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
                times.frame_done(task, &output);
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
        Some(Ok((incremental, why))) => AutoChoice {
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

/// POV-Ray's CPU times of the frames rendered while estimating.
#[derive(Debug, Default)]
struct FrameTimes {
    /// Per pixel.
    frame: Rate,
    /// Per row band (by first row), over the banded frames.
    band: BTreeMap<u32, f64>,
}

impl FrameTimes {
    fn frame_done(&mut self, task: &Task, output: &WorkOutput) {
        if let Some(cpu) = output.cpu_seconds() {
            self.frame.add(cpu, task.weight);
            if let Some(w) = task.window {
                *self.band.entry(w.start_row).or_default() += cpu;
            }
        }
    }
}

/// What `auto`'s estimate needs besides the measurements.
struct EstimateInput<'a> {
    window: Window,
    block: u32,
    /// The probes' resolution.
    low: (u32, u32),
    bands: &'a [Window],
}

impl EstimateInput<'_> {
    /// From the low-resolution probes and the times so far: whether incremental rendering of
    /// the `left` frames pays, and why (Err: no estimate can be made).
    fn estimate(
        &self,
        dark: &image::FrameImage,
        bright: &image::FrameImage,
        times: &FrameTimes,
        probe_cpu: Rate,
        left: usize,
    ) -> Result<Result<(bool, String), String>, RenderError> {
        let err = |e: image::ImageError| RenderError::Assemble(e.to_string());
        let (lw, lh) = self.low;
        let (width, height) = (
            self.window.end_col - self.window.start_col + 1,
            self.window.end_row - self.window.start_row + 1,
        );
        let low = Mask::from_difference(dark, bright).map_err(err)?.dilate(1);
        // The low-resolution marks, scaled up to whole render blocks.
        let mut marks = Mask::new(width, height);
        for y in 0..height {
            for x in 0..width {
                if low.get((x / 4).min(lw - 1), (y / 4).min(lh - 1)) {
                    marks.set(x, y);
                }
            }
        }
        let rects = plan::cover(&marks.blocks(self.block), self.window);
        let covered: u64 = rects.iter().map(Window::pixels).sum();
        let m = covered as f64 / self.window.pixels() as f64;
        // The marked share of the cost: per band, its marked area times its CPU time.
        let band_total: f64 = times.band.values().sum();
        let m_cost = if band_total > 0.0 {
            self.bands
                .iter()
                .map(|b| {
                    let inside: u64 = rects
                        .iter()
                        .map(|r| {
                            let rows = (r.end_row.min(b.end_row) + 1)
                                .saturating_sub(r.start_row.max(b.start_row));
                            u64::from(rows) * u64::from(r.end_col + 1 - r.start_col)
                        })
                        .sum();
                    times.band.get(&b.start_row).copied().unwrap_or(0.0) * inside as f64
                        / b.pixels() as f64
                })
                .sum::<f64>()
                / band_total
        } else {
            m
        };
        let (Some(fin), Some(probe)) = (
            times.frame.per_unit().filter(|&f| f > 0.0),
            (probe_cpu.units > 0).then(|| probe_cpu.seconds / probe_cpu.units as f64),
        ) else {
            return Ok(Err(
                "POV-Ray reported no CPU times (statistics off, or frames too cheap to time)"
                    .into(),
            ));
        };
        let q = probe / fin;
        let left = left.max(1) as f64;
        let incremental_cost = 1.0 + 2.0 * q + left * (m_cost * MARKED_COST).min(1.0);
        let incremental = incremental_cost < AUTO_MARGIN * left;
        Ok(Ok((
            incremental,
            format!(
                "estimated at {:.0}% of complete rendering's time (blocks marked: {:.0}% of the \
                 image, {:.0}% of its cost; a probe costs {q:.1} frames; incremental below {:.0}%)",
                100.0 * incremental_cost / left,
                100.0 * m,
                100.0 * m_cost,
                100.0 * AUTO_MARGIN
            ),
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn window(rows: u32, cols: u32) -> Window {
        Window {
            start_row: 1,
            end_row: rows,
            start_col: 1,
            end_col: cols,
        }
    }

    #[test]
    fn bands_are_whole_block_rows_covering_the_window_once() {
        let bands = row_bands(window(150, 40), 32, 8);
        // 5 block rows, one per band.
        let rows: Vec<(u32, u32)> = bands.iter().map(|b| (b.start_row, b.end_row)).collect();
        assert_eq!(rows, [(1, 32), (33, 64), (65, 96), (97, 128), (129, 150)]);
        let bands = row_bands(window(576, 768), 32, 8);
        assert_eq!(bands.len(), 6, "18 block rows in bands of 3");
        assert!(bands.windows(2).all(|p| p[1].start_row == p[0].end_row + 1));
        assert_eq!(bands.last().unwrap().end_row, 576);
    }

    #[test]
    fn runs_split_evenly_and_at_gaps() {
        let frames = [1, 2, 3, 4, 5, 6, 7];
        assert_eq!(split_evenly(&frames, 3), [&[1, 2][..], &[3, 4], &[5, 6, 7]]);
        assert_eq!(split_evenly(&frames, 10).len(), 7);
        assert_eq!(split_evenly(&frames, 0), [&frames[..]]);
        // Frames 3 and 4 are rendered completely elsewhere: a run may not span them.
        let seg = [1, 2, 5, 6];
        assert_eq!(contiguous(&seg, &frames), [&[1, 2][..], &[5, 6]]);
        assert_eq!(contiguous(&frames, &frames), [&frames[..]]);
    }

    #[test]
    fn core_seconds_share_the_cores_between_running_tasks() {
        // Two cores; tasks 1 and 2 alone for 2 s, then 4 tasks at once for 2 s.
        let spans = [
            (1, 0.0, 4.0, true),
            (2, 0.0, 4.0, true),
            (3, 2.0, 4.0, true),
            (4, 2.0, 4.0, false),
        ];
        let took = core_seconds(&spans, 2);
        assert!((took[&1].core - 3.0).abs() < 1e-9, "{:?}", took[&1]);
        assert!((took[&1].wall - 4.0).abs() < 1e-9);
        assert!((took[&3].core - 1.0).abs() < 1e-9);
        assert!(!took.contains_key(&4), "failed attempts are not measured");
    }

    #[test]
    fn halving_pays_only_when_the_saving_beats_four_probes() {
        let mut cost = CostModel::default();
        assert!(!cost.split_pays(50, 1000), "nothing measured yet");
        cost.final_px.add(1.0, 1000);
        cost.probe_px.add(4.0, 1000);
        // 50 frames x (1 - 0.75) = 12.5 frame-areas saved < 16 of probes.
        assert!(!cost.split_pays(50, 1000));
        // With children seen to mark a quarter of their parent: 37.5 > 16.
        cost.ratios.push(0.25);
        assert!(cost.split_pays(50, 1000));
        assert!(!cost.split_pays(1, 1000), "one frame cannot be halved");
        assert!(!cost.split_pays(50, 0), "nothing marked");
    }
}
