//! POV-Ray 3.7's whole-image buffer: each process keeps one at `/tmp/pov<its PID>` (20 bytes a
//! pixel, whatever its window; `TMPDIR` is ignored) and removes it when it ends normally, but a
//! killed one leaves it behind (11 GB seen). pipov removes the buffer of every child that ended,
//! and records its children's PIDs so that a later run can remove what a killed pipov's
//! children left.

use std::io::Write;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

/// In a pool's scratch directory: the PIDs of its POV-Ray children, one a line.
pub const CHILDREN_FILE: &str = "children";

fn buffer_path(pid: u32) -> PathBuf {
    PathBuf::from(format!("/tmp/pov{pid}"))
}

/// Remove the buffer POV-Ray process `pid` left, if it is a regular file of this user (never a
/// link, nor anyone else's file). Call only once that process has ended. Returns whether a file
/// was removed.
pub fn remove_image_buffer(pid: u32) -> bool {
    let path = buffer_path(pid);
    // SAFETY: geteuid cannot fail.
    let uid = unsafe { libc::geteuid() };
    std::fs::symlink_metadata(&path).is_ok_and(|m| m.file_type().is_file() && m.uid() == uid)
        && std::fs::remove_file(&path).is_ok()
}

/// Record a child's PID in `scratch` before anything can kill pipov with it running.
pub(super) fn record_child(scratch: &Path, pid: u32) {
    // Best effort: without the record only a later clean-up is lost, not this run.
    if let Ok(mut f) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(scratch.join(CHILDREN_FILE))
    {
        let _ = writeln!(f, "{pid}");
    }
}
