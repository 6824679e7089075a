//! `--resume`: frames an earlier run of the same job committed are kept only if their files are
//! the ones recorded in `.pipov/manifest.json` (which every run keeps while it runs); the rest
//! are rendered, and every frame equals stock's. A changed job is refused, naming what changed,
//! unless `--restart`; a manifest that cannot be read is refused, and moved aside by any other
//! run. The task results kept for a resume belong to one job.

mod common;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use common::*;

const ARGS: [&str; 4] = ["render", "orbit.ini", "+KFF8", "--resume"];

fn stock_orbit(d: &Path) {
    let s = stock(d, &["orbit.ini", "+KFF8"], &d.join("stock"), true);
    assert!(s.status.success());
}

/// The frames a run's report says it wrote.
fn written(d: &Path, report: &str) -> usize {
    read_report(&d.join(report))["frames"]
        .as_array()
        .unwrap()
        .len()
}

#[test]
fn a_resumed_run_renders_only_the_missing_and_altered_frames() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let r = pipov(d, &[&ARGS[..], &["--report", "r1.json"]].concat());
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(written(d, "r1.json"), 8);
    assert!(d.join(".pipov/manifest.json").is_file());
    // Nothing to do: every frame is the one recorded.
    let r = pipov(d, &[&ARGS[..], &["--report", "r2.json"]].concat());
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(written(d, "r2.json"), 0);
    let kept = read_report(&d.join("r2.json"))["kept"].clone();
    assert_eq!(kept, serde_json::json!([1, 2, 3, 4, 5, 6, 7, 8]));
    // Truncated, altered by hand (same length), missing: rendered again, and only those.
    let f3 = std::fs::read(d.join("orbit3.png")).unwrap();
    std::fs::write(d.join("orbit3.png"), &f3[..f3.len() / 2]).unwrap();
    let mut f5 = std::fs::read(d.join("orbit5.png")).unwrap();
    let k = f5.len() - 20;
    f5[k] ^= 1;
    std::fs::write(d.join("orbit5.png"), &f5).unwrap();
    std::fs::remove_file(d.join("orbit7.png")).unwrap();
    let r = pipov(d, &[&ARGS[..], &["--report", "r3.json"]].concat());
    assert!(r.status.success(), "{}", stderr(&r));
    let rep = read_report(&d.join("r3.json"));
    let mut frames: Vec<i64> = (rep["frames"].as_array().unwrap().iter())
        .map(|f| f["frame"].as_i64().unwrap())
        .collect();
    frames.sort();
    assert_eq!(frames, [3, 5, 7]);
    stock_orbit(d);
    for f in ["r1.json", "r2.json", "r3.json"] {
        std::fs::remove_file(d.join(f)).unwrap();
    }
    assert_same_frames(d, &d.join("stock"));
}

/// Stock's `+C` trusts any non-empty frame; with a manifest pipov's `+C` means `--resume`.
#[test]
fn continue_trace_with_a_manifest_renders_an_altered_frame_again() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    assert!(pipov(d, &ARGS).status.success());
    std::fs::write(d.join("orbit2.png"), b"not the frame").unwrap();
    let r = pipov(d, &["render", "orbit.ini", "+KFF8", "+C"]);
    assert!(r.status.success(), "{}", stderr(&r));
    stock_orbit(d);
    assert_same_frames(d, &d.join("stock"));
}

#[test]
fn a_changed_input_is_refused_by_name_unless_restart() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    assert!(pipov(d, &ARGS).status.success());
    let before = std::fs::read(d.join("orbit4.png")).unwrap();
    let scene = d.join("orbit.pov");
    let text = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(&scene, format!("{text}\n// a comment\n")).unwrap();
    let r = pipov(d, &ARGS);
    assert!(!r.status.success());
    let e = stderr(&r);
    assert!(
        e.contains("orbit.pov changed") && e.contains("--restart"),
        "{e}"
    );
    assert_eq!(std::fs::read(d.join("orbit4.png")).unwrap(), before);
    let r = pipov(
        d,
        &[&ARGS[..], &["--restart", "--report", "r.json"]].concat(),
    );
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(written(d, "r.json"), 8);
}

/// `kill -9` of pipov halfway: the resumed run keeps the frames recorded before the kill,
/// renders the rest, and the animation equals stock's.
#[test]
fn a_run_killed_halfway_resumes_to_stock_s_frames() {
    let dir = copy_scene("scenes/demo");
    let d = dir.path().canonicalize().unwrap();
    let args = [
        "render", "demo.ini", "+W160", "+H120", "+KFF24", "--resume", "--jobs", "2", "--mode",
        "complete",
    ];
    let mut child = Command::new(pipov_bin())
        .args(args)
        .arg("--quiet")
        .current_dir(&d)
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while images(&d).len() < 8 && t0.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(20));
    }
    // At least one manifest write after the first frames.
    std::thread::sleep(Duration::from_millis(1200));
    unsafe {
        libc::kill(child.id() as i32, libc::SIGKILL);
    }
    child.wait().unwrap();
    let before = images(&d).len();
    assert!(before < 24, "every frame was written before the kill");
    let r = pipov_under(&[], &d, &[&args[..], &["--report", "r.json"]].concat(), &[]);
    assert!(r.status.success(), "{}", stderr(&r));
    let rendered = written(&d, "r.json");
    assert!(rendered < 24, "the kept frames were rendered again");
    assert!(
        rendered >= 24 - before,
        "{rendered} rendered, {before} there before"
    );
    std::fs::remove_file(d.join("r.json")).unwrap();
    let s = stock(
        &d,
        &["demo.ini", "+W160", "+H120", "+KFF24"],
        &d.join("stock"),
        true,
    );
    assert!(s.status.success());
    assert_same_frames(&d, &d.join("stock"));
}

/// A still: kept when its file is the one recorded, rendered again when it is not.
#[test]
fn a_still_is_kept_only_while_its_file_is_the_one_recorded() {
    let dir = copy_scene("scenes/test/still");
    let d = dir.path();
    let args = ["render", "still.pov", "+W96", "+H72", "--resume"];
    let r = pipov(d, &args);
    assert!(r.status.success(), "{}", stderr(&r));
    let image = d.join("still.png");
    let first = std::fs::metadata(&image).unwrap().modified().unwrap();
    let r = pipov(d, &args);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(stderr(&r).contains("kept"), "{}", stderr(&r));
    assert_eq!(
        std::fs::metadata(&image).unwrap().modified().unwrap(),
        first
    );
    std::fs::write(&image, b"not the image").unwrap();
    let r = pipov(d, &args);
    assert!(r.status.success(), "{}", stderr(&r));
    let s = stock(d, &["still.pov", "+W96", "+H72"], &d.join("stock"), true);
    assert!(s.status.success());
    assert_same_frames(d, &d.join("stock"));
}

/// The results of the tasks a kept run finished, by phase: (phase, tasks handed back without
/// running POV-Ray).
fn kept_tasks(report: &serde_json::Value) -> Vec<String> {
    (report["tasks"].as_array().unwrap().iter())
        .filter(|t| (t["attempts"].as_array().unwrap().iter()).any(|a| a["attempt"] == 0))
        .map(|t| t["phase"].as_str().unwrap_or("?").to_string())
        .collect()
}

/// An incremental run killed before it wrote a frame: the resumed run keeps every task result
/// the killed one finished (extents, reference windows, probes) instead of rendering them
/// again, and the animation equals stock's; a finished run leaves no kept results behind.
#[test]
fn an_interrupted_incremental_run_keeps_its_passes() {
    let dir = copy_scene("scenes/bounce");
    let d = dir.path().canonicalize().unwrap();
    let args = [
        "render",
        "bounce-small.ini",
        "--resume",
        "--mode",
        "incremental",
        "--quiet",
    ];
    let mut child = Command::new(pipov_bin())
        .args(args)
        .current_dir(&d)
        .spawn()
        .unwrap();
    let tasks = d.join(".pipov/tasks");
    // Results are directories (`job` names the job they belong to).
    let done = || {
        std::fs::read_dir(&tasks).map_or(0, |r| {
            (r.flatten())
                .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
                .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
                .count()
        })
    };
    let t0 = Instant::now();
    while done() < 14 && images(&d).is_empty() && t0.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(10));
    }
    unsafe {
        libc::kill(child.id() as i32, libc::SIGKILL);
    }
    child.wait().unwrap();
    let (finished, frames_before) = (done(), images(&d).len());
    assert!(finished >= 1, "no task finished before the kill");
    let r = pipov_under(&[], &d, &[&args[..], &["--report", "r.json"]].concat(), &[]);
    assert!(r.status.success(), "{}", stderr(&r));
    let report = read_report(&d.join("r.json"));
    let kept = kept_tasks(&report);
    if frames_before == 0 {
        // The same frames, so the same tasks: every result kept is used.
        assert!(
            kept.len() >= finished,
            "{} kept of {finished}: {kept:?}",
            kept.len()
        );
        if finished > kept.iter().filter(|p| *p == "extents").count() {
            assert!(kept.iter().any(|p| p != "extents"), "{kept:?}");
        }
    }
    assert!(!tasks.exists(), "the kept results outlive the finished run");
    std::fs::remove_file(d.join("r.json")).unwrap();
    let s = stock(&d, &["bounce-small.ini"], &d.join("stock"), true);
    assert!(s.status.success());
    assert_same_frames(&d, &d.join("stock"));
}

/// A plain run (no `--resume`) killed halfway keeps its manifest: `--resume` then keeps every
/// frame it recorded (all but those of its last second), renders only the rest, keeps its own
/// manifest, and every frame equals stock's.
#[test]
fn a_plain_run_killed_halfway_resumes_keeping_its_committed_frames() {
    let dir = copy_scene("scenes/demo");
    let d = dir.path().canonicalize().unwrap();
    let args = [
        "render", "demo.ini", "+W160", "+H120", "+KFF24", "--jobs", "2", "--mode", "complete",
    ];
    let mut child = Command::new(pipov_bin())
        .args(args)
        .arg("--quiet")
        .current_dir(&d)
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while recorded_frames(&d).len() < 6 && t0.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(20));
    }
    let recorded = recorded_frames(&d);
    unsafe {
        libc::kill(child.id() as i32, libc::SIGKILL);
    }
    child.wait().unwrap();
    assert!(recorded.len() >= 6, "the plain run recorded {recorded:?}");
    assert!(
        recorded.len() < 24,
        "every frame was recorded before the kill"
    );
    let r = pipov(
        &d,
        &[&args[..], &["--resume", "--report", "r.json"]].concat(),
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let report = read_report(&d.join("r.json"));
    let kept: Vec<i64> = (report["kept"].as_array().unwrap().iter())
        .map(|f| f.as_i64().unwrap())
        .collect();
    assert!(
        recorded.iter().all(|f| kept.contains(f)),
        "recorded {recorded:?}, kept {kept:?}"
    );
    assert_eq!(kept.len() + written(&d, "r.json"), 24);
    // A `--resume` run keeps its manifest.
    assert_eq!(recorded_frames(&d), (1..=24).collect::<Vec<i64>>());
    std::fs::remove_file(d.join("r.json")).unwrap();
    let s = stock(
        &d,
        &["demo.ini", "+W160", "+H120", "+KFF24"],
        &d.join("stock"),
        true,
    );
    assert!(s.status.success());
    assert_same_frames(&d, &d.join("stock"));
}

/// Bytes that are no manifest: what `{}`, a truncated manifest and random bytes stand for.
fn not_manifests(whole: &[u8]) -> [(&'static str, Vec<u8>); 3] {
    let mut state = 0x2545_f491_u32;
    let random = (0..600)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state as u8
        })
        .collect();
    [
        ("{}", b"{}".to_vec()),
        ("truncated", whole[..whole.len() / 2].to_vec()),
        ("random bytes", random),
    ]
}

/// A manifest that cannot be read: `--resume` refuses it, naming it and saying that
/// `--restart` starts over; a plain render and `+C` move it aside with a warning and render as
/// without one (a successful run leaves nothing); `--restart` always works. What a failed run
/// moved aside, the next run removes.
#[test]
fn an_unreadable_manifest_is_refused_by_resume_and_moved_aside_by_other_runs() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let args = ["render", "orbit.ini", "+KFF4"];
    fn with<'a>(args: &[&'a str], extra: &[&'a str]) -> Vec<&'a str> {
        [args, extra].concat()
    }
    assert!(pipov(d, &with(&args, &["--resume"])).status.success());
    let manifest = d.join(".pipov/manifest.json");
    let whole = std::fs::read(&manifest).unwrap();
    let s = stock(d, &["orbit.ini", "+KFF4"], &d.join("stock"), true);
    assert!(s.status.success());
    let plant = |bytes: &[u8]| {
        std::fs::create_dir_all(d.join(".pipov")).unwrap();
        std::fs::write(&manifest, bytes).unwrap();
    };
    for (what, bytes) in not_manifests(&whole) {
        plant(&bytes);
        let r = pipov(d, &with(&args, &["--resume"]));
        assert_eq!(r.status.code(), Some(1), "{what}: {}", stderr(&r));
        let e = stderr(&r);
        assert!(
            e.contains(".pipov/manifest.json") && e.contains("--resume --restart starts over"),
            "{what}: {e}"
        );
        assert_eq!(std::fs::read(&manifest).unwrap(), bytes, "{what}: touched");
        // A plain render renders every frame; `+C` keeps a non-empty frame, as stock does.
        for extra in [&[][..], &["+C"]] {
            plant(&bytes);
            std::fs::remove_file(d.join("orbit2.png")).unwrap();
            let r = pipov(d, &with(&args, &[extra, &["--report", "r.json"]].concat()));
            assert!(r.status.success(), "{what} {extra:?}: {}", stderr(&r));
            let e = stderr(&r);
            assert!(
                e.contains("manifest.json") && e.contains("moved it aside to"),
                "{what} {extra:?}: {e}"
            );
            let rendered = if extra.is_empty() { 4 } else { 1 };
            assert_eq!(written(d, "r.json"), rendered, "{what} {extra:?}");
            std::fs::remove_file(d.join("r.json")).unwrap();
            assert!(!d.join(".pipov").exists(), "{what} {extra:?}: left behind");
            assert_same_frames(d, &d.join("stock"));
        }
        plant(&bytes);
        let r = pipov(d, &with(&args, &["--resume", "--restart"]));
        assert!(r.status.success(), "{what}: {}", stderr(&r));
        assert_eq!(recorded_frames(d), [1, 2, 3, 4], "{what}: no new manifest");
        assert_same_frames(d, &d.join("stock"));
    }
    // A run that fails keeps what it moved aside, under a name the next run's clean-up removes.
    let (_, bytes) = &not_manifests(&whole)[0];
    plant(bytes);
    let full = [("PIPOV_TEST_ENOSPC_FROM", "1")];
    let r = pipov_under(&[], d, &args, &full);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    let aside: Vec<String> = (std::fs::read_dir(d.join(".pipov")).unwrap())
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("unread.") && n.ends_with(".manifest.json"))
        .collect();
    assert_eq!(aside.len(), 1, "{aside:?}");
    assert_eq!(
        &std::fs::read(d.join(".pipov").join(&aside[0])).unwrap(),
        bytes
    );
    let r = pipov(d, &args);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(stderr(&r).contains("removed 1 file(s)"), "{}", stderr(&r));
    assert!(!d.join(".pipov").exists());
    assert_same_frames(d, &d.join("stock"));
}

/// The frames of every window result kept in `d/.pipov/tasks`.
fn cached_window_frames(d: &Path) -> Vec<i64> {
    let mut frames = Vec::new();
    let Ok(entries) = std::fs::read_dir(d.join(".pipov/tasks")) else {
        return frames;
    };
    for e in entries.flatten().filter(|e| e.path().is_dir()) {
        let Ok(text) = std::fs::read(e.path().join("result.txt")) else {
            continue;
        };
        let record: serde_json::Value = serde_json::from_slice(&text).unwrap();
        let files = &record["work"]["expect"]["Frames"]["files"];
        frames.extend((files.as_array().into_iter().flatten()).filter_map(|f| f["frame"].as_i64()));
    }
    frames.sort();
    frames
}

/// A `--resume` run that failed keeps only what its committed frames cannot give back (the
/// windows of frames not committed). With its manifest removed and an include edited, the
/// next `--resume` uses none of them: every frame is stock's of the edited scene.
#[test]
fn an_edited_include_after_a_removed_manifest_renders_the_edited_scene() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let pov = d.join("orbit.pov");
    let text = std::fs::read_to_string(&pov).unwrap();
    let moving = "pigment { color rgb <1, 0.3, 0.2> }";
    assert!(text.contains(moving));
    let text = text
        .replace(moving, "pigment { color Ball }")
        .replace("#version 3.7;\n", "#version 3.7;\n#include \"ball.inc\"\n");
    std::fs::write(&pov, text).unwrap();
    std::fs::write(d.join("ball.inc"), "#declare Ball = rgb <1, 0.3, 0.2>;\n").unwrap();
    let args = [
        "render",
        "orbit.ini",
        "+KFF8",
        "--mode",
        "single",
        "--jobs",
        "2",
        "--resume",
    ];
    // Frame 5 cannot be written: the run fails there, with windows of frames from 5 on done.
    let r = pipov_under(&[], d, &args, &[("PIPOV_TEST_ENOSPC_FROM", "5")]);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    assert_eq!(recorded_frames(d), [1, 2, 3, 4]);
    let cached = cached_window_frames(d);
    assert!(!cached.is_empty(), "no window of frame 5 was kept");
    assert!(
        cached.iter().all(|&f| f >= 5),
        "committed frames' windows kept: {cached:?}"
    );
    std::fs::remove_file(d.join(".pipov/manifest.json")).unwrap();
    std::fs::write(d.join("ball.inc"), "#declare Ball = rgb <0.2, 0.3, 1>;\n").unwrap();
    let r = pipov(d, &args);
    assert!(r.status.success(), "{}", stderr(&r));
    let s = stock(d, &["orbit.ini", "+KFF8"], &d.join("stock"), true);
    assert!(s.status.success());
    assert_same_frames(d, &d.join("stock"));
}

/// A link planted at the task cache's name (`.pipov/tasks`), where a `--resume` run keeps its
/// pass results: nothing is written where it points, the link is gone, and the frames are
/// stock's.
#[test]
fn nothing_is_kept_through_a_link_planted_at_the_task_cache() {
    let dir = copy_scene("scenes/bounce");
    let d = dir.path().canonicalize().unwrap();
    let elsewhere = tempfile::tempdir().unwrap();
    let state = d.join(".pipov");
    std::fs::create_dir(&state).unwrap();
    std::fs::set_permissions(&state, std::os::unix::fs::PermissionsExt::from_mode(0o700)).unwrap();
    std::os::unix::fs::symlink(elsewhere.path(), state.join("tasks")).unwrap();
    let args = [
        "render",
        "bounce-small.ini",
        "--resume",
        "--mode",
        "incremental",
        "--quiet",
    ];
    let r = pipov(&d, &args);
    assert!(r.status.success(), "{}", stderr(&r));
    let written: Vec<_> = std::fs::read_dir(elsewhere.path()).unwrap().collect();
    assert!(written.is_empty(), "written through the link: {written:?}");
    assert!(
        std::fs::symlink_metadata(state.join("tasks")).is_err(),
        "the link stays"
    );
    let s = stock(&d, &["bounce-small.ini"], &d.join("stock"), true);
    assert!(s.status.success());
    assert_same_frames(&d, &d.join("stock"));
}
