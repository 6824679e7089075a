//! What the scene files contain, as far as planning needs it: which files the scene reads
//! (`#include` resolved as POV-Ray resolves it), features that make stock POV-Ray's output depend
//! on how the image is split (radiosity, jitter, `crand`, media, photons), and side effects
//! (`#fopen` for writing, `save_file`). No POV-Ray runs here; POV-Ray stays the evaluator, so
//! this is a conservative scan of tokens, not an interpreter.

pub mod analysis;
mod tokens;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub use analysis::{Analysis, analyze};
pub use tokens::{Token, TokenKind, tokenize};

#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("cannot read scene file {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// A place in a scene file, for messages.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Place {
    pub file: PathBuf,
    pub line: u32,
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} line {}", self.file.display(), self.line)
    }
}

/// A feature found in the scene, with where it was found.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Finding {
    pub what: String,
    pub place: Place,
}

impl std::fmt::Display for Finding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({})", self.what, self.place)
    }
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct SceneFacts {
    /// Every scene file read, the input first.
    pub files: Vec<PathBuf>,
    /// Features that make a stock render of a window differ from the same window of a full render.
    pub not_window_invariant: Vec<Finding>,
    /// Statements that write files.
    pub writes_files: Vec<Finding>,
    /// `#include`s whose file name is computed or was not found (not followed).
    pub unresolved_includes: Vec<Finding>,
}

/// Scan `input` (and `header`, POV-Ray's `Include_Header`) and every file they include.
pub fn scan(
    input: &Path,
    header: Option<&str>,
    cwd: &Path,
    library_paths: &[PathBuf],
) -> Result<SceneFacts, SceneError> {
    let mut facts = SceneFacts::default();
    // Each file to read, with the `#include` that names it (None: the input and the header).
    let mut pending: Vec<(PathBuf, Option<Place>)> = Vec::new();
    let first = cwd.join(input);
    pending.push((first.clone(), None));
    if let Some(h) = header {
        match resolve_include(h, cwd, library_paths) {
            Some(p) => pending.push((p, None)),
            None => facts.unresolved_includes.push(Finding {
                what: format!("Include_Header \"{h}\" (file not found)"),
                place: Place {
                    file: PathBuf::from("(options)"),
                    line: 0,
                },
            }),
        }
    }
    while let Some((path, from)) = pending.pop() {
        if facts.files.contains(&path) {
            continue;
        }
        let text = match (std::fs::read(&path), from) {
            (Ok(t), _) => t,
            // POV-Ray fails on an include it cannot read only where the scene reaches it.
            (Err(e), Some(place)) => {
                facts.unresolved_includes.push(Finding {
                    what: format!("#include of {} (cannot read it: {e})", path.display()),
                    place,
                });
                continue;
            }
            (Err(source), None) => return Err(SceneError::Read { path, source }),
        };
        let text = String::from_utf8_lossy(&text);
        facts.files.push(path.clone());
        let found = scan_tokens(&tokenize(&text), &path);
        facts
            .not_window_invariant
            .extend(found.not_window_invariant);
        facts.writes_files.extend(found.writes_files);
        for (name, place) in found.includes {
            let what = match &name {
                None => "#include with a computed file name".to_string(),
                Some(n) => match resolve_include(n, cwd, library_paths) {
                    Some(p) => {
                        pending.push((p, Some(place)));
                        continue;
                    }
                    None => format!("#include \"{n}\" (file not found)"),
                },
            };
            facts.unresolved_includes.push(Finding { what, place });
        }
    }
    Ok(facts)
}

/// Where POV-Ray 3.7 finds `#include "name"` (measured with Debian's povray, cwd `.` and
/// `+L./lib`): the candidate names are tried one after another, each in the current directory
/// and then along Library_Path (entries relative to the current directory), never in the scene
/// file's own directory. A name with an extension is tried as given first, then with `.inc`
/// and `.INC` appended; a name without one is tried with `.inc` and `.INC` first, then bare
/// (so `lib/z.inc` wins over `./z` for `#include "z"`). This is the one resolver: the scan, the
/// time-dependence walk and the rewritten scene files must agree with POV-Ray and each other.
pub fn resolve_include(name: &str, cwd: &Path, library_paths: &[PathBuf]) -> Option<PathBuf> {
    let with_ext = |e: &str| format!("{name}{e}");
    let names = if Path::new(name).extension().is_some() {
        [name.to_string(), with_ext(".inc"), with_ext(".INC")]
    } else {
        [with_ext(".inc"), with_ext(".INC"), name.to_string()]
    };
    let dirs: Vec<PathBuf> = std::iter::once(cwd.to_path_buf())
        .chain(library_paths.iter().map(|d| cwd.join(d)))
        .collect();
    names
        .iter()
        .flat_map(|n| dirs.iter().map(move |d| d.join(n)))
        .find(|p| p.is_file())
}

/// Keywords of features whose stock output in a window can differ from the same window of a
/// full render (or, for photons, from the same frame rendered after other frames). Each has a
/// scene in `scenes/features/` that `tests/window_invariance.rs` renders whole and in
/// block-aligned windows; that test fails when a feature it measures as not window-invariant
/// is missing here. Measured there as window-invariant, and so not listed: focal blur,
/// dispersion, fog turbulence, averaged normals, seeded `rand`, area lights without `jitter`,
/// antialiasing jitter (`+J`).
pub const NOT_WINDOW_INVARIANT: &[&str] = &[
    "radiosity",
    "photons",
    "jitter",
    "crand",
    "media",
    "subsurface",
];

struct FileScan {
    not_window_invariant: Vec<Finding>,
    writes_files: Vec<Finding>,
    includes: Vec<(Option<String>, Place)>,
}

fn scan_tokens(tokens: &[Token], file: &Path) -> FileScan {
    let mut scan = FileScan {
        not_window_invariant: Vec::new(),
        writes_files: Vec::new(),
        includes: Vec::new(),
    };
    let place = |t: &Token| Place {
        file: file.to_path_buf(),
        line: t.line,
    };
    for (i, t) in tokens.iter().enumerate() {
        match (&t.kind, t.text.as_str()) {
            (TokenKind::Word, w) if NOT_WINDOW_INVARIANT.contains(&w) => {
                scan.not_window_invariant.push(Finding {
                    what: w.into(),
                    place: place(t),
                })
            }
            (TokenKind::Word, "save_file") => scan.writes_files.push(Finding {
                what: "save_file".into(),
                place: place(t),
            }),
            (TokenKind::Directive, "fopen") => {
                // #fopen IDENT "name" read|write|append: the mode ends the statement.
                let mode = tokens[i + 1..]
                    .iter()
                    .take(32)
                    .find(|t| {
                        t.kind == TokenKind::Word
                            && matches!(t.text.as_str(), "read" | "write" | "append")
                    })
                    .map(|t| t.text.clone())
                    .filter(|m| m != "read");
                if let Some(mode) = mode {
                    scan.writes_files.push(Finding {
                        what: format!("#fopen ... {mode}"),
                        place: place(t),
                    });
                }
            }
            (TokenKind::Directive, "include") => {
                let name = match tokens.get(i + 1) {
                    Some(n) if n.kind == TokenKind::Str => {
                        // A literal only when the statement does not go on with `concat` etc.
                        Some(n.text.clone())
                    }
                    _ => None,
                };
                scan.includes.push((name, place(t)));
            }
            _ => {}
        }
    }
    scan
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan_text(text: &str) -> FileScan {
        scan_tokens(&tokenize(text), Path::new("x.pov"))
    }

    #[test]
    fn finds_features_outside_comments_and_strings() {
        let s = scan_text(
            "// radiosity\n/* photons /* nested */ jitter */\n#debug \"media crand\"\nglobal_settings { radiosity {} }\n",
        );
        assert_eq!(s.not_window_invariant.len(), 1);
        assert_eq!(s.not_window_invariant[0].what, "radiosity");
        assert_eq!(s.not_window_invariant[0].place.line, 4);
    }

    #[test]
    fn finds_writes_but_not_reads() {
        let s = scan_text(
            "#fopen In \"data.txt\" read\n# fopen Out concat(\"a\",\"b\") write\n#fopen L \"log\" append\n",
        );
        let whats: Vec<_> = s.writes_files.iter().map(|f| f.what.as_str()).collect();
        assert_eq!(whats, ["#fopen ... write", "#fopen ... append"]);
        assert_eq!(s.writes_files[0].place.line, 2);
    }

    #[test]
    fn includes_with_literal_and_computed_names() {
        let s = scan_text("#include \"colors.inc\"\n#include concat(\"a\", \".inc\")\n");
        assert_eq!(s.includes.len(), 2);
        assert_eq!(s.includes[0].0.as_deref(), Some("colors.inc"));
        assert_eq!(s.includes[1].0, None);
    }

    /// The order measured with Debian's POV-Ray 3.7 (`+L./lib`, names given without and with
    /// an extension): `.inc` and `.INC` before the bare name, each name in the current
    /// directory before Library_Path, never in the scene file's directory.
    #[test]
    fn includes_resolve_as_povray_resolves_them() {
        let d = tempfile::tempdir().unwrap();
        let lib = d.path().join("lib");
        let sub = d.path().join("sub");
        std::fs::create_dir_all(&lib).unwrap();
        std::fs::create_dir_all(&sub).unwrap();
        let libs = [PathBuf::from("lib")];
        let find = |n: &str| resolve_include(n, d.path(), &libs);
        let touch = |p: &Path| std::fs::write(p, "").unwrap();
        touch(&d.path().join("z"));
        touch(&lib.join("z.INC"));
        assert_eq!(find("z"), Some(lib.join("z.INC")), "an extension first");
        touch(&d.path().join("z.inc"));
        assert_eq!(find("z"), Some(d.path().join("z.inc")), "the cwd first");
        touch(&d.path().join("x.inc"));
        touch(&d.path().join("x.inc.inc"));
        assert_eq!(
            find("x.inc"),
            Some(d.path().join("x.inc")),
            "as given first"
        );
        touch(&lib.join("y.inc"));
        assert_eq!(find("y"), Some(lib.join("y.inc")), "Library_Path");
        touch(&sub.join("w.inc"));
        assert_eq!(find("w.inc"), None, "never the scene's own directory");
    }

    #[test]
    fn unfollowed_includes_are_collected_with_why() {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(
            d.path().join("s.pov"),
            "#declare N = concat(\"a\", \".inc\");\n#include N\n#include \"missing.inc\"\n#include \"here\"\n",
        )
        .unwrap();
        std::fs::write(d.path().join("here.inc"), "#fopen F \"x\" append\n").unwrap();
        let facts = scan(Path::new("s.pov"), None, d.path(), &[]).unwrap();
        let whats: Vec<_> = facts
            .unresolved_includes
            .iter()
            .map(|f| (f.what.as_str(), f.place.line))
            .collect();
        assert_eq!(
            whats,
            [
                ("#include with a computed file name", 2),
                ("#include \"missing.inc\" (file not found)", 3)
            ]
        );
        assert_eq!(facts.writes_files.len(), 1, "here.inc is followed");
    }
}
