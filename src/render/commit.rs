//! Putting finished frames under their final names without ever leaving a half-written file
//! there: write to a temporary in the state directory `.pipov/` beside the frames (same file
//! system), then rename it over the final name. A file the frame replaces is kept as a backup
//! until the run ends, so that a failed run can put it back (stock POV-Ray leaves the frames at
//! and after a failing frame untouched, and so must pipov).
//!
//! Nothing here opens a path that someone else could have planted: temporaries and backups get
//! unpredictable names, created exclusively (`O_EXCL`, which never follows a link), and a final
//! name is only ever replaced by rename, which replaces a link instead of writing through it, as
//! stock does. A directory at a final name is refused, never moved.

use std::collections::BTreeMap;
use std::ffi::OsString;
use std::io::Write;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};

use super::state::{self, NEW_PREFIX, OLD_PREFIX};
use crate::error::CommitError;

/// Test hook: with `PIPOV_TEST_ENOSPC_FROM=<n>` in the environment, writing frame `n` or any
/// later frame fails with "No space left on device", as on a disk that filled up at frame `n`
/// (the tests of disk-full behaviour use it where no small file system can be mounted). Not for
/// users.
pub const TEST_ENOSPC_FROM: &str = "PIPOV_TEST_ENOSPC_FROM";

/// Test hook: with `PIPOV_TEST_EPERM_BACKUP_FROM=<n>`, the file that frame `n` or any later
/// frame replaces cannot be kept: linking and moving it fail with "Operation not permitted",
/// as for a file made immutable (`chattr +i`). Not for users.
pub const TEST_EPERM_BACKUP_FROM: &str = "PIPOV_TEST_EPERM_BACKUP_FROM";

fn injected(var: &str, frame: i64) -> bool {
    std::env::var(var)
        .ok()
        .and_then(|v| v.trim().parse::<i64>().ok())
        .is_some_and(|from| frame >= from)
}

fn injected_enospc(frame: i64) -> bool {
    injected(TEST_ENOSPC_FROM, frame)
}

fn injected_eperm(frame: i64) -> bool {
    injected(TEST_EPERM_BACKUP_FROM, frame)
}

/// The frames this run has put in place, and what they replaced.
#[derive(Debug, Default)]
pub struct Committer {
    /// Nothing is written or removed: the frames are assembled and counted only (a farm plan's
    /// replay of the results so far, `pipov plan --next` and `pipov task`).
    pub dry: bool,
    /// frame number -> (final path, the replaced file kept, if any)
    written: BTreeMap<i64, (PathBuf, Option<Backup>)>,
    /// The state directories used, removed at the end when empty.
    state_dirs: Vec<PathBuf>,
}

/// The refusal for a directory at a frame's name (stock cannot open it either).
pub fn is_a_directory(frame: i64, path: &Path) -> CommitError {
    CommitError {
        frame,
        path: path.to_path_buf(),
        source: std::io::Error::from_raw_os_error(libc::EISDIR),
    }
}

/// Check, before rendering, that every frame can be put at its name: none is a directory.
pub fn check_destinations<'a>(
    frames: impl IntoIterator<Item = (i64, &'a Path)>,
) -> Result<(), CommitError> {
    for (frame, path) in frames {
        if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_dir()) {
            return Err(is_a_directory(frame, path));
        }
    }
    Ok(())
}

impl Committer {
    /// Write `bytes` as frame `frame` at `path`.
    pub fn commit_bytes(
        &mut self,
        frame: i64,
        path: &Path,
        bytes: &[u8],
    ) -> Result<(), CommitError> {
        let err = |source| CommitError {
            frame,
            path: path.to_path_buf(),
            source,
        };
        if self.dry {
            self.written.insert(frame, (path.to_path_buf(), None));
            return Ok(());
        }
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let state =
            state::ensure_dir(dir).map_err(|e| err(std::io::Error::other(e.to_string())))?;
        if !self.state_dirs.contains(&state) {
            self.state_dirs.push(state.clone());
        }
        // Created exclusively under a random name (tempfile uses O_EXCL), with the mode a new
        // file of stock's gets (0666 less the umask), and removed if anything fails.
        let mut tmp = tempfile::Builder::new()
            .prefix(NEW_PREFIX)
            .permissions(std::fs::Permissions::from_mode(0o666))
            .tempfile_in(&state)
            .map_err(err)?;
        let written = if injected_enospc(frame) {
            Err(std::io::Error::from_raw_os_error(libc::ENOSPC))
        } else {
            let f = tmp.as_file_mut();
            f.write_all(bytes).and_then(|_| f.sync_all())
        };
        written.map_err(err)?;
        self.put_in_place(frame, path, &state, tmp).map_err(err)
    }

    /// Copy the file `from` (in scratch space) to frame `frame` at `path`.
    pub fn commit_file(&mut self, frame: i64, path: &Path, from: &Path) -> Result<(), CommitError> {
        let bytes = std::fs::read(from).map_err(|source| CommitError {
            frame,
            path: from.to_path_buf(),
            source,
        })?;
        self.commit_bytes(frame, path, &bytes)
    }

    fn put_in_place(
        &mut self,
        frame: i64,
        path: &Path,
        state: &Path,
        tmp: tempfile::NamedTempFile,
    ) -> std::io::Result<()> {
        let existing = match std::fs::symlink_metadata(path) {
            Ok(m) if m.file_type().is_dir() => {
                return Err(std::io::Error::from_raw_os_error(libc::EISDIR));
            }
            Ok(_) => true,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => false,
            Err(e) => return Err(e),
        };
        let backup = if existing && !self.written.contains_key(&frame) {
            Some(keep_backup(frame, path, state)?)
        } else {
            None
        };
        if let Err(e) = tmp.persist(path) {
            // The temporary goes with `e`; the old file is back at its name.
            if let Some(b) = &backup {
                restore_or_drop(b, path);
            }
            return Err(e.error);
        }
        // The rename itself reaches the disk too, so that after a power loss the final name
        // holds the new frame or the old one, whole.
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            let _ = std::fs::File::open(dir).and_then(|d| d.sync_all());
        }
        let previous = self.written.remove(&frame).and_then(|(_, b)| b);
        self.written
            .insert(frame, (path.to_path_buf(), backup.or(previous)));
        Ok(())
    }

    /// Put back what frames `first..` replaced (or remove them where nothing was there before).
    /// Returns the frames put back.
    pub fn roll_back_from(&mut self, first: i64) -> Vec<i64> {
        let doomed: Vec<i64> = self.written.range(first..).map(|(f, _)| *f).collect();
        for &frame in &doomed {
            if let Some((path, backup)) = self.written.remove(&frame).filter(|_| !self.dry) {
                match backup {
                    Some(b) => {
                        // Only the whole file goes back; one that is not is dropped, and the
                        // final name keeps this run's frame rather than a part of the old one.
                        if b.is_whole() {
                            let _ = std::fs::rename(&b.path, &path);
                        } else {
                            let _ = std::fs::remove_file(&b.path);
                        }
                    }
                    None => {
                        let _ = std::fs::remove_file(&path);
                    }
                }
            }
        }
        doomed
    }

    /// The run is over: the replaced files are no longer needed.
    pub fn finish(&mut self) {
        for (_, (_, backup)) in std::mem::take(&mut self.written) {
            if let Some(b) = backup {
                let _ = std::fs::remove_file(b.path);
            }
        }
        for dir in std::mem::take(&mut self.state_dirs) {
            // Fails, as it should, while the run's lock is in it.
            let _ = std::fs::remove_dir(dir);
        }
    }

    pub fn written(&self) -> impl Iterator<Item = (&i64, &PathBuf)> {
        self.written.iter().map(|(f, (p, _))| (f, p))
    }
}

/// A file a frame replaced, kept in the state directory until the run ends.
#[derive(Debug)]
struct Backup {
    path: PathBuf,
    /// Its size when it was kept (of a link: of the link itself).
    len: u64,
}

impl Backup {
    /// Still the file that was kept: the same size, and not changed into anything else.
    fn is_whole(&self) -> bool {
        std::fs::symlink_metadata(&self.path).is_ok_and(|m| m.len() == self.len)
    }
}

/// Keep the file at `path` as a backup in `state`, named `old.<random>-<size>.<its name>` so
/// that a later run knows where it goes back and can tell the whole file from anything else
/// ([`state::backup_of`]). A hard link keeps the frame at its name throughout (the rename of
/// the new frame then replaces it atomically); where links are not possible, the file is
/// moved. Where neither is (an immutable file), nothing is left in `state`: the error ends the
/// run at this frame, as a full disk would.
fn keep_backup(frame: i64, path: &Path, state: &Path) -> std::io::Result<Backup> {
    let len = std::fs::symlink_metadata(path)?.len();
    let mut suffix = OsString::from(format!("-{len}."));
    suffix.push(path.file_name().unwrap_or_default());
    let mut builder = tempfile::Builder::new();
    builder.prefix(OLD_PREFIX).suffix(&suffix);
    let refused = || std::io::Error::from_raw_os_error(libc::EPERM);
    let linked = builder.make_in(state, |b| {
        if injected_eperm(frame) {
            return Err(refused());
        }
        std::fs::hard_link(path, b)
    });
    let made = match linked {
        Ok(made) => made,
        Err(_) => builder.make_in(state, |b| {
            // Claim the random name exclusively, then move the file over the claim; a claim
            // the file could not be moved over is removed, never left to pass for a backup.
            std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(b)?;
            let moved = if injected_eperm(frame) {
                Err(refused())
            } else {
                std::fs::rename(path, b)
            };
            if moved.is_err() {
                let _ = std::fs::remove_file(b);
            }
            moved
        })?,
    };
    let path = made
        .into_temp_path()
        .keep()
        .map_err(|e| std::io::Error::other(e.error))?;
    Ok(Backup { path, len })
}

/// A backup whose frame name is missing goes back if it is whole; one whose frame is in place
/// is dropped.
fn restore_or_drop(backup: &Backup, path: &Path) {
    if std::fs::symlink_metadata(path).is_err() && backup.is_whole() {
        let _ = std::fs::rename(&backup.path, path);
    } else {
        let _ = std::fs::remove_file(&backup.path);
    }
}

impl Drop for Committer {
    fn drop(&mut self) {
        self.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut n: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        n.sort();
        n
    }

    #[test]
    fn commit_replace_and_roll_back() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a1.png");
        let b = dir.path().join("a2.png");
        std::fs::write(&a, b"old a").unwrap();
        let mut c = Committer::default();
        c.commit_bytes(1, &a, b"new a").unwrap();
        c.commit_bytes(2, &b, b"new b").unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"new a");
        c.roll_back_from(1);
        assert_eq!(std::fs::read(&a).unwrap(), b"old a");
        assert!(!b.exists());
        c.finish();
        assert_eq!(
            names(dir.path()),
            ["a1.png"],
            "no temporary or backup is left"
        );
    }

    #[test]
    fn finish_drops_backups_keeps_frames() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a1.png");
        std::fs::write(&a, b"old").unwrap();
        let mut c = Committer::default();
        c.commit_bytes(1, &a, b"new").unwrap();
        c.commit_bytes(1, &a, b"newer").unwrap();
        c.finish();
        assert_eq!(std::fs::read(&a).unwrap(), b"newer");
        assert_eq!(names(dir.path()), ["a1.png"]);
    }

    #[test]
    fn a_link_at_the_frame_name_is_replaced_never_written_through() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim");
        std::fs::write(&victim, b"precious").unwrap();
        let a = dir.path().join("a1.png");
        std::os::unix::fs::symlink(&victim, &a).unwrap();
        let mut c = Committer::default();
        c.commit_bytes(1, &a, b"frame").unwrap();
        assert!(std::fs::symlink_metadata(&a).unwrap().file_type().is_file());
        assert_eq!(std::fs::read(&a).unwrap(), b"frame");
        // Rolled back, the link is back as it was.
        c.roll_back_from(1);
        assert_eq!(std::fs::read_link(&a).unwrap(), victim);
        assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
    }

    #[test]
    fn a_directory_at_the_frame_name_is_refused_and_left_alone() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("isdir.png");
        std::fs::create_dir(&a).unwrap();
        std::fs::write(a.join("keep"), b"").unwrap();
        let mut c = Committer::default();
        let e = c.commit_bytes(1, &a, b"frame").unwrap_err();
        assert_eq!(e.source.raw_os_error(), Some(libc::EISDIR));
        assert!(e.to_string().contains("isdir.png"), "{e}");
        assert!(check_destinations([(1, a.as_path())]).is_err());
        c.finish();
        assert_eq!(names(dir.path()), ["isdir.png"]);
        assert_eq!(names(&a), ["keep"]);
    }

    #[test]
    fn new_files_get_the_mode_stock_gives_them() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a1.png");
        Committer::default().commit_bytes(1, &a, b"x").unwrap();
        // Read, not set: other tests create files at the same time.
        let status = std::fs::read_to_string("/proc/self/status").unwrap();
        let umask = status
            .lines()
            .find_map(|l| l.strip_prefix("Umask:"))
            .map(|m| u32::from_str_radix(m.trim(), 8).unwrap())
            .unwrap();
        let mode = std::fs::metadata(&a).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o666 & !umask);
    }
}
