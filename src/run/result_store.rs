//! A task's result kept on disk: a farm task's in `DIR/results/K/`, a task of an interrupted run
//! in `.pipov/tasks/KEY/` ([`super::cache`]): the images POV-Ray wrote, its streams, and
//! `result.txt` (JSON: its version, the binding, the task as derived, the attempt's seconds,
//! every image's SHA-256), written into a temporary directory renamed into place, so that a
//! result is whole or absent. The binding is the caller's name for what the result belongs to
//! (a farm plan's identity, a job's digest): a result is read back only under the binding it
//! was written with, so that a result of another plan or job is never taken for this one's.
//! Also the heartbeat (`DIR/running/K`) and the failure (`DIR/failed/K`) of a farm task.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::digest::sha256_hex;
use super::dirfd::{DirFd, Kind};
use super::{DEBUG_FILE, WARNING_FILE, WorkOutput, WorkTask, collect};

/// The record in a result directory (a `.txt`, so that it is never taken for an image).
const RECORD: &str = "result.txt";
const STDERR: &str = "stderr.txt";
/// The version of `result.txt`; a record without one is version 1 (which had no binding).
pub const RECORD_VERSION: u32 = 2;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Record {
    version: u32,
    /// What the result belongs to, as the writer named it.
    binding: String,
    /// The task as `pipov task` derived it (pass files under [`super::SCRATCH`]).
    work: WorkTask,
    /// The attempt's wall-clock seconds, which the cost model reads.
    seconds: f64,
    /// The image files, by name, with their SHA-256.
    images: Vec<(String, String)>,
    /// Where it ran.
    host: String,
}

/// Just the version, read first: another version's record need not parse as this one's.
#[derive(Deserialize)]
struct Versioned {
    version: Option<u32>,
}

/// Why a result on disk is not taken.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Unusable {
    /// Written under another binding (another plan's, another job's) or by another version of
    /// pipov: not this one's, whatever its state; the caller decides whether to replace it.
    Foreign { path: PathBuf, why: String },
    /// Not a whole result of this task: unreadable, edited, cut short, another task's.
    Bad(String),
}

impl std::fmt::Display for Unusable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Unusable::Foreign { path, why } => write!(f, "{}: {why}", path.display()),
            Unusable::Bad(why) => write!(f, "{why}"),
        }
    }
}

/// A result read back and checked.
#[derive(Debug)]
pub struct Loaded {
    pub output: WorkOutput,
    pub seconds: f64,
}

/// A farm plan's results.
pub fn results_dir(dir: &Path) -> PathBuf {
    dir.join("results")
}

/// Farm task `id`'s result directory.
pub fn result_dir(dir: &Path, id: usize) -> PathBuf {
    results_dir(dir).join(id.to_string())
}

pub fn has_result(dir: &Path, id: usize) -> bool {
    result_dir(dir, id).join(RECORD).is_file()
}

/// Write task `work`'s result at `target` (`work` as derived, with the scratch directory
/// written as `{scratch}`), bound to `binding`. A whole result of the same task and binding
/// already there stays (running a task twice is harmless); anything else there is replaced.
pub fn write(
    target: &Path,
    work: &WorkTask,
    binding: &str,
    output: &WorkOutput,
    seconds: f64,
) -> Result<(), String> {
    let err = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    let name = (target.file_name().and_then(|n| n.to_str()))
        .ok_or_else(|| format!("{}: not a result's name", target.display()))?;
    let results = target.parent().unwrap_or(Path::new("."));
    let results = sub_dir(results).map_err(|e| err(results, e))?;
    let (tmp_name, tmp) = (results.new_sub(&format!(".new.{}.", work.task.id)))
        .map_err(|e| err(results.path(), e))?;
    let written = fill(&tmp, work, binding, output, seconds).and_then(|()| {
        if results.rename(&tmp_name, &results, name).is_ok() {
            return Ok(());
        }
        // Another run of the same task finished first: its result stays. Anything else
        // there (another plan's, edited, truncated, a planted link) is removed, never
        // followed, and replaced.
        if let Ok(Some(_)) = load(target, work, binding) {
            return Ok(());
        }
        (results.remove_all(name))
            .and_then(|()| results.rename(&tmp_name, &results, name))
            .map_err(|e| err(target, e))
    });
    let _ = results.remove_all(&tmp_name);
    written
}

/// The directory `dir` (a farm's `results/`, `.pipov/tasks/`), created if missing, held open
/// without following a link at it or at its parent (the task directory, made canonical by
/// every farm command, or the state directory the run checked); links above are the user's.
fn sub_dir(dir: &Path) -> std::io::Result<DirFd> {
    let (parent, name) = DirFd::parent_of(dir, 1)?;
    parent.sub(name, 0o755).map_err(|e| {
        if parent.kind(name).is_ok_and(|k| k == Some(Kind::Link)) {
            std::io::Error::other("a link, which pipov never writes through")
        } else {
            e
        }
    })
}

/// The result's files, written into the new directory `tmp`.
fn fill(
    tmp: &DirFd,
    work: &WorkTask,
    binding: &str,
    output: &WorkOutput,
    seconds: f64,
) -> Result<(), String> {
    let put = |name: &str, bytes: &[u8]| {
        (tmp.create_new(name, 0o644))
            .and_then(|mut f| f.write_all(bytes))
            .map_err(|e| format!("{}: {e}", tmp.join(name).display()))
    };
    let mut images = Vec::new();
    for image in &output.images {
        if image.name.contains('/') || image.name.ends_with(".txt") || image.name.starts_with('.') {
            return Err(format!("an image named {:?} cannot be kept", image.name));
        }
        put(&image.name, &image.bytes)?;
        images.push((image.name.clone(), sha256_hex(&image.bytes)));
    }
    put(STDERR, output.stderr.as_bytes())?;
    put(DEBUG_FILE, output.debug.as_bytes())?;
    put(WARNING_FILE, output.warnings.as_bytes())?;
    let record = Record {
        version: RECORD_VERSION,
        binding: binding.to_string(),
        work: work.clone(),
        seconds,
        images,
        host: super::owner::Owner::current().host,
    };
    let text = serde_json::to_string_pretty(&record).expect("records serialise");
    put(RECORD, text.as_bytes())
}

/// Task `work`'s result under `binding` if there is one: Ok(None) if absent;
/// [`Unusable::Foreign`] if it was written under another binding or by another version;
/// [`Unusable::Bad`] naming what is wrong if it is not a whole result of this task (another
/// task's, an image changed since, one that does not decode or has the wrong size).
pub fn load(rdir: &Path, work: &WorkTask, binding: &str) -> Result<Option<Loaded>, Unusable> {
    let record = rdir.join(RECORD);
    let bytes = match std::fs::read(&record) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(Unusable::Bad(format!("{}: {e}", record.display()))),
    };
    let bad = |why: String| Unusable::Bad(why);
    let version = (serde_json::from_slice::<Versioned>(&bytes))
        .map_err(|e| bad(format!("{}: {e}", record.display())))?
        .version
        .unwrap_or(1);
    if version != RECORD_VERSION {
        return Err(Unusable::Foreign {
            path: rdir.to_path_buf(),
            why: format!(
                "written by another version of pipov (result version {version}, not \
                 {RECORD_VERSION})"
            ),
        });
    }
    let r: Record =
        serde_json::from_slice(&bytes).map_err(|e| bad(format!("{}: {e}", record.display())))?;
    if r.binding != binding {
        return Err(Unusable::Foreign {
            path: rdir.to_path_buf(),
            why: "the result of another plan or job".into(),
        });
    }
    check(rdir, &r, work).map_err(bad).map(Some)
}

/// The result in `rdir`, whose record `r` is under the right binding, checked against `work`.
fn check(rdir: &Path, r: &Record, work: &WorkTask) -> Result<Loaded, String> {
    let record = rdir.join(RECORD);
    // Only plain files: a link would have the images read from wherever it points.
    for entry in std::fs::read_dir(rdir).map_err(|e| format!("{}: {e}", rdir.display()))? {
        let entry = entry.map_err(|e| format!("{}: {e}", rdir.display()))?;
        if !entry.file_type().is_ok_and(|t| t.is_file()) {
            return Err(format!("{}: not a plain file", entry.path().display()));
        }
    }
    if r.work != *work {
        return Err(format!("{} is the result of another task", rdir.display()));
    }
    if !(r.seconds.is_finite() && r.seconds >= 0.0) {
        return Err(format!("{}: bad seconds {}", record.display(), r.seconds));
    }
    let (mut output, checked) = collect(rdir, &work.expect, true);
    checked.map_err(|why| format!("{}: {why}", rdir.display()))?;
    let mut names: Vec<&str> = output.images.iter().map(|i| i.name.as_str()).collect();
    names.sort();
    let mut listed: Vec<&str> = r.images.iter().map(|(n, _)| n.as_str()).collect();
    listed.sort();
    if names != listed {
        return Err(format!(
            "{}: images {names:?}, the record lists {listed:?}",
            rdir.display()
        ));
    }
    for image in &output.images {
        let recorded = r
            .images
            .iter()
            .find(|(n, _)| *n == image.name)
            .map(|x| &x.1);
        if recorded != Some(&sha256_hex(&image.bytes)) {
            return Err(format!(
                "{}: changed since the task wrote it (SHA-256)",
                rdir.join(&image.name).display()
            ));
        }
    }
    // The order the task handed them back in (as an attempt does).
    output.images.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(Loaded {
        output,
        seconds: r.seconds,
    })
}

/// A running task's heartbeat file: refreshed while it runs, removed when it ends.
pub fn heartbeat_path(dir: &Path, id: usize) -> PathBuf {
    dir.join(RUNNING).join(id.to_string())
}

/// A failed task's message.
pub fn failure_path(dir: &Path, id: usize) -> PathBuf {
    dir.join(FAILED).join(id.to_string())
}

/// The failures' directory in a task directory.
pub const FAILED: &str = "failed";

/// Write `bytes` as `name` in the subdirectory `sub` of the task directory `dir` (`failed/`,
/// `running/`), created if missing: whole or not at all, never through a link.
pub fn put_in(dir: &Path, sub: &str, name: &str, bytes: &[u8]) -> std::io::Result<()> {
    sub_dir(&dir.join(sub))?.write_replace(name, bytes)
}

/// Remove `name` from the subdirectory `sub` of the task directory `dir`, never through a
/// link.
pub fn remove_in(dir: &Path, sub: &str, name: &str) -> std::io::Result<()> {
    DirFd::open_following(dir)?.open_sub(sub)?.remove_file(name)
}

/// Touch the heartbeat every few seconds until the returned guard is dropped.
pub fn heartbeat(dir: &Path, id: usize) -> Heartbeat {
    let running = DirFd::open_following(dir).and_then(|d| d.sub(RUNNING, 0o755));
    let (stop, stopped) = std::sync::mpsc::channel::<()>();
    let line = format!(
        "{} {}\n",
        super::owner::Owner::current().host,
        std::process::id()
    );
    let name = id.to_string();
    // Without its directory (a link there, a read-only task directory) the task runs
    // without a heartbeat: `pipov status` then counts it as not running.
    let thread = running.ok().map(|running| {
        std::thread::spawn(move || {
            loop {
                let _ = running.write_replace(&name, line.as_bytes());
                match stopped.recv_timeout(HEARTBEAT) {
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => continue,
                    _ => break,
                }
            }
            let _ = running.remove_file(&name);
        })
    });
    Heartbeat {
        stop: Some(stop),
        thread,
    }
}

/// How often a running task refreshes its heartbeat; `pipov status` counts a task whose
/// heartbeat is older than three of these as no longer running.
pub const HEARTBEAT: std::time::Duration = std::time::Duration::from_secs(5);

/// The heartbeats' directory in a task directory.
const RUNNING: &str = "running";

pub struct Heartbeat {
    stop: Option<std::sync::mpsc::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Drop for Heartbeat {
    fn drop(&mut self) {
        // The thread removes the heartbeat as it ends.
        drop(self.stop.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::Task;
    use crate::run::{Expect, ImageFile};

    fn write_in(
        dir: &Path,
        work: &WorkTask,
        output: &WorkOutput,
        seconds: f64,
    ) -> Result<(), String> {
        write(
            &result_dir(dir, work.task.id),
            work,
            "plan A",
            output,
            seconds,
        )
    }

    fn load_in(dir: &Path, work: &WorkTask) -> Result<Option<Loaded>, String> {
        load(&result_dir(dir, work.task.id), work, "plan A").map_err(|u| u.to_string())
    }

    fn work(id: usize) -> WorkTask {
        WorkTask {
            task: Task {
                id,
                frames: None,
                window: None,
                weight: 1,
            },
            pass_args: vec!["{scratch}/a.pov".into()],
            expect: Expect::OneImage,
            idle: false,
        }
    }

    fn output() -> WorkOutput {
        WorkOutput {
            images: vec![ImageFile {
                name: "p.png".into(),
                frame: None,
                bytes: b"not checked for OneImage".to_vec(),
            }],
            debug: "d".into(),
            warnings: String::new(),
            stderr: "s".into(),
        }
    }

    #[test]
    fn a_result_is_read_back_as_written_and_refused_when_changed() {
        let d = tempfile::tempdir().unwrap();
        let out = output();
        assert!(load_in(d.path(), &work(3)).unwrap().is_none());
        write_in(d.path(), &work(3), &out, 1.5).unwrap();
        let back = load_in(d.path(), &work(3)).unwrap().unwrap();
        assert_eq!(back.output, out);
        assert_eq!(back.seconds, 1.5);
        // Written twice: the first stays.
        write_in(d.path(), &work(3), &out, 9.0).unwrap();
        assert_eq!(load_in(d.path(), &work(3)).unwrap().unwrap().seconds, 1.5);
        // A result that is not whole is replaced.
        std::fs::write(d.path().join("results/3/p.png"), b"cut").unwrap();
        write_in(d.path(), &work(3), &out, 2.5).unwrap();
        assert_eq!(load_in(d.path(), &work(3)).unwrap().unwrap().seconds, 2.5);
        // Another task's derivation does not take it.
        let mut other = work(3);
        other.pass_args.push("+W2".into());
        assert!(
            load_in(d.path(), &other)
                .unwrap_err()
                .contains("another task")
        );
        std::fs::write(d.path().join("results/3/p.png"), b"edited").unwrap();
        std::os::unix::fs::symlink("/etc/hostname", d.path().join("results/3/q.png")).unwrap();
        assert!(
            load_in(d.path(), &work(3))
                .unwrap_err()
                .contains("not a plain file")
        );
        std::fs::remove_file(d.path().join("results/3/q.png")).unwrap();
        assert!(
            load_in(d.path(), &work(3))
                .unwrap_err()
                .contains("changed since")
        );
    }

    #[test]
    fn a_result_is_read_back_only_under_its_binding_and_version() {
        let d = tempfile::tempdir().unwrap();
        let target = result_dir(d.path(), 3);
        write(&target, &work(3), "plan A", &output(), 1.5).unwrap();
        let foreign = load(&target, &work(3), "plan B").unwrap_err();
        assert!(
            matches!(&foreign, Unusable::Foreign { path, .. } if *path == target),
            "{foreign:?}"
        );
        assert!(foreign.to_string().contains("another plan"), "{foreign}");
        // Written under B over A's: replaced, and then B's.
        write(&target, &work(3), "plan B", &output(), 2.5).unwrap();
        assert_eq!(
            load(&target, &work(3), "plan B").unwrap().unwrap().seconds,
            2.5
        );
        assert!(load(&target, &work(3), "plan A").is_err());
        // A record of the version before (no version, no binding) is another version's.
        let record = target.join(RECORD);
        let mut old: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&record).unwrap()).unwrap();
        let o = old.as_object_mut().unwrap();
        o.remove("version");
        o.remove("binding");
        std::fs::write(&record, old.to_string()).unwrap();
        let why = load(&target, &work(3), "plan B").unwrap_err();
        assert!(matches!(why, Unusable::Foreign { .. }), "{why:?}");
        assert!(why.to_string().contains("result version 1"), "{why}");
        // A record that is not JSON is bad, not foreign.
        std::fs::write(&record, b"{").unwrap();
        let why = load(&target, &work(3), "plan B").unwrap_err();
        assert!(matches!(why, Unusable::Bad(_)), "{why:?}");
    }
}
