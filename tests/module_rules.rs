//! Rules about the files of the crate: none in `src/` is over 1,000 lines, no two share a name
//! but for the names every module may have (`mod.rs`, `error.rs`, `tests.rs`), and no comment
//! or user document names an issue number (history belongs in git and docs/BENCHMARKS.md). The
//! layers and the absence of circles are checked by tests/layers.rs.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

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

/// File names that every module may have, each for the same concept: the module's root, its
/// own error type, its unit tests.
const SHARED_NAMES: [&str; 3] = ["mod.rs", "error.rs", "tests.rs"];

/// The file names that more than one of `files` has, but for [`SHARED_NAMES`], each with the
/// files that have it: two files of one name are two things a newcomer cannot tell apart by
/// name (`reach.rs` in three folders, each a different part of the reach probe).
fn repeated_names(files: &[PathBuf]) -> BTreeMap<String, Vec<PathBuf>> {
    let mut by_name: BTreeMap<String, Vec<PathBuf>> = BTreeMap::new();
    for f in files {
        let Some(name) = f.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        if !SHARED_NAMES.contains(&name) {
            by_name.entry(name.to_string()).or_default().push(f.clone());
        }
    }
    by_name.retain(|_, fs| fs.len() > 1);
    by_name
}

#[test]
fn the_name_checker_catches_a_repeat() {
    let files: Vec<PathBuf> = [
        "scene/reach.rs",
        "passes/reach.rs",
        "render/mod.rs",
        "plan/mod.rs",
        "plan/error.rs",
        "run/error.rs",
        "plan/auto/tests.rs",
        "render/tests.rs",
        "render/job.rs",
    ]
    .iter()
    .map(PathBuf::from)
    .collect();
    let repeats = repeated_names(&files);
    assert_eq!(repeats.keys().collect::<Vec<_>>(), ["reach.rs"]);
    assert_eq!(
        repeats["reach.rs"],
        [
            PathBuf::from("scene/reach.rs"),
            PathBuf::from("passes/reach.rs")
        ]
    );
    assert!(repeated_names(&files[2..]).is_empty());
}

#[test]
fn no_two_source_files_share_a_name() {
    let files = all_source_files();
    assert!(files.len() > 10, "found too few source files under src/");
    let shown: Vec<String> = (repeated_names(&files).into_iter())
        .map(|(name, fs)| {
            let paths: Vec<String> = (fs.iter())
                .map(|f| format!("src/{}", f.strip_prefix(src()).unwrap_or(f).display()))
                .collect();
            format!("{name}: {}", paths.join(", "))
        })
        .collect();
    assert!(
        shown.is_empty(),
        "these files share a name but hold different things; name each after its own concern \
         (only {} may repeat):\n{}",
        SHARED_NAMES.join(", "),
        shown.join("\n")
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
