//! The incremental mode's planner, pure: its phases in order (the extents pass with the
//! reference frame, the probe levels until the hierarchy is done, the windows), each planned
//! from what the phases before it measured, which the driver hands back (the extents, the
//! probes' differences, the tasks' times). Never runs POV-Ray, writes a file nor reads an
//! image: the driver writes the scenes a phase names and runs its tasks.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

use super::PassError;
use super::cost::{CostModel, Took};
use super::incremental_tasks::{self, sample_args};
use super::marks::Marks;
use super::phases::{
    Animation, Assembly, Finish, OnFailure, Output, PhaseKind, PhaseSpec, PhaseTask, ProbeScene,
    Step,
};
use super::probes::{Leaf, Probe, ProbeHierarchy};
use super::supersampling::{self, Method1};
use super::{PlanNote, Task, list};
use crate::image::{Mask, Samples};
use crate::passes::Extents;
use crate::scene::Aabb;
use crate::scene::camera::light::Light;
use crate::scene::camera::{Projection, View};

/// What the incremental planner plans from.
#[derive(Debug, Clone)]
pub struct IncrementalInput {
    /// Its `jobs` are the probe levels' workers.
    pub animation: Animation,
    /// Probe levels halved whatever the cost model says (`--probe-levels`).
    pub probe_levels: usize,
    /// How the probes mark.
    pub marks: Marks,
    /// The image's width and height (the marks' size).
    pub size: (u32, u32),
    /// The scene's camera statements at the image's size, by statement id, or why one is not
    /// modelled (for `--marks boxes`; empty otherwise).
    pub cameras: BTreeMap<usize, Result<View, String>>,
    /// The static scene's main file, written before the first phase.
    pub static_main: PathBuf,
    /// The user's sampling method 1 settings where pipov may predict which pixels the
    /// reference supersamples (`supersampling`: method 1 with a positive threshold and gamma,
    /// no alpha channel, cameras that trace every pixel); None otherwise.
    pub supersampling: Option<Method1>,
    /// The scene's light statements at the image's size, by statement id, or why one is not
    /// modelled; Err: why the scene's lights are not (a light inside an object, say). For the
    /// shadow-volume model of the exact marks.
    pub lights: Result<BTreeMap<usize, Result<Light, String>>, String>,
    /// The dynamic object statements that cast no shadow (`no_shadow` among their own
    /// modifiers).
    pub no_shadow: BTreeSet<usize>,
}

/// Which samples the exact marks' probes trace (docs/INCREMENTAL.md, "Cheap probes, exact
/// under antialiasing").
#[derive(Debug, Clone)]
enum Sampling {
    /// What the strategy's own arguments say (`Marks::probe_args`): every sample the final
    /// render may trace for `exact` (threshold 0 with antialiasing), one per pixel for the
    /// approximations.
    Strategy,
    /// Pixel centres everywhere, and every sample where the reference can supersample, which
    /// two renders of the static scene predict (`supersampled`: once they are in).
    Predicted {
        method: Method1,
        supersampled: Option<Mask>,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stage {
    Extents,
    /// The extents are in; the paths the exact marks follow are decided before the first
    /// probe level, once the reference's statistics are in too.
    Paths,
    Probes,
    Done,
}

/// The most probes one POV-Ray run renders (one per frame).
const MAX_RUN: usize = 16;

/// The pixels of `mask` inside `windows`.
fn inside(mask: &Mask, windows: &[super::Window]) -> Mask {
    let mut m = Mask::new(mask.width, mask.height);
    for w in windows {
        for y in w.start_row - 1..w.end_row.min(mask.height) {
            for x in w.start_col - 1..w.end_col.min(mask.width) {
                if mask.get(x, y) {
                    m.set(x, y);
                }
            }
        }
    }
    m
}

/// The incremental mode as a state machine: [`next`](Self::next) plans a phase; the driver runs
/// it and hands back its times ([`took`](Self::took)) and, after the extents phase, the
/// extents ([`extents`](Self::extents)), after a probe level, the differences
/// ([`marked`](Self::marked)).
#[derive(Debug, Clone)]
pub struct IncrementalPlanner {
    input: IncrementalInput,
    /// The strategy that marks (`boxes` falls back to `silhouette` where the camera is not
    /// modelled).
    marks: Marks,
    stage: Stage,
    cost: CostModel,
    extents: Extents,
    /// Frames whose views are not the reference frame's: rendered completely.
    whole: Vec<i64>,
    notes: Vec<PlanNote>,
    probing: ProbeHierarchy,
    sampling: Sampling,
    /// The frames probe runs may use (a run of probes renders one per frame): the first
    /// frame with the reference's view, and how many consecutive frames from it share it.
    probe_frames: (i64, usize),
    /// Why the prediction of the supersampled pixels was given up, if it was.
    fallback: Option<String>,
    /// The current probe level's threshold-0 probes of the supersampled pixels, as nodes
    /// after the level's own: for each, the node it probes for and the pixels it covers.
    supersampled_nodes: Vec<(usize, Mask)>,
    /// The current phase's tasks, by what they hand back, in the order the cost model is fit.
    running: BTreeMap<Kind, Vec<Task>>,
    marked_pixels: u64,
    rendered_pixels: u64,
    /// Extents measured before this mode started (by `auto`'s estimate): its first phase
    /// renders the reference without an extents pass.
    known: Option<Extents>,
    /// The deepest trace level of each run of the reference (POV-Ray's statistics, "Max
    /// Level"; None where it printed none).
    traced: Vec<Option<u32>>,
    /// How the paths the exact marks follow were decided, for the next phase's notes.
    paths_note: Option<PlanNote>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Extents,
    Reference,
    Probe,
    /// The threshold-0 probes of the supersampled pixels: their time counts as the level's
    /// probes' time, their pixels do not (the cost model's probe cost is per pixel of a node's
    /// windows).
    ProbeExtra,
    /// Not fit to the cost model: the sample renders.
    Other,
}

/// What a probe level probes for one node: its boxes and windows, and how.
struct LevelProbe {
    node: usize,
    boxes: Vec<Aabb>,
    windows: Vec<super::Window>,
    every_sample: bool,
}

/// A probe level's scenes and tasks, and its tasks by kind for the cost model (the centres'
/// probes, the every-sample probes).
struct LevelTasks {
    scenes: Vec<ProbeScene>,
    tasks: Vec<PhaseTask>,
    probe_tasks: Vec<Task>,
    extra_tasks: Vec<Task>,
}

impl IncrementalPlanner {
    pub fn new(input: IncrementalInput) -> IncrementalPlanner {
        let a = &input.animation;
        let probing = ProbeHierarchy::new(Vec::new(), a.window, a.block_size, 0);
        let sampling = match (input.marks, a.antialias, input.supersampling) {
            (Marks::Exact, true, Some(method)) => Sampling::Predicted {
                method,
                supersampled: None,
            },
            _ => Sampling::Strategy,
        };
        IncrementalPlanner {
            sampling,
            fallback: None,
            probe_frames: (0, 1),
            supersampled_nodes: Vec::new(),
            marks: input.marks,
            input,
            stage: Stage::Extents,
            cost: CostModel::default(),
            extents: Extents::new(),
            whole: Vec::new(),
            notes: Vec::new(),
            probing,
            running: BTreeMap::new(),
            marked_pixels: 0,
            rendered_pixels: 0,
            known: None,
            traced: Vec::new(),
            paths_note: None,
        }
    }

    /// The incremental mode over `input`'s frames, whose extents (of these frames and perhaps
    /// others) and a cost model fit from the runs that measured them are known already.
    pub fn known(input: IncrementalInput, extents: Extents, cost: CostModel) -> Self {
        let extents = (extents.into_iter())
            .filter(|(f, _)| input.animation.frames.contains(f))
            .collect();
        IncrementalPlanner {
            cost,
            known: Some(extents),
            ..IncrementalPlanner::new(input)
        }
    }

    /// The next phase, its tasks numbered by `id`; an error when a dynamic object of a probed
    /// node is unbounded.
    pub fn next(&mut self, id: &mut dyn FnMut() -> usize) -> Result<Step, PassError> {
        match self.stage {
            Stage::Extents => self.extents_phase(id),
            Stage::Paths => {
                self.decide_paths();
                self.stage = Stage::Probes;
                self.next(id)
            }
            Stage::Probes if !self.probing.is_done() => self.probe_level(id).map(Step::Run),
            Stage::Probes => Ok(self.windows_phase(id)),
            Stage::Done => Ok(Step::Done),
        }
    }

    /// The first phase: the frames' extents (unless known already) with the reference frame's
    /// windows and, where supersampling is predicted, the static scene's samples.
    fn extents_phase(&mut self, id: &mut dyn FnMut() -> usize) -> Result<Step, PassError> {
        let tasks = self.first_tasks(id);
        let marks = self.marks;
        let notes = (marks.misses().into_iter())
            .map(|why| PlanNote::Approximate {
                marks,
                why: why.into(),
            })
            .collect();
        let jobs = self.input.animation.pass_jobs;
        // The phase after this one needs the extents, not this one's tasks.
        if let Some(extents) = self.known.take() {
            self.extents(extents)?;
        }
        Ok(Step::Run(PhaseSpec {
            kind: PhaseKind::Extents,
            jobs,
            tasks,
            scenes: Vec::new(),
            notes,
            nodes: 0,
            assembly: Assembly::None,
            finish: Finish::Keep,
            droppable: Vec::new(),
            on_failure: OnFailure::Propagate,
        }))
    }

    /// The first phase's tasks in hand-out order, each kind kept as running for the cost
    /// model.
    fn first_tasks(&mut self, id: &mut dyn FnMut() -> usize) -> Vec<PhaseTask> {
        let (i, static_main) = (&self.input.animation, &self.input.static_main);
        let first = i.frames[0];
        let extents = match self.known {
            Some(_) => Vec::new(),
            None => {
                let jobs = i.spread().pass_jobs;
                incremental_tasks::extents_tasks(&i.frames, jobs, &i.extents_main, id)
            }
        };
        let cores = i.spread().cores;
        let reference =
            incremental_tasks::reference_tasks(i.window, i.block_size, cores, first, id);
        let extents_ids: Vec<usize> = extents.iter().map(|e| e.task.id).collect();
        let args: BTreeMap<usize, Vec<String>> = extents
            .iter()
            .map(|e| (e.task.id, e.args.clone()))
            .collect();
        let samples: Vec<(Task, bool)> = match self.sampling {
            Sampling::Predicted { .. } => [true, false]
                .into_iter()
                .flat_map(|aa| {
                    incremental_tasks::reference_tasks(i.window, i.block_size, cores, first, id)
                        .into_iter()
                        .map(move |t| (t, aa))
                })
                .collect(),
            Sampling::Strategy => Vec::new(),
        };
        let sample_tasks = samples.iter().map(|(task, antialiased)| PhaseTask {
            task: task.clone(),
            output: Output::Samples {
                antialiased: *antialiased,
            },
            scene: None,
            args: sample_args(static_main, *antialiased),
        });
        let mut tasks: Vec<PhaseTask> = incremental_tasks::first_phase_order(&extents, &reference)
            .into_iter()
            .map(|task| match extents_ids.contains(&task.id) {
                true => PhaseTask {
                    args: args[&task.id].clone(),
                    task,
                    output: Output::Extents,
                    scene: None,
                },
                false => PhaseTask {
                    task,
                    output: Output::Reference,
                    scene: None,
                    args: vec![format!("+I{}", static_main.display())],
                },
            })
            .collect();
        // After the reference windows, before the extents runs.
        let at = tasks
            .iter()
            .position(|t| t.output == Output::Extents)
            .unwrap_or(tasks.len());
        tasks.splice(at..at, sample_tasks);
        self.running = BTreeMap::from([
            (Kind::Extents, extents.into_iter().map(|e| e.task).collect()),
            (Kind::Reference, reference),
            (Kind::Other, samples.into_iter().map(|(t, _)| t).collect()),
        ]);
        tasks
    }

    /// The last phase, once the probe hierarchy is done: the windows of every frame its leaves
    /// marked, composited onto the reference.
    fn windows_phase(&mut self, id: &mut dyn FnMut() -> usize) -> Step {
        let i = &self.input.animation;
        let probing = std::mem::replace(
            &mut self.probing,
            ProbeHierarchy::new(Vec::new(), i.window, i.block_size, 0),
        );
        let leaves = probing.into_leaves();
        let plan = incremental_tasks::window_tasks(
            &leaves,
            &i.frames,
            &self.whole,
            i.window,
            &self.cost,
            i.spread().pass_jobs,
            id,
        );
        self.marked_pixels = plan.marked_pixels;
        self.rendered_pixels = plan.rendered_pixels;
        self.stage = Stage::Done;
        let tasks = plan
            .tasks
            .into_iter()
            .map(|task| PhaseTask {
                task,
                output: Output::Frames,
                scene: None,
                args: Vec::new(),
            })
            .collect();
        Step::Run(PhaseSpec {
            kind: PhaseKind::Windows,
            jobs: i.pass_jobs,
            tasks,
            scenes: Vec::new(),
            notes: (self.paths_note.take().into_iter())
                .chain(std::mem::take(&mut self.notes))
                .collect(),
            nodes: 0,
            assembly: Assembly::OnReference {
                frames: i.frames.clone(),
            },
            finish: Finish::All,
            droppable: Vec::new(),
            on_failure: OnFailure::RollBackUnfinished,
        })
    }

    /// The current probe level: each node's dark and bright probe scenes (for the nodes that
    /// have boxes), and their windows.
    fn probe_level(&mut self, id: &mut dyn FnMut() -> usize) -> Result<PhaseSpec, PassError> {
        let depth = self.probing.depth();
        if let Sampling::Predicted {
            supersampled: None, ..
        } = self.sampling
        {
            // The sample renders never came: every sample is probed.
            self.sampling = Sampling::Strategy;
        }
        let nodes = self.probing.level().len();
        let probes = self.level_probes()?;
        // Probes of the same windows and arguments share POV-Ray runs, a probe per frame (the
        // start-up paid once): as many as the run of consecutive frames with the reference's
        // view allows.
        let (_, run_len) = self.probe_frames;
        let mut groups: Vec<Vec<(usize, Probe, Vec<Aabb>)>> = Vec::new();
        let mut group_of: Vec<(Vec<super::Window>, bool)> = Vec::new();
        for j in &probes {
            let key = (j.windows.clone(), j.every_sample);
            let k = match group_of.iter().position(|g| *g == key) {
                Some(k) if groups[k].len() + 2 <= run_len => k,
                _ => {
                    group_of.push(key);
                    groups.push(Vec::new());
                    groups.len() - 1
                }
            };
            for probe in Probe::BOTH {
                groups[k].push((j.node, probe, j.boxes.clone()));
            }
        }
        let LevelTasks {
            scenes,
            mut tasks,
            probe_tasks,
            extra_tasks,
        } = self.level_tasks(depth, groups, group_of, id);
        // Largest first; stable, so equal weights keep their order.
        tasks.sort_by_key(|t| std::cmp::Reverse(t.task.weight));
        self.running =
            BTreeMap::from([(Kind::Probe, probe_tasks), (Kind::ProbeExtra, extra_tasks)]);
        let mut notes = Vec::new();
        if depth == 0 {
            notes.extend(self.paths_note.take());
            notes.extend(self.model_note());
        }
        let nodes = nodes + self.supersampled_nodes.len();
        Ok(PhaseSpec {
            kind: PhaseKind::Probes,
            jobs: self.input.animation.jobs,
            tasks,
            scenes,
            notes,
            nodes,
            assembly: Assembly::None,
            finish: Finish::Keep,
            droppable: Vec::new(),
            on_failure: OnFailure::Propagate,
        })
    }

    /// What the current level probes: per node that has boxes, its boxes and windows; then,
    /// where pixels are predicted to be supersampled, their every-sample probes as more nodes
    /// (kept in `supersampled_nodes`). An error when a node's box is unbounded.
    fn level_probes(&mut self) -> Result<Vec<LevelProbe>, PassError> {
        let mut probes: Vec<LevelProbe> = Vec::new();
        for (ni, node) in self.probing.level().iter().enumerate() {
            let boxes: Vec<Aabb> = node
                .frames
                .iter()
                .flat_map(|f| self.extents[f].boxes.iter().map(|(_, b)| b.padded()))
                .collect();
            if boxes.iter().any(Aabb::is_unbounded) {
                return Err(PassError::Unbounded {
                    frames: list(&node.frames),
                });
            }
            if !boxes.is_empty() {
                probes.push(LevelProbe {
                    node: ni,
                    boxes,
                    windows: node.windows.clone(),
                    every_sample: false,
                });
            }
        }
        let a = &self.input.animation;
        let nodes = self.probing.level().len();
        self.supersampled_nodes = Vec::new();
        if let Sampling::Predicted {
            supersampled: Some(supersampled),
            ..
        } = &self.sampling
        {
            let mut extra = Vec::new();
            for j in &probes {
                let within = inside(supersampled, &j.windows);
                let windows = super::cover(&within.blocks(a.block_size), a.window);
                if windows.is_empty() {
                    continue;
                }
                extra.push(LevelProbe {
                    node: nodes + self.supersampled_nodes.len(),
                    boxes: j.boxes.clone(),
                    windows,
                    every_sample: true,
                });
                self.supersampled_nodes.push((j.node, within));
            }
            probes.extend(extra);
        }
        Ok(probes)
    }

    /// The level's probe scenes and their tasks, a scene per group of probes that share a
    /// POV-Ray run (`groups`, of the windows and kind of probe in `group_of`), numbered by
    /// `id`.
    fn level_tasks(
        &self,
        depth: usize,
        groups: Vec<Vec<(usize, Probe, Vec<Aabb>)>>,
        group_of: Vec<(Vec<super::Window>, bool)>,
        id: &mut dyn FnMut() -> usize,
    ) -> LevelTasks {
        let a = &self.input.animation;
        let centre_args = match self.sampling {
            Sampling::Predicted { .. } => vec!["+FN16".to_string(), "-A".to_string()],
            Sampling::Strategy => self.marks.probe_args(a.antialias, None),
        };
        let every_args = vec!["+FN16".to_string(), "Antialias_Threshold=0".to_string()];
        let (first, run_len) = self.probe_frames;
        let alone = self.marks.boxes_alone();
        let mut scenes = Vec::new();
        let mut tasks: Vec<PhaseTask> = Vec::new();
        let (mut probe_tasks, mut extra_tasks) = (Vec::new(), Vec::new());
        for (k, (group, (windows, every_sample))) in groups.into_iter().zip(group_of).enumerate() {
            let singles: Vec<Vec<(usize, Probe, Vec<Aabb>)>> = match group.len() {
                0 => continue,
                _ if run_len < 2 => group.into_iter().map(|e| vec![e]).collect(),
                _ => vec![group],
            };
            for (m, entries) in singles.into_iter().enumerate() {
                let scene = scenes.len();
                let n = entries.len();
                let (node, probe, boxes) = entries[0].clone();
                // A single probe's name ends in its probe (0 dark, 1 bright), a run's in `run`.
                let tail = match (n, probe) {
                    (1, Probe::Dark) => "0",
                    (1, Probe::Bright) => "1",
                    _ => "run",
                };
                scenes.push(ProbeScene {
                    name: format!(
                        "probe-{depth}-{k}-{m}{}-{tail}",
                        ["", "-every"][every_sample as usize]
                    ),
                    probe,
                    boxes,
                    alone: alone && !every_sample,
                    run: if n > 1 { entries } else { Vec::new() },
                    first,
                });
                for w in &windows {
                    let task = Task {
                        id: id(),
                        frames: Some(super::FrameRange {
                            first,
                            last: first + n as i64 - 1,
                        }),
                        window: (*w != a.window).then_some(*w),
                        // A probe per frame; every sample costs several times a centre.
                        weight: w.pixels() * n as u64 * if every_sample { 4 } else { 1 },
                    };
                    match every_sample {
                        true => extra_tasks.push(task.clone()),
                        false => probe_tasks.push(task.clone()),
                    }
                    tasks.push(PhaseTask {
                        task,
                        output: match n {
                            1 => Output::Probe { node, probe },
                            _ => Output::ProbeRun { scene },
                        },
                        scene: Some(scene),
                        args: match every_sample {
                            true => every_args.clone(),
                            false => centre_args.clone(),
                        },
                    });
                }
            }
        }
        LevelTasks {
            scenes,
            tasks,
            probe_tasks,
            extra_tasks,
        }
    }

    /// The current phase's times: fit to the cost model.
    pub fn took(&mut self, took: &BTreeMap<usize, Took>, startup: f64) {
        for (kind, tasks) in std::mem::take(&mut self.running) {
            match kind {
                Kind::Extents => self.cost.fit_extents(&tasks, took, startup),
                Kind::Reference => self.cost.fit_final(&tasks, took),
                Kind::Probe => self.cost.fit_probes(&tasks, took),
                Kind::ProbeExtra => self.cost.fit_probe_time(&tasks, took),
                Kind::Other => {}
            }
        }
    }

    /// The extents phase's extents, every frame's (an error when one is missing): the frames
    /// whose cameras and lights are not the reference frame's are rendered completely; the
    /// others are probed.
    pub fn extents(&mut self, extents: Extents) -> Result<(), PassError> {
        let a = &self.input.animation;
        if let Some(f) = a.frames.iter().find(|f| !extents.contains_key(f)) {
            return Err(PassError::NoExtents(*f));
        }
        let (inc, whole, note) =
            incremental_tasks::split_by_view(&a.frames, |f| extents[&f].views.clone());
        let (window, block) = (a.window, a.block_size);
        self.notes.extend(note);
        let run = inc.windows(2).take_while(|w| w[1] == w[0] + 1).count() + 1;
        self.probe_frames = (
            inc.first().copied().unwrap_or(a.frames[0]),
            run.min(MAX_RUN),
        );
        self.probing = match self.marks {
            Marks::Boxes => match self.box_leaves(&inc, &extents) {
                Ok(leaves) => ProbeHierarchy::finished(leaves, window, block),
                Err(why) => {
                    self.marks = Marks::Silhouette;
                    self.notes.push(PlanNote::Approximate {
                        marks: Marks::Silhouette,
                        why: format!(
                            "{} (`boxes` fell back to `silhouette`: {why})",
                            Marks::Silhouette.misses().unwrap_or_default()
                        ),
                    });
                    ProbeHierarchy::new(inc, window, block, self.input.probe_levels)
                }
            },
            _ => ProbeHierarchy::new(inc, window, block, self.input.probe_levels),
        };
        self.extents = extents;
        self.whole = whole;
        self.stage = Stage::Paths;
        Ok(())
    }

    /// `--marks boxes`: each frame's marks, the rectangles its boxes project to through its
    /// camera (the last camera statement it executed), dilated by a pixel; consecutive frames
    /// with the same windows share a leaf. Err: why a frame's camera is not modelled.
    fn box_leaves(&self, frames: &[i64], extents: &Extents) -> Result<Vec<Leaf>, String> {
        let marks = self.projected(frames, extents, false)?;
        Ok(self.leaves_of(marks))
    }

    /// Consecutive frames whose marks need the same windows share a leaf.
    fn leaves_of(&self, marks: Vec<(i64, Mask)>) -> Vec<Leaf> {
        let a = &self.input.animation;
        let mut leaves: Vec<Leaf> = Vec::new();
        for (f, marks) in marks {
            let windows = super::cover(&marks.blocks(a.block_size), a.window);
            match leaves.last_mut() {
                Some(leaf) if leaf.windows == windows => {
                    leaf.frames.push(f);
                    leaf.marks.union_with(&marks);
                }
                _ => leaves.push(Leaf {
                    frames: vec![f],
                    marks,
                    windows,
                }),
            }
        }
        leaves
    }

    /// Each frame's pixels that can see its boxes (through its camera, the last camera
    /// statement it executed) and, with `shadows`, their shadow volumes for each light the
    /// frame executed that casts shadows, dilated by a pixel. Err: why a frame's camera or
    /// one of its lights is not modelled.
    fn projected(
        &self,
        frames: &[i64],
        extents: &Extents,
        shadows: bool,
    ) -> Result<Vec<(i64, Mask)>, String> {
        let (w, h) = self.input.size;
        let lights = match (&self.input.lights, shadows) {
            (Ok(lights), true) => Some(lights),
            (Err(why), true) => return Err(why.clone()),
            (_, false) => None,
        };
        let mut out = Vec::new();
        for f in frames {
            let e = &extents[f];
            let view = (e.views.iter().rev())
                .find_map(|id| self.input.cameras.get(id))
                .ok_or_else(|| "no camera statement (POV-Ray's default camera)".to_string())?
                .as_ref()
                .map_err(String::clone)?;
            let mut casting: Vec<&Light> = Vec::new();
            for l in (e.views.iter()).filter_map(|id| lights.and_then(|ls| ls.get(id))) {
                let l = l.as_ref().map_err(String::clone)?;
                if !l.shadowless {
                    casting.push(l);
                }
            }
            let mut marks = Mask::new(w, h);
            let mut set = |x: std::ops::Range<u32>, y: u32| {
                for xx in x {
                    marks.set(xx, y);
                }
            };
            for (statement, b) in &e.boxes {
                let b = b.padded();
                match view.project(&b, w, h) {
                    Projection::Outside => {}
                    Projection::Everywhere => (0..h).for_each(|y| set(0..w, y)),
                    Projection::Rect {
                        start_col,
                        end_col,
                        start_row,
                        end_row,
                    } => (start_row - 1..end_row.min(h))
                        .for_each(|y| set(start_col - 1..end_col.min(w), y)),
                }
                if self.input.no_shadow.contains(statement) {
                    continue;
                }
                for l in &casting {
                    match view.shadow_rows(&b, &l.points, w, h) {
                        None => (0..h).for_each(|y| set(0..w, y)),
                        Some(rows) => {
                            for (y, x0, x1) in rows.into_iter().filter(|r| r.0 < h) {
                                set(x0..(x1 + 1).min(w), y);
                            }
                        }
                    }
                }
            }
            out.push((*f, marks.dilate(1)));
        }
        Ok(out)
    }

    /// The deepest trace level of a run of the reference (None: its statistics did not say).
    pub fn reference_traced(&mut self, level: Option<u32>) {
        self.traced.push(level);
    }

    /// Which paths the exact marks follow (docs/INCREMENTAL.md, "The shadow-volume model"):
    /// where no sample of the reference spawned a reflected, refracted or transmitted ray, a
    /// dynamic object changes only the pixels whose camera rays meet its box or its shadow
    /// volume for a light that casts shadows, and those bound the probes (the root is probed
    /// there only) or, where probing that region would cost more than it could save, are the
    /// marks themselves.
    fn decide_paths(&mut self) {
        if !self.marks.is_exact() || self.probing.is_done() {
            return;
        }
        let frames = self.probing.level()[0].frames.clone();
        let deepest = self.traced.iter().copied().collect::<Option<Vec<u32>>>();
        let why_not = match deepest.as_ref().and_then(|d| d.iter().max()) {
            _ if self.traced.is_empty() => Some("the reference's statistics are not in".into()),
            None => Some("POV-Ray printed no statistics for the reference (-GS?)".into()),
            Some(1) => None,
            Some(n) => Some(format!(
                "the static scene reflects, refracts or transmits light (trace level {n})"
            )),
        };
        let projected = match why_not {
            Some(why) => Err(why),
            None => self.projected(&frames, &self.extents, true),
        };
        let marks = match projected {
            Ok(m) => m,
            Err(why) => {
                self.paths_note = Some(PlanNote::Paths {
                    why: format!("every path is probed: {why}"),
                });
                return;
            }
        };
        let a = &self.input.animation;
        let mut union = Mask::new(self.input.size.0, self.input.size.1);
        let mut sum = 0u64;
        for (_, m) in &marks {
            union.union_with(m);
            sum += (super::cover(&m.blocks(a.block_size), a.window).iter())
                .map(super::Window::pixels)
                .sum::<u64>();
        }
        let windows = super::cover(&union.blocks(a.block_size), a.window);
        let area: u64 = windows.iter().map(super::Window::pixels).sum();
        let share = |px: u64| 100.0 * px as f64 / a.window.pixels().max(1) as f64;
        let per_frame = share(sum) / frames.len().max(1) as f64;
        // Probing the region (two probes of it) pays when rendering what it would leave out
        // costs more: half of the marked pixels saved, a probe pixel as dear as a final one.
        let probe = sum as f64 * 0.5 > 2.0 * area as f64;
        let why = format!(
            "no static surface reflects, refracts or transmits (the reference traced no ray \
             beyond the first hit), so a moving object changes only the pixels that see it or \
             its shadow volumes: {:.1}% of the image per frame, {:.1}% in all; {}",
            per_frame,
            share(area),
            match probe {
                true => "probing only there",
                false => "marking them without probes",
            }
        );
        self.paths_note = Some(PlanNote::Paths { why });
        match probe {
            true => self.probing.restrict_root(windows),
            false => {
                let leaves = self.leaves_of(marks);
                self.probing = ProbeHierarchy::finished(leaves, a.window, a.block_size);
            }
        }
    }

    /// The marking strategy.
    pub fn marks(&self) -> Marks {
        self.marks
    }

    /// The frames it renders.
    pub fn frames(&self) -> &[i64] {
        &self.input.animation.frames
    }

    /// The render window.
    pub fn window(&self) -> super::Window {
        self.input.animation.window
    }

    /// A probe level's differences, one per node in order (none marked for a node without
    /// boxes); after the root's, the supersampled pixels' if that level probed them.
    pub fn marked(&mut self, mut differences: Vec<Mask>) {
        let extra = std::mem::take(&mut self.supersampled_nodes);
        let theirs = differences.split_off(differences.len() - extra.len());
        for ((node, within), mut difference) in extra.into_iter().zip(theirs) {
            // Where the reference supersamples, what every sample marks (a superset of what
            // the centre marks there).
            difference.intersect_with(&within);
            differences[node].union_with(&difference);
        }
        self.probing.marked(differences, &mut self.cost);
    }

    /// The static scene's samples without (`centres`) and with antialiasing (`finals`): the
    /// pixels the reference can supersample, predicted; where the prediction fails (a pixel it
    /// says is not supersampled differs from its centre) or the renders cannot be read, every
    /// sample is probed, with a note.
    pub fn samples(&mut self, centres: &Samples, finals: &Samples) {
        let Sampling::Predicted {
            method,
            supersampled,
            ..
        } = &mut self.sampling
        else {
            return;
        };
        let window = self.input.animation.window;
        let why = match supersampling::supersampled(centres, finals, window, method) {
            Ok(s) => match supersampling::contradiction(centres, finals, window, &s) {
                None => {
                    *supersampled = Some(s);
                    return;
                }
                Some((x, y)) => format!(
                    "pixel ({}, {}) of the reference is supersampled where pipov's model of \
                     sampling method 1 says it is not",
                    x + 1,
                    y + 1
                ),
            },
            Err(e) => format!("the renders for the prediction: {e}"),
        };
        self.sampling = Sampling::Strategy;
        self.fallback = Some(why);
    }

    /// Which samples the exact marks' probes trace in this scene, and why, for the progress
    /// output and the report (None for an approximate strategy).
    fn model_note(&self) -> Option<PlanNote> {
        if !self.marks.is_exact() {
            return None;
        }
        let a = &self.input.animation;
        let why = match (&self.sampling, &self.fallback) {
            (
                Sampling::Predicted {
                    supersampled: Some(s),
                    method,
                    ..
                },
                _,
            ) => format!(
                "probing pixel centres, and every sample of the {:.1}% of the pixels that the \
                 reference can supersample (sampling method 1, threshold {})",
                100.0 * s.count() as f64 / a.window.pixels().max(1) as f64,
                (method.threshold * 1e6).round() / 1e6
            ),
            _ if !a.antialias => "probing pixel centres (no antialiasing)".to_string(),
            (_, Some(why)) => format!("probing every sample (threshold 0): {why}"),
            (_, None) => match self.input.supersampling {
                None => "probing every sample (threshold 0): pipov predicts supersampling only \
                         for sampling method 1 with a positive threshold and gamma, no alpha \
                         channel and perspective or orthographic cameras"
                    .to_string(),
                Some(_) => "probing every sample (threshold 0)".to_string(),
            },
        };
        Some(PlanNote::Probes { why })
    }

    /// The windows phase's pixels: marked and rendered, over all frames.
    pub fn pixels(&self) -> (u64, u64) {
        (self.marked_pixels, self.rendered_pixels)
    }
}

#[cfg(test)]
mod tests;
