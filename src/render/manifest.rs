//! The manifest of a run: `.pipov/manifest.json` beside the frames records the job (the
//! resolved options, the mode and marks, POV-Ray's version and a digest of every input the scan
//! lists, with what it cannot list) and every frame the run committed, by its file's digest.
//! Every run that writes frames keeps one while it runs, so that a run however it ends can be
//! resumed (`--resume`). A resumed run keeps a frame only if its file is the one recorded, and
//! only for the same job; what differs is listed by name. Pure but for reading files to digest
//! them, writing the manifest whole (a temporary file renamed) and moving an unreadable one
//! aside.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::state::TASKS;
use crate::render::job::Job;
use crate::run::digest::file_sha256;
use crate::run::dirfd::{DirFd, random_suffix};

/// The manifest's file in the state directory.
pub const MANIFEST: &str = "manifest.json";
/// Bumped whenever a field changes meaning or goes away.
pub const MANIFEST_VERSION: u32 = 1;

/// What makes two runs the same job: any difference may change pixels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobRecord {
    /// The options as POV-Ray resolves them, without those that do not change frames
    /// (`Continue_Trace`, which `+C` and `--resume` set).
    pub options: serde_json::Value,
    pub mode: String,
    pub marks: String,
    /// What `povray --version` says.
    pub povray: String,
    /// Every input the scan lists (INI files, the scene and its includes), by path, with its
    /// SHA-256, or why it could not be read.
    pub inputs: BTreeMap<PathBuf, Result<String, String>>,
    /// What the scan cannot list (includes of computed names, ...): a resumed run cannot prove
    /// those unchanged, and says so.
    pub unlisted: Vec<String>,
}

/// A committed frame: its number (None for a still) and its file's SHA-256 and length.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FrameEntry {
    pub frame: Option<i64>,
    pub sha256: String,
    pub bytes: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub schema: String,
    pub version: u32,
    pub job: JobRecord,
    /// Written by a `--resume` run, which keeps it when it succeeds: only such a manifest makes
    /// `+C` mean `--resume`. Any other run's is there only while it runs (and after it failed,
    /// was interrupted or killed), for `--resume`. Manifests without the field came from
    /// `--resume` runs.
    #[serde(default = "resumed_run")]
    pub resume: bool,
    /// By the frame file's path.
    pub frames: BTreeMap<PathBuf, FrameEntry>,
}

fn resumed_run() -> bool {
    true
}

impl JobRecord {
    /// The job's digest: a task's result kept for a resume belongs to the job of this digest
    /// alone ([`crate::run::cache`]).
    pub fn digest(&self) -> String {
        let text = serde_json::to_vec(self).expect("a job record serialises");
        crate::run::digest::sha256_hex(&text)
    }

    /// The record of `job` rendered in `mode` with `marks` by a POV-Ray that says `povray`.
    pub fn of(job: &Job, mode: &str, marks: &str, povray: &str) -> JobRecord {
        let mut options = serde_json::to_value(&job.options).expect("options serialise");
        if let Some(o) = options.as_object_mut() {
            o.remove("continue_trace");
            // The verbatim arguments carry `+C` too; the resolved values say the rest.
            o.remove("args");
        }
        let (data, data_unlisted) = job.scene.data_files();
        let inputs = (job.options.ini_files.iter().cloned())
            .chain(job.scene.paths())
            .chain(data)
            .map(|p| {
                let d = file_sha256(&p).map_err(|e| e.to_string());
                (p, d)
            })
            .collect();
        JobRecord {
            options,
            mode: mode.to_string(),
            marks: marks.to_string(),
            povray: povray.to_string(),
            inputs,
            unlisted: (job.facts.unresolved_includes.iter())
                .map(|f| f.to_string())
                .chain(data_unlisted)
                .collect(),
        }
    }

    /// What differs from `earlier`, one line each, by name: options by key, inputs by path.
    pub fn changes_since(&self, earlier: &JobRecord) -> Vec<String> {
        let mut changed = Vec::new();
        for (what, a, b) in [
            ("mode", &earlier.mode, &self.mode),
            ("marks", &earlier.marks, &self.marks),
            ("POV-Ray", &earlier.povray, &self.povray),
        ] {
            if a != b {
                changed.push(format!("{what}: {a} then, {b} now"));
            }
        }
        let empty = serde_json::Map::new();
        let (was, now) = (
            earlier.options.as_object().unwrap_or(&empty),
            self.options.as_object().unwrap_or(&empty),
        );
        let keys: std::collections::BTreeSet<&String> = was.keys().chain(now.keys()).collect();
        for k in keys {
            if was.get(k) != now.get(k) {
                changed.push(format!("option {k}"));
            }
        }
        let paths: std::collections::BTreeSet<&PathBuf> =
            earlier.inputs.keys().chain(self.inputs.keys()).collect();
        for p in paths {
            match (earlier.inputs.get(p), self.inputs.get(p)) {
                (Some(a), Some(b)) if a == b && a.is_ok() => {}
                (Some(_), Some(_)) => changed.push(format!("{} changed", p.display())),
                (None, Some(_)) => changed.push(format!("{} is read now", p.display())),
                (Some(_), None) => changed.push(format!("{} is no longer read", p.display())),
                (None, None) => {}
            }
        }
        changed
    }
}

impl Manifest {
    /// A manifest of no frame yet for `job`, of a `--resume` run if `resume`.
    pub fn new(job: JobRecord, resume: bool) -> Manifest {
        Manifest {
            schema: "pipov-manifest".into(),
            version: MANIFEST_VERSION,
            job,
            resume,
            frames: BTreeMap::new(),
        }
    }

    /// The manifest in `state_dir`, if there is one; an error for one that cannot be read or
    /// is not a manifest of this version.
    pub fn read(state_dir: &Path) -> Result<Option<Manifest>, String> {
        let path = state_dir.join(MANIFEST);
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(format!("{}: {e}", path.display())),
        };
        let m: Manifest = serde_json::from_slice(&bytes)
            .map_err(|e| format!("{}: not a pipov manifest: {e}", path.display()))?;
        if m.schema != "pipov-manifest" || m.version != MANIFEST_VERSION {
            return Err(format!(
                "{}: a manifest of version {} (this pipov writes {MANIFEST_VERSION})",
                path.display(),
                m.version
            ));
        }
        Ok(Some(m))
    }

    /// Write the manifest into the state directory, whole: a temporary file there, renamed.
    pub fn write(&self, state: &DirFd) -> std::io::Result<()> {
        let bytes = serde_json::to_vec_pretty(self).expect("a manifest serialises");
        // Named as the state directory's temporaries are, so that a later run removes it if
        // this one is killed while writing.
        let tmp = format!("{}manifest.", super::state::NEW_PREFIX);
        state.write_replace_as(MANIFEST, &bytes, &tmp)
    }

    /// Record the frame committed at `path` (its file as it is now).
    pub fn committed(&mut self, frame: Option<i64>, path: &Path) -> std::io::Result<()> {
        let bytes = std::fs::metadata(path)?.len();
        let sha256 = file_sha256(path)?;
        self.frames.insert(
            path.to_path_buf(),
            FrameEntry {
                frame,
                sha256,
                bytes,
            },
        );
        Ok(())
    }

    /// Forget the frame at `path` (rolled back, or to be rendered again).
    pub fn forget(&mut self, path: &Path) {
        self.frames.remove(path);
    }

    /// Whether the file at `path` is the frame this manifest recorded there: present, of the
    /// recorded length and digest. A missing, truncated or altered file is not.
    pub fn keeps(&self, path: &Path) -> bool {
        let Some(entry) = self.frames.get(path) else {
            return false;
        };
        let same_length = std::fs::metadata(path).is_ok_and(|m| m.len() == entry.bytes);
        same_length && file_sha256(path).is_ok_and(|d| d == entry.sha256)
    }
}

/// Move the manifest in `state_dir`, which cannot be read, aside to
/// `unread.<random>.manifest.json` there, a name the state directory's clean-up removes: the
/// run goes on as without a manifest and writes its own. Where it went.
pub fn move_aside(state_dir: &Path) -> std::io::Result<PathBuf> {
    let state = DirFd::open(state_dir)?;
    loop {
        let to = format!(
            "{}{}.{MANIFEST}",
            super::state::UNREAD_PREFIX,
            random_suffix()
        );
        // Never over anything: the name is new, and the rename replaces nothing there.
        match state.rename_new(MANIFEST, &state, &to) {
            Ok(()) => return Ok(state.join(&to)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
}

/// How often a run rewrites its manifest as frames are committed: a frame committed since the
/// last write is not recorded if the run is killed, and a resumed run renders it again.
const WRITE_EVERY: std::time::Duration = std::time::Duration::from_secs(1);

/// A run's manifest while it renders: frames recorded as they are committed, written at most
/// every [`WRITE_EVERY`] and when the run ends (dropped). A run that succeeds says so
/// ([`Recorder::succeeded`]): then only a `--resume` run's manifest stays.
pub struct Recorder {
    state_dir: PathBuf,
    /// The state directory, held open: the manifest is written relative to it.
    state: DirFd,
    manifest: Manifest,
    written: std::time::Instant,
    dirty: bool,
    /// An unreadable manifest this run moved aside, kept for a look until the run succeeds.
    moved_aside: Option<PathBuf>,
    /// `povray --version`, still being asked (on a thread of its own, so that a run that is
    /// not resumed does not wait for it): the job's record takes it before it is written.
    version: Option<std::thread::JoinHandle<String>>,
}

impl Recorder {
    /// Where the kept task results of the run are ([`crate::run::cache`]).
    pub fn tasks_dir(&self) -> PathBuf {
        self.state_dir.join(TASKS)
    }

    /// Whether this is a `--resume` run (frames kept by the manifest, results by the cache).
    pub fn resumes(&self) -> bool {
        self.manifest.resume
    }

    /// The digest of the job the manifest records.
    pub fn job_digest(&self) -> String {
        self.manifest.job.digest()
    }

    /// Start recording into `state_dir`, `moved_aside` the unreadable manifest this run put
    /// aside, if it did, `version` POV-Ray's version if it is still being asked. A `--resume`
    /// run's manifest is written at once; any other's with the frames it commits, so that a
    /// run refused before it renders leaves nothing.
    pub fn new(
        state_dir: PathBuf,
        manifest: Manifest,
        moved_aside: Option<PathBuf>,
        version: Option<std::thread::JoinHandle<String>>,
    ) -> std::io::Result<Recorder> {
        let mut r = Recorder {
            state: DirFd::open(&state_dir)?,
            state_dir,
            manifest,
            written: std::time::Instant::now(),
            dirty: false,
            moved_aside,
            version,
        };
        if r.manifest.resume {
            r.take_version();
            r.manifest.write(&r.state)?;
        }
        Ok(r)
    }

    fn take_version(&mut self) {
        if let Some(asked) = self.version.take() {
            self.manifest.job.povray = (asked.join()).unwrap_or_else(|_| "unknown".into());
        }
    }

    /// A frame committed at `path`, or (None) rolled back from the frame at `rolled_back`.
    pub fn observe(
        &mut self,
        frame: Option<i64>,
        committed: Option<&Path>,
        rolled_back: Option<&Path>,
    ) {
        if let Some(p) = committed {
            // A frame whose file cannot be digested is left out: it is rendered again.
            if self.manifest.committed(frame, p).is_err() {
                self.manifest.forget(p);
            }
        }
        if let Some(p) = rolled_back {
            self.manifest.forget(p);
        }
        self.dirty = true;
        if self.written.elapsed() >= WRITE_EVERY {
            self.flush();
        }
    }

    /// The run succeeded: a `--resume` run's manifest stays, written whole; any other run's
    /// goes, as stock leaves nothing but the frames; so does a manifest moved aside.
    pub fn succeeded(mut self) {
        if self.manifest.resume {
            self.flush();
        } else {
            // Not written at all if no frame was committed a second after the start.
            let _ = self.state.remove_file(MANIFEST);
            self.dirty = false;
        }
        if let Some(name) = self.moved_aside.take().as_deref().and_then(Path::file_name) {
            let _ = self.state.remove_all(name);
        }
    }

    fn flush(&mut self) {
        if !self.dirty {
            return;
        }
        self.take_version();
        if self.manifest.write(&self.state).is_ok() {
            self.dirty = false;
            self.written = std::time::Instant::now();
        }
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        self.flush();
        // No POV-Ray process outlives the run, not even one asked its version.
        if let Some(asked) = self.version.take() {
            let _ = asked.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(mode: &str, inputs: &[(&str, Result<&str, &str>)]) -> JobRecord {
        JobRecord {
            options: serde_json::json!({"width": 320, "height": 240}),
            mode: mode.into(),
            marks: "exact".into(),
            povray: "POV-Ray 3.7.0.10".into(),
            inputs: (inputs.iter())
                .map(|(p, d)| {
                    let d = d.map(String::from).map_err(String::from);
                    (PathBuf::from(p), d)
                })
                .collect(),
            unlisted: Vec::new(),
        }
    }

    #[test]
    fn a_changed_job_is_listed_by_name() {
        let then = record("complete", &[("s.pov", Ok("aa")), ("a.inc", Ok("bb"))]);
        assert!(then.changes_since(&then).is_empty());
        let mut now = record("auto", &[("s.pov", Ok("aa")), ("a.inc", Ok("cc"))]);
        now.options["width"] = 640.into();
        now.inputs.insert("b.inc".into(), Ok("dd".into()));
        assert_eq!(
            now.changes_since(&then),
            [
                "mode: complete then, auto now",
                "option width",
                "a.inc changed",
                "b.inc is read now",
            ]
        );
        // An input that could not be read then cannot be proved unchanged.
        let unread = record("complete", &[("s.pov", Err("gone")), ("a.inc", Ok("bb"))]);
        assert_eq!(unread.changes_since(&unread), ["s.pov changed"]);
    }

    #[test]
    fn only_the_recorded_file_is_kept() {
        let d = tempfile::tempdir().unwrap();
        let frame = d.path().join("f01.png");
        std::fs::write(&frame, b"the frame's bytes").unwrap();
        let mut m = Manifest::new(record("complete", &[]), true);
        m.committed(Some(1), &frame).unwrap();
        assert!(m.keeps(&frame));
        // Written whole and read back.
        m.write(&DirFd::open(d.path()).unwrap()).unwrap();
        assert_eq!(Manifest::read(d.path()).unwrap(), Some(m.clone()));
        // Truncated, altered (same length), missing: rendered again.
        std::fs::write(&frame, b"the frame's").unwrap();
        assert!(!m.keeps(&frame));
        std::fs::write(&frame, b"the frame's BYTES").unwrap();
        assert!(!m.keeps(&frame));
        std::fs::remove_file(&frame).unwrap();
        assert!(!m.keeps(&frame));
        m.forget(&frame);
        assert!(m.frames.is_empty());
        // No manifest, and one that is not a manifest.
        let e = tempfile::tempdir().unwrap();
        assert_eq!(Manifest::read(e.path()).unwrap(), None);
        std::fs::write(e.path().join(MANIFEST), b"{}").unwrap();
        assert!(Manifest::read(e.path()).is_err());
    }
}
