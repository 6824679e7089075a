//! One timed run of a contender: its processes started directly (never through a shell), at most
//! `at_once` at a time, and their wall time and CPU time (user and system of them and every
//! descendant they waited for, from `getrusage(RUSAGE_CHILDREN)` before and after).
//!
//! SIGINT and SIGTERM do not end the bench at once: they are handed on to the running children,
//! which stop as they do on an interrupt (pipov puts back what it had not finished), and the bench
//! waits for them before it reports the interrupt.

use std::fs::File;
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicI32, Ordering};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use super::BenchError;
use super::contender::Launch;
use crate::report::json::children_cpu_seconds;
use crate::run::Invocation;

/// What one run of a contender took.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunTimes {
    pub wall_seconds: f64,
    pub cpu_seconds: f64,
    /// Wall seconds of each process that rendered one frame (the frame-parallel peer).
    #[serde(skip)]
    pub frame_seconds: Vec<(i64, f64)>,
}

/// How often a run looks for a process that ended, or an interrupt.
const POLL: Duration = Duration::from_millis(10);

/// The signal that asked the bench to stop (0: none yet).
static STOP_SIGNAL: AtomicI32 = AtomicI32::new(0);

extern "C" fn note_signal(signal: libc::c_int) {
    STOP_SIGNAL.store(signal, Ordering::SeqCst);
}

/// From now on SIGINT and SIGTERM are noted, not fatal: [`run`] hands them on to its children.
/// (A handler, unlike an ignored signal, is not inherited by the programs the bench starts.)
pub fn catch_interrupts() {
    let handler = note_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

fn stop_signal() -> Option<i32> {
    match STOP_SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

/// An interrupt error if SIGINT or SIGTERM arrived while the bench did `during` (no child ran).
pub fn check_interrupt(during: impl Fn() -> String) -> Result<(), BenchError> {
    match stop_signal() {
        Some(_) => Err(BenchError::Interrupted { during: during() }),
        None => Ok(()),
    }
}

/// Run `launch` to its end; every process's standard error goes to `log` (appended, so that a
/// failure can quote it). `name` names the contender in errors.
pub fn run(launch: &Launch, log: &Path, name: &str) -> Result<RunTimes, BenchError> {
    let log_file = File::create(log).map_err(|source| BenchError::Write {
        path: log.to_path_buf(),
        source,
    })?;
    let cpu_before = children_cpu_seconds();
    let started = Instant::now();
    let mut pending = launch.invocations.iter().zip(&launch.frames);
    let mut running: Vec<(Child, Option<i64>, Instant)> = Vec::new();
    let mut frame_seconds = Vec::new();
    let mut failed: Option<ExitStatus> = None;
    let mut handed_on = false;
    loop {
        if let Some(signal) = stop_signal()
            && !handed_on
        {
            handed_on = true;
            for (child, _, _) in &running {
                // SAFETY: kill only sends a signal, to a child not yet waited for.
                unsafe { libc::kill(child.id() as libc::pid_t, signal) };
            }
        }
        while failed.is_none() && !handed_on && running.len() < launch.at_once.max(1) {
            let Some((inv, frame)) = pending.next() else {
                break;
            };
            let child = spawn(inv, &log_file).map_err(|source| BenchError::Spawn {
                program: inv.program.clone(),
                source,
            })?;
            running.push((child, *frame, Instant::now()));
        }
        if running.is_empty() {
            break;
        }
        let mut i = 0;
        let mut any_ended = false;
        while i < running.len() {
            match running[i].0.try_wait().transpose() {
                None => i += 1,
                Some(status) => {
                    let (_, frame, at) = running.swap_remove(i);
                    let status = status.map_err(|source| BenchError::Spawn {
                        program: launch.invocations[0].program.clone(),
                        source,
                    })?;
                    if let Some(frame) = frame {
                        frame_seconds.push((frame, at.elapsed().as_secs_f64()));
                    }
                    if !status.success() && failed.is_none() {
                        failed = Some(status);
                    }
                    any_ended = true;
                }
            }
        }
        if !any_ended {
            std::thread::sleep(POLL);
        }
    }
    let wall_seconds = started.elapsed().as_secs_f64();
    if handed_on {
        return Err(BenchError::Interrupted {
            during: format!("the run of {name}"),
        });
    }
    if let Some(status) = failed {
        return Err(BenchError::failed(name, status, log));
    }
    frame_seconds.sort_by_key(|&(f, _)| f);
    Ok(RunTimes {
        wall_seconds,
        cpu_seconds: (children_cpu_seconds() - cpu_before).max(0.0),
        frame_seconds,
    })
}

/// Start `inv` with no input, its output discarded and its standard error into `log`. A child
/// dies with the bench (a parent-death signal), as pipov's own workers do.
fn spawn(inv: &Invocation, log: &File) -> std::io::Result<Child> {
    let mut cmd = Command::new(&inv.program);
    cmd.args(&inv.args)
        .current_dir(&inv.cwd)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(log.try_clone()?);
    // SAFETY: prctl is async-signal-safe and touches nothing of the parent's.
    unsafe {
        cmd.pre_exec(|| {
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
            Ok(())
        });
    }
    cmd.spawn()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sh(script: &str) -> Invocation {
        Invocation {
            program: "/bin/sh".into(),
            args: vec!["-c".into(), script.into()],
            cwd: "/".into(),
        }
    }

    #[test]
    fn runs_at_once_and_counts_their_cpu() {
        let dir = tempfile::tempdir().unwrap();
        let launch = Launch {
            invocations: (0..4)
                .map(|_| sh("i=0; while [ $i -lt 20000 ]; do i=$((i+1)); done"))
                .collect(),
            at_once: 4,
            frames: (1..=4).map(Some).collect(),
        };
        let t = run(&launch, &dir.path().join("log"), "busy").unwrap();
        assert_eq!(t.frame_seconds.len(), 4);
        assert!(t.cpu_seconds > 0.0, "{t:?}");
        assert!(t.wall_seconds > 0.0);
    }

    #[test]
    fn a_failure_quotes_the_standard_error() {
        let dir = tempfile::tempdir().unwrap();
        let launch = Launch {
            invocations: vec![sh("echo 'Parse Error: no' >&2; exit 1")],
            at_once: 1,
            frames: vec![None],
        };
        let e = run(&launch, &dir.path().join("log"), "stock").unwrap_err();
        let text = e.to_string();
        assert!(
            text.contains("stock") && text.contains("Parse Error: no"),
            "{text}"
        );
    }
}
