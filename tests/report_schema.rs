//! The JSON run report validates against its documented schema (docs/report-schema.json), for a
//! successful and a failed run, and its figures agree with what happened.

mod common;

use common::*;

fn schema() -> jsonschema::Validator {
    let text = std::fs::read_to_string(repo().join("docs/report-schema.json")).unwrap();
    let schema: serde_json::Value = serde_json::from_str(&text).unwrap();
    jsonschema::validator_for(&schema).unwrap()
}

fn assert_valid(v: &jsonschema::Validator, report: &serde_json::Value) {
    let errors: Vec<String> = v
        .iter_errors(report)
        .map(|e| format!("{e} at {}", e.instance_path))
        .collect();
    assert!(errors.is_empty(), "{errors:#?}");
}

/// The report a run wrote at `path`, checked against the schema.
fn valid_report(path: &std::path::Path) -> serde_json::Value {
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    assert_valid(&schema(), &report);
    report
}

#[test]
fn a_successful_run_reports_every_task() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let r = pipov(
        d,
        &[
            "orbit.ini",
            "+KFF6",
            "--jobs",
            "2",
            "--mode",
            "complete",
            "--report",
            "run.json",
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("run.json")).unwrap()).unwrap();
    let v = schema();
    assert_valid(&v, &report);
    assert_eq!(report["outcome"], "ok");
    assert_eq!(report["mode"], "Complete");
    assert_eq!(report["totals"]["frames_written"], 6);
    let tasks = report["tasks"].as_array().unwrap();
    // 6 frames on 2 workers: 4 whole frames and the last 2 frames as 4 halves.
    assert_eq!(tasks.len(), 8);
    assert!(tasks.iter().all(|t| t["exit_status"] == "ok"));
    assert_eq!(tasks.iter().filter(|t| t["kind"] == "window").count(), 4);
    assert_eq!(report["totals"]["pixels_traced"], 96 * 72 * 6);
    assert!(report["totals"]["children_cpu_seconds"].as_f64().unwrap() > 0.0);
    assert_eq!(report["options"]["width"], 96);

    // The validator is not a rubber stamp.
    let mut broken = report.clone();
    broken["tasks"][0]["exit_status"] = "fine".into();
    assert!(!v.is_valid(&broken));
    let mut broken = report.clone();
    broken["totals"]
        .as_object_mut()
        .unwrap()
        .remove("wall_seconds");
    assert!(!v.is_valid(&broken));
}

#[test]
fn a_failed_run_still_writes_a_valid_report() {
    let dir = copy_scene("scenes/test/parse-error");
    let d = dir.path();
    let r = pipov(
        d,
        &[
            "parse-error.ini",
            "--jobs",
            "2",
            "--mode",
            "complete",
            "--report",
            "run.json",
        ],
    );
    assert_eq!(r.status.code(), Some(1));
    let report = valid_report(&d.join("run.json"));
    assert_eq!(report["outcome"], "failed");
    assert!(report["error"].as_str().unwrap().contains("frame 3"));
    let failed: Vec<&serde_json::Value> = report["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| t["exit_status"] == "failed")
        .collect();
    assert!(!failed.is_empty());
    assert!(failed.iter().all(|t| t["frames"]["first"] == 3));
}

#[test]
fn an_incremental_run_reports_its_phases_and_figures() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let r = pipov(
        d,
        &[
            "orbit.ini",
            "+KFF4",
            "--mode",
            "incremental",
            "--report",
            "run.json",
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let report = valid_report(&d.join("run.json"));
    assert_eq!(report["mode"], "Incremental");
    let phases: std::collections::BTreeSet<&str> = report["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["phase"].as_str().unwrap())
        .collect();
    assert_eq!(
        phases,
        ["extents", "probes", "windows"].into_iter().collect()
    );
    let inc = &report["incremental"];
    assert_eq!(inc["frames"], 4);
    assert!(inc["marked_pixels"].as_u64().unwrap() >= inc["changed_pixels"].as_u64().unwrap());
    assert!(inc["changed_pixels"].as_u64().unwrap() > 0);
    assert_eq!(report["totals"]["frames_written"], 4);
    // `auto` with an estimate: its phase and its note are in the schema too.
    let r = pipov(d, &["orbit.ini", "+KFF12", "-A", "--report", "auto.json"]);
    assert!(r.status.success(), "{}", stderr(&r));
    let report = valid_report(&d.join("auto.json"));
    assert!(
        report["tasks"]
            .as_array()
            .unwrap()
            .iter()
            .any(|t| t["phase"] == "estimate")
    );
    assert_eq!(report["totals"]["frames_written"], 12);
}

#[test]
fn a_run_with_the_reach_probe_reports_its_question_and_answer() {
    let copy = copy_scene("scenes/matrix/guarded-fopen-off");
    let d = copy.path();
    let r = pipov(
        d,
        &[
            "guarded-fopen-off.ini",
            "--mode",
            "complete",
            "--quiet",
            "--report",
            "run.json",
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let report = valid_report(&d.join("run.json"));
    let tasks = report["tasks"].as_array().unwrap();
    assert!(tasks.iter().any(|t| t["phase"] == "reach"), "{report}");
    assert!(
        report["notes"].to_string().contains("\"Reach\""),
        "{report}"
    );
}
