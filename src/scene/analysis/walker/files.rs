//! The directives that name other files: `#include` (walked where it happens), `#fopen` and
//! `#read`.

use super::*;

impl Walker<'_> {
    pub(super) fn include(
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

    pub(super) fn read(&mut self, src: &Arc<SourceFile>, f: usize, i: usize, ctx: &Ctx) -> usize {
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

    pub(super) fn fopen(&mut self, src: &Arc<SourceFile>, f: usize, i: usize, ctx: &Ctx) -> usize {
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
