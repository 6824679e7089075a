//! `pipov bound` on a small animation: it runs stock POV-Ray and the changed blocks alone, and
//! prints a bound between 0 and 1 of complete rendering, writing nothing beside the scene.

mod common;

use common::*;

#[test]
fn bound_of_a_small_animation_is_a_fraction_of_complete_rendering() {
    let dir = copy_scene("scenes/bounce");
    let d = dir.path();
    let before = images(d);
    let r = pipov(
        d,
        &[
            "bound",
            "bounce-small.ini",
            "+KFF4",
            "--step",
            "2",
            "--json",
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let b: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(b["frames"], 4);
    assert_eq!(b["measured"], serde_json::json!([2, 4]));
    // 160x120: 5 x 4 blocks of 32.
    assert_eq!(b["blocks_per_frame"], 20);
    let changed = b["changed_blocks"].as_u64().unwrap();
    assert!(changed > 0 && changed < 40, "{b}");
    let bound = b["bound"].as_f64().unwrap();
    assert!(bound > 0.0 && bound < 1.0, "{b}");
    assert!(b["frames_cpu"].as_f64().unwrap() > b["blocks_cpu"].as_f64().unwrap());
    assert_eq!(images(d), before, "bound wrote images beside the scene");

    // The text form ends with the bound; `--quiet` prints the bound alone.
    let r = pipov(
        d,
        &[
            "bound",
            "bounce-small.ini",
            "+KFF2",
            "--step",
            "2",
            "--quiet",
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let text = String::from_utf8_lossy(&r.stdout);
    let v: f64 = text.trim().parse().unwrap_or_else(|_| panic!("{text:?}"));
    assert!(v > 0.0 && v < 1.0, "{text}");
}

#[test]
fn bound_refuses_a_still_and_is_never_a_scene_name() {
    let dir = copy_scene("scenes/test/still");
    let d = dir.path();
    // A file named like the subcommand does not make `bound` a scene.
    std::fs::copy(d.join("still.pov"), d.join("bound.pov")).unwrap();
    let r = pipov(d, &["bound", "still.pov", "+W32", "+H24"]);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    assert!(stderr(&r).contains("still"), "{}", stderr(&r));
    assert!(images(d).is_empty());
}
