//! The planner a run gets for its mode: auto's or incremental rendering's, behind one set of calls.

use std::collections::BTreeMap;

use super::PassError;
use super::Task;
use super::auto::{AutoInput, AutoNext, AutoPlanner, LowSamples};
use super::cost::Took;
use super::incremental_planner::{IncrementalInput, IncrementalPlanner};
use super::marks::Marks;
use super::phases::{Announce, Step};
use crate::image::{Mask, Samples};
use crate::passes::Extents;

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

    /// The frames a phase that finished with [`Finish::Done`](super::phases::Finish::Done) wrote.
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
