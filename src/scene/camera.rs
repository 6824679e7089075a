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
pub mod light;
mod project;
mod read;
mod shadow;
mod v3;
mod view;

use super::SceneModel;
use super::analysis::lexer::SourceFile;
use super::analysis::{Kind, SceneStatement};
use super::fold::Bindings;
use crate::scene::Aabb;
use expr::Reader;
use read::{language_version, read_camera};
use v3::{V3, add, cross, dot, length, normalize, rotate, scale, sub};

use view::Setting;
pub use view::{Camera, CameraKind, Projection, View};

/// POV-Ray's EPSILON (`configbackend.h`).
const EPSILON: f64 = 1e-10;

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
    // A file the scan could not follow may bind an identifier again, or hold a `#version` or
    // a `#default { camera }`: nothing read from the other files would be certain.
    if let Some(f) = model.facts.unresolved_includes.first() {
        return Err(format!("the scene has files pipov cannot follow: {f}"));
    }
    let files: Vec<&SourceFile> = model.files().iter().map(|f| &*f.source).collect();
    let (file, k) = keyword_of(model, statement, "camera")?;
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

/// Where `statement`'s first token is in the model's files, as (file, token); None if it is in
/// none of them.
fn token_of(model: &SceneModel, statement: &SceneStatement) -> Option<(usize, usize)> {
    let file = model.index_of(&statement.file)?;
    let src = &model.files()[file].source;
    let k = (src.toks.iter()).position(|t| t.bytes.start == statement.bytes.start)?;
    Some((file, k))
}

/// [`token_of`] a statement that starts with `keyword`; Err names what is not there.
fn keyword_of(
    model: &SceneModel,
    statement: &SceneStatement,
    keyword: &str,
) -> Result<(usize, usize), String> {
    let place = format!("{}:{}", statement.file.display(), statement.line);
    let (file, k) = token_of(model, statement)
        .ok_or_else(|| format!("the {keyword} statement at {place} is not in the scene's files"))?;
    let src = &model.files()[file].source;
    match src.is_word(k) && src.toks[k].text == keyword {
        true => Ok((file, k)),
        false => Err(format!("no {keyword} statement at {place}")),
    }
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

#[cfg(test)]
mod tests;
