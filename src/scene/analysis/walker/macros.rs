//! `#macro` definitions and their calls: each call's body is walked with its arguments,
//! memoised by the state it starts from.

use super::*;

impl Walker<'_> {
    pub(super) fn define_macro(
        &mut self,
        src: &Arc<SourceFile>,
        f: usize,
        i: usize,
        ctx: &Ctx,
    ) -> usize {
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
    pub(super) fn split_args(src: &SourceFile, range: Range<usize>) -> Vec<Range<usize>> {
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

    pub(super) fn call(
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
        let (arg_whys, any_arg) = self.walk_args(f, &args, ctx, found);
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
        let params = Self::param_whys(&m, &name, &place, args.len(), &arg_whys, &any_arg);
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
            self.replay(memo, found);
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
        let result = self.call_found(&m, &name, &place, body, body_ctx.dynamic.clone());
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

    /// Walk each argument of a call, what it finds merged into `found`; what makes each
    /// argument dynamic, and the first that is.
    fn walk_args(
        &mut self,
        f: usize,
        args: &[Range<usize>],
        ctx: &Ctx,
        found: &mut Found,
    ) -> (Vec<Option<Why>>, Option<Why>) {
        let mut arg_whys = Vec::new();
        let mut any_arg: Option<Why> = None;
        for a in args {
            let mut af = Found::default();
            self.run(f, a.start, a.end, &ctx.expr(), &mut af);
            if any_arg.is_none() {
                any_arg = af.why.clone();
            }
            arg_whys.push(af.why.clone());
            found.merge(af);
        }
        (arg_whys, any_arg)
    }

    /// What makes each parameter of `m` dynamic in the call of `name` at `place`: its own
    /// argument, or any argument when the call has not one argument per parameter.
    fn param_whys(
        m: &Macro,
        name: &str,
        place: &str,
        args: usize,
        arg_whys: &[Option<Why>],
        any_arg: &Option<Why>,
    ) -> Vec<Option<Why>> {
        m.params
            .iter()
            .enumerate()
            .map(|(k, _)| {
                let w = if args == m.params.len() {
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
            .collect()
    }

    /// Replay what the walk of the same call in the same state did.
    fn replay(&mut self, memo: Memo, found: &mut Found) {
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
    }

    /// What the call of `name` at `place` finds, from its body's walk and what else makes it
    /// `dynamic`: a dynamic call makes the macro dynamic, and every statement of its body.
    fn call_found(
        &mut self,
        m: &Macro,
        name: &str,
        place: &str,
        body: Found,
        dynamic: Option<Why>,
    ) -> Found {
        let mut result = Found::default();
        if let Some(w) = body.why.clone().or(dynamic) {
            let text = format!(
                "uses macro {name}, dynamic when called at {place}: {}",
                w.text
            );
            if !self.dynamic_macros.iter().any(|(n, _)| *n == name) {
                self.dynamic_macros.push((name.to_string(), w.clone()));
            }
            let body_why = why(format!(
                "in macro {name}, which is dynamic when called at {place}: {}",
                w.text
            ));
            self.mark_body(m, &body_why);
            result.note(why(text), None);
        }
        result.merge(body);
        result
    }

    pub(super) fn state_hash(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut keys: Vec<&String> = self.state.keys().collect();
        keys.sort();
        let mut h = std::collections::hash_map::DefaultHasher::new();
        keys.hash(&mut h);
        h.finish()
    }

    /// Every statement written in a macro's body is dynamic once the macro is.
    pub(super) fn mark_body(&mut self, m: &Macro, w: &Why) {
        for (&(file, tok), &r) in &self.record_at {
            if file == m.file && m.body.contains(&tok) {
                let rec = &mut self.records[r];
                if rec.dynamic.is_none() && rec.annotation != Some(Annotation::Static) {
                    rec.dynamic = Some(w.clone());
                }
            }
        }
    }
}
