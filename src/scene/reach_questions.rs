//! The questions the scan leaves about control flow, for POV-Ray to answer (the reach probe): an
//! in-order finding (a `#fopen ... write|append`, an `#include` the scan cannot follow) that sits
//! in the body of a macro the scene mentions, inside an `#if`/`#while`/`#switch`/... block, or
//! in a file included from such a place, may or may not run. This module only finds those
//! statements and their bytes; it evaluates nothing (whether they run is POV-Ray's answer, see
//! `passes::reach_markers` and docs/DESIGN.md, "Asking POV-Ray").

use std::collections::HashSet;
use std::ops::Range;

use serde::{Deserialize, Serialize};

use super::analysis::lexer::{SourceFile, Tk};
use super::scene_model::Target;
use super::{Finding, SceneFacts, SceneModel};

/// A statement whose running POV-Ray is asked about.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Question {
    /// Its number in the probe's markers.
    pub id: usize,
    /// The scan's finding (its file and line).
    pub finding: Finding,
    /// The whole statement's bytes in its file: `#fopen ID NAME MODE`, or `#include NAME`.
    pub bytes: Range<usize>,
}

/// The statements of `facts`' in-order findings (file writes and unfollowed includes) in the
/// files of `model`, each of which may or may not run. `Err` says why the in-order answer
/// stands without asking: a statement that runs whenever the scene is parsed (at the top
/// level, outside every block, of a file POV-Ray reads first, the input or the
/// `Include_Header`, or of a file included from such a place), a `save_file`, a missing
/// `Include_Header`, or a statement this module cannot delimit. `Ok` of nothing: there is
/// nothing to ask.
pub fn questions(model: &SceneModel, facts: &SceneFacts) -> Result<Vec<Question>, String> {
    let always = always_parsed(model);
    let mut out: Vec<Question> = Vec::new();
    let findings = facts
        .writes_files
        .iter()
        .map(|f| (f, true))
        .chain(facts.unresolved_includes.iter().map(|f| (f, false)));
    for (finding, write) in findings {
        if write && !finding.what.starts_with("#fopen") {
            return Err(format!(
                "{finding} is not a statement that can be asked about"
            ));
        }
        let file = model
            .index_of(&finding.place.file)
            .ok_or_else(|| format!("{finding}: not a file of the scene"))?;
        let src = &model.files()[file].source;
        let on_line = statements_on_line(model, file, finding.place.line, write)?;
        if on_line.is_empty() {
            return Err(format!("{finding}: the statement was not found"));
        }
        for (i, bytes) in on_line {
            if always.contains(&file) && !enclosed(src, i) {
                return Err(format!("{finding} runs whenever the scene is parsed"));
            }
            if !out
                .iter()
                .any(|q| q.finding.place.file == src.path && q.bytes == bytes)
            {
                out.push(Question {
                    id: out.len(),
                    finding: finding.clone(),
                    bytes,
                });
            }
        }
    }
    Ok(out)
}

/// Whether the `#include` at token `i` of file `f` is followed (its file is one of the scene's).
fn followed(model: &SceneModel, f: usize, i: usize) -> Option<usize> {
    match model.include(f, i) {
        Some(Target::File(g)) => Some(*g),
        _ => None,
    }
}

/// The statements of the kind of a finding on `line` of file `f`: `#fopen`s for writing or
/// appending, or `#include`s that are not followed; (token index, bytes) of each.
fn statements_on_line(
    model: &SceneModel,
    f: usize,
    line: u32,
    write: bool,
) -> Result<Vec<(usize, Range<usize>)>, String> {
    let src = &model.files()[f].source;
    let mut out = Vec::new();
    for (i, t) in src.toks.iter().enumerate() {
        if t.line != line || t.kind != Tk::Directive {
            continue;
        }
        if write && t.text == "fopen" {
            // The mode ends the statement, as in the scan.
            let mode = src.toks[i + 1..].iter().take(32).position(|t| {
                t.kind == Tk::Word && matches!(t.text.as_str(), "read" | "write" | "append")
            });
            if let Some(k) = mode.map(|m| i + 1 + m)
                && src.toks[k].text != "read"
            {
                out.push((i, t.bytes.start..src.toks[k].bytes.end));
            }
        } else if !write && t.text == "include" {
            let Some(name) = src.toks.get(i + 1) else {
                return Err(format!("{}: an #include without a name", src.full_place(i)));
            };
            let end = match name.kind {
                Tk::Str if followed(model, f, i).is_some() => continue,
                Tk::Str => i + 1,
                // An identifier, a function or macro call, an array element.
                Tk::Word => {
                    let mut end = i + 1;
                    while src.is_punct(end + 1, "(") || src.is_punct(end + 1, "[") {
                        end = src.close_of(end + 1);
                        if end >= src.toks.len() {
                            return Err(format!("{}: an unclosed bracket", src.full_place(i)));
                        }
                    }
                    end
                }
                _ => {
                    return Err(format!(
                        "{}: an #include whose name cannot be delimited",
                        src.full_place(i)
                    ));
                }
            };
            out.push((i, t.bytes.start..src.toks[end].bytes.end));
        }
    }
    Ok(out)
}

/// Whether token `i` is inside a directive block (`#if`, `#while`, `#macro`, ...).
fn enclosed(src: &SourceFile, i: usize) -> bool {
    src.blocks.iter().any(|(&open, b)| open < i && i < b.end)
}

/// The files (indices into the model's) POV-Ray reads whenever it parses the scene: the roots,
/// and again and again the files they include by a literal name outside every block.
fn always_parsed(model: &SceneModel) -> HashSet<usize> {
    let files = model.files();
    let mut always: HashSet<usize> = (0..files.len()).filter(|&f| files[f].root).collect();
    let mut todo: Vec<usize> = always.iter().copied().collect();
    while let Some(f) = todo.pop() {
        let src = &files[f].source;
        for (i, t) in src.toks.iter().enumerate() {
            if t.kind != Tk::Directive || t.text != "include" || enclosed(src, i) {
                continue;
            }
            if let Some(g) = followed(model, f, i)
                && always.insert(g)
            {
                todo.push(g);
            }
        }
    }
    always
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn asked(files: &[(&str, &str)]) -> Result<Vec<(u32, String)>, String> {
        let d = tempfile::tempdir().unwrap();
        for (name, text) in files {
            std::fs::write(d.path().join(name), text).unwrap();
        }
        let model = SceneModel::read(Path::new("s.pov"), None, d.path(), &[], &[]).unwrap();
        let facts = &model.facts;
        let texts: Vec<String> = facts
            .files
            .iter()
            .map(|f| std::fs::read_to_string(f).unwrap())
            .collect();
        let qs = questions(&model, facts)?;
        Ok(qs
            .iter()
            .map(|q| {
                let file = facts.files.iter().position(|f| *f == q.finding.place.file);
                let text = &texts[file.unwrap()];
                (q.finding.place.line, text[q.bytes.clone()].to_string())
            })
            .collect())
    }

    #[test]
    fn a_guarded_fopen_is_asked_about_with_its_whole_statement() {
        let got = asked(&[(
            "s.pov",
            "#macro W(N)\n #if (N != \"\") #fopen F N write #write (F, 1) #fclose F #end\n#end\nW(\"\")\n",
        )]);
        assert_eq!(got, Ok(vec![(2, "#fopen F N write".to_string())]));
    }

    #[test]
    fn a_statement_at_the_top_level_is_not_asked_about() {
        let top = asked(&[("s.pov", "#fopen F \"x\" append\n")]);
        assert!(top.unwrap_err().contains("whenever"));
        // Nor in a file included from the top level...
        let inc = asked(&[
            ("s.pov", "#include \"a.inc\"\n"),
            ("a.inc", "#include concat(\"b\", \".inc\")\n"),
        ]);
        assert!(inc.unwrap_err().contains("whenever"));
        // ... but in one included from inside a block.
        let cond = asked(&[
            ("s.pov", "#if (clock > 2)\n#include \"a.inc\"\n#end\n"),
            ("a.inc", "#include concat(\"b\", \".inc\")\n"),
        ]);
        assert_eq!(
            cond,
            Ok(vec![(1, "#include concat(\"b\", \".inc\")".to_string())])
        );
    }

    #[test]
    fn unfollowed_includes_are_delimited_and_followed_ones_left_alone() {
        let got = asked(&[
            (
                "s.pov",
                "#macro P(S)\n #include \"missing.inc\" #include \"a.inc\"\n #include Names[1] #include N\n#end\nP(1)\n",
            ),
            ("a.inc", "\n"),
        ]);
        assert_eq!(
            got,
            Ok(vec![
                (2, "#include \"missing.inc\"".to_string()),
                (3, "#include Names[1]".to_string()),
                (3, "#include N".to_string()),
            ])
        );
    }

    #[test]
    fn save_file_is_not_asked_about() {
        let got = asked(&[(
            "s.pov",
            "#if (clock > 2) global_settings { radiosity { save_file \"r\" } } #end\n",
        )]);
        assert!(got.unwrap_err().contains("save_file"));
    }
}
