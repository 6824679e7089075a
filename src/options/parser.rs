//! Reading options the way POV-Ray 3.7's `ProcessOptions` does: INI files (`ParseFile`) and
//! command-line words (`ParseString`), into a flat store of attributes. Quirks are kept on
//! purpose (an empty boolean is true, `//` is not a comment, an INI line that is not an option
//! is a file name), because the store must hold what `povray` itself would hold.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::OptionsError;
use super::tables::{self, Kind, SWITCHES, Switch};

/// One attribute value, typed as POV-Ray stores it (`POVMSInt` is 32-bit, `POVMSFloat` is
/// `float`).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Value {
    Int(i32),
    Float(f32),
    Bool(bool),
    Str(String),
}

/// The parsed options: what POV-Ray's render-options object holds after all INI files and
/// command-line words.
#[derive(Debug, Default, Clone)]
pub(crate) struct Store {
    values: HashMap<&'static str, Value>,
    pub library_paths: Vec<String>,
    pub declares: Vec<(String, String)>,
    pub include_inis: Vec<String>,
    /// Where each attribute was last set, as the user wrote it (for error messages).
    pub origin: HashMap<&'static str, String>,
}

impl Store {
    pub fn set(&mut self, attr: &'static str, value: Value, origin: &str) {
        self.values.insert(attr, value);
        self.origin.insert(attr, origin.to_string());
    }
    pub fn get(&self, attr: &str) -> Option<&Value> {
        self.values.get(attr)
    }
    pub fn int(&self, attr: &str) -> Option<i32> {
        match self.get(attr) {
            Some(Value::Int(i)) => Some(*i),
            _ => None,
        }
    }
    pub fn float(&self, attr: &str) -> Option<f32> {
        match self.get(attr) {
            Some(Value::Float(f)) => Some(*f),
            _ => None,
        }
    }
    pub fn bool(&self, attr: &str) -> Option<bool> {
        match self.get(attr) {
            Some(Value::Bool(b)) => Some(*b),
            _ => None,
        }
    }
    pub fn str(&self, attr: &str) -> Option<&str> {
        match self.get(attr) {
            Some(Value::Str(s)) => Some(s),
            _ => None,
        }
    }
}

/// POV-Ray's error classes: `Parse` is `kParseErr`, which some callers recover from by
/// re-reading the text as a file name; everything else stops option processing.
#[derive(Debug)]
pub(crate) enum PErr {
    Parse(String),
    Fatal(OptionsError),
}

impl PErr {
    pub fn into_options_error(self, context: &str) -> OptionsError {
        match self {
            PErr::Parse(why) => OptionsError::BadValue {
                option: context.to_string(),
                value: context.to_string(),
                why,
            },
            PErr::Fatal(e) => e,
        }
    }
}

fn bad(option: &str, value: &str, why: &str) -> PErr {
    PErr::Fatal(OptionsError::BadValue {
        option: option.to_string(),
        value: value.to_string(),
        why: why.to_string(),
    })
}

/// C `isspace` in the "C" locale.
fn is_space(c: u8) -> bool {
    matches!(c, b' ' | b'\t' | b'\n' | b'\r' | 0x0b | 0x0c)
}

/// `sscanf(s, "%d")`: leading white space, a sign, digits; None when no digit.
pub(crate) fn scan_int(s: &str) -> Option<i32> {
    let t = s.trim_start_matches(|c: char| c.is_ascii() && is_space(c as u8));
    let (neg, rest) = match t.as_bytes().first() {
        Some(b'-') => (true, &t[1..]),
        Some(b'+') => (false, &t[1..]),
        _ => (false, t),
    };
    let digits: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
    if digits.is_empty() {
        return None;
    }
    let mut v: i64 = 0;
    for d in digits.bytes() {
        v = (v * 10 + i64::from(d - b'0')).min(i64::from(u32::MAX) + 1);
    }
    let v = if neg { -v } else { v };
    Some(v.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32)
}

/// `sscanf(s, "%lf")` (decimal, exponent, inf, nan): the longest float prefix.
pub(crate) fn scan_float(s: &str) -> Option<f64> {
    let t = s.trim_start_matches(|c: char| c.is_ascii() && is_space(c as u8));
    let b = t.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let lower = t[i..].to_ascii_lowercase();
    for word in ["infinity", "inf", "nan"] {
        if lower.starts_with(word) {
            let v = if word == "nan" {
                f64::NAN
            } else {
                f64::INFINITY
            };
            return Some(if b.first() == Some(&b'-') { -v } else { v });
        }
    }
    let start_digits = i;
    while i < b.len() && b[i].is_ascii_digit() {
        i += 1;
    }
    let mut mantissa_digits = i - start_digits;
    if i < b.len() && b[i] == b'.' {
        i += 1;
        let f = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        mantissa_digits += i - f;
    }
    if mantissa_digits == 0 {
        return None;
    }
    let mut end = i;
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        let e = j;
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        if j > e {
            end = j;
        }
    }
    t[..end].parse::<f64>().ok()
}

/// POV-Ray's `Matches`: equal over the shorter length, the value lower-cased.
fn matches_prefix(word: &str, value: &str) -> bool {
    word.bytes()
        .zip(value.bytes())
        .all(|(w, v)| w == v.to_ascii_lowercase())
}

/// POV-Ray's `IsTrue`: so "t", "y", "o", "1x" and "" are all true.
pub(crate) fn is_true(value: &str) -> bool {
    ["on", "true", "yes", "1"]
        .iter()
        .any(|w| matches_prefix(w, value))
}

/// Output file type codes of the Unix build (`+FS`, the system format, does not exist there).
pub(crate) fn file_type_code(c: u8) -> Option<super::FileType> {
    use super::FileType::*;
    Some(match c.to_ascii_uppercase() {
        b'T' => Tga,
        b'C' => TgaCompressed,
        b'N' => Png,
        b'J' => Jpeg,
        b'P' => Ppm,
        b'B' => Bmp,
        b'E' => Exr,
        b'H' => Hdr,
        _ => return None,
    })
}

fn has_16bit_grayscale(t: super::FileType) -> bool {
    matches!(t, super::FileType::Png | super::FileType::Ppm)
}

const DITHER_METHODS: &[&str] = &["B2", "B3", "B4", "D1", "D2", "FS"];

/// Where the end of a string is, as in `Parse_INI_String` / `Parse_CL_String`.
#[derive(Clone, Copy, PartialEq)]
enum End {
    /// -1: white space, `,` (INI only), `;`, `#`, quotes, `[`, `]`, `=`.
    Word,
    /// -2: like `Word` but `[`, `]`, `=` belong to the string.
    Plain,
    /// Up to (and consuming) this character.
    Char(u8),
}

/// The parser state: the store plus where relative file names are looked up.
pub(crate) struct Parser<'a> {
    pub store: Store,
    cwd: &'a Path,
    depth: usize,
    /// Every INI file read, in the order read (a file read twice is listed once).
    pub ini_files: Vec<PathBuf>,
}

/// A byte cursor with POV-Ray's `getchar`/`ungetchar` semantics.
struct Cursor {
    b: Vec<u8>,
    pos: usize,
}

impl Cursor {
    fn get(&mut self) -> Option<u8> {
        let c = self.b.get(self.pos).copied();
        if c.is_some() {
            self.pos += 1;
        }
        c
    }
    fn unget(&mut self, c: Option<u8>) {
        if c.is_some() {
            self.pos -= 1;
        }
    }
    fn peek(&self) -> Option<u8> {
        self.b.get(self.pos).copied()
    }
    fn eof(&self) -> bool {
        self.pos >= self.b.len()
    }
}

fn lossy(v: &[u8]) -> String {
    String::from_utf8_lossy(v).into_owned()
}

impl<'a> Parser<'a> {
    pub fn new(cwd: &'a Path) -> Parser<'a> {
        Parser {
            store: Store::default(),
            cwd,
            depth: 0,
            ini_files: Vec::new(),
        }
    }

    fn resolve_path(&self, name: &str) -> PathBuf {
        let p = Path::new(name);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.cwd.join(p)
        }
    }

    /// `OpenINIFileStream`: the name as given when it has a short extension, then with `.ini`
    /// and `.INI`, first in the working directory and then in each library path.
    fn find_ini(&self, filename: &str) -> Option<(PathBuf, String)> {
        let has_ext = filename.rfind('.').is_some_and(|i| filename.len() - i <= 4);
        let mut candidates: Vec<String> = Vec::new();
        let push_all = |prefix: &str, c: &mut Vec<String>| {
            if has_ext {
                c.push(format!("{prefix}{filename}"));
            }
            c.push(format!("{prefix}{filename}.ini"));
            c.push(format!("{prefix}{filename}.INI"));
        };
        push_all("", &mut candidates);
        for lib in &self.store.library_paths {
            push_all(&format!("{lib}/"), &mut candidates);
        }
        candidates.into_iter().find_map(|c| {
            let p = self.resolve_path(&c);
            p.is_file().then_some((p, c))
        })
    }

    /// `ParseFile`: `file.ini` or `file.ini[Section]`.
    pub fn parse_file(&mut self, spec: &str) -> Result<(), PErr> {
        let (filename, section) = match spec.find('[') {
            None => (spec.to_string(), None),
            Some(open) => {
                let Some(close) = spec.find(']') else {
                    return Err(bad(spec, spec, "INI file section has no closing ']'"));
                };
                let name = spec.get(open + 1..close).unwrap_or("").to_string();
                (spec[..open].to_string(), Some(name))
            }
        };
        let Some((path, _)) = self.find_ini(&filename) else {
            return Err(PErr::Fatal(OptionsError::ReadIni {
                path: PathBuf::from(&filename),
                source: std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "not found in the working directory or the library paths",
                ),
            }));
        };
        let bytes = std::fs::read(&path).map_err(|source| {
            PErr::Fatal(OptionsError::ReadIni {
                path: path.clone(),
                source,
            })
        })?;
        if self.depth > 40 {
            return Err(bad(spec, spec, "INI files include each other too deeply"));
        }
        if !self.ini_files.contains(&path) {
            self.ini_files.push(path.clone());
        }
        self.depth += 1;
        let r = self.parse_ini_bytes(bytes, section.as_deref(), &filename);
        self.depth -= 1;
        r.map_err(|e| match e {
            PErr::Parse(why) => bad(&filename, spec, &format!("not a valid INI file: {why}")),
            other => other,
        })
    }

    pub(crate) fn parse_ini_bytes(
        &mut self,
        bytes: Vec<u8>,
        section: Option<&str>,
        filename: &str,
    ) -> Result<(), PErr> {
        let mut f = Cursor { b: bytes, pos: 0 };
        let mut active = true;
        while !f.eof() {
            skip_space(&mut f, true);
            let token = f.get();
            let mut false_err = false;
            match token {
                Some(b'[') => {
                    let name = lossy(&ini_string(&mut f, End::Char(b']'), false, &mut |_| false));
                    active = section.is_some_and(|s| s.eq_ignore_ascii_case(&name));
                    continue;
                }
                _ if !active => {
                    skip_line(&mut f);
                    continue;
                }
                None => break,
                Some(b'"') | Some(b'\'') => false_err = true,
                Some(c @ (b'+' | b'-')) => self.parse_ini_switch(&mut f, c, filename)?,
                Some(b';') | Some(b'#') => skip_line(&mut f),
                Some(c) if c.is_ascii_alphanumeric() || c == b'_' => {
                    f.unget(token);
                    let back = f.pos;
                    match self.parse_ini_option(&mut f, filename) {
                        Ok(()) => skip_line(&mut f),
                        Err(PErr::Parse(_)) => {
                            f.pos = back;
                            false_err = true;
                        }
                        Err(e) => return Err(e),
                    }
                }
                Some(_) => false_err = true,
            }
            if false_err {
                let plain = match token {
                    Some(q @ (b'"' | b'\'')) => {
                        lossy(&ini_string(&mut f, End::Char(q), false, &mut |_| false))
                    }
                    _ => {
                        let s = self.ini_smart_string(&mut f, End::Plain);
                        if s.contains('=') {
                            return Err(PErr::Parse(format!("unrecognised option '{s}'")));
                        }
                        s
                    }
                };
                self.unknown_string(&plain)?;
            }
        }
        Ok(())
    }

    fn ini_smart_string(&self, f: &mut Cursor, end: End) -> String {
        lossy(&ini_string(f, end, true, &mut |key: &[u8]| {
            tables::ini_key(&lossy(key)).is_some()
        }))
    }

    fn parse_ini_option(&mut self, f: &mut Cursor, filename: &str) -> Result<(), PErr> {
        let key = lossy(&ini_string(f, End::Word, false, &mut |_| false));
        let Some(entry) = tables::ini_key(&key) else {
            return Err(PErr::Parse(format!("unknown key '{key}'")));
        };
        skip_space(f, false);
        if f.get() != Some(b'=') {
            return Err(PErr::Parse(format!("no '=' after '{key}'")));
        }
        skip_space(f, false);
        let raw = entry.keyword.ends_with("Command");
        let value = if raw {
            raw_ini_string(f)
        } else {
            match f.get() {
                Some(q @ (b'"' | b'\'')) => {
                    lossy(&ini_string(f, End::Char(q), false, &mut |_| false))
                }
                c => {
                    f.unget(c);
                    self.ini_smart_string(f, End::Plain)
                }
            }
        };
        let origin = format!("{}={} (in {filename})", entry.keyword, value);
        self.ini_option(entry, &value, &origin)?;
        skip_space(f, false);
        let c = f.get();
        if c == Some(b',') {
            while !f.eof() {
                skip_space(f, false);
                let value = match f.get() {
                    Some(q @ (b'"' | b'\'')) => {
                        lossy(&ini_string(f, End::Char(q), false, &mut |_| false))
                    }
                    c => {
                        f.unget(c);
                        lossy(&ini_string(f, End::Plain, false, &mut |_| false))
                    }
                };
                self.ini_option(entry, &value, &origin)?;
                skip_space(f, false);
                let c = f.get();
                if c != Some(b',') {
                    f.unget(c);
                    break;
                }
            }
        } else {
            f.unget(c);
        }
        Ok(())
    }

    fn parse_ini_switch(&mut self, f: &mut Cursor, token: u8, filename: &str) -> Result<(), PErr> {
        let key = lossy(&ini_string(f, End::Word, false, &mut |_| false));
        let c = f.get();
        let value = match c {
            Some(q @ (b'"' | b'\'')) => {
                Some(lossy(&ini_string(f, End::Char(q), false, &mut |_| false)))
            }
            _ => {
                f.unget(c);
                None
            }
        };
        let origin = format!("{}{key} (in {filename})", token as char);
        self.switch(&key, value.as_deref(), token != b'-', &origin)
    }

    /// `ParseString` for one command-line word (spaces inside it separate options, as in
    /// POV-Ray, where each argv element is parsed this way).
    pub fn parse_command(&mut self, word: &str) -> Result<(), PErr> {
        let mut c = Cursor {
            b: word.as_bytes().to_vec(),
            pos: 0,
        };
        while !c.eof() {
            while matches!(c.peek(), Some(b' ' | b'\t')) {
                c.pos += 1;
            }
            let mut false_err = false;
            match c.peek() {
                None => break,
                Some(b'"' | b'\'') => false_err = true,
                Some(t @ (b'+' | b'-')) => {
                    c.pos += 1;
                    let key = lossy(&cl_string(&mut c, End::Word));
                    let value = match c.peek() {
                        Some(q @ (b'"' | b'\'')) => {
                            c.pos += 1;
                            Some(lossy(&cl_string(&mut c, End::Char(q))))
                        }
                        _ => None,
                    };
                    let origin = format!("{}{key}", t as char);
                    self.switch(&key, value.as_deref(), t != b'-', &origin)?;
                }
                Some(ch) if ch.is_ascii_alphanumeric() || ch == b'_' => {
                    let back = c.pos;
                    match self.parse_cl_option(&mut c) {
                        Ok(()) => {}
                        Err(PErr::Parse(_)) => {
                            c.pos = back;
                            false_err = true;
                        }
                        Err(e) => return Err(e),
                    }
                }
                Some(_) => false_err = true,
            }
            if false_err {
                let plain = match c.peek() {
                    Some(q @ (b'"' | b'\'')) => {
                        c.pos += 1;
                        lossy(&cl_string(&mut c, End::Char(q)))
                    }
                    _ => {
                        let s = lossy(&cl_string(&mut c, End::Plain));
                        if s.contains('=') {
                            return Err(bad(&s, word, "not a known option (POV-Ray refuses it)"));
                        }
                        s
                    }
                };
                self.unknown_string(&plain)?;
            }
        }
        Ok(())
    }

    fn parse_cl_option(&mut self, c: &mut Cursor) -> Result<(), PErr> {
        let key = lossy(&cl_string(c, End::Word));
        let Some(entry) = tables::ini_key(&key) else {
            return Err(PErr::Parse(format!("unknown key '{key}'")));
        };
        if c.peek() != Some(b'=') {
            return Err(PErr::Parse(format!("no '=' after '{key}'")));
        }
        c.pos += 1;
        let value = match c.peek() {
            Some(q @ (b'"' | b'\'')) => {
                c.pos += 1;
                lossy(&cl_string(c, End::Char(q)))
            }
            _ => lossy(&cl_string(c, End::Plain)),
        };
        let origin = format!("{}={value}", entry.keyword);
        self.ini_option(entry, &value, &origin)
    }

    /// `ProcessUnknownString`: `*.pov` is the scene, `dir/` a library path, anything else an
    /// INI file (with an optional `[section]`).
    fn unknown_string(&mut self, s: &str) -> Result<(), PErr> {
        let is_pov = s
            .rfind('.')
            .is_some_and(|i| s[i..].eq_ignore_ascii_case(".pov"));
        if is_pov {
            self.store
                .set("Input_File_Name", Value::Str(s.to_string()), s);
        } else if s.ends_with('/') {
            self.store.library_paths.push(s.to_string());
        } else {
            self.parse_file(s)?;
            self.store.include_inis.push(s.to_string());
        }
        Ok(())
    }

    /// `Process_INI_Option`.
    fn ini_option(
        &mut self,
        entry: &'static tables::IniKey,
        value: &str,
        origin: &str,
    ) -> Result<(), PErr> {
        let attr = entry.attr;
        match entry.kind {
            Kind::Int => match scan_int(value) {
                Some(i) => self.store.set(attr, Value::Int(i), origin),
                None => return Err(PErr::Parse(format!("integer expected for {attr}"))),
            },
            Kind::Float => match scan_float(value) {
                Some(v) => self.store.set(attr, Value::Float(v as f32), origin),
                None => return Err(PErr::Parse(format!("number expected for {attr}"))),
            },
            Kind::Bool => self.store.set(attr, Value::Bool(is_true(value)), origin),
            Kind::Str => self.store.set(attr, Value::Str(value.to_string()), origin),
            Kind::Deprecated | Kind::Null => {}
            Kind::Special => self.special(attr, value, origin)?,
        }
        Ok(())
    }

    /// `ReadSpecialOptionHandler`.
    fn special(&mut self, attr: &'static str, value: &str, origin: &str) -> Result<(), PErr> {
        let trimmed = value.trim_start_matches(|c: char| c.is_ascii() && is_space(c as u8));
        match attr {
            "Palette" | "Video_Mode" => {
                let c = trimmed.chars().next().unwrap_or('\0');
                self.store
                    .set(attr, Value::Str(c.to_ascii_lowercase().to_string()), origin);
            }
            "Dither_Method" => self.dither_method(trimmed, origin)?,
            "Output_File_Type" => {
                let c = trimmed.bytes().next().unwrap_or(0);
                let Some(t) = file_type_code(c) else {
                    return Err(bad(attr, value, "unrecognised output file format"));
                };
                self.store
                    .set(attr, Value::Str(file_code(t).to_string()), origin);
            }
            "Include_Ini" => {
                self.parse_file(value)?;
                self.store.include_inis.push(value.to_string());
            }
            "Library_Path" => self.store.library_paths.push(value.to_string()),
            "Declare" => {
                // strtok(param, "="): leading '=' are skipped; no second part is an error.
                let rest = value.trim_start_matches('=');
                let Some((name, val)) = rest.split_once('=') else {
                    return Err(PErr::Parse(format!("Declare needs NAME=VALUE: {value}")));
                };
                self.store
                    .declares
                    .push((name.to_string(), val.to_string()));
            }
            "Display_Gamma" | "File_Gamma" => {
                let f = scan_float(value).unwrap_or(0.0);
                if f <= 0.0 && !value.eq_ignore_ascii_case("srgb") {
                    return Err(bad(attr, value, "gamma must be a positive number or sRGB"));
                }
                self.store.set(attr, Value::Str(value.to_string()), origin);
            }
            _ => {
                // shell-out commands and their return actions
                self.store.set(attr, Value::Str(value.to_string()), origin);
            }
        }
        Ok(())
    }

    fn dither_method(&mut self, code: &str, origin: &str) -> Result<(), PErr> {
        let upper = code.to_ascii_uppercase();
        if !DITHER_METHODS.contains(&upper.as_str()) {
            return Err(bad("Dither_Method", code, "unrecognised dither method"));
        }
        self.store.set("Dither_Method", Value::Str(upper), origin);
        Ok(())
    }

    /// Find and apply a switch (`Parse_CL_Switch` / `Parse_INI_Switch`).
    fn switch(
        &mut self,
        key: &str,
        quoted: Option<&str>,
        on: bool,
        origin: &str,
    ) -> Result<(), PErr> {
        let kb = key.as_bytes();
        for entry in SWITCHES {
            let cb = entry.command.as_bytes();
            if kb.len() < cb.len() || !kb[..cb.len()].eq_ignore_ascii_case(cb) {
                continue;
            }
            let rest = &key[cb.len()..];
            let param: &str = match quoted {
                Some(_) if !rest.is_empty() => break,
                Some(q) => q,
                None => rest,
            };
            let has_param = param.bytes().next().is_some_and(|c| c > b' ');
            if has_param == (entry.kind != Kind::Null) {
                return self.apply_switch(entry, param, on, origin);
            }
        }
        Err(bad(origin, key, "unknown switch (POV-Ray 3.7 refuses it)"))
    }

    /// `Process_Switch`.
    fn apply_switch(
        &mut self,
        entry: &'static Switch,
        param: &str,
        on: bool,
        origin: &str,
    ) -> Result<(), PErr> {
        if let Some(flag) = entry.flag {
            self.store.set(flag, Value::Bool(on), origin);
        }
        let Some(attr) = entry.attr else {
            return Ok(());
        };
        let fail = |what: &str| bad(origin, param, &format!("{what} expected"));
        match entry.kind {
            Kind::Int => match scan_int(param) {
                Some(i) => self.store.set(attr, Value::Int(i), origin),
                None => return Err(fail("integer")),
            },
            Kind::Float => match scan_float(param) {
                Some(v) => self.store.set(attr, Value::Float(v as f32), origin),
                None => return Err(fail("number")),
            },
            Kind::Bool => self.store.set(attr, Value::Bool(is_true(param)), origin),
            Kind::Str => self.store.set(attr, Value::Str(param.to_string()), origin),
            Kind::Null | Kind::Deprecated => {}
            Kind::Special => match attr {
                "Display" => {
                    let mut chars = param.chars();
                    if let Some(c) = chars.next() {
                        self.store.set(
                            "Video_Mode",
                            Value::Str(c.to_ascii_uppercase().to_string()),
                            origin,
                        );
                        if let Some(c) = chars.next() {
                            self.store.set(
                                "Palette",
                                Value::Str(c.to_ascii_uppercase().to_string()),
                                origin,
                            );
                        }
                    }
                }
                "Dither_Method" => self.dither_method(param, origin)?,
                "Output_File_Type" => {
                    let b = param.as_bytes();
                    let Some(t) = file_type_code(b[0]) else {
                        return Err(bad(origin, param, "unrecognised output file format"));
                    };
                    self.store.set(
                        "Output_File_Type",
                        Value::Str(file_code(t).to_string()),
                        origin,
                    );
                    let rest = &param[1..];
                    match rest.bytes().next() {
                        Some(c) if c > b' ' => {
                            if c.eq_ignore_ascii_case(&b'g') {
                                if !has_16bit_grayscale(t) {
                                    return Err(bad(origin, param, "grayscale not supported"));
                                }
                                self.store
                                    .set("Grayscale_Output", Value::Bool(true), origin);
                                if rest[1..].bytes().next().is_some_and(|c| c > b' ') {
                                    return Err(bad(origin, param, "unexpected text after 'g'"));
                                }
                            } else if c.is_ascii_digit() {
                                let digits: String =
                                    rest.chars().take_while(|c| c.is_ascii_digit()).collect();
                                let bits = scan_int(&digits).unwrap_or(0);
                                self.store.set("Bits_Per_Color", Value::Int(bits), origin);
                                if rest[digits.len()..]
                                    .bytes()
                                    .next()
                                    .is_some_and(|c| c > b' ')
                                {
                                    return Err(bad(origin, param, "unexpected text after bits"));
                                }
                            } else {
                                return Err(bad(origin, param, "invalid file type modifier"));
                            }
                        }
                        _ => {}
                    }
                }
                "Library_Path" => self.store.library_paths.push(param.to_string()),
                "Test_Abort_Count" if !param.is_empty() => match scan_int(param) {
                    Some(i) => self.store.set(attr, Value::Int(i), origin),
                    None => return Err(fail("integer")),
                },
                _ => {}
            },
        }
        Ok(())
    }
}

/// The one-letter code of a file type, as stored.
pub(crate) fn file_code(t: super::FileType) -> &'static str {
    use super::FileType::*;
    match t {
        Tga => "T",
        TgaCompressed => "C",
        Png => "N",
        Jpeg => "J",
        Ppm => "P",
        Bmp => "B",
        Exr => "E",
        Hdr => "H",
    }
}

/// `Parse_INI_Skip_Space`.
fn skip_space(f: &mut Cursor, newlines: bool) {
    loop {
        let c = f.get();
        match c {
            None => break,
            Some(b'\n' | b'\r') if newlines => {}
            Some(b' ' | b'\t') => {}
            _ => {
                f.unget(c);
                break;
            }
        }
    }
}

/// `Parse_INI_Skip_Line`.
fn skip_line(f: &mut Cursor) {
    loop {
        match f.get() {
            None => break,
            Some(b'\n') => {
                if f.peek() == Some(b'\r') {
                    f.pos += 1;
                }
                break;
            }
            Some(b'\r') => {
                if f.peek() == Some(b'\n') {
                    f.pos += 1;
                }
                break;
            }
            _ => {}
        }
    }
}

/// `Parse_INI_String`, with its "smart mode" for unquoted values with spaces: at a space, look
/// ahead; unless what follows is a comment, a `,`, a switch or a known INI keyword, the value
/// runs to the end of the line. (The look-ahead skips the first character of the word it
/// checks, exactly as POV-Ray does.)
fn ini_string(
    f: &mut Cursor,
    end: End,
    smart: bool,
    is_keyword: &mut dyn FnMut(&[u8]) -> bool,
) -> Vec<u8> {
    let mut out = Vec::new();
    let mut to_eol = false;
    while out.len() < 65535 {
        let Some(mut c) = f.get() else { break };
        if to_eol {
            if matches!(c, b';' | b'#' | b'\n' | b'\r') {
                f.pos -= 1;
                break;
            }
        } else if end == End::Word || end == End::Plain {
            if smart && (c == b' ' || c == b'\t') {
                f.pos -= 1;
                if !smart_lookahead(f, is_keyword) {
                    break;
                }
                c = f.get().unwrap_or(b' ');
                to_eol = true;
            } else if is_space(c)
                || matches!(c, b',' | b';' | b'#' | b'"' | b'\'')
                || (end == End::Word && matches!(c, b'[' | b']' | b'='))
            {
                f.pos -= 1;
                break;
            }
        } else if End::Char(c) == end {
            break;
        }
        out.push(c);
    }
    out
}

/// `Parse_INI_String_Smartmode`: true when the string goes on to the end of the line.
fn smart_lookahead(f: &mut Cursor, is_keyword: &mut dyn FnMut(&[u8]) -> bool) -> bool {
    let back = f.pos;
    skip_space(f, false);
    let result = match f.get() {
        None | Some(b';' | b'#' | b',') => false,
        Some(b'+' | b'-') if f.peek().is_some_and(|c| c.is_ascii_alphabetic()) => false,
        Some(b'+' | b'-') => {
            f.pos = back;
            let key = ini_string(f, End::Word, false, &mut |_| false);
            !is_keyword(&key)
        }
        Some(_) => {
            let key = ini_string(f, End::Word, false, &mut |_| false);
            !is_keyword(&key)
        }
    };
    f.pos = back;
    result
}

/// `Parse_Raw_INI_String`: shell-out commands, kept verbatim up to a comment or the line end.
fn raw_ini_string(f: &mut Cursor) -> String {
    let mut out = Vec::new();
    let (mut sq, mut dq, mut esc) = (false, false, false);
    while let Some(c) = f.get() {
        if esc && matches!(c, b'"' | b'\'' | b'\\') {
            esc = false;
            out.push(c);
            continue;
        }
        esc = false;
        match c {
            b'\r' | b'\n' => {
                f.pos -= 1;
                break;
            }
            b';' | b'#' if !sq && !dq => {
                f.pos -= 1;
                break;
            }
            b'\\' => esc = true,
            b'"' => dq = !dq,
            b'\'' => sq = !sq,
            _ => {}
        }
        out.push(c);
    }
    lossy(&out)
}

/// `Parse_CL_String`.
fn cl_string(c: &mut Cursor, end: End) -> Vec<u8> {
    let mut out = Vec::new();
    while let Some(ch) = c.peek() {
        if end != End::Char(ch) && matches!(end, End::Word | End::Plain) {
            if is_space(ch) || matches!(ch, b';' | b'#' | b'"' | b'\'') {
                break;
            }
            if end == End::Word && matches!(ch, b'[' | b']' | b'=') {
                break;
            }
        }
        c.pos += 1;
        if End::Char(ch) == end {
            break;
        }
        out.push(ch);
    }
    out
}

#[cfg(test)]
mod tests;
