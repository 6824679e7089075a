//! `#if`/`#ifdef`/`#ifndef`, `#while`/`#for` (iterated to a fixpoint) and `#switch`.

use super::*;

impl Walker<'_> {
    pub(super) fn conditional(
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

    pub(super) fn looping(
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

    pub(super) fn switch(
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
}
