//! The camera as the scene declares it: its kind, where it stands and how it projects.

use std::fmt;

use super::expr::Expr;
use super::v3::V3;

/// The projections modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraKind {
    Perspective,
    Orthographic,
}

/// One camera statement, its values kept as expressions: see the module's comment.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    pub kind: CameraKind,
    /// `camera { CamId ... }`: the declared camera it starts from (then only transformations
    /// follow).
    pub(super) base: Option<Box<Camera>>,
    /// The modifiers in the order written.
    pub(super) modifiers: Vec<(Setting, Expr)>,
    /// Where the statement is (`file:line`).
    pub place: String,
}

/// A camera's vectors for one image size, as POV-Ray traces with them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    pub kind: CameraKind,
    pub location: V3,
    pub direction: V3,
    pub up: V3,
    pub right: V3,
    pub sky: V3,
    pub look_at: V3,
    /// The `angle` given, if one was.
    pub angle: Option<f64>,
}

/// Where a box's camera rays land on the image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Projection {
    /// No camera ray of any pixel can reach the box.
    Outside,
    /// Any pixel: the box is unbounded, or holds a perspective camera's location (a box that
    /// only reaches behind the camera's plane projects to what of it is in view).
    Everywhere,
    /// Every pixel any of whose rays can reach the box lies inside, 1-based and inclusive as
    /// POV-Ray's `+SC +EC +SR +ER` take them (row 1 is the top).
    Rect {
        start_col: u32,
        end_col: u32,
        start_row: u32,
        end_row: u32,
    },
}

impl fmt::Display for CameraKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            CameraKind::Perspective => "perspective",
            CameraKind::Orthographic => "orthographic",
        })
    }
}

/// What one camera modifier sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Setting {
    Location,
    Direction,
    Up,
    Right,
    Sky,
    LookAt,
    Angle,
    Translate,
    Rotate,
    Scale,
    Aperture,
    /// Focal-blur settings that change no ray without an aperture (read, then unused).
    Unused,
}
