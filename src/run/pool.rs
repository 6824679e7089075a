//! The manager/worker pool. One task owns the run state in a `select!` loop; each attempt is a
//! future that waits for its child, its time-out and a kill request at once. Children write their
//! console text to files in their attempt directory, so no pipe can fill up and stall them.

use std::collections::{HashMap, VecDeque};
use std::future::Future;
use std::path::PathBuf;
use std::pin::Pin;
use std::process::Stdio;
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use tokio::signal::unix::{SignalKind, signal};
use tokio::sync::{mpsc, oneshot};
use tokio::task::JoinSet;

use super::command::{Invocation, WorkerArgs};
use super::console;
use super::failure::{Failure, classify, note_full_disk};
use super::work::{self, WorkOutput, WorkTask};
use crate::plan::Task;

/// Builds the command line for an attempt at a task that writes into the given directory.
pub(super) type Builder = Arc<dyn Fn(&WorkTask, &std::path::Path) -> Invocation + Send + Sync>;

/// How one attempt at a task is carried out once the pool handed it to a worker: the local
/// executor starts POV-Ray, the fake one makes up its output.
pub(super) trait Attempter: Send + Sync + 'static {
    fn attempt(&self, attempt: Attempt) -> Pin<Box<dyn Future<Output = Attempted> + Send>>;

    /// Where the pool's worker `worker` runs its attempts, when not on this machine.
    fn place(&self, _worker: usize) -> Option<Place> {
        None
    }
}

/// A machine's process that runs attempts for the pool: an MPI worker rank and its host.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Place {
    pub rank: i32,
    pub host: String,
}

/// One attempt, as handed to an [`Attempter`].
pub(super) struct Attempt {
    pub(super) work: WorkTask,
    /// Counted from 1.
    pub(super) number: u32,
    /// The pool's worker that took it (the MPI executor's attempts go to its rank).
    #[cfg_attr(not(feature = "mpi"), allow(dead_code))]
    pub(super) worker: usize,
    /// The attempt's own directory (created by the attempter).
    pub(super) dir: PathBuf,
    pub(super) invocation: Invocation,
    pub(super) timeout: Option<Duration>,
    /// Fires when the pool stops the attempt (a cancel or an interrupt).
    pub(super) kill: oneshot::Receiver<()>,
}

/// What an attempt produced, and whether it succeeded.
pub(super) struct Attempted {
    pub(super) output: WorkOutput,
    pub(super) result: Result<(), Failure>,
}

impl Attempted {
    pub(super) fn failed(failure: Failure) -> Attempted {
        Attempted {
            output: WorkOutput::default(),
            result: Err(failure),
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PoolConfig {
    /// POV-Ray processes at once.
    pub jobs: usize,
    /// Attempts per task before the task fails (crash, hang and bad output are retried).
    pub max_attempts: u32,
    /// Kill an attempt that runs longer than this.
    pub task_timeout: Option<Duration>,
    /// Private scratch directory; each attempt gets a fresh directory inside it.
    pub scratch: PathBuf,
    /// Worker k starts its first task k times this late. POV-Ray idles ~0.7 s when it starts;
    /// workers started together idle together and stay in step, leaving cores unused, while
    /// staggered ones overlap one's start-up with another's tracing.
    pub stagger: Duration,
    /// What every worker's command line starts with.
    pub worker: WorkerArgs,
}

/// What happens in the pool, in order; the only output of this module.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum Event {
    Started {
        task: usize,
        worker: usize,
        attempt: u32,
        /// Seconds since the pool started.
        at: f64,
        args: Vec<String>,
        /// Where the worker runs it, when not on this machine (an MPI worker rank).
        place: Option<Place>,
    },
    /// The attempt's output, checked against what the task expected.
    Succeeded {
        task: usize,
        worker: usize,
        attempt: u32,
        /// Seconds since the pool started, at the end of the attempt.
        at: f64,
        seconds: f64,
        output: WorkOutput,
    },
    Failed {
        task: usize,
        worker: usize,
        attempt: u32,
        /// Seconds since the pool started, at the end of the attempt.
        at: f64,
        seconds: f64,
        failure: Failure,
        /// Whether the task goes back on the agenda for another attempt.
        will_retry: bool,
        /// What the attempt finished before failing (the frames of a run of several, in
        /// order) and its streams.
        output: WorkOutput,
    },
    /// SIGINT or SIGTERM arrived: every child has been stopped.
    Interrupted { signal: i32 },
}

/// Which tasks a [`Control`] request is about.
pub type TaskFilter = Box<dyn Fn(&Task) -> bool + Send>;

/// Requests from the manager's consumer to the pool.
pub enum Control {
    /// Drop queued tasks, and kill running ones, for which the predicate holds.
    Cancel(TaskFilter),
    /// Drop queued tasks not yet attempted for which the predicate holds; running tasks, and
    /// tasks waiting for a retry, go on.
    Drop(TaskFilter),
    /// Queued tasks for which the predicate holds run at the usual priority after all
    /// ([`WorkTask::idle`]); running ones keep theirs (a process may not take it back).
    Unidle(TaskFilter),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoolOutcome {
    /// Every task ran (succeeded, failed or was cancelled).
    Finished,
    /// Stopped by this signal.
    Interrupted(i32),
}

struct AttemptResult {
    work: WorkTask,
    worker: usize,
    attempt: u32,
    seconds: f64,
    done: Attempted,
}

/// Run `tasks` in order over `config.jobs` workers until all are done.
async fn run_pool(
    tasks: Vec<WorkTask>,
    config: PoolConfig,
    build: Builder,
    attempter: Arc<dyn Attempter>,
    events: std::sync::mpsc::Sender<Event>,
    mut control: mpsc::UnboundedReceiver<Control>,
) -> PoolOutcome {
    let mut agenda: VecDeque<(WorkTask, u32)> = tasks.into_iter().map(|t| (t, 1)).collect();
    let jobs = config.jobs.max(1);
    let t0 = Instant::now();
    // Workers join one after another (see `PoolConfig::stagger`).
    let mut joining: VecDeque<(tokio::time::Instant, usize)> = (1..jobs)
        .map(|k| (tokio::time::Instant::now() + config.stagger * k as u32, k))
        .collect();
    let mut free: Vec<usize> = vec![0];
    let mut running: JoinSet<AttemptResult> = JoinSet::new();
    let mut kills: HashMap<(usize, usize), oneshot::Sender<()>> = HashMap::new();
    let mut running_tasks: HashMap<(usize, usize), Task> = HashMap::new();
    let mut sigint = signal(SignalKind::interrupt()).ok();
    let mut sigterm = signal(SignalKind::terminate()).ok();
    let mut control_open = true;
    let send = |e: Event| {
        let _ = events.send(e);
    };
    loop {
        while !agenda.is_empty() && !free.is_empty() {
            let (work, attempt) = agenda.pop_front().expect("agenda is not empty");
            let worker = free.pop().expect("a worker is free");
            let id = work.task.id;
            let dir = config.scratch.join(format!("t{id}-a{attempt}"));
            let invocation = build(&work, &dir);
            send(Event::Started {
                task: id,
                worker,
                attempt,
                at: t0.elapsed().as_secs_f64(),
                args: invocation.args.clone(),
                place: attempter.place(worker),
            });
            let (kill_tx, kill_rx) = oneshot::channel();
            kills.insert((id, worker), kill_tx);
            running_tasks.insert((id, worker), work.task.clone());
            let next = Attempt {
                work,
                number: attempt,
                worker,
                dir,
                invocation,
                timeout: config.task_timeout,
                kill: kill_rx,
            };
            spawn_attempt(&mut running, &*attempter, next);
        }
        if running.is_empty() && agenda.is_empty() {
            return PoolOutcome::Finished;
        }
        let next_join = joining.front().map(|(at, _)| *at);
        tokio::select! {
            _ = sleep_until(next_join), if !agenda.is_empty() => {
                if let Some((_, k)) = joining.pop_front() {
                    free.push(k);
                }
            }
            Some(joined) = running.join_next() => {
                let Ok(done) = joined else { continue };
                let id = done.work.task.id;
                kills.remove(&(id, done.worker));
                running_tasks.remove(&(id, done.worker));
                free.push(done.worker);
                send(ended(done, t0, config.max_attempts, &mut agenda));
            }
            msg = control.recv(), if control_open => {
                control_open = apply_control(msg, &mut agenda, &running_tasks, &mut kills);
            }
            _ = recv_signal(&mut sigint) => {
                stop_all(&mut running, &mut kills).await;
                send(Event::Interrupted { signal: libc::SIGINT });
                return PoolOutcome::Interrupted(libc::SIGINT);
            }
            _ = recv_signal(&mut sigterm) => {
                stop_all(&mut running, &mut kills).await;
                send(Event::Interrupted { signal: libc::SIGTERM });
                return PoolOutcome::Interrupted(libc::SIGTERM);
            }
        }
    }
}

/// Start `attempt` with the attempter, timed, among the `running` attempts.
fn spawn_attempt(
    running: &mut JoinSet<AttemptResult>,
    attempter: &dyn Attempter,
    attempt: Attempt,
) {
    let (work, worker, number) = (attempt.work.clone(), attempt.worker, attempt.number);
    let attempt_at = attempter.attempt(attempt);
    running.spawn(async move {
        let started = Instant::now();
        let done = attempt_at.await;
        AttemptResult {
            work,
            worker,
            attempt: number,
            seconds: started.elapsed().as_secs_f64(),
            done,
        }
    });
}

/// The event of an attempt that ended (`at` counted from `t0`); a failure worth another
/// attempt puts its task back at the front of the `agenda` first.
fn ended(
    done: AttemptResult,
    t0: Instant,
    max_attempts: u32,
    agenda: &mut VecDeque<(WorkTask, u32)>,
) -> Event {
    let id = done.work.task.id;
    let output = done.done.output;
    match done.done.result {
        Ok(()) => Event::Succeeded {
            task: id,
            worker: done.worker,
            attempt: done.attempt,
            at: t0.elapsed().as_secs_f64(),
            seconds: done.seconds,
            output,
        },
        Err(failure) => {
            let will_retry = failure.retryable() && done.attempt < max_attempts;
            if will_retry {
                // Retry next: it was among the largest when it started.
                agenda.push_front((done.work, done.attempt + 1));
            }
            Event::Failed {
                task: id,
                worker: done.worker,
                attempt: done.attempt,
                at: t0.elapsed().as_secs_f64(),
                seconds: done.seconds,
                failure,
                will_retry,
                output,
            }
        }
    }
}

/// Apply the consumer's request `msg` to the `agenda` and the running attempts; false once the
/// consumer has hung up.
fn apply_control(
    msg: Option<Control>,
    agenda: &mut VecDeque<(WorkTask, u32)>,
    running_tasks: &HashMap<(usize, usize), Task>,
    kills: &mut HashMap<(usize, usize), oneshot::Sender<()>>,
) -> bool {
    match msg {
        Some(Control::Cancel(pred)) => {
            agenda.retain(|(t, _)| !pred(&t.task));
            let doomed: Vec<(usize, usize)> = running_tasks
                .iter()
                .filter(|(_, t)| pred(t))
                .map(|(k, _)| *k)
                .collect();
            for key in doomed {
                if let Some(kill) = kills.remove(&key) {
                    let _ = kill.send(());
                }
            }
        }
        Some(Control::Drop(pred)) => {
            agenda.retain(|(t, attempt)| *attempt > 1 || !pred(&t.task));
        }
        Some(Control::Unidle(pred)) => {
            for (t, _) in agenda.iter_mut().filter(|(t, _)| pred(&t.task)) {
                t.idle = false;
            }
        }
        None => return false,
    }
    true
}

async fn sleep_until(at: Option<tokio::time::Instant>) {
    match at {
        Some(at) => tokio::time::sleep_until(at).await,
        None => std::future::pending().await,
    }
}

async fn recv_signal(s: &mut Option<tokio::signal::unix::Signal>) {
    match s {
        Some(s) => {
            s.recv().await;
        }
        None => std::future::pending().await,
    }
}

async fn stop_all(
    running: &mut JoinSet<AttemptResult>,
    kills: &mut HashMap<(usize, usize), oneshot::Sender<()>>,
) {
    for (_, kill) in kills.drain() {
        let _ = kill.send(());
    }
    // Each attempt kills its child and waits for it: no child outlives the pool.
    while running.join_next().await.is_some() {}
}

/// Runs each attempt as a POV-Ray child process, writing into the attempt's directory, then
/// reads its output back and checks it against what the task expected.
pub(super) struct Processes;

impl Attempter for Processes {
    fn attempt(&self, a: Attempt) -> Pin<Box<dyn Future<Output = Attempted> + Send>> {
        Box::pin(async move {
            let Attempt {
                work,
                dir,
                invocation,
                timeout,
                kill,
                ..
            } = a;
            let exited = run_child(&dir, invocation, timeout, kill, work.idle).await;
            let succeeded = exited.is_ok();
            // Nothing finished is wanted from a cancelled attempt but its streams.
            let expect = match exited {
                Err(Failure::Cancelled) => super::Expect::Exit,
                _ => work.expect.clone(),
            };
            let read = tokio::task::spawn_blocking(move || {
                let got = work::collect(&dir, &expect, succeeded);
                discard_images(&dir, &got.0);
                got
            })
            .await;
            match read {
                Ok((output, checked)) => Attempted {
                    output,
                    result: exited.and(checked.map_err(|why| Failure::BadOutput { why })),
                },
                Err(e) => Attempted::failed(Failure::BadOutput { why: e.to_string() }),
            }
        })
    }
}

/// The images handed back are in memory now: their files go, unless the scratch directory is
/// kept for debugging (`PIPOV_KEEP`).
fn discard_images(dir: &std::path::Path, output: &WorkOutput) {
    if std::env::var_os("PIPOV_KEEP").is_none() {
        for image in &output.images {
            let _ = std::fs::remove_file(dir.join(&image.name));
        }
    }
}

/// Run one POV-Ray child to its end, its time-out or a kill request; Ok if it exited 0.
/// `idle`: at the lowest CPU priority.
async fn run_child(
    dir: &std::path::Path,
    inv: Invocation,
    timeout: Option<Duration>,
    kill: oneshot::Receiver<()>,
    idle: bool,
) -> Result<(), Failure> {
    // Every I/O error here is about the attempt's directory.
    let spawn_error = |e: std::io::Error| Failure::Spawn {
        error: format!("{}: {e}", dir.display()),
    };
    std::fs::create_dir_all(dir).map_err(spawn_error)?;
    let stdout = std::fs::File::create(dir.join("stdout.txt")).map_err(spawn_error)?;
    let stderr = std::fs::File::create(dir.join("stderr.txt")).map_err(spawn_error)?;
    console::reserve(&stderr).map_err(|e| Failure::Spawn {
        error: format!(
            "no room for povray's console text in {}: {e}",
            dir.display()
        ),
    })?;
    let mut cmd = tokio::process::Command::new(&inv.program);
    cmd.args(&inv.args)
        .current_dir(&inv.cwd)
        .stdin(Stdio::null())
        .stdout(Stdio::from(stdout))
        .stderr(Stdio::from(stderr))
        .kill_on_drop(true)
        // Its own process group: a terminal's Ctrl-C reaches pipov, which stops the children.
        .process_group(0);
    // SAFETY: prctl and setpriority are async-signal-safe system calls on the child alone:
    // the first asks the kernel to kill the child if the thread that started it dies, so no
    // POV-Ray outlives a killed pipov; the second lowers its priority (its threads inherit it).
    unsafe {
        cmd.pre_exec(move || {
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
            if idle {
                libc::setpriority(libc::PRIO_PROCESS, 0, 19);
            }
            Ok(())
        });
    }
    let mut child = cmd.spawn().map_err(|e| Failure::Spawn {
        error: format!("{}: {e}", inv.program.display()),
    })?;
    // Taken now: once the child is reaped, `id()` is gone.
    let pid = child.id();
    if let (Some(pid), Some(scratch)) = (pid, dir.parent()) {
        super::buffer::record_child(scratch, pid);
    }
    let started = Instant::now();
    let sleep = async {
        match timeout {
            Some(t) => tokio::time::sleep(t).await,
            None => std::future::pending().await,
        }
    };
    enum End {
        Exited(std::io::Result<std::process::ExitStatus>),
        TimedOut,
        Killed,
    }
    let end = tokio::select! {
        status = child.wait() => End::Exited(status),
        _ = sleep => End::TimedOut,
        _ = kill => End::Killed,
    };
    let status = match end {
        End::Exited(status) => {
            // A child that crashed left its image buffer; one that ended well removed it.
            if let Some(pid) = pid {
                super::buffer::remove_image_buffer(pid);
            }
            status.map_err(spawn_error)?
        }
        End::TimedOut | End::Killed => {
            stop_child(&mut child).await;
            if let Some(pid) = pid {
                super::buffer::remove_image_buffer(pid);
            }
            return Err(match end {
                End::TimedOut => Failure::TimedOut {
                    seconds: timeout.map_or(started.elapsed(), |t| t).as_secs_f64(),
                },
                _ => Failure::Cancelled,
            });
        }
    };
    use std::os::unix::process::ExitStatusExt;
    if status.success() {
        return Ok(());
    }
    let text = std::fs::read(dir.join("stderr.txt")).unwrap_or_default();
    let text = String::from_utf8_lossy(&text);
    let failure = classify(status.code(), status.signal(), &text);
    Err(note_full_disk(failure, dir))
}

/// SIGTERM to the child's process group, then SIGKILL if it has not gone within a second.
async fn stop_child(child: &mut tokio::process::Child) {
    if let Some(pid) = child.id() {
        // SAFETY: plain kill(2) on the group this child leads.
        unsafe {
            libc::kill(-(pid as i32), libc::SIGTERM);
        }
        if tokio::time::timeout(Duration::from_secs(1), child.wait())
            .await
            .is_ok()
        {
            return;
        }
        unsafe {
            libc::kill(-(pid as i32), libc::SIGKILL);
        }
    }
    let _ = child.kill().await;
}

/// A pool running on a thread of its own (with its own tokio runtime), so that callers stay
/// synchronous: read `events` until it closes, send `control`, then [`Pool::join`].
pub struct Pool {
    pub events: std::sync::mpsc::Receiver<Event>,
    pub control: mpsc::UnboundedSender<Control>,
    thread: std::thread::JoinHandle<PoolOutcome>,
}

impl Pool {
    pub(super) fn start(
        tasks: Vec<WorkTask>,
        config: PoolConfig,
        build: Builder,
        attempter: Arc<dyn Attempter>,
    ) -> Pool {
        let (events_tx, events) = std::sync::mpsc::channel();
        let (control, control_rx) = mpsc::unbounded_channel();
        let thread = std::thread::spawn(move || {
            let rt = tokio::runtime::Builder::new_current_thread()
                .enable_all()
                .build()
                .expect("a tokio runtime");
            rt.block_on(run_pool(
                tasks, config, build, attempter, events_tx, control_rx,
            ))
        });
        Pool {
            events,
            control,
            thread,
        }
    }

    /// A pool whose events come from elsewhere (a farm plan's recorded results): `run` gets the
    /// events' sender and the control requests, and returns the outcome.
    pub(crate) fn from_fn(
        run: impl FnOnce(
            std::sync::mpsc::SyncSender<Event>,
            mpsc::UnboundedReceiver<Control>,
        ) -> PoolOutcome
        + Send
        + 'static,
    ) -> Pool {
        // A rendezvous: each event is taken before the next is offered, so that `run` sees
        // every control request the consumer sent while it handled the events before.
        let (events_tx, events) = std::sync::mpsc::sync_channel(0);
        let (control, control_rx) = mpsc::unbounded_channel();
        let thread = std::thread::spawn(move || run(events_tx, control_rx));
        Pool {
            events,
            control,
            thread,
        }
    }

    /// Wait for the pool to end (after `events` closed).
    pub fn join(self) -> PoolOutcome {
        self.thread.join().expect("the pool thread does not panic")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn task(id: usize) -> Task {
        Task {
            id,
            frames: None,
            window: None,
            weight: 1,
        }
    }

    /// One POV-Ray process at a time, one attempt per task, `program` standing in for POV-Ray.
    fn one_worker(scratch: PathBuf, program: &str) -> PoolConfig {
        PoolConfig {
            jobs: 1,
            max_attempts: 1,
            task_timeout: None,
            scratch,
            stagger: Duration::ZERO,
            worker: WorkerArgs {
                povray: program.into(),
                cwd: std::env::temp_dir(),
                user_args: Vec::new(),
                animation: false,
            },
        }
    }

    /// A stand-in worker (`sleep`) for the pool's bookkeeping; task 0's first attempt fails at
    /// once (`false`).
    fn start(tasks: Vec<Task>) -> Pool {
        let scratch = tempfile::tempdir().expect("a temp dir").keep();
        let build: Builder = Arc::new(move |_: &WorkTask, dir: &std::path::Path| Invocation {
            program: if dir.ends_with("t0-a1") {
                "false".into()
            } else {
                "sleep".into()
            },
            args: vec!["0.3".into()],
            cwd: std::env::temp_dir(),
        });
        let config = PoolConfig {
            max_attempts: 2,
            ..one_worker(scratch, "sleep")
        };
        let tasks = tasks
            .into_iter()
            .map(|t| WorkTask::frames(t, super::super::Expect::Exit))
            .collect();
        Pool::start(tasks, config, build, Arc::new(Processes))
    }

    #[test]
    fn drop_removes_queued_tasks_but_not_running_or_retried_ones() {
        let pool = start((0..6).map(task).collect());
        let mut succeeded = Vec::new();
        let mut started = Vec::new();
        for event in pool.events.iter() {
            match event {
                Event::Started { task, .. } => started.push(task),
                // Task 0 crashed once and waits for its retry, at the front of the agenda.
                Event::Failed { task: 0, .. } => {
                    let _ = pool.control.send(Control::Drop(Box::new(|t| t.id != 2)));
                }
                Event::Succeeded { task, .. } => succeeded.push(task),
                _ => {}
            }
        }
        assert_eq!(pool.join(), PoolOutcome::Finished);
        succeeded.sort();
        // The request arrives while task 0's retry sleeps: 1, 3, 4 and 5 never run.
        assert_eq!(succeeded, vec![0, 2]);
        assert_eq!(started, vec![0, 0, 2]);
    }

    #[test]
    fn idle_tasks_run_at_the_lowest_priority_until_lifted_from_the_queue() {
        let scratch = tempfile::tempdir().expect("a temp dir");
        // Each attempt prints its niceness, after task 0 has waited for the request below.
        let build: Builder = Arc::new(|w: &WorkTask, _: &std::path::Path| Invocation {
            program: "sh".into(),
            args: vec![
                "-c".into(),
                format!("sleep {}; nice", if w.task.id == 0 { "0.5" } else { "0" }),
            ],
            cwd: std::env::temp_dir(),
        });
        let config = one_worker(scratch.path().to_path_buf(), "sh");
        let tasks = (0..3)
            .map(|k| WorkTask {
                idle: true,
                ..WorkTask::frames(task(k), super::super::Expect::Exit)
            })
            .collect();
        let pool = Pool::start(tasks, config, build, Arc::new(Processes));
        let _ = pool.control.send(Control::Unidle(Box::new(|t| t.id == 2)));
        let succeeded = pool
            .events
            .iter()
            .filter(|e| matches!(e, Event::Succeeded { .. }))
            .count();
        assert_eq!((pool.join(), succeeded), (PoolOutcome::Finished, 3));
        let nice = |k: usize| {
            let out = std::fs::read_to_string(scratch.path().join(format!("t{k}-a1/stdout.txt")));
            out.expect("the attempt's stdout").trim().to_string()
        };
        // SAFETY: getpriority only reads this process's niceness.
        let own = unsafe { libc::getpriority(libc::PRIO_PROCESS, 0) };
        assert_eq!(
            [nice(0), nice(1), nice(2)],
            ["19".to_string(), "19".into(), own.to_string()]
        );
    }
}
