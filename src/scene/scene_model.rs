//! The scene as one invocation of pipov reads it: every file the scene can include (the input
//! first, then the `Include_Header`, then every file named by a literal `#include` in any of
//! them, reached or not), each resolved once as POV-Ray resolves it, read once and lexed once;
//! what the scan found in them (`SceneFacts`); and the time-dependence analysis, computed the
//! first time it is asked for. The scan, the walk, the reach probe's statement finder and the
//! scene files pipov writes (`passes`) all take their text from here: nothing after
//! [`SceneModel::read`] reads a scene file again, so they all see the same bytes. This module
//! must not run POV-Ray, nor evaluate SDL (see `scene`).

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use super::analysis::lexer::{SourceFile, Tk};
use super::analysis::{Analysis, Overrides};
use super::{Finding, Place, SceneError, SceneFacts, resolve_include, resolve_input};

/// What a literal `#include "name"` names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Target {
    /// A file of the model (its index).
    File(usize),
    /// No file of that name where POV-Ray looks.
    NotFound,
    /// Found at this path, and it cannot be read (why).
    Unreadable { path: PathBuf, error: String },
}

/// One file of the scene.
#[derive(Debug)]
pub(crate) struct SceneFile {
    pub source: Arc<SourceFile>,
    /// The input or the header: read first, not through an `#include`.
    pub root: bool,
    /// Each literal `#include`'s token (the directive's) and what it names.
    pub includes: BTreeMap<usize, Target>,
}

/// The scene's files, lexed once, with what the scan found; see the module's comment.
#[derive(Debug, Default)]
pub struct SceneModel {
    pub cwd: PathBuf,
    pub library_paths: Vec<PathBuf>,
    /// POV-Ray's `Include_Header`, as given.
    pub header: Option<String>,
    /// The names given by `Declare=` (their values are unknown here).
    pub declared: Vec<String>,
    /// The header's file (None: no header, or none found).
    header_file: Option<usize>,
    files: Vec<SceneFile>,
    /// What the scan found, before anything asked POV-Ray (the reach probe).
    pub facts: SceneFacts,
    /// The analysis, once computed, with the overrides it was computed with.
    pub(super) analysis: Mutex<Option<(Overrides, Arc<Analysis>)>>,
    /// How many times the analysis was computed (a test hook).
    pub(super) analyses: AtomicUsize,
}

impl SceneModel {
    /// Read `input` (relative to `cwd`) and `header`, and every file they include by a literal
    /// name, resolved as POV-Ray resolves them, not scanned yet ([`SceneModel::read`] scans).
    pub(super) fn load_files(
        input: &Path,
        header: Option<&str>,
        cwd: &Path,
        library_paths: &[PathBuf],
        declared: &[String],
    ) -> Result<SceneModel, SceneError> {
        let mut model = SceneModel {
            cwd: cwd.to_path_buf(),
            library_paths: library_paths.to_vec(),
            header: header.map(str::to_string),
            declared: declared.to_vec(),
            ..SceneModel::default()
        };
        model.load(input, header)?;
        Ok(model)
    }

    fn load(&mut self, input: &Path, header: Option<&str>) -> Result<(), SceneError> {
        let (cwd, libs) = (self.cwd.clone(), self.library_paths.clone());
        // Each file to read, and whether it is a root (the input, the header). A stack: the
        // files of one include chain are read one after the other.
        let mut pending: Vec<(PathBuf, bool)> = Vec::new();
        let header_path = header.and_then(|h| resolve_include(h, &cwd, &libs));
        if let Some(p) = &header_path {
            pending.push((p.clone(), true));
        }
        let first = resolve_input(input, &cwd, &libs).unwrap_or_else(|| cwd.join(input));
        pending.push((first, true));
        // The literal includes, by (including file, token), resolved once.
        let mut sites: Vec<(usize, usize, Option<PathBuf>)> = Vec::new();
        let mut unreadable: HashMap<PathBuf, String> = HashMap::new();
        let mut index: HashMap<PathBuf, usize> = HashMap::new();
        while let Some((path, root)) = pending.pop() {
            if index.contains_key(&path) || unreadable.contains_key(&path) {
                continue;
            }
            let text = match std::fs::read(&path) {
                Ok(t) => t,
                // POV-Ray fails on an include it cannot read only where the scene reaches it.
                Err(e) if !root => {
                    unreadable.insert(path, e.to_string());
                    continue;
                }
                Err(source) => return Err(SceneError::Read { path, source }),
            };
            let shown = path
                .strip_prefix(&cwd)
                .unwrap_or(&path)
                .display()
                .to_string();
            let src = SourceFile::new(path.clone(), shown, &text);
            let f = self.files.len();
            for (k, t) in src.toks.iter().enumerate() {
                if t.kind != Tk::Directive || t.text != "include" {
                    continue;
                }
                let Some(name) = src.toks.get(k + 1).filter(|n| n.kind == Tk::Str) else {
                    continue;
                };
                let target = resolve_include(&name.text, &cwd, &libs);
                if let Some(p) = &target {
                    pending.push((p.clone(), false));
                }
                sites.push((f, k, target));
            }
            index.insert(path, f);
            self.files.push(SceneFile {
                source: Arc::new(src),
                root,
                includes: BTreeMap::new(),
            });
        }
        for (f, k, target) in sites {
            let target = match target {
                None => Target::NotFound,
                Some(p) => match index.get(&p) {
                    Some(&g) => Target::File(g),
                    None => Target::Unreadable {
                        error: unreadable.get(&p).cloned().unwrap_or_default(),
                        path: p,
                    },
                },
            };
            self.files[f].includes.insert(k, target);
        }
        self.header_file = header_path.and_then(|p| index.get(&p).copied());
        Ok(())
    }

    /// Every file, the input first.
    pub(crate) fn files(&self) -> &[SceneFile] {
        &self.files
    }

    /// The paths of every file, the input first.
    pub fn paths(&self) -> Vec<PathBuf> {
        self.files.iter().map(|f| f.source.path.clone()).collect()
    }

    /// The data files the scene's statements name that POV-Ray reads besides its SDL files:
    /// image maps, height fields and other images (`png "f"`, ...), fonts (`ttf "f"`), density
    /// files (`df3 "f"`) and `#fopen ID "f" read`, where the name is a literal found where POV-Ray
    /// looks (the current directory, then Library_Path); and, as text, each such statement whose
    /// name is computed or not found (what a digest of the inputs cannot cover). Statements in
    /// branches that never run count too: the list is a superset.
    pub fn data_files(&self) -> (Vec<PathBuf>, Vec<String>) {
        const READERS: &[&str] = &[
            "png", "jpeg", "gif", "tga", "iff", "ppm", "pgm", "sys", "tiff", "exr", "hdr", "bmp",
            "ttf", "df3",
        ];
        let (mut found, mut unlisted) = (Vec::new(), Vec::new());
        for f in &self.files {
            let s = &f.source;
            for (i, t) in s.toks.iter().enumerate() {
                let name_at = match (&t.kind, t.text.as_str()) {
                    (Tk::Word, w) if READERS.contains(&w) => i + 1,
                    // #fopen ID "name" read
                    (Tk::Directive, "fopen")
                        if (s.toks.get(i + 3))
                            .is_some_and(|m| m.kind == Tk::Word && m.text == "read") =>
                    {
                        i + 2
                    }
                    _ => continue,
                };
                let what = if t.kind == Tk::Directive {
                    "#fopen ... read".to_string()
                } else {
                    t.text.clone()
                };
                match s.toks.get(name_at) {
                    Some(n) if n.kind == Tk::Str => {
                        let dirs = std::iter::once(self.cwd.clone())
                            .chain(self.library_paths.iter().map(|d| self.cwd.join(d)));
                        match dirs.map(|d| d.join(&n.text)).find(|p| p.is_file()) {
                            Some(p) if !found.contains(&p) => found.push(p),
                            Some(_) => {}
                            None => unlisted.push(format!(
                                "{what} \"{}\" at {}: not found",
                                n.text,
                                s.place(i)
                            )),
                        }
                    }
                    // `png` as a word elsewhere (a declared name...) names no file here.
                    Some(n) if t.kind == Tk::Word && n.kind == Tk::Punct => {}
                    _ => unlisted.push(format!("{what} at {}: a computed file name", s.place(i))),
                }
            }
        }
        (found, unlisted)
    }

    /// The file at `path`, if it is one of the scene's.
    pub(crate) fn index_of(&self, path: &Path) -> Option<usize> {
        self.files.iter().position(|f| f.source.path == path)
    }

    /// The file at `path`, lexed.
    pub(crate) fn source(&self, path: &Path) -> Option<&Arc<SourceFile>> {
        self.index_of(path).map(|f| &self.files[f].source)
    }

    /// What the literal `#include` at token `tok` of file `f` names (None: not a literal
    /// include).
    pub(crate) fn include(&self, f: usize, tok: usize) -> Option<&Target> {
        self.files.get(f)?.includes.get(&tok)
    }

    /// The header's file, if there is a header and it was found.
    pub(crate) fn header_file(&self) -> Option<usize> {
        self.header_file
    }

    /// How many times [`SceneModel::analysis`] computed the analysis.
    pub fn analyses(&self) -> usize {
        self.analyses.load(Ordering::Relaxed)
    }

    /// The findings of includes that cannot be read, with the including file and the token
    /// of its `#include`.
    pub(crate) fn unreadable_includes(&self) -> Vec<(Finding, usize, usize)> {
        let mut out = Vec::new();
        for (f, file) in self.files.iter().enumerate() {
            for (&k, target) in &file.includes {
                if let Target::Unreadable { path, error } = target {
                    let what = format!("#include of {} (cannot read it: {error})", path.display());
                    let place = Place {
                        file: file.source.path.clone(),
                        line: file.source.toks[k].line,
                    };
                    out.push((Finding { what, place }, f, k));
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::analysis::NotFollowed;

    fn scene(files: &[(&str, &str)]) -> tempfile::TempDir {
        let d = tempfile::tempdir().unwrap();
        for (name, text) in files {
            std::fs::write(d.path().join(name), text).unwrap();
        }
        d
    }

    fn read(d: &Path) -> SceneModel {
        SceneModel::read(Path::new("s"), None, d, &[], &[]).unwrap()
    }

    /// The input first (found as POV-Ray finds it), each file once however often it is
    /// included, every literal include resolved to its file or to why it has none.
    #[test]
    fn every_file_once_the_input_first_and_each_include_resolved() {
        let d = scene(&[
            (
                "s.pov",
                "#include \"a\"\n#include \"b.inc\"\n#include \"gone.inc\"\n#include N\n",
            ),
            ("a.inc", "#include \"b.inc\"\n"),
            ("b.inc", "sphere { 0, 1 }\n"),
        ]);
        let m = read(d.path());
        let names: Vec<String> = m
            .paths()
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names[0], "s.pov");
        assert_eq!(names.len(), 3, "{names:?}");
        let a = m.index_of(&d.path().join("a.inc")).unwrap();
        let b = m.index_of(&d.path().join("b.inc")).unwrap();
        let targets: Vec<&Target> = m.files()[0].includes.values().collect();
        assert_eq!(
            targets,
            [&Target::File(a), &Target::File(b), &Target::NotFound],
            "a computed name is no literal include"
        );
        assert_eq!(
            m.files()[a].includes.values().next(),
            Some(&Target::File(b))
        );
        assert!(m.files()[0].root && !m.files()[a].root);
        assert_eq!(m.facts.files, m.paths());
    }

    /// Image maps, fonts, density files and files read with `#fopen` are inputs too, found
    /// where POV-Ray looks; computed or missing names are said to be unlisted.
    #[test]
    fn data_files_the_scene_reads_are_listed_or_said_unlisted() {
        let d = scene(&[
            (
                "s.pov",
                "#declare png = 1;\nplane { y, 0 pigment { image_map { png \"map.png\" } } }\n\
                 text { ttf \"font.ttf\" \"hi\" 1, 0 }\n#fopen F \"data.txt\" read\n\
                 #fopen G \"out.txt\" write\nheight_field { tga concat(\"h\", \".tga\") }\n\
                 box { 0, 1 pigment { image_map { gif \"gone.gif\" } } }\n#include \"i.inc\"\n",
            ),
            (
                "i.inc",
                "sphere { 0, 1 pigment { image_map { png \"map.png\" } } }\n",
            ),
            ("map.png", "x"),
            ("font.ttf", "x"),
            ("data.txt", "1"),
        ]);
        let m = read(d.path());
        let (found, unlisted) = m.data_files();
        let names: Vec<String> = (found.iter())
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["map.png", "font.ttf", "data.txt"]);
        assert_eq!(unlisted.len(), 2, "{unlisted:?}");
        assert!(
            unlisted[0].starts_with("tga at s.pov:6: a computed"),
            "{unlisted:?}"
        );
        assert!(
            unlisted[1].contains("\"gone.gif\" at s.pov:7: not found"),
            "{unlisted:?}"
        );
    }

    /// Nothing reads a scene file after the model: with the files gone, the analysis, the
    /// reach probe's questions and the scene variants are what they were.
    #[test]
    fn a_scene_whose_files_are_deleted_after_reading_still_analyses() {
        let d = scene(&[
            (
                "s.pov",
                "#include \"moves.inc\"\n#if (clock > 2)\n#include concat(\"x\", \".inc\")\n#end\n",
            ),
            ("moves.inc", "sphere { <clock, 0, 0>, 1 }\nbox { 0, 1 }\n"),
        ]);
        let m = read(d.path());
        let before = crate::scene::analysis::analyze(Path::new("s"), None, d.path(), &[]).unwrap();
        std::fs::remove_file(d.path().join("s.pov")).unwrap();
        std::fs::remove_file(d.path().join("moves.inc")).unwrap();
        let a = m.analysis(&Overrides::default());
        assert_eq!(a.statements, before.statements);
        assert_eq!(a.statements.len(), 2);
        assert!(a.statements[0].dynamic.is_some() && a.statements[1].dynamic.is_none());
        let asked = crate::scene::reach_questions::questions(&m, &m.facts).unwrap();
        assert_eq!(asked.len(), 1);
        let out = d.path().join("static");
        let main =
            crate::passes::write_variant(&m, &a, &crate::passes::Variant::Static, &out).unwrap();
        assert!(
            std::fs::read_to_string(main)
                .unwrap()
                .contains("1-moves.inc")
        );
        let copy = std::fs::read_to_string(out.join("files/1-moves.inc")).unwrap();
        assert!(copy.starts_with("#declare Pipov_Hidden"), "{copy}");
    }

    /// The analysis is computed once for the same overrides, whoever asks.
    #[test]
    fn the_analysis_is_computed_once() {
        let d = scene(&[("s.pov", "#declare K = clock;\nsphere { K, 1 }\n")]);
        let m = read(d.path());
        let none = Overrides::default();
        let first = m.analysis(&none);
        let again = m.analysis(&none);
        assert!(Arc::ptr_eq(&first, &again));
        assert_eq!(m.analyses(), 1);
        let constant = Overrides {
            constant: vec!["K".into()],
            ..Overrides::default()
        };
        assert!(m.analysis(&constant).statements[0].dynamic.is_none());
        assert_eq!(m.analyses(), 2);
    }

    /// What the walk reaches and cannot follow is data: where, and why.
    #[test]
    fn unfollowed_includes_say_where_and_why() {
        let d = scene(&[(
            "s.pov",
            "#include concat(\"a\", \".inc\")\n\n#include \"gone.inc\"\n",
        )]);
        let a = read(d.path()).analysis(&Overrides::default());
        let got: Vec<(u32, NotFollowed)> =
            a.unfollowed.iter().map(|u| (u.place.line, u.why)).collect();
        assert_eq!(
            got,
            [(1, NotFollowed::ComputedName), (3, NotFollowed::NotFound)]
        );
        assert_eq!(a.unfollowed[0].place.file, d.path().join("s.pov"));
        assert!(a.unfollowed[1].to_string().contains("gone.inc"));
    }
}
