//! The scan of a scene's files (no POV-Ray run, no SDL evaluated): what a scene writes, reads,
//! and does that rendering in windows or out of order must know, and where; done once, as the
//! model is read.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use super::analysis::lexer::{SourceFile, Tk, Tok};
use super::{Finding, Place, SceneError, SceneFacts, SceneModel, fold, scene_model};

/// Scan `input` (and `header`, POV-Ray's `Include_Header`) and every file they include.
/// `declared` are the names given by `Declare=` (their values are unknown here). The facts of
/// [`SceneModel::read`], which reads the files once for everything else too.
pub fn scan(
    input: &Path,
    header: Option<&str>,
    cwd: &Path,
    library_paths: &[PathBuf],
    declared: &[String],
) -> Result<SceneFacts, SceneError> {
    Ok(SceneModel::read(input, header, cwd, library_paths, declared)?.facts)
}

impl SceneModel {
    /// Read `input` (relative to `cwd`) and `header`, and every file they include by a literal
    /// name, resolved as POV-Ray resolves them; then scan them. `declared` are the names given
    /// by `Declare=` (their values are unknown here).
    pub fn read(
        input: &Path,
        header: Option<&str>,
        cwd: &Path,
        library_paths: &[PathBuf],
        declared: &[String],
    ) -> Result<SceneModel, SceneError> {
        let mut model = SceneModel::load_files(input, header, cwd, library_paths, declared)?;
        model.facts = scan_model(&model, declared);
        Ok(model)
    }
}

/// The scan of the model's files.
fn scan_model(model: &SceneModel, declared: &[String]) -> SceneFacts {
    let mut facts = SceneFacts::default();
    if let Some(h) = &model.header
        && model.header_file().is_none()
    {
        facts.unresolved_includes.push(Finding {
            what: format!("Include_Header \"{h}\" (file not found)"),
            place: Place {
                file: PathBuf::from("(options)"),
                line: 0,
            },
        });
    }
    // Every file first, followed from every literal include (reached or not), so that what
    // binds an identifier anywhere is known before any condition is folded.
    let files: Vec<&SourceFile> = model.files().iter().map(|f| &*f.source).collect();
    let bindings = fold::Bindings::new(&files, declared);
    let scans: Vec<FileScan> = files
        .iter()
        .enumerate()
        .map(|(f, src)| scan_tokens(src, &src.path, &fold::dead_branches(src, f, &bindings)))
        .collect();
    let target = |f: usize, k: usize| model.include(f, k);
    let live = live_files(model, &scans);
    for (finding, f, k) in model.unreadable_includes() {
        match scans[f].dead_at(k) {
            Some(why) if live[f] => facts.unreached.push(finding.with(why)),
            _ if !live[f] => facts
                .unreached
                .push(finding.with(&not_live(&files[f].path))),
            _ => facts.unresolved_includes.push(finding),
        }
    }
    // What an include that is not followed is (None: it is followed, or cannot be read, which
    // is said above).
    let unfollowed = |f: usize, name: &Option<String>, k: usize| -> Option<String> {
        match (name, target(f, k)) {
            (None, _) => Some("#include with a computed file name".to_string()),
            (Some(n), Some(scene_model::Target::NotFound)) => {
                Some(format!("#include \"{n}\" (file not found)"))
            }
            // Followed (even from a macro that never runs: conservative).
            _ => None,
        }
    };
    let mut not_window_invariant: Vec<Tagged<Finding>> = Vec::new();
    let mut writes_files: Vec<Tagged<Finding>> = Vec::new();
    let mut unresolved: Vec<Tagged<Finding>> = Vec::new();
    let mut mentions: HashSet<Tagged<String>> = HashSet::new();
    let mut macros: HashSet<String> = HashSet::new();
    for (f, found) in scans.into_iter().enumerate() {
        facts.files.push(files[f].path.clone());
        macros.extend(found.macros);
        let mut unresolved_here = Vec::new();
        for ((name, place, k), inside) in found.includes {
            if let Some(what) = unfollowed(f, &name, k) {
                unresolved_here.push((Finding { what, place }, inside));
            }
        }
        for (name, place, k, why) in found.dead_includes {
            if let Some(what) = unfollowed(f, &name, k) {
                facts.unreached.push(Finding { what, place }.with(&why));
            }
        }
        if !live[f] {
            let why = not_live(&files[f].path);
            let all = found.not_window_invariant.into_iter();
            let all = all.chain(found.writes_files).chain(unresolved_here);
            facts
                .unreached
                .extend(all.map(|(finding, _)| finding.with(&why)));
            continue;
        }
        facts.unreached.extend(found.dead);
        not_window_invariant.extend(found.not_window_invariant);
        writes_files.extend(found.writes_files);
        unresolved.extend(unresolved_here);
        mentions.extend(found.mentions);
    }
    // What sits in the body of a macro that cannot run, or in a declaration the scene never
    // uses, cannot take effect.
    let reached = reachable_names(&mentions, &macros);
    let unreached = &mut facts.unreached;
    let nwi = keep_reached(not_window_invariant, true, &reached, unreached);
    let writes = keep_reached(writes_files, false, &reached, unreached);
    let unresolved = keep_reached(unresolved, false, &reached, unreached);
    facts.not_window_invariant = nwi;
    facts.writes_files = writes;
    // After a missing header and the includes that cannot be read.
    facts.unresolved_includes.extend(unresolved);
    facts
}

/// Which of the model's files run (of `scans`, by index): a file runs only if an include of it
/// can run, from the input and the header, through includes outside the branches that never
/// run.
fn live_files(model: &SceneModel, scans: &[FileScan]) -> Vec<bool> {
    let target = |f: usize, k: usize| model.include(f, k);
    let mut live: Vec<bool> = model.files().iter().map(|f| f.root).collect();
    let mut todo: Vec<usize> = (0..live.len()).filter(|&f| live[f]).collect();
    while let Some(f) = todo.pop() {
        for ((_, _, k), _) in &scans[f].includes {
            if let Some(&scene_model::Target::File(g)) = target(f, *k)
                && !live[g]
            {
                live[g] = true;
                todo.push(g);
            }
        }
    }
    live
}

/// The findings of `v` that can take effect (`value`: as a declared value, else as a
/// statement that runs, by the names the scene `reached`); the others go to `unreached`,
/// saying why.
fn keep_reached(
    v: Vec<Tagged<Finding>>,
    value: bool,
    reached: &HashSet<String>,
    unreached: &mut Vec<Finding>,
) -> Vec<Finding> {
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
                unreached.push(f.with(&why));
            }
            _ => kept.push(f),
        }
    }
    kept
}

fn not_live(path: &Path) -> String {
    format!(
        "in {}, which the scene includes only where the include never runs",
        path.display()
    )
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
    /// The includes that can run: the name if literal, where, and the token of the `#include`.
    includes: Vec<Tagged<(Option<String>, Place, usize)>>,
    /// Findings in branches that never run, each with why.
    dead: Vec<Finding>,
    /// Includes in branches that never run: the name if literal, where, the token of the
    /// `#include`, and why.
    dead_includes: Vec<(Option<String>, Place, usize, String)>,
    /// For each token, why it never runs (an index into `dead_why`), if it never does.
    dead_at: Vec<Option<usize>>,
    dead_why: Vec<String>,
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

impl FileScan {
    /// An empty scan of a file of `tokens` tokens, `dead` its branches that never run.
    fn new(tokens: usize, dead: &[fold::Dead]) -> FileScan {
        let mut dead_at = vec![None; tokens];
        for (w, d) in dead.iter().enumerate() {
            for k in d.toks.clone() {
                // Nested: the outer branch says why.
                dead_at[k].get_or_insert(w);
            }
        }
        FileScan {
            not_window_invariant: Vec::new(),
            writes_files: Vec::new(),
            includes: Vec::new(),
            dead: Vec::new(),
            dead_includes: Vec::new(),
            dead_at,
            dead_why: dead.iter().map(|d| d.why.clone()).collect(),
            mentions: HashSet::new(),
            macros: HashSet::new(),
        }
    }

    /// Blocks that do not pair up in this file: where a macro body ends is not known, so
    /// every finding and mention counts as outside every macro and declaration.
    fn forget_contexts(&mut self) {
        let clear = |v: &mut Vec<Tagged<Finding>>| {
            v.iter_mut().for_each(|(_, c)| *c = Ctx::default());
        };
        clear(&mut self.not_window_invariant);
        clear(&mut self.writes_files);
        self.includes
            .iter_mut()
            .for_each(|(_, c)| *c = Ctx::default());
        self.mentions = self
            .mentions
            .drain()
            .map(|(w, _)| (w, Ctx::default()))
            .collect();
    }

    /// Why token `k` never runs, if it never does.
    fn dead_at(&self, k: usize) -> Option<&str> {
        let w = (*self.dead_at.get(k)?)?;
        Some(&self.dead_why[w])
    }
}

/// The findings, mentions and includes of one file; what sits in `dead` (branches that never
/// run) is kept apart.
fn scan_tokens(src: &SourceFile, file: &Path, dead: &[fold::Dead]) -> FileScan {
    let tokens = &src.toks[..];
    let mut scan = FileScan::new(tokens.len(), dead);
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
        let dead_why = scan.dead_at[i].map(|w| scan.dead_why[w].clone());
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
                // A name mentioned only where code never runs reaches nothing.
                if !defines && dead_why.is_none() {
                    scan.mentions.insert((w.to_string(), ctx.clone()));
                }
            }
            _ => {}
        }
        if t.kind == Tk::Directive && t.text == "include" {
            let name = match tokens.get(i + 1) {
                Some(n) if n.kind == Tk::Str => {
                    // A literal only when the statement does not go on with `concat` etc.
                    Some(n.text.clone())
                }
                _ => None,
            };
            match &dead_why {
                Some(why) => scan.dead_includes.push((name, place(t), i, why.clone())),
                None => scan.includes.push(((name, place(t), i), ctx.clone())),
            }
        }
        let found = found_at(tokens, i, &place);
        match (found, dead_why) {
            (Some((f, _)), Some(why)) => scan.dead.push(f.with(&why)),
            (Some((f, true)), None) => scan.not_window_invariant.push((f, ctx)),
            (Some((f, false)), None) => scan.writes_files.push((f, ctx)),
            (None, _) => {}
        }
    }
    if !balanced || !blocks.is_empty() {
        scan.forget_contexts();
    }
    scan
}

/// What token `i` finds (`place`: where a token sits): a feature that breaks window
/// invariance (true) or a statement that writes a file (false).
fn found_at(tokens: &[Tok], i: usize, place: &dyn Fn(&Tok) -> Place) -> Option<(Finding, bool)> {
    let t = &tokens[i];
    match (&t.kind, t.text.as_str()) {
        (Tk::Word, w) if NOT_WINDOW_INVARIANT.contains(&w) => Some((
            Finding {
                what: w.into(),
                place: place(t),
            },
            true,
        )),
        (Tk::Word, "save_file") => Some((
            Finding {
                what: "save_file".into(),
                place: place(t),
            },
            false,
        )),
        (Tk::Directive, "fopen") => {
            // #fopen IDENT "name" read|write|append: the mode ends the statement.
            tokens[i + 1..]
                .iter()
                .take(32)
                .find(|t| {
                    t.kind == Tk::Word && matches!(t.text.as_str(), "read" | "write" | "append")
                })
                .map(|t| t.text.clone())
                .filter(|m| m != "read")
                .map(|mode| {
                    let what = format!("#fopen ... {mode}");
                    let place = place(t);
                    (Finding { what, place }, false)
                })
        }
        _ => None,
    }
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
    use crate::scene::{resolve_include, resolve_input};

    fn scan_text(text: &str) -> FileScan {
        let src = SourceFile::new("x.pov".into(), "x.pov".into(), text.as_bytes());
        scan_tokens(&src, Path::new("x.pov"), &[])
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
        let facts = scan(Path::new("s.pov"), None, d.path(), &[], &[]).unwrap();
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
            scan(Path::new("s.pov"), None, d.path(), &[], &[]).unwrap()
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
            scan(Path::new("s.pov"), None, d.path(), &[], &[]).unwrap()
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

    /// The scan of `scene` (with `files` beside it), given `declared` by `Declare=`: the lines
    /// of its counted features and file writes, and what it left out.
    fn folded(
        scene: &str,
        files: &[(&str, &str)],
        declared: &[&str],
    ) -> (Vec<u32>, Vec<u32>, Vec<String>) {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(d.path().join("s.pov"), scene).unwrap();
        for (name, text) in files {
            std::fs::write(d.path().join(name), text).unwrap();
        }
        let declared: Vec<String> = declared.iter().map(|s| s.to_string()).collect();
        let facts = scan(Path::new("s.pov"), None, d.path(), &[], &declared).unwrap();
        let lines = |v: &[Finding]| v.iter().map(|f| f.place.line).collect();
        let unreached = facts.unreached.iter().map(|f| f.what.clone()).collect();
        let counted: Vec<u32> = lines(&facts.not_window_invariant);
        let mut writes: Vec<u32> = lines(&facts.writes_files);
        writes.extend(
            facts
                .unresolved_includes
                .iter()
                .map(|f| f.place.line + 1000),
        );
        (counted, writes, unreached)
    }

    const RAD: &str = "global_settings { radiosity { } }";

    #[test]
    fn literal_conditions_fold() {
        for c in [
            "0", "off", "false", "no", "!on", "1 < 0", "on & off", "0 | 0",
        ] {
            let (nwi, _, why) = folded(&format!("#if ({c})\n{RAD}\n#end\n"), &[], &[]);
            assert_eq!(nwi, Vec::<u32>::new(), "#if ({c})");
            assert!(
                why[0].starts_with("radiosity in a branch that never runs (#if at"),
                "{why:?}"
            );
        }
        for c in ["1", "on", "yes", "2 >= 2", "clock > 0.5", "0.00000000001"] {
            let (nwi, _, _) = folded(&format!("#if ({c})\n{RAD}\n#end\n"), &[], &[]);
            assert_eq!(nwi, [2], "#if ({c})");
        }
    }

    #[test]
    fn else_and_elseif_branches() {
        let scene = |c: &str| format!("#if ({c})\nsphere {{ 0, 1 }}\n#else\n{RAD}\n#end\n");
        assert_eq!(folded(&scene("0"), &[], &[]).0, [4], "#else taken");
        assert_eq!(
            folded(&scene("1"), &[], &[]).0,
            Vec::<u32>::new(),
            "#else not"
        );
        assert_eq!(folded(&scene("clock"), &[], &[]).0, [4], "unknown");
        let chain = |a: &str, b: &str| {
            format!("#if ({a})\nmedia {{ }}\n#elseif ({b})\njitter\n#else\ncrand\n#end\n")
        };
        assert_eq!(folded(&chain("0", "0"), &[], &[]).0, [6]);
        assert_eq!(folded(&chain("0", "1"), &[], &[]).0, [4]);
        assert_eq!(folded(&chain("clock", "1"), &[], &[]).0, [2, 4]);
        assert_eq!(folded(&chain("1", "clock"), &[], &[]).0, [2]);
        assert_eq!(folded(&chain("clock", "clock"), &[], &[]).0, [2, 4, 6]);
    }

    #[test]
    fn identifiers_with_one_constant_declaration_fold() {
        let scene = |v: &str| format!("#declare Use_Rad = {v};\n#if (Use_Rad)\n{RAD}\n#end\n");
        assert_eq!(folded(&scene("off"), &[], &[]).0, Vec::<u32>::new());
        assert_eq!(folded(&scene("0"), &[], &[]).0, Vec::<u32>::new());
        assert_eq!(folded(&scene("on"), &[], &[]).0, [3]);
        // Not a constant, or not certain: both branches count.
        assert_eq!(folded(&scene("clock"), &[], &[]).0, [3]);
        assert_eq!(folded(&scene("0 + 0"), &[], &[]).0, [3]);
        // Given by Declare= (whatever the case): unknown.
        assert_eq!(folded(&scene("off"), &[], &["Use_Rad"]).0, [3]);
        assert_eq!(folded(&scene("off"), &[], &["use_rad"]).0, [3]);
        // Bound again anywhere, in any way: unknown.
        for again in [
            "#declare Use_Rad = 1;",
            "#macro Set() #local Use_Rad = 1; #end",
            "#macro M(Use_Rad) #end",
            "#macro Set(V) #declare V = 1; #end Set(Use_Rad)",
            "#for (Use_Rad, 0, 1) #end",
            "#fopen F \"d.txt\" read #read (F, Use_Rad)",
            "#undef Use_Rad",
        ] {
            let s = format!("{}{again}\n", scene("off"));
            assert_eq!(folded(&s, &[], &[]).0, [3], "{again}");
            // In an included file too.
            let s = format!("#include \"again.inc\"\n{}", scene("off"));
            assert_eq!(folded(&s, &[("again.inc", again)], &[]).0, [4], "{again}");
        }
        // Declared once but inside a block: unknown.
        let s = format!("#if (clock) #declare Use_Rad = 0; #end\n#if (Use_Rad)\n{RAD}\n#end\n");
        assert_eq!(folded(&s, &[], &[]).0, [3]);
        // Declared once, in an include: known.
        let s = format!("#include \"cfg.inc\"\n#if (Use_Rad)\n{RAD}\n#end\n");
        assert_eq!(
            folded(&s, &[("cfg.inc", "#declare Use_Rad = no;\n")], &[]).0,
            Vec::<u32>::new()
        );
    }

    #[test]
    fn ifdef_and_ifndef_fold() {
        let log = "#fopen F \"log.txt\" write";
        let ifdef = format!("#ifdef (Debug_Log)\n{log}\n#end\n");
        // Declared nowhere: #ifdef is false.
        let (_, writes, why) = folded(&ifdef, &[], &[]);
        assert_eq!(writes, Vec::<u32>::new());
        assert!(why[0].contains("#ifdef at"), "{why:?}");
        // Declared somewhere, or by Declare=, or by POV-Ray itself: unknown.
        let later = format!("{ifdef}#declare Debug_Log = 1;\n");
        assert_eq!(folded(&later, &[], &[]).1, [2]);
        assert_eq!(folded(&ifdef, &[], &["Debug_Log"]).1, [2]);
        let builtin = format!("#ifdef (image_width)\n{log}\n#end\n");
        assert_eq!(folded(&builtin, &[], &[]).1, [2]);
        // Declared at top level before the test: true, so its #else never runs.
        let before = format!("#declare Debug_Log = 1;\n#ifdef (Debug_Log)\n#else\n{log}\n#end\n");
        assert_eq!(folded(&before, &[], &[]).1, Vec::<u32>::new());
        let undef = format!(
            "#declare Debug_Log = 1;\n#undef Debug_Log\n#ifdef (Debug_Log)\n#else\n{log}\n#end\n"
        );
        assert_eq!(folded(&undef, &[], &[]).1, [5]);
        // #ifndef: the opposite.
        let ifndef = format!("#ifndef (Debug_Log)\nsphere {{ 0, 1 }}\n#else\n{log}\n#end\n");
        assert_eq!(folded(&ifndef, &[], &[]).1, Vec::<u32>::new());
        let ifndef = format!("#ifndef (Debug_Log)\n{log}\n#end\n");
        assert_eq!(folded(&ifndef, &[], &[]).1, [2]);
    }

    /// What a branch that never runs holds cannot take effect: its macro calls, uses of
    /// declarations and includes (and what the included file holds, if nothing else includes
    /// it); a computed include there is no unknown.
    #[test]
    fn what_a_dead_branch_reaches_does_not_count() {
        let scene = "#macro Grainy() finish { crand 0.2 } #end\n\
                     #if (0)\nsphere { 0, 1 Grainy() }\n#include \"rad.inc\"\n#include concat(\"a\", \"b\")\n#end\n";
        let (nwi, writes, why) = folded(scene, &[("rad.inc", RAD)], &[]);
        assert_eq!((nwi, writes), (vec![], vec![]));
        assert_eq!(why.len(), 3, "{why:?}");
        // Included from a branch that runs too: it counts.
        let both = format!("{scene}#include \"rad.inc\"\n");
        assert_eq!(folded(&both, &[("rad.inc", RAD)], &[]).0, [1]);
        // Called outside the branch too: it counts.
        let called = format!("{scene}sphere {{ 0, 1 Grainy() }}\n");
        assert_eq!(folded(&called, &[("rad.inc", RAD)], &[]).0, [1]);
        // Blocks that do not pair up: nothing folds.
        let odd = format!("#if (0)\n{RAD}\n#end\n#end\n");
        assert_eq!(folded(&odd, &[], &[]).0, [2]);
    }
}
