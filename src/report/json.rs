//! The machine-readable run report (`--report FILE`), built from the same events as the progress
//! display. Its schema is `docs/report-schema.json`, versioned by `REPORT_VERSION`.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::options::Options;
use crate::plan::Mode;
use crate::plan::{FrameRange, PhaseKind, PlanNote, Window};
use crate::render::event::{IncrementalStats, RenderEvent};
use crate::run::{Event, Place};

/// Bumped whenever a field changes meaning or goes away (adding fields keeps the version).
pub const REPORT_VERSION: u32 = 1;

/// Where a task stands: `"pending"` until it ends, then how it ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TaskStatus {
    Pending,
    Ok,
    Failed,
    /// Stopped by pipov (the run failed elsewhere, or was interrupted).
    Cancelled,
}

/// Where one attempt at a task stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AttemptStatus {
    Running,
    Ok,
    Failed,
    Cancelled,
}

/// How the run ended (`"running"` while it goes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    Running,
    Ok,
    Failed,
    Interrupted,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct AttemptRecord {
    pub attempt: u32,
    pub worker: usize,
    /// Seconds from the start of the pool.
    pub start: f64,
    pub seconds: Option<f64>,
    /// Bytes the attempt handed back: its images, debug, warning and console text (what an
    /// MPI worker sends the manager); None until it ends.
    #[serde(default)]
    pub result_bytes: Option<u64>,
    pub status: AttemptStatus,
    pub failure: Option<String>,
    /// POV-Ray's arguments for this attempt (the user's, then pipov's overrides).
    #[serde(default)]
    pub args: Vec<String>,
    /// The MPI worker rank and host that ran it; absent when it ran on this machine.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub place: Option<Place>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TaskRecord {
    pub id: usize,
    /// The phase it belongs to: "complete", "single", "extents", "probes", "windows".
    pub phase: String,
    /// "frames" (whole frames) or "window" (part of a frame).
    pub kind: String,
    pub frames: Option<FrameRange>,
    pub window: Option<Window>,
    pub weight: u64,
    /// The worker, start and duration of the last attempt.
    pub worker: Option<usize>,
    pub start: Option<f64>,
    pub seconds: Option<f64>,
    pub exit_status: TaskStatus,
    pub retries: u32,
    pub attempts: Vec<AttemptRecord>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FrameRecord {
    pub frame: Option<i64>,
    pub path: Option<PathBuf>,
    /// Seconds from the start of the run.
    pub written_at: f64,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Totals {
    pub wall_seconds: f64,
    /// User plus system CPU time of every POV-Ray child.
    pub children_cpu_seconds: f64,
    /// Pixels rendered by successful attempts (window pixels times frames).
    pub pixels_traced: u64,
    pub frames_written: usize,
    pub tasks: usize,
    pub attempts: usize,
    pub retries: usize,
}

/// What one worker carried out: an MPI worker rank, or this machine's POV-Ray processes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorkerRecord {
    pub host: String,
    /// The MPI rank; None for this machine's own processes.
    pub rank: Option<i32>,
    /// Attempts that succeeded.
    pub tasks: usize,
    pub attempts: usize,
    /// Seconds its attempts ran, added up (several at once count each).
    pub busy_seconds: f64,
}

/// What the workers on one host carried out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HostRecord {
    pub host: String,
    /// Its workers (MPI ranks, or this machine's processes as one).
    pub workers: usize,
    pub tasks: usize,
    pub attempts: usize,
    pub busy_seconds: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunReport {
    pub schema: String,
    pub version: u32,
    pub pipov_version: String,
    pub povray_args: Vec<String>,
    pub options: Option<Options>,
    pub mode: Option<Mode>,
    pub jobs: Option<usize>,
    pub notes: Vec<PlanNote>,
    pub tasks: Vec<TaskRecord>,
    pub frames: Vec<FrameRecord>,
    /// Frames already there and not rendered: proved by the manifest (`--resume`) or, with
    /// `+C` and no manifest, trusted as stock trusts them.
    #[serde(default)]
    pub kept: Vec<i64>,
    pub warnings: Vec<String>,
    pub totals: Totals,
    /// Tasks and busy time per worker (MPI rank) and per host, from the attempts.
    #[serde(default)]
    pub workers: Vec<WorkerRecord>,
    #[serde(default)]
    pub hosts: Vec<HostRecord>,
    /// What an incremental run measured: marked against truly changed pixels, per phase times.
    pub incremental: Option<IncrementalStats>,
    pub outcome: Outcome,
    pub error: Option<String>,
}

/// Collects a [`RunReport`] from render events.
pub struct ReportBuilder {
    started: Instant,
    cpu_at_start: f64,
    report: RunReport,
}

/// CPU seconds (user + system) of all waited-for children of this process so far.
pub fn children_cpu_seconds() -> f64 {
    // SAFETY: getrusage only writes the struct it is given.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage) } != 0 {
        return 0.0;
    }
    let secs = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 / 1e6;
    secs(usage.ru_utime) + secs(usage.ru_stime)
}

impl ReportBuilder {
    pub fn new(povray_args: &[String], options: Option<&Options>) -> ReportBuilder {
        ReportBuilder {
            started: Instant::now(),
            cpu_at_start: children_cpu_seconds(),
            report: RunReport {
                schema: "pipov-report".into(),
                version: REPORT_VERSION,
                pipov_version: env!("CARGO_PKG_VERSION").into(),
                povray_args: povray_args.to_vec(),
                options: options.cloned(),
                mode: None,
                jobs: None,
                notes: Vec::new(),
                tasks: Vec::new(),
                frames: Vec::new(),
                kept: Vec::new(),
                warnings: Vec::new(),
                totals: Totals::default(),
                workers: Vec::new(),
                hosts: Vec::new(),
                incremental: None,
                outcome: Outcome::Running,
                error: None,
            },
        }
    }

    pub fn set_options(&mut self, options: &Options) {
        self.report.options = Some(options.clone());
    }

    pub fn event(&mut self, e: &RenderEvent) {
        let r = &mut self.report;
        match e {
            RenderEvent::Planned {
                phase,
                mode,
                tasks,
                jobs,
                notes,
                ..
            } => {
                r.mode = Some(*mode);
                r.jobs = Some(*jobs);
                r.notes.extend(notes.iter().cloned());
                r.tasks
                    .extend(tasks.iter().map(|t| planned_task(*phase, t)));
            }
            RenderEvent::Chosen {
                mode, jobs, notes, ..
            } => {
                r.mode = Some(*mode);
                r.jobs = Some(*jobs);
                r.notes.extend(notes.iter().cloned());
            }
            RenderEvent::Pool(Event::Started {
                task,
                worker,
                attempt,
                at,
                args,
                place,
            }) => {
                if let Some(t) = r.tasks.iter_mut().rev().find(|t| t.id == *task) {
                    t.worker = Some(*worker);
                    t.start = Some(*at);
                    t.retries = attempt.saturating_sub(1);
                    t.attempts.push(AttemptRecord {
                        attempt: *attempt,
                        worker: *worker,
                        start: *at,
                        seconds: None,
                        result_bytes: None,
                        status: AttemptStatus::Running,
                        failure: None,
                        args: args.clone(),
                        place: place.clone(),
                    });
                }
            }
            RenderEvent::Pool(Event::Succeeded {
                task,
                seconds,
                output,
                ..
            }) => {
                if let Some(t) = r.tasks.iter_mut().rev().find(|t| t.id == *task) {
                    t.seconds = Some(*seconds);
                    t.exit_status = TaskStatus::Ok;
                    if let Some(a) = t.attempts.last_mut() {
                        a.seconds = Some(*seconds);
                        a.result_bytes = Some(output_bytes(output));
                        a.status = AttemptStatus::Ok;
                    }
                }
            }
            RenderEvent::Pool(Event::Failed {
                task,
                seconds,
                failure,
                will_retry,
                output,
                ..
            }) => {
                if let Some(t) = r.tasks.iter_mut().rev().find(|t| t.id == *task) {
                    record_failure(t, *seconds, failure, *will_retry, output);
                }
            }
            RenderEvent::FrameWritten { frame, path } => r.frames.push(FrameRecord {
                frame: *frame,
                path: path.map(Path::to_path_buf),
                written_at: self.started.elapsed().as_secs_f64(),
            }),
            RenderEvent::Warning { text } => r.warnings.push(text.to_string()),
            RenderEvent::Skipped { frame, .. } => r.kept.push(*frame),
            RenderEvent::RunNote { note } => r.notes.push((*note).clone()),
            RenderEvent::RolledBack { frame } => r.frames.retain(|f| f.frame != *frame),
            RenderEvent::Incremental { stats } => {
                r.incremental = Some((*stats).clone());
            }
            _ => {}
        }
    }

    /// The report as it stands, closed with `outcome`.
    pub fn finish(&mut self, outcome: Outcome, error: Option<String>) -> &RunReport {
        let r = &mut self.report;
        r.outcome = outcome;
        r.error = error;
        r.totals = Totals {
            wall_seconds: self.started.elapsed().as_secs_f64(),
            children_cpu_seconds: (children_cpu_seconds() - self.cpu_at_start).max(0.0),
            pixels_traced: 0,
            frames_written: r.frames.len(),
            tasks: r.tasks.len(),
            attempts: r.tasks.iter().map(|t| t.attempts.len()).sum(),
            retries: r.tasks.iter().map(|t| t.retries as usize).sum(),
        };
        r.totals.pixels_traced = r
            .tasks
            .iter()
            .filter(|t| t.exit_status == TaskStatus::Ok)
            // A task's weight is the pixels it renders, times its frames.
            .map(|t| t.weight)
            .sum();
        (r.workers, r.hosts) = per_worker(&r.tasks, &local_host());
        &self.report
    }
}

/// This machine's name.
fn local_host() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: gethostname writes at most `len` bytes into the buffer it is given.
    let ok = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) } == 0;
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    match ok {
        true => String::from_utf8_lossy(&buf[..end]).into_owned(),
        false => "localhost".into(),
    }
}

/// Every attempt's worker (its MPI rank and host, or this machine, `here`), with the attempts it
/// ran, the ones that succeeded and their seconds; then the same per host. In order of rank,
/// this machine's own first.
fn per_worker(tasks: &[TaskRecord], here: &str) -> (Vec<WorkerRecord>, Vec<HostRecord>) {
    let mut workers: std::collections::BTreeMap<(Option<i32>, String), WorkerRecord> =
        Default::default();
    for a in tasks.iter().flat_map(|t| &t.attempts) {
        let (rank, host) = match &a.place {
            Some(p) => (Some(p.rank), p.host.clone()),
            None => (None, here.to_string()),
        };
        let w = workers
            .entry((rank, host.clone()))
            .or_insert_with(|| WorkerRecord {
                host,
                rank,
                tasks: 0,
                attempts: 0,
                busy_seconds: 0.0,
            });
        w.attempts += 1;
        w.tasks += usize::from(a.status == AttemptStatus::Ok);
        w.busy_seconds += a.seconds.unwrap_or(0.0);
    }
    let workers: Vec<WorkerRecord> = workers.into_values().collect();
    let mut hosts: Vec<HostRecord> = Vec::new();
    for w in &workers {
        let i = match hosts.iter().position(|h| h.host == w.host) {
            Some(i) => i,
            None => {
                hosts.push(HostRecord {
                    host: w.host.clone(),
                    workers: 0,
                    tasks: 0,
                    attempts: 0,
                    busy_seconds: 0.0,
                });
                hosts.len() - 1
            }
        };
        let h = &mut hosts[i];
        h.workers += 1;
        h.tasks += w.tasks;
        h.attempts += w.attempts;
        h.busy_seconds += w.busy_seconds;
    }
    (workers, hosts)
}

/// The bytes of an attempt's output, as an MPI worker sends them (images, then the text).
/// A task of a phase as planned, not started yet.
fn planned_task(phase: PhaseKind, t: &crate::plan::Task) -> TaskRecord {
    TaskRecord {
        id: t.id,
        phase: phase.name().to_string(),
        kind: if t.window.is_some() {
            "window"
        } else {
            "frames"
        }
        .into(),
        frames: t.frames,
        window: t.window,
        weight: t.weight,
        worker: None,
        start: None,
        seconds: None,
        exit_status: TaskStatus::Pending,
        retries: 0,
        attempts: Vec::new(),
    }
}

/// A failed attempt of `t`, after `seconds`: the task's status too unless it will be retried.
fn record_failure(
    t: &mut TaskRecord,
    seconds: f64,
    failure: &crate::run::Failure,
    will_retry: bool,
    output: &crate::run::WorkOutput,
) {
    t.seconds = Some(seconds);
    let cancelled = *failure == crate::run::Failure::Cancelled;
    if !will_retry {
        t.exit_status = match cancelled {
            true => TaskStatus::Cancelled,
            false => TaskStatus::Failed,
        };
    }
    if let Some(a) = t.attempts.last_mut() {
        a.seconds = Some(seconds);
        a.result_bytes = Some(output_bytes(output));
        a.status = match cancelled {
            true => AttemptStatus::Cancelled,
            false => AttemptStatus::Failed,
        };
        a.failure = Some(failure.to_string());
    }
}

fn output_bytes(o: &crate::run::WorkOutput) -> u64 {
    let images: usize = o.images.iter().map(|i| i.bytes.len()).sum();
    (images + o.debug.len() + o.warnings.len() + o.stderr.len()) as u64
}

#[derive(Debug, thiserror::Error)]
#[error("cannot write the report {path}: {source}")]
pub struct ReportError {
    pub path: PathBuf,
    pub source: std::io::Error,
}

/// The report's file, opened before the run: a temporary file with an unpredictable name in the
/// report's directory (created exclusively, so a planted link is never followed), renamed to the
/// report's name when the report is written. A directory that is missing or read-only shows
/// before anything is rendered.
pub struct ReportFile {
    path: PathBuf,
    tmp: tempfile::NamedTempFile,
}

impl ReportFile {
    pub fn create(path: &Path) -> Result<ReportFile, ReportError> {
        let err = |source| ReportError {
            path: path.to_path_buf(),
            source,
        };
        if path.is_dir() {
            return Err(err(std::io::Error::new(
                std::io::ErrorKind::IsADirectory,
                "it is a directory",
            )));
        }
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        // The directory's own error first: the temporary file's would name the temporary.
        std::fs::metadata(dir).map_err(err)?;
        let name = path.file_name().unwrap_or_default().to_string_lossy();
        let tmp = tempfile::Builder::new()
            .prefix(&format!(".{name}."))
            .suffix(".pipov-tmp")
            .tempfile_in(dir)
            .map_err(err)?;
        Ok(ReportFile {
            path: path.to_path_buf(),
            tmp,
        })
    }

    /// Write `report` and put it under its name.
    pub fn write(mut self, report: &RunReport) -> Result<(), ReportError> {
        let err = |source| ReportError {
            path: self.path.clone(),
            source,
        };
        let bytes = serde_json::to_vec_pretty(report).expect("reports serialise");
        self.tmp
            .write_all(&bytes)
            .and_then(|_| self.tmp.as_file().sync_all())
            .map_err(err)?;
        let path = self.path.clone();
        self.tmp.persist(&path).map(drop).map_err(|e| ReportError {
            path,
            source: e.error,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn workers_and_hosts_add_up_their_attempts() {
        let attempt = |place: Option<(i32, &str)>, seconds, status| AttemptRecord {
            attempt: 1,
            worker: 0,
            start: 0.0,
            seconds: Some(seconds),
            result_bytes: None,
            status,
            failure: None,
            args: Vec::new(),
            place: place.map(|(rank, host)| Place {
                rank,
                host: host.into(),
            }),
        };
        let task = |attempts| TaskRecord {
            id: 0,
            phase: "complete".into(),
            kind: "frames".into(),
            frames: None,
            window: None,
            weight: 1,
            worker: None,
            start: None,
            seconds: None,
            exit_status: TaskStatus::Ok,
            retries: 0,
            attempts,
        };
        let (ok, failed) = (AttemptStatus::Ok, AttemptStatus::Failed);
        let tasks = [
            task(vec![
                attempt(Some((2, "b")), 1.0, failed),
                attempt(Some((1, "a")), 2.0, ok),
            ]),
            task(vec![attempt(Some((3, "a")), 4.0, ok)]),
            task(vec![attempt(Some((2, "b")), 8.0, ok)]),
        ];
        let (workers, hosts) = per_worker(&tasks, "here");
        let w: Vec<_> = (workers.iter())
            .map(|w| (w.rank, w.host.as_str(), w.tasks, w.attempts, w.busy_seconds))
            .collect();
        assert_eq!(
            w,
            [
                (Some(1), "a", 1, 1, 2.0),
                (Some(2), "b", 1, 2, 9.0),
                (Some(3), "a", 1, 1, 4.0)
            ]
        );
        let h: Vec<_> = (hosts.iter())
            .map(|h| {
                (
                    h.host.as_str(),
                    h.workers,
                    h.tasks,
                    h.attempts,
                    h.busy_seconds,
                )
            })
            .collect();
        assert_eq!(h, [("a", 2, 2, 2, 6.0), ("b", 1, 1, 2, 9.0)]);
        // This machine's own processes are one worker without a rank.
        let (workers, _) = per_worker(&[task(vec![attempt(None, 3.0, ok)])], "here");
        assert_eq!((workers[0].rank, workers[0].host.as_str()), (None, "here"));
    }

    #[test]
    fn a_report_in_a_missing_directory_fails_at_once_naming_it() {
        let e = ReportFile::create(Path::new("/nonexistent/r.json"))
            .err()
            .expect("no such directory");
        assert!(e.to_string().contains("/nonexistent/r.json"), "{e}");
    }

    #[test]
    fn a_report_is_written_under_its_name_and_nothing_else_stays() {
        let t = tempfile::tempdir().unwrap();
        let path = t.path().join("r.json");
        let file = ReportFile::create(&path).unwrap();
        let mut b = ReportBuilder::new(&["x.ini".to_string()], None);
        file.write(b.finish(Outcome::Ok, None)).unwrap();
        let names: Vec<_> = std::fs::read_dir(t.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["r.json"]);
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        assert_eq!(v["outcome"], "ok");
        assert!(ReportFile::create(t.path()).is_err(), "a directory");
    }

    /// Statuses and the incremental figures are typed, serialise to the strings and object of
    /// docs/report-schema.json, and a report of a run with each of them validates against it.
    #[test]
    fn statuses_and_incremental_figures_are_typed_and_in_the_schema() {
        use crate::plan::Mode;
        use crate::plan::Task;
        use crate::run::Failure;
        let tasks: Vec<Task> = (0..3)
            .map(|id| Task {
                id,
                frames: Some(FrameRange {
                    first: id as i64 + 1,
                    last: id as i64 + 1,
                }),
                window: None,
                weight: 12,
            })
            .collect();
        let mut b = ReportBuilder::new(&["x.ini".to_string()], None);
        b.event(&RenderEvent::Planned {
            phase: PhaseKind::Complete,
            mode: Mode::Complete,
            frames: 3,
            tasks: &tasks,
            jobs: 2,
            notes: &[],
        });
        let started = |task| Event::Started {
            task,
            worker: 0,
            attempt: 1,
            at: 0.0,
            args: vec!["x.ini".into()],
            place: None,
        };
        let failed = |task, failure| Event::Failed {
            task,
            worker: 0,
            attempt: 1,
            at: 1.0,
            seconds: 1.0,
            failure,
            will_retry: false,
            output: Default::default(),
        };
        for t in 0..3 {
            b.event(&RenderEvent::Pool(&started(t)));
        }
        b.event(&RenderEvent::Pool(&Event::Succeeded {
            task: 0,
            worker: 0,
            attempt: 1,
            at: 1.0,
            seconds: 1.0,
            output: Default::default(),
        }));
        let why = "garbled".to_string();
        b.event(&RenderEvent::Pool(&failed(1, Failure::BadOutput { why })));
        b.event(&RenderEvent::Pool(&failed(2, Failure::Cancelled)));
        let stats = IncrementalStats {
            frames: 3,
            pixels_per_frame: 12,
            phase_seconds: [("windows".to_string(), 0.5)].into(),
            ..Default::default()
        };
        b.event(&RenderEvent::Incremental { stats: &stats });
        let report = b
            .finish(Outcome::Failed, Some("frame 2: garbled".into()))
            .clone();
        assert_eq!(
            report
                .tasks
                .iter()
                .map(|t| t.exit_status)
                .collect::<Vec<_>>(),
            [TaskStatus::Ok, TaskStatus::Failed, TaskStatus::Cancelled]
        );
        assert_eq!(report.incremental.as_ref(), Some(&stats));
        assert_eq!(report.totals.pixels_traced, 12);

        assert_typed_in_the_schema(&report);
    }

    /// `report` as JSON: its statuses and incremental figures typed, valid against
    /// docs/report-schema.json, read back the same, and the incremental object closed.
    fn assert_typed_in_the_schema(report: &RunReport) {
        let v = serde_json::to_value(report).unwrap();
        assert_eq!(v["outcome"], "failed");
        let statuses: Vec<_> = v["tasks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| (t["exit_status"].clone(), t["attempts"][0]["status"].clone()))
            .collect();
        assert_eq!(
            statuses,
            [
                ("ok", "ok"),
                ("failed", "failed"),
                ("cancelled", "cancelled")
            ]
            .map(|(a, b)| (serde_json::Value::from(a), serde_json::Value::from(b)))
        );
        assert_eq!(v["incremental"]["phase_seconds"]["windows"], 0.5);
        let schema = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/report-schema.json"),
        )
        .unwrap();
        let schema = jsonschema::validator_for(&serde_json::from_str(&schema).unwrap()).unwrap();
        let errors: Vec<String> = schema.iter_errors(&v).map(|e| e.to_string()).collect();
        assert!(errors.is_empty(), "{errors:#?}");
        // A report read back is the same report.
        let back: RunReport = serde_json::from_value(v).unwrap();
        assert_eq!(back.tasks[2].attempts[0].status, AttemptStatus::Cancelled);
        let mut wrong = serde_json::to_value(report).unwrap();
        wrong["incremental"]["marked"] = 1.into();
        assert!(!schema.is_valid(&wrong), "the incremental object is closed");
    }
}
