//! The results of a run's tasks kept for a later `--resume` (`.pipov/tasks/KEY/`, beside the
//! frames): an interrupted run's reference windows, extents and probes, and the windows of
//! frames it had not committed, are not rendered again. Only what committed frames cannot give
//! back is kept: a task of whole frames is not (its frames are committed at once and the
//! manifest keeps them), and the windows of a frame go once the frame is committed.
//!
//! The results belong to one job: `job` in the cache's directory holds the job's digest (the
//! manifest's record of it: options, mode, POV-Ray and the bytes of every input), and a cache
//! opened for another job, or finding none named, is emptied first. A task's key is the
//! SHA-256 of that digest and of everything else its output depends on: the task as the worker
//! gets it (frames, window, the pass's arguments with the scratch directory written as
//! `{scratch}`, the output expected), POV-Ray's arguments, and the bytes of every file of the
//! pass directories its arguments name (the pass scenes pipov wrote, which include only files
//! of their own directory and the user's). A result is kept only when POV-Ray ended well and
//! its output was whole ([`super::result_store`] checks it again when read).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use super::dirfd::DirFd;
use super::replay::{Requests, replay_into};
use super::result_store::{self, Loaded};
use super::{Event, Executor, Expect, Pool, PoolConfig, PoolOutcome, WorkTask, digest};

/// In a task's arguments: where the scratch directory of the run that derived it is.
pub const SCRATCH: &str = "{scratch}";

/// In the cache's directory: the digest of the job its results belong to.
const JOB: &str = "job";

/// Kept results of windows of frames, by directory, with their frames not yet committed.
type Windows = Arc<Mutex<BTreeMap<PathBuf, BTreeSet<Option<i64>>>>>;

/// An executor that hands back the kept result of every task that has one (as attempt 0) and
/// runs the rest with `inner`, keeping the results committed frames cannot give back.
#[derive(Debug)]
pub struct Cache {
    inner: Arc<dyn Executor>,
    dir: PathBuf,
    /// The job's digest.
    job: String,
    windows: Windows,
}

impl Cache {
    /// The cache in `dir` for the job of digest `job`: what it holds for another job, or for
    /// none named, is removed first.
    pub fn new(inner: Arc<dyn Executor>, dir: PathBuf, job: String) -> Cache {
        let named = DirFd::open_under(&dir, 2).and_then(|d| d.read(JOB));
        if named.ok().as_deref() != Some(job.as_bytes()) {
            clear(&dir);
        }
        Cache {
            inner,
            dir,
            job,
            windows: Arc::default(),
        }
    }

    /// `frame` is committed (None: the still's image): the kept windows whose frames are all
    /// committed go, since a resume keeps those frames by the manifest.
    pub fn committed(&self, frame: Option<i64>) {
        let mut windows = self.windows.lock().unwrap_or_else(|e| e.into_inner());
        windows.retain(|dir, frames| {
            frames.remove(&frame);
            let done = frames.is_empty();
            if done {
                let _ = remove_under(dir, 3);
            }
            !done
        });
    }

    /// Remove every kept result: the run finished.
    pub fn clear(&self) {
        clear(&self.dir);
    }
}

/// What a cache keeps of a task: nothing of whole frames (committed as they come in); of a
/// window of frames, the result until those frames are committed (Some: the frames); of a
/// pass, the result (Some: no frames).
fn kept_for(work: &WorkTask) -> Option<BTreeSet<Option<i64>>> {
    match &work.expect {
        Expect::Frames { .. } if work.task.window.is_none() => None,
        Expect::Frames { files, .. } => Some(files.iter().map(|f| f.frame).collect()),
        _ => Some(BTreeSet::new()),
    }
}

/// Name the job in the cache's directory `dir` before its first result is kept. The cache
/// lies in the state directory: neither is followed if it is a link.
fn bind(dir: &Path, job: &str) -> std::io::Result<()> {
    let (parent, name) = DirFd::parent_of(dir, 1)?;
    let cache = parent.sub(name, 0o700)?;
    if cache.read(JOB).is_ok_and(|j| j == job.as_bytes()) {
        return Ok(());
    }
    cache.write_replace(JOB, job.as_bytes())
}

/// Remove `path` and all in it, following no link at it or at the `levels - 1` directories
/// above it (a link at `path` itself is removed).
fn remove_under(path: &Path, levels: usize) -> std::io::Result<()> {
    let (parent, name) = DirFd::parent_of(path, levels - 1)?;
    parent.remove_all(name)
}

/// `work` with the scratch directory `scratch` written as [`SCRATCH`] in its arguments: the
/// task as a process with another scratch directory derives it.
pub fn scratch_named(work: &WorkTask, scratch: &str) -> WorkTask {
    WorkTask {
        pass_args: (work.pass_args.iter())
            .map(|a| a.replace(scratch, SCRATCH))
            .collect(),
        ..work.clone()
    }
}

/// `work` as a run in another scratch directory would derive it (the id is the run's own).
fn normalized(work: &WorkTask, scratch: &str) -> WorkTask {
    let mut w = scratch_named(work, scratch);
    w.task.id = 0;
    w
}

/// The task's key for the job of digest `job`, or None if a file it reads cannot be read (the
/// task is not kept). `digests` keeps each pass directory's digest for the phase's other tasks.
fn key(
    work: &WorkTask,
    config: &PoolConfig,
    job: &str,
    digests: &mut BTreeMap<PathBuf, Option<String>>,
) -> Option<String> {
    let scratch_dir = &config.scratch;
    let scratch = scratch_dir.to_string_lossy();
    let norm = normalized(work, &scratch);
    let mut text = format!("{job}\n");
    text += &serde_json::to_string(&norm).ok()?;
    text += &serde_json::to_string(&config.worker.user_args).ok()?;
    let mut dirs: Vec<PathBuf> = Vec::new();
    for a in &norm.pass_args {
        let mut rest = a.as_str();
        while let Some(i) = rest.find(SCRATCH) {
            let after = rest[i + SCRATCH.len()..].trim_start_matches('/');
            let first = after.split('/').next().unwrap_or("");
            let first = first.split_whitespace().next().unwrap_or("");
            if !first.is_empty() && !dirs.iter().any(|d| d.ends_with(first)) {
                dirs.push(scratch_dir.join(first));
            }
            rest = &rest[i + SCRATCH.len()..];
        }
    }
    dirs.sort();
    for d in dirs {
        let digest = (digests.entry(d.clone())).or_insert_with(|| dir_digest(&d, scratch_dir));
        text += &format!("\n{}", digest.as_ref()?);
    }
    Some(digest::sha256_hex(text.as_bytes()))
}

/// Every file under the pass directory `d` with its digest (by its path in the scratch
/// directory; absolute paths into the scratch directory written as [`SCRATCH`]), or None if
/// one cannot be read.
fn dir_digest(d: &Path, scratch_dir: &Path) -> Option<String> {
    let scratch = scratch_dir.to_string_lossy();
    let mut text = String::new();
    for file in files_under(d)? {
        let bytes = std::fs::read(&file).ok()?;
        // Absolute paths into the scratch directory differ from run to run.
        let bytes = String::from_utf8_lossy(&bytes).replace(&*scratch, SCRATCH);
        let rel = file.strip_prefix(scratch_dir).ok()?;
        let sha = digest::sha256_hex(bytes.as_bytes());
        text += &format!("\n{}\n{sha}", rel.display());
    }
    Some(text)
}

/// Every file under `path` (itself, if it is one), in the order of their paths.
fn files_under(path: &Path) -> Option<Vec<PathBuf>> {
    let meta = std::fs::symlink_metadata(path).ok()?;
    if !meta.is_dir() {
        return Some(vec![path.to_path_buf()]);
    }
    let mut entries: Vec<PathBuf> = (std::fs::read_dir(path).ok()?)
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()
        .ok()?;
    entries.sort();
    let mut out = Vec::new();
    for e in entries {
        out.extend(files_under(&e)?);
    }
    Some(out)
}

/// A kept result's directory, the task as derived anywhere, and the frames it waits for.
type Key = (PathBuf, WorkTask, BTreeSet<Option<i64>>);

impl Cache {
    /// The kept result in `dir` is for windows of `frames` (none: a pass's, kept to the end).
    fn hold(&self, dir: &Path, frames: &BTreeSet<Option<i64>>) {
        if !frames.is_empty() {
            let mut w = self.windows.lock().unwrap_or_else(|e| e.into_inner());
            w.insert(dir.to_path_buf(), frames.clone());
        }
    }
}

impl Executor for Cache {
    fn start(&self, tasks: Vec<WorkTask>, config: PoolConfig) -> Pool {
        let scratch = config.scratch.to_string_lossy().into_owned();
        let mut digests = BTreeMap::new();
        let keys: BTreeMap<usize, Key> = (tasks.iter())
            .filter_map(|w| {
                let frames = kept_for(w)?;
                let k = key(w, &config, &self.job, &mut digests)?;
                let dir = self.dir.join(k);
                Some((w.task.id, (dir, normalized(w, &scratch), frames)))
            })
            .collect();
        let mut loaded: BTreeMap<usize, Loaded> = BTreeMap::new();
        for (id, (dir, norm, frames)) in &keys {
            if let Ok(Some(l)) = result_store::load(dir, norm, &self.job) {
                loaded.insert(*id, l);
                self.hold(dir, frames);
            }
        }
        let (inner, root, job, windows) = (
            self.inner.clone(),
            self.dir.clone(),
            self.job.clone(),
            self.windows.clone(),
        );
        Pool::from_fn(move |events, mut control| {
            let mut requests = Requests::default();
            let (kept, rest): (Vec<WorkTask>, Vec<WorkTask>) = tasks
                .into_iter()
                .partition(|w| loaded.contains_key(&w.task.id));
            let jobs = config.jobs;
            if !replay_into(
                &events,
                &mut control,
                &mut requests,
                &kept,
                &mut loaded,
                jobs,
                0,
            ) {
                return PoolOutcome::Finished;
            }
            requests.drain(&mut control);
            let rest: Vec<WorkTask> = (rest.into_iter())
                .filter(|w| !requests.leaves_out(&w.task))
                .collect();
            if rest.is_empty() {
                return PoolOutcome::Finished;
            }
            let pool = inner.start(rest, config);
            // The consumer's requests go on to the pool that runs the rest (this thread ends
            // when the consumer drops its sender).
            let forward = pool.control.clone();
            std::thread::spawn(move || {
                while let Some(c) = control.blocking_recv() {
                    if forward.send(c).is_err() {
                        break;
                    }
                }
            });
            for event in pool.events.iter() {
                if let Event::Succeeded {
                    task,
                    seconds,
                    output,
                    ..
                } = &event
                    && let Some((dir, norm, frames)) = keys.get(task)
                    // Best effort: a result not kept is rendered again by a later resume.
                    && bind(&root, &job).is_ok()
                    && result_store::write(dir, norm, &job, output, *seconds).is_ok()
                    && !frames.is_empty()
                {
                    // Before the consumer sees the result, and so before its frames commit.
                    let mut w = windows.lock().unwrap_or_else(|e| e.into_inner());
                    w.insert(dir.clone(), frames.clone());
                }
                if events.send(event).is_err() {
                    break;
                }
            }
            pool.join()
        })
    }

    fn check_inputs(&self, files: &[PathBuf]) -> Result<(), String> {
        self.inner.check_inputs(files)
    }
}

/// Remove the kept results (a manifest replaced, or a run that finished).
pub fn clear(dir: &Path) {
    let _ = remove_under(dir, 2);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::Task;
    use crate::run::{Expect, WorkerArgs};

    const JOB_A: &str = "job-a";

    fn config(scratch: &Path) -> PoolConfig {
        PoolConfig {
            jobs: 1,
            max_attempts: 1,
            task_timeout: None,
            scratch: scratch.to_path_buf(),
            stagger: std::time::Duration::ZERO,
            worker: WorkerArgs {
                povray: "povray".into(),
                cwd: "/".into(),
                user_args: vec!["s.ini".into()],
                animation: true,
            },
        }
    }

    fn probe(scratch: &Path, id: usize) -> WorkTask {
        WorkTask {
            task: Task {
                id,
                frames: None,
                window: None,
                weight: 1,
            },
            pass_args: vec![
                format!("+I{}/probe-1/s.pov", scratch.display()),
                "+FN16".into(),
            ],
            expect: Expect::OneImage,
            idle: false,
        }
    }

    fn pass(scratch: &Path, dobs: &str) {
        let d = scratch.join("probe-1");
        std::fs::create_dir_all(&d).unwrap();
        let inc = format!("#include \"{}/probe-1/dobs.inc\"\n", scratch.display());
        std::fs::write(d.join("s.pov"), inc).unwrap();
        std::fs::write(d.join("dobs.inc"), dobs).unwrap();
    }

    /// The same task over the same pass files in another run's scratch directory (another
    /// id, the files naming their own directory) has the same key; another byte in any file
    /// of its pass, or other POV-Ray arguments, another key.
    #[test]
    fn a_key_is_the_task_and_its_pass_files_wherever_the_scratch_directory_is() {
        let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
        pass(a.path(), "box { 0, 1 }");
        pass(b.path(), "box { 0, 1 }");
        let ka = key(
            &probe(a.path(), 3),
            &config(a.path()),
            JOB_A,
            &mut BTreeMap::new(),
        )
        .unwrap();
        assert_eq!(
            Some(&ka),
            key(
                &probe(b.path(), 7),
                &config(b.path()),
                JOB_A,
                &mut BTreeMap::new()
            )
            .as_ref()
        );
        pass(b.path(), "box { 0, 2 }");
        assert_ne!(
            Some(&ka),
            key(
                &probe(b.path(), 7),
                &config(b.path()),
                JOB_A,
                &mut BTreeMap::new()
            )
            .as_ref()
        );
        let mut other = config(a.path());
        other.worker.user_args.push("+W2".into());
        assert_ne!(
            Some(&ka),
            key(&probe(a.path(), 3), &other, JOB_A, &mut BTreeMap::new()).as_ref()
        );
        let mut window = probe(a.path(), 3);
        window.task.window = Some(crate::plan::Window {
            start_row: 1,
            end_row: 2,
            start_col: 1,
            end_col: 2,
        });
        assert_ne!(
            Some(&ka),
            key(&window, &config(a.path()), JOB_A, &mut BTreeMap::new()).as_ref()
        );
        // The same task of another job (an include edited, other options): another key.
        assert_ne!(
            Some(&ka),
            key(
                &probe(a.path(), 3),
                &config(a.path()),
                "job-b",
                &mut BTreeMap::new()
            )
            .as_ref()
        );
    }

    fn frames_task(window: Option<crate::plan::Window>, frames: &[i64]) -> WorkTask {
        let files = (frames.iter())
            .map(|&f| crate::run::FrameFile {
                frame: Some(f),
                name: format!("f{f}.png"),
            })
            .collect();
        WorkTask::frames(
            Task {
                id: 0,
                frames: None,
                window,
                weight: 1,
            },
            Expect::Frames {
                files,
                width: 4,
                height: 4,
            },
        )
    }

    /// Whole frames are not kept (committed at once, the manifest keeps them); windows wait
    /// for their frames; a pass's result is kept to the end.
    #[test]
    fn only_what_committed_frames_cannot_give_back_is_kept() {
        let s = tempfile::tempdir().unwrap();
        assert_eq!(kept_for(&frames_task(None, &[1, 2])), None);
        let w = crate::plan::Window {
            start_row: 1,
            end_row: 2,
            start_col: 1,
            end_col: 4,
        };
        assert_eq!(
            kept_for(&frames_task(Some(w), &[3, 4])),
            Some([Some(3), Some(4)].into())
        );
        assert_eq!(kept_for(&probe(s.path(), 1)), Some(BTreeSet::new()));
    }

    /// A cache opened for another job, or with no job named, starts empty; for its own job it
    /// keeps what it holds. A window's result goes once every frame of it is committed.
    #[test]
    fn a_cache_holds_results_of_its_own_job_alone() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("tasks");
        let result = |k: &str| dir.join(k).join("result.txt");
        let plant = |k: &str| {
            std::fs::create_dir_all(dir.join(k)).unwrap();
            std::fs::write(result(k), "{}").unwrap();
        };
        let exec = crate::run::local;
        plant("k1");
        Cache::new(exec(), dir.clone(), JOB_A.into());
        assert!(!dir.exists(), "results of no named job were kept");
        bind(&dir, JOB_A).unwrap();
        plant("k1");
        plant("k2");
        let cache = Cache::new(exec(), dir.clone(), JOB_A.into());
        assert!(result("k1").exists() && result("k2").exists());
        cache.hold(&dir.join("k1"), &[Some(1), Some(2)].into());
        cache.hold(&dir.join("k2"), &BTreeSet::new());
        cache.committed(Some(1));
        assert!(result("k1").exists());
        cache.committed(Some(2));
        assert!(!result("k1").exists());
        assert!(result("k2").exists(), "a pass's result went with a frame");
        Cache::new(exec(), dir.clone(), "job-b".into());
        assert!(!dir.exists(), "another job's results were kept");
    }
}
