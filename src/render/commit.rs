//! Putting finished frames under their final names without ever leaving a half-written file
//! there: write to a temporary in the state directory `.pipov/` beside the frames (same file
//! system), then rename it over the final name. A file the frame replaces is kept as a backup
//! until the run ends, so that a failed run can put it back (stock POV-Ray leaves the frames at
//! and after a failing frame untouched, and so must pipov).
//!
//! Nothing here opens a path that someone else could have planted: the frames' directory and
//! its state directory are opened once and every name is resolved in them (`openat`,
//! `renameat`, `linkat`), so a state directory swapped for a link later is never written
//! through; temporaries and backups get unpredictable names, created exclusively (`O_EXCL`,
//! which never follows a link), and a final name is only ever replaced by rename, which
//! replaces a link instead of writing through it, as stock does. A directory at a final name is
//! refused, never moved.

use std::collections::BTreeMap;
use std::ffi::{OsStr, OsString};
use std::io::Write;
use std::path::{Path, PathBuf};

use super::CommitError;
use super::state::{self, NEW_PREFIX, OLD_PREFIX, STATE_DIR};
use crate::run::dirfd::{DirFd, Kind, random_suffix};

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
    written: BTreeMap<i64, Written>,
    /// The frames' directories written to, each held open with its state directory (removed
    /// at the end when empty).
    places: Vec<(PathBuf, Place)>,
}

/// A frames' directory and its state directory, held open: every name below resolves in
/// the directories checked when they were opened, whatever is renamed or planted later.
#[derive(Debug)]
struct Place {
    frames: DirFd,
    state: DirFd,
}

#[derive(Debug)]
struct Written {
    path: PathBuf,
    /// Where the frame is: the place's index and its name there (None when dry).
    at: Option<(usize, OsString)>,
    /// The file it replaced, kept in the place's state directory.
    backup: Option<Backup>,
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
            let written = Written {
                path: path.to_path_buf(),
                at: None,
                backup: None,
            };
            self.written.insert(frame, written);
            return Ok(());
        }
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let name = path
            .file_name()
            .ok_or_else(|| err(std::io::Error::from_raw_os_error(libc::EISDIR)))?
            .to_os_string();
        let i = self.place(dir).map_err(err)?;
        let state = &self.places[i].1.state;
        // Created exclusively under a random name (O_EXCL: never through a planted link), with
        // the mode a new file of stock's gets (0666 less the umask), and removed if anything
        // fails.
        let (tmp, mut file) = loop {
            let tmp = format!("{NEW_PREFIX}{}", random_suffix());
            match state.create_new(&tmp, 0o666) {
                Ok(f) => break (tmp, f),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(err(e)),
            }
        };
        let written = if injected_enospc(frame) {
            Err(std::io::Error::from_raw_os_error(libc::ENOSPC))
        } else {
            file.write_all(bytes).and_then(|_| file.sync_all())
        };
        let placed = written.and_then(|()| self.put_in_place(frame, path, i, name, &tmp));
        if placed.is_err() {
            let _ = self.places[i].1.state.remove_file(&tmp);
        }
        placed.map_err(err)
    }

    /// The frames' directory `dir` and its state directory, opened once per run.
    fn place(&mut self, dir: &Path) -> std::io::Result<usize> {
        if let Some(i) = self.places.iter().position(|(p, _)| p == dir) {
            return Ok(i);
        }
        let (frames, state) =
            state::open_dirs(dir).map_err(|e| std::io::Error::other(e.to_string()))?;
        self.places
            .push((dir.to_path_buf(), Place { frames, state }));
        Ok(self.places.len() - 1)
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

    /// Rename the temporary `tmp` over frame `frame`'s name, keeping what was there.
    fn put_in_place(
        &mut self,
        frame: i64,
        path: &Path,
        i: usize,
        name: OsString,
        tmp: &str,
    ) -> std::io::Result<()> {
        let place = &self.places[i].1;
        let existing = match place.frames.kind(&name)? {
            Some(Kind::Dir) => return Err(std::io::Error::from_raw_os_error(libc::EISDIR)),
            Some(_) => true,
            None => false,
        };
        let backup = if existing && !self.written.contains_key(&frame) {
            Some(keep_backup(frame, place, &name)?)
        } else {
            None
        };
        if let Err(e) = place.state.rename(tmp, &place.frames, &name) {
            if let Some(b) = &backup {
                restore_or_drop(place, b, &name);
            }
            return Err(e);
        }
        // The rename itself reaches the disk too, so that after a power loss the final name
        // holds the new frame or the old one, whole.
        let _ = place.frames.sync();
        let previous = self.written.remove(&frame).and_then(|w| w.backup);
        let written = Written {
            path: path.to_path_buf(),
            at: Some((i, name)),
            backup: backup.or(previous),
        };
        self.written.insert(frame, written);
        Ok(())
    }

    /// Put back what frames `first..` replaced (or remove them where nothing was there before).
    /// Returns the frames put back.
    pub fn roll_back_from(&mut self, first: i64) -> Vec<i64> {
        let doomed: Vec<i64> = self.written.range(first..).map(|(f, _)| *f).collect();
        for &frame in &doomed {
            let Some(Written {
                at: Some((i, name)),
                backup,
                ..
            }) = self.written.remove(&frame)
            else {
                continue;
            };
            let place = &self.places[i].1;
            match backup {
                // Only the whole file goes back; one that is not is dropped, and the final name
                // keeps this run's frame rather than a part of the old one.
                Some(b) if b.is_whole(place) => {
                    let _ = place.state.rename(&b.name, &place.frames, &name);
                }
                Some(b) => {
                    let _ = place.state.remove_file(&b.name);
                }
                None => {
                    let _ = place.frames.remove_file(&name);
                }
            }
        }
        doomed
    }

    /// The run is over: the replaced files are no longer needed.
    pub fn finish(&mut self) {
        for (_, w) in std::mem::take(&mut self.written) {
            if let (Some((i, _)), Some(b)) = (w.at, w.backup) {
                let _ = self.places[i].1.state.remove_file(&b.name);
            }
        }
        for (_, place) in std::mem::take(&mut self.places) {
            // Fails, as it should, while the run's lock is in it.
            let _ = place.frames.remove_dir(STATE_DIR);
        }
    }

    pub fn written(&self) -> impl Iterator<Item = (&i64, &PathBuf)> {
        self.written.iter().map(|(f, w)| (f, &w.path))
    }
}

/// A file a frame replaced, kept in the state directory until the run ends.
#[derive(Debug)]
struct Backup {
    /// Its name in the state directory.
    name: OsString,
    /// Its size when it was kept (of a link: of the link itself).
    len: u64,
}

impl Backup {
    /// Still the file that was kept: the same size, and not changed into anything else.
    fn is_whole(&self, place: &Place) -> bool {
        place
            .state
            .len(&self.name)
            .is_ok_and(|l| l == Some(self.len))
    }
}

/// Keep the file `name` of `place` as a backup in its state directory, named
/// `old.<random>-<size>.<name>` so that a later run knows where it goes back and can tell the
/// whole file from anything else ([`state::backup_of`]). A hard link keeps the frame at its
/// name throughout (the rename of the new frame then replaces it atomically); where links are
/// not possible, the file is moved (to a random name in a directory only this user can
/// write). Where neither is (an immutable file), nothing is left in the state directory: the
/// error ends the run at this frame, as a full disk would.
fn keep_backup(frame: i64, place: &Place, name: &OsStr) -> std::io::Result<Backup> {
    let len = place.frames.len(name)?.unwrap_or(0);
    let mut backup = OsString::from(format!("{OLD_PREFIX}{}-{len}.", random_suffix()));
    backup.push(name);
    let refused = || std::io::Error::from_raw_os_error(libc::EPERM);
    let kept = if injected_eperm(frame) {
        Err(refused())
    } else {
        place.frames.hard_link(name, &place.state, &backup)
    };
    let kept = kept.or_else(|_| {
        if injected_eperm(frame) {
            Err(refused())
        } else {
            place.frames.rename(name, &place.state, &backup)
        }
    });
    kept.map(|()| Backup { name: backup, len })
}

/// A backup whose frame name is missing goes back if it is whole; one whose frame is in place
/// is dropped.
fn restore_or_drop(place: &Place, backup: &Backup, name: &OsStr) {
    if place.frames.kind(name).is_ok_and(|k| k.is_none()) && backup.is_whole(place) {
        let _ = place.state.rename(&backup.name, &place.frames, name);
    } else {
        let _ = place.state.remove_file(&backup.name);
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
    use std::os::unix::fs::PermissionsExt;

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
        assert!(super::super::destination::check_destinations([(1, a.as_path())]).is_err());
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
