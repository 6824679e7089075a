//! Reading a camera statement's tokens into a [`Camera`]: its type, its modifiers in the order
//! written, a `camera { CamId ... }` followed to its declaration; and the scene-wide conditions
//! under which POV-Ray reads every camera with 3.5's rules from its defaults. What it cannot
//! read is an error naming it and where it is.

use super::super::analysis::lexer::Tk;
use super::expr::{Expr, Reader};
use super::{Camera, CameraKind, Setting};

/// How deep `camera { CamId }` may refer to declared cameras.
const MAX_DEPTH: usize = 16;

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

/// Err unless every camera in the scene is read with 3.5's rules from POV-Ray's defaults:
/// every `#version` is a literal 3.5 or later, or restores a version saved with
/// `#declare V = version;`, and no `#default` changes the default camera.
pub(super) fn language_version(r: &Reader) -> Result<(), String> {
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
pub(super) fn read_camera(
    r: &Reader,
    file: usize,
    k: usize,
    depth: usize,
) -> Result<Camera, String> {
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
