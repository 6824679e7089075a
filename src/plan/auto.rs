//! `--mode auto`'s estimate, pure: the tasks of its two phases (the extents pass beside the
//! first frames in row bands; low-resolution probes beside the other frames as complete
//! rendering renders them), and the choice from what they measured: the probes' difference
//! and POV-Ray's CPU times of the bands and the probes (docs/INCREMENTAL.md, "`--mode auto`").
//! Takes measurements as plain values; never runs POV-Ray nor reads an image.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::PassError;
use super::cost::{CostModel, Rate, Took};
use super::incremental_tasks::sample_args;
use super::incremental_tasks::{PassTask, extents_tasks};
use super::marks::Marks;
use super::phases::{
    Animation, Announce, Assembly, Finish, OnFailure, Output, PhaseKind, PhaseSpec, PhaseTask,
    ProbeScene,
};
use super::probes::Probe;
use super::supersampling::{self, Method1};
use super::{FrameRange, PlanInput, PlanNote, Task, Window, cover, plan_complete};
use crate::image::{Mask, Samples};
use crate::passes::Extents;
use crate::scene::Aabb;

/// Incremental rendering is chosen when its estimate is below this fraction of complete's. The
/// estimate leaves out every run's start-up, the phases' tails and the cover's excess over the
/// marked blocks, and counts the every-sample probes over the blocks predicted at low
/// resolution (more than at full resolution: bounce 54% against 41%) and the frames of the
/// runs ([`RUNS_PER_FRAME`]). Measured with the cheap probes of `plan::probes`, incremental
/// rendering took 0.96-1.2 times that estimate (bounce, 24 frames: estimated 64%, took 77% of
/// complete; balls: 89%, took 91%; the shadows: 49%, took 47%; bounce-small, 160x120: 75%,
/// took 85%), so what is chosen below 80% runs at most at ~0.96 of complete's time.
pub const AUTO_MARGIN: f64 = 0.8;
/// The frames of POV-Ray runs that each frame left to the incremental mode costs besides its
/// tracing, counted in frames of a complete render's run (which pays one): the probes of the
/// centres and of every sample, dark and bright, and the windows, less what their runs share
/// (a run of many probe frames, windows merged). Fit on the small scenes where it decides: a
/// frame of a run ([`CostModel::run_frame_cpu`]) costs 0.29 of a frame's tracing at 160x120 in
/// `scenes/shadows/shadows-small.ini` (incremental 1.05x complete; without this term the
/// estimate said 70%) and 0.10 in `scenes/bounce/bounce-small.ini` (0.85x); 0.01-0.02 at full
/// size.
pub const RUNS_PER_FRAME: f64 = 2.5;
/// Within a band, marked blocks still cost more than the band's average (they hold the moving
/// objects, their shadows and reflections).
pub const MARKED_COST: f64 = 1.25;
/// Row bands of the first frames, timed separately.
pub const ESTIMATE_BANDS: u32 = 8;
/// The estimate's probes render at this fraction of the resolution, each way.
pub const LOW_SCALE: u32 = 4;

/// `window` cut into about `n` bands of whole block rows.
pub fn row_bands(window: Window, block: u32, n: u32) -> Vec<Window> {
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

/// The resolution of the estimate's probes for an image of `width` x `height`.
pub fn low_resolution(width: u32, height: u32) -> (u32, u32) {
    (
        width.div_ceil(LOW_SCALE).max(1),
        height.div_ceil(LOW_SCALE).max(1),
    )
}

/// What the estimate's plan needs to know besides the [`Animation`] (whose window is the whole
/// image: `auto` does not estimate a partial one, and whose `jobs` are complete rendering's
/// workers), already decided by the caller.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct AutoInput {
    /// Whether complete rendering must render the frames in order, and why.
    pub in_order: Option<String>,
    /// The image's width and height (the probes render at a quarter of them).
    pub size: (u32, u32),
    /// The user's `--jobs`, if given.
    pub user_jobs: Option<usize>,
}

/// Where the incremental mode predicts the supersampled pixels (`exact` marks under sampling
/// method 1), the estimate renders the static scene at its resolution without and with
/// antialiasing and predicts them there too, to count what the every-sample probes will cost.
#[derive(Debug, Clone, PartialEq)]
pub struct LowSamples {
    pub method: Method1,
    /// The static scene's main file.
    pub static_main: PathBuf,
}

/// What the estimate measured of the static scene at low resolution ([`LowSamples`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LowSampled {
    /// CPU seconds per pixel of the render without antialiasing (a probe of the centres).
    pub centre_cpu: Rate,
    /// The pixels predicted to be supersampled, at low resolution (None: the prediction
    /// failed, and every pixel counts).
    pub supersampled: Option<Mask>,
}

/// The estimate's first phase and the frames after it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct EstimatePlan {
    /// How many of the first frames are rendered in bands (one per core).
    pub early: usize,
    /// The row bands of those frames.
    pub bands: Vec<Window>,
    /// The extents pass over the other frames.
    pub extents: Vec<PassTask>,
    /// The first frames, band by band: real output, written as usual.
    pub band_tasks: Vec<Task>,
    /// The other frames as complete rendering would render them: they keep the cores busy
    /// while the probes run and, when complete rendering wins, they are all that is left.
    pub rest: Vec<Task>,
}

impl EstimatePlan {
    /// A failure of either phase puts back every frame the estimate wrote and leaves them to
    /// complete rendering, which reproduces stock's behaviour (parse errors...); an interrupt
    /// keeps them.
    pub const ON_FAILURE: OnFailure = OnFailure::FallBackToComplete;

    /// Number the tasks in this order: the extents runs, the bands, the other frames.
    pub fn new(
        input: &Animation,
        in_order: &Option<String>,
        id: &mut dyn FnMut() -> usize,
    ) -> EstimatePlan {
        let extents_main = &input.extents_main;
        let early = input.cores.min(input.frames.len());
        let spread = input.spread();
        let extents = extents_tasks(&input.frames[early..], spread.pass_jobs, extents_main, id);
        // The first frames in row bands, so that POV-Ray's CPU times tell where the image is
        // expensive (marked areas are mostly the expensive ones).
        let bands = row_bands(input.window, input.block_size, ESTIMATE_BANDS);
        let band_tasks: Vec<Task> = input.frames[..early]
            .iter()
            .flat_map(|&f| bands.iter().map(move |b| (f, *b)))
            .map(|(f, b)| Task {
                id: id(),
                frames: Some(FrameRange { first: f, last: f }),
                window: Some(b),
                weight: b.pixels(),
            })
            .collect();
        let rest_plan = plan_complete(&PlanInput {
            frames: input.frames[early..].to_vec(),
            window: input.window,
            block_size: input.block_size,
            workers: spread.jobs.min(spread.cores),
            split: Ok(()),
            in_order: in_order.clone(),
        });
        let rest = rest_plan
            .tasks
            .iter()
            .map(|t| Task { id: id(), ..*t })
            .collect();
        EstimatePlan {
            early,
            bands,
            extents,
            band_tasks,
            rest,
        }
    }

    /// The first phase in hand-out order: the extents runs first, then the bands.
    pub fn first_phase(&self) -> Vec<Task> {
        let extents = self.extents.iter().map(|p| p.task.clone());
        extents.chain(self.band_tasks.iter().cloned()).collect()
    }

    /// The first phase's workers: each extents run on a worker of its own (they mostly idle:
    /// POV-Ray waits ~0.27 s between frames), and the bands fill the cores meanwhile on two
    /// workers per core. (Sharing the workers, the extents runs would hold them all at the
    /// start or leave the cores idle at the end of the phase.) `user`: the user's `--jobs`.
    pub fn first_jobs(&self, user: Option<usize>, cores: usize) -> usize {
        user.unwrap_or(self.extents.len() + 2 * cores)
    }

    /// The tasks whose frames are written: the bands and the other frames.
    pub fn frame_tasks(&self) -> Vec<Task> {
        let mut tasks = self.band_tasks.clone();
        tasks.extend(self.rest.iter().cloned());
        tasks
    }
}

/// The estimate's dark and bright probes (in that order), of every remaining frame's boxes at
/// `low` resolution, numbered at `frame`.
pub fn estimate_probe_tasks(
    frame: i64,
    low: (u32, u32),
    id: &mut dyn FnMut() -> usize,
) -> Vec<Task> {
    (0..2)
        .map(|_| Task {
            id: id(),
            frames: Some(FrameRange {
                first: frame,
                last: frame,
            }),
            window: None,
            weight: u64::from(low.0) * u64::from(low.1),
        })
        .collect()
}

/// `auto`'s decisions over its two phases, from what each measured: the first phase
/// ([`EstimatePlan::first_phase`]); once its extents are in ([`extents`](Self::extents)), the
/// probes ahead of the other frames, whose CPU times ([`frame_done`](Self::frame_done),
/// [`probe_done`](Self::probe_done)) and difference make the choice
/// ([`choose`](Self::choose)) mid-phase; then, from the frames written
/// ([`written`](Self::written)), the incremental mode over the frames left, or complete
/// rendering.
#[derive(Debug, Clone)]
pub struct AutoPlanner {
    plan: EstimatePlan,
    estimate: Estimate,
    frames: Vec<i64>,
    low: (u32, u32),
    antialias: bool,
    first_jobs: usize,
    pass_jobs: usize,
    /// Complete rendering's workers: the second phase's, whose frames are rendered as
    /// complete rendering renders them.
    frame_jobs: usize,
    low_samples: Option<LowSamples>,
    low_sampled: LowSampled,
    times: FrameTimes,
    probe_cpu: Rate,
    stage: AutoStage,
    choice: Option<Result<Choice, String>>,
    written: Vec<i64>,
    /// The first phase's extents, and the cost model fit from its extents runs: the incremental
    /// mode starts from them ([`Known`]) instead of running the extents pass again.
    extents: Option<Extents>,
    cost: CostModel,
}

/// What the estimate measured that the incremental mode goes on with.
#[derive(Debug, Clone, PartialEq)]
pub struct Known {
    /// Every frame's extents after the first phase's frames.
    pub extents: Extents,
    /// Fit from the estimate's extents runs.
    pub cost: CostModel,
}

#[derive(Debug, Clone, PartialEq)]
enum AutoStage {
    First,
    /// The first phase is planned; its extents are awaited.
    Extents,
    /// The boxes of the frames after the first phase (None: one is unbounded).
    Probes(Option<Vec<Aabb>>),
    /// The probes are planned; the choice and the frames written are awaited.
    Choosing,
    Over,
}

/// What `auto` does next.
#[derive(Debug, Clone, PartialEq)]
pub enum AutoNext {
    Run(PhaseSpec),
    /// Render the frames not written completely; `note`: why, unless already announced.
    Complete {
        note: Option<String>,
    },
    /// Render `frames` (those not written) incrementally, from what the estimate measured.
    Incremental {
        frames: Vec<i64>,
        known: Option<Known>,
    },
}

impl AutoPlanner {
    /// The plan of the first phase, numbered by `id` ([`EstimatePlan::new`]).
    pub fn new(
        animation: &Animation,
        input: &AutoInput,
        low_samples: Option<LowSamples>,
        id: &mut dyn FnMut() -> usize,
    ) -> AutoPlanner {
        let plan = EstimatePlan::new(animation, &input.in_order, id);
        let estimate = Estimate {
            window: animation.window,
            block: animation.block_size,
            bands: plan.bands.clone(),
        };
        AutoPlanner {
            first_jobs: plan.first_jobs(input.user_jobs, animation.cores),
            plan,
            estimate,
            frames: animation.frames.clone(),
            low: low_resolution(input.size.0, input.size.1),
            antialias: animation.antialias,
            pass_jobs: animation.pass_jobs,
            frame_jobs: animation.jobs,
            low_samples,
            low_sampled: LowSampled::default(),
            times: FrameTimes::default(),
            probe_cpu: Rate::default(),
            stage: AutoStage::First,
            choice: None,
            written: Vec::new(),
            extents: None,
            cost: CostModel::default(),
        }
    }

    pub fn plan(&self) -> &EstimatePlan {
        &self.plan
    }

    /// The next phase or what follows the estimate; the probes are numbered by `id`.
    pub fn next(&mut self, id: &mut dyn FnMut() -> usize) -> AutoNext {
        match std::mem::replace(&mut self.stage, AutoStage::Over) {
            AutoStage::First => {
                self.stage = AutoStage::Extents;
                AutoNext::Run(self.first_phase())
            }
            AutoStage::Probes(None) => AutoNext::Complete {
                note: Some("auto: a dynamic object is unbounded".into()),
            },
            AutoStage::Probes(Some(boxes)) => {
                self.stage = AutoStage::Choosing;
                AutoNext::Run(self.probe_phase(boxes, id))
            }
            AutoStage::Choosing => match &self.choice {
                Some(Ok(Choice {
                    incremental: true, ..
                })) => AutoNext::Incremental {
                    frames: (self.frames.iter())
                        .filter(|f| !self.written.contains(f))
                        .copied()
                        .collect(),
                    known: self.extents.take().map(|extents| Known {
                        extents,
                        cost: self.cost.clone(),
                    }),
                },
                Some(_) => AutoNext::Complete { note: None },
                None => AutoNext::Complete {
                    note: Some("auto: the estimate's probes are missing".into()),
                },
            },
            AutoStage::Extents | AutoStage::Over => AutoNext::Complete {
                note: Some("auto: the estimate's extents are missing".into()),
            },
        }
    }

    /// The first phase: the extents runs, then the first frames' bands, into an assembler of
    /// every frame that the probe phase goes on with.
    fn first_phase(&self) -> PhaseSpec {
        let args: BTreeMap<usize, Vec<String>> = (self.plan.extents.iter())
            .map(|e| (e.task.id, e.args.clone()))
            .collect();
        let tasks = (self.plan.first_phase().into_iter())
            .map(|task| PhaseTask {
                output: match args.contains_key(&task.id) {
                    true => Output::Extents,
                    false => Output::Frames,
                },
                args: args.get(&task.id).cloned().unwrap_or_default(),
                task,
                scene: None,
            })
            .collect();
        PhaseSpec {
            kind: PhaseKind::Estimate,
            jobs: self.first_jobs,
            tasks,
            scenes: Vec::new(),
            notes: Vec::new(),
            nodes: 0,
            assembly: Assembly::New {
                frames: self.frames.clone(),
                tasks: self.plan.frame_tasks(),
            },
            finish: Finish::Keep,
            droppable: Vec::new(),
            on_failure: EstimatePlan::ON_FAILURE,
        }
    }

    /// The second phase: the dark and bright probes of `boxes` at low resolution, then the
    /// other frames, which are dropped from the queue if incremental rendering is chosen.
    fn probe_phase(&self, boxes: Vec<Aabb>, id: &mut dyn FnMut() -> usize) -> PhaseSpec {
        let first = self.frames.first().copied().unwrap_or_default();
        let probes = estimate_probe_tasks(first, self.low, id);
        // The estimate measures the exact probes, the default strategy.
        let args = Marks::Exact.probe_args(self.antialias, Some(self.low));
        let scenes = (Probe::BOTH.into_iter().enumerate())
            .map(|(k, probe)| ProbeScene {
                name: format!("estimate-{k}"),
                probe,
                boxes: boxes.clone(),
                alone: false,
                run: Vec::new(),
                first: 0,
            })
            .collect();
        let mut tasks: Vec<PhaseTask> = (probes.into_iter().zip(Probe::BOTH).enumerate())
            .map(|(k, (task, probe))| PhaseTask {
                task,
                output: Output::Estimate { probe },
                scene: Some(k),
                args: args.clone(),
            })
            .collect();
        if let Some(low) = &self.low_samples {
            for antialiased in [false, true] {
                let mut args = sample_args(&low.static_main, antialiased);
                args.extend([format!("+W{}", self.low.0), format!("+H{}", self.low.1)]);
                tasks.push(PhaseTask {
                    task: Task {
                        id: id(),
                        frames: Some(FrameRange { first, last: first }),
                        window: None,
                        weight: u64::from(self.low.0) * u64::from(self.low.1),
                    },
                    output: Output::EstimateSamples { antialiased },
                    scene: None,
                    args,
                });
            }
        }
        tasks.extend(self.plan.rest.iter().map(|task| PhaseTask {
            task: task.clone(),
            output: Output::Frames,
            scene: None,
            args: Vec::new(),
        }));
        PhaseSpec {
            kind: PhaseKind::Estimate,
            // As many as complete rendering runs: two probes at a sixteenth of the pixels are
            // over soon, and more processes per core than complete rendering's cost CPU time
            // (measured on the demo: 8 on 2 cores took 24% more CPU time than 6).
            jobs: self.frame_jobs,
            tasks,
            scenes,
            notes: Vec::new(),
            nodes: 0,
            assembly: Assembly::Same,
            finish: Finish::Done,
            droppable: self.plan.rest.iter().map(|t| t.id).collect(),
            on_failure: EstimatePlan::ON_FAILURE,
        }
    }

    /// The first phase's extents, of the frames after it (an error when one is missing): the
    /// boxes the probes take, those of the frames whose views are the first such frame's.
    pub fn extents(&mut self, extents: Extents) -> Result<(), PassError> {
        let rest = &self.frames[self.plan.early..];
        if let Some(f) = rest.iter().find(|f| !extents.contains_key(f)) {
            return Err(PassError::NoExtents(*f));
        }
        let boxes: Vec<Aabb> = rest
            .iter()
            .filter(|f| extents[f].views == extents[&rest[0]].views)
            .flat_map(|f| extents[f].boxes.iter().map(|(_, b)| b.padded()))
            .collect();
        let bounded = !boxes.iter().any(Aabb::is_unbounded);
        self.stage = AutoStage::Probes(bounded.then_some(boxes));
        self.extents = Some(extents);
        Ok(())
    }

    /// A phase's times: those of the first phase's extents runs fit the cost model the
    /// incremental mode starts from (`startup`: a run's start-up, seconds).
    pub fn took(&mut self, took: &BTreeMap<usize, Took>, startup: f64) {
        let tasks: Vec<Task> = self.plan.extents.iter().map(|e| e.task.clone()).collect();
        self.cost.fit_extents(&tasks, took, startup);
    }

    /// A frame task (a band, or one of the other frames) done, with the CPU seconds POV-Ray
    /// reported for it.
    pub fn frame_done(&mut self, task: &Task, cpu: Option<f64>) {
        self.times.frame_done(task, cpu);
    }

    /// A probe done, with the CPU seconds POV-Ray reported for it.
    pub fn probe_done(&mut self, task: &Task, cpu: Option<f64>) {
        if let Some(cpu) = cpu {
            self.probe_cpu.add(cpu, task.weight);
        }
    }

    /// One of the low-resolution renders of the static scene done, with its CPU seconds.
    pub fn sample_done(&mut self, task: &Task, cpu: Option<f64>, antialiased: bool) {
        if let (false, Some(cpu)) = (antialiased, cpu) {
            self.low_sampled.centre_cpu.add(cpu, task.weight);
        }
    }

    /// The low-resolution renders of the static scene without and with antialiasing: where
    /// the reference would be supersampled at that resolution.
    pub fn samples(&mut self, centres: &Samples, finals: &Samples) {
        let Some(low) = &self.low_samples else { return };
        let window = Window {
            start_row: 1,
            end_row: self.low.1,
            start_col: 1,
            end_col: self.low.0,
        };
        self.low_sampled.supersampled =
            supersampling::supersampled(centres, finals, window, &low.method).ok();
    }

    /// Both probes are in (`difference`: where they differ); `left` counts the given frames not
    /// yet written: the choice ([`Estimate::choose`], from the times handed back so far), to
    /// announce.
    pub fn choose(&mut self, difference: &Mask, left: &dyn Fn(&[i64]) -> usize) -> Announce {
        // The frames complete rendering's workers are rendering now are stopped if the
        // incremental mode is chosen ([`Announce::drop`]), and left to it.
        let left = left(&self.frames[self.plan.early..]).max(1);
        let sampled = self.low_samples.is_some().then_some(&self.low_sampled);
        let run_frame = self.cost.run_frame_cpu();
        let choice = (self.estimate).choose(
            difference,
            &self.times,
            self.probe_cpu,
            left,
            sampled,
            run_frame,
        );
        let announce = match &choice {
            Ok(Choice {
                incremental: true,
                why,
            }) => Announce {
                incremental: true,
                note: PlanNote::Auto { why: why.clone() },
                jobs: self.pass_jobs,
                drop: true,
            },
            Ok(Choice { why, .. }) | Err(why) => Announce {
                incremental: false,
                note: PlanNote::NotIncremental {
                    why: format!("auto: {why}"),
                },
                jobs: self.frame_jobs,
                drop: false,
            },
        };
        self.choice = Some(choice);
        announce
    }

    /// The frames the estimate wrote.
    pub fn written(&mut self, frames: Vec<i64>) {
        self.written = frames;
    }
}

/// POV-Ray's CPU times of the frames rendered while estimating.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FrameTimes {
    /// Per pixel.
    pub frame: Rate,
    /// Per row band (by first row), over the banded frames.
    pub band: BTreeMap<u32, f64>,
}

impl FrameTimes {
    /// A frame task done, with the CPU seconds POV-Ray reported for it (None: none).
    pub fn frame_done(&mut self, task: &Task, cpu: Option<f64>) {
        if let Some(cpu) = cpu {
            self.frame.add(cpu, task.weight);
            if let Some(w) = task.window {
                *self.band.entry(w.start_row).or_default() += cpu;
            }
        }
    }
}

/// What `auto` chose, and why.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Choice {
    pub incremental: bool,
    /// The estimate behind the choice.
    pub why: String,
}

/// What `auto`'s estimate needs besides the measurements.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Estimate {
    pub window: Window,
    pub block: u32,
    /// The bands timed in the first phase.
    pub bands: Vec<Window>,
}

impl Estimate {
    /// From the low-resolution probes' difference (`low`: the pixels where the dark and the
    /// bright probe differ) and the times so far: whether incremental rendering of the `left`
    /// frames pays, and why (Err: no estimate can be made, and why).
    ///
    /// `sampled`: where the incremental mode will predict the supersampled pixels, what the
    /// estimate measured of them; its probes then cost a probe of the centres over the image and
    /// a threshold-0 probe over the blocks that can be supersampled, each dark and bright, after
    /// the reference and the two sample renders (docs/INCREMENTAL.md, "`--mode auto`").
    /// `run_frame`: the CPU seconds a frame of a POV-Ray run costs besides its pixels, which
    /// each frame pays in [`RUNS_PER_FRAME`] runs (None: not measured, counted as nothing).
    pub fn choose(
        &self,
        low: &Mask,
        times: &FrameTimes,
        probe_cpu: Rate,
        left: usize,
        sampled: Option<&LowSampled>,
        run_frame: Option<f64>,
    ) -> Result<Choice, String> {
        let rects = self.block_cover(&low.dilate(1));
        let m = self.share(&rects);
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
            return Err(
                "POV-Ray reported no CPU times (statistics off, or frames too cheap to time)"
                    .into(),
            );
        };
        let q = probe / fin;
        let left = left.max(1) as f64;
        let centre = (sampled.and_then(|s| s.centre_cpu.per_unit())).map(|c| c / fin);
        let (fixed, probes) = match (sampled, centre) {
            (Some(s), Some(c)) => {
                let sigma =
                    (s.supersampled.as_ref()).map_or(1.0, |ss| self.share(&self.block_cover(ss)));
                (
                    2.0 + c + 2.0 * (c + q * sigma),
                    format!(
                        "a probe of the centres costs {c:.2} frames, one of every sample {q:.1}, \
                         over the {:.0}% of the image that can be supersampled",
                        100.0 * sigma
                    ),
                )
            }
            _ => (1.0 + 2.0 * q, format!("a probe costs {q:.1} frames")),
        };
        // A frame of a run, in frames (a frame's tracing costs `fin` per pixel): complete
        // rendering pays one a frame, the incremental mode RUNS_PER_FRAME.
        let run = run_frame.map_or(0.0, |r| r / (fin * self.window.pixels() as f64));
        let incremental_cost =
            fixed + left * ((m_cost * MARKED_COST).min(1.0) + RUNS_PER_FRAME * run);
        let complete_cost = left * (1.0 + run);
        let incremental = incremental_cost < AUTO_MARGIN * complete_cost;
        Ok(Choice {
            incremental,
            why: format!(
                "estimated at {:.0}% of complete rendering's time (blocks marked: {:.0}% of the \
                 image, {:.0}% of its cost; {probes}; a frame of a run costs {run:.2} frames; \
                 incremental below {:.0}%)",
                100.0 * incremental_cost / complete_cost,
                100.0 * m,
                100.0 * m_cost,
                100.0 * AUTO_MARGIN
            ),
        })
    }

    /// The share of the window that `rects` (disjoint) cover.
    fn share(&self, rects: &[Window]) -> f64 {
        rects.iter().map(Window::pixels).sum::<u64>() as f64 / self.window.pixels() as f64
    }

    /// The rectangles covering the render blocks that `low`, a low-resolution mask of the
    /// window, touches once scaled up.
    fn block_cover(&self, low: &Mask) -> Vec<Window> {
        let (lw, lh) = (low.width, low.height);
        let (width, height) = (
            self.window.end_col - self.window.start_col + 1,
            self.window.end_row - self.window.start_row + 1,
        );
        let mut marks = Mask::new(width, height);
        for y in 0..height {
            for x in 0..width {
                if low.get((x / LOW_SCALE).min(lw - 1), (y / LOW_SCALE).min(lh - 1)) {
                    marks.set(x, y);
                }
            }
        }
        cover(&marks.blocks(self.block), self.window)
    }
}

#[cfg(test)]
mod tests;
