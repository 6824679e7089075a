//! The module rule of docs/DESIGN.md ("Pipeline"): data flows one way, and `report`, `verify`,
//! `error`, `plan`, `job`, `event` and `bench` (which runs pipov as a child process) come before
//! or beside the manager, so none of them may import `render`. This reads their source files and
//! fails on any path into `render`, in every form Rust allows: `crate::render::X`, `use
//! crate::render;`, a group `use crate::{render, ..}`, and `super::` chains. Comments and string
//! literals do not count.

use std::path::{Path, PathBuf};

/// The modules that must never import `render`.
const NOT_RENDER: [&str; 8] = [
    "report", "verify", "error", "plan", "job", "event", "bench", "sim",
];

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The files of the crate-level module `name`: `src/name.rs` and everything under `src/name/`.
fn module_files(name: &str) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let file = src().join(format!("{name}.rs"));
    if file.is_file() {
        files.push(file);
    }
    let mut dirs = vec![src().join(name)];
    while let Some(dir) = dirs.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

/// The code of a Rust file without its comments and the contents of its string literals, with
/// every run of whitespace one space and none around `::`, braces and commas.
fn code_only(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out = String::new();
    let mut i = 0;
    while i < b.len() {
        let next = b.get(i + 1).copied();
        match b[i] {
            '/' if next == Some('/') => {
                while i < b.len() && b[i] != '\n' {
                    i += 1;
                }
            }
            '/' if next == Some('*') => {
                let mut depth = 0;
                while i < b.len() {
                    if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                        depth += 1;
                        i += 2;
                    } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                        depth -= 1;
                        i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        i += 1;
                    }
                }
                out.push(' ');
            }
            // A raw string: r"...", r#"..."#.
            'r' if (next == Some('"') || next == Some('#'))
                && !b[..i]
                    .last()
                    .is_some_and(|c| c.is_alphanumeric() || *c == '_') =>
            {
                let mut j = i + 1;
                let mut hashes = 0;
                while b.get(j) == Some(&'#') {
                    hashes += 1;
                    j += 1;
                }
                if b.get(j) != Some(&'"') {
                    out.push(b[i]);
                    i += 1;
                    continue;
                }
                j += 1;
                loop {
                    if j >= b.len() {
                        break;
                    }
                    if b[j] == '"' && (0..hashes).all(|k| b.get(j + 1 + k) == Some(&'#')) {
                        j += 1 + hashes;
                        break;
                    }
                    j += 1;
                }
                out.push_str("\"\"");
                i = j;
            }
            '"' => {
                i += 1;
                while i < b.len() && b[i] != '"' {
                    if b[i] == '\\' {
                        i += 1;
                    }
                    i += 1;
                }
                i += 1;
                out.push_str("\"\"");
            }
            // A char literal holding a quote ('"', '\'') would open a string above.
            '\'' if next == Some('"') && b.get(i + 2) == Some(&'\'') => {
                out.push_str("'q'");
                i += 3;
            }
            '\'' if next == Some('\\')
                && b.get(i + 2) == Some(&'"')
                && b.get(i + 3) == Some(&'\'') =>
            {
                out.push_str("'q'");
                i += 4;
            }
            c => {
                out.push(c);
                i += 1;
            }
        }
    }
    let mut squeezed = String::new();
    for word in out.split_whitespace() {
        if !squeezed.is_empty() {
            squeezed.push(' ');
        }
        squeezed.push_str(word);
    }
    for tight in ["::", "{", "}", ","] {
        squeezed = squeezed
            .replace(&format!(" {tight}"), tight)
            .replace(&format!("{tight} "), tight);
    }
    squeezed
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Whether `code[at..]` starts with the word `word` (not a longer identifier).
fn word_at(code: &str, at: usize, word: &str) -> bool {
    code[at..].starts_with(word) && !code[at + word.len()..].starts_with(is_ident)
}

/// The places in `text` (a module of this crate, at any depth below a crate-level module) that
/// name the crate-level `render` module, each as a snippet.
fn render_paths(text: &str) -> Vec<String> {
    let code = code_only(text);
    let mut found = Vec::new();
    let snippet = |at: usize| code[at..].chars().take(60).collect::<String>();
    // Every path that starts at the crate root or climbs with `super::`: `crate::`, `$crate::`,
    // `super::super::`... (This crate has no other module named `render`.)
    let mut i = 0;
    while i < code.len() {
        if !code.is_char_boundary(i) {
            i += 1;
            continue;
        }
        let before_ok = !code[..i].ends_with(is_ident);
        let root = if before_ok && word_at(&code, i, "crate") {
            Some("crate".len())
        } else if before_ok && word_at(&code, i, "super") {
            Some("super".len())
        } else {
            None
        };
        let Some(len) = root else {
            i += 1;
            continue;
        };
        let mut j = i + len;
        while code[j..].starts_with("::") && word_at(&code, j + 2, "super") {
            j += 2 + "super".len();
        }
        if code[j..].starts_with("::") {
            j += 2;
            if word_at(&code, j, "render")
                || (code[j..].starts_with('{') && group_names_render(&code[j..]))
            {
                found.push(snippet(i));
            }
        }
        i = j.max(i + 1);
    }
    found
}

/// Whether a use group (`{...}`, at the start of `group`) has `render` among its top-level
/// items: `render`, `render::...`, `render as ...`.
fn group_names_render(group: &str) -> bool {
    let mut depth = 0;
    let mut item_start = true;
    for (k, c) in group.char_indices() {
        match c {
            '{' => {
                depth += 1;
                item_start = depth == 1;
                continue;
            }
            '}' => {
                depth -= 1;
                if depth == 0 {
                    return false;
                }
            }
            ',' if depth == 1 => {
                item_start = true;
                continue;
            }
            ' ' => continue,
            _ => {}
        }
        if item_start && depth == 1 && word_at(group, k, "render") {
            return true;
        }
        item_start = false;
    }
    false
}

#[test]
fn the_checker_catches_every_form_of_import() {
    for bad in [
        "use crate::render::RenderError;",
        "use crate::render;",
        "use crate::render::{self, Job};",
        "fn f() { let n = crate::render::cores(); }",
        "use crate::{job::Job, render};",
        "use crate::{job::Job, render::RenderError};",
        "use crate::{\n    plan::Task,\n    render::{\n        RenderEvent,\n    },\n};",
        "use crate::{render as r};",
        "use super::render::Job;",
        "use super::super::render::RenderError;",
        "use super::{render, x};",
        "pub use crate :: render :: Job;",
        "macro_rules! m { () => { $crate::render::cores() }; }",
        "/* a comment */ use crate::render::X; // and another",
    ] {
        assert!(!render_paths(bad).is_empty(), "not caught: {bad}");
    }
    for good in [
        "// use crate::render::RenderError;",
        "/// See [`crate::render::render`].",
        "/* use crate::render; /* nested */ still a comment */",
        "const S: &str = \"crate::render::X\";",
        "const R: &str = r#\"use crate::render;\"#;",
        "let q = '\"'; let s = \"x\";",
        "let q = '\\\"'; let s = \"crate::render\";",
        "use crate::options::render_state_path;",
        "use crate::{job::Job, renderer::X, options::render_state_path};",
        "use crate::event::{RenderEvent, RenderSummary};",
        "use crate::run::{self, Event};",
        "fn render(x: u32) {}",
        "let rendering = mycrate::render::x;",
    ] {
        assert!(
            render_paths(good).is_empty(),
            "wrongly caught: {good}: {:?}",
            render_paths(good)
        );
    }
}

#[test]
fn report_verify_error_plan_job_and_event_never_import_render() {
    let mut bad = Vec::new();
    for module in NOT_RENDER {
        let files = module_files(module);
        assert!(!files.is_empty(), "no source files for module {module}");
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            for place in render_paths(&text) {
                bad.push(format!("{} ({module}): {place}", f.display()));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "these modules must not import render (docs/DESIGN.md, Pipeline):\n{}",
        bad.join("\n")
    );
}

/// The most lines a source file under `src/` may have: past it, a file holds more than one
/// concern and a newcomer cannot find their way in it: split it into submodules.
const MAX_LINES: usize = 1000;

/// Every `.rs` file under `src/`, at any depth.
fn all_source_files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut dirs = vec![src()];
    while let Some(dir) = dirs.pop() {
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

#[test]
fn no_source_file_is_longer_than_a_thousand_lines() {
    let files = all_source_files();
    assert!(files.len() > 10, "found too few source files under src/");
    let long: Vec<String> = (files.iter())
        .filter_map(|f| {
            let lines = std::fs::read_to_string(f).unwrap().lines().count();
            let shown = f.strip_prefix(src()).unwrap_or(f).display();
            (lines > MAX_LINES).then(|| format!("src/{shown}: {lines} lines"))
        })
        .collect();
    assert!(
        long.is_empty(),
        "these files have more than {MAX_LINES} lines; split each into submodules named for \
         their concerns:\n{}",
        long.join("\n")
    );
}

/// The places in `text` that name an issue by number ("issue 14", "Issue #14", "(issue 16)",
/// "issues 14-15"), as 1-based line numbers. A comment or a user document says why something is
/// so; which issue brought it is history, kept in git and docs/BENCHMARKS.md.
fn issue_mentions(text: &str) -> Vec<usize> {
    let mut found = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let lower = line.to_lowercase();
        let mut from = 0;
        while let Some(at) = lower[from..].find("issue") {
            let at = from + at;
            from = at + "issue".len();
            if lower[..at].ends_with(is_ident) {
                continue;
            }
            let rest = lower[from..].strip_prefix('s').unwrap_or(&lower[from..]);
            let rest = rest.trim_start_matches([' ', '\t', '(']);
            let rest = rest.strip_prefix('#').unwrap_or(rest);
            if rest.starts_with(|c: char| c.is_ascii_digit()) {
                found.push(n + 1);
                break;
            }
        }
    }
    found
}

/// The user documents (README.md and docs/*.md but for docs/BENCHMARKS.md, the record of what
/// each change measured), then every `.rs` file under `src/`.
fn sources_and_user_docs() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "md") && !p.ends_with("BENCHMARKS.md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files.extend(all_source_files());
    files
}

#[test]
fn the_issue_checker_catches_every_form() {
    for bad in [
        "// issue 14",
        "/// Measured with the cheap probes (issue 14), incremental",
        "//! The scale model (Issue 15): a",
        "# Across machines: MPI (ISSUE #15, first part)",
        "see issue #16",
        "issues 14-15 asked",
        "Issue\t5's target",
        "fixed in (issue(16))",
    ] {
        assert_eq!(issue_mentions(bad), [1], "not caught: {bad}");
    }
    for good in [
        "// the issue's measure",
        "the [MPI issue](CLUSTER.md) needs",
        "before the issue); every scene",
        "let reissue5 = 3;",
        "issued 5 tasks",
        "no issue at all",
    ] {
        assert!(issue_mentions(good).is_empty(), "wrongly caught: {good}");
    }
    assert_eq!(issue_mentions("a\nb issue 3\nc\nissue #4 issue 5"), [2, 4]);
}

#[test]
fn comments_and_user_docs_name_no_issue_numbers() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut bad = Vec::new();
    for f in sources_and_user_docs() {
        let text = std::fs::read_to_string(&f).unwrap();
        for line in issue_mentions(&text) {
            let shown = f.strip_prefix(root).unwrap_or(&f).display().to_string();
            let said = text.lines().nth(line - 1).unwrap_or("").trim();
            bad.push(format!("{shown}:{line}: {said}"));
        }
    }
    assert!(
        bad.is_empty(),
        "say why, not which issue brought it (history is in git and docs/BENCHMARKS.md):\n{}",
        bad.join("\n")
    );
}
