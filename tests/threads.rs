//! One thread per POV-Ray process, whatever `--jobs` says (docs/DESIGN.md, "Threads"): every
//! attempt's command line in the run report ends its thread options with `+WT1`, in every mode,
//! and the frames are single-threaded stock's.

mod common;

use common::*;

/// The last thread option of every attempt in `report`, with the attempt's phase; panics if
/// the report has no attempts.
fn thread_options(report: &serde_json::Value) -> Vec<(String, String)> {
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
    assert!(!out.is_empty(), "no attempts in {report}");
    out
}

/// Render `input` with `args` with pipov `--jobs 1 --mode MODE` (the user asking for two
/// threads, which pipov overrides) and with stock `+WT1`; the frames are the same and every
/// POV-Ray run had one thread. Returns the phases seen.
fn one_job(scene: &str, input: &str, args: &[&str], mode: Mode) -> Vec<String> {
    let done = Case::scene(scene)
        .ini(input)
        .args(args)
        .ours(&["+WT2"])
        .jobs(&["1"])
        .mode(mode)
        .stock_one_thread()
        .same_as_stock();
    let threads = thread_options(done.report());
    for (phase, last) in &threads {
        assert_eq!(last, "+WT1", "{mode:?}: a {phase} attempt");
    }
    threads.into_iter().map(|(p, _)| p).collect()
}

#[test]
fn one_job_single_image_runs_one_thread() {
    let phases = one_job(
        "scenes/test/still",
        "still.pov",
        &["+W96", "+H72"],
        Mode::Single,
    );
    assert!(phases.iter().all(|p| p == "single"), "{phases:?}");
}

#[test]
fn one_job_complete_runs_one_thread() {
    let phases = one_job("scenes/test/orbit", "orbit.ini", &["+KFF4"], Mode::Complete);
    assert!(phases.iter().all(|p| p == "complete"), "{phases:?}");
}

/// The windows of an incremental run once got `+WT(cores / jobs)`.
#[test]
fn one_job_incremental_windows_run_one_thread() {
    let phases = one_job(
        "scenes/test/orbit",
        "orbit.ini",
        &["+KFF4"],
        Mode::Incremental,
    );
    assert!(phases.iter().any(|p| p == "windows"), "{phases:?}");
}
