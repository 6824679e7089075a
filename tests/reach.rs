//! The reach probe (docs/DESIGN.md, "Asking POV-Ray"): a statement that would render the frames
//! in order, where the scan cannot tell whether it runs, is asked about; never reached, the
//! frames get windows; reached, or the probe failing, they render in order. Every frame equals
//! single-threaded stock's, the files the scene writes are stock's, and the probe writes
//! nothing of the user's.

mod common;

use std::collections::BTreeSet;
use std::path::Path;

use common::*;

/// The files under `d`, but the frames' directories and the report.
fn user_files(d: &Path) -> BTreeSet<String> {
    std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !matches!(n.as_str(), "ours" | "stock" | "run.json"))
        .collect()
}

/// Render `case` of the matrix with pipov (`ours`) and stock `+WT1`, each in a copy of its own;
/// assert the frames are the same and the files beside them are stock's. Returns pipov's run
/// report and its copy.
fn render_case(case: &str, ours: &[&str]) -> (serde_json::Value, tempfile::TempDir) {
    let dir = format!("scenes/matrix/{case}");
    let ini = format!("{case}.ini");
    let stock_copy = copy_scene(&dir);
    let s = stock(
        stock_copy.path(),
        &[&ini],
        &stock_copy.path().join("stock"),
        true,
    );
    assert!(s.status.success(), "{case}: stock failed: {}", stderr(&s));
    let copy = copy_scene(&dir);
    let d = copy.path();
    let before = user_files(d);
    std::fs::create_dir_all(d.join("ours")).unwrap();
    let out = format!("+O{}/", d.join("ours").display());
    let mut args = vec![
        ini.as_str(),
        "--quiet",
        "--report",
        "run.json",
        out.as_str(),
    ];
    args.extend_from_slice(ours);
    let r = pipov(d, &args);
    assert!(r.status.success(), "{case}: {}", stderr(&r));
    assert_same_frames(&d.join("ours"), &stock_copy.path().join("stock"));
    let after = user_files(d);
    assert_eq!(
        after,
        user_files(stock_copy.path()),
        "{case}: files beside the scene"
    );
    for name in after.difference(&before) {
        assert_eq!(
            std::fs::read(d.join(name)).unwrap(),
            std::fs::read(stock_copy.path().join(name)).unwrap(),
            "{case}: {name}"
        );
    }
    let rep = serde_json::from_slice(&std::fs::read(d.join("run.json")).unwrap()).unwrap();
    (rep, copy)
}

fn reach_note(r: &serde_json::Value) -> serde_json::Value {
    r["notes"]
        .as_array()
        .unwrap()
        .iter()
        .find_map(|n| n.get("Reach").cloned())
        .unwrap_or_else(|| panic!("no Reach note: {}", r["notes"]))
}

fn phases(r: &serde_json::Value) -> Vec<String> {
    r["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["phase"].as_str().unwrap().to_string())
        .collect()
}

fn in_order(r: &serde_json::Value) -> bool {
    r["notes"].to_string().contains("InOrder")
}

/// A guarded `#fopen` never reached: windows in `mode`, and no file written.
fn guarded_fopen_never_reached(mode: &str) {
    let (rep, copy) = render_case("guarded-fopen-off", &["--mode", mode]);
    let note = reach_note(&rep);
    assert_eq!(note["none_ran"], true, "{mode}: {note}");
    assert_eq!(note["asked"][0]["ran_in"], serde_json::json!([]), "{note}");
    assert!(!in_order(&rep), "{mode}: {}", rep["notes"]);
    let phases = phases(&rep);
    assert!(phases.contains(&"reach".to_string()), "{phases:?}");
    let main = phases.iter().filter(|p| *p != "reach").count();
    assert!(main > 1, "{mode}: one task: {phases:?}");
    if mode == "incremental" {
        assert!(phases.contains(&"extents".to_string()), "{phases:?}");
    }
    assert!(!copy.path().join("frames.log").exists());
}

#[test]
fn a_guarded_fopen_never_reached_gets_windows_complete() {
    guarded_fopen_never_reached("complete");
}

#[test]
fn a_guarded_fopen_never_reached_gets_windows_incremental() {
    guarded_fopen_never_reached("incremental");
}

#[test]
fn a_guarded_fopen_reached_from_frame_3_renders_in_order_and_writes_as_stock() {
    let (rep, copy) = render_case("guarded-fopen-on", &["--mode", "complete"]);
    let note = reach_note(&rep);
    assert_eq!(note["none_ran"], false, "{note}");
    assert_eq!(
        note["asked"][0]["ran_in"],
        serde_json::json!([3, 4, 5]),
        "{note}"
    );
    assert!(in_order(&rep), "{}", rep["notes"]);
    let log = std::fs::read_to_string(copy.path().join("frames.log")).unwrap();
    assert_eq!(log, "// frame 5\n");
}

/// Complete mode gets windows; incremental rendering is not refused for the include either
/// (the analysis cannot follow it, but POV-Ray reached it in no frame).
fn unfollowable_include_never_run(mode: &str) {
    let (rep, _copy) = render_case("guarded-include-off", &["--mode", mode]);
    let note = reach_note(&rep);
    assert_eq!(note["none_ran"], true, "{mode}: {note}");
    let asked = note["asked"].to_string();
    assert!(asked.contains("parse_string.tmp"), "{asked}");
    assert!(!in_order(&rep), "{mode}: {}", rep["notes"]);
    let notes = rep["notes"].to_string();
    assert!(!notes.contains("WholeFrames"), "{mode}: {notes}");
    let phases = phases(&rep);
    if mode == "incremental" {
        assert!(!notes.contains("NotIncremental"), "{notes}");
        for phase in ["extents", "windows"] {
            assert!(phases.contains(&phase.to_string()), "{phases:?}");
        }
    } else {
        assert!(phases.iter().filter(|p| *p == "complete").count() > 1);
    }
}

#[test]
fn an_unfollowable_include_in_a_branch_that_never_runs_gets_windows_complete() {
    unfollowable_include_never_run("complete");
}

#[test]
fn an_unfollowable_include_in_a_branch_that_never_runs_gets_windows_incremental() {
    unfollowable_include_never_run("incremental");
}

/// `analyze` says the same: POV-Ray asked, the frames render incrementally.
#[test]
fn analyze_renders_an_unfollowable_include_never_reached_incrementally() {
    let copy = copy_scene("scenes/matrix/guarded-include-off");
    let r = pipov(
        copy.path(),
        &[
            "analyze",
            "guarded-include-off.ini",
            "--mode",
            "incremental",
            "--json",
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let a: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(a["reach"]["Reach"]["none_ran"], true, "{a}");
    for f in a["frames"].as_array().unwrap() {
        assert_eq!(f["mode"], "incremental", "{f}");
    }
}

#[test]
fn a_probe_that_fails_keeps_the_frames_in_order() {
    let fake = repo().join("tests/support/reach-fail-povray");
    let povray = format!("--povray={}", fake.display());
    let (rep, _copy) = render_case("guarded-fopen-off", &["--mode", "complete", &povray]);
    let note = reach_note(&rep);
    assert_eq!(note["none_ran"], false, "{note}");
    assert!(note["why"].as_str().unwrap().contains("failed"), "{note}");
    assert!(in_order(&rep), "{}", rep["notes"]);
    assert_eq!(rep["outcome"], "ok");
}

#[test]
fn analyze_shows_the_question_and_the_answer() {
    let copy = copy_scene("scenes/matrix/guarded-fopen-off");
    let r = pipov(copy.path(), &["analyze", "guarded-fopen-off.ini", "--json"]);
    assert!(r.status.success(), "{}", stderr(&r));
    let a: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let note = &a["reach"]["Reach"];
    assert_eq!(note["none_ran"], true, "{a}");
    assert!(
        note["asked"][0]["statement"]
            .as_str()
            .unwrap()
            .contains("log.inc line 5")
    );
    assert_eq!(
        user_files(copy.path()).len(),
        3,
        "{:?}",
        user_files(copy.path())
    );
}
