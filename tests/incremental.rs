//! The stability matrix (docs/INCREMENTAL.md): each case renders with `--mode incremental`,
//! takes the path it must (asserted from the run report), and equals stock POV-Ray pixel for
//! pixel. Plus POV-Ray's own sample animations, and the paper's scenes (small versions). One
//! test per case (see tests/common for [`Case`]).

mod common;

use common::*;

/// A case of the matrix rendered with `--mode incremental`.
fn incremental(name: &str) -> Case {
    Case::matrix(name).mode(Mode::Incremental)
}

cases! {
    // Seen only in a mirror or through glass.
    mirror_only: incremental("mirror-only").expect(Expect::Incremental);
    glass_only: incremental("glass-only").expect(Expect::Incremental);
    // Shadows far from the object.
    far_shadow_point: incremental("far-shadow-point").expect(Expect::Incremental);
    far_shadow_area: incremental("far-shadow-area").expect(Expect::Incremental);
    // Textures, macros, loops, includes and one-frame objects.
    texture_change: incremental("texture-change").expect(Expect::Incremental);
    macro_motion: incremental("macro-motion").expect(Expect::Incremental);
    while_motion: incremental("while-motion").expect(Expect::Incremental);
    include_motion: incremental("include-motion").expect(Expect::Incremental);
    one_frame: incremental("one-frame").expect(Expect::Incremental);
    // Object flags and fog.
    no_shadow: incremental("no-shadow").expect(Expect::Incremental);
    no_reflection: incremental("no-reflection").expect(Expect::Incremental);
    no_image: incremental("no-image").expect(Expect::Incremental);
    fog: incremental("fog").expect(Expect::Incremental);
    /// Seen only directly (no shadow, nothing reflects or refracts it).
    direct_only: incremental("direct-only").expect(Expect::Incremental);
    /// Data files are read.
    reads_data: incremental("reads-data").expect(Expect::Incremental);
    // Fallbacks say why and stay exact.
    moving_camera_falls_back: incremental("moving-camera").expect(Expect::Complete("camera"));
    moving_light_falls_back: incremental("moving-light").expect(Expect::Complete("light"));
    unbounded_dynamic_falls_back:
        incremental("unbounded-dynamic").expect(Expect::Complete("unbounded"));
    radiosity_falls_back:
        incremental("radiosity").stock_one_thread().expect(Expect::Complete("radiosity"));
    photons_fall_back:
        incremental("photons").stock_one_thread().expect(Expect::Complete("photons"));
    moving_media_falls_back:
        incremental("media-moving").stock_one_thread().expect(Expect::Complete("media"));
    jittered_area_light_falls_back:
        incremental("jittered-area-light").stock_one_thread().expect(Expect::Complete("jitter"));
    /// Radiosity switched on behind a computed include name is rendered whole, like stock +WT1.
    radiosity_behind_a_computed_include:
        incremental("computed-include-radiosity")
            .stock_one_thread()
            .expect(Expect::Complete("computed file name"));
    /// An include found only through Library_Path, by a name POV-Ray completes with `.inc`, is
    /// followed: the ball in it is found and the frames are incremental.
    library_path_include: incremental("library-path-include").expect(Expect::Incremental);
    /// A macro that writes a file counts only where the scene calls it (issue 11): uncalled,
    /// the scene is incremental.
    uncalled_macro_fopen: incremental("uncalled-macro-fopen").expect(Expect::Incremental);
    /// A texture with `crand` counts only where the scene uses it (issue 11): unused, the scene
    /// is incremental; used, it renders completely; both equal stock `+WT1`.
    unused_texture_crand:
        incremental("unused-texture-crand").stock_one_thread().expect(Expect::Incremental);
    used_texture_crand:
        incremental("used-texture-crand").stock_one_thread().expect(Expect::Complete("crand"));
    /// A feature behind `#if` on a literal constant counts only if the branch can run (issue
    /// 11): radiosity switched off by `#declare Use_Rad = off;` leaves the scene incremental;
    /// switched on, it renders completely; both equal stock `+WT1`.
    if_off_radiosity:
        incremental("if-off-radiosity").stock_one_thread().expect(Expect::Incremental);
    if_on_radiosity:
        incremental("if-on-radiosity").stock_one_thread().expect(Expect::Complete("radiosity"));
}

#[test]
fn a_camera_cut_is_incremental_before_the_cut() {
    incremental("camera-cut")
        .expect(Expect::Partly("frames 3-5 rendered completely"))
        .same_as_stock();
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

/// A computed include name hides the moving ball: whole frames, one thread, in order, in every
/// mode (`mode` None: pipov's default).
fn computed_include_motion(mode: Option<Mode>) {
    let mut case = Case::matrix("computed-include-motion").stock_one_thread();
    if let Some(m) = mode {
        case = case.mode(m);
    }
    let done = case.same_as_stock();
    let rep = done.report();
    let n = notes(rep);
    assert!(n.contains("computed file name"), "{mode:?}: {n}");
    assert!(n.contains("InOrder"), "{mode:?}: {n}");
    assert!(!phases(rep).contains(&"extents"), "{mode:?}: {n}");
}

#[test]
fn a_computed_include_takes_the_safe_path_incremental() {
    computed_include_motion(Some(Mode::Incremental));
}

#[test]
fn a_computed_include_takes_the_safe_path_auto() {
    computed_include_motion(Some(Mode::Auto));
}

#[test]
fn a_computed_include_takes_the_safe_path_by_default() {
    computed_include_motion(None);
}

/// A macro that writes a file counts only where the scene calls it (issue 11): called, its
/// frames render in order in one run, and equal stock.
#[test]
fn a_called_macro_that_writes_files_renders_in_order() {
    let done = incremental("called-macro-fopen")
        .stock_one_thread()
        .expect(Expect::Complete("writes files"))
        .same_as_stock();
    assert!(
        notes(done.report()).contains("InOrder"),
        "{}",
        notes(done.report())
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
        assert!(
            notes(&read_report(&d.join("run.json"))).contains("InOrder"),
            "{mode}"
        );
    }
}

#[test]
fn a_parse_error_at_one_frame_fails_like_stock() {
    let copy = copy_scene("scenes/matrix/parse-error-frame");
    let d = copy.path();
    let r = pipov(d, &["parse-error-frame.ini", "--mode", "incremental"]);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    assert!(stderr(&r).contains("frame 3"), "{}", stderr(&r));
    let s = stock(d, &["parse-error-frame.ini"], &d.join("stock"), false);
    assert_eq!(s.status.code(), Some(1));
    assert_same_frames(d, &d.join("stock"));
}

/// One of POV-Ray's sample animations, small, in `--mode incremental`.
fn sample(dir: &str, ini: &str) -> Case {
    Case::sample(&format!("animations/{dir}"))
        .ini(ini)
        .args(&["+W64", "+H48"])
        .mode(Mode::Incremental)
}

cases! {
    sample_ambient: sample("ambient", "ambient.ini").expect(Expect::Incremental);
    sample_clockd: sample("clockd", "clockd.ini").expect(Expect::Incremental);
    sample_diffuse: sample("diffuse", "diffuse.ini").expect(Expect::Incremental);
    sample_float1: sample("float1", "float1.ini").expect(Expect::Incremental);
    sample_float2: sample("float2", "float2.ini").expect(Expect::Incremental);
    sample_float3: sample("float3", "float3.ini").expect(Expect::Incremental);
    sample_float4: sample("float4", "float4.ini").expect(Expect::Incremental);
    sample_reflection:
        sample("reflection", "reflection.ini")
            .args(&["+Ireflection.pov"])
            .expect(Expect::Incremental);
    sample_speclr: sample("speclr", "speclr.ini").expect(Expect::Incremental);
    sample_vect1: sample("vect1", "vect1.ini").expect(Expect::Incremental);
    sample_vect2: sample("vect2", "vect2.ini").expect(Expect::Incremental);
    sample_quilted: sample("quilted", "plotqlt.ini").expect(Expect::Incremental);
    sample_camera2_falls_back: sample("camera2", "camera2.ini").expect(Expect::Complete("camera"));
    sample_splinefollow_falls_back:
        sample("splinefollow", "splinefollow.ini").expect(Expect::Complete("camera"));
    sample_raddem_falls_back:
        sample("raddem", "raddem.ini").stock_one_thread().expect(Expect::Complete("radiosity"));
    // The paper's scenes, small, against single-threaded stock: with several threads stock is
    // not repeatable on these (measured on balls: ±1 in one pixel of some frames).
    papers_balls:
        Case::scene("scenes/balls").ini("balls-small.ini").mode(Mode::Incremental)
            .stock_one_thread().expect(Expect::Incremental);
    papers_magglass:
        Case::scene("scenes/magglass").ini("magglass-small.ini").mode(Mode::Incremental)
            .stock_one_thread().expect(Expect::Incremental);
    papers_swing:
        Case::scene("scenes/swing").ini("swing-small.ini").mode(Mode::Incremental)
            .stock_one_thread().expect(Expect::Incremental);
}

/// Three halvings of 8 frames: probes of 4, 2 and 1 frames, each in its parent's windows.
fn probes_in_their_parents_windows(dir: &str, ini: &str) {
    let done = Case::scene(dir)
        .ini(ini)
        .mode(Mode::Incremental)
        .ours(&["--probe-levels", "3"])
        .stock_one_thread()
        .expect(Expect::Incremental)
        .same_as_stock();
    let windowed = done.report()["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| t["phase"] == "probes" && !t["window"].is_null())
        .count();
    assert!(windowed > 0, "{dir}: no probe was restricted to a window");
}

#[test]
fn probes_restricted_to_their_parents_windows_stay_exact_balls() {
    probes_in_their_parents_windows("scenes/balls", "balls-small.ini");
}

#[test]
fn probes_restricted_to_their_parents_windows_stay_exact_glass_only() {
    probes_in_their_parents_windows("scenes/matrix/glass-only", "glass-only.ini");
}

#[test]
fn probes_restricted_to_their_parents_windows_stay_exact_far_shadow_area() {
    probes_in_their_parents_windows("scenes/matrix/far-shadow-area", "far-shadow-area.ini");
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
fn auto_estimates_then_chooses(name: &str) {
    let done = Case::matrix(name)
        .args(&["+KFF12", "-A", "+W192", "+H144"])
        .same_as_stock();
    let rep = done.report();
    let phases = phases(rep);
    assert!(phases.contains(&"estimate"), "{name}: {phases:?}");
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
        "{name}: {why:?}"
    );
    assert_eq!(rep["totals"]["frames_written"], 12, "{name}");
}

#[test]
fn auto_estimates_then_chooses_and_stays_exact_mirror_only() {
    auto_estimates_then_chooses("mirror-only");
}

#[test]
fn auto_estimates_then_chooses_and_stays_exact_far_shadow_point() {
    auto_estimates_then_chooses("far-shadow-point");
}

/// Where the moving part is small and cheap and the static part costly (bounce: a ball beside
/// glass, every pixel supersampled), `auto` estimates, chooses incremental rendering, leaves the
/// frames it did not write to it, and every frame is stock's. (With the ini's threshold 0.3,
/// bounce at 160x120 is estimated at 75-84% of complete's time, where the margin is 80%, and
/// takes 0.85x: too close to tell; with threshold 0, ~49%, and it takes 0.70x.)
#[test]
fn auto_renders_incrementally_where_it_pays() {
    let done = Case::scene("scenes/bounce")
        .ini("bounce-small.ini")
        .args(&["+A0.0"])
        .stock_one_thread()
        .same_as_stock();
    let rep = done.report();
    let auto: Vec<&str> = rep["notes"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|n| n.get("Auto").map(|w| w["why"].as_str().unwrap()))
        .collect();
    assert_eq!(auto.len(), 1, "{:?}", rep["notes"]);
    assert!(auto[0].contains("estimated at"), "{auto:?}");
    let phases = phases(rep);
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
