//! The SDL pipov injects, as files in `povray-templates/` compiled in, and the markers it
//! reads back from POV-Ray's debug stream.

/// Marker that ends each frame's debug text in the extents pass.
pub const FRAME_MARKER: &str = "@@pipov-frame ";
/// Marker that starts each extent line in the extents pass.
pub const EXTENT_MARKER: &str = "@@pipov-ext ";
/// Marker printed when a camera or light statement is executed in the extents pass.
pub const VIEW_MARKER: &str = "@@pipov-view ";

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
