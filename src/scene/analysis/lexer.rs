//! The scene's one tokenizer ([`lex`], POV-Ray's rules) and its view of a scene file: tokens
//! with byte ranges and lines, the comments kept aside (for `// pipov:` annotations), matching
//! brackets, and the directive blocks (`#if ... #else ... #end` and the like). The scene model
//! (`scene::SceneModel`) lexes each scene file once with it, and the scan, the time-dependence
//! walk, the reach probe and the rewritten scene files (`passes`) take those tokens, so they
//! agree on what is code, comment and string.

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
    /// The name used in the walk's messages (the path relative to the current directory).
    pub shown: String,
    /// The file's bytes as read: the copies pipov writes keep them as they are.
    pub bytes: Vec<u8>,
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
            bytes: bytes.to_vec(),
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

    /// Token `i`'s place with the file's whole path (the scan's and the reach probe's messages).
    pub fn full_place(&self, i: usize) -> String {
        let line = self.toks.get(i).map_or(0, |t| t.line);
        format!("{}:{}", self.path.display(), line)
    }
}

fn is_ident_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// Bytes POV-Ray skips between tokens besides newlines: C's `isspace` (space, tab, vertical tab,
/// form feed) and the NUL and Ctrl-Z its tokenizer ignores. Any other byte outside a string or
/// comment is a token; non-ASCII ones (Unicode spaces included) are errors to POV-Ray and
/// punctuation here.
fn is_blank(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | 0x0b | 0x0c | 0 | 0x1a)
}

/// The length of the newline at `i` (0 if none). POV-Ray's text stream reads LF, CR, CR LF and
/// LF CR each as one newline: a file with old Mac line ends has lines, and its `//` comments
/// end at each CR.
fn newline_at(s: &[u8], i: usize) -> usize {
    match (s.get(i), s.get(i + 1)) {
        (Some(b'\n'), Some(b'\r')) | (Some(b'\r'), Some(b'\n')) => 2,
        (Some(b'\n' | b'\r'), _) => 1,
        _ => 0,
    }
}

/// A byte and the UTF-8 continuation bytes after it, up to what its lead byte announces (so a
/// stray byte of another encoding never swallows a quote or a newline).
fn char_len(s: &[u8], i: usize) -> usize {
    let want = match s[i] {
        0xf0..=0xff => 4,
        0xe0..=0xef => 3,
        0xc0..=0xdf => 2,
        _ => 1,
    };
    let mut n = 1;
    while n < want && s.get(i + n).is_some_and(|b| b & 0xc0 == 0x80) {
        n += 1;
    }
    n
}

/// The one SDL tokenizer (the scan, the time-dependence walk and the rewritten scene files all
/// read scene files through it), with POV-Ray 3.7's rules (`tokenize.cpp`):
/// - `//` comments run to the end of the line; `/* */` comments nest;
/// - a string runs to the next `"` not escaped by `\`; it may span lines;
/// - `#`, then any blanks, newlines and comments, then the directive's name (POV-Ray reads the
///   name as the next token: `# fopen`, and `#` alone on a line before `declare`, are directives);
/// - a number is digits with at most a `.` and an exponent (`1.5e-2`, `1.e3`, `.5`, `3.`); a `.`
///   before a non-digit is punctuation;
/// - a word is a letter or `_` and then letters, digits and `_`; the words `include` and
///   `declare` are directives (POV-Ray runs them without their `#`, measured);
/// - lines are counted as POV-Ray counts them ([`newline_at`]).
pub(crate) fn lex(s: &[u8]) -> (Vec<Tok>, Vec<Comment>) {
    let mut lx = Lexer {
        s,
        i: 0,
        line: 1,
        toks: Vec::new(),
        comments: Vec::new(),
    };
    while lx.i < s.len() {
        lx.token();
    }
    (lx.toks, lx.comments)
}

struct Lexer<'a> {
    s: &'a [u8],
    i: usize,
    line: u32,
    toks: Vec<Tok>,
    comments: Vec<Comment>,
}

impl Lexer<'_> {
    fn text(&self, r: Range<usize>) -> String {
        String::from_utf8_lossy(&self.s[r]).into_owned()
    }

    fn push(&mut self, kind: Tk, text: Range<usize>, line: u32, bytes: Range<usize>) {
        let text = self.text(text);
        self.toks.push(Tok {
            kind,
            text,
            line,
            bytes,
        });
    }

    /// Step over a newline, a blank or a comment at `i`; false if there is none.
    fn skip_blank(&mut self) -> bool {
        let s = self.s;
        let i = self.i;
        let n = newline_at(s, i);
        if n > 0 {
            self.line += 1;
            self.i += n;
        } else if is_blank(s[i]) {
            self.i += 1;
        } else if s[i] == b'/' && s.get(i + 1) == Some(&b'/') {
            while self.i < s.len() && newline_at(s, self.i) == 0 {
                self.i += 1;
            }
            self.comments.push(Comment {
                text: self.text(i + 2..self.i),
                first_line: self.line,
                last_line: self.line,
                start: i,
            });
        } else if s[i] == b'/' && s.get(i + 1) == Some(&b'*') {
            self.block_comment();
        } else {
            return false;
        }
        true
    }

    fn block_comment(&mut self) {
        let s = self.s;
        let (start, first_line) = (self.i, self.line);
        let mut depth = 0;
        let mut inner_end = s.len();
        while self.i < s.len() {
            if s[self.i] == b'/' && s.get(self.i + 1) == Some(&b'*') {
                depth += 1;
                self.i += 2;
            } else if s[self.i] == b'*' && s.get(self.i + 1) == Some(&b'/') {
                depth -= 1;
                self.i += 2;
                if depth == 0 {
                    inner_end = self.i - 2;
                    break;
                }
            } else {
                let n = newline_at(s, self.i);
                if n > 0 {
                    self.line += 1;
                }
                self.i += n.max(1);
            }
        }
        self.comments.push(Comment {
            text: self.text(start + 2..inner_end.max(start + 2)),
            first_line,
            last_line: self.line,
            start,
        });
    }

    fn token(&mut self) {
        if self.skip_blank() {
            return;
        }
        let s = self.s;
        let (start, line) = (self.i, self.line);
        let c = s[start];
        if c == b'"' {
            self.i += 1;
            while self.i < s.len() && s[self.i] != b'"' {
                if s[self.i] == b'\\' && self.i + 1 < s.len() {
                    self.i += 1;
                }
                let n = newline_at(s, self.i);
                if n > 0 {
                    self.line += 1;
                }
                self.i += n.max(1);
            }
            let inner = start + 1..self.i.min(s.len());
            self.i = (self.i + 1).min(s.len());
            self.push(Tk::Str, inner, line, start..self.i);
        } else if c == b'#' {
            self.i += 1;
            let comments = self.comments.len();
            while self.i < s.len() && self.skip_blank() {}
            if self.i < s.len() && (s[self.i].is_ascii_alphabetic() || s[self.i] == b'_') {
                let name = self.i;
                while self.i < s.len() && is_ident_byte(s[self.i]) {
                    self.i += 1;
                }
                self.push(Tk::Directive, name..self.i, line, start..self.i);
            } else {
                // No name: a `#` alone, and what follows it is read again as it is.
                self.comments.truncate(comments);
                (self.i, self.line) = (start + 1, line);
                self.push(Tk::Directive, self.i..self.i, line, start..self.i);
            }
        } else if c.is_ascii_alphabetic() || c == b'_' {
            while self.i < s.len() && is_ident_byte(s[self.i]) {
                self.i += 1;
            }
            // POV-Ray 3.7 still runs `include` and `declare` without their `#` (with a warning)
            // where a statement may stand, and rejects them anywhere else.
            let kind = match &s[start..self.i] {
                b"include" | b"declare" => Tk::Directive,
                _ => Tk::Word,
            };
            self.push(kind, start..self.i, line, start..self.i);
        } else if c.is_ascii_digit()
            || (c == b'.' && s.get(start + 1).is_some_and(u8::is_ascii_digit))
        {
            while self.i < s.len()
                && (s[self.i].is_ascii_digit()
                    || s[self.i] == b'.'
                    || ((s[self.i] == b'e' || s[self.i] == b'E')
                        && s.get(self.i + 1)
                            .is_some_and(|n| n.is_ascii_digit() || *n == b'-' || *n == b'+')))
            {
                if s[self.i] == b'e' || s[self.i] == b'E' {
                    self.i += 1;
                }
                self.i += 1;
            }
            self.push(Tk::Number, start..self.i, line, start..self.i);
        } else {
            self.i += char_len(s, start);
            self.push(Tk::Punct, start..self.i, line, start..self.i);
        }
    }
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

    fn kinds_and_texts(src: &[u8]) -> Vec<(Tk, String, u32)> {
        lex(src)
            .0
            .into_iter()
            .map(|t| (t.kind, t.text, t.line))
            .collect()
    }

    /// Escapes as POV-Ray reads them: `\"` does not end the string, `\\` is one escape; the
    /// contents are kept as written; a string may span lines, and its lines count.
    #[test]
    fn strings_and_escapes() {
        let t = kinds_and_texts(b"\"a\\\"b\" \"c\\\\\" d \"e\nf\" g");
        assert_eq!(
            t,
            [
                (Tk::Str, "a\\\"b".into(), 1),
                (Tk::Str, "c\\\\".into(), 1),
                (Tk::Word, "d".into(), 1),
                (Tk::Str, "e\nf".into(), 1),
                (Tk::Word, "g".into(), 2),
            ]
        );
        // Unterminated: to the end of the file.
        let (t, _) = lex(b"x \"open");
        assert_eq!(
            (t[1].kind, t[1].text.as_str(), t[1].bytes.clone()),
            (Tk::Str, "open", 2..7)
        );
    }

    #[test]
    fn numbers() {
        let texts = |src: &str| -> Vec<String> {
            lex(src.as_bytes()).0.into_iter().map(|t| t.text).collect()
        };
        for n in ["1", "1.5", "1.e3", ".5", "3.", "1.5e-2", "2E+4", "7e3"] {
            let (t, _) = lex(n.as_bytes());
            assert_eq!((t.len(), t[0].kind, t[0].text.as_str()), (1, Tk::Number, n));
        }
        // A `.` before a non-digit is punctuation (a vector's component); an `e` that starts no
        // exponent starts a word.
        assert_eq!(texts("V.x"), ["V", ".", "x"]);
        assert_eq!(texts("2emission"), ["2", "emission"]);
        assert_eq!(texts("<1,.5>"), ["<", "1", ",", ".5", ">"]);
    }

    /// `#`, blanks, newlines and comments, then the name: POV-Ray reads the name as the next
    /// token. A `#` with no name after it is a directive token of its own with an empty name.
    #[test]
    fn directives_after_blanks_newlines_and_comments() {
        let src = b"# fopen A\n#\t declare\n#\n  include /* c */ \"x\"\n# // d\nlocal\n#{";
        let (t, c) = lex(src);
        let dirs: Vec<(&str, u32)> = t
            .iter()
            .filter(|t| t.kind == Tk::Directive)
            .map(|t| (t.text.as_str(), t.line))
            .collect();
        assert_eq!(
            dirs,
            [
                ("fopen", 1),
                ("declare", 2),
                ("include", 3),
                ("local", 5),
                ("", 7)
            ]
        );
        assert_eq!(&src[t[0].bytes.clone()], b"# fopen");
        assert_eq!(t[4].kind, Tk::Str);
        assert_eq!(t[4].line, 4);
        assert_eq!(
            c.iter().map(|c| c.text.as_str()).collect::<Vec<_>>(),
            [" c ", " d"]
        );
        assert_eq!(t.last().unwrap().text, "{");
        // Without `#`: the directive all the same.
        let (t, _) = lex(b"include \"a.inc\" declare X = 1; local");
        let kinds: Vec<(Tk, &str)> = t.iter().map(|t| (t.kind, t.text.as_str())).collect();
        assert_eq!(kinds[0], (Tk::Directive, "include"));
        assert_eq!(kinds[2], (Tk::Directive, "declare"));
        assert_eq!(kinds.last(), Some(&(Tk::Word, "local")));
    }

    /// Comments nest; `//` inside a block comment and `/*` inside a line comment are text; an
    /// unclosed block comment runs to the end of the file.
    #[test]
    fn nested_and_unclosed_comments() {
        let (t, c) = lex(b"a /* 1 /* 2 */ still // */ b // /* c\nd /* open\ne");
        let words: Vec<&str> = t.iter().map(|t| t.text.as_str()).collect();
        assert_eq!(words, ["a", "b", "d"]);
        assert_eq!(c[0].text, " 1 /* 2 */ still // ");
        assert_eq!(c[1].text, " /* c");
        assert_eq!((c[2].first_line, c[2].last_line), (2, 3));
    }

    /// LF, CR, CR LF and LF CR each end one line (POV-Ray's text stream), in code, strings and
    /// comments; a `//` comment ends at a lone CR.
    #[test]
    fn line_counting() {
        let lines = |src: &[u8]| -> Vec<u32> { lex(src).0.into_iter().map(|t| t.line).collect() };
        assert_eq!(lines(b"a\nb\r\nc\rd\n\re"), [1, 2, 3, 4, 5]);
        assert_eq!(lines(b"a // x\rradiosity"), [1, 2]);
        assert_eq!(lines(b"\"s\r\n\" /*\r\r*/ b"), [1, 4]);
        assert_eq!(lines(b"a\n\n\r\r\nb"), [1, 4]);
    }

    /// What POV-Ray skips between tokens (`isspace`, NUL, Ctrl-Z); anything else outside
    /// strings and comments is a token, and a byte of another encoding never swallows the
    /// quote or newline after it.
    #[test]
    fn blanks_and_stray_bytes() {
        let t = kinds_and_texts(b"a\x0bb\x0cc\x00d\x1ae");
        let words: Vec<&str> = t.iter().map(|t| t.1.as_str()).collect();
        assert_eq!(words, ["a", "b", "c", "d", "e"]);
        let t = kinds_and_texts("x\u{a0}y".as_bytes());
        assert_eq!(t[1], (Tk::Punct, "\u{a0}".into(), 1));
        let (t, _) = lex(b"\xe9\"s\" \xe9\nz");
        let kinds: Vec<Tk> = t.iter().map(|t| t.kind).collect();
        assert_eq!(kinds, [Tk::Punct, Tk::Str, Tk::Punct, Tk::Word]);
        assert_eq!((t[1].text.as_str(), t[3].line), ("s", 2));
    }
}
