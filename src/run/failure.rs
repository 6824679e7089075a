//! How a POV-Ray attempt can fail, and the error message POV-Ray printed.

use serde::{Deserialize, Serialize};

/// An error POV-Ray reported: `File 'x.pov' line N: Parse Error: ...`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PovrayMessage {
    pub file: Option<String>,
    pub line: Option<u32>,
    /// The message, continuation lines joined.
    pub message: String,
}

impl std::fmt::Display for PovrayMessage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match (&self.file, self.line) {
            (Some(file), Some(line)) => write!(f, "File '{file}' line {line}: {}", self.message),
            (Some(file), None) => write!(f, "File '{file}': {}", self.message),
            _ => write!(f, "{}", self.message),
        }
    }
}

/// Why one attempt at a task did not produce its images.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Failure {
    /// POV-Ray could not be started.
    Spawn { error: String },
    /// POV-Ray reported an error (parse error, missing file, ...): deterministic, not retried.
    Povray { message: PovrayMessage },
    /// POV-Ray died from a signal or exited without saying why.
    Crashed {
        code: Option<i32>,
        signal: Option<i32>,
        stderr_tail: String,
    },
    /// The attempt ran longer than the task time-out and was killed.
    TimedOut { seconds: f64 },
    /// POV-Ray exited 0 but its images are missing or unreadable.
    BadOutput { why: String },
    /// pipov stopped it (interrupt or a failure elsewhere).
    Cancelled,
}

impl Failure {
    /// Whether the scene itself is at fault: POV-Ray's parse error (a `#error` directive is
    /// one), which every attempt on every machine gets again. Not a file error of a full or
    /// unwritable disk (a renderer halt, or a parse error on a full disk), nor a POV-Ray that
    /// could not start, crashed or hung: those are the machine's.
    pub fn is_scene_error(&self) -> bool {
        match self {
            Failure::Povray { message } => {
                message.message.starts_with("Parse Error") && !message.message.contains(FULL_DISK)
            }
            _ => false,
        }
    }

    /// Whether another attempt could succeed.
    pub fn retryable(&self) -> bool {
        matches!(
            self,
            Failure::Crashed { .. } | Failure::TimedOut { .. } | Failure::BadOutput { .. }
        )
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::Spawn { error } => write!(f, "cannot start povray: {error}"),
            Failure::Povray { message } => write!(f, "{message}"),
            Failure::Crashed {
                signal: Some(sig), ..
            } => write!(f, "povray was killed by signal {sig}"),
            Failure::Crashed {
                code, stderr_tail, ..
            } => {
                write!(f, "povray exited with code {}", code.unwrap_or(-1))?;
                if !stderr_tail.is_empty() {
                    write!(f, ": {stderr_tail}")?;
                }
                Ok(())
            }
            Failure::TimedOut { seconds } => {
                write!(
                    f,
                    "povray ran over {} s and was killed",
                    seconds_text(*seconds)
                )
            }
            Failure::BadOutput { why } => write!(f, "povray's output is unusable: {why}"),
            Failure::Cancelled => write!(f, "cancelled"),
        }
    }
}

/// Seconds as given (`0.5`, `4`, `2.25`), to the millisecond: a time-out of 0.5 s is not "1 s".
fn seconds_text(s: f64) -> String {
    format!("{}", (s * 1000.0).round() / 1000.0)
}

/// Why an attempt that exited with `code` or died of `signal` failed, from POV-Ray's stderr.
/// POV-Ray's own errors (exit 1 with a message) are deterministic and not retried; among them
/// the file errors of a full or unwritable disk (`Cannot access data in file.`), which POV-Ray
/// reports only as a renderer halt after the reason.
pub fn classify(code: Option<i32>, signal: Option<i32>, stderr: &str) -> Failure {
    if code == Some(1)
        && let Some(message) = parse_povray_message(stderr)
    {
        return Failure::Povray { message };
    }
    Failure::Crashed {
        code,
        signal,
        stderr_tail: tail(stderr, 3),
    }
}

/// The last `lines` non-empty lines, joined.
fn tail(text: &str, lines: usize) -> String {
    let all: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    all[all.len().saturating_sub(lines)..].join(" / ")
}

/// POV-Ray's reasons for halting a render that are about files (each printed on a line of its
/// own, before `Fatal error in renderer: Frontend halted render.`).
const FILE_REASONS: [&str; 3] = [
    "Cannot access data in file",
    "Cannot create render state output file",
    "Cannot open",
];

/// What [`note_full_disk`] adds to POV-Ray's message.
const FULL_DISK: &str = "(no space left on the file system of";

/// `failure`, with a note when the file system of `dir` (where POV-Ray writes its image, state
/// and console text) has no space left: POV-Ray's own message does not say which disk.
pub fn note_full_disk(failure: Failure, dir: &std::path::Path) -> Failure {
    let full = {
        use std::os::unix::ffi::OsStrExt;
        let Ok(c) = std::ffi::CString::new(dir.as_os_str().as_bytes()) else {
            return failure;
        };
        // SAFETY: statvfs only writes the struct it is given; `c` is a valid C string.
        let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
        unsafe { libc::statvfs(c.as_ptr(), &mut st) == 0 && st.f_bavail == 0 }
    };
    match failure {
        Failure::Povray { mut message } if full => {
            message.message = format!("{} {FULL_DISK} {})", message.message, dir.display());
            Failure::Povray { message }
        }
        other => other,
    }
}

/// Find the error POV-Ray printed on stderr, if any.
pub fn parse_povray_message(stderr: &str) -> Option<PovrayMessage> {
    let lines: Vec<&str> = stderr.lines().collect();
    // "Possible Parse Error" is a warning.
    let is_error = |l: &str| {
        !l.contains("Possible Parse Error")
            && (l.contains("Parse Error:") || l.contains("Fatal error") || l.contains("Error:"))
    };
    let start = lines.iter().position(|l| {
        is_error(l)
            && !l
                .trim_start()
                .starts_with("Fatal error in parser: Cannot parse input")
    })?;
    let first = lines[start];
    let mut message = String::new();
    let (file, line, rest) = match split_place(first) {
        Some((file, line, rest)) => (Some(file), line, rest),
        None => (None, None, first.trim().to_string()),
    };
    // A renderer halt says why on the lines before it.
    if rest.starts_with("Fatal error in renderer") {
        let mut reasons: Vec<&str> = Vec::new();
        for l in &lines[..start] {
            if let Some(i) = FILE_REASONS.iter().filter_map(|r| l.find(r)).min() {
                // Progress text can follow on the same line ("...file.Rendered 1024 of").
                let reason = &l[i..];
                let reason = reason[..reason.find('.').map_or(reason.len(), |e| e + 1)].trim();
                if !reasons.contains(&reason) {
                    reasons.push(reason);
                }
            }
        }
        for r in reasons {
            message.push_str(r);
            message.push(' ');
        }
    }
    message.push_str(&rest);
    // POV-Ray wraps long messages; continuation lines start with a space.
    for l in &lines[start + 1..] {
        if l.starts_with(' ') && !l.trim().is_empty() {
            message.push(' ');
            message.push_str(l.trim());
        } else {
            break;
        }
    }
    Some(PovrayMessage {
        file,
        line,
        message,
    })
}

/// The messages in a POV-Ray warning stream file, each with its continuation lines joined.
pub fn parse_warnings(text: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let mut place: Option<String> = None;
    for line in text.lines() {
        let t = line.trim();
        if t.is_empty() || t.starts_with("=====") || t.starts_with("= ") {
            continue;
        }
        if let Some(rest) = t.strip_prefix("File: ") {
            // "File: w.pov  Line: 2" introduces the next message.
            place = Some(rest.split_whitespace().collect::<Vec<_>>().join(" "));
            continue;
        }
        if line.starts_with(' ') {
            if let Some(last) = out.last_mut() {
                last.push(' ');
                last.push_str(t);
            }
            continue;
        }
        out.push(match place.take() {
            Some(p) => format!("File: {p}: {t}"),
            None => t.to_string(),
        });
    }
    out
}

/// `File 'x.pov' line 3: rest` -> (x.pov, 3, rest).
fn split_place(l: &str) -> Option<(String, Option<u32>, String)> {
    let after = l.trim_start().strip_prefix("File '")?;
    let end = after.find('\'')?;
    let file = after[..end].to_string();
    let tail = &after[end + 1..];
    if let Some(t) = tail.trim_start().strip_prefix("line ") {
        let digits: String = t.chars().take_while(char::is_ascii_digit).collect();
        let rest = t[digits.len()..].trim_start_matches(':').trim().to_string();
        return Some((file, digits.parse().ok(), rest));
    }
    Some((file, None, tail.trim_start_matches(':').trim().to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_error_with_continuation() {
        let stderr = "==== [Parsing...] ====\nframe 3\nPossible Parse Error: assumed_gamma not specified\nFile 's.pov' line 3: Parse Warning: Pigment type unspecified or not 1st item.\nFile 's.pov' line 3: Parse Error: No matching } in 'pigment', undeclared\n identifier 'colr' found instead\nFatal error in parser: Cannot parse input.\nRender failed\n";
        let m = parse_povray_message(stderr).unwrap();
        assert_eq!(m.file.as_deref(), Some("s.pov"));
        assert_eq!(m.line, Some(3));
        assert_eq!(
            m.message,
            "Parse Error: No matching } in 'pigment', undeclared identifier 'colr' found instead"
        );
        assert_eq!(
            m.to_string(),
            "File 's.pov' line 3: Parse Error: No matching } in 'pigment', undeclared identifier 'colr' found instead"
        );
    }

    #[test]
    fn only_parse_errors_are_the_scene_s() {
        let stderr = "File 'e.pov' line 4: Parse Error: Parse halted by #error directive: frame 3 \
                      is\n broken\nFatal error in parser: Cannot parse input.\n";
        let f = classify(Some(1), None, stderr);
        assert!(f.is_scene_error(), "{f:?}");
        assert!(
            f.to_string()
                .ends_with("#error directive: frame 3 is broken"),
            "{f}"
        );
        let Failure::Povray { mut message } = f else {
            panic!()
        };
        message.message += &format!(" {FULL_DISK} /tmp)");
        assert!(!Failure::Povray { message }.is_scene_error());
        for f in [
            Failure::Spawn {
                error: "No such file".into(),
            },
            Failure::TimedOut { seconds: 1.0 },
            Failure::Cancelled,
            classify(Some(1), None, "Render failed\n"),
        ] {
            assert!(!f.is_scene_error(), "{f:?}");
        }
    }

    #[test]
    fn warnings_with_places_and_continuations() {
        let text = "File: w.pov  Line: 2\nParse Warning: custom warning \nParse Warning: assumed_gamma not specified, so\n gamma_correction is turned off\n\n=====\n=   Appending to stream output file   =\n=====\n";
        assert_eq!(
            parse_warnings(text),
            [
                "File: w.pov Line: 2: Parse Warning: custom warning",
                "Parse Warning: assumed_gamma not specified, so gamma_correction is turned off"
            ]
        );
    }

    #[test]
    fn a_time_out_is_reported_as_given() {
        let t = |s| Failure::TimedOut { seconds: s }.to_string();
        assert_eq!(t(0.5), "povray ran over 0.5 s and was killed");
        assert_eq!(t(4.0), "povray ran over 4 s and was killed");
    }

    #[test]
    fn a_full_disk_is_povray_s_own_error_with_its_reason() {
        // POV-Ray's stderr when its output file system filled (measured, 3.7.0.10).
        let stderr = "==== [Rendering...] ====\nCannot access data in file.\nCannot access data \
                      in file.Rendered 1024 of 6912 pixels (14%)\nRender failed\nFatal error in \
                      renderer: Frontend halted render.\n";
        let f = classify(Some(1), None, stderr);
        assert!(!f.retryable(), "{f:?}");
        assert!(!f.is_scene_error(), "{f:?}");
        assert_eq!(
            f.to_string(),
            "Cannot access data in file. Fatal error in renderer: Frontend halted render."
        );
        // No message at all: a crash, retried, with what stderr held.
        let f = classify(Some(1), None, "Render failed\n");
        assert!(f.retryable());
        assert_eq!(f.to_string(), "povray exited with code 1: Render failed");
    }

    #[test]
    fn no_error_no_message() {
        assert_eq!(
            parse_povray_message("Parse Warning: x\nPOV-Ray finished\n"),
            None
        );
    }
}
