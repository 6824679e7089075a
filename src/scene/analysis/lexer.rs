//! The analysis's own view of a scene file: the tokens of `super::super::tokens` (same rules:
//! `//` and nested `/* */` comments, strings, `#` directives, words, numbers, punctuation) with
//! byte ranges, the comments kept aside (for `// pipov:` annotations), matching brackets, and the
//! directive blocks (`#if ... #else ... #end` and the like).

use std::collections::{HashMap, HashSet};
use std::ops::Range;
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Tk {
    Word,
    /// A directive; the token's bytes run from `#` to the end of its name.
    Directive,
    /// A string literal; the bytes include the quotes, `text` is the contents as written.
    Str,
    Number,
    Punct,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Tok {
    pub kind: Tk,
    pub text: String,
    pub line: u32,
    pub bytes: Range<usize>,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Comment {
    /// The comment's text without its delimiters.
    pub text: String,
    pub first_line: u32,
    pub last_line: u32,
    pub start: usize,
}

/// A directive block: `#if`, `#ifdef`, `#ifndef`, `#while`, `#for`, `#switch`, `#macro`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(crate) struct Block {
    /// `#else`, `#elseif`, `#case`, `#range` of this block (token indices), in order.
    pub seps: Vec<usize>,
    /// The token index of its `#end` (the number of tokens when it has none).
    pub end: usize,
}

/// One scene file, tokenized, with its structure.
#[derive(Debug)]
pub(crate) struct SourceFile {
    pub path: PathBuf,
    /// The name used in messages.
    pub shown: String,
    pub toks: Vec<Tok>,
    pub comments: Vec<Comment>,
    /// For each bracket token, the index of its partner (`usize::MAX` if none or not a bracket).
    pub partner: Vec<usize>,
    pub blocks: HashMap<usize, Block>,
    /// Lines on which some token starts.
    pub code_lines: HashSet<u32>,
    /// Whether any comment mentions `pipov:` (annotations are looked for only then).
    pub has_annotations: bool,
}

pub(crate) const BLOCK_OPENERS: &[&str] =
    &["if", "ifdef", "ifndef", "while", "for", "switch", "macro"];

impl SourceFile {
    pub fn new(path: PathBuf, shown: String, bytes: &[u8]) -> SourceFile {
        let (toks, comments) = lex(bytes);
        let partner = partners(&toks);
        let blocks = blocks(&toks);
        let code_lines = toks.iter().map(|t| t.line).collect();
        let has_annotations = comments
            .iter()
            .any(|c| c.text.to_ascii_lowercase().contains("pipov:"));
        SourceFile {
            path,
            shown,
            toks,
            comments,
            partner,
            blocks,
            code_lines,
            has_annotations,
        }
    }

    pub fn is_punct(&self, i: usize, p: &str) -> bool {
        self.toks
            .get(i)
            .is_some_and(|t| t.kind == Tk::Punct && t.text == p)
    }

    pub fn is_word(&self, i: usize) -> bool {
        self.toks.get(i).is_some_and(|t| t.kind == Tk::Word)
    }

    /// The partner of bracket `i`, or the end of the file when it has none.
    pub fn close_of(&self, i: usize) -> usize {
        match self.partner.get(i) {
            Some(&p) if p != usize::MAX => p,
            _ => self.toks.len(),
        }
    }

    pub fn place(&self, i: usize) -> String {
        let line = self.toks.get(i).map_or(0, |t| t.line);
        format!("{}:{}", self.shown, line)
    }
}

fn is_ident_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

fn utf8_len(b: u8) -> usize {
    match b {
        0xf0..=0xff => 4,
        0xe0..=0xef => 3,
        0xc0..=0xdf => 2,
        _ => 1,
    }
}

pub(crate) fn lex(s: &[u8]) -> (Vec<Tok>, Vec<Comment>) {
    let mut toks = Vec::new();
    let mut comments = Vec::new();
    let text = |r: Range<usize>| String::from_utf8_lossy(&s[r]).into_owned();
    let mut i = 0;
    let mut line = 1u32;
    while i < s.len() {
        let c = s[i];
        if c == b'\n' {
            line += 1;
            i += 1;
        } else if c.is_ascii_whitespace() {
            i += 1;
        } else if c == b'/' && s.get(i + 1) == Some(&b'/') {
            let start = i;
            while i < s.len() && s[i] != b'\n' {
                i += 1;
            }
            comments.push(Comment {
                text: text(start + 2..i),
                first_line: line,
                last_line: line,
                start,
            });
        } else if c == b'/' && s.get(i + 1) == Some(&b'*') {
            let (start, first_line) = (i, line);
            let mut depth = 0;
            let mut inner_end = s.len();
            while i < s.len() {
                if s[i] == b'/' && s.get(i + 1) == Some(&b'*') {
                    depth += 1;
                    i += 2;
                } else if s[i] == b'*' && s.get(i + 1) == Some(&b'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        inner_end = i - 2;
                        break;
                    }
                } else {
                    if s[i] == b'\n' {
                        line += 1;
                    }
                    i += 1;
                }
            }
            comments.push(Comment {
                text: text(start + 2..inner_end.max(start + 2)),
                first_line,
                last_line: line,
                start,
            });
        } else if c == b'"' {
            let (start, start_line) = (i, line);
            i += 1;
            while i < s.len() && s[i] != b'"' {
                if s[i] == b'\\' && i + 1 < s.len() {
                    i += 1;
                }
                if s[i] == b'\n' {
                    line += 1;
                }
                i += 1;
            }
            let inner = start + 1..i.min(s.len());
            i = (i + 1).min(s.len());
            toks.push(Tok {
                kind: Tk::Str,
                text: text(inner),
                line: start_line,
                bytes: start..i,
            });
        } else if c == b'#' {
            let start = i;
            i += 1;
            while i < s.len() && (s[i] == b' ' || s[i] == b'\t') {
                i += 1;
            }
            let name = i;
            while i < s.len() && is_ident_byte(s[i]) {
                i += 1;
            }
            toks.push(Tok {
                kind: Tk::Directive,
                text: text(name..i),
                line,
                bytes: start..i,
            });
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < s.len() && is_ident_byte(s[i]) {
                i += 1;
            }
            toks.push(Tok {
                kind: Tk::Word,
                text: text(start..i),
                line,
                bytes: start..i,
            });
        } else if c.is_ascii_digit() || (c == b'.' && s.get(i + 1).is_some_and(u8::is_ascii_digit))
        {
            let start = i;
            while i < s.len()
                && (s[i].is_ascii_digit()
                    || s[i] == b'.'
                    || ((s[i] == b'e' || s[i] == b'E')
                        && s.get(i + 1)
                            .is_some_and(|n| n.is_ascii_digit() || *n == b'-' || *n == b'+')))
            {
                if s[i] == b'e' || s[i] == b'E' {
                    i += 1;
                }
                i += 1;
            }
            toks.push(Tok {
                kind: Tk::Number,
                text: text(start..i),
                line,
                bytes: start..i,
            });
        } else {
            let start = i;
            i = (i + utf8_len(c)).min(s.len());
            toks.push(Tok {
                kind: Tk::Punct,
                text: text(start..i),
                line,
                bytes: start..i,
            });
        }
    }
    (toks, comments)
}

/// Matching brackets, one stack per bracket kind (so a stray bracket of one kind does not
/// unbalance the others).
fn partners(toks: &[Tok]) -> Vec<usize> {
    let mut partner = vec![usize::MAX; toks.len()];
    let mut stacks: [Vec<usize>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for (i, t) in toks.iter().enumerate() {
        if t.kind != Tk::Punct {
            continue;
        }
        let (kind, open) = match t.text.as_str() {
            "(" => (0, true),
            ")" => (0, false),
            "[" => (1, true),
            "]" => (1, false),
            "{" => (2, true),
            "}" => (2, false),
            _ => continue,
        };
        if open {
            stacks[kind].push(i);
        } else if let Some(o) = stacks[kind].pop() {
            partner[o] = i;
            partner[i] = o;
        }
    }
    partner
}

fn blocks(toks: &[Tok]) -> HashMap<usize, Block> {
    let mut blocks: HashMap<usize, Block> = HashMap::new();
    let mut stack: Vec<usize> = Vec::new();
    for (i, t) in toks.iter().enumerate() {
        if t.kind != Tk::Directive {
            continue;
        }
        let name = t.text.as_str();
        if BLOCK_OPENERS.contains(&name) {
            stack.push(i);
            blocks.insert(
                i,
                Block {
                    seps: Vec::new(),
                    end: toks.len(),
                },
            );
        } else if matches!(name, "else" | "elseif" | "case" | "range") {
            if let Some(&o) = stack.last() {
                blocks.get_mut(&o).expect("opened").seps.push(i);
            }
        } else if name == "end"
            && let Some(o) = stack.pop()
        {
            blocks.get_mut(&o).expect("opened").end = i;
        }
    }
    blocks
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_have_byte_ranges_and_comments_are_kept_aside() {
        let src = "#declare R = 1.5e-2; // pipov: static\nsphere { <0,1,2>, R } /* a /* b */ c */\n\"a\\\"b\"";
        let (t, c) = lex(src.as_bytes());
        assert_eq!(t[0].kind, Tk::Directive);
        assert_eq!(&src[t[0].bytes.clone()], "#declare");
        assert_eq!(t[3].text, "1.5e-2");
        assert_eq!(t[5].text, "sphere");
        assert_eq!(t[5].line, 2);
        let last = t.last().unwrap();
        assert_eq!((last.kind, last.text.as_str()), (Tk::Str, "a\\\"b"));
        assert_eq!(&src[last.bytes.clone()], "\"a\\\"b\"");
        assert_eq!(c.len(), 2);
        assert_eq!(c[0].text, " pipov: static");
        assert_eq!(c[1].text, " a /* b */ c ");
        assert_eq!((c[1].first_line, c[1].last_line), (2, 2));
    }

    #[test]
    fn blocks_and_partners() {
        let f = SourceFile::new(
            "x".into(),
            "x".into(),
            b"#if (a) { #else } #end #while (b) #switch (c) #case (1) #break #end #end",
        );
        let b = &f.blocks[&0];
        assert_eq!(f.toks[b.seps[0]].text, "else");
        assert_eq!(f.toks[b.end].text, "end");
        assert_eq!(f.close_of(1), 3);
        assert_eq!(f.close_of(4), 6);
        assert_eq!(f.close_of(5), f.toks.len());
    }
}
