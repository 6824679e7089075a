//! The reach probe's scene: private copies of every scene file in which each statement asked
//! about (`scene::reach_questions::Question`) is replaced by a `#debug` marker carrying the run's
//! nonce and the statement's id, so that it never executes and POV-Ray says whether it was reached;
//! the input ends with a marker per frame, so that a frame parsed to its end is known. And
//! reading POV-Ray's answer back from the debug stream. Runs nothing.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::hash::{BuildHasher, Hasher};
use std::ops::Range;
use std::path::{Path, PathBuf};

use super::rewrite::{Edit, write_copies};
use super::templates;
use crate::scene::SceneModel;
use crate::scene::analysis::lexer::{SourceFile, Tk};
use crate::scene::reach_questions::Question;

/// Starts the marker of a statement reached.
const MARK: &str = "@@pipov-reach ";
/// Starts the marker of a frame parsed to its end.
const END: &str = "@@pipov-reach-end ";

/// A fresh random nonce (the scene cannot print a marker it does not know).
pub fn reach_nonce() -> String {
    let random = std::collections::hash_map::RandomState::new()
        .build_hasher()
        .finish();
    let time = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64);
    format!(
        "{:016x}",
        random ^ time.rotate_left(17) ^ u64::from(std::process::id())
    )
}

/// Write the probe's copies of the model's files (the input first) into `dir`; returns the
/// input's copy.
pub fn write_reach(
    model: &SceneModel,
    questions: &[Question],
    nonce: &str,
    dir: &Path,
) -> std::io::Result<PathBuf> {
    let mut edits: HashMap<PathBuf, Vec<(Range<usize>, Edit)>> = HashMap::new();
    for q in questions {
        let src = model.source(&q.finding.place.file).ok_or_else(|| {
            std::io::Error::other(format!("{}: not a file of the scene", q.finding))
        })?;
        let lines = src
            .bytes
            .get(q.bytes.clone())
            .map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count());
        let mark = templates::REACH_MARK
            .trim_end()
            .replace("{NONCE}", nonce)
            .replace("{ID}", &q.id.to_string());
        // The same number of lines, so that POV-Ray's messages keep the user's line numbers.
        edits
            .entry(q.finding.place.file.clone())
            .or_default()
            .push((q.bytes.clone(), Edit::Replace(mark + &"\n".repeat(lines))));
    }
    let tail = format!("\n{}", templates::REACH_END.replace("{NONCE}", nonce));
    let main = write_copies(model, edits, &tail, dir)?;
    check_copies(dir, model, questions.len(), nonce)?;
    Ok(main)
}

/// A statement left in place would run for real: every statement asked about must have become
/// its marker, and no copy may include a user's file (which holds the statements as they are).
fn check_copies(
    dir: &Path,
    model: &SceneModel,
    markers: usize,
    nonce: &str,
) -> std::io::Result<()> {
    let files = model.paths();
    let mut copies: Vec<PathBuf> = Vec::new();
    for d in [dir.to_path_buf(), dir.join("files")] {
        for e in std::fs::read_dir(&d)? {
            let p = e?.path();
            if p.is_file() {
                copies.push(p);
            }
        }
    }
    let mut found = 0;
    for copy in &copies {
        let text = std::fs::read(copy)?;
        let src = SourceFile::new(copy.clone(), copy.display().to_string(), &text);
        for (i, t) in src.toks.iter().enumerate() {
            if t.kind == Tk::Str && t.text.starts_with(&format!("\\n{MARK}{nonce} ")) {
                found += 1;
            }
            let user_file = (t.kind == Tk::Directive && t.text == "include")
                .then(|| src.toks.get(i + 1))
                .flatten()
                .filter(|n| n.kind == Tk::Str)
                .and_then(|n| {
                    crate::scene::resolve_include(&n.text, &model.cwd, &model.library_paths)
                })
                .filter(|p| files.contains(p));
            if let Some(p) = user_file {
                return Err(std::io::Error::other(format!(
                    "{} still includes {}",
                    copy.display(),
                    p.display()
                )));
            }
        }
    }
    match found == markers {
        true => Ok(()),
        false => Err(std::io::Error::other(format!(
            "{found} of {markers} statements were replaced"
        ))),
    }
}

/// What the probe's debug streams say.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ReachAnswer {
    /// Each statement reached, with the frames it was reached in (`frame_number`; 0 for a
    /// still).
    pub reached: BTreeMap<usize, BTreeSet<i64>>,
    /// The frames parsed to their end.
    pub ended: BTreeSet<i64>,
}

/// Read the markers carrying `nonce` from the debug stream of one run of the frames from
/// `first` on, in order (a still: 0), ended or not: a statement reached after the last frame
/// that ended was reached in the frame after it.
pub fn read_reach(text: &str, nonce: &str, first: i64, answer: &mut ReachAnswer) {
    let field = |line: &str, start: &str| -> Option<String> {
        let rest = line.trim().strip_prefix(start)?.strip_prefix(nonce)?;
        Some(rest.trim().strip_suffix("@@")?.trim().to_string())
    };
    let mut frame = first;
    for line in text.lines() {
        if let Some(ended) = field(line, END).and_then(|f| f.parse::<i64>().ok()) {
            answer.ended.insert(ended);
            frame = ended + 1;
        } else if let Some(id) = field(line, MARK).and_then(|i| i.parse::<usize>().ok()) {
            answer.reached.entry(id).or_default().insert(frame);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Finding, Place};

    #[test]
    fn statements_are_replaced_by_markers_on_the_same_lines() {
        let d = tempfile::tempdir().unwrap();
        let main = d.path().join("s.pov");
        let inc = d.path().join("w.inc");
        let text = "#macro W(N)\n #if (N != \"\") #fopen F N\n  write #end\n#end\nW(\"\")\n";
        std::fs::write(&inc, text).unwrap();
        std::fs::write(&main, "#include \"w.inc\"\nsphere { 0, 1 }\n").unwrap();
        let start = text.find("#fopen").unwrap();
        let q = Question {
            id: 7,
            finding: Finding {
                what: "#fopen ... write".into(),
                place: Place {
                    file: inc.clone(),
                    line: 2,
                },
            },
            bytes: start..text.find("write").unwrap() + 5,
        };
        let out = d.path().join("probe");
        let model = SceneModel::read(&main, None, d.path(), &[], &[]).unwrap();
        // The copies are written from the model's text, not from the files.
        std::fs::remove_file(&inc).unwrap();
        let copy = write_reach(&model, &[q], "abc", &out).unwrap();
        let copied = std::fs::read_to_string(&copy).unwrap();
        let inc_copy = out.join("files/1-w.inc");
        assert!(
            copied.starts_with(&format!("#include \"{}\"\n", inc_copy.display())),
            "{copied}"
        );
        assert!(copied.contains("@@pipov-reach-end abc "), "{copied}");
        let w = std::fs::read_to_string(&inc_copy).unwrap();
        assert_eq!(
            w,
            "#macro W(N)\n #if (N != \"\") #debug \"\\n@@pipov-reach abc 7@@\\n\"\n #end\n#end\nW(\"\")\n"
        );
    }

    /// A statement that could not be replaced would run for real: the probe is not written.
    #[test]
    fn every_statement_must_become_its_marker() {
        let d = tempfile::tempdir().unwrap();
        let main = d.path().join("s.pov");
        let text = "#if (clock > 2) #fopen F \"x\" write #end\n";
        std::fs::write(&main, text).unwrap();
        let start = text.find("#fopen").unwrap();
        let q = |id| Question {
            id,
            finding: Finding {
                what: "#fopen ... write".into(),
                place: Place {
                    file: main.clone(),
                    line: 1,
                },
            },
            bytes: start..start + 20,
        };
        let out = d.path().join("probe");
        let model = SceneModel::read(&main, None, d.path(), &[], &[]).unwrap();
        let e = write_reach(&model, &[q(0), q(1)], "n", &out);
        assert!(e.unwrap_err().to_string().contains("1 of 2"));
        assert!(write_reach(&model, &[q(0)], "n", &out).is_ok());
    }

    #[test]
    fn markers_are_read_per_frame_and_only_with_the_nonce() {
        let mut a = ReachAnswer::default();
        let text = "\n@@pipov-reach n1 0@@\nscene text\n@@pipov-reach-end n1 3@@\n\
                    @@pipov-reach n2 1@@\n@@pipov-reach-end n1 4@@\n@@pipov-reach n1 1@@\n";
        read_reach(text, "n1", 3, &mut a);
        assert_eq!(a.ended, BTreeSet::from([3, 4]));
        assert_eq!(a.reached[&0], BTreeSet::from([3]));
        // In frame 5, which did not end.
        assert_eq!(a.reached[&1], BTreeSet::from([5]));
        assert_eq!(a.reached.len(), 2);
    }
}
