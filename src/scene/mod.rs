//! What the scene files contain, as far as planning needs it: which files the scene reads
//! (`#include` resolved as POV-Ray resolves it), features that make stock POV-Ray's output depend
//! on how the image is split (radiosity, jitter, `crand`, media, photons), and side effects
//! (`#fopen` for writing, `save_file`). No POV-Ray runs here; POV-Ray stays the evaluator, so
//! this is a conservative scan of tokens, not an interpreter.

pub mod analysis;

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use analysis::lexer::{SourceFile, Tk, Tok};
pub use analysis::{Analysis, analyze};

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
    /// Findings left out because they are in the body of a macro that cannot run, or (features,
    /// not directives) in a declaration the scene never uses.
    #[serde(default)]
    pub unreached: Vec<Finding>,
}

/// Scan `input` (and `header`, POV-Ray's `Include_Header`) and every file they include.
pub fn scan(
    input: &Path,
    header: Option<&str>,
    cwd: &Path,
    library_paths: &[PathBuf],
) -> Result<SceneFacts, SceneError> {
    let mut facts = SceneFacts::default();
    let mut not_window_invariant: Vec<Tagged<Finding>> = Vec::new();
    let mut writes_files: Vec<Tagged<Finding>> = Vec::new();
    let mut unresolved: Vec<Tagged<Finding>> = Vec::new();
    let mut mentions: HashSet<Tagged<String>> = HashSet::new();
    let mut macros: HashSet<String> = HashSet::new();
    // Each file to read, with the `#include` that names it (None: the input and the header).
    let mut pending: Vec<(PathBuf, Option<Place>)> = Vec::new();
    let first = resolve_input(input, cwd, library_paths).unwrap_or_else(|| cwd.join(input));
    pending.push((first, None));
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
        facts.files.push(path.clone());
        let src = SourceFile::new(path.clone(), path.display().to_string(), &text);
        let found = scan_tokens(&src.toks, &path);
        not_window_invariant.extend(found.not_window_invariant);
        writes_files.extend(found.writes_files);
        mentions.extend(found.mentions);
        macros.extend(found.macros);
        for ((name, place), inside) in found.includes {
            let what = match &name {
                None => "#include with a computed file name".to_string(),
                Some(n) => match resolve_include(n, cwd, library_paths) {
                    // Followed even from a macro that never runs: conservative.
                    Some(p) => {
                        pending.push((p, Some(place)));
                        continue;
                    }
                    None => format!("#include \"{n}\" (file not found)"),
                },
            };
            unresolved.push((Finding { what, place }, inside));
        }
    }
    // What sits in the body of a macro that cannot run, or in a declaration the scene never
    // uses, cannot take effect.
    let reached = reachable_names(&mentions, &macros);
    let mut keep = |v: Vec<Tagged<Finding>>, value: bool| -> Vec<Finding> {
        let mut kept = Vec::new();
        for (f, ctx) in v {
            let needs = if value {
                ctx.for_value()
            } else {
                ctx.for_running()
            };
            match needs {
                Some(u) if !reached.contains(u) => {
                    let why = if ctx.declaration.as_ref() == Some(u) {
                        format!("in the declaration of {u}, which the scene never uses")
                    } else {
                        format!("in macro {u}, which the scene never invokes")
                    };
                    facts.unreached.push(Finding {
                        what: format!("{} {why}", f.what),
                        place: f.place,
                    });
                }
                _ => kept.push(f),
            }
        }
        kept
    };
    let nwi = keep(not_window_invariant, true);
    let writes = keep(writes_files, false);
    let unresolved = keep(unresolved, false);
    facts.not_window_invariant = nwi;
    facts.writes_files = writes;
    // Before the ones the loop above found: a missing header comes first.
    facts.unresolved_includes.extend(unresolved);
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
    resolve(name, [".inc", ".INC"], cwd, library_paths)
}

/// Where POV-Ray 3.7 finds the scene file itself (`+I`, `Input_File_Name`): as an include, with
/// `.pov` and `.POV` for extensions (measured: `+Id` reads `lib/d.pov` before `./d`, `+Id.pov`
/// reads `./d.pov`, then `lib/d.pov`).
pub fn resolve_input(input: &Path, cwd: &Path, library_paths: &[PathBuf]) -> Option<PathBuf> {
    match input.to_str() {
        Some(name) => resolve(name, [".pov", ".POV"], cwd, library_paths),
        None => Some(cwd.join(input)).filter(|p| p.is_file()),
    }
}

fn resolve(name: &str, exts: [&str; 2], cwd: &Path, library_paths: &[PathBuf]) -> Option<PathBuf> {
    let with_ext = |e: &str| format!("{name}{e}");
    let names = if Path::new(name).extension().is_some() {
        [name.to_string(), with_ext(exts[0]), with_ext(exts[1])]
    } else {
        [with_ext(exts[0]), with_ext(exts[1]), name.to_string()]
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

/// Where a token sits: the body of the innermost macro, and the innermost declaration within
/// that body whose extent is certain (`#declare NAME = WORD { ... }`, to its closing brace).
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash)]
struct Ctx {
    macro_body: Option<String>,
    declaration: Option<String>,
}

impl Ctx {
    /// What must be reachable for a feature here to count: a declaration's value only matters
    /// where it is used.
    fn for_value(&self) -> Option<&String> {
        self.declaration.as_ref().or(self.macro_body.as_ref())
    }

    /// What must be reachable for a directive here to run: a declaration's right-hand side runs
    /// when the declaration does, used or not, with every directive and macro call in it.
    fn for_running(&self) -> Option<&String> {
        self.macro_body.as_ref()
    }
}

/// A finding, and where it sits.
type Tagged<T> = (T, Ctx);

struct FileScan {
    not_window_invariant: Vec<Tagged<Finding>>,
    writes_files: Vec<Tagged<Finding>>,
    includes: Vec<Tagged<(Option<String>, Place)>>,
    /// Every word, with where it sits: a macro runs, and a declaration counts, only where its
    /// name is mentioned where code runs.
    mentions: HashSet<Tagged<String>>,
    /// The names of the macros this file defines.
    macros: HashSet<String>,
}

/// Directives that open a block closed by `#end`.
const BLOCKS: &[&str] = &["if", "ifdef", "ifndef", "while", "for", "switch", "macro"];

/// `#declare NAME = WORD {` (or `#local`) at `i`: the name and the index of the closing brace.
fn declaration_extent(tokens: &[Tok], i: usize) -> Option<(String, usize)> {
    let is = |k: usize, kind: Tk, text: Option<&str>| {
        tokens
            .get(k)
            .is_some_and(|t| t.kind == kind && text.is_none_or(|x| t.text == x))
    };
    let d = &tokens[i];
    if d.kind != Tk::Directive || !matches!(d.text.as_str(), "declare" | "local") {
        return None;
    }
    if !(is(i + 1, Tk::Word, None)
        && is(i + 2, Tk::Punct, Some("="))
        && is(i + 3, Tk::Word, None)
        && is(i + 4, Tk::Punct, Some("{")))
    {
        return None;
    }
    let mut end = closing_brace(tokens, i + 4)?;
    // A layered texture: further `texture { ... }` groups belong to the same declaration (a
    // texture cannot stand alone as a statement).
    if tokens[i + 3].text == "texture" {
        while is(end + 1, Tk::Word, Some("texture")) && is(end + 2, Tk::Punct, Some("{")) {
            end = closing_brace(tokens, end + 2)?;
        }
    }
    Some((tokens[i + 1].text.clone(), end))
}

/// The index of the `}` that closes the `{` at `open`.
fn closing_brace(tokens: &[Tok], open: usize) -> Option<usize> {
    let mut depth = 0usize;
    for (k, t) in tokens.iter().enumerate().skip(open) {
        if t.kind == Tk::Punct {
            match t.text.as_str() {
                "{" => depth += 1,
                "}" => {
                    depth = depth.checked_sub(1)?;
                    if depth == 0 {
                        return Some(k);
                    }
                }
                _ => {}
            }
        }
    }
    None
}

fn scan_tokens(tokens: &[Tok], file: &Path) -> FileScan {
    let mut scan = FileScan {
        not_window_invariant: Vec::new(),
        writes_files: Vec::new(),
        includes: Vec::new(),
        mentions: HashSet::new(),
        macros: HashSet::new(),
    };
    let place = |t: &Tok| Place {
        file: file.to_path_buf(),
        line: t.line,
    };
    // The open blocks, each with the name of the macro it defines.
    let mut blocks: Vec<Option<String>> = Vec::new();
    // The open declarations: name, closing brace, and how many blocks were open at its start.
    let mut declarations: Vec<(String, usize, usize)> = Vec::new();
    let mut balanced = true;
    for (i, t) in tokens.iter().enumerate() {
        while declarations.last().is_some_and(|(_, end, _)| *end < i) {
            declarations.pop();
        }
        if let Some((name, end)) = declaration_extent(tokens, i) {
            declarations.push((name, end, blocks.len()));
        }
        let innermost_macro = blocks.iter().rposition(Option::is_some);
        let ctx = Ctx {
            macro_body: innermost_macro.and_then(|k| blocks[k].clone()),
            // A declaration counts only within the innermost macro body it starts in.
            declaration: declarations
                .last()
                .filter(|(_, _, depth)| innermost_macro.is_none_or(|k| *depth > k))
                .map(|(name, _, _)| name.clone()),
        };
        match (&t.kind, t.text.as_str()) {
            (Tk::Directive, d) if BLOCKS.contains(&d) => {
                let name = tokens
                    .get(i + 1)
                    .filter(|n| d == "macro" && n.kind == Tk::Word)
                    .map(|n| n.text.clone());
                if d == "macro" {
                    match &name {
                        Some(n) => {
                            scan.macros.insert(n.clone());
                        }
                        None => balanced = false,
                    }
                }
                blocks.push(name);
            }
            (Tk::Directive, "end") => {
                // An `#end` with no block open: the file's blocks do not pair up.
                let closed = blocks.pop();
                balanced &= closed.is_some();
            }
            (Tk::Word, w) => {
                // A name where it is defined is no use of it.
                let defines = i > 0
                    && tokens[i - 1].kind == Tk::Directive
                    && matches!(tokens[i - 1].text.as_str(), "macro" | "declare" | "local");
                if !defines {
                    scan.mentions.insert((w.to_string(), ctx.clone()));
                }
            }
            _ => {}
        }
        match (&t.kind, t.text.as_str()) {
            (Tk::Word, w) if NOT_WINDOW_INVARIANT.contains(&w) => scan.not_window_invariant.push((
                Finding {
                    what: w.into(),
                    place: place(t),
                },
                ctx,
            )),
            (Tk::Word, "save_file") => scan.writes_files.push((
                Finding {
                    what: "save_file".into(),
                    place: place(t),
                },
                ctx,
            )),
            (Tk::Directive, "fopen") => {
                // #fopen IDENT "name" read|write|append: the mode ends the statement.
                let mode = tokens[i + 1..]
                    .iter()
                    .take(32)
                    .find(|t| {
                        t.kind == Tk::Word && matches!(t.text.as_str(), "read" | "write" | "append")
                    })
                    .map(|t| t.text.clone())
                    .filter(|m| m != "read");
                if let Some(mode) = mode {
                    scan.writes_files.push((
                        Finding {
                            what: format!("#fopen ... {mode}"),
                            place: place(t),
                        },
                        ctx,
                    ));
                }
            }
            (Tk::Directive, "include") => {
                let name = match tokens.get(i + 1) {
                    Some(n) if n.kind == Tk::Str => {
                        // A literal only when the statement does not go on with `concat` etc.
                        Some(n.text.clone())
                    }
                    _ => None,
                };
                scan.includes.push(((name, place(t)), ctx));
            }
            _ => {}
        }
    }
    if !balanced || !blocks.is_empty() {
        // Blocks that do not pair up in this file: where a macro body ends is not known, so
        // every finding and mention counts as outside every macro and declaration.
        let clear = |v: &mut Vec<Tagged<Finding>>| {
            v.iter_mut().for_each(|(_, c)| *c = Ctx::default());
        };
        clear(&mut scan.not_window_invariant);
        clear(&mut scan.writes_files);
        scan.includes
            .iter_mut()
            .for_each(|(_, c)| *c = Ctx::default());
        scan.mentions = scan
            .mentions
            .drain()
            .map(|(w, _)| (w, Ctx::default()))
            .collect();
    }
    scan
}

/// The names that can take effect: those mentioned outside every macro body and declaration,
/// and, again and again, those mentioned in the body of a macro or the right-hand side of a
/// declaration that can. A macro's name mentioned inside a declaration counts where that
/// declaration runs (its right-hand side is evaluated, used or not). Mentioned, not only
/// called or used: passing a name counts. SDL has no other way to reach a macro or an
/// identifier; what a computed include or a parsed string adds is unknown, and such a scene
/// takes the safe path anyway.
fn reachable_names(
    mentions: &HashSet<Tagged<String>>,
    macros: &HashSet<String>,
) -> HashSet<String> {
    let context = |w: &String, c: &Ctx| -> Option<String> {
        if macros.contains(w) {
            c.for_running().cloned()
        } else {
            c.for_value().cloned()
        }
    };
    let mut reached: HashSet<String> = HashSet::new();
    loop {
        let more: Vec<String> = mentions
            .iter()
            .filter(|(w, c)| {
                !reached.contains(w) && context(w, c).is_none_or(|u| reached.contains(&u))
            })
            .map(|(w, _)| w.clone())
            .collect();
        if more.is_empty() {
            return reached;
        }
        reached.extend(more);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan_text(text: &str) -> FileScan {
        scan_tokens(&analysis::lexer::lex(text.as_bytes()).0, Path::new("x.pov"))
    }

    #[test]
    fn finds_features_outside_comments_and_strings() {
        let s = scan_text(
            "// radiosity\n/* photons /* nested */ jitter */\n#debug \"media crand\"\nglobal_settings { radiosity {} }\n",
        );
        assert_eq!(s.not_window_invariant.len(), 1);
        assert_eq!(s.not_window_invariant[0].0.what, "radiosity");
        assert_eq!(s.not_window_invariant[0].0.place.line, 4);
    }

    #[test]
    fn finds_writes_but_not_reads() {
        let s = scan_text(
            "#fopen In \"data.txt\" read\n# fopen Out concat(\"a\",\"b\") write\n#fopen L \"log\" append\n",
        );
        let whats: Vec<_> = s.writes_files.iter().map(|f| f.0.what.as_str()).collect();
        assert_eq!(whats, ["#fopen ... write", "#fopen ... append"]);
        assert_eq!(s.writes_files[0].0.place.line, 2);
    }

    /// The scan reads through the one lexer: a directive's name may follow its `#` on a later
    /// line or after a comment, and in a file with old Mac line ends (CR) a `//` comment ends
    /// at the line's end, as POV-Ray reads them.
    #[test]
    fn scans_as_povray_tokenizes() {
        let s = scan_text("#\n fopen Out \"o\" write\n# /* c */ fopen L \"l\" append\n");
        let lines: Vec<_> = s.writes_files.iter().map(|f| f.0.place.line).collect();
        assert_eq!(lines, [1, 3]);
        let s = scan_text("// settings\rglobal_settings { radiosity { } }\r");
        assert_eq!(s.not_window_invariant.len(), 1);
        assert_eq!(s.not_window_invariant[0].0.place.line, 2);
    }

    #[test]
    fn includes_with_literal_and_computed_names() {
        let s = scan_text("#include \"colors.inc\"\n#include concat(\"a\", \".inc\")\n");
        assert_eq!(s.includes.len(), 2);
        assert_eq!(s.includes[0].0.0.as_deref(), Some("colors.inc"));
        assert_eq!(s.includes[1].0.0, None);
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

    /// The scene file itself, measured the same way: `.pov`/`.POV` are its extensions, and
    /// Library_Path is searched as for an include.
    #[test]
    fn the_input_resolves_as_povray_resolves_it() {
        let d = tempfile::tempdir().unwrap();
        let lib = d.path().join("lib");
        std::fs::create_dir_all(&lib).unwrap();
        let libs = [PathBuf::from("lib")];
        let find = |n: &str| resolve_input(Path::new(n), d.path(), &libs);
        let touch = |p: &Path| std::fs::write(p, "").unwrap();
        touch(&d.path().join("d"));
        touch(&d.path().join("d.inc"));
        touch(&lib.join("d.pov"));
        assert_eq!(find("d"), Some(lib.join("d.pov")));
        assert_eq!(find("d.pov"), Some(lib.join("d.pov")));
        touch(&d.path().join("d.pov"));
        assert_eq!(find("d.pov"), Some(d.path().join("d.pov")));
        assert_eq!(find("e"), None);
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

    /// Measured keywords in the body of a macro the scene never mentions cannot run (the
    /// standard includes' `Parse_String`, `HFCreate_`); called, directly or through another
    /// called macro, they count; mentioned only by an uncalled macro, they do not.
    #[test]
    fn findings_in_macros_count_only_where_the_macro_can_run() {
        let d = tempfile::tempdir().unwrap();
        let lib = "#macro Parse_String(S)\n #fopen F \"p.tmp\" write\n #include \"p.tmp\"\n#end\n\
                   #macro Uses() Parse_String(\"x\") #end\n\
                   #macro Grainy() finish { crand 0.2 } #end\n\
                   #macro Calls_Grainy() #if (1) Grainy() #end #end\n";
        std::fs::write(d.path().join("lib.inc"), lib).unwrap();
        let facts_of = |scene: &str| {
            std::fs::write(d.path().join("s.pov"), scene).unwrap();
            scan(Path::new("s.pov"), None, d.path(), &[]).unwrap()
        };
        let none = facts_of("#include \"lib.inc\"\nsphere { 0, 1 }\n");
        assert!(none.writes_files.is_empty(), "{:?}", none.writes_files);
        assert!(none.unresolved_includes.is_empty());
        assert!(none.not_window_invariant.is_empty());
        assert_eq!(none.unreached.len(), 3, "{:?}", none.unreached);
        assert!(
            none.unreached
                .iter()
                .any(|f| f.what.contains("in macro Parse_String"))
        );
        let called = facts_of("#include \"lib.inc\"\nUses()\nsphere { 0, 1 Calls_Grainy() }\n");
        assert_eq!(called.writes_files.len(), 1);
        assert_eq!(called.unresolved_includes.len(), 1);
        assert_eq!(called.not_window_invariant.len(), 1);
        assert!(called.unreached.is_empty());
        // Blocks that do not pair up: nothing is left out.
        std::fs::write(d.path().join("odd.inc"), "#macro M() crand #end #end\n").unwrap();
        let odd = facts_of("#include \"odd.inc\"\n");
        assert_eq!(odd.not_window_invariant.len(), 1);
    }

    /// A feature in a declaration counts only where the declaration is used, directly or
    /// through another used declaration; a macro called in an unused declaration's right-hand
    /// side still runs, and so does a directive there.
    #[test]
    fn features_in_declarations_count_only_where_they_are_used() {
        let d = tempfile::tempdir().unwrap();
        let lib = "#declare Grainy = texture { pigment { rgb 1 } finish { crand 0.2 } }\n\
                   #declare Wrapped = texture { Grainy }\n\
                   #macro Writes() #fopen F \"w.txt\" write #fclose F 1 #end\n\
                   #declare Calls = texture { pigment { rgb Writes() } }\n\
                   #declare Layered = texture { pigment { rgb 1 } } texture { finish { crand 0.1 } }\n";
        std::fs::write(d.path().join("lib.inc"), lib).unwrap();
        let facts_of = |scene: &str| {
            std::fs::write(d.path().join("s.pov"), scene).unwrap();
            scan(Path::new("s.pov"), None, d.path(), &[]).unwrap()
        };
        let whats = |v: &[Finding]| -> Vec<u32> { v.iter().map(|f| f.place.line).collect() };
        // Unused: Grainy's crand is left out, and so is the one in Layered's second layer;
        // Writes runs (Calls' right-hand side runs, used or not).
        let unused = facts_of("#include \"lib.inc\"\nsphere { 0, 1 }\n");
        assert_eq!(whats(&unused.not_window_invariant), Vec::<u32>::new());
        assert_eq!(unused.writes_files.len(), 1, "{:?}", unused.writes_files);
        assert!(
            unused.unreached[0].what.contains("declaration of Grainy"),
            "{:?}",
            unused.unreached
        );
        // Used through another used declaration: it counts.
        let used = facts_of(
            "#include \"lib.inc\"\nsphere { 0, 1 texture { Wrapped } texture { Layered } }\n",
        );
        assert_eq!(whats(&used.not_window_invariant), [1, 5]);
        // Used only by an unused declaration: left out.
        let via_unused = facts_of("#include \"lib.inc\"\n#declare T = texture { Wrapped }\n");
        assert!(via_unused.not_window_invariant.is_empty());
        // A layer after a declaration that is not a texture is not part of it.
        let odd = facts_of(
            "#declare P = pigment { rgb 1 } texture { finish { crand 1 } }\nsphere { 0, 1 }\n",
        );
        assert_eq!(whats(&odd.not_window_invariant), [1]);
        // A statement after a declaration is not part of it.
        let after = facts_of(
            "#declare A = texture { pigment { rgb 1 } }\nsphere { 0, 1 finish { crand 0.3 } }\n",
        );
        assert_eq!(whats(&after.not_window_invariant), [2]);
        // A declaration without braces (an expression, an array) counts whole.
        let plain = facts_of("#declare A = array[1] { texture { finish { crand 1 } } }\n");
        assert_eq!(whats(&plain.not_window_invariant), [1]);
    }
}
