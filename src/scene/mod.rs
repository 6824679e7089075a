//! What the scene files contain, as far as planning needs it: which files the scene reads
//! (`#include` resolved as POV-Ray resolves it), features that make stock POV-Ray's output depend
//! on how the image is split (radiosity, jitter, `crand`, media, photons), and side effects
//! (`#fopen` for writing, `save_file`). No POV-Ray runs here; POV-Ray stays the evaluator, so
//! this is a conservative scan of tokens, not an interpreter: it follows identifiers and literal
//! includes, and folds only the conditions whose value is certain from the text (`fold`). The
//! files are read once, into the scene model (`scene_model`), which everything else takes them
//! from.

mod aabb;
pub mod analysis;
pub mod camera;
mod facts;
mod fold;
mod library_path;
pub mod reach_questions;
mod scan;
pub(crate) mod scene_model;

pub use aabb::Aabb;
pub use analysis::{Analysis, analyze};
pub use facts::{Finding, Place, SceneError, SceneFacts};
pub use library_path::{resolve_include, resolve_input};
pub use scan::{NOT_WINDOW_INVARIANT, scan};
pub use scene_model::SceneModel;
