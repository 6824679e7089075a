//! An animation's phases as data, and the one planner that names them: `auto`'s estimate and
//! then the incremental mode over the frames left, or the incremental mode alone
//! ([`Planner`]). The driver (`render::incremental_run::render_planned`) runs each phase it is
//! given over the one phase loop and hands back what the phase measured; the planner never
//! runs POV-Ray, writes a file nor reads an image.

use super::Mode;
pub use super::animation::{Animation, Spread};
use super::probes::Probe;
use super::{PlanNote, Task};
use crate::scene::Aabb;

/// What a phase is for. The reports name it ([`PhaseKind::name`]); what the driver and the
/// reporters do with a phase follows from it, never from its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum PhaseKind {
    /// The reach probe: which statements of the scene run, before the mode is chosen.
    Reach,
    /// Complete mode: whole frames, the last ones split.
    Complete,
    /// Single-image mode: windows of rows, frame after frame.
    Single,
    /// `auto`'s estimate: low-resolution probes, and the frames it renders on the way.
    Estimate,
    /// The incremental mode's extents pass and reference frame.
    Extents,
    /// The incremental mode's probes.
    Probes,
    /// The incremental mode's windows of the frames.
    Windows,
}

impl PhaseKind {
    /// Its name in events, the report and the progress bar.
    pub fn name(self) -> &'static str {
        match self {
            PhaseKind::Reach => "reach",
            PhaseKind::Complete => "complete",
            PhaseKind::Single => "single",
            PhaseKind::Estimate => "estimate",
            PhaseKind::Extents => "extents",
            PhaseKind::Probes => "probes",
            PhaseKind::Windows => "windows",
        }
    }

    /// The mode the phase's plan is announced in; `asked`: the run's, which the reach probe
    /// and `auto`'s estimate render before a mode is chosen.
    pub fn mode(self, asked: Mode) -> Mode {
        match self {
            PhaseKind::Reach => asked,
            PhaseKind::Estimate => Mode::Auto,
            PhaseKind::Complete => Mode::Complete,
            PhaseKind::Single => Mode::Single,
            PhaseKind::Extents | PhaseKind::Probes | PhaseKind::Windows => Mode::Incremental,
        }
    }

    /// Whether its tasks render frames of the animation, which a progress bar counts (the
    /// incremental passes render what the plan needs, not frames).
    pub fn renders_frames(self) -> bool {
        !matches!(self, PhaseKind::Extents | PhaseKind::Probes)
    }
}

impl std::fmt::Display for PhaseKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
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
    pub kind: PhaseKind,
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
