//! A pure model of where a scene's lights are, read from the text as the camera is: each
//! `light_source` statement's location, the corners of its `area_light` rectangle (or of a cube
//! around it, where `orient` or `circular` may turn the rectangle), carried through its
//! `translate`, `rotate` and `scale`, and whether it is `shadowless`. The shadow-volume model of
//! the incremental mode (`View::project_shadow`) bounds with it where a box's shadow can fall.
//!
//! A light the model gets wrong would lose a shadow, so it refuses rather than guesses: a
//! `parallel` or `cylinder` light, `looks_like`, `projected_through`, `matrix` or `transform`, a
//! light inside an object or a macro, a light made from a declared one, any `light_source` word
//! in the scene's files that is not one of the statements read, and values it cannot compute
//! from the text.

use super::super::SceneModel;
use super::super::analysis::lexer::{SourceFile, Tk};
use super::super::analysis::{Kind, SceneStatement};
use super::super::fold::Bindings;
use super::expr::{Expr, Reader};
use super::v3::{V3, add, length, rotate, scale};
use super::{keyword_of, token_of};

/// One light source statement: the points its shadow rays may aim at (their convex hull holds
/// every one), and whether it casts shadows.
#[derive(Debug, Clone, PartialEq)]
pub struct Light {
    pub points: Vec<V3>,
    pub shadowless: bool,
    /// Where the statement is (`file:line`).
    pub place: String,
}

/// What a modifier of a light does to the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Modifier {
    /// Changes where no shadow ray aims (colour, falloff, fading, media, sampling); its value,
    /// if any, is skipped.
    Skip,
    Shadowless,
    AreaLight,
    /// `orient` or `circular`: the samples stay within the rectangle's circumscribed sphere.
    Turns,
    Translate,
    Rotate,
    Scale,
    /// A block (`photons { }`) skipped whole.
    Block,
    Refused,
}

fn modifier(word: &str) -> Option<Modifier> {
    Some(match word {
        "spotlight" | "point_at" | "radius" | "falloff" | "tightness" | "fade_distance"
        | "fade_power" | "media_interaction" | "media_attenuation" | "adaptive" | "jitter"
        | "area_illumination" => Modifier::Skip,
        "shadowless" => Modifier::Shadowless,
        "area_light" => Modifier::AreaLight,
        "orient" | "circular" => Modifier::Turns,
        "translate" => Modifier::Translate,
        "rotate" => Modifier::Rotate,
        "scale" => Modifier::Scale,
        "photons" => Modifier::Block,
        "parallel" | "cylinder" | "looks_like" | "projected_through" | "matrix" | "transform"
        | "inverse" => Modifier::Refused,
        _ => return None,
    })
}

/// Err unless every `light_source` word in the scene's files is the keyword of one of its
/// light statements, none of them inside an object: a light added another way (`object { L }`
/// of a declared light, a light in a CSG) would escape the model.
pub fn every_light_read(model: &SceneModel, statements: &[SceneStatement]) -> Result<(), String> {
    if let Some(f) = model.facts.unresolved_includes.first() {
        return Err(format!("the scene has files pipov cannot follow: {f}"));
    }
    let lights: Vec<&SceneStatement> = (statements.iter())
        .filter(|s| matches!(s.kind, Kind::Light { .. }))
        .collect();
    let in_object = |s: &SceneStatement| match s.kind {
        Kind::Light { in_object } => in_object,
        Kind::Object { .. } => s.contains_light,
        _ => false,
    };
    if let Some(s) = statements.iter().find(|s| in_object(s)) {
        return Err(format!(
            "the light at {}:{} is inside an object",
            s.file.display(),
            s.line
        ));
    }
    for f in model.files() {
        let src = &f.source;
        for t in src.toks.iter().filter(|t| t.kind == Tk::Word) {
            if t.text == "light_source"
                && !lights
                    .iter()
                    .any(|s| s.file == src.path && s.bytes.start == t.bytes.start)
            {
                return Err(format!(
                    "a light_source at {}:{} that is no light statement",
                    src.shown, t.line
                ));
            }
        }
    }
    Ok(())
}

/// Whether object statement `statement` casts no shadow in any frame: `no_shadow` among its
/// own modifiers (not a part's), with no directive inside it that could make it conditional.
pub fn casts_no_shadow(model: &SceneModel, statement: &SceneStatement) -> bool {
    let Some((file, k)) = token_of(model, statement) else {
        return false;
    };
    let src = &model.files()[file].source;
    if !src.is_punct(k + 1, "{") {
        return false;
    }
    let close = src.close_of(k + 1).min(src.toks.len());
    let mut depth = 0usize;
    let mut found = false;
    for t in &src.toks[k + 1..close] {
        match (t.kind, t.text.as_str()) {
            (Tk::Directive, _) => return false,
            (Tk::Punct, "{") => depth += 1,
            (Tk::Punct, "}") => depth = depth.saturating_sub(1),
            (Tk::Word, "no_shadow") if depth == 1 => found = true,
            _ => {}
        }
    }
    found
}

/// The model of `statement`, a light statement of `model`'s scene, at an image of `width` x
/// `height` (its values may use the size); Err says what it could not model.
pub fn light(
    model: &SceneModel,
    statement: &SceneStatement,
    width: u32,
    height: u32,
) -> Result<Light, String> {
    let place = format!("{}:{}", statement.file.display(), statement.line);
    if !matches!(statement.kind, Kind::Light { in_object: false }) {
        return Err(format!("the light at {place} is inside an object"));
    }
    if let Some(m) = &statement.in_macro {
        return Err(format!("the light at {place} is inside macro {m}"));
    }
    let files: Vec<&SourceFile> = model.files().iter().map(|f| &*f.source).collect();
    let (file, k) = keyword_of(model, statement, "light_source")?;
    let bindings = Bindings::new(&files, &model.declared);
    let reader = Reader {
        files: &files,
        bindings: &bindings,
    };
    read_light(&reader, file, k, f64::from(width), f64::from(height))
}

/// The light whose `light_source` keyword is token `k` of file `file`.
fn read_light(r: &Reader, file: usize, k: usize, w: f64, h: f64) -> Result<Light, String> {
    let src = r.files[file];
    let place = src.place(k);
    if !src.is_punct(k + 1, "{") {
        return Err(format!("a light without braces at {place}"));
    }
    let close = src.close_of(k + 1);
    if close >= src.toks.len() {
        return Err(format!("an unclosed light at {place}"));
    }
    let at = |e: String| format!("{e} in the light at {place}");
    let vector = |i: usize| -> Result<(V3, usize), String> {
        let (e, next): (Expr, usize) = r.expr(file, i)?;
        Ok((e.eval(w, h).map_err(at)?.vector(), next))
    };
    // The location (an identifier bound once is a value, a declared light is not).
    let (location, mut i) = vector(k + 2)?;
    if let Some(d) = (k + 2..close).find(|&j| src.toks[j].kind == Tk::Directive) {
        return Err(format!(
            "#{} inside the light at {}",
            src.toks[d].text,
            src.place(d)
        ));
    }
    let mut axes: Option<(V3, V3)> = None;
    let (mut turns, mut shadowless) = (false, false);
    let mut transforms: Vec<(Modifier, V3)> = Vec::new();
    // The colour and the modifiers' values that change no shadow ray run up to the next
    // modifier.
    let next_modifier = |from: usize| {
        (from..close)
            .find(|&j| src.is_word(j) && modifier(&src.toks[j].text).is_some())
            .unwrap_or(close)
    };
    i = next_modifier(i);
    while i < close {
        let word = src.toks[i].text.as_str();
        match modifier(word).expect("a modifier") {
            Modifier::Skip => i = next_modifier(i + 1),
            Modifier::Shadowless => {
                shadowless = true;
                i += 1;
            }
            Modifier::Turns => {
                turns = true;
                i = next_modifier(i + 1);
            }
            Modifier::AreaLight => {
                let (a, j) = vector(i + 1)?;
                if !src.is_punct(j, ",") {
                    return Err(format!("area_light at {} without two axes", src.place(i)));
                }
                let (b, j) = vector(j + 1)?;
                axes = Some((a, b));
                i = next_modifier(j);
            }
            m @ (Modifier::Translate | Modifier::Rotate | Modifier::Scale) => {
                let (v, j) = vector(i + 1)?;
                transforms.push((m, v));
                i = next_modifier(j);
            }
            Modifier::Block => {
                if !src.is_punct(i + 1, "{") {
                    return Err(format!("{word} without braces at {}", src.place(i)));
                }
                i = next_modifier(src.close_of(i + 1) + 1);
            }
            Modifier::Refused => return Err(format!("{word} at {}", src.place(i))),
        }
    }
    // The points the samples lie among: the rectangle's corners, or a cube holding the sphere
    // around the location that any turn of it stays within.
    let mut points: Vec<V3> = match axes {
        None => vec![location],
        Some((a, b)) if !turns => [(-0.5, -0.5), (-0.5, 0.5), (0.5, -0.5), (0.5, 0.5)]
            .into_iter()
            .map(|(s, t)| add(location, add(scale(a, s), scale(b, t))))
            .collect(),
        Some((a, b)) => {
            let r = 0.5 * (length(a).powi(2) + length(b).powi(2)).sqrt() * (1.0 + 1e-9);
            (0..8)
                .map(|c| {
                    let d = [0, 1, 2].map(|i| if c >> i & 1 == 0 { -r } else { r });
                    add(location, d)
                })
                .collect()
        }
    };
    for (m, by) in transforms {
        for p in &mut points {
            *p = match m {
                Modifier::Translate => add(*p, by),
                Modifier::Rotate => rotate(*p, by),
                _ => [p[0] * by[0], p[1] * by[1], p[2] * by[2]],
            };
        }
    }
    if points.iter().flatten().any(|c| !c.is_finite()) {
        return Err(at("a location that is not finite".into()));
    }
    Ok(Light {
        points,
        shadowless,
        place,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lights(text: &str) -> (Result<(), String>, Vec<Result<Light, String>>) {
        let d = tempfile::tempdir().unwrap();
        let main = d.path().join("s.pov");
        std::fs::write(&main, text).unwrap();
        let model = SceneModel::read(&main, None, d.path(), &[], &[]).unwrap();
        let analysis = model.analysis(&crate::scene::analysis::Overrides::default());
        let read = (analysis.statements.iter())
            .filter(|s| matches!(s.kind, Kind::Light { .. }))
            .map(|s| light(&model, s, 320, 240))
            .collect();
        (every_light_read(&model, &analysis.statements), read)
    }

    #[test]
    fn point_and_area_lights_are_read_with_their_transformations() {
        let (all, read) = lights(
            "#declare P = <1, 2, 3>;\n\
             light_source { P, color rgb <1, 1, 1> * 0.5 fade_distance 4 fade_power 2 }\n\
             light_source { <0, 10, 0> rgb 1 area_light <2, 0, 0>, <0, 0, 2>, 3, 3 adaptive 1 \
               translate <1, 0, 0> }\n\
             light_source { 0, 1 shadowless rotate 90*z translate y }\n",
        );
        assert_eq!(all, Ok(()));
        let read: Vec<Light> = read.into_iter().map(Result::unwrap).collect();
        assert_eq!(read[0].points, [[1.0, 2.0, 3.0]]);
        assert!(!read[0].shadowless);
        let mut corners = read[1].points.clone();
        corners.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(
            corners,
            [
                [0.0, 10.0, -1.0],
                [0.0, 10.0, 1.0],
                [2.0, 10.0, -1.0],
                [2.0, 10.0, 1.0]
            ]
        );
        assert!(read[2].shadowless);
        assert_eq!(read[2].points, [[0.0, 1.0, 0.0]]);
    }

    #[test]
    fn an_orientable_area_light_is_bounded_by_a_cube() {
        let (_, read) = lights("light_source { 0, 1 area_light 2*x, 2*z, 3, 3 orient }\n");
        let l = read[0].as_ref().unwrap();
        assert_eq!(l.points.len(), 8);
        let r = 2f64.sqrt();
        assert!(l.points.iter().all(|p| p.iter().all(|c| c.abs() >= r)));
    }

    #[test]
    fn lights_the_model_cannot_hold_are_refused_by_name() {
        for (text, says) in [
            ("light_source { 0, 1 parallel point_at y }\n", "parallel"),
            ("light_source { 0, 1 cylinder }\n", "cylinder"),
            (
                "light_source { 0, 1 looks_like { sphere { 0, 1 } } }\n",
                "looks_like",
            ),
            (
                "light_source { 0, 1 matrix <1,0,0,0,1,0,0,0,1,0,0,0> }\n",
                "matrix",
            ),
            (
                "#declare A = 1;\n#declare A = 2;\nlight_source { A, 1 }\n",
                "A",
            ),
        ] {
            let (_, read) = lights(text);
            let e = read[0].as_ref().unwrap_err();
            assert!(e.contains(says), "{text}: {e}");
        }
    }

    #[test]
    fn no_shadow_counts_only_among_an_objects_own_modifiers() {
        let d = tempfile::tempdir().unwrap();
        let main = d.path().join("s.pov");
        std::fs::write(
            &main,
            "sphere { <clock, 0, 0>, 1 no_shadow }\n             union { sphere { <clock, 0, 0>, 1 no_shadow } box { 0, 1 } }\n             sphere { <clock, 0, 0>, 1 #if (clock > 1) no_shadow #end }\n             object { sphere { <clock, 0, 0>, 1 } no_shadow }\n",
        )
        .unwrap();
        let model = SceneModel::read(&main, None, d.path(), &[], &[]).unwrap();
        let analysis = model.analysis(&crate::scene::analysis::Overrides::default());
        let flags: Vec<bool> = (analysis.statements.iter())
            .filter(|s| matches!(s.kind, Kind::Object { .. }))
            .map(|s| casts_no_shadow(&model, s))
            .collect();
        assert_eq!(flags, [true, false, false, true]);
    }

    #[test]
    fn a_light_added_otherwise_is_not_read() {
        for text in [
            "#declare L = light_source { 0, 1 }\nobject { L }\n",
            "#declare L = light_source { 0, 1 }\n#declare M = L;\nlight_source { M }\n",
        ] {
            let e = lights(text).0.unwrap_err();
            assert!(e.contains("light"), "{text}: {e}");
        }
        let (all, _) = lights("union { sphere { 0, 1 } light_source { 0, 1 } }\n");
        let e = all.unwrap_err();
        assert!(e.contains("inside an object"), "{e}");
    }
}
