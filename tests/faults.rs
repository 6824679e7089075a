//! Faults: crashed, hung and garbled workers (a stand-in povray injects them), a missing povray,
//! bad options, and interruption. Every good outcome is checked against stock POV-Ray.

mod common;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use common::*;

fn stock_orbit(d: &Path) {
    let s = stock(d, &["orbit.ini", "+KFF4"], &d.join("stock"), false);
    assert!(s.status.success());
}

#[test]
fn a_crashed_worker_is_retried() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let r = fault_run(&[], d, "crash", 1, &[]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(stderr(&r).contains("retrying"), "{}", stderr(&r));
    stock_orbit(d);
    assert_same_frames(d, &d.join("stock"));
}

#[test]
fn a_worker_that_keeps_crashing_fails_the_run_cleanly() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    std::fs::write(d.join("orbit2.png"), b"an earlier frame").unwrap();
    let r = fault_run(&[], d, "crash", 1000, &["--attempts", "2"]);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    let text = stderr(&r);
    assert!(text.contains("frame 1"), "{text}");
    assert!(text.contains("signal 11"), "{text}");
    assert_eq!(
        std::fs::read(d.join("orbit2.png")).unwrap(),
        b"an earlier frame"
    );
    assert!(leftovers(d).is_empty());
}

#[test]
fn a_hung_worker_is_killed_and_retried() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let started = Instant::now();
    let r = fault_run(&[], d, "hang", 1, &["--task-timeout", "4"]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(started.elapsed() < Duration::from_secs(60));
    assert!(stderr(&r).contains("killed"), "{}", stderr(&r));
    stock_orbit(d);
    assert_same_frames(d, &d.join("stock"));
}

#[test]
fn garbage_output_is_retried_then_fails() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let r = fault_run(&[], d, "garbage", 2, &[]);
    assert!(r.status.success(), "{}", stderr(&r));
    stock_orbit(d);
    assert_same_frames(d, &d.join("stock"));

    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let r = fault_run(&[], d, "garbage", 1000, &[]);
    assert_eq!(r.status.code(), Some(1));
    assert!(stderr(&r).contains("unusable"), "{}", stderr(&r));
    assert!(
        images(d).is_empty(),
        "no frame from garbage: {:?}",
        images(d)
    );
}

#[test]
fn missing_povray_names_the_package() {
    let dir = copy_scene("scenes/test/orbit");
    let r = pipov(
        dir.path(),
        &["orbit.ini", "--povray", "/nonexistent/povray"],
    );
    assert_eq!(r.status.code(), Some(1));
    assert!(
        stderr(&r).contains("apt-get install povray"),
        "{}",
        stderr(&r)
    );
}

#[test]
fn unknown_option_is_rejected_by_name() {
    let dir = copy_scene("scenes/test/orbit");
    let r = pipov(dir.path(), &["render", "orbit.ini", "--frobnicate"]);
    assert_ne!(r.status.code(), Some(0));
    assert!(stderr(&r).contains("--frobnicate"), "{}", stderr(&r));
    assert!(images(dir.path()).is_empty());
}

#[test]
fn sigint_stops_every_child_and_leaves_no_partial_frame() {
    interrupt_with(libc::SIGINT);
}

#[test]
fn sigterm_stops_every_child_and_leaves_no_partial_frame() {
    interrupt_with(libc::SIGTERM);
}

fn interrupt_with(signal: i32) {
    let dir = copy_scene("scenes/demo");
    let d = dir.path().canonicalize().unwrap();
    std::fs::write(d.join("demo24.png"), b"an earlier frame").unwrap();
    let mut child = Command::new(pipov_bin())
        .args(["demo.ini", "+W640", "+H480", "--jobs", "4"])
        .current_dir(&d)
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(2500));
    assert!(processes_in(&d).len() > 1, "povray workers are running");
    unsafe {
        libc::kill(child.id() as i32, signal);
    }
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(2));
    std::thread::sleep(Duration::from_millis(300));
    assert!(processes_in(&d).is_empty(), "{:?}", processes_in(&d));
    assert_at_most_the_manifest_left(&d);
    assert_eq!(
        std::fs::read(d.join("demo24.png")).unwrap(),
        b"an earlier frame"
    );
    // Every frame that is there is whole.
    for name in images(&d) {
        if name != "demo24.png" {
            pipov::image::read_frame(&d.join(&name)).unwrap();
        }
    }
}

/// SIGINT in incremental mode (and under auto, whose estimate renders the first frames): the
/// frames finished before the interrupt stay, whole and equal to stock's, and the report lists
/// exactly the frames on disk.
fn interrupt_keeps_the_frames_finished(mode: &str) {
    let dir = copy_scene("scenes/demo");
    let d = dir.path().canonicalize().unwrap();
    let out = d.join("ours");
    std::fs::create_dir_all(&out).unwrap();
    let o = format!("+O{}/", out.display());
    let args = ["demo.ini", "+W160", "+H120", "+KFF40"];
    let mut child = Command::new(pipov_bin())
        .args(args)
        .args([
            o.as_str(),
            "--mode",
            mode,
            "--report",
            "run.json",
            "--quiet",
        ])
        .current_dir(&d)
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while images(&out).len() < 3 && t0.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(20));
    }
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    let status = child.wait().unwrap();
    let kept = images(&out);
    assert_eq!(
        status.code(),
        Some(2),
        "{mode}: finished before the interrupt"
    );
    assert!(kept.len() >= 3, "{mode}: {kept:?}");
    assert!(kept.len() < 40, "{mode}: every frame was written");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("run.json")).unwrap()).unwrap();
    let mut listed: Vec<String> = report["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            let p = f["path"].as_str().unwrap();
            Path::new(p)
                .file_name()
                .unwrap()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    listed.sort();
    assert_eq!(listed, kept, "{mode}: the report lists what is on disk");
    let s = stock(&d, &args, &d.join("stock"), true);
    assert!(s.status.success(), "{}", stderr(&s));
    for name in &kept {
        let c = pipov::image::compare(&out.join(name), &d.join("stock").join(name)).unwrap();
        assert_eq!(c.differing_pixels, 0, "{mode} {name}: {c:?}");
    }
}

#[test]
fn an_interrupt_keeps_the_frames_finished_in_incremental_mode() {
    interrupt_keeps_the_frames_finished("incremental");
}

#[test]
fn an_interrupt_keeps_the_frames_finished_under_auto() {
    interrupt_keeps_the_frames_finished("auto");
}

/// An image too large for the machine (POV-Ray's whole-image buffer in /tmp per process, and
/// pipov's decoded frames) is refused before any POV-Ray process starts, with the figures.
#[test]
fn an_image_too_large_for_the_machine_is_refused_before_rendering() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    std::fs::write(d.join("orbit1.png"), b"an earlier frame").unwrap();
    let t0 = Instant::now();
    let r = pipov(d, &["orbit.ini", "+W100000", "+H100000", "+KFF2"]);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    let text = stderr(&r);
    assert!(text.contains("100000x100000"), "{text}");
    assert!(text.contains("buffer in /tmp"), "{text}");
    assert!(
        t0.elapsed() < Duration::from_secs(5),
        "it started rendering"
    );
    assert_eq!(
        std::fs::read(d.join("orbit1.png")).unwrap(),
        b"an earlier frame"
    );
}
