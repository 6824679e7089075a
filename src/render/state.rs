//! The state directory `.pipov/` beside the frames: the one place in the user's output directory
//! where pipov keeps anything of its own during a run. It holds the run's lock (`lock`, held
//! with `flock`, naming the process id, host and start time), the temporaries of frames being
//! written (`new.*`), the files that frames replaced (`old.<random>-<size>.<frame name>`), the
//! run's manifest and kept task results (`render::manifest`) and an unreadable manifest moved
//! aside (`unread.<random>.manifest.json`), all on the frames' file system so that renames stay
//! atomic. A run that holds the lock first cleans up what a killed run left, and removes the
//! directory at its end when it is empty; the files of a run that is still alive are never
//! touched. It prints nothing: notes go back to the caller.

use std::ffi::{OsStr, OsString};
use std::io::Write;
use std::os::unix::ffi::{OsStrExt, OsStringExt};
use std::path::{Path, PathBuf};

use super::{CommitError, StateError};
use crate::render::event::RenderEvent;
use crate::render::job::Job;
use crate::run::dirfd::{DirFd, Kind};
use crate::run::owner::{Owner, start_time};
use crate::run::scratch::clean_dead_scratch;

/// The state directory's name, in the frames' directory.
pub const STATE_DIR: &str = ".pipov";
const LOCK: &str = "lock";
/// Temporaries of frames being written.
pub(super) const NEW_PREFIX: &str = "new.";
/// Files that frames replaced: `old.<random>-<their size>.<the frame's file name>`.
pub(super) const OLD_PREFIX: &str = "old.";
/// A manifest that could not be read, moved aside so that the run could write its own.
pub(super) const UNREAD_PREFIX: &str = "unread.";

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> StateError + '_ {
    move |source| StateError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The frames' directory and its state directory (created, mode 0700, if missing), held open so
/// that every name used in them later resolves in the directories checked here. A state
/// directory that is a link, not a directory, or another user's is refused.
pub fn open_dirs(frames_dir: &Path) -> Result<(DirFd, DirFd), StateError> {
    let missing = |source| StateError::FramesDir {
        dir: frames_dir.to_path_buf(),
        source,
    };
    let frames = DirFd::open_following(frames_dir).map_err(missing)?;
    // A missing or read-only output directory: said in the user's terms.
    frames.make_dir(STATE_DIR, 0o700).map_err(missing)?;
    let path = frames_dir.join(STATE_DIR);
    let not_ours = || StateError::NotOurs { path: path.clone() };
    let state = match frames.open_sub(STATE_DIR) {
        Ok(s) => s,
        Err(e) if matches!(e.raw_os_error(), Some(libc::ELOOP | libc::ENOTDIR)) => {
            return Err(not_ours());
        }
        Err(e) => return Err(io_err(&path)(e)),
    };
    let (uid, mode) = state.owner_and_mode().map_err(io_err(&path))?;
    // SAFETY: geteuid cannot fail.
    if uid != unsafe { libc::geteuid() } {
        return Err(not_ours());
    }
    // Nobody else may plant anything in it.
    if mode & 0o077 != 0 {
        state.set_mode(0o700).map_err(io_err(&path))?;
    }
    Ok((frames, state))
}

/// This run's hold on the frames of one directory: the open lock file, locked (`flock`, which
/// the kernel releases when the process dies however it dies). Released, and `.pipov/` removed
/// if empty, when dropped.
#[derive(Debug)]
pub struct RunLock {
    frames: DirFd,
    state: DirFd,
    _file: std::fs::File,
}

impl Drop for RunLock {
    fn drop(&mut self) {
        // Removed while still locked, so that no other run can lock the file being removed.
        let _ = self.state.remove_file(LOCK);
        // Fails, as it should, while anything is left in it.
        let _ = self.frames.remove_dir(STATE_DIR);
    }
}

/// What [`lock`] cleaned up after earlier runs, for a note to the user.
#[derive(Debug, Default, PartialEq, Eq)]
pub struct Cleaned {
    /// The lock of a run that is gone, taken over.
    pub stale_lock: Option<Owner>,
    /// Frames put back from a killed run's backups (their final name was missing).
    pub restored: Vec<PathBuf>,
    /// Temporaries and backups (whose frame was in place) removed.
    pub removed: usize,
}

/// Take the lock on the frames of `frames_dir` for this run, then clean up what a killed run
/// left in its state directory. Refused while another run holds it.
pub fn lock(frames_dir: &Path) -> Result<(RunLock, Cleaned), StateError> {
    use std::io::{Read, Seek};
    use std::os::unix::io::AsRawFd;
    let (frames, state) = open_dirs(frames_dir)?;
    let lock_path = state.join(LOCK);
    let err = io_err(&lock_path);
    let locked_by = |holder: Option<Owner>| match holder {
        Some(h) => StateError::Locked {
            dir: frames_dir.to_path_buf(),
            pid: h.pid,
            host: h.host,
            lock: lock_path.clone(),
        },
        None => StateError::BadLock {
            lock: lock_path.clone(),
        },
    };
    // A few rounds: the holder may remove the file between our open and our flock.
    for _ in 0..20 {
        let mut file = (state.open_rw(LOCK, 0o600)).map_err(|e| io_err(&lock_path)(e))?;
        let mut text = String::new();
        // SAFETY: flock on a descriptor this function owns.
        if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } != 0 {
            let e = std::io::Error::last_os_error();
            if e.raw_os_error() == Some(libc::EWOULDBLOCK) {
                return Err(locked_by(read_holder(&lock_path)));
            }
            // No flock on this file system: judge by the process the lock names.
            let _ = file.read_to_string(&mut text);
            if Owner::parse(&text).is_some_and(|h| !h.is_gone()) {
                return Err(locked_by(Owner::parse(&text)));
            }
        } else {
            if !state.is_same_file(LOCK, &file) {
                continue;
            }
            let _ = file.read_to_string(&mut text);
        }
        let mut cleaned = Cleaned {
            stale_lock: Owner::parse(&text),
            ..Cleaned::default()
        };
        file.set_len(0)
            .and_then(|_| file.rewind())
            .and_then(|_| file.write_all(Owner::current().line().as_bytes()))
            .map_err(|e| io_err(&lock_path)(e))?;
        clean_state_dir(&state, &frames, &mut cleaned);
        clean_earlier_versions(&frames, &mut cleaned);
        let held = RunLock {
            frames,
            state,
            _file: file,
        };
        return Ok((held, cleaned));
    }
    Err(err(std::io::Error::other("the lock file keeps changing")))
}

/// Who holds a lock: its holder writes its line just after it locks, so wait for it a moment.
fn read_holder(lock: &Path) -> Option<Owner> {
    for _ in 0..50 {
        if let Some(h) = std::fs::read_to_string(lock)
            .ok()
            .as_deref()
            .and_then(Owner::parse)
        {
            return Some(h);
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    None
}

/// Put a backup back where its frame is missing (a frame present is whole and newer, since
/// frames are put in place by rename) if it is the whole file that was kept: the size its name
/// records (a backup named without one must not be empty), never a link's target. Anything
/// else is deleted.
fn restore_or_remove(
    (dir, backup): (&DirFd, &OsStr),
    len: Option<u64>,
    (frames, target): (&DirFd, &OsStr),
    cleaned: &mut Cleaned,
) {
    let whole = match (len, dir.kind(backup), dir.len(backup)) {
        (Some(len), Ok(Some(_)), Ok(Some(l))) => l == len,
        (None, Ok(Some(Kind::Link)), _) => true,
        (None, Ok(Some(_)), Ok(Some(l))) => l > 0,
        _ => false,
    };
    if whole && frames.kind(target).is_ok_and(|k| k.is_none()) {
        if dir.rename(backup, frames, target).is_ok() {
            cleaned.restored.push(frames.join(target));
        }
    } else if dir.remove_file(backup).is_ok() {
        cleaned.removed += 1;
    }
}

/// Earlier versions of pipov kept temporaries and backups beside the frames, as
/// `.<frame name>.<pid>.new.pipov-tmp` and `.<frame name>.<pid>.old.pipov-tmp`: clean those of
/// processes that are gone the same way.
fn clean_earlier_versions(frames: &DirFd, cleaned: &mut Cleaned) {
    let Ok(entries) = frames.raw_entries() else {
        return;
    };
    for name in entries {
        let Some(rest) = name
            .as_bytes()
            .strip_prefix(b".")
            .and_then(|r| r.strip_suffix(b".pipov-tmp"))
        else {
            continue;
        };
        let (rest, old) = if let Some(r) = rest.strip_suffix(b".old") {
            (r, true)
        } else if let Some(r) = rest.strip_suffix(b".new") {
            (r, false)
        } else {
            continue;
        };
        let Some(dot) = rest.iter().rposition(|&b| b == b'.') else {
            continue;
        };
        let pid = std::str::from_utf8(&rest[dot + 1..])
            .ok()
            .and_then(|p| p.parse::<u32>().ok());
        if pid.is_none_or(|p| start_time(p).is_some()) || dot == 0 {
            continue;
        }
        let frame = OsStr::from_bytes(&rest[..dot]);
        if old {
            restore_or_remove((frames, &name), None, (frames, frame), cleaned);
        } else if frames.remove_file(&name).is_ok() {
            cleaned.removed += 1;
        }
    }
}

/// The frame name a backup stands for, and the size it was kept with:
/// `old.<random>-<size>.<name>` -> (`<name>`, Some(size)); `old.<random>.<name>` (as earlier
/// versions named them) -> (`<name>`, None).
pub(super) fn backup_of(file_name: &OsStr) -> Option<(OsString, Option<u64>)> {
    let rest = file_name.as_bytes().strip_prefix(OLD_PREFIX.as_bytes())?;
    let dot = rest.iter().position(|&b| b == b'.')?;
    let (random, name) = (&rest[..dot], &rest[dot + 1..]);
    let len = match random.iter().position(|&b| b == b'-') {
        Some(dash) => Some(
            std::str::from_utf8(&random[dash + 1..])
                .ok()?
                .parse()
                .ok()?,
        ),
        None => None,
    };
    (!name.is_empty() && !name.contains(&b'/')).then(|| (OsString::from_vec(name.to_vec()), len))
}

/// With the lock held, whatever else is in the state directory belongs to runs that are gone:
/// backups go back where their frame is missing, temporaries and manifests moved aside are
/// deleted (the manifest and the kept task results are the resume's to judge).
fn clean_state_dir(state: &DirFd, frames: &DirFd, cleaned: &mut Cleaned) {
    let Ok(entries) = state.raw_entries() else {
        return;
    };
    for name in entries {
        let bytes = name.as_bytes();
        if let Some((target, len)) = backup_of(&name) {
            restore_or_remove((state, &name), len, (frames, &target), cleaned);
        } else if (bytes.starts_with(NEW_PREFIX.as_bytes()) || bytes.starts_with(b"lock."))
            && state.remove_file(&name).is_ok()
        {
            cleaned.removed += 1;
        } else if bytes.starts_with(UNREAD_PREFIX.as_bytes())
            || (bytes == TASKS.as_bytes() && !state.kind(&name).is_ok_and(|k| k == Some(Kind::Dir)))
        {
            // What was at the manifest's name, a directory too, or a link planted at the task
            // cache's name: removed, never followed.
            cleaned.removed += usize::from(state.remove_all(&name).is_ok());
        }
    }
}

/// At the start of a render: clean up after killed runs, and lock the directories the frames go
/// to. Notes for the user go out as [`RenderEvent::Note`].
pub(super) fn begin_run(
    job: &Job,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<Vec<RunLock>, StateError> {
    let buffers = clean_dead_scratch(&std::env::temp_dir());
    if buffers > 0 {
        on_event(RenderEvent::Note {
            text: &format!("removed {buffers} scratch file(s) that killed pipov runs left"),
        });
    }
    let mut dirs: Vec<PathBuf> = job
        .frame_keys()
        .into_iter()
        .filter_map(|f| Some(job.final_path(f)?.parent()?.to_path_buf()))
        .collect();
    dirs.sort();
    dirs.dedup();
    let mut locks = Vec::new();
    for dir in dirs {
        let (held, cleaned) = lock(&dir)?;
        locks.push(held);
        if let Some(h) = &cleaned.stale_lock {
            on_event(RenderEvent::Note {
                text: &format!(
                    "took over the lock in {} of pipov process {} on {}, which is gone",
                    dir.join(STATE_DIR).display(),
                    h.pid,
                    h.host
                ),
            });
        }
        if !cleaned.restored.is_empty() {
            let names: Vec<String> = cleaned
                .restored
                .iter()
                .map(|p| p.display().to_string())
                .collect();
            on_event(RenderEvent::Note {
                text: &format!(
                    "put back {} frame(s) that a killed run had moved aside: {}",
                    names.len(),
                    names.join(", ")
                ),
            });
        }
        if cleaned.removed > 0 {
            on_event(RenderEvent::Note {
                text: &format!(
                    "removed {} file(s) that earlier runs left in {}",
                    cleaned.removed,
                    dir.join(STATE_DIR).display()
                ),
            });
        }
    }
    Ok(locks)
}

/// Before rendering: can every frame of `frames` (of a still: the image) be put at its name?
pub(super) fn check_destinations(job: &Job, frames: &[i64]) -> Result<(), CommitError> {
    let keys: Vec<Option<i64>> = if job.frames.is_empty() {
        vec![None]
    } else {
        frames.iter().map(|&f| Some(f)).collect()
    };
    let paths: Vec<(i64, PathBuf)> = keys
        .into_iter()
        .filter_map(|f| Some((f.unwrap_or(i64::MIN), job.final_path(f)?)))
        .collect();
    super::destination::check_destinations(paths.iter().map(|(f, p)| (*f, p.as_path())))
}

/// In the state directory: the kept results of an interrupted run's tasks.
pub const TASKS: &str = "tasks";

#[cfg(test)]
mod tests {
    use super::*;

    use crate::run::owner::dead_pid;

    #[test]
    fn backup_names_give_their_frame() {
        assert_eq!(
            backup_of(OsStr::new("old.Ab12xY-5120.demo01.png")),
            Some((OsString::from("demo01.png"), Some(5120)))
        );
        assert_eq!(
            backup_of(OsStr::new("old.Ab12xY.demo-01.png")),
            Some((OsString::from("demo-01.png"), None))
        );
        assert_eq!(backup_of(OsStr::new("old.Ab12xY-x.demo01.png")), None);
        assert_eq!(backup_of(OsStr::new("old.Ab12xY.")), None);
        assert_eq!(backup_of(OsStr::new("new.Ab12xY")), None);
    }

    #[test]
    fn a_second_run_is_refused_and_the_lock_goes_at_the_end() {
        let d = tempfile::tempdir().unwrap();
        let (held, _) = lock(d.path()).unwrap();
        match lock(d.path()) {
            Err(StateError::Locked { pid, host, .. }) => {
                assert_eq!(pid, std::process::id());
                assert_eq!(host, crate::run::owner::host_name());
            }
            other => panic!("{other:?}"),
        }
        drop(held);
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 0);
    }

    #[test]
    fn a_killed_runs_files_are_cleaned_and_its_lock_taken_over() {
        let d = tempfile::tempdir().unwrap();
        let state = d.path().join(STATE_DIR);
        drop(open_dirs(d.path()).unwrap());
        let gone = Owner {
            pid: dead_pid(),
            ..Owner::current()
        };
        std::fs::write(state.join(LOCK), gone.line()).unwrap();
        // A frame whose final name is missing (killed between two renames): put back.
        std::fs::write(state.join("old.aaaaaa-5.x1.png"), b"old 1").unwrap();
        // One that is not the whole file that was kept (a claim never filled, a part): never
        // put back, however its frame's name stands.
        std::fs::write(state.join("old.dddddd-5120.x3.png"), b"").unwrap();
        std::fs::write(state.join("old.eeeeee-5120.x4.png"), b"part").unwrap();
        std::fs::write(state.join("old.ffffff.x5.png"), b"").unwrap();
        // A frame replaced by a whole newer one: its backup goes.
        std::fs::write(state.join("old.bbbbbb.x2.png"), b"old 2").unwrap();
        std::fs::write(d.path().join("x2.png"), b"new 2").unwrap();
        std::fs::write(state.join("new.cccccc"), b"half a frame").unwrap();
        // Unreadable manifests a failed run moved aside, a file and a directory.
        std::fs::write(state.join("unread.dddddddd.manifest.json"), b"{}").unwrap();
        std::fs::create_dir_all(state.join("unread.eeeeeeee.manifest.json/x")).unwrap();
        let (held, cleaned) = lock(d.path()).unwrap();
        assert_eq!(cleaned.stale_lock, Some(gone));
        assert_eq!(cleaned.restored, vec![d.path().join("x1.png")]);
        assert_eq!(cleaned.removed, 7);
        assert_eq!(std::fs::read(d.path().join("x1.png")).unwrap(), b"old 1");
        for gone in ["x3.png", "x4.png", "x5.png"] {
            assert!(!d.path().join(gone).exists(), "{gone}");
        }
        assert_eq!(std::fs::read(d.path().join("x2.png")).unwrap(), b"new 2");
        drop(held);
        assert!(!d.path().join(STATE_DIR).exists());
    }

    #[test]
    fn an_earlier_versions_leftovers_are_cleaned() {
        let d = tempfile::tempdir().unwrap();
        let gone = dead_pid();
        let p = |name: &str| d.path().join(name);
        std::fs::write(p(&format!(".x1.png.{gone}.old.pipov-tmp")), b"old 1").unwrap();
        std::fs::write(p(&format!(".x2.png.{gone}.old.pipov-tmp")), b"old 2").unwrap();
        std::fs::write(p("x2.png"), b"new 2").unwrap();
        std::fs::write(p(&format!(".x3.png.{gone}.new.pipov-tmp")), b"half").unwrap();
        // A live process's are left alone.
        let me = std::process::id();
        std::fs::write(p(&format!(".x4.png.{me}.old.pipov-tmp")), b"old 4").unwrap();
        let (held, cleaned) = lock(d.path()).unwrap();
        drop(held);
        assert_eq!(cleaned.restored, vec![p("x1.png")]);
        assert_eq!(cleaned.removed, 2);
        let mut names: Vec<String> = std::fs::read_dir(d.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(
            names,
            [
                format!(".x4.png.{me}.old.pipov-tmp"),
                "x1.png".into(),
                "x2.png".into()
            ]
        );
        assert_eq!(std::fs::read(p("x1.png")).unwrap(), b"old 1");
    }

    #[test]
    fn a_live_runs_files_are_never_touched() {
        let d = tempfile::tempdir().unwrap();
        let state = d.path().join(STATE_DIR);
        drop(open_dirs(d.path()).unwrap());
        // A run holds the lock: its backups stand.
        let (_held, _) = lock(d.path()).unwrap();
        std::fs::write(state.join("old.aaaaaa.x1.png"), b"old 1").unwrap();
        assert!(matches!(lock(d.path()), Err(StateError::Locked { .. })));
        assert!(state.join("old.aaaaaa.x1.png").exists());
        assert!(!d.path().join("x1.png").exists());
    }

    #[test]
    fn a_linked_state_directory_is_refused() {
        let d = tempfile::tempdir().unwrap();
        let elsewhere = tempfile::tempdir().unwrap();
        std::os::unix::fs::symlink(elsewhere.path(), d.path().join(STATE_DIR)).unwrap();
        assert!(matches!(lock(d.path()), Err(StateError::NotOurs { .. })));
        assert_eq!(std::fs::read_dir(elsewhere.path()).unwrap().count(), 0);
    }
}
