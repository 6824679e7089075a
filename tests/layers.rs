//! The layers of docs/DESIGN.md ("Layers"), checked from the code. Every file of `src/` is read
//! with `syn`; every path that names something of this crate (`crate::`, `super::`, `self::`, a
//! child module, a name brought in by a `use`) is followed through the modules and their `use`
//! declarations (re-exports count) to the file that defines it. Code under `#[cfg(test)]` does
//! not count. The test fails on an edge from a file to a file of a higher layer, and on any circle
//! between files. Its fixtures plant an upward import, a re-export, a circle and test-only code
//! into a copy of `src/` and check that it fails (or not) on each.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};

use syn::visit::Visit;

/// From the bottom: a module belongs to the layer of the longest prefix listed here. Modules of
/// one layer may use each other, without a circle.
const LAYERS: &[(&str, &[&str])] = &[
    ("base", &["options", "image", "scene"]),
    ("passes", &["passes"]),
    ("simulation engine", &["sim::engine", "sim::model_input"]),
    ("plan", &["plan"]),
    ("run", &["run"]),
    ("render", &["render"]),
    ("report", &["report"]),
    ("tools", &["verify", "bench", "farm", "sim"]),
    ("cli", &["cli"]),
];

/// A module path below the crate root: `["plan", "auto"]` is `crate::plan::auto`.
type ModPath = Vec<String>;

#[derive(Default)]
struct Module {
    /// The file that holds the module (an inline module shares its parent's).
    file: usize,
    children: BTreeSet<String>,
    /// Names of the items defined here (functions, types, constants, traits, macros).
    items: BTreeSet<String>,
    /// A name brought in by `use` (public or not) and the absolute path it stands for.
    uses: BTreeMap<String, ModPath>,
    /// `use x::*` of a module of this crate.
    globs: Vec<ModPath>,
}

/// One reference from a file to a path of the crate, with where it is written.
struct Reference {
    module: ModPath,
    path: ModPath,
    line: usize,
    text: String,
}

struct Crate {
    files: Vec<PathBuf>,
    modules: HashMap<ModPath, Module>,
    references: Vec<(usize, Reference)>,
}

#[derive(Debug, PartialEq, Eq, PartialOrd, Ord, Clone)]
struct Edge {
    from: usize,
    to: usize,
}

fn is_test_only(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| {
        a.path().is_ident("cfg") && {
            let tokens = match &a.meta {
                syn::Meta::List(l) => l.tokens.to_string(),
                _ => String::new(),
            };
            let words: Vec<&str> = tokens
                .split(|c: char| !c.is_alphanumeric() && c != '_')
                .filter(|w| !w.is_empty())
                .collect();
            words.contains(&"test") && !words.contains(&"not")
        }
    })
}

fn item_attrs(item: &syn::Item) -> &[syn::Attribute] {
    use syn::Item::*;
    match item {
        Const(i) => &i.attrs,
        Enum(i) => &i.attrs,
        ExternCrate(i) => &i.attrs,
        Fn(i) => &i.attrs,
        ForeignMod(i) => &i.attrs,
        Impl(i) => &i.attrs,
        Macro(i) => &i.attrs,
        Mod(i) => &i.attrs,
        Static(i) => &i.attrs,
        Struct(i) => &i.attrs,
        Trait(i) => &i.attrs,
        TraitAlias(i) => &i.attrs,
        Type(i) => &i.attrs,
        Union(i) => &i.attrs,
        Use(i) => &i.attrs,
        _ => &[],
    }
}

fn item_name(item: &syn::Item) -> Option<String> {
    use syn::Item::*;
    let ident = match item {
        Const(i) => &i.ident,
        Enum(i) => &i.ident,
        Fn(i) => &i.sig.ident,
        Static(i) => &i.ident,
        Struct(i) => &i.ident,
        Trait(i) => &i.ident,
        TraitAlias(i) => &i.ident,
        Type(i) => &i.ident,
        Union(i) => &i.ident,
        Macro(i) => i.ident.as_ref()?,
        _ => return None,
    };
    Some(ident.to_string())
}

/// The file of child module `name` of a module held in `file`.
fn child_file(file: &Path, name: &str) -> PathBuf {
    let stem = file.file_stem().unwrap().to_string_lossy();
    let dir = if stem == "mod" || stem == "lib" {
        file.parent().unwrap().to_path_buf()
    } else {
        file.with_extension("")
    };
    let flat = dir.join(format!("{name}.rs"));
    if flat.is_file() {
        flat
    } else {
        dir.join(name).join("mod.rs")
    }
}

/// A `use` tree flattened into (name it binds or `*`, path as written).
fn flatten_use(tree: &syn::UseTree, prefix: &mut Vec<String>, out: &mut Vec<(String, ModPath)>) {
    match tree {
        syn::UseTree::Path(p) => {
            prefix.push(p.ident.to_string());
            flatten_use(&p.tree, prefix, out);
            prefix.pop();
        }
        syn::UseTree::Name(n) => {
            let name = n.ident.to_string();
            if name == "self" {
                out.push((prefix.last().cloned().unwrap_or_default(), prefix.clone()));
            } else {
                let mut path = prefix.clone();
                path.push(name.clone());
                out.push((name, path));
            }
        }
        syn::UseTree::Rename(r) => {
            let mut path = prefix.clone();
            let name = r.ident.to_string();
            if name != "self" {
                path.push(name);
            }
            out.push((r.rename.to_string(), path));
        }
        syn::UseTree::Glob(_) => out.push(("*".into(), prefix.clone())),
        syn::UseTree::Group(g) => {
            for t in &g.items {
                flatten_use(t, prefix, out);
            }
        }
    }
}

/// Collects every path of a module's own code (not its nested modules, not test-only items).
struct Paths<'a> {
    module: &'a ModPath,
    found: Vec<Reference>,
}

impl<'a> Paths<'a> {
    fn push(&mut self, segments: ModPath, line: usize) {
        if segments.len() > 1
            || matches!(
                segments.first().map(String::as_str),
                Some("super" | "crate" | "self")
            )
        {
            let text = segments.join("::");
            self.found.push(Reference {
                module: self.module.clone(),
                path: segments,
                line,
                text,
            });
        }
    }
}

impl<'ast> Visit<'ast> for Paths<'_> {
    fn visit_item(&mut self, item: &'ast syn::Item) {
        if is_test_only(item_attrs(item)) || matches!(item, syn::Item::Mod(_) | syn::Item::Use(_)) {
            return;
        }
        syn::visit::visit_item(self, item);
    }
    fn visit_impl_item(&mut self, item: &'ast syn::ImplItem) {
        let attrs = match item {
            syn::ImplItem::Fn(f) => &f.attrs,
            syn::ImplItem::Const(c) => &c.attrs,
            syn::ImplItem::Type(t) => &t.attrs,
            _ => return syn::visit::visit_impl_item(self, item),
        };
        if !is_test_only(attrs) {
            syn::visit::visit_impl_item(self, item);
        }
    }
    fn visit_stmt(&mut self, stmt: &'ast syn::Stmt) {
        if let syn::Stmt::Item(syn::Item::Use(u)) = stmt {
            // A `use` inside a function counts as a path of its own.
            let mut flat = Vec::new();
            flatten_use(&u.tree, &mut Vec::new(), &mut flat);
            let line = u.use_token.span.start().line;
            for (_, path) in flat {
                self.push(path, line);
            }
            return;
        }
        syn::visit::visit_stmt(self, stmt);
    }
    /// `pub(super)` and `pub(in crate::x)` say who may see an item, not what it uses.
    fn visit_visibility(&mut self, _: &'ast syn::Visibility) {}
    fn visit_path(&mut self, path: &'ast syn::Path) {
        let segments = path.segments.iter().map(|s| s.ident.to_string()).collect();
        let line = path
            .segments
            .first()
            .map_or(0, |s| s.ident.span().start().line);
        self.push(segments, line);
        syn::visit::visit_path(self, path);
    }
    fn visit_macro(&mut self, mac: &'ast syn::Macro) {
        self.visit_path(&mac.path);
        // `format!`, `write!`, `vec!`, `assert!` and the like take expressions: read them too.
        let parser = syn::punctuated::Punctuated::<syn::Expr, syn::Token![,]>::parse_terminated;
        if let Ok(args) = mac.parse_body_with(parser) {
            for e in &args {
                self.visit_expr(e);
            }
        }
    }
}

impl Crate {
    fn read(src: &Path) -> Crate {
        let mut krate = Crate {
            files: Vec::new(),
            modules: HashMap::new(),
            references: Vec::new(),
        };
        krate.read_file(&src.join("lib.rs"), Vec::new());
        krate
    }

    fn read_file(&mut self, file: &Path, module: ModPath) {
        let text =
            std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let ast = syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        if is_test_only(&ast.attrs) {
            return;
        }
        let id = self.files.len();
        self.files.push(file.to_path_buf());
        self.read_items(file, id, module, &ast.items);
    }

    fn read_items(&mut self, file: &Path, id: usize, module: ModPath, items: &[syn::Item]) {
        let m = self.modules.entry(module.clone()).or_default();
        m.file = id;
        for item in items {
            if let syn::Item::Mod(md) = item
                && !is_test_only(&md.attrs)
            {
                m.children.insert(md.ident.to_string());
            }
        }
        let mut paths = Paths {
            module: &module,
            found: Vec::new(),
        };
        for item in items {
            if is_test_only(item_attrs(item)) {
                continue;
            }
            paths.visit_item(item);
            match item {
                syn::Item::Mod(m) => {
                    let name = m.ident.to_string();
                    self.modules
                        .get_mut(&module)
                        .unwrap()
                        .children
                        .insert(name.clone());
                    let mut child = module.clone();
                    child.push(name.clone());
                    match &m.content {
                        Some((_, inner)) => self.read_items(file, id, child, inner),
                        None => self.read_file(&child_file(file, &name), child),
                    }
                }
                syn::Item::Use(u) => {
                    let mut flat = Vec::new();
                    flatten_use(&u.tree, &mut Vec::new(), &mut flat);
                    let line = u.use_token.span.start().line;
                    for (name, path) in flat {
                        paths.push(path.clone(), line);
                        let Some(abs) = self.absolute(&module, &path) else {
                            continue;
                        };
                        let m = self.modules.get_mut(&module).unwrap();
                        if name == "*" {
                            m.globs.push(abs);
                        } else {
                            m.uses.insert(name, abs);
                        }
                    }
                }
                _ => {
                    if let Some(name) = item_name(item) {
                        self.modules.get_mut(&module).unwrap().items.insert(name);
                    }
                }
            }
        }
        let found = std::mem::take(&mut paths.found);
        self.references.extend(found.into_iter().map(|r| (id, r)));
    }

    /// The absolute path of a path written in `module`, or `None` if it leaves the crate (a path
    /// whose first name is not `crate`, `self`, `super` or a child module).
    fn absolute(&self, module: &ModPath, path: &ModPath) -> Option<ModPath> {
        let mut base = module.clone();
        let mut rest = path.as_slice();
        match rest.first().map(String::as_str) {
            Some("crate") => {
                base.clear();
                rest = &rest[1..];
            }
            Some("self") => rest = &rest[1..],
            Some("super") => {
                while rest.first().is_some_and(|s| s == "super") {
                    base.pop()?;
                    rest = &rest[1..];
                }
            }
            Some(first) if self.modules.get(module)?.children.contains(first) => {}
            _ => return None,
        }
        Some(base.into_iter().chain(rest.iter().cloned()).collect())
    }

    /// The file that defines what an absolute path names.
    fn resolve(&self, path: &[String], depth: usize) -> Option<usize> {
        let mut module: ModPath = Vec::new();
        for (i, seg) in path.iter().enumerate() {
            let m = self.modules.get(&module)?;
            if m.children.contains(seg) {
                module.push(seg.clone());
                continue;
            }
            if m.items.contains(seg) || depth > 16 {
                return Some(m.file);
            }
            if let Some(target) = m.uses.get(seg) {
                let full: ModPath = target.iter().chain(&path[i + 1..]).cloned().collect();
                if full
                    .first()
                    .is_some_and(|s| self.modules[&Vec::new()].children.contains(s))
                {
                    return self.resolve(&full, depth + 1).or(Some(m.file));
                }
                return Some(m.file);
            }
            for glob in &m.globs {
                let full: ModPath = glob.iter().chain(&path[i..]).cloned().collect();
                if let Some(f) = self.resolve(&full, depth + 1) {
                    return Some(f);
                }
            }
            return Some(m.file);
        }
        self.modules.get(&module).map(|m| m.file)
    }

    /// Resolves a path as written in `module`: `None` for other crates and the prelude.
    fn target(&self, module: &ModPath, path: &ModPath) -> Option<usize> {
        let first = path.first()?;
        let m = self.modules.get(module)?;
        let abs =
            if matches!(first.as_str(), "crate" | "self" | "super") || m.children.contains(first) {
                self.absolute(module, path)?
            } else if let Some(target) = m.uses.get(first) {
                target.iter().chain(&path[1..]).cloned().collect()
            } else {
                return None;
            };
        if abs.is_empty() || !self.modules[&Vec::new()].children.contains(&abs[0]) {
            return None;
        }
        self.resolve(&abs, 0)
    }

    /// Every edge between two files, with the first place that makes it.
    fn edges(&self) -> BTreeMap<Edge, String> {
        let mut edges = BTreeMap::new();
        for (from, r) in &self.references {
            let Some(to) = self.target(&r.module, &r.path) else {
                continue;
            };
            if to != *from {
                edges
                    .entry(Edge { from: *from, to })
                    .or_insert_with(|| format!("{}:{}: `{}`", self.name(*from), r.line, r.text));
            }
        }
        edges
    }

    fn name(&self, file: usize) -> String {
        let path = &self.files[file];
        let src = self.files[0].parent().unwrap();
        format!("src/{}", path.strip_prefix(src).unwrap_or(path).display())
    }

    fn module_of(&self, file: usize) -> ModPath {
        let mut best: Option<&ModPath> = None;
        for (path, m) in &self.modules {
            if m.file == file && best.is_none_or(|b| path.len() < b.len()) {
                best = Some(path);
            }
        }
        best.cloned().unwrap_or_default()
    }
}

/// The layer of a module: its index in [`LAYERS`], or `None` for the crate root.
fn layer(module: &ModPath) -> Option<usize> {
    let text = module.join("::");
    let mut best: Option<(usize, usize)> = None;
    for (i, (_, prefixes)) in LAYERS.iter().enumerate() {
        for p in *prefixes {
            let hit = text == *p || text.starts_with(&format!("{p}::"));
            if hit && best.is_none_or(|(len, _)| p.len() > len) {
                best = Some((p.len(), i));
            }
        }
    }
    best.map(|(_, i)| i)
}

/// The files that lie on a circle, each circle as its files and the edges between them.
fn circles(n: usize, edges: &BTreeMap<Edge, String>) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new(); n];
    for e in edges.keys() {
        out[e.from].push(e.to);
    }
    // Tarjan's strongly connected components, iteratively.
    let (mut index, mut low, mut on) = (vec![usize::MAX; n], vec![0; n], vec![false; n]);
    let (mut stack, mut found, mut next) = (Vec::new(), Vec::new(), 0);
    for root in 0..n {
        if index[root] != usize::MAX {
            continue;
        }
        let mut work = vec![(root, 0)];
        while let Some(&mut (v, ref mut i)) = work.last_mut() {
            if *i == 0 {
                index[v] = next;
                low[v] = next;
                next += 1;
                stack.push(v);
                on[v] = true;
            }
            if let Some(&w) = out[v].get(*i) {
                *i += 1;
                if index[w] == usize::MAX {
                    work.push((w, 0));
                } else if on[w] {
                    low[v] = low[v].min(index[w]);
                }
                continue;
            }
            work.pop();
            if let Some(&(parent, _)) = work.last() {
                low[parent] = low[parent].min(low[v]);
            }
            if low[v] == index[v] {
                let mut scc = Vec::new();
                while let Some(w) = stack.pop() {
                    on[w] = false;
                    scc.push(w);
                    if w == v {
                        break;
                    }
                }
                if scc.len() > 1 {
                    scc.sort();
                    found.push(scc);
                }
            }
        }
    }
    found
}

/// What is wrong with the layering of the crate under `src`, one line each.
fn violations(src: &Path) -> Vec<String> {
    let krate = Crate::read(src);
    let edges = krate.edges();
    let mut out = Vec::new();
    for file in 1..krate.files.len() {
        if layer(&krate.module_of(file)).is_none() {
            out.push(format!(
                "{} is in no layer: add its module to LAYERS",
                krate.name(file)
            ));
        }
    }
    for (e, at) in &edges {
        let (Some(from), Some(to)) = (
            layer(&krate.module_of(e.from)),
            layer(&krate.module_of(e.to)),
        ) else {
            continue;
        };
        if to > from {
            out.push(format!(
                "upward: {at} reaches {} ({} layer) from the {} layer",
                krate.name(e.to),
                LAYERS[to].0,
                LAYERS[from].0
            ));
        }
    }
    for scc in circles(krate.files.len(), &edges) {
        let inside: Vec<&String> = edges
            .iter()
            .filter(|(e, _)| scc.contains(&e.from) && scc.contains(&e.to))
            .map(|(_, at)| at)
            .collect();
        let names: Vec<String> = scc.iter().map(|&f| krate.name(f)).collect();
        out.push(format!(
            "circle between {}:\n    {}",
            names.join(", "),
            inside
                .iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join("\n    ")
        ));
    }
    out
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn the_layers_point_one_way_and_no_files_form_a_circle() {
    let found = violations(&src());
    assert!(
        found.is_empty(),
        "{} violation(s):\n{}",
        found.len(),
        found.join("\n")
    );
}

#[test]
fn every_file_of_src_is_read() {
    let krate = Crate::read(&src());
    let read: BTreeSet<PathBuf> = krate.files.iter().cloned().collect();
    let mut dirs = vec![src()];
    let mut missing = Vec::new();
    while let Some(dir) = dirs.pop() {
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") && p != src().join("main.rs") {
                let text = std::fs::read_to_string(&p).unwrap();
                // A file of tests only is declared under `#[cfg(test)]` and is not read.
                if !read.contains(&p) && !text.contains("use super::*") {
                    missing.push(p);
                }
            }
        }
    }
    assert!(missing.is_empty(), "not read as modules: {missing:?}");
    assert!(
        krate.files.len() > 100,
        "only {} files read",
        krate.files.len()
    );
}

/// A copy of `src/` with `text` appended to the file `file` (relative to `src/`).
fn planted(file: &str, text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let copy = dir.path().join("src");
    let mut todo = vec![src()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            let to = copy.join(p.strip_prefix(src()).unwrap());
            if p.is_dir() {
                todo.push(p);
            } else {
                std::fs::create_dir_all(to.parent().unwrap()).unwrap();
                std::fs::copy(&p, &to).unwrap();
            }
        }
    }
    let target = copy.join(file);
    let mut body = std::fs::read_to_string(&target).unwrap();
    body.push_str(text);
    std::fs::write(&target, body).unwrap();
    (dir, copy)
}

#[test]
fn a_planted_upward_import_fails() {
    let (_keep, copy) = planted(
        "options/mod.rs",
        "\npub fn planted() { crate::cli::run(); }\n",
    );
    let found = violations(&copy);
    assert!(
        found
            .iter()
            .any(|v| v.starts_with("upward: src/options/mod.rs:")
                && v.contains("reaches src/cli.rs (cli layer) from the base layer")),
        "{found:#?}"
    );
}

#[test]
fn a_planted_re_export_counts_and_test_code_does_not() {
    let (_keep, copy) = planted("image/mod.rs", "\npub use crate::plan as planted;\n");
    let found = violations(&copy);
    assert!(
        found
            .iter()
            .any(|v| v.starts_with("upward: src/image/mod.rs:") && v.contains("(plan layer)")),
        "{found:#?}"
    );
    let test_only = "\n#[cfg(test)]\nmod planted {\n    use crate::cli;\n    fn f() { crate::render::x(); cli::run(); }\n}\n\
        #[cfg(test)]\nfn planted() { crate::cli::run(); }\n";
    let (_keep, copy) = planted("image/mod.rs", test_only);
    assert_eq!(violations(&copy), violations(&src()));
}

#[test]
fn a_planted_circle_between_two_files_of_one_layer_fails() {
    // The reverse of an edge that the code has between two files of one layer.
    let krate = Crate::read(&src());
    let edges = krate.edges();
    let edge = edges
        .keys()
        .find(|e| {
            let (a, b) = (krate.module_of(e.from), krate.module_of(e.to));
            layer(&a) == layer(&b) && !a.is_empty() && !b.is_empty() && a.len() == b.len()
        })
        .expect("an edge within one layer");
    let (from, to) = (krate.module_of(edge.from), krate.module_of(edge.to));
    let file = krate.name(edge.to);
    let back = format!(
        "\npub fn planted() {{ crate::{}::planted_x(); }}\n",
        from.join("::")
    );
    let (_keep, copy) = planted(file.strip_prefix("src/").unwrap(), &back);
    let found = violations(&copy);
    let (a, b) = (krate.name(edge.from), krate.name(edge.to));
    assert!(
        found
            .iter()
            .any(|v| v.starts_with("circle between") && v.contains(&a) && v.contains(&b)),
        "planted {} -> {}: {found:#?}",
        to.join("::"),
        from.join("::")
    );
    assert!(found.iter().all(|v| !v.starts_with("upward")), "{found:#?}");
}
