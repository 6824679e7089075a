//! `#declare` and `#local`: how far the right-hand side reaches and whether it depends on time.

use super::*;

impl Walker<'_> {
    /// Where the right-hand side of `#declare X =` that starts at `start` ends (exclusive), and
    /// where the walk goes on.
    pub(super) fn rhs_extent(src: &SourceFile, start: usize, end: usize) -> (usize, usize) {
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

    pub(super) fn declare(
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
}
