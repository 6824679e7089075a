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
use crate::scene::model::{SceneModel, Target};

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
            return self.statement(src, f, i, i + 1, kind, ctx, found);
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

    #[allow(clippy::too_many_arguments)]
    fn statement(
        &mut self,
        src: &Arc<SourceFile>,
        f: usize,
        i: usize,
        brace: usize,
        kind: Kind,
        ctx: &Ctx,
        outer: &mut Found,
    ) -> usize {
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
                    self.statement(src, f, i, i + 1, kind, ctx, found)
                } else {
                    i + 1
                }
            }
            _ => i + 1,
        }
    }

    fn include(
        &mut self,
        src: &Arc<SourceFile>,
        f: usize,
        i: usize,
        ctx: &Ctx,
        found: &mut Found,
    ) -> usize {
        let name = match src.toks.get(i + 1) {
            Some(t) if t.kind == Tk::Str => t.text.clone(),
            _ => {
                // A computed name: see what it depends on, then go on without it.
                let j = i + 1;
                let stop = if src.is_word(j) && src.is_punct(j + 1, "(") {
                    src.close_of(j + 1) + 1
                } else {
                    j + 1
                };
                let mut nf = Found::default();
                self.run(f, j, stop, &ctx.expr(), &mut nf);
                let dep = match nf.why.or(ctx.dynamic.clone()) {
                    Some(w) => format!(
                        " (the name depends on time: {}; what it adds is unknown)",
                        w.text
                    ),
                    None => String::new(),
                };
                let w = format!(
                    "#include with a computed file name at {} not followed{dep}",
                    src.place(i)
                );
                self.not_followed(src, i, NotFollowed::ComputedName, w);
                return stop;
            }
        };
        // Resolved once, when the model read the files (it holds every literal include).
        let deep = self.include_depth >= MAX_INCLUDE_DEPTH;
        let (why, w) = match self.model.include(self.in_model[f], i).cloned() {
            Some(Target::File(m)) if !deep => {
                let g = self.load(m);
                self.include_depth += 1;
                self.push_scope();
                let len = self.files[g].toks.len();
                self.run(g, 0, len, ctx, found);
                self.pop_scope();
                self.include_depth -= 1;
                return i + 2;
            }
            Some(Target::File(_) | Target::Unreadable { .. }) if deep => (
                NotFollowed::TooDeep,
                format!(
                    "#include \"{name}\" at {}: includes nested too deeply, not followed",
                    src.place(i)
                ),
            ),
            Some(Target::Unreadable { path, error }) => (
                NotFollowed::Unreadable,
                format!(
                    "#include \"{name}\" at {}: cannot read {}: {error}",
                    src.place(i),
                    path.display()
                ),
            ),
            _ => (
                NotFollowed::NotFound,
                format!(
                    "#include \"{name}\" at {}: file not found, not followed",
                    src.place(i)
                ),
            ),
        };
        self.not_followed(src, i, why, w);
        i + 2
    }

    /// Where the right-hand side of `#declare X =` that starts at `start` ends (exclusive), and
    /// where the walk goes on.
    fn rhs_extent(src: &SourceFile, start: usize, end: usize) -> (usize, usize) {
        let t = &src.toks;
        let end = end.min(t.len());
        let after_group = |close: usize| {
            if src.is_punct(close + 1, ";") {
                (close + 1, close + 2)
            } else {
                (close + 1, close + 1)
            }
        };
        if start < end && src.is_word(start) {
            if src.is_punct(start + 1, "{") {
                return after_group(src.close_of(start + 1));
            }
            if t[start].text == "function" && src.is_punct(start + 1, "(") {
                let c = src.close_of(start + 1);
                if src.is_punct(c + 1, "{") {
                    return after_group(src.close_of(c + 1));
                }
            }
        }
        let mut j = start;
        while j < end {
            let tok = &t[j];
            match tok.kind {
                Tk::Punct => match tok.text.as_str() {
                    ";" => return (j, j + 1),
                    "(" | "[" | "{" => {
                        j = src.close_of(j) + 1;
                        continue;
                    }
                    ")" | "]" | "}" => return (j, j),
                    _ => {}
                },
                Tk::Directive => {
                    let opens = matches!(
                        tok.text.as_str(),
                        "if" | "ifdef" | "ifndef" | "switch" | "while" | "for"
                    );
                    let expecting = j == start
                        || (t[j - 1].kind == Tk::Punct
                            && !matches!(t[j - 1].text.as_str(), ")" | "]" | "}"));
                    if opens && expecting {
                        j = src.blocks.get(&j).map_or(end, |b| b.end) + 1;
                        continue;
                    }
                    return (j, j);
                }
                Tk::Word
                    if j > start && src.is_punct(j + 1, "{") && scene_kind(&tok.text).is_some() =>
                {
                    return (j, j);
                }
                _ => {}
            }
            j += 1;
        }
        (end, end)
    }

    fn declare(
        &mut self,
        src: &Arc<SourceFile>,
        f: usize,
        i: usize,
        end: usize,
        ctx: &Ctx,
    ) -> usize {
        let local = src.toks[i].text == "local";
        let mut j = i + 1;
        while src.toks.get(j).is_some_and(|t| {
            t.kind == Tk::Str
                || (t.kind == Tk::Word && matches!(t.text.as_str(), "deprecated" | "once"))
        }) {
            j += 1;
        }
        if !src.is_word(j) {
            return i + 1;
        }
        let name = src.toks[j].text.clone();
        j += 1;
        let mut index = Found::default();
        let partial = src.is_punct(j, "[");
        while src.is_punct(j, "[") {
            let close = src.close_of(j);
            self.run(f, j + 1, close, &ctx.expr(), &mut index);
            j = close + 1;
        }
        if !src.is_punct(j, "=") {
            return j;
        }
        let (rhs_end, next) = Self::rhs_extent(src, j + 1, end);
        let mut rhs = Found::default();
        self.run(f, j + 1, rhs_end, &ctx.expr(), &mut rhs);
        let place = src.place(i);
        let dynamic = match annotation(src, i) {
            Some(Annotation::Static) => None,
            Some(Annotation::Dynamic) => {
                Some(why(format!("annotated // pipov: dynamic at {place}")))
            }
            None => {
                if let Some(d) = &ctx.dynamic {
                    Some(why(format!("assigned at {place} {}", d.text)))
                } else if let Some(id) = &rhs.ident {
                    Some(why(format!("declared from {id} at {place}")))
                } else if let Some(w) = &rhs.why {
                    Some(why(format!("declared at {place}: {}", w.text)))
                } else {
                    index.why.as_ref().map(|w| {
                        why(format!(
                            "element assigned at {place} with an index that {}",
                            w.text
                        ))
                    })
                }
            }
        };
        if rhs_end > j + 1 {
            let last = rhs_end - 1;
            if rhs.light
                || src.toks[j + 1..rhs_end]
                    .iter()
                    .any(|t| t.kind == Tk::Word && t.text == "light_source")
            {
                self.light_ids.insert(name.clone());
            }
            if rhs.unbounded_ref || span_unbounded(src, j + 1, last) {
                self.unbounded_ids.insert(name.clone());
            }
        }
        self.assign(&name, dynamic, local, partial);
        next
    }

    fn define_macro(&mut self, src: &Arc<SourceFile>, f: usize, i: usize, ctx: &Ctx) -> usize {
        let Some(block_end) = src.blocks.get(&i).map(|b| b.end) else {
            return i + 1;
        };
        if !src.is_word(i + 1) || !src.is_punct(i + 2, "(") {
            return block_end + 1;
        }
        let name = src.toks[i + 1].text.clone();
        let close = src.close_of(i + 2);
        let params: Vec<String> = src.toks[i + 3..close.min(src.toks.len())]
            .iter()
            .filter(|t| t.kind == Tk::Word && t.text != "optional")
            .map(|t| t.text.clone())
            .collect();
        let body = close + 1..block_end;
        let body_toks = &src.toks[body.start.min(block_end)..block_end.min(src.toks.len())];
        let light = body_toks
            .iter()
            .any(|t| t.kind == Tk::Word && t.text == "light_source");
        let unbounded = body_toks.iter().enumerate().any(|(k, t)| {
            t.kind == Tk::Word
                && (t.text == "inverse"
                    || (UNBOUNDED.contains(&t.text.as_str())
                        && body_toks
                            .get(k + 1)
                            .is_some_and(|n| n.kind == Tk::Punct && n.text == "{")))
        });
        let m = Macro {
            file: f,
            params: params.clone(),
            body: body.clone(),
            defined_dynamic: ctx.dynamic.clone(),
            light,
            unbounded,
        };
        self.macros.insert(name.clone(), m);
        // A trial walk of the body, so that the statements of a macro are listed even when it
        // is never called; it changes nothing about identifiers.
        let saved = self.state.clone();
        self.speculative += 1;
        self.push_scope();
        for p in &params {
            self.bind(p, None);
        }
        let body_ctx = Ctx {
            dynamic: ctx.dynamic.clone(),
            in_loop: ctx.in_loop,
            in_macro: Some(name.clone()),
            statement: true,
        };
        self.macro_stack.push(name);
        let mut found = Found::default();
        self.run(f, body.start, body.end, &body_ctx, &mut found);
        self.macro_stack.pop();
        self.pop_scope();
        self.speculative -= 1;
        self.state = saved;
        block_end + 1
    }

    /// Arguments of a call, split at top-level commas (`<` counts as a bracket where a vector
    /// can start).
    fn split_args(src: &SourceFile, range: Range<usize>) -> Vec<Range<usize>> {
        let mut args = Vec::new();
        let mut start = range.start;
        let mut angle = 0usize;
        let mut j = range.start;
        while j < range.end {
            let t = &src.toks[j];
            if t.kind == Tk::Punct {
                match t.text.as_str() {
                    "(" | "[" | "{" => {
                        j = src.close_of(j) + 1;
                        continue;
                    }
                    "<" => {
                        let opens = j == range.start
                            || (src.toks[j - 1].kind == Tk::Punct
                                && !matches!(src.toks[j - 1].text.as_str(), ")" | "]" | "}"));
                        if opens {
                            angle += 1;
                        }
                    }
                    ">" if angle > 0 => angle -= 1,
                    "," if angle == 0 => {
                        args.push(start..j);
                        start = j + 1;
                    }
                    _ => {}
                }
            }
            j += 1;
        }
        if start < range.end || !args.is_empty() {
            args.push(start..range.end);
        }
        args
    }

    fn call(
        &mut self,
        src: &Arc<SourceFile>,
        f: usize,
        i: usize,
        ctx: &Ctx,
        found: &mut Found,
    ) -> usize {
        let name = src.toks[i].text.clone();
        let m = self.macros[&name].clone();
        let close = src.close_of(i + 1);
        let place = src.place(i);
        let args = Self::split_args(src, i + 2..close.min(src.toks.len()));
        let mut arg_whys = Vec::new();
        let mut any_arg: Option<Why> = None;
        for a in &args {
            let mut af = Found::default();
            self.run(f, a.start, a.end, &ctx.expr(), &mut af);
            if any_arg.is_none() {
                any_arg = af.why.clone();
            }
            arg_whys.push(af.why.clone());
            found.merge(af);
        }
        if m.light {
            found.light = true;
        }
        if m.unbounded {
            found.unbounded_ref = true;
        }
        let arg_dynamic = any_arg.as_ref().map(|w| {
            why(format!(
                "in macro {name} called at {place} with an argument that {}",
                w.text
            ))
        });
        let recursive = self.macro_stack.contains(&name);
        if self.exhausted || recursive || self.speculative > 0 {
            // Not expanded (again): a recursive call is covered by the outer expansion, and a
            // macro definition's trial walk does not need what other macros do; what the call
            // adds is only known to be fixed when nothing about it depends on time.
            let d = ctx
                .dynamic
                .clone()
                .or(m.defined_dynamic.clone())
                .or(arg_dynamic);
            if let Some(d) = d {
                if self.speculative == 0 {
                    self.mark_body(&m, &d);
                }
                found.note(d, None);
            }
            return close + 1;
        }
        let params: Vec<Option<Why>> = m
            .params
            .iter()
            .enumerate()
            .map(|(k, _)| {
                let w = if args.len() == m.params.len() {
                    arg_whys[k].clone()
                } else {
                    any_arg.clone()
                };
                w.map(|w| {
                    why(format!(
                        "parameter of {name} bound at {place} to an argument that {}",
                        w.text
                    ))
                })
            })
            .collect();
        let body_ctx = Ctx {
            dynamic: ctx
                .dynamic
                .clone()
                .or(m.defined_dynamic.clone())
                .or(arg_dynamic),
            in_loop: ctx.in_loop,
            in_macro: Some(name.clone()),
            statement: true,
        };
        // The walk of a body depends only on this: a call seen before is not walked again.
        let key = MemoKey {
            name: name.clone(),
            params: params.iter().map(Option::is_some).collect(),
            dynamic: body_ctx.dynamic.is_some(),
            in_loop: ctx.in_loop,
            state: self.state_hash(),
        };
        if let Some(memo) = self.memo.get(&key).cloned() {
            for (n, w) in memo.added {
                self.state.insert(n, w);
            }
            for n in &memo.removed {
                self.state.remove(n);
            }
            for n in &memo.logged {
                self.log(n);
            }
            found.merge(memo.found);
            return close + 1;
        }
        let before = self.state.clone();
        self.assign_log.push(Vec::new());
        self.push_scope();
        for (p, w) in m.params.iter().zip(params) {
            self.bind(p, w);
        }
        self.macro_stack.push(name.clone());
        let mut body = Found::default();
        self.run(m.file, m.body.start, m.body.end, &body_ctx, &mut body);
        self.macro_stack.pop();
        self.pop_scope();
        let logged = self.assign_log.pop().unwrap_or_default();
        let mut result = Found::default();
        if let Some(w) = body.why.clone().or(body_ctx.dynamic.clone()) {
            let text = format!(
                "uses macro {name}, dynamic when called at {place}: {}",
                w.text
            );
            if !self.dynamic_macros.iter().any(|(n, _)| *n == name) {
                self.dynamic_macros.push((name.clone(), w.clone()));
            }
            let body_why = why(format!(
                "in macro {name}, which is dynamic when called at {place}: {}",
                w.text
            ));
            self.mark_body(&m, &body_why);
            result.note(why(text), None);
        }
        result.merge(body);
        let memo = Memo {
            added: self
                .state
                .iter()
                .filter(|(n, _)| !before.contains_key(*n))
                .map(|(n, w)| (n.clone(), w.clone()))
                .collect(),
            removed: before
                .keys()
                .filter(|n| !self.state.contains_key(*n))
                .cloned()
                .collect(),
            logged,
            found: result.clone(),
        };
        self.memo.insert(key, memo);
        found.merge(result);
        close + 1
    }

    fn state_hash(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut keys: Vec<&String> = self.state.keys().collect();
        keys.sort();
        let mut h = std::collections::hash_map::DefaultHasher::new();
        keys.hash(&mut h);
        h.finish()
    }

    /// Every statement written in a macro's body is dynamic once the macro is.
    fn mark_body(&mut self, m: &Macro, w: &Why) {
        for (&(file, tok), &r) in &self.record_at {
            if file == m.file && m.body.contains(&tok) {
                let rec = &mut self.records[r];
                if rec.dynamic.is_none() && rec.annotation != Some(Annotation::Static) {
                    rec.dynamic = Some(w.clone());
                }
            }
        }
    }

    fn conditional(
        &mut self,
        src: &Arc<SourceFile>,
        f: usize,
        i: usize,
        ctx: &Ctx,
        found: &mut Found,
    ) -> usize {
        let Some(block) = src.blocks.get(&i).cloned() else {
            return i + 1;
        };
        let kw = src.toks[i].text.clone();
        // Branches: (directive index, condition, body).
        let mut branches: Vec<(usize, Range<usize>, Range<usize>)> = Vec::new();
        let mut has_else = false;
        let mut at = i;
        let bounds: Vec<usize> = block.seps.iter().copied().chain([block.end]).collect();
        for &next in &bounds {
            let is_else = at != i && src.toks[at].text == "else";
            let (cond, body_start) = if is_else {
                has_else = true;
                (at + 1..at + 1, at + 1)
            } else {
                Self::group(src, at + 1)
            };
            branches.push((at, cond, body_start..next));
            at = next;
        }
        let mut control = ctx.dynamic.clone();
        let mut ends: Vec<State> = Vec::new();
        let mut pre = self.state.clone();
        for (d, cond, body) in branches {
            if !cond.is_empty() {
                self.state = pre.clone();
                let mut cf = Found::default();
                self.run(f, cond.start, cond.end, &ctx.expr(), &mut cf);
                pre = self.state.clone();
                if let Some(w) = cf.why {
                    let dkw = if d == i {
                        kw.clone()
                    } else {
                        src.toks[d].text.clone()
                    };
                    let w = why(format!(
                        "inside #{dkw} at {} whose condition {}",
                        src.place(d),
                        w.text
                    ));
                    found.note(w.clone(), None);
                    control = control.or(Some(w));
                }
            }
            self.state = pre.clone();
            let bctx = Ctx {
                dynamic: control.clone(),
                ..ctx.clone()
            };
            self.run(f, body.start, body.end, &bctx, found);
            ends.push(std::mem::take(&mut self.state));
        }
        if !has_else {
            ends.push(pre);
        }
        self.state = ends.iter().fold(State::new(), union);
        block.end + 1
    }

    fn looping(
        &mut self,
        src: &Arc<SourceFile>,
        f: usize,
        i: usize,
        ctx: &Ctx,
        found: &mut Found,
    ) -> usize {
        let Some(block) = src.blocks.get(&i).cloned() else {
            return i + 1;
        };
        let kw = src.toks[i].text.clone();
        let (cond, body_start) = Self::group(src, i + 1);
        let body = body_start..block.end;
        // `#for (I, start, end [, step])`: the loop variable, then the range.
        let (var, cond) = if kw == "for" && src.is_word(cond.start) {
            let v = src.toks[cond.start].text.clone();
            (Some(v), (cond.start + 1).min(cond.end)..cond.end)
        } else {
            (None, cond)
        };
        for _ in 0..MAX_LOOP_ROUNDS {
            let head = self.state.clone();
            let mut cf = Found::default();
            self.run(f, cond.start, cond.end, &ctx.expr(), &mut cf);
            let control = cf.why.map(|w| {
                let what = if kw == "for" { "range" } else { "condition" };
                why(format!(
                    "inside #{kw} at {} whose {what} {}",
                    src.place(i),
                    w.text
                ))
            });
            if let Some(w) = &control {
                found.note(w.clone(), None);
            }
            let bctx = Ctx {
                in_loop: true,
                ..ctx.with_dynamic(control.clone())
            };
            if let Some(v) = &var {
                let d = bctx
                    .dynamic
                    .as_ref()
                    .map(|d| why(format!("#for variable at {} {}", src.place(i), d.text)));
                self.assign(v, d, false, false);
            }
            self.run(f, body.start, body.end, &bctx, found);
            let next = union(head.clone(), &self.state);
            let stable = next.len() == head.len();
            self.state = next;
            if stable || self.exhausted {
                break;
            }
        }
        block.end + 1
    }

    fn switch(
        &mut self,
        src: &Arc<SourceFile>,
        f: usize,
        i: usize,
        ctx: &Ctx,
        found: &mut Found,
    ) -> usize {
        let Some(block) = src.blocks.get(&i).cloned() else {
            return i + 1;
        };
        let (expr, _) = Self::group(src, i + 1);
        let mut ef = Found::default();
        self.run(f, expr.start, expr.end, &ctx.expr(), &mut ef);
        let mut control = ctx.dynamic.clone();
        if let Some(w) = ef.why {
            let w = why(format!(
                "inside #switch at {} whose value {}",
                src.place(i),
                w.text
            ));
            found.note(w.clone(), None);
            control = control.or(Some(w));
        }
        let pre = self.state.clone();
        let mut acc = pre.clone();
        let bounds: Vec<usize> = block.seps.iter().copied().chain([block.end]).collect();
        for k in 0..block.seps.len() {
            let d = bounds[k];
            let is_else = src.toks[d].text == "else";
            let (value, body_start) = if is_else {
                (d + 1..d + 1, d + 1)
            } else {
                Self::group(src, d + 1)
            };
            // Clauses fall through without #break: start from everything seen so far.
            self.state = acc.clone();
            if !value.is_empty() {
                let mut vf = Found::default();
                self.run(f, value.start, value.end, &ctx.expr(), &mut vf);
                if let Some(w) = vf.why {
                    let w = why(format!(
                        "inside #{} at {} whose value {}",
                        src.toks[d].text,
                        src.place(d),
                        w.text
                    ));
                    found.note(w.clone(), None);
                    control = control.or(Some(w));
                }
            }
            let bctx = Ctx {
                dynamic: control.clone(),
                ..ctx.clone()
            };
            self.run(f, body_start, bounds[k + 1], &bctx, found);
            acc = union(acc, &self.state);
        }
        self.state = acc;
        block.end + 1
    }

    fn read(&mut self, src: &Arc<SourceFile>, f: usize, i: usize, ctx: &Ctx) -> usize {
        self.saw_read = true;
        let (args, next) = Self::group(src, i + 1);
        let parts = Self::split_args(src, args);
        let Some(handle) = parts.first().filter(|r| src.is_word(r.start)) else {
            return next;
        };
        let handle = src.toks[handle.start].text.clone();
        let place = src.place(i);
        let from_handle = self
            .state
            .get(&handle)
            .map(|w| why(format!("read at {place} from {handle} ({})", w.text)));
        let d = ctx
            .dynamic
            .as_ref()
            .map(|d| why(format!("read at {place} {}", d.text)))
            .or(from_handle)
            .or(self
                .scene_writes
                .then(|| why(format!("read at {place} while the scene writes files"))));
        for p in &parts[1..] {
            if p.is_empty() || !src.is_word(p.start) {
                continue;
            }
            let name = src.toks[p.start].text.clone();
            if src.is_punct(p.start + 1, "[") {
                let mut idx = Found::default();
                let close = src.close_of(p.start + 1);
                self.run(f, p.start + 2, close, &ctx.expr(), &mut idx);
                let d = d.clone().or(idx.why.map(|w| {
                    why(format!(
                        "element read at {place} with an index that {}",
                        w.text
                    ))
                }));
                self.assign(&name, d, false, true);
            } else {
                self.assign(&name, d.clone(), false, false);
            }
        }
        if let Some(c) = &ctx.dynamic {
            // How far the file has been read now depends on time.
            let w = why(format!("file {handle} read at {place} {}", c.text));
            self.assign(&handle, Some(w), false, true);
        }
        next
    }

    fn fopen(&mut self, src: &Arc<SourceFile>, f: usize, i: usize, ctx: &Ctx) -> usize {
        if !src.is_word(i + 1) {
            return i + 1;
        }
        let handle = src.toks[i + 1].text.clone();
        let limit = (i + 2 + 64).min(src.toks.len());
        let mode_at = (i + 2..limit).find(|&k| {
            src.is_word(k) && matches!(src.toks[k].text.as_str(), "read" | "write" | "append")
        });
        let name_end = mode_at.unwrap_or(i + 3);
        let mut nf = Found::default();
        self.run(f, i + 2, name_end, &ctx.expr(), &mut nf);
        if mode_at.is_some_and(|k| src.toks[k].text != "read") {
            self.saw_write = true;
        }
        let place = src.place(i);
        let d = ctx
            .dynamic
            .as_ref()
            .map(|c| why(format!("file opened at {place} {}", c.text)))
            .or(nf.why.map(|w| {
                why(format!(
                    "file opened at {place} with a name that {}",
                    w.text
                ))
            }));
        self.assign(&handle, d, false, false);
        mode_at.map_or(name_end, |k| k + 1)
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
mod tests {
    //! What the walker decides on small scenes, one rule each: which statements depend on time
    //! and why, which identifiers and macros, what it follows and what it reports it could not.

    use std::path::Path;

    use super::*;
    use crate::scene::analysis::Overrides;

    /// What a walk of a scene found.
    struct Walked {
        records: Vec<SceneStatement>,
        files: Vec<PathBuf>,
        dynamic_identifiers: Vec<(String, Why)>,
        dynamic_macros: Vec<(String, Why)>,
        warnings: Vec<String>,
        unfollowed: Vec<Unfollowed>,
        saw_write: bool,
        saw_read: bool,
    }

    impl Walked {
        /// The statement that starts on `line` of the input (`s.pov`).
        fn at(&self, line: u32) -> &SceneStatement {
            self.records
                .iter()
                .find(|s| s.line == line && s.file.ends_with("s.pov"))
                .unwrap_or_else(|| panic!("no statement at line {line}: {:#?}", self.records))
        }

        /// Why the statement on `line` is dynamic (None: static).
        fn why(&self, line: u32) -> Option<&str> {
            self.at(line).dynamic.as_ref().map(|w| w.text.as_str())
        }

        fn dynamic_ident(&self, name: &str) -> Option<&str> {
            self.dynamic_identifiers
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, w)| w.text.as_str())
        }
    }

    /// Walk `s.pov` (the first file) with the other files beside it, as `analyze_model` does
    /// for an input without a header.
    fn walk_with(files: &[(&str, &str)], overrides: Overrides) -> Walked {
        let d = tempfile::tempdir().unwrap();
        for (name, text) in files {
            let p = d.path().join(name);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(p, text).unwrap();
        }
        let model = SceneModel::read(Path::new("s.pov"), None, d.path(), &[], &[]).unwrap();
        let mut w = Walker::new(&model, false);
        w.overrides = overrides;
        let main = w.load(0);
        w.walk_file(main);
        Walked {
            records: w.records,
            files: w.files.iter().map(|f| f.path.clone()).collect(),
            dynamic_identifiers: w.dynamic_identifiers,
            dynamic_macros: w.dynamic_macros,
            warnings: w.warnings,
            unfollowed: w.unfollowed,
            saw_write: w.saw_write,
            saw_read: w.saw_read,
        }
    }

    fn walk(scene: &str) -> Walked {
        walk_with(&[("s.pov", scene)], Overrides::default())
    }

    #[test]
    fn an_object_using_the_clock_is_dynamic_and_one_that_does_not_is_static() {
        let w = walk("sphere { <clock, 0, 0>, 1 }\nbox { 0, 1 }\ncone { 0, frame_number, y, 0 }\n");
        assert_eq!(w.records.len(), 3);
        assert_eq!(w.why(1), Some("uses clock"));
        assert_eq!(w.why(2), None);
        assert_eq!(w.why(3), Some("uses frame_number"));
        assert_eq!(
            w.at(1).kind,
            Kind::Object {
                keyword: "sphere".into()
            }
        );
        assert!(!w.at(1).in_loop && w.at(1).in_macro.is_none());
    }

    #[test]
    fn a_declare_from_the_clock_makes_its_users_dynamic_through_a_chain() {
        let w = walk(
            "#declare X = clock * 2;\n#declare Y = X + 1;\n#declare Z = 3;\n\
             sphere { <Y, 0, 0>, 1 }\nsphere { <Z, 0, 0>, 1 }\n",
        );
        let why = w.why(4).unwrap();
        assert!(why.starts_with("uses Y"), "{why}");
        assert_eq!(w.why(5), None);
        assert!(w.dynamic_ident("X").unwrap().contains("clock"));
        assert!(w.dynamic_ident("Y").unwrap().contains("X"));
        assert_eq!(w.dynamic_ident("Z"), None);
    }

    #[test]
    fn a_declare_made_constant_again_makes_later_users_static() {
        let w =
            walk("#declare X = clock;\nsphere { <X, 0, 0>, 1 }\n#declare X = 2;\nbox { -X, X }\n");
        assert!(w.why(2).is_some());
        assert_eq!(w.why(4), None, "{:#?}", w.records);
    }

    #[test]
    fn a_macro_called_with_the_clock_is_dynamic_and_its_body_marked() {
        let w = walk(
            "#macro M(P)\n  sphere { <P, 0, 0>, 1 }\n#end\n\
             #macro N(P)\n  box { 0, P }\n#end\n\
             M(clock)\nN(2)\n",
        );
        let sphere = w.at(2);
        assert_eq!(sphere.in_macro.as_deref(), Some("M"));
        let why = sphere.dynamic.as_ref().unwrap().text.as_str();
        assert!(why.contains("macro M"), "{why}");
        assert_eq!(w.at(5).in_macro.as_deref(), Some("N"));
        assert_eq!(w.why(5), None);
        let macros: Vec<&str> = w.dynamic_macros.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(macros, ["M"]);
    }

    #[test]
    fn a_macro_called_only_with_constants_stays_static() {
        let w = walk("#macro M(P)\n  sphere { <P, 0, 0>, 1 }\n#end\nM(1)\nM(2)\n");
        assert_eq!(w.why(2), None);
        assert!(w.dynamic_macros.is_empty());
    }

    #[test]
    fn an_if_on_the_clock_makes_its_body_dynamic() {
        let w = walk(
            "#if (clock > 0.5)\n  sphere { 0, 1 }\n#else\n  torus { 1, 0.1 }\n#end\n\
             box { 0, 1 }\n#if (1)\n  cone { 0, 1, y, 0 }\n#end\n",
        );
        let why = w.why(2).unwrap();
        assert!(why.contains("inside #if") && why.contains("clock"), "{why}");
        assert!(w.why(4).is_some(), "the #else branch too");
        assert_eq!(w.why(6), None);
        assert_eq!(w.why(8), None, "a constant condition");
    }

    #[test]
    fn a_declare_inside_an_if_on_the_clock_is_dynamic_after_it() {
        let w =
            walk("#declare R = 1;\n#if (clock > 0.5)\n  #declare R = 2;\n#end\nsphere { 0, R }\n");
        assert!(w.why(5).unwrap().contains("R"), "{:?}", w.why(5));
        assert!(w.dynamic_ident("R").is_some());
    }

    #[test]
    fn a_switch_on_the_clock_makes_its_clauses_dynamic() {
        let w = walk(
            "#switch (frame_number)\n#case (1)\n  sphere { 0, 1 }\n#break\n#else\n  box { 0, 1 }\n#end\n",
        );
        assert!(w.why(3).unwrap().contains("#switch"), "{:?}", w.why(3));
        assert!(w.why(6).is_some());
    }

    #[test]
    fn loops_mark_their_statements_and_a_time_dependent_bound_makes_them_dynamic() {
        let w = walk(
            "#declare I = 0;\n#while (I < clock * 10)\n  sphere { <I, 0, 0>, 0.1 }\n  #declare I = I + 1;\n#end\n\
             #for (J, 0, 3)\n  box { J, J + 1 }\n#end\n",
        );
        let s = w.at(3);
        assert!(s.in_loop);
        assert!(
            s.dynamic.as_ref().unwrap().text.contains("#while"),
            "{s:#?}"
        );
        let b = w.at(7);
        assert!(b.in_loop);
        assert_eq!(b.dynamic, None, "a constant #for range");
    }

    #[test]
    fn includes_are_followed_where_they_happen() {
        let w = walk_with(
            &[
                (
                    "s.pov",
                    "#include \"moves.inc\"\nbox { 0, 1 }\nsphere { <P, 0, 0>, 1 }\n",
                ),
                (
                    "moves.inc",
                    "#declare P = clock;\ncylinder { 0, P * y, 1 }\n",
                ),
            ],
            Overrides::default(),
        );
        assert_eq!(w.files.len(), 2);
        assert!(w.files[1].ends_with("moves.inc"));
        let inc: Vec<&SceneStatement> = w
            .records
            .iter()
            .filter(|s| s.file.ends_with("moves.inc"))
            .collect();
        assert_eq!(inc.len(), 1);
        assert!(inc[0].dynamic.is_some());
        assert_eq!(w.why(2), None);
        assert!(w.why(3).unwrap().contains("uses P"), "{:?}", w.why(3));
        assert!(w.unfollowed.is_empty(), "{:?}", w.unfollowed);
    }

    #[test]
    fn an_include_by_a_computed_or_missing_name_is_reported_not_followed() {
        let w = walk("#include concat(\"a\", \".inc\")\n#include \"gone.inc\"\nsphere { 0, 1 }\n");
        let whys: Vec<NotFollowed> = w.unfollowed.iter().map(|u| u.why).collect();
        assert_eq!(whys, [NotFollowed::ComputedName, NotFollowed::NotFound]);
        assert_eq!(w.unfollowed[0].place.line, 1);
        assert_eq!(w.unfollowed[1].place.line, 2);
        assert_eq!(w.warnings.len(), 2, "{:?}", w.warnings);
        assert_eq!(w.files.len(), 1);
    }

    #[test]
    fn cameras_lights_and_globals_have_their_kinds() {
        let w = walk(
            "camera { location <0, 1, -4> look_at 0 }\nlight_source { <3, 5, -4> color rgb 1 }\n\
             global_settings { assumed_gamma 1 }\nfog { distance 5 }\n\
             union { light_source { 0 color rgb 1 } sphere { 0, 1 } }\n",
        );
        assert_eq!(w.at(1).kind, Kind::Camera);
        assert_eq!(w.at(2).kind, Kind::Light { in_object: false });
        assert_eq!(
            w.at(3).kind,
            Kind::Global {
                keyword: "global_settings".into()
            }
        );
        assert_eq!(
            w.at(4).kind,
            Kind::Global {
                keyword: "fog".into()
            }
        );
        let u = w.at(5);
        assert!(u.contains_light, "{u:#?}");
        assert!(!w.at(2).contains_light);
        assert!(w.records.iter().all(|s| s.dynamic.is_none()));
    }

    #[test]
    fn a_moving_camera_is_dynamic() {
        let w = walk("camera { location <clock, 1, -4> look_at 0 }\n");
        assert_eq!(w.at(1).kind, Kind::Camera);
        assert_eq!(w.why(1), Some("uses clock"));
    }

    #[test]
    fn planes_and_objects_made_of_them_are_unbounded_unless_bounded() {
        let w = walk(
            "plane { y, 0 }\nsphere { 0, 1 }\n#declare Floor = plane { y, -1 }\nobject { Floor }\n\
             intersection { plane { y, 0 } sphere { 0, 1 } bounded_by { sphere { 0, 1 } } }\n\
             object { Floor clipped_by { sphere { 0, 2 } } }\n",
        );
        assert!(w.at(1).unbounded);
        assert!(!w.at(2).unbounded);
        assert!(w.at(4).unbounded, "through an identifier: {:#?}", w.at(4));
        assert!(!w.at(5).unbounded, "bounded_by: {:#?}", w.at(5));
        assert!(!w.at(6).unbounded, "clipped_by: {:#?}", w.at(6));
    }

    #[test]
    fn annotations_decide_over_the_text() {
        let w = walk(
            "// pipov: static\nsphere { <clock, 0, 0>, 1 }\nbox { -1, 1 } // pipov: dynamic\n\
             cone { 0, 1, y, 0 }\n",
        );
        assert_eq!(w.why(2), None);
        assert_eq!(w.at(2).annotation, Some(Annotation::Static));
        assert_eq!(w.why(3), Some("annotated // pipov: dynamic"));
        assert_eq!(w.at(3).annotation, Some(Annotation::Dynamic));
        assert_eq!(w.at(4).annotation, None);
        assert_eq!(w.why(4), None);
    }

    #[test]
    fn overrides_name_identifiers_static_or_dynamic() {
        let scene = "#declare K = clock * 0;\n#declare R = 0.5;\nsphere { <K, 0, 0>, 1 }\n\
                     sphere { 0, R }\n";
        let plain = walk(scene);
        assert!(plain.why(3).is_some());
        assert_eq!(plain.why(4), None);
        let o = Overrides {
            dynamic: vec!["R".into()],
            constant: vec!["K".into()],
        };
        let w = walk_with(&[("s.pov", scene)], o);
        assert_eq!(w.why(3), None, "--static K");
        assert_eq!(w.why(4), Some("uses R (given as --dynamic)"));
    }

    #[test]
    fn comments_and_strings_naming_the_clock_do_not_count() {
        let w = walk(
            "// clock\n/* clock */ sphere { 0, 1 }\n#declare T = \"clock\";\ntext { ttf \"a.ttf\" T 1, 0 }\n",
        );
        assert_eq!(w.why(2), None);
        assert_eq!(w.why(4), None);
        assert!(
            w.dynamic_identifiers.is_empty(),
            "{:?}",
            w.dynamic_identifiers
        );
    }

    #[test]
    fn a_random_stream_drawn_under_a_time_dependent_condition_makes_later_draws_dynamic() {
        let w = walk(
            "#declare S = seed(1);\nsphere { <rand(S), 0, 0>, 1 }\n\
             #if (clock > 0.5)\n  #declare A = rand(S);\n#end\nbox { 0, rand(S) }\n",
        );
        assert_eq!(w.why(2), None, "drawn before anything depends on time");
        let why = w.why(6).unwrap();
        assert!(why.contains("rand(S)"), "{why}");
        assert!(w.at(2).assigns.contains(&"S".to_string()), "{:?}", w.at(2));
    }

    #[test]
    fn file_writes_and_reads_are_seen() {
        let w = walk("#fopen F \"log.txt\" write\n#write (F, \"x\")\n#fclose F\nsphere { 0, 1 }\n");
        assert!(w.saw_write && !w.saw_read);
        let w = walk("#fopen F \"data.txt\" read\n#read (F, V)\nsphere { 0, V }\n");
        assert!(w.saw_read && !w.saw_write);
        assert_eq!(
            w.why(3),
            None,
            "a file no frame writes: the same in every frame"
        );
    }
}
