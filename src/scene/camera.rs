//! A pure model of one camera statement, read from its text as POV-Ray 3.7 reads it
//! (`Parse_Camera`, language version 3.5 and later): the `perspective` and `orthographic`
//! cameras, with their defaults and the order in which `right`, `direction`, `angle`, `up`,
//! `sky`, `location`, `look_at` and the transformations act whatever order they are written in;
//! and where a box's camera rays land on the image (`CreateCameraRay`), as a rectangle of
//! pixels. The `boxes` marking strategy projects each frame's dynamic-object boxes with it.
//!
//! Values are constants read from the text (`expr`): literals, arithmetic, `image_width` and
//! `image_height` (so a camera is a function of the image size), identifiers bound exactly
//! once at top level. Everything else, other camera types, focal blur, a perturbed `normal`,
//! directives or macros inside the statement, is an error that names it: the caller falls
//! back to another strategy. A wrong model would give a wrong frame later, so where the text
//! leaves the camera in doubt this refuses rather than guesses. It never runs POV-Ray.

mod expr;

use std::fmt;

use super::SceneModel;
use super::analysis::lexer::{SourceFile, Tk};
use super::analysis::{Kind, SceneStatement};
use super::fold::Bindings;
use crate::passes::Aabb;
use expr::{Expr, Reader};

type V3 = [f64; 3];

/// POV-Ray's EPSILON (`configbackend.h`).
const EPSILON: f64 = 1e-10;
/// How deep `camera { CamId }` may refer to declared cameras.
const MAX_DEPTH: usize = 16;

/// The projections modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraKind {
    Perspective,
    Orthographic,
}

/// What one camera modifier sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Setting {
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

/// One camera statement, its values kept as expressions: see the module's comment.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    pub kind: CameraKind,
    /// `camera { CamId ... }`: the declared camera it starts from (then only transformations
    /// follow).
    base: Option<Box<Camera>>,
    /// The modifiers in the order written.
    modifiers: Vec<(Setting, Expr)>,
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
    /// Not bounded (the box reaches the camera's plane, or is unbounded): any pixel.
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

/// Camera types POV-Ray 3.7 has and this does not model.
const OTHER_TYPES: &[&str] = &[
    "fisheye",
    "ultra_wide_angle",
    "omnimax",
    "panoramic",
    "spherical",
    "cylinder",
    "mesh_camera",
    "user_defined",
];

/// The model of `statement`, a camera statement of `model`'s scene; Err says what it could not
/// model.
pub fn camera(model: &SceneModel, statement: &SceneStatement) -> Result<Camera, String> {
    if statement.kind != Kind::Camera {
        return Err(format!("statement {} is no camera", statement.id));
    }
    let place = format!("{}:{}", statement.file.display(), statement.line);
    if let Some(m) = &statement.in_macro {
        return Err(format!("the camera at {place} is inside macro {m}"));
    }
    let files: Vec<&SourceFile> = model.files().iter().map(|f| &*f.source).collect();
    let file = model
        .index_of(&statement.file)
        .ok_or_else(|| format!("the camera's file {} is not the scene's", place))?;
    let src = files[file];
    let k = src
        .toks
        .iter()
        .position(|t| t.bytes.start == statement.bytes.start)
        .filter(|&k| src.is_word(k) && src.toks[k].text == "camera")
        .ok_or_else(|| format!("no camera statement at {place}"))?;
    let bindings = Bindings::new(&files, &model.declared);
    let reader = Reader {
        files: &files,
        bindings: &bindings,
    };
    language_version(&reader)?;
    let cam = read_camera(&reader, file, k, 0)?;
    // What the expressions are (a vector where a number is needed, say) does not depend on
    // the image size: find it out now, not when projecting.
    cam.view(640, 480)?;
    Ok(cam)
}

/// Err unless every camera in the scene is read with 3.5's rules from POV-Ray's defaults:
/// every `#version` is a literal 3.5 or later, or restores a version saved with
/// `#declare V = version;`, and no `#default` changes the default camera.
fn language_version(r: &Reader) -> Result<(), String> {
    for src in r.files {
        for (i, t) in src.toks.iter().enumerate() {
            if t.kind != Tk::Directive {
                continue;
            }
            let next = src.toks.get(i + 1);
            match t.text.as_str() {
                "version" => {
                    let ok = match next {
                        Some(n) if n.kind == Tk::Number => {
                            n.text.parse::<f64>().is_ok_and(|v| v >= 3.5)
                        }
                        Some(n) if n.kind == Tk::Word => {
                            r.bindings.declarations(&n.text).is_some_and(|ds| {
                                ds.iter().all(|&(f, at)| {
                                    let s = r.files[f];
                                    s.is_word(at)
                                        && s.toks[at].text == "version"
                                        && s.is_punct(at + 1, ";")
                                })
                            })
                        }
                        _ => false,
                    };
                    if !ok {
                        return Err(format!(
                            "#version at {} (camera statements read with rules before 3.5?)",
                            src.place(i)
                        ));
                    }
                }
                "default" if src.is_punct(i + 1, "{") => {
                    let close = src.close_of(i + 1);
                    if (i + 2..close.min(src.toks.len()))
                        .any(|k| src.is_word(k) && src.toks[k].text == "camera")
                    {
                        return Err(format!("#default camera at {}", src.place(i)));
                    }
                }
                _ => {}
            }
        }
    }
    Ok(())
}

/// The camera whose `camera` keyword is token `k` of file `file`.
fn read_camera(r: &Reader, file: usize, k: usize, depth: usize) -> Result<Camera, String> {
    let src = r.files[file];
    let place = src.place(k);
    let open = k + 1;
    if !src.is_punct(open, "{") {
        return Err(format!("a camera without braces at {place}"));
    }
    let close = src.close_of(open);
    if close >= src.toks.len() {
        return Err(format!("an unclosed camera at {place}"));
    }
    let mut i = open + 1;
    let mut cam = Camera {
        kind: CameraKind::Perspective,
        base: None,
        modifiers: Vec::new(),
        place: place.clone(),
    };
    // `camera { CamId ... }`: a copy of a declared camera, then transformations only.
    if src.is_word(i) && !is_camera_word(&src.toks[i].text) {
        let name = &src.toks[i].text;
        let cannot =
            || format!("camera {{ {name} }} at {place} (no camera bound once at top level)");
        let (f, at) = r.declaration(name).ok_or_else(cannot)?;
        let s = r.files[f];
        if depth >= MAX_DEPTH || !(s.is_word(at) && s.toks[at].text == "camera") {
            return Err(cannot());
        }
        let base = read_camera(r, f, at, depth + 1)?;
        cam.kind = base.kind;
        cam.base = Some(Box::new(base));
        i += 1;
    } else {
        while let Some(t) = src.toks.get(i).filter(|_| i < close) {
            match t.text.as_str() {
                "perspective" if t.kind == Tk::Word => cam.kind = CameraKind::Perspective,
                "orthographic" if t.kind == Tk::Word => cam.kind = CameraKind::Orthographic,
                w if t.kind == Tk::Word && OTHER_TYPES.contains(&w) => {
                    return Err(format!("a {w} camera at {}", src.place(i)));
                }
                _ => break,
            }
            i += 1;
        }
    }
    while i < close {
        let t = &src.toks[i];
        let at = src.place(i);
        if t.kind == Tk::Directive {
            return Err(format!("#{} inside the camera at {at}", t.text));
        }
        if t.kind != Tk::Word {
            return Err(format!("`{}` in the camera at {at}", t.text));
        }
        let word = t.text.as_str();
        let setting = match word {
            "translate" => Setting::Translate,
            "rotate" => Setting::Rotate,
            "scale" => Setting::Scale,
            _ if cam.base.is_some() => {
                return Err(format!("{word} after a camera identifier at {at}"));
            }
            "location" => Setting::Location,
            "direction" => Setting::Direction,
            "up" => Setting::Up,
            "right" => Setting::Right,
            "sky" => Setting::Sky,
            "look_at" => Setting::LookAt,
            "angle" => Setting::Angle,
            "aperture" => Setting::Aperture,
            "focal_point" | "confidence" | "variance" | "blur_samples" => Setting::Unused,
            "normal" => return Err(format!("a camera normal (perturbed rays) at {at}")),
            "bokeh" => return Err(format!("focal blur (bokeh) at {at}")),
            _ => return Err(format!("{word} in the camera at {at}")),
        };
        // Where a value ends: at the next modifier, or at the closing brace (an identifier
        // is a value: `angle Zoom`).
        let ends = |j: usize| j >= close || (src.is_word(j) && is_camera_word(&src.toks[j].text));
        let (value, mut next) =
            if setting == Setting::Angle && cam.kind == CameraKind::Orthographic && ends(i + 1) {
                // An orthographic camera's `angle` may go without a value (`Allow_Float(0.0)`).
                (Expr::Num(0.0), i + 1)
            } else {
                r.expr(file, i + 1)?
            };
        cam.modifiers.push((setting, value));
        if word == "blur_samples" && src.is_punct(next, ",") {
            let (more, after) = r.expr(file, next + 1)?;
            cam.modifiers.push((Setting::Unused, more));
            next = after;
        }
        if !ends(next) {
            return Err(format!(
                "`{}` after {word} at {}",
                src.toks[next].text,
                src.place(next)
            ));
        }
        i = next;
    }
    Ok(cam)
}

fn is_camera_word(w: &str) -> bool {
    OTHER_TYPES.contains(&w)
        || matches!(
            w,
            "perspective"
                | "orthographic"
                | "location"
                | "direction"
                | "up"
                | "right"
                | "sky"
                | "look_at"
                | "angle"
                | "translate"
                | "rotate"
                | "scale"
                | "matrix"
                | "transform"
                | "normal"
                | "aperture"
                | "blur_samples"
                | "confidence"
                | "variance"
                | "focal_point"
                | "bokeh"
        )
}

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn scale(a: V3, k: f64) -> V3 {
    a.map(|c| c * k)
}

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn length(a: V3) -> f64 {
    dot(a, a).sqrt()
}

fn normalize(a: V3, what: &str) -> Result<V3, String> {
    let l = length(a);
    if l < 1e-12 {
        return Err(format!("a zero {what} vector"));
    }
    Ok(scale(a, 1.0 / l))
}

/// POV-Ray's `rotate <a, b, c>`: about x, then y, then z, by degrees.
fn rotate(v: V3, by: V3) -> V3 {
    let [mut x, mut y, mut z] = v;
    let (s, c) = by[0].to_radians().sin_cos();
    (y, z) = (y * c - z * s, y * s + z * c);
    let (s, c) = by[1].to_radians().sin_cos();
    (x, z) = (x * c + z * s, -x * s + z * c);
    let (s, c) = by[2].to_radians().sin_cos();
    (x, y) = (x * c - y * s, x * s + y * c);
    [x, y, z]
}

/// A transformation: `translate`, `rotate` or `scale` by a vector.
fn transform(view: &mut View, setting: Setting, by: V3) -> Result<(), String> {
    let linear = |v: V3| match setting {
        Setting::Rotate => rotate(v, by),
        Setting::Scale => [v[0] * by[0], v[1] * by[1], v[2] * by[2]],
        _ => v,
    };
    if setting == Setting::Scale && by.contains(&0.0) {
        return Err("a camera scaled by 0".into());
    }
    view.location = match setting {
        Setting::Translate => add(view.location, by),
        _ => linear(view.location),
    };
    view.direction = linear(view.direction);
    view.up = linear(view.up);
    view.right = linear(view.right);
    Ok(())
}

impl Camera {
    /// Its vectors for an image of `width` x `height` pixels (the values may use the size).
    pub fn view(&self, width: u32, height: u32) -> Result<View, String> {
        let v = self.vectors(f64::from(width), f64::from(height))?;
        // The rays are `direction + x0 right + y0 up`: the three must span space.
        let det = dot(v.right, cross(v.up, v.direction));
        let size = length(v.right) * length(v.up) * length(v.direction);
        if !(det.abs() > 1e-9 * size && size > 0.0) {
            return Err(format!(
                "the camera at {} has right, up and direction in one plane",
                self.place
            ));
        }
        Ok(v)
    }

    fn vectors(&self, w: f64, h: f64) -> Result<View, String> {
        let at = |e: String| format!("{e} in the camera at {}", self.place);
        if let Some(base) = &self.base {
            let mut v = base.vectors(w, h)?;
            for (s, e) in &self.modifiers {
                transform(&mut v, *s, e.eval(w, h).map_err(at)?.vector()).map_err(at)?;
            }
            return Ok(v);
        }
        // POV-Ray's defaults (`Camera::Init`).
        let mut v = View {
            kind: self.kind,
            location: [0.0; 3],
            direction: [0.0, 0.0, 1.0],
            up: [0.0, 1.0, 0.0],
            right: [1.33, 0.0, 0.0],
            sky: [0.0, 1.0, 0.0],
            look_at: [0.0, 0.0, 1.0],
            angle: None,
        };
        let (mut up, mut right, mut look_at) = (None, None, None);
        let mut transforms = Vec::new();
        for (s, e) in &self.modifiers {
            let value = e.eval(w, h).map_err(at)?;
            match s {
                Setting::Location => v.location = value.vector(),
                Setting::Direction => v.direction = value.vector(),
                Setting::Up => up = Some(value.vector()),
                Setting::Right => right = Some(value.vector()),
                Setting::Sky => v.sky = value.vector(),
                Setting::LookAt => look_at = Some(value.vector()),
                Setting::Angle => {
                    let a = value.float().map_err(at)?;
                    if !(0.0..180.0).contains(&a) {
                        return Err(at(format!("angle {a}")));
                    }
                    v.angle = Some(a);
                }
                Setting::Translate | Setting::Rotate | Setting::Scale => {
                    transforms.push((*s, value.vector()));
                }
                Setting::Aperture => {
                    if value.float().map_err(at)? != 0.0 {
                        return Err(at("focal blur (aperture)".into()));
                    }
                }
                Setting::Unused => {}
            }
        }
        v.up = up.unwrap_or(v.up);
        v.right = right.unwrap_or(v.right);
        if let Some(a) = v.angle.filter(|&a| a > 0.0) {
            let length = length(v.right) / (a.to_radians() / 2.0).tan() / 2.0;
            v.direction = scale(normalize(v.direction, "direction").map_err(at)?, length);
        }
        if let Some(target) = look_at {
            let (dl, ul, rl) = (length(v.direction), length(v.up), length(v.right));
            // Exactly 0 (up parallel to direction, as scenes with `up z` write it): POV-Ray
            // takes it as left-handed. Nearly 0, its sign would hang on rounding.
            let handedness = dot(cross(v.up, v.direction), v.right);
            if handedness != 0.0 && handedness.abs() <= 1e-9 * dl * ul * rl {
                return Err(at("right, up and direction (nearly) in one plane".into()));
            }
            let d = sub(target, v.location);
            if dot(d, d) < 1e-6 {
                return Err(at("look_at (nearly) at the location".into()));
            }
            let d = normalize(d, "direction").map_err(at)?;
            let mut r = cross(v.sky, d);
            let largest = r.iter().fold(0.0f64, |m, c| m.max(c.abs()));
            if largest < EPSILON / 100.0 {
                // POV-Ray keeps the right vector given when sky and view are parallel.
                r = v.right;
            } else if largest < EPSILON * 100.0 {
                return Err(at("sky (nearly) parallel to the view direction".into()));
            }
            let r = normalize(r, "right").map_err(at)?;
            v.up = scale(cross(d, r), ul);
            v.direction = scale(d, dl);
            v.right = scale(r, if handedness > 0.0 { rl } else { -rl });
            v.look_at = target;
        }
        if v.kind == CameraKind::Orthographic
            && ((up.is_none() && right.is_none()) || v.angle.is_some())
        {
            // The same image area as the perspective camera's at look_at's distance.
            let (k1, k2) = (length(sub(v.look_at, v.location)), length(v.direction));
            if k1 > EPSILON && k2 > EPSILON {
                v.right = scale(v.right, k1 / k2);
                v.up = scale(v.up, k1 / k2);
            }
        }
        for (s, by) in transforms {
            transform(&mut v, s, by).map_err(at)?;
        }
        Ok(v)
    }

    /// Where `b`'s camera rays land on an image of `width` x `height` pixels; conservative
    /// (a camera that cannot be computed at this size gives `Everywhere`).
    pub fn project(&self, b: &Aabb, width: u32, height: u32) -> Projection {
        match self.view(width, height) {
            Ok(v) => v.project(b, width, height),
            Err(_) => Projection::Everywhere,
        }
    }
}

impl View {
    /// See [`Camera::project`].
    pub fn project(&self, b: &Aabb, width: u32, height: u32) -> Projection {
        if b.is_unbounded() || width == 0 || height == 0 {
            return Projection::Everywhere;
        }
        let (r, u, d) = (self.right, self.up, self.direction);
        let det = dot(r, cross(u, d));
        let (ua, ub, uc) = (cross(u, d), cross(d, r), cross(r, u));
        // Each corner as `location + a right + b up + c direction`.
        let corners: Vec<V3> = (0..8)
            .map(|k| {
                let p = [0, 1, 2].map(|i| if k >> i & 1 == 0 { b.min[i] } else { b.max[i] });
                let q = sub(p, self.location);
                [dot(q, ua) / det, dot(q, ub) / det, dot(q, uc) / det]
            })
            .collect();
        let nearest = corners.iter().fold(f64::INFINITY, |m, c| m.min(c[2]));
        let farthest = corners.iter().fold(f64::NEG_INFINITY, |m, c| m.max(c[2]));
        // A ray goes forwards only: `c` is its distance along `direction`.
        if farthest <= 0.0 {
            return Projection::Outside;
        }
        // Where on the image plane (x0, y0 in -0.5..0.5 across the image) the box lands.
        let (w, h) = (f64::from(width), f64::from(height));
        let plane: Vec<(f64, f64)> = if nearest > 0.0 {
            // In front: the image of a convex box is the hull of its corners' images.
            corners.iter().map(|c| self.on_plane(*c)).collect()
        } else {
            // Reaching behind the camera's plane, where the image is unbounded: the part of
            // the box inside the view (one pixel wider each side), by its vertices.
            let inside = (0..3).all(|i| {
                let pad = 1e-9 * (1.0 + b.min[i].abs().max(b.max[i].abs()));
                b.min[i] - pad <= self.location[i] && self.location[i] <= b.max[i] + pad
            });
            if inside && self.kind == CameraKind::Perspective {
                return Projection::Everywhere;
            }
            let mut planes = box_planes(b);
            planes.extend(self.view_planes(1.0 / w, 1.0 / h, det));
            let mut on = Vec::new();
            for p in vertices(&planes) {
                let q = sub(p, self.location);
                let c = [dot(q, ua) / det, dot(q, ub) / det, dot(q, uc) / det];
                if self.kind == CameraKind::Perspective && c[2] <= 1e-12 {
                    return Projection::Everywhere;
                }
                on.push(self.on_plane(c));
            }
            if on.is_empty() {
                return Projection::Outside;
            }
            on
        };
        // The box is convex and in front: its image is the hull of its corners' images.
        let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in &plane {
            (x_lo, x_hi) = (x_lo.min(x), x_hi.max(x));
            (y_lo, y_hi) = (y_lo.min(y), y_hi.max(y));
        }
        // In pixels: column c spans [c, c + 1) from the left edge, row r [r, r + 1) from the
        // top (`CreateCameraRay`: x0 = (col + 0.5) / width - 0.5, y0 = 0.5 - (row + 0.5) /
        // height for a pixel's centre).
        let cols = span((x_lo + 0.5) * w, (x_hi + 0.5) * w, width);
        let rows = span((0.5 - y_hi) * h, (0.5 - y_lo) * h, height);
        match (cols, rows) {
            (Some((start_col, end_col)), Some((start_row, end_row))) => Projection::Rect {
                start_col,
                end_col,
                start_row,
                end_row,
            },
            _ => Projection::Outside,
        }
    }
}

impl View {
    /// Where the point `location + a right + b up + c direction` lands on the image plane.
    fn on_plane(&self, [a, b, c]: V3) -> (f64, f64) {
        match self.kind {
            CameraKind::Perspective => (a / c, b / c),
            CameraKind::Orthographic => (a, b),
        }
    }

    /// The half-spaces of the points in front of the camera whose rays land within `dx` and
    /// `dy` (fractions of the image's width and height) of the image (`det` is right . (up x
    /// direction)).
    fn view_planes(&self, dx: f64, dy: f64, det: f64) -> Vec<Half> {
        let (r, u, d) = (self.right, self.up, self.direction);
        let (ua, ub, uc) = (
            scale(cross(u, d), 1.0 / det),
            scale(cross(d, r), 1.0 / det),
            scale(cross(r, u), 1.0 / det),
        );
        let (x_lo, x_hi, y_lo, y_hi) = (-0.5 - dx, 0.5 + dx, -0.5 - dy, 0.5 + dy);
        // Each as `n . (p - location) <= k`.
        let relative: Vec<(V3, f64)> = match self.kind {
            // x_lo <= a / c <= x_hi, the same for b, and c >= 0.
            CameraKind::Perspective => vec![
                (sub(scale(uc, x_lo), ua), 0.0),
                (sub(ua, scale(uc, x_hi)), 0.0),
                (sub(scale(uc, y_lo), ub), 0.0),
                (sub(ub, scale(uc, y_hi)), 0.0),
                (scale(uc, -1.0), 0.0),
            ],
            CameraKind::Orthographic => vec![
                (scale(ua, -1.0), -x_lo),
                (ua, x_hi),
                (scale(ub, -1.0), -y_lo),
                (ub, y_hi),
                (scale(uc, -1.0), 0.0),
            ],
        };
        relative
            .into_iter()
            .map(|(n, k)| (n, k + dot(n, self.location)))
            .collect()
    }
}

/// A half-space: the points `p` with `n . p <= k`.
type Half = (V3, f64);

/// A box's six half-spaces.
fn box_planes(b: &Aabb) -> Vec<Half> {
    let mut out = Vec::new();
    for i in 0..3 {
        let mut n = [0.0; 3];
        n[i] = 1.0;
        out.push((n, b.max[i]));
        out.push((scale(n, -1.0), -b.min[i]));
    }
    out
}

/// The vertices of the bounded intersection of `planes`: every point where three of them
/// meet that lies in all of them (within rounding, which can only add points).
fn vertices(planes: &[Half]) -> Vec<V3> {
    let mut out = Vec::new();
    let n = planes.len();
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                let ((a, ka), (b, kb), (c, kc)) = (planes[i], planes[j], planes[k]);
                let det = dot(a, cross(b, c));
                if det.abs() <= 1e-12 * length(a) * length(b) * length(c) {
                    continue;
                }
                let p = scale(
                    add(
                        add(scale(cross(b, c), ka), scale(cross(c, a), kb)),
                        scale(cross(a, b), kc),
                    ),
                    1.0 / det,
                );
                let holds = planes.iter().all(|&(m, km)| {
                    dot(m, p) <= km + 1e-9 * (length(m) * length(p) + km.abs() + 1.0)
                });
                if holds {
                    out.push(p);
                }
            }
        }
    }
    out
}

/// The 1-based pixels of `n` that can see [lo, hi] (in pixels from the image's edge): those
/// whose area meets it, and one more each side (antialiasing samples, jittered, reach into
/// the neighbouring pixel); None if none.
fn span(lo: f64, hi: f64, n: u32) -> Option<(u32, u32)> {
    let slack = 1e-6 * (1.0 + lo.abs().max(hi.abs()));
    let n = f64::from(n);
    let first = ((lo - slack).floor() - 1.0).max(0.0);
    let last = ((hi + slack).floor() + 1.0).min(n - 1.0);
    if first > last {
        return None;
    }
    Some((first as u32 + 1, last as u32 + 1))
}

#[cfg(test)]
mod tests;
