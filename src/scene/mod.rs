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
    let mut pending: Vec<PathBuf> = Vec::new();
    let first = cwd.join(input);
    pending.push(first.clone());
    if let Some(h) = header
        && let Some(p) = resolve_include(h, &first, cwd, library_paths)
    {
        pending.push(p);
    }
    while let Some(path) = pending.pop() {
        if facts.files.contains(&path) {
            continue;
        }
        let text = std::fs::read(&path).map_err(|source| SceneError::Read {
            path: path.clone(),
            source,
        })?;
        let text = String::from_utf8_lossy(&text);
        facts.files.push(path.clone());
        let found = scan_tokens(&tokenize(&text), &path);
        facts
            .not_window_invariant
            .extend(found.not_window_invariant);
        facts.writes_files.extend(found.writes_files);
        for (name, place) in found.includes {
            match name.and_then(|n| resolve_include(&n, &path, cwd, library_paths)) {
                Some(p) => pending.push(p),
                None => facts.unresolved_includes.push(Finding {
                    what: "#include".into(),
                    place,
                }),
            }
        }
    }
    Ok(facts)
}

/// POV-Ray looks for an include in the current directory, then along Library_Path.
fn resolve_include(
    name: &str,
    _from: &Path,
    cwd: &Path,
    library_paths: &[PathBuf],
) -> Option<PathBuf> {
    let direct = cwd.join(name);
    if direct.is_file() {
        return Some(direct);
    }
    library_paths
        .iter()
        .map(|dir| cwd.join(dir).join(name))
        .find(|p| p.is_file())
}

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
            (TokenKind::Word, "radiosity") => scan.not_window_invariant.push(Finding {
                what: "radiosity".into(),
                place: place(t),
            }),
            (TokenKind::Word, "photons") => scan.not_window_invariant.push(Finding {
                what: "photons".into(),
                place: place(t),
            }),
            (TokenKind::Word, "jitter") => scan.not_window_invariant.push(Finding {
                what: "jitter".into(),
                place: place(t),
            }),
            (TokenKind::Word, "crand") => scan.not_window_invariant.push(Finding {
                what: "crand".into(),
                place: place(t),
            }),
            (TokenKind::Word, "media") => scan.not_window_invariant.push(Finding {
                what: "media".into(),
                place: place(t),
            }),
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
}
