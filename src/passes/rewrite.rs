//! Rewriting the user's scene files into a variant: every file of the scene model is copied into
//! a private directory with its edits applied, and `#include`s of those files point at the
//! copies (POV-Ray resolves includes against the working directory and Library_Path, never
//! against the including file's directory, so the copies must be named absolutely). The text
//! and the includes' targets are the model's: this module reads no scene file.

use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use super::{FRAME_MARKER, templates};
use crate::scene::SceneModel;
use crate::scene::analysis::lexer::{SourceFile, Tk};
use crate::scene::analysis::{Analysis, Kind};

/// Which scene to write.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Variant {
    /// The static scene: every dynamic object removed.
    Static,
    /// The full scene, each dynamic object also printing its bounding box, each frame ending with
    /// a marker in the debug stream.
    Extents,
    /// The static scene plus the DOBs in `dobs` (an include file pipov wrote); `alone`: every
    /// other object and light removed too, so that the camera sees the DOBs alone (in the
    /// scene's atmosphere and global settings).
    Probe { dobs: PathBuf, alone: bool },
}

pub(super) enum Edit {
    /// Put text before and after, on the same lines (so later line numbers do not move).
    Wrap { before: String, after: String },
    /// Replace with this text (an include's file name).
    Replace(String),
}

/// `e`, naming the file it is about (a full scratch disk must say which disk).
fn at(e: std::io::Error, path: &Path) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("{}: {e}", path.display()))
}

/// Write `variant` of the scene (`analysis` is the model's) into `dir`; returns the main file
/// (named as the user's input, so POV-Ray names its output files as in a stock run).
pub fn write_variant(
    model: &SceneModel,
    analysis: &Analysis,
    variant: &Variant,
    dir: &Path,
) -> std::io::Result<PathBuf> {
    let mut edits: HashMap<PathBuf, Vec<(Range<usize>, Edit)>> = HashMap::new();
    for s in &analysis.statements {
        if matches!(s.kind, Kind::Camera | Kind::Light { .. }) && *variant == Variant::Extents {
            // Which camera and light statements run in each frame (a camera cut, say).
            edits.entry(s.file.clone()).or_default().push((
                s.bytes.clone(),
                Edit::Wrap {
                    before: format!("#debug \"\\n{}{}@@\\n\" ", super::VIEW_MARKER, s.id),
                    after: String::new(),
                },
            ));
            continue;
        }
        let alone = matches!(variant, Variant::Probe { alone: true, .. });
        let hidden = match s.kind {
            Kind::Object { .. } => s.dynamic.is_some() || alone,
            // A light inside an object goes with its object.
            Kind::Light { in_object } => alone && !in_object,
            Kind::Camera | Kind::Global { .. } => false,
        };
        if !hidden {
            continue;
        }
        let edit = match variant {
            // Declared, not added: the statement is still evaluated, so whatever it changes for
            // later statements (identifiers it declares, `rand` streams it draws from) is as in
            // the real scene, but its object is not in the scene. Inside a macro body too: a
            // macro called as a statement adds its objects with no statement of its own. Where
            // the macro is also expanded in a static context, the extents pass still prints a
            // box for that expansion, so its pixels are marked and re-rendered; where it is used
            // in an expression, the declaration leaves the expression empty, POV-Ray stops with
            // a parse error, and pipov renders completely.
            Variant::Static | Variant::Probe { .. } => Edit::Wrap {
                before: format!("#declare Pipov_Hidden{} = ", s.id),
                after: String::new(),
            },
            Variant::Extents => {
                // The wrapped object is added back, so it works wherever the statement stood.
                let t = templates::EXTENT
                    .replace('\n', " ")
                    .replace("{ID}", &s.id.to_string());
                let (before, after) = t
                    .split_once("{STATEMENT}")
                    .expect("the template has a slot");
                Edit::Wrap {
                    before: before.to_string(),
                    after: format!(" {}", after.trim_end()),
                }
            }
        };
        edits
            .entry(s.file.clone())
            .or_default()
            .push((s.bytes.clone(), edit));
    }
    let tail = match variant {
        Variant::Static => String::new(),
        Variant::Extents => {
            debug_assert!(templates::FRAME_END.contains(FRAME_MARKER.trim()));
            format!("\n{}", templates::FRAME_END)
        }
        Variant::Probe { dobs, .. } => format!("\n#include \"{}\"\n", dobs.display()),
    };
    write_copies(model, edits, &tail, dir)
}

/// Copy the model's files (the input first) into `dir` with `edits` applied and `tail`
/// appended to the input, every literal `#include` of one of them pointing at its copy;
/// returns the input's copy (named as the user's input, so POV-Ray names its output files as
/// in a stock run). The text is the model's: no scene file is read again.
pub(super) fn write_copies(
    model: &SceneModel,
    mut edits: HashMap<PathBuf, Vec<(Range<usize>, Edit)>>,
    tail: &str,
    dir: &Path,
) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(dir.join("files")).map_err(|e| at(e, &dir.join("files")))?;
    let files = model.files();
    let main = files
        .first()
        .ok_or_else(|| std::io::Error::other("no scene files"))?;
    let copy_of = |i: usize| -> PathBuf {
        let f = &files[i].source.path;
        if i == 0 {
            dir.join(f.file_name().unwrap_or_default())
        } else {
            dir.join("files").join(format!(
                "{i}-{}",
                f.file_name().unwrap_or_default().to_string_lossy()
            ))
        }
    };
    for (i, file) in files.iter().enumerate() {
        let src = &file.source;
        // The bytes as they are: the statements' ranges are byte ranges of the file, and a
        // string in another encoding (a `text` object's) must reach POV-Ray unchanged.
        let mut file_edits = edits.remove(&src.path).unwrap_or_default();
        for (k, range) in include_literals(src) {
            if let Some(crate::scene::scene_model::Target::File(g)) = model.include(i, k) {
                let copy = copy_of(*g).to_string_lossy().into_owned();
                file_edits.push((range, Edit::Replace(copy)));
            }
        }
        let mut out = apply(&src.bytes, file_edits);
        if i == 0 {
            out.extend_from_slice(tail.as_bytes());
        }
        let copy = copy_of(i);
        std::fs::write(&copy, out).map_err(|e| at(e, &copy))?;
    }
    debug_assert!(main.root);
    Ok(copy_of(0))
}

fn apply(text: &[u8], mut edits: Vec<(Range<usize>, Edit)>) -> Vec<u8> {
    edits.sort_by_key(|(r, _)| r.start);
    let mut out = Vec::with_capacity(text.len() + 256);
    let mut at = 0;
    for (range, edit) in edits {
        if range.start < at || range.end > text.len() {
            // Overlapping edits cannot happen for outermost statements; keep the text as is.
            continue;
        }
        out.extend_from_slice(&text[at..range.start]);
        let body = &text[range.clone()];
        match edit {
            Edit::Wrap { before, after } => {
                out.extend_from_slice(before.as_bytes());
                out.extend_from_slice(body);
                out.extend_from_slice(after.as_bytes());
            }
            Edit::Replace(t) => out.extend_from_slice(t.as_bytes()),
        }
        at = range.end;
    }
    out.extend_from_slice(&text[at..]);
    out
}

/// The string literals of `#include "name"` directives as the scene's one lexer reads them (so
/// every include the walk followed is pointed at its copy): the token of each `#include` and
/// the byte range inside the quotes.
fn include_literals(src: &SourceFile) -> Vec<(usize, Range<usize>)> {
    let (toks, text) = (&src.toks, &src.bytes);
    toks.windows(2)
        .enumerate()
        .filter(|(_, w)| {
            w[0].kind == Tk::Directive && w[0].text == "include" && w[1].kind == Tk::Str
        })
        .map(|(k, w)| {
            let b = &w[1].bytes;
            let closed = b.len() >= 2 && text[b.end - 1] == b'"';
            (k, b.start + 1..b.end - usize::from(closed))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names of a text's include literals, as [`include_literals`] delimits them.
    fn literals(t: &str) -> Vec<String> {
        let src = SourceFile::new("x.pov".into(), "x.pov".into(), t.as_bytes());
        include_literals(&src)
            .into_iter()
            .map(|(_, r)| t[r].to_string())
            .collect()
    }

    #[test]
    fn include_literals_outside_comments() {
        let t = "// #include \"no.inc\"\n#include \"a.inc\"\n/* #include \"b\" */ # include \"c.inc\"\n#declare S = \"#include \\\"x\\\"\";";
        assert_eq!(literals(t), ["a.inc", "c.inc"]);
    }

    #[test]
    fn edits_keep_lines() {
        let t = "a\nsphere { 0,\n 1 }\nb";
        let r = t.find("sphere").unwrap()..t.find('}').unwrap() + 1;
        let out = apply(
            t.as_bytes(),
            vec![(
                r,
                Edit::Wrap {
                    before: "#declare X = ".into(),
                    after: " #debug \"x\"".into(),
                },
            )],
        );
        assert_eq!(out, b"a\n#declare X = sphere { 0,\n 1 } #debug \"x\"\nb");
    }

    /// The walk follows what the lexer reads as an include, so the copies must be found by the
    /// same rules: a comment or a newline between `#`, `include` and the name is allowed.
    #[test]
    fn include_literals_follow_the_lexer() {
        let t =
            "#include /* c */ \"a.inc\"\n#\ninclude\n\"b.inc\"\ninclude \"c.inc\"\n#include \"open";
        assert_eq!(literals(t), ["a.inc", "b.inc", "c.inc", "open"]);
    }

    /// A file in another encoding is copied byte for byte around the edits (a Latin-1 `text`
    /// object must render the same letters as in the user's file).
    #[test]
    fn edits_keep_bytes_that_are_not_utf8() {
        let t = b"text { ttf \"x.ttf\" \"caf\xe9\" 1, 0 }\nsphere { 0, 1 }";
        let at = t.windows(6).position(|w| w == b"sphere").unwrap();
        let out = apply(
            t,
            vec![(
                at..t.len(),
                Edit::Wrap {
                    before: "#declare H = ".into(),
                    after: String::new(),
                },
            )],
        );
        let mut want = t[..at].to_vec();
        want.extend_from_slice(b"#declare H = sphere { 0, 1 }");
        assert_eq!(out, want);
    }
}
