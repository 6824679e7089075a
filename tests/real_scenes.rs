//! The real-scene animations under `scenes/` (POV-Ray's own samples with a moving object added),
//! rendered small under `pipov` (auto) against stock `+WT1`: 0 differing pixels in every frame,
//! and the way each is rendered is the one its features call for. Speed is measured by
//! `ci/bench real`, not here.

mod common;

use common::*;

/// Scene, and the reason pipov must give for whole frames (None: the scene gets windows).
const SCENES: [(&str, Option<&str>); 12] = [
    ("woodbox", None),
    ("pawns", None),
    ("biscuit", None),
    ("sombrero", None),
    ("swirlbox", None),
    ("wineglass", None),
    ("landscape", None),
    ("infinitybox", None),
    ("whiltile", None),
    ("diffract", Some("jitter")),
    ("lamppost", Some("jitter")),
    ("object_pattern", Some("radiosity")),
];

fn check(name: &str, whole_frames: Option<&str>) {
    let dir = copy_scene(&format!("scenes/{name}"));
    let d = dir.path();
    let ini = format!("{name}.ini");
    // Four frames of the animation (clock 0, 1/3, 2/3, 1), small.
    let args = [ini.as_str(), "+W64", "+H48", "+KFF4"];
    let s = stock(d, &args, &d.join("stock"), true);
    assert!(s.status.success(), "{name}: stock failed: {}", stderr(&s));
    let out = d.join("ours");
    std::fs::create_dir_all(&out).unwrap();
    let o = format!("+O{}/", out.display());
    let report = d.join("report.json");
    let report_arg = format!("--report={}", report.display());
    let mut ours = args.to_vec();
    ours.extend(["--quiet", o.as_str(), report_arg.as_str()]);
    let r = pipov(d, &ours);
    assert!(r.status.success(), "{name}: {}", stderr(&r));
    assert_same_frames(&out, &d.join("stock"));
    let rep: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    let notes = rep["notes"].as_array().unwrap();
    let held = |kind: &str| {
        notes
            .iter()
            .filter_map(|n| n[kind]["why"].as_str())
            .collect::<Vec<_>>()
    };
    assert!(held("InOrder").is_empty(), "{name}: in order: {notes:?}");
    let whole = held("WholeFrames");
    match whole_frames {
        None => assert!(whole.is_empty(), "{name}: whole frames: {whole:?}"),
        Some(what) => assert!(
            whole.iter().any(|w| w.contains(what)),
            "{name}: expected whole frames for {what}: {notes:?}"
        ),
    }
}

#[test]
fn real_scenes_that_use_no_sampling_feature_get_windows_and_equal_stock() {
    for (name, whole) in SCENES.iter().filter(|s| s.1.is_none()) {
        check(name, *whole);
    }
}

#[test]
fn real_scenes_with_jitter_or_radiosity_render_whole_frames_and_equal_stock() {
    for (name, whole) in SCENES.iter().filter(|s| s.1.is_some()) {
        check(name, *whole);
    }
}
