//! One thread per POV-Ray process, whatever `--jobs` says (docs/DESIGN.md, "Threads"): every
//! attempt's command line in the run report ends its thread options with `+WT1`, in every mode,
//! and the frames are single-threaded stock's.

mod common;

use std::path::Path;

use common::*;

/// The last thread option of every attempt in the report at `path`, with the attempt's phase;
/// panics if the report has no attempts.
fn thread_options(path: &Path) -> Vec<(String, String)> {
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    let mut out = Vec::new();
    for t in report["tasks"].as_array().unwrap() {
        for a in t["attempts"].as_array().unwrap() {
            let last = a["args"]
                .as_array()
                .unwrap()
                .iter()
                .filter_map(|s| s.as_str())
                .rfind(|s| {
                    let s = s.to_ascii_lowercase();
                    s.starts_with("+wt") || s.starts_with("-wt") || s.starts_with("work_threads")
                })
                .unwrap_or("none")
                .to_string();
            out.push((t["phase"].as_str().unwrap().to_string(), last));
        }
    }
    assert!(!out.is_empty(), "no attempts in {}", path.display());
    out
}

/// Render `args` with pipov `--jobs 1 --mode MODE` (the user asking for two threads, which
/// pipov overrides) and with stock `+WT1`; the frames are the same and every POV-Ray run had
/// one thread. Returns the phases seen.
fn one_job(scene: &str, args: &[&str], mode: &str) -> Vec<String> {
    let dir = copy_scene(scene);
    let d = dir.path();
    let s = stock(d, args, &d.join("stock"), true);
    assert!(s.status.success(), "{}", stderr(&s));
    let out = d.join("ours");
    std::fs::create_dir_all(&out).unwrap();
    let o = format!("+O{}/", out.display());
    let mut ours = args.to_vec();
    ours.extend([
        "+WT2",
        o.as_str(),
        "--jobs",
        "1",
        "--mode",
        mode,
        "--quiet",
        "--report",
        "run.json",
    ]);
    let r = pipov(d, &ours);
    assert!(r.status.success(), "{mode}: {}", stderr(&r));
    assert_same_frames(&out, &d.join("stock"));
    let threads = thread_options(&d.join("run.json"));
    for (phase, last) in &threads {
        assert_eq!(last, "+WT1", "{mode}: a {phase} attempt");
    }
    threads.into_iter().map(|(p, _)| p).collect()
}

#[test]
fn one_job_single_image_runs_one_thread() {
    let phases = one_job(
        "scenes/test/still",
        &["still.pov", "+W96", "+H72"],
        "single",
    );
    assert!(phases.iter().all(|p| p == "single"), "{phases:?}");
}

#[test]
fn one_job_complete_runs_one_thread() {
    let phases = one_job("scenes/test/orbit", &["orbit.ini", "+KFF4"], "complete");
    assert!(phases.iter().all(|p| p == "complete"), "{phases:?}");
}

/// The windows of an incremental run once got `+WT(cores / jobs)`.
#[test]
fn one_job_incremental_windows_run_one_thread() {
    let phases = one_job("scenes/test/orbit", &["orbit.ini", "+KFF4"], "incremental");
    assert!(phases.iter().any(|p| p == "windows"), "{phases:?}");
}
