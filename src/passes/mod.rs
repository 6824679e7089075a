//! The scene files pipov writes, from the user's files and the scene analysis: the static scene
//! (dynamic objects removed), the extents pass (each dynamic object's bounding box printed by
//! POV-Ray itself), the probe scenes (the static scene with the dynamic-object boxes, DOBs, made
//! visible), and the reach probe (statements that may or may not run replaced by markers). The
//! SDL pipov injects lives in `povray-templates/`.
//! Files are rewritten by byte ranges: line numbers stay as in the user's files, so POV-Ray's
//! messages still point at the user's lines.

mod boxes;
mod reach;
mod rewrite;

pub use boxes::{Extents, FrameExtents, parse_extents};
pub use reach::{ReachAnswer, reach_nonce, read_reach, write_reach};
pub use rewrite::{Variant, write_variant};

/// Marker that ends each frame's debug text in the extents pass.
pub const FRAME_MARKER: &str = "@@pipov-frame ";
/// Marker that starts each extent line in the extents pass.
pub const EXTENT_MARKER: &str = "@@pipov-ext ";
/// Marker printed when a camera or light statement is executed in the extents pass.
pub const VIEW_MARKER: &str = "@@pipov-view ";

/// The SDL templates, as files in `povray-templates/`, compiled in.
pub mod templates {
    /// Appended to the main file of the extents pass: marks the end of a frame's debug text.
    pub const FRAME_END: &str = include_str!("../../povray-templates/frame-end.inc");
    /// Wraps a dynamic object statement in the extents pass (`{ID}` and `{STATEMENT}`).
    pub const EXTENT: &str = include_str!("../../povray-templates/extent.inc");
    /// A DOB in the dark probe (`{MIN}`, `{MAX}`): opaque, black, casts shadows.
    pub const DOB_DARK: &str = include_str!("../../povray-templates/dob-dark.inc");
    /// A DOB in the bright probe (`{MIN}`, `{MAX}`): far brighter than anything, casts no shadow.
    pub const DOB_BRIGHT: &str = include_str!("../../povray-templates/dob-bright.inc");
    /// Replaces a statement in the reach probe (`{NONCE}`, `{ID}`): says it was reached.
    pub const REACH_MARK: &str = include_str!("../../povray-templates/reach-mark.inc");
    /// Appended to the input of the reach probe (`{NONCE}`): says a frame was parsed to its end.
    pub const REACH_END: &str = include_str!("../../povray-templates/reach-end.inc");
}
