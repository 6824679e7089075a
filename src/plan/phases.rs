//! An animation's phases as data, and the one planner that names them: `auto`'s estimate and
//! then the incremental mode over the frames left, or the incremental mode alone
//! ([`Planner`]). The driver (`render::incremental::render_planned`) runs each phase it is
//! given over the one phase loop and hands back what the phase measured; the planner never
//! runs POV-Ray, writes a file nor reads an image.

use std::collections::BTreeMap;
use std::path::PathBuf;

use super::PassError;
use super::auto::{AutoInput, AutoNext, AutoPlanner, LowSamples};
use super::cost::Took;
use super::incremental_planner::{IncrementalInput, IncrementalPlanner};
use super::marks::Marks;
use super::probes::Probe;
use super::{PlanNote, Task, Window};
use crate::image::{Mask, Samples};
use crate::passes::Extents;
use crate::scene::Aabb;

/// What every planner of an animation's phases plans from, decided by the caller.
#[derive(Debug, Clone)]
pub struct Animation {
    /// The frames to render, in order.
    pub frames: Vec<i64>,
    /// The render window.
    pub window: Window,
    pub block_size: u32,
    pub cores: usize,
    /// Workers of the phases that fill the cores (complete rendering's, the probe levels').
    pub jobs: usize,
    /// Workers of the latency-bound phases, extents and windows (`cost::pass_jobs`).
    pub pass_jobs: usize,
    /// The user antialiases (the probes trace at threshold 0).
    pub antialias: bool,
    /// The extents pass's main file, written before the first phase.
    pub extents_main: PathBuf,
    /// What the tasks are spread over when that is more than this machine (every MPI worker
    /// rank's slots and every host's cores); None on one machine. The phases' own `jobs` stay
    /// this machine's counts, which the executor maps onto the ranks.
    pub spread: Option<Spread>,
}

/// The counts of [`Animation`] over every machine the executor runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Spread {
    pub cores: usize,
    pub jobs: usize,
    pub pass_jobs: usize,
}

impl Animation {
    /// The cores, jobs and pass jobs that tasks are split for: every machine's.
    pub fn spread(&self) -> Spread {
        self.spread.unwrap_or(Spread {
            cores: self.cores,
            jobs: self.jobs,
            pass_jobs: self.pass_jobs,
        })
    }
}

/// What a task of a phase hands back, and what the driver does with it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// The extents pass's debug stream.
    Extents,
    /// One window of the reference frame.
    Reference,
    /// One window of the static scene's samples for predicting where the reference is
    /// supersampled (`antialiased`: with the user's antialiasing, else without; 16 bits,
    /// linear): when both are in, they go to [`Planner::samples`].
    Samples { antialiased: bool },
    /// One window of a node's probe (`node`: its index in the level).
    Probe { node: usize, probe: Probe },
    /// One window of a run of probes, one per frame, as [`ProbeScene::run`] of `scene` lists
    /// them (an index into the phase's scenes).
    ProbeRun { scene: usize },
    /// One of `auto`'s low-resolution probes: when both are in, their difference goes to
    /// [`Planner::choose`].
    Estimate { probe: Probe },
    /// One of `auto`'s low-resolution renders of the static scene, without and with the user's
    /// antialiasing (16 bits, linear, as [`Output::Samples`]): with the probes, they go to
    /// [`Planner::estimate_samples`].
    EstimateSamples { antialiased: bool },
    /// Frames (or windows of frames) of the final render, for the assembler; their CPU times
    /// go to [`Planner::frame_done`].
    Frames,
}

/// A task of a phase: the task, what it hands back, and its pass's POV-Ray arguments after
/// the main file of `scene` (an index into the phase's [`PhaseSpec::scenes`]), if any.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseTask {
    pub task: Task,
    pub output: Output,
    pub scene: Option<usize>,
    pub args: Vec<String>,
}

/// A probe scene the driver writes before the phase: the static scene (or, `alone`, only its
/// camera and global settings) with a box of `probe`'s template for each of `boxes`, under
/// `name` in the scratch directory.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeScene {
    pub name: String,
    pub probe: Probe,
    pub boxes: Vec<Aabb>,
    pub alone: bool,
    /// A run of probes in one POV-Ray run (empty: the one probe above): frame `first + i` of
    /// the animation renders entry `i`, node `.0`'s probe `.1` with the boxes `.2` (the static
    /// scene is the same in every frame of an incremental animation).
    pub run: Vec<(usize, Probe, Vec<Aabb>)>,
    /// The run's first frame.
    pub first: i64,
}

/// What a failed phase leaves behind, and what follows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OnFailure {
    /// Nothing of the phase is written (the extents, the probes); the error ends the run
    /// unless no frame of the mode was written yet, when the frames are rendered completely
    /// instead, which reproduces stock's behaviour (parse errors...).
    Propagate,
    /// The frames before the first one not written stay, as stock keeps those before its
    /// failure; the others are put back; then as [`OnFailure::Propagate`] (the windows).
    RollBackUnfinished,
    /// Every frame the phase wrote is put back and the frames are rendered completely instead
    /// (`auto`'s estimate).
    FallBackToComplete,
}

/// What the driver does after a phase failed ([`OnFailure::after`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AfterFailure {
    /// Return the error (or render completely if no frame was written); every frame written
    /// stays.
    Fail,
    /// Put back the frames from the first one not written, then as [`AfterFailure::Fail`].
    RollBackUnfinished,
    /// Put back every frame written, then render completely.
    RollBackAllAndComplete,
}

impl OnFailure {
    /// What a failure leads to; `interrupted`: the run was interrupted, and every frame
    /// written before the interrupt stays, in every phase (as in complete mode).
    pub fn after(self, interrupted: bool) -> AfterFailure {
        match (self, interrupted) {
            (_, true) | (OnFailure::Propagate, _) => AfterFailure::Fail,
            (OnFailure::RollBackUnfinished, false) => AfterFailure::RollBackUnfinished,
            (OnFailure::FallBackToComplete, false) => AfterFailure::RollBackAllAndComplete,
        }
    }
}

/// Which assembler takes a phase's frames.
#[derive(Debug, Clone, PartialEq)]
pub enum Assembly {
    /// The phase writes no frames.
    None,
    /// A new assembler of `frames` over `tasks`, which may span this phase and the next
    /// (`auto`'s estimate).
    New { frames: Vec<i64>, tasks: Vec<Task> },
    /// The previous phase's assembler goes on.
    Same,
    /// A new assembler of `frames` over the phase's frame tasks, composited on the reference
    /// frame (and with the `#debug` text) the extents phase measured (the windows).
    OnReference { frames: Vec<i64> },
}

/// What becomes of a phase's assembler after it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Finish {
    /// It goes on to the next phase (or the phase has none).
    Keep,
    /// The frames written are kept and handed back ([`Planner::written`]); the dropped
    /// tasks' frames are left to what follows.
    Done,
    /// Every frame must be written.
    All,
}

/// A planned phase.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseSpec {
    /// The phase's name in events and the report.
    pub name: &'static str,
    pub jobs: usize,
    /// In hand-out order.
    pub tasks: Vec<PhaseTask>,
    pub scenes: Vec<ProbeScene>,
    pub notes: Vec<PlanNote>,
    /// A probe level: how many nodes it has (one difference each is handed back).
    pub nodes: usize,
    pub assembly: Assembly,
    pub finish: Finish,
    /// Tasks cancelled (dropped from the queue, stopped where they run) once the planner has
    /// chosen, mid-phase, to leave them to another mode ([`Announce::drop`]).
    pub droppable: Vec<usize>,
    pub on_failure: OnFailure,
}

/// What to do next.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    Run(PhaseSpec),
    /// Render every frame not written yet completely; `note`: why, unless already announced.
    Complete {
        note: Option<String>,
    },
    Done,
}

/// A choice made mid-phase, for the driver to announce (a `Planned "auto"` event).
#[derive(Debug, Clone, PartialEq)]
pub struct Announce {
    pub incremental: bool,
    pub note: PlanNote,
    pub jobs: usize,
    /// Cancel the phase's droppable tasks: those queued, and those running (their frames are
    /// left to the mode chosen).
    pub drop: bool,
}

/// An animation's phases: `auto`'s estimate, then from its choice the incremental mode over the
/// frames left (or complete rendering); or the incremental mode alone.
#[derive(Debug, Clone)]
pub enum Planner {
    Auto {
        auto: Box<AutoPlanner>,
        /// The incremental mode's input, for the frames the estimate leaves.
        then: Box<IncrementalInput>,
    },
    Incremental(Box<IncrementalPlanner>),
}

impl Planner {
    /// `auto` over `input`'s frames, the estimate's tasks numbered by `id`.
    pub fn auto(
        input: IncrementalInput,
        auto: &AutoInput,
        id: &mut dyn FnMut() -> usize,
    ) -> Planner {
        // Where the incremental mode will predict the supersampled pixels, so does the
        // estimate (at its resolution), to count the every-sample probes.
        let low = (input.supersampling)
            .filter(|_| input.marks == Marks::Exact && input.animation.antialias)
            .map(|method| LowSamples {
                method,
                static_main: input.static_main.clone(),
            });
        Planner::Auto {
            auto: Box::new(AutoPlanner::new(&input.animation, auto, low, id)),
            then: Box::new(input),
        }
    }

    pub fn incremental(input: IncrementalInput) -> Planner {
        Planner::Incremental(Box::new(IncrementalPlanner::new(input)))
    }

    /// The next phase, its tasks numbered by `id`; an error when a dynamic object of a probed
    /// node is unbounded.
    pub fn next(&mut self, id: &mut dyn FnMut() -> usize) -> Result<Step, PassError> {
        match self {
            Planner::Incremental(p) => p.next(id),
            Planner::Auto { auto, then } => match auto.next(id) {
                AutoNext::Run(spec) => Ok(Step::Run(spec)),
                AutoNext::Complete { note } => Ok(Step::Complete { note }),
                AutoNext::Incremental { frames, .. } if frames.is_empty() => Ok(Step::Done),
                AutoNext::Incremental { frames, known } => {
                    let mut input = (**then).clone();
                    input.animation.frames = frames;
                    let planner = match known {
                        Some(k) => IncrementalPlanner::known(input, k.extents, k.cost),
                        None => IncrementalPlanner::new(input),
                    };
                    *self = Planner::Incremental(Box::new(planner));
                    self.next(id)
                }
            },
        }
    }

    /// The frames the current mode renders.
    pub fn frames(&self) -> &[i64] {
        match self {
            Planner::Auto { then, .. } => &then.animation.frames,
            Planner::Incremental(p) => p.frames(),
        }
    }

    /// The incremental mode's planner, once it plans.
    pub fn incremental_planner(&self) -> Option<&IncrementalPlanner> {
        match self {
            Planner::Incremental(p) => Some(p),
            Planner::Auto { .. } => None,
        }
    }

    /// The current phase's times.
    pub fn took(&mut self, took: &BTreeMap<usize, Took>, startup: f64) {
        match self {
            Planner::Incremental(p) => p.took(took, startup),
            Planner::Auto { auto, .. } => auto.took(took, startup),
        }
    }

    /// The extents phase's extents; an error when a frame's are missing.
    pub fn extents(&mut self, extents: Extents) -> Result<(), PassError> {
        match self {
            Planner::Incremental(p) => p.extents(extents),
            Planner::Auto { auto, .. } => auto.extents(extents),
        }
    }

    /// The static scene's samples without and with antialiasing, whole (`Output::Samples`).
    pub fn samples(&mut self, centres: &Samples, finals: &Samples) {
        if let Planner::Incremental(p) = self {
            p.samples(centres, finals);
        }
    }

    /// The deepest trace level a run of the reference reached (`Output::Reference`).
    pub fn reference_traced(&mut self, level: Option<u32>) {
        if let Planner::Incremental(p) = self {
            p.reference_traced(level);
        }
    }

    /// A probe level's differences, one per node in order.
    pub fn marked(&mut self, differences: Vec<Mask>) {
        if let Planner::Incremental(p) = self {
            p.marked(differences);
        }
    }

    /// A frame task done, with the CPU seconds POV-Ray reported for it.
    pub fn frame_done(&mut self, task: &Task, cpu: Option<f64>) {
        if let Planner::Auto { auto, .. } = self {
            auto.frame_done(task, cpu);
        }
    }

    /// One of the estimate's renders of the static scene done, with the CPU seconds POV-Ray
    /// reported for it.
    pub fn estimate_sample_done(&mut self, task: &Task, cpu: Option<f64>, antialiased: bool) {
        if let Planner::Auto { auto, .. } = self {
            auto.sample_done(task, cpu, antialiased);
        }
    }

    /// The estimate's renders of the static scene without and with antialiasing
    /// (`Output::EstimateSamples`).
    pub fn estimate_samples(&mut self, centres: &Samples, finals: &Samples) {
        if let Planner::Auto { auto, .. } = self {
            auto.samples(centres, finals);
        }
    }

    /// One of the estimate's probes done, with the CPU seconds POV-Ray reported for it.
    pub fn probe_done(&mut self, task: &Task, cpu: Option<f64>) {
        if let Planner::Auto { auto, .. } = self {
            auto.probe_done(task, cpu);
        }
    }

    /// Both of the estimate's probes are in (`difference`: where they differ); `left` counts
    /// the given frames not written yet: the choice, to announce.
    pub fn choose(&mut self, difference: &Mask, left: &dyn Fn(&[i64]) -> usize) -> Announce {
        match self {
            Planner::Auto { auto, .. } => auto.choose(difference, left),
            Planner::Incremental(_) => unreachable!("only the estimate has low probes"),
        }
    }

    /// The frames a phase that finished with [`Finish::Done`] wrote.
    pub fn written(&mut self, frames: Vec<i64>) {
        if let Planner::Auto { auto, .. } = self {
            auto.written(frames);
        }
    }

    /// Why the frames are rendered completely after the current mode failed with `e` before
    /// writing a frame (or, for the estimate, after its frames were put back).
    pub fn failed(&self, e: &dyn std::fmt::Display) -> String {
        match self {
            Planner::Auto { .. } => format!("auto: the estimate failed: {e}"),
            Planner::Incremental(_) => format!("the incremental passes failed: {e}"),
        }
    }
}
