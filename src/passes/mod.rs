//! The scene files pipov writes, from the user's files and the scene analysis: the static scene
//! (dynamic objects removed), the extents pass (each dynamic object's bounding box printed by
//! POV-Ray itself), the probe scenes (the static scene with the dynamic-object boxes, DOBs, made
//! visible), and the reach probe (statements that may or may not run replaced by markers). The
//! SDL pipov injects lives in `povray-templates/`.
//! Files are rewritten by byte ranges: line numbers stay as in the user's files, so POV-Ray's
//! messages still point at the user's lines.

mod boxes;
mod reach_markers;
mod rewrite;
pub mod templates;

pub use boxes::{Extents, FrameExtents, parse_extents};
pub use reach_markers::{ReachAnswer, reach_nonce, read_reach, write_reach};
pub use rewrite::{Variant, write_variant};
pub use templates::{EXTENT_MARKER, FRAME_MARKER, VIEW_MARKER};
