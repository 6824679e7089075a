//! Every POV-Ray command line pipov starts is built here: the user's arguments verbatim, so that
//! POV-Ray resolves them itself, followed by pipov's overrides (later arguments win in POV-Ray).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::plan::Task;

/// A program with its arguments and working directory; started directly, never through a shell.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Invocation {
    pub program: PathBuf,
    pub args: Vec<String>,
    pub cwd: PathBuf,
}

/// What every worker of one run shares.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WorkerArgs {
    pub povray: PathBuf,
    /// The directory POV-Ray runs in: the one pipov was started in, as in a stock run.
    pub cwd: PathBuf,
    /// The user's POV-Ray arguments, verbatim.
    pub user_args: Vec<String>,
    /// The scene is an animation: frame tasks pass `+SF/+EF`.
    pub animation: bool,
}

/// The file, relative to the task's output directory, that receives POV-Ray's debug stream.
pub const DEBUG_FILE: &str = "debug.txt";
/// The file, relative to the task's output directory, that receives POV-Ray's warning stream.
pub const WARNING_FILE: &str = "warning.txt";

/// No display or pause, no continue-trace in a fresh directory; images always to files in
/// `out_dir` (a directory, so POV-Ray names them as in a stock run).
fn push_output_overrides(args: &mut Vec<String>, out_dir: &Path) {
    args.push("-D".into());
    args.push("-P".into());
    args.push("-C".into());
    args.push("Output_to_File=on".into());
    let mut out = out_dir.as_os_str().to_string_lossy().into_owned();
    if !out.ends_with('/') {
        out.push('/');
    }
    args.push(format!("+O{out}"));
}

/// The command line for one attempt at `task`, writing its images into `out_dir`; a pass's own
/// arguments (`pass_args`: its input file, probe settings) come last.
pub fn worker_invocation(
    w: &WorkerArgs,
    task: &Task,
    pass_args: &[String],
    out_dir: &Path,
) -> Invocation {
    let mut args = w.user_args.clone();
    push_output_overrides(&mut args, out_dir);
    // POV-Ray accepts stream files only as plain names inside the output directory.
    args.push(format!("Debug_File={DEBUG_FILE}"));
    args.push(format!("Warning_File={WARNING_FILE}"));
    // One thread per process, whatever `--jobs` and the cores: stock POV-Ray with several
    // threads is not repeatable on some scenes (docs/DESIGN.md, "Threads"), so no worker is
    // given more, and the user's own `+WT` is overridden.
    args.push("+WT1".into());
    if w.animation
        && let Some(frames) = task.frames
    {
        args.push(format!("+SF{}", frames.first));
        args.push(format!("+EF{}", frames.last));
    }
    if let Some(win) = task.window {
        // Whole pixel numbers >= 1 are read as pixels, except an end of exactly 1 (a fraction).
        // The planner's windows never end on row or column 1 unless the image is that small.
        args.push(format!("+SR{}", win.start_row));
        args.push(format!("+ER{}", win.end_row));
        args.push(format!("+SC{}", win.start_col));
        args.push(format!("+EC{}", win.end_col));
    }
    args.extend(pass_args.iter().cloned());
    Invocation {
        program: w.povray.clone(),
        args,
        cwd: w.cwd.clone(),
    }
}

/// The reference run for `verify`: stock `povray` with the user's arguments, writing into
/// `out_dir`, with `+WT1` where only a single-threaded stock run is repeatable.
pub fn stock_invocation(
    povray: &Path,
    cwd: &Path,
    user_args: &[String],
    out_dir: &Path,
    single_thread: bool,
) -> Invocation {
    let mut args = user_args.to_vec();
    push_output_overrides(&mut args, out_dir);
    if single_thread {
        args.push("+WT1".into());
    }
    Invocation {
        program: povray.to_path_buf(),
        args,
        cwd: cwd.to_path_buf(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::{FrameRange, Window};

    fn setup() -> WorkerArgs {
        WorkerArgs {
            povray: "/usr/bin/povray".into(),
            cwd: "/home/u/anim".into(),
            user_args: vec!["scene.ini".into(), "+W64".into(), "-j".into()],
            animation: true,
        }
    }

    #[test]
    fn user_args_first_then_overrides() {
        let task = Task {
            id: 3,
            frames: Some(FrameRange { first: 7, last: 7 }),
            window: Some(Window {
                start_row: 33,
                end_row: 48,
                start_col: 1,
                end_col: 64,
            }),
            weight: 1,
        };
        let inv = worker_invocation(&setup(), &task, &["+Ip.pov".into()], Path::new("/tmp/p/t3"));
        assert_eq!(inv.program, PathBuf::from("/usr/bin/povray"));
        assert_eq!(inv.cwd, PathBuf::from("/home/u/anim"));
        assert_eq!(
            inv.args,
            [
                "scene.ini",
                "+W64",
                "-j",
                "-D",
                "-P",
                "-C",
                "Output_to_File=on",
                "+O/tmp/p/t3/",
                "Debug_File=debug.txt",
                "Warning_File=warning.txt",
                "+WT1",
                "+SF7",
                "+EF7",
                "+SR33",
                "+ER48",
                "+SC1",
                "+EC64",
                "+Ip.pov"
            ]
        );
    }

    #[test]
    fn stock_reference_keeps_everything_but_the_output_place() {
        let inv = stock_invocation(
            Path::new("povray"),
            Path::new("/w"),
            &["a.ini".to_string(), "+A0.1".to_string()],
            Path::new("/tmp/stock"),
            true,
        );
        assert_eq!(
            inv.args,
            [
                "a.ini",
                "+A0.1",
                "-D",
                "-P",
                "-C",
                "Output_to_File=on",
                "+O/tmp/stock/",
                "+WT1"
            ]
        );
        let inv = stock_invocation(
            Path::new("povray"),
            Path::new("/w"),
            &[],
            Path::new("/s/"),
            false,
        );
        assert_eq!(inv.args.last().unwrap(), "+O/s/");
    }

    #[test]
    fn a_still_gets_no_frame_switches() {
        let mut w = setup();
        w.animation = false;
        let task = Task {
            id: 0,
            frames: None,
            window: None,
            weight: 1,
        };
        let inv = worker_invocation(&w, &task, &[], Path::new("/tmp/p/t0/"));
        assert!(inv.args.contains(&"+O/tmp/p/t0/".to_string()));
        assert!(inv.args.contains(&"+WT1".to_string()));
        assert!(
            !inv.args
                .iter()
                .any(|a| a.starts_with("+SF") || a.starts_with("+SR"))
        );
    }

    #[test]
    fn every_worker_has_one_thread_whatever_the_user_asked() {
        let mut w = setup();
        w.user_args.push("+WT8".into());
        w.user_args.push("Work_Threads=4".into());
        let tasks = [
            Task {
                id: 0,
                frames: Some(FrameRange { first: 1, last: 9 }),
                window: None,
                weight: 1,
            },
            Task {
                id: 1,
                frames: Some(FrameRange { first: 2, last: 5 }),
                window: Some(Window {
                    start_row: 33,
                    end_row: 64,
                    start_col: 33,
                    end_col: 64,
                }),
                weight: 1,
            },
            Task {
                id: 2,
                frames: None,
                window: None,
                weight: 1,
            },
        ];
        for task in &tasks {
            let inv = worker_invocation(&w, task, &[], Path::new("/tmp/p/t"));
            let threads: Vec<&String> = inv
                .args
                .iter()
                .filter(|a| a.starts_with("+WT") || a.starts_with("Work_Threads"))
                .collect();
            // POV-Ray lets the last one win.
            assert_eq!(threads.last().map(|s| s.as_str()), Some("+WT1"), "{task:?}");
        }
    }
}
