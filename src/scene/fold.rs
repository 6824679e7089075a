//! Which branches of `#if`/`#ifdef`/`#ifndef` provably never run, so that the scan can leave
//! out what they hold. A condition folds only when its value is certain from the text alone: a
//! number, `on`/`off`/`true`/`false`/`yes`/`no`, `!`, `&`, `|` and comparisons of those, and
//! identifiers bound exactly once in all the scanned files, by a top-level `#declare`/`#local`
//! of such a value. Everything else (any other identifier, operator, function, a name given by
//! `Declare=`) is unknown, and both branches count. This is no evaluator: a wrong fold would
//! drop a feature that runs and give a wrong frame, so when in doubt it does not fold.

use std::collections::{HashMap, HashSet};
use std::ops::Range;

use super::analysis::lexer::{BLOCK_OPENERS, SourceFile, Tk};

/// A difference or value this close to POV-Ray's `EPSILON` (1e-10) is not folded: its truth
/// would hang on rounding.
const MARGIN: f64 = 1e-6;

/// Identifiers POV-Ray 3.7's front end declares before the scene is parsed (`vfe.cpp`, as if
/// by `Declare=`; measured: `#ifdef (image_width)` is true), and, to be safe, the keywords of the
/// same kind (`#ifdef (clock)` is false).
const PREDECLARED: &[&str] = &[
    "image_width",
    "image_height",
    "input_file_name",
    "clock_delta",
    "final_clock",
    "final_frame",
    "frame_number",
    "initial_clock",
    "initial_frame",
    "clock",
    "clock_on",
    "version",
];

/// How a place binds a name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum How {
    /// `#declare NAME` (or `#local`, `local: true`).
    Declare { local: bool },
    /// `#undef NAME`, `#fclose NAME`: it may be undefined after.
    Undef,
    /// Anything else that gives the name a value: `#for`, `#read`, `#fopen`, a macro's name or
    /// parameter, a function's parameter, an argument of a macro call (passed by reference).
    Other,
}

#[derive(Debug, Clone)]
struct Binding {
    file: usize,
    how: How,
    /// Outside every directive block of a file whose blocks pair up.
    top_level: bool,
    /// For `#declare NAME = VALUE;` with VALUE a constant: the value and the index of the `;`.
    value: Option<(f64, usize)>,
    /// For `#declare NAME = ...` (or `#local`): the index of the value's first token.
    value_at: Option<usize>,
}

/// Every binding of every name in the scanned files, and the names given by `Declare=`.
#[derive(Debug, Default)]
pub(super) struct Bindings {
    by_name: HashMap<String, Vec<Binding>>,
    /// `Declare=` names, lowercase (compared without case: unknown either way).
    given: HashSet<String>,
    /// Files with a `#break` outside every block (where a file's top level stops is unknown).
    breaks_at_top: HashSet<usize>,
}

/// Whether each token of `src` is outside every directive block (None: the blocks do not pair
/// up, and nothing in the file is known to be at top level).
fn top_level(src: &SourceFile) -> Option<Vec<bool>> {
    let mut depth = 0usize;
    let mut top = Vec::with_capacity(src.toks.len());
    for t in &src.toks {
        top.push(depth == 0);
        if t.kind == Tk::Directive {
            if BLOCK_OPENERS.contains(&t.text.as_str()) {
                depth += 1;
            } else if t.text == "end" {
                depth = depth.checked_sub(1)?;
            }
        }
    }
    (depth == 0).then_some(top)
}

/// The words inside the parenthesized group at `open` (none if there is none).
fn words_in_group(src: &SourceFile, open: usize) -> Vec<String> {
    if !src.is_punct(open, "(") {
        return Vec::new();
    }
    let close = src.close_of(open);
    (open + 1..close.min(src.toks.len()))
        .filter(|&k| src.is_word(k))
        .map(|k| src.toks[k].text.clone())
        .collect()
}

impl Bindings {
    pub fn new(files: &[&SourceFile], given: &[String]) -> Bindings {
        let mut b = Bindings {
            given: given
                .iter()
                .map(|g| g.as_str())
                .chain(PREDECLARED.iter().copied())
                .map(str::to_ascii_lowercase)
                .collect(),
            ..Bindings::default()
        };
        let macros: HashSet<&str> = files
            .iter()
            .flat_map(|src| {
                src.toks
                    .iter()
                    .enumerate()
                    .filter(|&(i, t)| {
                        t.kind == Tk::Directive && t.text == "macro" && src.is_word(i + 1)
                    })
                    .map(|(i, _)| src.toks[i + 1].text.as_str())
            })
            .collect();
        for (f, src) in files.iter().enumerate() {
            b.add_file(f, src, &macros);
        }
        b
    }

    fn add(&mut self, name: &str, binding: Binding) {
        self.by_name
            .entry(name.to_string())
            .or_default()
            .push(binding);
    }

    fn add_file(&mut self, f: usize, src: &SourceFile, macros: &HashSet<&str>) {
        let top = top_level(src);
        let at_top = |i: usize| top.as_ref().is_some_and(|t| t[i]);
        let other = |_: usize| Binding {
            file: f,
            how: How::Other,
            top_level: false,
            value: None,
            value_at: None,
        };
        for (i, t) in src.toks.iter().enumerate() {
            match (t.kind, t.text.as_str()) {
                (Tk::Directive, d @ ("declare" | "local")) => {
                    // `#declare deprecated [once] "message" NAME = ...`
                    let mut j = i + 1;
                    if src.is_word(j) && src.toks[j].text == "deprecated" {
                        j += 1;
                        if src.is_word(j) && src.toks[j].text == "once" {
                            j += 1;
                        }
                        if src.toks.get(j).is_some_and(|t| t.kind == Tk::Str) {
                            j += 1;
                        }
                    }
                    if !src.is_word(j) {
                        continue;
                    }
                    let plain = j == i + 1 && src.is_punct(j + 1, "=");
                    let value = if plain {
                        Expr {
                            src,
                            ident: &|_| None,
                        }
                        .logical(j + 2)
                        .filter(|&(_, end)| src.is_punct(end, ";"))
                        .and_then(|(v, end)| Some((v?, end)))
                    } else {
                        None
                    };
                    let binding = Binding {
                        file: f,
                        how: How::Declare {
                            local: d == "local",
                        },
                        top_level: at_top(i),
                        value,
                        value_at: plain.then_some(j + 2),
                    };
                    self.add(&src.toks[j].text, binding);
                }
                (Tk::Directive, "undef" | "fclose") if src.is_word(i + 1) => {
                    let binding = Binding {
                        how: How::Undef,
                        ..other(i)
                    };
                    self.add(&src.toks[i + 1].text, binding);
                }
                (Tk::Directive, "fopen") if src.is_word(i + 1) => {
                    self.add(&src.toks[i + 1].text, other(i));
                }
                (Tk::Directive, "for" | "read") => {
                    for w in words_in_group(src, i + 1) {
                        self.add(&w, other(i));
                    }
                }
                (Tk::Directive, "macro") if src.is_word(i + 1) => {
                    self.add(&src.toks[i + 1].text, other(i));
                    for w in words_in_group(src, i + 2) {
                        self.add(&w, other(i));
                    }
                }
                (Tk::Directive, "break") if at_top(i) => {
                    self.breaks_at_top.insert(f);
                }
                (Tk::Word, w) if w == "function" || macros.contains(w) => {
                    for w in words_in_group(src, i + 1) {
                        self.add(&w, other(i));
                    }
                }
                _ => {}
            }
        }
    }

    /// The one binding of `name`, if it is bound once in all the files, by a top-level
    /// `#declare`/`#local`, and not given by `Declare=`.
    fn sole_binding(&self, name: &str) -> Option<&Binding> {
        if self.given.contains(&name.to_ascii_lowercase()) {
            return None;
        }
        match self.by_name.get(name)?.as_slice() {
            [
                b @ Binding {
                    how: How::Declare { .. },
                    top_level: true,
                    ..
                },
            ] => Some(b),
            _ => None,
        }
    }

    /// The value of `name` wherever it is read, if certain: its [sole binding](Self::sole_binding)
    /// declares a constant.
    fn value(&self, name: &str) -> Option<f64> {
        self.sole_binding(name)?.value.map(|(v, _)| v)
    }

    /// Where the value of `name` is written, wherever it is read, if certain (its [sole
    /// binding](Self::sole_binding)): the file's index and the value's first token. What the
    /// value is, is the caller's to read (the camera model reads vectors from it).
    pub fn sole_declaration(&self, name: &str) -> Option<(usize, usize)> {
        let b = self.sole_binding(name)?;
        b.value_at.map(|at| (b.file, at))
    }

    /// Where every value `name` is ever given is written (file, first token), if each binding
    /// of it is a plain `#declare NAME = ...` or `#local NAME = ...` (at any depth) and it is
    /// not given by `Declare=`; None otherwise.
    pub fn declarations(&self, name: &str) -> Option<Vec<(usize, usize)>> {
        if self.given.contains(&name.to_ascii_lowercase()) {
            return None;
        }
        self.by_name
            .get(name)?
            .iter()
            .map(|b| match b.how {
                How::Declare { .. } => b.value_at.map(|at| (b.file, at)),
                _ => None,
            })
            .collect()
    }

    /// Whether `name` is defined at token `at` of file `file`, if certain: bound nowhere and not
    /// given by `Declare=` (false), or declared by a top-level `#declare NAME = VALUE;` earlier
    /// in the same file and never undefined anywhere (true).
    fn defined(&self, name: &str, file: usize, at: usize) -> Option<bool> {
        if self.given.contains(&name.to_ascii_lowercase()) {
            return None;
        }
        let Some(all) = self.by_name.get(name) else {
            return Some(false);
        };
        if all.iter().any(|b| b.how == How::Undef) || self.breaks_at_top.contains(&file) {
            return None;
        }
        all.iter()
            .any(|b| {
                b.file == file
                    && b.how == How::Declare { local: false }
                    && b.top_level
                    && b.value.is_some_and(|(_, end)| end < at)
            })
            .then_some(true)
    }
}

/// A branch that never runs: its tokens, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct Dead {
    pub toks: Range<usize>,
    pub why: String,
}

/// The branches of `src`'s `#if`/`#ifdef`/`#ifndef` blocks that never run (`file` is its index
/// in the files `bindings` was built from). None in a file whose blocks do not pair up.
pub(super) fn dead_branches(src: &SourceFile, file: usize, bindings: &Bindings) -> Vec<Dead> {
    if top_level(src).is_none() {
        return Vec::new();
    }
    let mut openers: Vec<usize> = src
        .blocks
        .keys()
        .copied()
        .filter(|&i| matches!(src.toks[i].text.as_str(), "if" | "ifdef" | "ifndef"))
        .collect();
    openers.sort_unstable();
    let mut dead = Vec::new();
    for i in openers {
        dead.extend(block_dead(src, file, i, bindings));
    }
    dead
}

fn block_dead(src: &SourceFile, file: usize, i: usize, bindings: &Bindings) -> Vec<Dead> {
    let block = &src.blocks[&i];
    let directives: Vec<usize> = std::iter::once(i)
        .chain(block.seps.iter().copied())
        .collect();
    let names: Vec<&str> = directives
        .iter()
        .map(|&d| src.toks[d].text.as_str())
        .collect();
    // Only `#else` last, at most once, and `#elseif` only after `#if`: anything else is left
    // to POV-Ray.
    let shape_ok = names[1..].iter().enumerate().all(|(k, n)| match *n {
        "else" => k + 2 == names.len(),
        "elseif" => names[0] == "if",
        _ => false,
    });
    if !shape_ok || block.end >= src.toks.len() {
        return Vec::new();
    }
    let mut dead = Vec::new();
    // The branch before this one that always runs when reached, if any.
    let mut taken: Option<usize> = None;
    for (k, &d) in directives.iter().enumerate() {
        let next = directives.get(k + 1).copied().unwrap_or(block.end);
        let (cond, body_start) = if names[k] == "else" {
            (None, d + 1)
        } else {
            match condition(src, file, d, names[k], bindings) {
                Some((c, close)) => (c, close + 1),
                // Not even the shape of a condition: leave the whole block alone.
                None => return Vec::new(),
            }
        };
        let place = src.full_place(d);
        let why = match (taken, cond) {
            (Some(t), _) => Some(format!(
                "in a branch that never runs (#{} at {} is always true)",
                names[t],
                src.full_place(directives[t])
            )),
            (None, Some(false)) => Some(format!(
                "in a branch that never runs (#{} at {place} is always false)",
                names[k]
            )),
            _ => None,
        };
        if let Some(why) = why {
            dead.push(Dead {
                toks: body_start..next,
                why,
            });
        } else if cond == Some(true) || names[k] == "else" {
            taken = Some(k);
        }
    }
    dead
}

/// The folded condition of the directive at `d` (None inside: unknown) and its closing `)`;
/// None if it has no parenthesized condition.
fn condition(
    src: &SourceFile,
    file: usize,
    d: usize,
    name: &str,
    bindings: &Bindings,
) -> Option<(Option<bool>, usize)> {
    if !src.is_punct(d + 1, "(") {
        return None;
    }
    let close = src.close_of(d + 1);
    if close >= src.toks.len() {
        return None;
    }
    let value = if name == "ifdef" || name == "ifndef" {
        let defined = if close == d + 3 && src.is_word(d + 2) {
            bindings.defined(&src.toks[d + 2].text, file, d)
        } else {
            None
        };
        defined.map(|x| x == (name == "ifdef"))
    } else {
        let ident = |n: &str| bindings.value(n);
        Expr { src, ident: &ident }
            .logical(d + 2)
            .filter(|&(_, end)| end == close)
            .and_then(|(v, _)| v.and_then(truth))
    };
    Some((value, close))
}

/// POV-Ray's truth of a float (`fabs(v) > EPSILON`), where it is certain.
fn truth(v: f64) -> Option<bool> {
    if v == 0.0 {
        Some(false)
    } else if v.abs() > MARGIN {
        Some(true)
    } else {
        None
    }
}

fn float(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

/// A constant expression of the forms above, read as POV-Ray's expression parser reads it
/// (`express.cpp`): `&` and `|` on one level, left to right, over comparisons, which chain left
/// to right over factors; `!` and unary `-`/`+` bind to a factor.
struct Expr<'a> {
    src: &'a SourceFile,
    ident: &'a dyn Fn(&str) -> Option<f64>,
}

/// A parsed expression: its value where certain (None: parsed, value unknown), and the index
/// after it. Parsing fails (None) on anything outside the forms above.
type Parsed = Option<(Option<f64>, usize)>;

impl Expr<'_> {
    fn adjacent(&self, a: usize, b: usize) -> bool {
        let t = &self.src.toks;
        b < t.len() && t[a].bytes.end == t[b].bytes.start
    }

    /// `&`/`|` chains.
    fn logical(&self, i: usize) -> Parsed {
        let (mut v, mut i) = self.relation(i)?;
        loop {
            let and = self.src.is_punct(i, "&");
            if !and && !self.src.is_punct(i, "|") {
                return Some((v, i));
            }
            let (w, j) = self.relation(i + 1)?;
            let (a, b) = (v.and_then(truth), w.and_then(truth));
            v = match (a, b, and) {
                (Some(false), _, true) | (_, Some(false), true) => Some(0.0),
                (Some(true), Some(true), true) => Some(1.0),
                (Some(true), _, false) | (_, Some(true), false) => Some(1.0),
                (Some(false), Some(false), false) => Some(0.0),
                _ => None,
            };
            i = j;
        }
    }

    /// The comparison operator at `i` and its length in tokens (`<=` is `<` then `=`, with
    /// nothing between).
    fn comparison(&self, i: usize) -> Option<(&'static str, usize)> {
        let src = self.src;
        let eq_next = src.is_punct(i + 1, "=") && self.adjacent(i, i + 1);
        if src.is_punct(i, "<") {
            Some(if eq_next { ("<=", 2) } else { ("<", 1) })
        } else if src.is_punct(i, ">") {
            Some(if eq_next { (">=", 2) } else { (">", 1) })
        } else if src.is_punct(i, "=") {
            Some(("=", 1))
        } else if src.is_punct(i, "!") && eq_next {
            Some(("!=", 2))
        } else {
            None
        }
    }

    fn relation(&self, i: usize) -> Parsed {
        let (mut v, mut i) = self.factor(i)?;
        while let Some((op, len)) = self.comparison(i) {
            let (w, j) = self.factor(i + len)?;
            v = v.zip(w).and_then(|(v, w)| compare(op, v, w));
            i = j;
        }
        Some((v, i))
    }

    fn factor(&self, i: usize) -> Parsed {
        let src = self.src;
        let t = src.toks.get(i)?;
        match (t.kind, t.text.as_str()) {
            (Tk::Number, n) => {
                let v: f64 = n.parse().ok()?;
                v.is_finite().then_some((Some(v), i + 1))
            }
            (Tk::Word, "on" | "true" | "yes") => Some((Some(1.0), i + 1)),
            (Tk::Word, "off" | "false" | "no") => Some((Some(0.0), i + 1)),
            (Tk::Word, name) => {
                // An array element, a vector's component, a call: not a plain identifier.
                if src.is_punct(i + 1, "(") || src.is_punct(i + 1, "[") || src.is_punct(i + 1, ".")
                {
                    return None;
                }
                Some(((self.ident)(name), i + 1))
            }
            (Tk::Punct, "(") => {
                let (v, j) = self.logical(i + 1)?;
                src.is_punct(j, ")").then_some((v, j + 1))
            }
            (Tk::Punct, "-") => self.factor(i + 1).map(|(v, j)| (v.map(|v| -v), j)),
            (Tk::Punct, "+") => self.factor(i + 1),
            (Tk::Punct, "!") if !(src.is_punct(i + 1, "=") && self.adjacent(i, i + 1)) => {
                let (v, j) = self.factor(i + 1)?;
                Some((v.and_then(truth).map(|t| float(!t)), j))
            }
            _ => None,
        }
    }
}

/// POV-Ray's comparisons (`express.cpp`): `<` and `>` exact, `=`, `<=`, `>=`, `!=` within
/// EPSILON; None where a difference is too small to be sure of.
fn compare(op: &str, v: f64, w: f64) -> Option<f64> {
    let d = v - w;
    let near = if d == 0.0 {
        true
    } else if d.abs() > MARGIN {
        false
    } else {
        return None;
    };
    Some(float(match op {
        "<" => !near && v < w,
        ">" => !near && v > w,
        "<=" => near || v < w,
        ">=" => near || v > w,
        "=" => near,
        _ => !near,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(text: &str) -> SourceFile {
        SourceFile::new("x.pov".into(), "x.pov".into(), text.as_bytes())
    }

    /// The value of `#if (EXPR)` in a file of its own, with `A` declared unknown.
    fn value(expr: &str) -> Option<bool> {
        let src = file(&format!("#if ({expr}) #end"));
        let b = Bindings::new(&[&src], &["A".into()]);
        condition(&src, 0, 0, "if", &b).and_then(|(v, _)| v)
    }

    /// As POV-Ray 3.7 evaluates them (measured where the grammar is not plain: `!` binds to its
    /// factor, `&` and `|` are one level, left to right; 1e-11 is false, below EPSILON).
    #[test]
    fn constant_conditions() {
        for (e, v) in [
            ("1", Some(true)),
            ("0", Some(false)),
            ("-0", Some(false)),
            (".5", Some(true)),
            ("1.e3 = 1000", Some(true)),
            ("on", Some(true)),
            ("off", Some(false)),
            ("true & yes", Some(true)),
            ("false | no", Some(false)),
            ("!on", Some(false)),
            ("!1 = 0", Some(true)),
            ("1 | 0 & 0", Some(false)),
            ("(1 | 0) & 1", Some(true)),
            ("-1 < 0", Some(true)),
            ("2 >= 2", Some(true)),
            ("2 <= 1", Some(false)),
            ("2 != 2", Some(false)),
            ("1 < 2 = 1", Some(true)),
            ("0 & A", Some(false)),
            ("1 | A", Some(true)),
        ] {
            assert_eq!(value(e), v, "#if ({e})");
        }
        // Unknown: an unknown identifier where it matters, arithmetic, functions, vectors,
        // strings, a value near EPSILON, operators split by a blank.
        for e in [
            "A",
            "1 & A",
            "1 + 0",
            "clock > 0.5",
            "version >= 3.7",
            "abs(1)",
            "<1, 0, 0>",
            "\"a\" = \"a\"",
            "0.00000000001",
            "1 < = 1",
            "1 ! = 1",
            "defined(A)",
            "A[0]",
        ] {
            assert_eq!(value(e), None, "#if ({e})");
        }
    }

    #[test]
    fn bindings_of_every_kind_count() {
        let src = file(
            "#declare Once = off;\n\
             #declare Twice = 0; #declare Twice = 0;\n\
             #local Loc = 1;\n\
             #declare Expr = 0 + 0;\n\
             #if (clock) #declare Inside = 0; #end\n\
             #macro M(Param) #local L = 1; #end\n\
             #declare F = function(FP) { FP };\n\
             #declare ByRef = 0; M(ByRef)\n\
             #declare Looped = 0; #for (Looped, 0, 1) #end\n\
             #declare Read = 0; #fopen H \"d\" read #read (H, Read)\n\
             #declare Gone = 0; #undef Gone\n\
             #declare deprecated once \"no\" Dep = 0;\n",
        );
        let b = Bindings::new(&[&src], &["given".into()]);
        assert_eq!(b.value("Once"), Some(0.0));
        assert_eq!(b.value("Loc"), Some(1.0));
        for n in [
            "Twice", "Expr", "Inside", "Param", "L", "FP", "ByRef", "Looped", "Read", "Gone",
            "Dep", "M", "H",
        ] {
            assert_eq!(b.value(n), None, "{n}");
        }
        let at_end = src.toks.len();
        assert_eq!(b.defined("Nowhere", 0, at_end), Some(false));
        assert_eq!(b.defined("Given", 0, at_end), None, "Declare= without case");
        assert_eq!(
            b.defined("image_width", 0, at_end),
            None,
            "POV-Ray declares it"
        );
        assert_eq!(b.defined("Once", 0, at_end), Some(true));
        assert_eq!(b.defined("Once", 0, 1), None, "not before its declaration");
        assert_eq!(
            b.defined("Loc", 0, at_end),
            None,
            "a #local may end with its file"
        );
        assert_eq!(b.defined("Gone", 0, at_end), None);
        assert_eq!(b.defined("Inside", 0, at_end), None);
        assert_eq!(b.defined("Param", 0, at_end), None);
    }
}
