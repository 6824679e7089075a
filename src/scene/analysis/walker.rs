//! The walk over a scene's tokens in the order POV-Ray reads them: includes expanded where they
//! happen, macro bodies expanded at each call, loops iterated to a fixpoint. The state is the set
//! of identifiers that depend on time at the current point; nothing is evaluated.

use std::collections::{HashMap, HashSet};
use std::ops::Range;
use std::path::PathBuf;
use std::sync::Arc;

use super::lexer::{SourceFile, Tk};
use super::{Annotation, Kind, NotFollowed, SceneStatement, Unfollowed, Why};
use crate::scene::Place;
use crate::scene::scene_model::{SceneModel, Target};

mod control_flow;
mod declare;
mod files;
mod macros;

/// POV-Ray 3.7's identifiers that change from frame to frame (or with the animation settings).
pub(crate) const SEEDS: &[&str] = &[
    "clock",
    "clock_delta",
    "clock_on",
    "frame_number",
    "initial_clock",
    "final_clock",
    "initial_frame",
    "final_frame",
];

/// Every object keyword of POV-Ray 3.7 (and `ovus`/`lemon` of later versions, harmlessly).
const OBJECTS: &[&str] = &[
    "bicubic_patch",
    "blob",
    "box",
    "cone",
    "cubic",
    "cylinder",
    "difference",
    "disc",
    "height_field",
    "intersection",
    "isosurface",
    "julia_fractal",
    "lathe",
    "lemon",
    "light_group",
    "merge",
    "mesh",
    "mesh2",
    "object",
    "ovus",
    "parametric",
    "plane",
    "poly",
    "polygon",
    "polynomial",
    "prism",
    "quadric",
    "quartic",
    "smooth_triangle",
    "sor",
    "sphere",
    "sphere_sweep",
    "superellipsoid",
    "text",
    "torus",
    "triangle",
    "union",
];

const GLOBALS: &[&str] = &[
    "global_settings",
    "background",
    "sky_sphere",
    "fog",
    "rainbow",
    "media",
];

/// Objects without finite bounds of their own.
const UNBOUNDED: &[&str] = &["plane", "quadric", "poly", "cubic", "quartic", "polynomial"];

/// Tokens processed before the walk gives up precision (every later statement is dynamic).
const BUDGET: usize = 20_000_000;
const MAX_INCLUDE_DEPTH: usize = 64;
const MAX_LOOP_ROUNDS: usize = 64;

fn scene_kind(word: &str) -> Option<Kind> {
    if OBJECTS.contains(&word) {
        Some(Kind::Object {
            keyword: word.to_string(),
        })
    } else if word == "light_source" {
        Some(Kind::Light { in_object: false })
    } else if word == "camera" {
        Some(Kind::Camera)
    } else if GLOBALS.contains(&word) {
        Some(Kind::Global {
            keyword: word.to_string(),
        })
    } else {
        None
    }
}

fn why(text: impl Into<String>) -> Why {
    Why { text: text.into() }
}

type State = HashMap<String, Why>;

fn union(mut a: State, b: &State) -> State {
    for (k, v) in b {
        a.entry(k.clone()).or_insert_with(|| v.clone());
    }
    a
}

/// What a span of tokens turned out to contain.
#[derive(Debug, Default, Clone)]
pub(crate) struct Found {
    pub why: Option<Why>,
    /// The first time-dependent identifier mentioned, for "declared from X".
    pub ident: Option<String>,
    pub light: bool,
    pub unbounded_ref: bool,
}

impl Found {
    fn note(&mut self, w: Why, ident: Option<&str>) {
        if self.why.is_none() {
            self.why = Some(w);
            self.ident = ident.map(str::to_string);
        }
    }

    fn merge(&mut self, other: Found) {
        if let Some(w) = other.why {
            self.note(w, other.ident.as_deref());
        }
        self.light |= other.light;
        self.unbounded_ref |= other.unbounded_ref;
    }
}

#[derive(Debug, Clone)]
pub(crate) struct Ctx {
    /// Set inside a conditional, loop or macro expansion whose control depends on time.
    pub dynamic: Option<Why>,
    pub in_loop: bool,
    pub in_macro: Option<String>,
    /// Outside any statement: scene keywords start statements.
    pub statement: bool,
}

impl Ctx {
    pub fn top() -> Ctx {
        Ctx {
            dynamic: None,
            in_loop: false,
            in_macro: None,
            statement: true,
        }
    }

    fn expr(&self) -> Ctx {
        Ctx {
            statement: false,
            ..self.clone()
        }
    }

    fn with_dynamic(&self, d: Option<Why>) -> Ctx {
        Ctx {
            dynamic: self.dynamic.clone().or(d),
            ..self.clone()
        }
    }
}

#[derive(Debug, Clone)]
struct Macro {
    file: usize,
    params: Vec<String>,
    body: Range<usize>,
    defined_dynamic: Option<Why>,
    light: bool,
    unbounded: bool,
}

#[derive(Debug, Clone, PartialEq, Eq, Hash)]
struct MemoKey {
    name: String,
    params: Vec<bool>,
    dynamic: bool,
    in_loop: bool,
    /// Which identifiers depend on time before the call.
    state: u64,
}

/// What walking a macro call did, to replay for the same call in the same state.
#[derive(Debug, Clone)]
struct Memo {
    added: Vec<(String, Why)>,
    removed: Vec<String>,
    logged: Vec<String>,
    found: Found,
}

/// Names made local by `#local` or macro parameters, with what they were before.
#[derive(Debug, Default)]
struct Scope {
    saved: HashMap<String, Option<Why>>,
}

/// Where a scene statement starts: its source file, that file's index among the walker's
/// files, and the index of its first token.
#[derive(Clone, Copy)]
struct StatementStart<'s> {
    src: &'s Arc<SourceFile>,
    f: usize,
    i: usize,
}

pub(crate) struct Walker<'m> {
    /// Where the files come from: nothing is read here.
    model: &'m SceneModel,
    pub files: Vec<Arc<SourceFile>>,
    /// The model's index of each of `files`.
    in_model: Vec<usize>,
    by_path: HashMap<PathBuf, usize>,
    state: State,
    macros: HashMap<String, Macro>,
    scopes: Vec<Scope>,
    macro_stack: Vec<String>,
    include_depth: usize,
    /// Inside a macro definition's trial walk: nothing it finds about identifiers is reported.
    speculative: usize,
    spent: usize,
    exhausted: bool,
    unbounded_ids: HashSet<String>,
    light_ids: HashSet<String>,
    pub records: Vec<SceneStatement>,
    record_at: HashMap<(usize, usize), usize>,
    pub dynamic_identifiers: Vec<(String, Why)>,
    reported: HashSet<String>,
    pub dynamic_macros: Vec<(String, Why)>,
    pub warnings: Vec<String>,
    /// The includes this walk reached and did not follow (also in `warnings`).
    pub unfollowed: Vec<Unfollowed>,
    /// The scene writes files (so a `#read` may see what an earlier frame wrote).
    pub scene_writes: bool,
    /// Identifiers the user declared time-dependent (`--dynamic`) or constant (`--static`).
    pub overrides: super::Overrides,
    pub saw_write: bool,
    pub saw_read: bool,
    /// One list per statement being walked: what its text assigns.
    assign_log: Vec<Vec<String>>,
    memo: HashMap<MemoKey, Memo>,
}

impl<'m> Walker<'m> {
    pub fn new(model: &'m SceneModel, scene_writes: bool) -> Walker<'m> {
        let state = SEEDS
            .iter()
            .map(|s| (s.to_string(), why(format!("uses {s}"))))
            .collect();
        Walker {
            model,
            files: Vec::new(),
            in_model: Vec::new(),
            by_path: HashMap::new(),
            state,
            macros: HashMap::new(),
            scopes: Vec::new(),
            macro_stack: Vec::new(),
            include_depth: 0,
            speculative: 0,
            spent: 0,
            exhausted: false,
            unbounded_ids: HashSet::new(),
            light_ids: HashSet::new(),
            records: Vec::new(),
            record_at: HashMap::new(),
            dynamic_identifiers: Vec::new(),
            reported: HashSet::new(),
            dynamic_macros: Vec::new(),
            warnings: Vec::new(),
            unfollowed: Vec::new(),
            scene_writes,
            overrides: super::Overrides::default(),
            saw_write: false,
            saw_read: false,
            assign_log: Vec::new(),
            memo: HashMap::new(),
        }
    }

    /// An include reached and not followed (at token `i` of `src`): what it adds is unknown.
    fn not_followed(&mut self, src: &SourceFile, i: usize, why: NotFollowed, w: String) {
        if self.speculative == 0 && !self.unfollowed.iter().any(|u| u.message == w) {
            self.unfollowed.push(Unfollowed {
                place: Place {
                    file: src.path.clone(),
                    line: src.toks.get(i).map_or(0, |t| t.line),
                },
                why,
                message: w.clone(),
            });
        }
        self.warn(w);
    }

    fn warn(&mut self, w: String) {
        // A macro definition's trial walk: a real call says it, where it matters.
        if self.speculative > 0 {
            return;
        }
        if !self.warnings.contains(&w) {
            self.warnings.push(w);
        }
    }

    /// The model's file `m` in this walk (added the first time); its index in `files`.
    pub fn load(&mut self, m: usize) -> usize {
        let src = &self.model.files()[m].source;
        if let Some(&i) = self.by_path.get(&src.path) {
            return i;
        }
        self.files.push(Arc::clone(src));
        self.in_model.push(m);
        self.by_path.insert(src.path.clone(), self.files.len() - 1);
        self.files.len() - 1
    }

    /// Walk a whole file at top level (the header or the input).
    pub fn walk_file(&mut self, f: usize) {
        let len = self.files[f].toks.len();
        let mut found = Found::default();
        self.run(f, 0, len, &Ctx::top(), &mut found);
    }

    fn run(&mut self, f: usize, mut i: usize, end: usize, ctx: &Ctx, found: &mut Found) {
        let src = Arc::clone(&self.files[f]);
        let end = end.min(src.toks.len());
        while i < end {
            self.spent += 1;
            if self.spent > BUDGET && !self.exhausted {
                self.exhausted = true;
                self.warn(format!(
                    "analysis stopped being precise at {} (scene too large to follow): every later statement is dynamic",
                    src.place(i)
                ));
            }
            let next = match src.toks[i].kind {
                Tk::Directive => self.directive(&src, f, i, end, ctx, found),
                Tk::Word => self.word(&src, f, i, ctx, found),
                _ => i + 1,
            };
            i = next.max(i + 1);
        }
    }

    fn mention(&mut self, name: &str, found: &mut Found) {
        if self.overrides.dynamic.iter().any(|d| d == name) {
            found.note(why(format!("uses {name} (given as --dynamic)")), Some(name));
        } else if self.overrides.constant.iter().any(|c| c == name) {
            // The user says it never changes (`--static`): its uses make nothing dynamic.
        } else if let Some(w) = self.state.get(name) {
            let text = if SEEDS.contains(&name) {
                w.text.clone()
            } else {
                format!("uses {name} ({})", w.text)
            };
            found.note(why(text), Some(name));
        }
        if self.light_ids.contains(name) {
            found.light = true;
        }
        if self.unbounded_ids.contains(name) {
            found.unbounded_ref = true;
        }
    }

    fn word(
        &mut self,
        src: &Arc<SourceFile>,
        f: usize,
        i: usize,
        ctx: &Ctx,
        found: &mut Found,
    ) -> usize {
        let name = src.toks[i].text.as_str();
        if ctx.statement
            && src.is_punct(i + 1, "{")
            && let Some(kind) = scene_kind(name)
        {
            return self.statement(StatementStart { src, f, i }, i + 1, kind, ctx, found);
        }
        if src.is_punct(i + 1, "(") && self.macros.contains_key(name) {
            return self.call(src, f, i, ctx, found);
        }
        if name == "rand" && src.is_punct(i + 1, "(") && src.is_word(i + 2) {
            let stream = src.toks[i + 2].text.clone();
            self.mention(&stream, found);
            self.log(&stream);
            if let Some(d) = &ctx.dynamic {
                let w = why(format!(
                    "rand({stream}) drawn at {} {}",
                    src.place(i),
                    d.text
                ));
                self.assign(&stream, Some(w), false, true);
            }
            return i + 3;
        }
        if name == "light_source" {
            found.light = true;
        }
        self.mention(name, found);
        i + 1
    }

    fn statement(
        &mut self,
        start: StatementStart<'_>,
        brace: usize,
        kind: Kind,
        ctx: &Ctx,
        outer: &mut Found,
    ) -> usize {
        let StatementStart { src, f, i } = start;
        let close = src.close_of(brace);
        let mut found = Found::default();
        self.assign_log.push(Vec::new());
        self.run(f, brace + 1, close, &ctx.expr(), &mut found);
        let assigns = self.assign_log.pop().unwrap_or_default();
        let annotation = annotation(src, i);
        let dynamic = match annotation {
            Some(Annotation::Static) => None,
            Some(Annotation::Dynamic) => Some(why("annotated // pipov: dynamic")),
            None if self.exhausted => Some(why("the scene was too large to analyse")),
            None => ctx.dynamic.clone().or(found.why.clone()),
        };
        let last = close.min(src.toks.len() - 1);
        let unbounded =
            span_unbounded(src, i, last) || (found.unbounded_ref && !group_bounded(src, brace));
        let is_light = matches!(kind, Kind::Light { .. });
        let contains_light = found.light && !is_light;
        outer.light |= found.light || is_light;
        outer.unbounded_ref |= unbounded;
        if let Some(d) = &dynamic {
            outer.note(d.clone(), None);
        }
        match self.record_at.get(&(f, i)) {
            Some(&r) => {
                let rec = &mut self.records[r];
                if rec.dynamic.is_none() {
                    rec.dynamic = dynamic;
                }
                rec.in_loop |= ctx.in_loop;
                rec.unbounded |= unbounded;
                rec.contains_light |= contains_light;
                for a in assigns {
                    if !rec.assigns.contains(&a) {
                        rec.assigns.push(a);
                    }
                }
                if rec.in_macro.is_none() {
                    rec.in_macro = ctx.in_macro.clone();
                }
            }
            None => {
                let id = self.records.len();
                self.records.push(SceneStatement {
                    id,
                    kind,
                    file: src.path.clone(),
                    bytes: src.toks[i].bytes.start..src.toks[last].bytes.end,
                    line: src.toks[i].line,
                    end_line: src.toks[last].line,
                    in_macro: ctx.in_macro.clone(),
                    in_loop: ctx.in_loop,
                    dynamic,
                    unbounded,
                    contains_light,
                    annotation,
                    assigns,
                });
                self.record_at.insert((f, i), id);
            }
        }
        close + 1
    }

    /// Set (or clear) an identifier's time dependence. `local`: `#local` (or a parameter) in
    /// the innermost macro or include file; `partial`: an array element, which never makes the
    /// whole array time-independent.
    fn assign(&mut self, name: &str, dynamic: Option<Why>, local: bool, partial: bool) {
        self.log(name);
        if local {
            if let Some(scope) = self.scopes.last_mut() {
                let prior = self.state.get(name).cloned();
                scope.saved.entry(name.to_string()).or_insert(prior);
            }
        } else if let Some(d) = &dynamic {
            // A #declare while a local of that name hides it: the global may change too.
            for scope in &mut self.scopes {
                if let Some(saved) = scope.saved.get_mut(name)
                    && saved.is_none()
                {
                    *saved = Some(d.clone());
                }
            }
        }
        match dynamic {
            Some(d) => {
                if self.speculative == 0 && self.reported.insert(name.to_string()) {
                    self.dynamic_identifiers.push((name.to_string(), d.clone()));
                }
                self.state.entry(name.to_string()).or_insert(d);
            }
            None if !partial => {
                self.state.remove(name);
            }
            None => {}
        }
    }

    /// Note that the statements being walked change `name`.
    fn log(&mut self, name: &str) {
        for l in &mut self.assign_log {
            if !l.iter().any(|n| n == name) {
                l.push(name.to_string());
            }
        }
    }

    /// Bind a macro parameter (not something the text assigns).
    fn bind(&mut self, name: &str, dynamic: Option<Why>) {
        if let Some(scope) = self.scopes.last_mut() {
            let prior = self.state.get(name).cloned();
            scope.saved.entry(name.to_string()).or_insert(prior);
        }
        match dynamic {
            Some(d) => {
                self.state.insert(name.to_string(), d);
            }
            None => {
                self.state.remove(name);
            }
        }
    }

    fn push_scope(&mut self) {
        self.scopes.push(Scope::default());
    }

    fn pop_scope(&mut self) {
        if let Some(scope) = self.scopes.pop() {
            for (name, prior) in scope.saved {
                match prior {
                    Some(w) => {
                        self.state.insert(name, w);
                    }
                    None => {
                        self.state.remove(&name);
                    }
                }
            }
        }
    }

    /// The tokens of the parenthesized group at `i` (exclusive of the parentheses) and the index
    /// after it; an empty range at `i` when there is none.
    fn group(src: &SourceFile, i: usize) -> (Range<usize>, usize) {
        if src.is_punct(i, "(") {
            let close = src.close_of(i);
            (i + 1..close, close + 1)
        } else {
            (i..i, i)
        }
    }

    fn directive(
        &mut self,
        src: &Arc<SourceFile>,
        f: usize,
        i: usize,
        end: usize,
        ctx: &Ctx,
        found: &mut Found,
    ) -> usize {
        match src.toks[i].text.as_str() {
            "include" => self.include(src, f, i, ctx, found),
            "declare" | "local" => self.declare(src, f, i, end, ctx),
            "macro" => self.define_macro(src, f, i, ctx),
            "if" | "ifdef" | "ifndef" => self.conditional(src, f, i, ctx, found),
            "while" | "for" => self.looping(src, f, i, ctx, found),
            "switch" => self.switch(src, f, i, ctx, found),
            "undef" => {
                if src.is_word(i + 1) {
                    let name = src.toks[i + 1].text.clone();
                    let d = ctx
                        .dynamic
                        .as_ref()
                        .map(|d| why(format!("#undef at {} {}", src.place(i), d.text)));
                    self.assign(&name, d, false, false);
                }
                i + 2
            }
            "read" => self.read(src, f, i, ctx),
            "fopen" => self.fopen(src, f, i, ctx),
            "write" => {
                self.saw_write = true;
                i + 1
            }
            "default" if src.is_punct(i + 1, "{") => {
                if ctx.statement {
                    let kind = Kind::Global {
                        keyword: "#default".into(),
                    };
                    self.statement(StatementStart { src, f, i }, i + 1, kind, ctx, found)
                } else {
                    i + 1
                }
            }
            _ => i + 1,
        }
    }
}

/// A `// pipov: static|dynamic` comment on the statement's first line, or on the comment-only
/// lines right above it.
pub(crate) fn annotation(src: &SourceFile, i: usize) -> Option<Annotation> {
    if !src.has_annotations {
        return None;
    }
    let line = src.toks[i].line;
    let parse = |text: &str| {
        text.lines().find_map(|l| {
            let t = l
                .trim()
                .trim_start_matches('*')
                .trim_start()
                .to_ascii_lowercase();
            let rest = t.strip_prefix("pipov:")?.trim_start();
            if rest.starts_with("static") {
                Some(Annotation::Static)
            } else if rest.starts_with("dynamic") {
                Some(Annotation::Dynamic)
            } else {
                None
            }
        })
    };
    if let Some(a) = src
        .comments
        .iter()
        .filter(|c| c.first_line == line)
        .find_map(|c| parse(&c.text))
    {
        return Some(a);
    }
    // Walk up over lines that hold only comments.
    let mut l = line;
    loop {
        if l <= 1 {
            return None;
        }
        l -= 1;
        let on_line: Vec<_> = src
            .comments
            .iter()
            .filter(|c| c.first_line <= l && l <= c.last_line)
            .collect();
        if on_line.is_empty() {
            return None;
        }
        let first = on_line.iter().map(|c| c.first_line).min().unwrap_or(l);
        if (first..=l).any(|k| src.code_lines.contains(&k)) {
            // Code shares a line with the comment: it belongs to that code, not to us.
            return None;
        }
        if let Some(a) = on_line.iter().rev().find_map(|c| parse(&c.text)) {
            return Some(a);
        }
        l = first;
    }
}

/// Whether the brace group at `brace` has its own `clipped_by` or `bounded_by`.
fn group_bounded(src: &SourceFile, brace: usize) -> bool {
    let close = src.close_of(brace).min(src.toks.len());
    let mut j = brace + 1;
    while j < close {
        let t = &src.toks[j];
        if t.kind == Tk::Punct && matches!(t.text.as_str(), "{" | "(" | "[") {
            j = src.close_of(j) + 1;
            continue;
        }
        if t.kind == Tk::Word && matches!(t.text.as_str(), "clipped_by" | "bounded_by") {
            return true;
        }
        j += 1;
    }
    false
}

/// A text check: an unbounded primitive (or `inverse`) in `first..=last` that neither it nor any
/// group around it (up to the statement) bounds with `clipped_by`/`bounded_by`.
fn span_unbounded(src: &SourceFile, first: usize, last: usize) -> bool {
    let mut stack: Vec<usize> = Vec::new();
    let last = last.min(src.toks.len().saturating_sub(1));
    for k in first..=last {
        let t = &src.toks[k];
        match t.kind {
            Tk::Punct if t.text == "{" => stack.push(k),
            Tk::Punct if t.text == "}" => {
                stack.pop();
            }
            Tk::Word => {
                let primitive = UNBOUNDED.contains(&t.text.as_str()) && src.is_punct(k + 1, "{");
                if !primitive && t.text != "inverse" {
                    continue;
                }
                let in_bound = stack.iter().any(|&b| {
                    b > 0
                        && src.is_word(b - 1)
                        && matches!(src.toks[b - 1].text.as_str(), "clipped_by" | "bounded_by")
                });
                // An inverted child of an intersection or difference is bounded by its siblings.
                let in_intersection = !primitive
                    && stack.iter().any(|&b| {
                        b > 0
                            && src.is_word(b - 1)
                            && matches!(
                                src.toks[b - 1].text.as_str(),
                                "intersection" | "difference"
                            )
                    });
                if in_bound || in_intersection {
                    continue;
                }
                let own = primitive && group_bounded(src, k + 1);
                if !own && !stack.iter().any(|&b| group_bounded(src, b)) {
                    return true;
                }
            }
            _ => {}
        }
    }
    false
}

#[cfg(test)]
mod tests;
