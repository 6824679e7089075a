//! What the time-dependence analysis found: each statement of the scene, whether it depends on time
//! and why, what it could not follow, and the user's overrides.

use std::ops::Range;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::Place;

/// What a scene-adding statement adds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum Kind {
    /// A finite or infinite object (primitive, CSG, `object { }`), with its keyword.
    Object {
        keyword: String,
    },
    /// A `light_source` (at top level, or inside an object: then `in_object` is true).
    Light {
        in_object: bool,
    },
    Camera,
    /// `global_settings`, `background`, `sky_sphere`, `fog`, `media`, `rainbow`, `photons`
    /// (inside global_settings), `#default`, `radiosity`: the keyword.
    Global {
        keyword: String,
    },
}

/// Why a statement is dynamic.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Why {
    /// e.g. "uses clock", "uses Ball (declared from clock at scene.pov:3)",
    /// "inside #while whose condition uses clock", "annotated // pipov: dynamic".
    pub text: String,
}

/// One scene-adding statement, where it is in its file, and whether it depends on time.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SceneStatement {
    pub id: usize,
    pub kind: Kind,
    /// The file that contains the statement's text (an include file for included statements).
    pub file: PathBuf,
    /// Byte range of the whole statement in `file` (from its keyword to its closing brace).
    pub bytes: Range<usize>,
    pub line: u32,
    pub end_line: u32,
    /// Inside a `#macro` body (its text is instantiated where the macro is called).
    pub in_macro: Option<String>,
    /// Inside a loop (`#while`, `#for`): the statement may add many objects.
    pub in_loop: bool,
    /// Depends on time (directly or through identifiers, macros, loops, conditionals, `rand`).
    pub dynamic: Option<Why>,
    /// Whether the object is unbounded (plane, infinite poly, ...) as far as the text tells.
    pub unbounded: bool,
    /// An object statement with a `light_source` inside (directly, or through an identifier
    /// or macro): it lights the scene as well as showing in it.
    pub contains_light: bool,
    /// A `// pipov: static|dynamic` comment that decided `dynamic`.
    pub annotation: Option<Annotation>,
    /// Identifiers the statement's text changes for what follows it: `#declare`/`#local`
    /// inside its braces, `rand` streams it draws from, `#read` targets. Removing the
    /// statement from a scene changes these for later statements.
    pub assigns: Vec<String>,
}

/// A comment that overrides the analysis for one statement (see docs/ANALYSIS.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Annotation {
    /// `// pipov: static`: the statement is the same in every frame, whatever the text says.
    Static,
    /// `// pipov: dynamic`: the statement may change from frame to frame.
    Dynamic,
}

/// The analysis of a whole scene.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Analysis {
    /// Every file read, the input first.
    pub files: Vec<PathBuf>,
    /// Every scene-adding statement in the order POV-Ray reads them (includes expanded).
    pub statements: Vec<SceneStatement>,
    /// Identifiers found to depend on time, with why (the first time each became so).
    pub dynamic_identifiers: Vec<(String, Why)>,
    /// Macros that were expanded somewhere with a time-dependent result, with why.
    pub dynamic_macros: Vec<(String, Why)>,
    /// What the analysis could not follow: computed or missing `#include` names, unknown
    /// annotations. Each is a place where the text may hide more than was found.
    pub warnings: Vec<String>,
    /// The `#include`s the walk reached and could not follow (computed or missing names,
    /// unreadable files, nesting too deep): the scene may hold more than was found.
    pub unfollowed: Vec<Unfollowed>,
}

/// An `#include` the walk reached and did not follow.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Unfollowed {
    /// Where the `#include` is (its `#`'s line).
    pub place: Place,
    pub why: NotFollowed,
    /// The walk's message (also in [`Analysis::warnings`]).
    pub message: String,
}

impl std::fmt::Display for Unfollowed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// Why an `#include` was not followed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum NotFollowed {
    /// Its file name is computed (`#include concat(...)`, an identifier).
    ComputedName,
    /// No file of that name where POV-Ray looks.
    NotFound,
    /// Its file cannot be read.
    Unreadable,
    /// Includes nested too deeply for the walk.
    TooDeep,
}

impl NotFollowed {
    /// Whether the scan reports such an include as one it cannot follow too (and so the reach
    /// probe may ask about it): not [`NotFollowed::TooDeep`], which the scan follows.
    pub fn scan_cannot_follow(self) -> bool {
        !matches!(self, NotFollowed::TooDeep)
    }
}

/// Identifiers whose time dependence the user states on the command line, overriding the
/// analysis (`pipov render --dynamic NAME --static NAME`), like the `// pipov:` annotations.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Overrides {
    /// Treated as changing every frame wherever they are used.
    pub dynamic: Vec<String>,
    /// Treated as constant: their uses make nothing dynamic (the user's word; if it is wrong,
    /// so are the frames).
    pub constant: Vec<String>,
}
