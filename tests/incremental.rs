//! The stability matrix (docs/INCREMENTAL.md): each case renders with `--mode incremental`,
//! takes the path it must (asserted from the run report), and equals stock POV-Ray pixel for
//! pixel. Plus POV-Ray's own sample animations, and the paper's scenes (small versions).

mod common;

use std::path::Path;

use common::*;

enum Expect {
    Incremental,
    /// Incremental for some frames; the others completely, with a note naming this.
    Partly(&'static str),
    /// Falls back to complete rendering; the reason names this.
    Complete(&'static str),
}

fn report(d: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(d.join("run.json")).unwrap()).unwrap()
}

/// The phase of every task in a run report.
fn phases(r: &serde_json::Value) -> Vec<&str> {
    r["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["phase"].as_str().unwrap())
        .collect()
}

fn fallback_reason(r: &serde_json::Value) -> Option<String> {
    r["notes"].as_array().unwrap().iter().find_map(|n| {
        n.get("NotIncremental")
            .map(|w| w["why"].as_str().unwrap().to_string())
    })
}

/// Render `ini` in a copy of `dir` with pipov (incremental) and stock, compare, check the path.
fn case(dir: &str, ini: &str, extra: &[&str], expect: Expect, single_thread: bool) {
    case_with(dir, ini, extra, &[], expect, single_thread);
}

/// Render `ini` (with `extra`) in a copy of `dir` with stock and with pipov (given `ours` too),
/// assert every frame is the same; returns pipov's run report.
fn render_and_compare(
    dir: &str,
    ini: &str,
    extra: &[&str],
    ours: &[&str],
    single_thread: bool,
) -> serde_json::Value {
    let copy = copy_scene(dir);
    let d = copy.path();
    let mut args = vec![ini];
    args.extend_from_slice(extra);
    let s = stock(d, &args, &d.join("stock"), single_thread);
    assert!(s.status.success(), "{dir}: stock failed: {}", stderr(&s));
    let out = d.join("ours");
    std::fs::create_dir_all(&out).unwrap();
    let o = format!("+O{}/", out.display());
    let mut pipov_args = args.clone();
    pipov_args.extend(["--quiet", "--report", "run.json", o.as_str()]);
    pipov_args.extend_from_slice(ours);
    let r = pipov(d, &pipov_args);
    assert!(r.status.success(), "{dir}: {}", stderr(&r));
    assert_same_frames(&out, &d.join("stock"));
    report(d)
}

/// [`case`], with `ours` passed to pipov only; returns the run report.
fn case_with(
    dir: &str,
    ini: &str,
    extra: &[&str],
    ours_only: &[&str],
    expect: Expect,
    single_thread: bool,
) -> serde_json::Value {
    let mut ours = vec!["--mode", "incremental"];
    ours.extend_from_slice(ours_only);
    let rep = render_and_compare(dir, ini, extra, &ours, single_thread);
    let phases = phases(&rep);
    match expect {
        Expect::Incremental => {
            assert_eq!(fallback_reason(&rep), None, "{dir} fell back");
            assert!(phases.contains(&"extents"), "{dir}: {phases:?}");
            let inc = &rep["incremental"];
            assert!(inc.is_object(), "{dir}: no incremental figures");
            let marked = inc["marked_pixels"].as_u64().unwrap();
            let changed = inc["changed_pixels"].as_u64().unwrap();
            assert!(
                marked >= changed,
                "{dir}: marked {marked} < changed {changed}"
            );
        }
        Expect::Partly(why) => {
            let reason = fallback_reason(&rep).unwrap_or_else(|| panic!("{dir}: no note"));
            assert!(reason.contains(why), "{dir}: note {reason:?} lacks {why:?}");
            assert!(
                phases.contains(&"extents") && phases.contains(&"windows"),
                "{dir}: {phases:?}"
            );
            assert!(
                rep["incremental"].is_object(),
                "{dir}: no incremental figures"
            );
        }
        Expect::Complete(why) => {
            let reason = fallback_reason(&rep).unwrap_or_else(|| panic!("{dir} did not fall back"));
            assert!(
                reason.contains(why),
                "{dir}: reason {reason:?} lacks {why:?}"
            );
            assert!(!phases.contains(&"extents"), "{dir}: {phases:?}");
        }
    }
    rep
}

fn matrix(name: &str, expect: Expect) {
    case(
        &format!("scenes/matrix/{name}"),
        &format!("{name}.ini"),
        &[],
        expect,
        false,
    );
}

#[test]
fn seen_only_in_a_mirror_or_through_glass() {
    matrix("mirror-only", Expect::Incremental);
    matrix("glass-only", Expect::Incremental);
}

#[test]
fn shadows_far_from_the_object() {
    matrix("far-shadow-point", Expect::Incremental);
    matrix("far-shadow-area", Expect::Incremental);
}

#[test]
fn textures_macros_loops_includes_and_one_frame_objects() {
    for name in [
        "texture-change",
        "macro-motion",
        "while-motion",
        "include-motion",
        "one-frame",
    ] {
        matrix(name, Expect::Incremental);
    }
}

#[test]
fn object_flags_and_fog() {
    for name in ["no-shadow", "no-reflection", "no-image", "fog"] {
        matrix(name, Expect::Incremental);
    }
}

#[test]
fn a_camera_cut_is_incremental_before_the_cut() {
    matrix(
        "camera-cut",
        Expect::Partly("frames 3-5 rendered completely"),
    );
    // `analyze` decides each frame as rendering does.
    let copy = copy_scene("scenes/matrix/camera-cut");
    let args = [
        "analyze",
        "camera-cut.ini",
        "--json",
        "--mode",
        "incremental",
    ];
    let r = pipov(copy.path(), &args);
    assert!(r.status.success(), "{}", stderr(&r));
    let a: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let modes: Vec<(i64, &str)> = a["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| (f["frame"].as_i64().unwrap(), f["mode"].as_str().unwrap()))
        .collect();
    assert_eq!(
        modes,
        [
            (1, "incremental"),
            (2, "incremental"),
            (3, "complete"),
            (4, "complete"),
            (5, "complete")
        ]
    );
    let reason = a["frames"][2]["reason"].as_str().unwrap();
    assert!(reason.contains("differ from frame 1"), "{reason}");
}

#[test]
fn fallbacks_say_why_and_stay_exact() {
    matrix("moving-camera", Expect::Complete("camera"));
    matrix("moving-light", Expect::Complete("light"));
    matrix("unbounded-dynamic", Expect::Complete("unbounded"));
    for (name, why) in [
        ("radiosity", "radiosity"),
        ("photons", "photons"),
        ("media-moving", "media"),
        ("jittered-area-light", "jitter"),
    ] {
        case(
            &format!("scenes/matrix/{name}"),
            &format!("{name}.ini"),
            &[],
            Expect::Complete(why),
            true,
        );
    }
}

/// Every plan note of a run report, as text.
fn notes(r: &serde_json::Value) -> String {
    r["notes"].to_string()
}

#[test]
fn what_the_scan_cannot_follow_takes_the_safe_path_in_every_mode() {
    // A computed include name hides the moving ball: whole frames, one thread, in order.
    for mode in [&["--mode", "incremental"][..], &["--mode", "auto"], &[]] {
        let rep = render_and_compare(
            "scenes/matrix/computed-include-motion",
            "computed-include-motion.ini",
            &[],
            mode,
            true,
        );
        let n = notes(&rep);
        assert!(n.contains("computed file name"), "{mode:?}: {n}");
        assert!(n.contains("InOrder"), "{mode:?}: {n}");
        assert!(!phases(&rep).contains(&"extents"), "{mode:?}: {n}");
    }
    // Radiosity switched on behind one is rendered whole, like stock +WT1.
    case(
        "scenes/matrix/computed-include-radiosity",
        "computed-include-radiosity.ini",
        &[],
        Expect::Complete("computed file name"),
        true,
    );
    // An include found only through Library_Path, by a name POV-Ray completes with `.inc`, is
    // followed: the ball in it is found and the frames are incremental.
    matrix("library-path-include", Expect::Incremental);
}

/// A macro that writes a file counts only where the scene calls it (issue 11): uncalled, the
/// scene is incremental; called, its frames render in order in one run; both equal stock.
#[test]
fn a_macro_that_writes_files_counts_only_where_it_is_called() {
    matrix("uncalled-macro-fopen", Expect::Incremental);
    let rep = case_with(
        "scenes/matrix/called-macro-fopen",
        "called-macro-fopen.ini",
        &[],
        &[],
        Expect::Complete("writes files"),
        true,
    );
    assert!(notes(&rep).contains("InOrder"), "{}", notes(&rep));
}

/// A texture with `crand` counts only where the scene uses it (issue 11): unused, the scene is
/// incremental; used, it renders completely; both equal stock `+WT1`.
#[test]
fn a_texture_with_crand_counts_only_where_it_is_used() {
    case(
        "scenes/matrix/unused-texture-crand",
        "unused-texture-crand.ini",
        &[],
        Expect::Incremental,
        true,
    );
    case(
        "scenes/matrix/used-texture-crand",
        "used-texture-crand.ini",
        &[],
        Expect::Complete("crand"),
        true,
    );
}

/// A feature behind `#if` on a literal constant counts only if the branch can run (issue 11):
/// radiosity switched off by `#declare Use_Rad = off;` leaves the scene incremental; switched
/// on, it renders completely; both equal stock `+WT1`.
#[test]
fn radiosity_behind_a_constant_if_counts_only_when_it_runs() {
    case(
        "scenes/matrix/if-off-radiosity",
        "if-off-radiosity.ini",
        &[],
        Expect::Incremental,
        true,
    );
    case(
        "scenes/matrix/if-on-radiosity",
        "if-on-radiosity.ini",
        &[],
        Expect::Complete("radiosity"),
        true,
    );
}

#[test]
fn a_side_effect_behind_a_computed_include_happens_once_per_frame_in_order() {
    let ini = "computed-include-append.ini";
    let stock_copy = copy_scene("scenes/matrix/computed-include-append");
    let s = stock(
        stock_copy.path(),
        &[ini],
        &stock_copy.path().join("out"),
        true,
    );
    assert!(s.status.success(), "{}", stderr(&s));
    let expected = std::fs::read_to_string(stock_copy.path().join("frames.log")).unwrap();
    assert_eq!(expected.lines().count(), 6, "{expected}");
    for mode in ["auto", "complete", "incremental", "single"] {
        let copy = copy_scene("scenes/matrix/computed-include-append");
        let d = copy.path();
        let out = format!("+O{}/", d.join("out").display());
        std::fs::create_dir_all(d.join("out")).unwrap();
        let r = pipov(d, &[ini, "--mode", mode, "--report", "run.json", &out]);
        assert!(r.status.success(), "{mode}: {}", stderr(&r));
        let log = std::fs::read_to_string(d.join("frames.log")).unwrap();
        assert_eq!(log, expected, "{mode}: frames.log");
        assert_same_frames(&d.join("out"), &stock_copy.path().join("out"));
        assert!(notes(&report(d)).contains("InOrder"), "{mode}");
    }
}

#[test]
fn a_parse_error_at_one_frame_fails_like_stock_and_data_files_are_read() {
    let copy = copy_scene("scenes/matrix/parse-error-frame");
    let d = copy.path();
    let r = pipov(d, &["parse-error-frame.ini", "--mode", "incremental"]);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    assert!(stderr(&r).contains("frame 3"), "{}", stderr(&r));
    let s = stock(d, &["parse-error-frame.ini"], &d.join("stock"), false);
    assert_eq!(s.status.code(), Some(1));
    assert_same_frames(d, &d.join("stock"));
    matrix("reads-data", Expect::Incremental);
}

const SAMPLES: &str = "/usr/share/povray-3.7/scenes/animations";

#[test]
fn povray_sample_animations() {
    for (name, ini, extra) in [
        ("ambient", "ambient.ini", vec![]),
        ("clockd", "clockd.ini", vec![]),
        ("diffuse", "diffuse.ini", vec![]),
        ("float1", "float1.ini", vec![]),
        ("float2", "float2.ini", vec![]),
        ("float3", "float3.ini", vec![]),
        ("float4", "float4.ini", vec![]),
        ("reflection", "reflection.ini", vec!["+Ireflection.pov"]),
        ("speclr", "speclr.ini", vec![]),
        ("vect1", "vect1.ini", vec![]),
        ("vect2", "vect2.ini", vec![]),
        ("quilted", "plotqlt.ini", vec![]),
    ] {
        let mut args = vec!["+W64", "+H48"];
        args.extend(extra);
        case(
            &format!("{SAMPLES}/{name}"),
            ini,
            &args,
            Expect::Incremental,
            false,
        );
    }
    case(
        &format!("{SAMPLES}/camera2"),
        "camera2.ini",
        &["+W64", "+H48"],
        Expect::Complete("camera"),
        false,
    );
    case(
        &format!("{SAMPLES}/splinefollow"),
        "splinefollow.ini",
        &["+W64", "+H48"],
        Expect::Complete("camera"),
        false,
    );
    case(
        &format!("{SAMPLES}/raddem"),
        "raddem.ini",
        &["+W64", "+H48"],
        Expect::Complete("radiosity"),
        true,
    );
}

#[test]
fn the_papers_scenes_small() {
    // Against single-threaded stock: with several threads stock is not repeatable on these
    // (measured on balls: ±1 in one pixel of some frames).
    for name in ["balls", "magglass", "swing"] {
        case(
            &format!("scenes/{name}"),
            &format!("{name}-small.ini"),
            &[],
            Expect::Incremental,
            true,
        );
    }
}

#[test]
fn probes_restricted_to_their_parents_windows_stay_exact() {
    // Three halvings of 8 frames: probes of 4, 2 and 1 frames, each in its parent's windows.
    for (dir, ini) in [
        ("scenes/balls", "balls-small.ini"),
        ("scenes/matrix/glass-only", "glass-only.ini"),
        ("scenes/matrix/far-shadow-area", "far-shadow-area.ini"),
    ] {
        let rep = case_with(
            dir,
            ini,
            &[],
            &["--probe-levels", "3"],
            Expect::Incremental,
            true,
        );
        let windowed = rep["tasks"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|t| t["phase"] == "probes" && !t["window"].is_null())
            .count();
        assert!(windowed > 0, "{dir}: no probe was restricted to a window");
    }
}

#[test]
fn command_line_overrides_of_the_analysis() {
    let dir = copy_scene("scenes/matrix/mirror-only");
    let d = dir.path();
    // K only looks time-dependent; --static K says so, and the frames stay exact.
    std::fs::write(
        d.join("k.pov"),
        "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n#declare K = clock * 0;\n\
         #declare R = 0.5;\ncamera { location <0, 1, -4> look_at 0 }\n\
         light_source { <3, 5, -4> color rgb 1 }\nplane { y, -1 pigment { checker } }\n\
         sphere { <K, 0, 0>, 1 pigment { color rgb <1, 0, 0> } }\n\
         sphere { <clock * 2 - 1, -0.5, -1>, R pigment { color rgb <0, 1, 0> } }\n",
    )
    .unwrap();
    let analyze = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["analyze", "k.pov", "+KFF4", "--json"];
        args.extend_from_slice(extra);
        let r = pipov(d, &args);
        assert!(r.status.success(), "{}", stderr(&r));
        serde_json::from_slice(&r.stdout).unwrap()
    };
    let dynamic = |a: &serde_json::Value, line: u32| -> bool {
        a["statements"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| {
                s["place"]
                    .as_str()
                    .unwrap()
                    .ends_with(&format!("k.pov:{line}"))
            })
            .unwrap()["dynamic"]
            .as_bool()
            .unwrap()
    };
    let plain = analyze(&[]);
    assert!(dynamic(&plain, 8), "uses K, which uses clock");
    assert!(!dynamic(&plain, 7));
    let overridden = analyze(&["--static", "K", "--dynamic", "R"]);
    assert!(!dynamic(&overridden, 8), "--static K");
    assert!(dynamic(&overridden, 9));
    let s = stock(
        d,
        &["k.pov", "+KFF4", "+W64", "+H48", "+A0.3"],
        &d.join("stock"),
        false,
    );
    assert!(s.status.success(), "{}", stderr(&s));
    let out = d.join("ours");
    std::fs::create_dir_all(&out).unwrap();
    let o = format!("+O{}/", out.display());
    let r = pipov(
        d,
        &[
            "k.pov",
            "+KFF4",
            "+W64",
            "+H48",
            "+A0.3",
            "--static",
            "K",
            "--quiet",
            o.as_str(),
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    assert_same_frames(&out, &d.join("stock"));
}

/// `--mode auto` on an animation long enough to estimate: it renders the first frames
/// completely while it estimates, says what it chose and why, and every frame equals stock's.
#[test]
fn auto_estimates_then_chooses_and_stays_exact() {
    for (dir, ini, extra) in [
        (
            "scenes/matrix/mirror-only",
            "mirror-only.ini",
            ["+KFF12", "-A", "+W192", "+H144"],
        ),
        (
            "scenes/matrix/far-shadow-point",
            "far-shadow-point.ini",
            ["+KFF12", "-A", "+W192", "+H144"],
        ),
    ] {
        let rep = render_and_compare(dir, ini, &extra, &[], false);
        let phases = phases(&rep);
        assert!(phases.contains(&"estimate"), "{dir}: {phases:?}");
        let why: Vec<String> = rep["notes"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|n| {
                n.get("Auto")
                    .or_else(|| n.get("NotIncremental"))
                    .map(|w| w["why"].as_str().unwrap().to_string())
            })
            .collect();
        assert!(
            why.iter().any(|w| w.contains("estimated at")),
            "{dir}: {why:?}"
        );
        assert_eq!(rep["totals"]["frames_written"], 12, "{dir}");
    }
}

/// Where the moving part is small and cheap and the static part costly (bounce: a ball beside
/// glass), `auto` estimates, chooses incremental rendering, leaves the frames not yet started
/// to it, and every frame is stock's.
#[test]
fn auto_renders_incrementally_where_it_pays() {
    let rep = render_and_compare("scenes/bounce", "bounce-small.ini", &[], &[], true);
    let auto: Vec<&str> = rep["notes"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|n| n.get("Auto").map(|w| w["why"].as_str().unwrap()))
        .collect();
    assert_eq!(auto.len(), 1, "{:?}", rep["notes"]);
    assert!(auto[0].contains("estimated at"), "{auto:?}");
    let phases = phases(&rep);
    assert!(phases.contains(&"estimate"), "{phases:?}");
    assert!(phases.contains(&"windows"), "{phases:?}");
    assert_eq!(rep["mode"], "Incremental");
    assert_eq!(rep["totals"]["frames_written"], 40);
    // Some frames were left to incremental rendering.
    let inc = &rep["incremental"];
    assert!(inc["frames"].as_u64().unwrap() > 0, "{inc}");
    // Task ids are unique over the estimate and the incremental phases (they once restarted at
    // 0 after the estimate, and the progress display and the report then told tasks apart
    // differently).
    let mut ids: Vec<u64> = rep["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["id"].as_u64().unwrap())
        .collect();
    let n = ids.len();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), n, "task ids repeat: {:?}", rep["tasks"]);
    assert_eq!(rep["totals"]["tasks"].as_u64(), Some(n as u64));
}
