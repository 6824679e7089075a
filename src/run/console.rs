//! Room for POV-Ray's console text. Each attempt's stderr goes to a file in its scratch
//! directory; when that file system fills (the very failure the text would explain), POV-Ray's
//! message would be lost and the attempt would look like a crash without a reason. So the file's
//! space is reserved before POV-Ray starts.

use std::os::fd::AsRawFd;

/// The console text of a run of some 40 frames (about 4 KB of banner and statistics, and
/// 1.5 KB a frame).
const CONSOLE_ROOM: i64 = 64 * 1024;

/// Reserve room for `file`'s text without changing its size (a file system without fallocate
/// gets no reservation, as before).
pub fn reserve(file: &std::fs::File) -> std::io::Result<()> {
    // SAFETY: fallocate(2) on a file descriptor this function borrows.
    let r =
        unsafe { libc::fallocate(file.as_raw_fd(), libc::FALLOC_FL_KEEP_SIZE, 0, CONSOLE_ROOM) };
    if r == 0 {
        return Ok(());
    }
    let e = std::io::Error::last_os_error();
    match e.raw_os_error() {
        Some(libc::EOPNOTSUPP) | Some(libc::ENOSYS) => Ok(()),
        _ => Err(e),
    }
}
