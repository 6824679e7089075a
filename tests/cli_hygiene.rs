//! The command line as a careful user meets it: closed pipes, destinations that cannot be
//! written, validation of pipov's own options, progress and mode text, what POV-Ray's failures
//! say, private scratch directories and POV-Ray's render state files.

mod common;

use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::{Command, Output, Stdio};

use common::*;

/// Tiny renders: 32x24, two frames.
const TINY: [&str; 3] = ["+W32", "+H24", "+KFF2"];

fn tiny(d: &Path, args: &[&str]) -> Output {
    let mut a: Vec<&str> = args.to_vec();
    a.extend(TINY);
    pipov(d, &a)
}

/// Run pipov with standard output a pipe whose reader is gone before pipov writes (closed
/// before pipov starts, so that no timing can let a write through).
fn with_closed_stdout(d: &Path, args: &[&str]) -> Output {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    Command::new(pipov_bin())
        .args(args)
        .current_dir(d)
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap()
}

#[test]
fn a_closed_stdout_ends_quietly_with_sigpipe_s_status() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    for args in [
        vec!["analyze", "orbit.ini"],
        vec!["analyze", "orbit.ini", "--json"],
        vec!["options", "orbit.ini"],
        // Frames to standard output, as `povray +O- | head -c 10` would.
        vec![
            "orbit.ini",
            "+W32",
            "+H24",
            "+KFF2",
            "+O-",
            "--mode",
            "complete",
        ],
        vec![
            "verify",
            "orbit.ini",
            "+W32",
            "+H24",
            "+KFF2",
            "--json",
            "--no-render",
        ],
    ] {
        let r = with_closed_stdout(d, &args);
        let text = stderr(&r);
        assert_eq!(r.status.code(), Some(141), "{args:?}: {text}");
        assert!(!text.contains("panicked"), "{args:?}: {text}");
        assert!(!text.contains("error"), "{args:?}: {text}");
    }
}

/// A closed pipe ends every mode where it is found: auto's estimate, which writes the first
/// frames, does not take it for a failure of its own and render every frame completely
/// again into the same closed pipe, nor does incremental rendering.
#[test]
fn a_closed_stdout_ends_auto_and_incremental_runs_without_a_fallback() {
    let dir = copy_scene("scenes/matrix/mirror-only");
    let d = dir.path();
    for mode in ["auto", "incremental"] {
        let r = with_closed_stdout(
            d,
            &[
                "mirror-only.ini",
                "+KFF12",
                "-A",
                "+W96",
                "+H72",
                "+O-",
                "--mode",
                mode,
            ],
        );
        let text = stderr(&r);
        assert_eq!(r.status.code(), Some(141), "{mode}: {text}");
        for said in ["failed", "error", "Broken pipe"] {
            assert!(!text.contains(said), "{mode}: {said:?} in {text}");
        }
    }
}

#[test]
fn a_report_that_cannot_be_written_fails_before_rendering_and_names_its_path() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let r = tiny(d, &["orbit.ini", "--report", "/nonexistent/r.json"]);
    assert_eq!(r.status.code(), Some(1));
    let text = stderr(&r);
    assert!(text.contains("/nonexistent/r.json"), "{text}");
    assert!(!text.contains("frame(s):"), "nothing planned: {text}");
    assert!(images(d).is_empty(), "{:?}", images(d));
}

#[test]
fn a_missing_output_directory_fails_at_once_like_stock() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let s = run_povray(
        Command::new("povray")
            .args(["orbit.ini", "+W32", "+H24", "+KFF2", "-D", "+Onodir/x.png"])
            .current_dir(d),
    );
    assert_eq!(s.status.code(), Some(1), "stock fails");
    assert!(!d.join("nodir").exists(), "stock creates no directory");
    let r = tiny(d, &["orbit.ini", "+Onodir/x.png", "--report", "r.json"]);
    assert_eq!(r.status.code(), Some(1));
    let text = stderr(&r);
    assert!(text.contains("nodir: no such directory"), "{text}");
    assert!(!text.contains("frame(s):"), "nothing planned: {text}");
    assert!(!d.join("nodir").exists());
    // The report is written whatever the outcome.
    let rep: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("r.json")).unwrap()).unwrap();
    assert_eq!(rep["outcome"], "failed");
    assert!(rep["error"].as_str().unwrap().contains("nodir"), "{rep}");
}

#[test]
fn pipov_s_own_options_are_validated_alike() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    for (args, expected) in [
        (vec!["--attempts", "0"], "at least 1"),
        (vec!["--jobs", "0"], "at least 1"),
        (vec!["--jobs", "-1"], "-1 is negative"),
        (vec!["--jobs=-1"], "-1 is negative"),
        (
            vec!["--task-timeout", "-2"],
            "not a positive number of seconds",
        ),
        (
            vec!["--static", "clock", "--dynamic", "clock"],
            "'clock' is named by both --static and --dynamic",
        ),
    ] {
        let mut a = vec!["render", "orbit.ini"];
        a.extend(args.iter().copied());
        let r = tiny(d, &a);
        let text = stderr(&r);
        assert_eq!(r.status.code(), Some(1), "{args:?}: {text}");
        assert!(text.contains(expected), "{args:?}: {text}");
        assert!(
            !text.contains("'-- "),
            "no advice to hand it to POV-Ray: {text}"
        );
        assert!(images(d).is_empty(), "{args:?}");
    }
}

#[test]
fn an_unknown_subcommand_is_named_with_the_list() {
    let dir = copy_scene("scenes/test/orbit");
    let r = pipov(dir.path(), &["rendr", "orbit.ini"]);
    assert_eq!(r.status.code(), Some(1));
    let text = stderr(&r);
    assert!(text.contains("unknown subcommand 'rendr'"), "{text}");
    assert!(text.contains("did you mean 'render'"), "{text}");
    assert!(text.contains("analyze"), "{text}");
    // A bare name POV-Ray finds as a scene (`povray orbit` renders orbit.pov) still renders.
    let r = tiny(dir.path(), &["orbit", "--mode", "complete"]);
    assert!(r.status.success(), "{}", stderr(&r));
}

#[test]
fn render_help_says_povray_s_arguments_follow() {
    let dir = copy_scene("scenes/test/orbit");
    for sub in ["render", "verify", "analyze"] {
        let r = pipov(dir.path(), &[sub, "--help"]);
        assert!(r.status.success());
        let text = String::from_utf8_lossy(&r.stdout);
        assert!(
            text.contains(&format!("Usage: pipov {sub} [OPTIONS] [POVRAY_ARGS]...")),
            "{text}"
        );
        assert!(text.contains("POV-Ray's own arguments"), "{text}");
    }
}

#[test]
fn the_header_counts_the_workers_that_run() {
    let dir = copy_scene("scenes/test/orbit");
    let r = tiny(
        dir.path(),
        &["orbit.ini", "--jobs", "100000", "--mode", "complete"],
    );
    let text = stderr(&r);
    assert!(r.status.success(), "{text}");
    assert!(!text.contains("100000"), "{text}");
    // Two frames on two cores or more: at most 4 half-frame tasks.
    let header = text.lines().find(|l| l.contains("frame(s):")).unwrap();
    let tasks: usize = header.split_whitespace().nth(3).unwrap().parse().unwrap();
    assert!(
        header.contains(&format!("on {tasks} worker(s)")),
        "{header}"
    );
}

#[test]
fn a_radiosity_scene_under_incremental_mode_announces_complete_rendering() {
    let dir = copy_scene("scenes/matrix/radiosity");
    let r = tiny(dir.path(), &["radiosity.ini", "--mode", "incremental"]);
    let text = stderr(&r);
    assert!(r.status.success(), "{text}");
    assert!(text.contains("Complete mode"), "{text}");
    assert!(!text.contains("Incremental mode"), "{text}");
    assert!(
        text.contains("rendering completely, not incrementally: not window-invariant: radiosity"),
        "{text}"
    );
}

#[test]
fn analyze_says_what_render_does() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let modes = |extra: &[&str]| -> Vec<(String, String)> {
        let mut a = vec!["analyze", "orbit.ini", "--json"];
        a.extend_from_slice(extra);
        let r = pipov(d, &a);
        assert!(r.status.success(), "{}", stderr(&r));
        let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
        v["frames"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| {
                (
                    f["mode"].as_str().unwrap().to_string(),
                    f["reason"].as_str().unwrap_or("").to_string(),
                )
            })
            .collect()
    };
    // 4 antialiased frames: too few to pay for the reference and the sample renders on any
    // number of cores, so auto renders them completely without estimating.
    let auto = modes(&["+KFF4"]);
    assert_eq!(auto.len(), 4);
    assert!(
        auto.iter()
            .all(|(m, why)| m == "complete" && why.contains("too few")),
        "{auto:?}"
    );
    // 48 frames: auto decides at run time.
    let long = modes(&["+KFF48"]);
    assert!(
        long.iter()
            .all(|(m, why)| m == "auto" && why.contains("at run time")),
        "{long:?}"
    );
    assert!(
        modes(&["--mode", "incremental"])
            .iter()
            .all(|(m, _)| m == "incremental")
    );
    assert!(
        modes(&["--mode", "complete"])
            .iter()
            .all(|(m, _)| m == "complete")
    );
}

#[test]
fn a_time_out_is_reported_as_given() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let state = d.join("fault-state");
    std::fs::create_dir_all(&state).unwrap();
    let fake = repo().join("tests/support/fault-povray");
    let r = Command::new(pipov_bin())
        .args([
            "orbit.ini",
            "+W32",
            "+H24",
            "+KFF1",
            "--attempts",
            "1",
            "--task-timeout",
            "0.5",
            &format!("--povray={}", fake.display()),
        ])
        .current_dir(d)
        .env("FAULT", "hang")
        .env("FAULT_TIMES", "1000")
        .env("FAULT_STATE", &state)
        .output()
        .unwrap();
    let text = stderr(&r);
    assert_eq!(r.status.code(), Some(1), "{text}");
    assert!(text.contains("ran over 0.5 s"), "{text}");
}

#[test]
fn scratch_directories_are_private() {
    let dir = copy_scene("scenes/test/orbit");
    let r = Command::new(pipov_bin())
        .args(["orbit.ini", "+W32", "+H24", "+KFF1", "--mode", "complete"])
        .current_dir(dir.path())
        .env("PIPOV_KEEP", "1")
        .output()
        .unwrap();
    let text = stderr(&r);
    assert!(r.status.success(), "{text}");
    let scratch = text
        .lines()
        .find_map(|l| l.strip_prefix("scratch "))
        .expect("the kept scratch directory is named");
    let mode = std::fs::metadata(scratch).unwrap().permissions().mode();
    std::fs::remove_dir_all(scratch).unwrap();
    assert_eq!(mode & 0o777, 0o700, "{scratch}");
}

#[test]
fn a_frame_s_render_state_file_goes_when_the_frame_is_written_as_with_stock() {
    for who in ["stock", "pipov"] {
        let dir = copy_scene("scenes/test/orbit");
        let d = dir.path();
        // What an interrupted stock `+C` run leaves.
        std::fs::write(d.join("orbit2.pov-state"), b"state").unwrap();
        let r = if who == "stock" {
            run_povray(
                Command::new("povray")
                    .args(["orbit.ini", "+W32", "+H24", "+KFF2", "-D", "+C"])
                    .current_dir(d),
            )
        } else {
            tiny(d, &["orbit.ini", "+C", "--mode", "complete"])
        };
        assert!(r.status.success(), "{who}: {}", stderr(&r));
        assert_eq!(images(d), ["orbit1.png", "orbit2.png"], "{who}");
        assert!(!d.join("orbit2.pov-state").exists(), "{who}");
    }
}

/// A tmpfs of `kib` KiB at `dir`, unmounted when dropped (needs root, as in CI).
struct SmallDisk(std::path::PathBuf);

impl SmallDisk {
    fn mount(dir: &Path, kib: u32) -> Option<SmallDisk> {
        std::fs::create_dir_all(dir).unwrap();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={kib}k"), "tmpfs"])
            .arg(dir)
            .output()
            .is_ok_and(|o| o.status.success());
        ok.then(|| SmallDisk(dir.to_path_buf()))
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn a_full_scratch_disk_shows_povray_s_reason_and_is_not_retried() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    // Not about POV-Ray: only root can mount the small disk this needs (CI runs as root), so a
    // run as another user skips it rather than fail.
    let Some(disk) = SmallDisk::mount(&d.join("small"), 256) else {
        eprintln!("skipped: cannot mount a tmpfs (not root)");
        return;
    };
    // Leave 80 KiB: room for the console text, not for the frame and its state file.
    std::fs::write(disk.0.join("fill"), vec![0u8; 176 * 1024]).unwrap();
    let r = Command::new(pipov_bin())
        .args(["orbit.ini", "+KFF2", "--mode", "complete", "--jobs", "1"])
        .current_dir(d)
        .env("TMPDIR", &disk.0)
        .output()
        .unwrap();
    let text = stderr(&r);
    assert_eq!(r.status.code(), Some(1), "{text}");
    assert!(text.contains("Cannot access data in file."), "{text}");
    assert!(text.contains("no space left"), "{text}");
    assert!(!text.contains("retrying"), "{text}");
}
