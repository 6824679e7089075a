//! Which process made a lock or a scratch directory, recorded so that a later run can tell
//! whether it is still alive (on this host: by its PID and start time).

/// A process, as recorded in a lock or a scratch directory: the start time tells a process
/// from a later one that reused its PID.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Owner {
    pub pid: u32,
    pub host: String,
    /// Clock ticks after boot (field 22 of `/proc/<pid>/stat`); 0 if unknown.
    pub start: u64,
}

impl Owner {
    pub fn current() -> Owner {
        let pid = std::process::id();
        Owner {
            pid,
            host: host_name(),
            start: start_time(pid).unwrap_or(0),
        }
    }

    pub(crate) fn line(&self) -> String {
        format!("{} {} {}\n", self.pid, self.host, self.start)
    }

    pub(crate) fn parse(text: &str) -> Option<Owner> {
        let mut it = text.split_whitespace();
        Some(Owner {
            pid: it.next()?.parse().ok()?,
            host: it.next()?.to_string(),
            start: it.next().and_then(|s| s.parse().ok()).unwrap_or(0),
        })
    }

    /// Whether this process is certainly gone: on this host, and no process with its PID and
    /// start time runs. (On another host nobody can tell.)
    pub(crate) fn is_gone(&self) -> bool {
        self.host == host_name()
            && match start_time(self.pid) {
                None => true,
                Some(s) => self.start != 0 && s != self.start,
            }
    }
}

pub(crate) fn host_name() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: gethostname writes at most `buf.len()` bytes into `buf`.
    let ok = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) } == 0;
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    match std::str::from_utf8(&buf[..end]) {
        Ok(h) if ok && !h.is_empty() => h.split_whitespace().collect(),
        _ => "localhost".into(),
    }
}

/// A running process's start time, None if there is no such process (or only its zombie).
pub(crate) fn start_time(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) may hold spaces and parentheses: count from its end.
    let mut rest = stat[stat.rfind(')')? + 1..].split_whitespace();
    if matches!(rest.next(), Some("Z" | "X")) {
        return None;
    }
    Some(rest.nth(18)?.parse().unwrap_or(0))
}

/// A PID that no process has now (a child that ran and was reaped), for tests.
#[cfg(test)]
pub(crate) fn dead_pid() -> u32 {
    let mut c = std::process::Command::new("true").spawn().unwrap();
    let pid = c.id();
    c.wait().unwrap();
    pid
}
