//! Single-image mode against stock POV-Ray: stills with and without antialiasing (methods 1 and
//! 2) at several job counts, 0 differing pixels and the same chunks. One test per still.

mod common;

use std::path::Path;

use common::*;

/// A still of `scenes/test/still` at 200x150 with antialiasing `aa`, at 1, 2 and 5 jobs against
/// one stock render: it goes to single-image mode, split into several windows.
fn still(aa: &[&str]) {
    let done = Case::scene("scenes/test/still")
        .ini("still.pov")
        .args(&["+W200", "+H150"])
        .args(aa)
        .jobs(&["1", "2", "5"])
        .same_as_stock();
    for run in &done.runs {
        let rep = &run.report;
        let jobs = run.jobs.as_deref().unwrap();
        assert_eq!(rep["mode"], "Single", "{aa:?} jobs {jobs}");
        let tasks = rep["tasks"].as_array().unwrap();
        // At least a row window per worker (150 rows are 5 blocks of 32), covering every row
        // once.
        let expected: usize = jobs.parse::<usize>().unwrap().min(5);
        assert!(
            tasks.len() >= expected,
            "{aa:?} jobs {jobs}: {} windows",
            tasks.len()
        );
        assert!(tasks.iter().all(|t| t["kind"] == "window"));
        let mut rows: Vec<(u64, u64)> = tasks
            .iter()
            .map(|t| {
                let w = &t["window"];
                (
                    w["start_row"].as_u64().unwrap(),
                    w["end_row"].as_u64().unwrap(),
                )
            })
            .collect();
        rows.sort();
        assert_eq!(rows.first().unwrap().0, 1);
        assert_eq!(rows.last().unwrap().1, 150);
        assert!(rows.windows(2).all(|p| p[1].0 == p[0].1 + 1), "{rows:?}");
    }
}

#[test]
fn a_still_without_antialiasing_equals_stock() {
    still(&["-A"]);
}

#[test]
fn a_still_with_antialiasing_equals_stock() {
    still(&["+A0.1"]);
}

#[test]
fn a_still_with_adaptive_antialiasing_equals_stock() {
    still(&["+A0.05", "+AM2", "+R3"]);
}

#[test]
fn a_still_with_jittered_antialiasing_equals_stock() {
    still(&["+A0.1", "+J"]);
}

#[test]
fn an_animation_in_single_mode_equals_stock() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let s = stock(d, &["orbit.ini", "+KFF3"], &d.join("stock"), false);
    assert!(s.status.success());
    let r = pipov(
        d,
        &["orbit.ini", "+KFF3", "--mode", "single", "--jobs", "3"],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    assert_same_frames(d, &d.join("stock"));
}

/// Render `args` in `d` with stock `+WT1` and with pipov (`ours` added), assert the frames are
/// the same, and return pipov's run report.
fn still_against_stock(d: &Path, args: &[&str], ours: &[&str]) -> serde_json::Value {
    let s = stock(d, args, &d.join("stock"), true);
    assert!(s.status.success(), "{}", stderr(&s));
    let out = d.join("ours");
    std::fs::create_dir_all(&out).unwrap();
    let o = format!("+O{}/", out.display());
    let mut all = args.to_vec();
    all.extend([o.as_str(), "--report", "run.json"]);
    all.extend_from_slice(ours);
    let r = pipov(d, &all);
    assert!(r.status.success(), "{}", stderr(&r));
    assert_same_frames(&out, &d.join("stock"));
    serde_json::from_slice(&std::fs::read(d.join("run.json")).unwrap()).unwrap()
}

/// POV-Ray's subsurface sample: subsurface scattering is not window-invariant (a `+SR33 +ER64`
/// window differs from the whole render), so the still renders whole and equals stock `+WT1`.
#[test]
fn povrays_subsurface_sample_renders_whole_and_equals_stock() {
    let dir = copy_scene(&format!("{SAMPLES}/subsurface"));
    let rep = still_against_stock(
        dir.path(),
        &["subsurface.pov", "+W48", "+H36", "+A0.3"],
        &[],
    );
    let notes = rep["notes"].to_string();
    assert!(
        notes.contains("WholeFrames") && notes.contains("subsurface"),
        "{notes}"
    );
}

/// POV-Ray's woodbox sample includes `textures.inc` (a `crand` in a texture it never uses) and
/// `shapes.inc` (file writes in macros it never calls): a still of it renders in windows, in
/// single-image mode, and equals stock.
#[test]
fn a_still_that_includes_the_standard_textures_gets_windows_and_equals_stock() {
    let copy = tempfile::Builder::new()
        .prefix("pipov-test-")
        .tempdir()
        .unwrap();
    let d = copy.path();
    let sample = installed(Path::new(SAMPLES).join("advanced/woodbox.pov"));
    std::fs::copy(sample, d.join("woodbox.pov")).unwrap();
    let rep = still_against_stock(
        d,
        &["woodbox.pov", "+W64", "+H48", "+A0.3"],
        &["--jobs", "3"],
    );
    assert_eq!(rep["mode"], "Single");
    assert_eq!(rep["notes"], serde_json::json!([]), "{}", rep["notes"]);
    assert!(rep["tasks"].as_array().unwrap().len() > 1, "one window");
}
