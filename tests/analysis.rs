//! The scene analysis (`pipov::scene::analysis`) on small fixtures, one rule each, and on the
//! sample animations Debian ships. No POV-Ray runs.

mod common;

use std::path::{Path, PathBuf};

use common::{INCLUDES, SAMPLES, installed};
use pipov::scene::analysis::{Analysis, Annotation, Kind, SceneStatement, analyze};

fn cases() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/analysis-cases")
}

fn case(name: &str) -> Analysis {
    analyze(Path::new(name), None, &cases(), &[PathBuf::from("lib")]).unwrap()
}

fn keyword(s: &SceneStatement) -> String {
    match &s.kind {
        Kind::Object { keyword } | Kind::Global { keyword } => keyword.clone(),
        Kind::Light { .. } => "light_source".into(),
        Kind::Camera => "camera".into(),
    }
}

/// The statements as (keyword, dynamic), in order.
fn summary(a: &Analysis) -> Vec<(String, bool)> {
    a.statements
        .iter()
        .map(|s| (keyword(s), s.dynamic.is_some()))
        .collect()
}

fn expect(a: &Analysis, want: &[(&str, bool)]) {
    let got = summary(a);
    let want: Vec<(String, bool)> = want.iter().map(|(k, d)| (k.to_string(), *d)).collect();
    assert_eq!(got, want, "statements: {:#?}", a.statements);
}

fn text(s: &SceneStatement) -> String {
    let bytes = std::fs::read(&s.file).unwrap();
    String::from_utf8_lossy(&bytes[s.bytes.clone()]).into_owned()
}

fn why(s: &SceneStatement) -> &str {
    s.dynamic.as_ref().map_or("", |w| w.text.as_str())
}

#[test]
fn direct_use_of_the_clock() {
    let a = case("direct.pov");
    expect(
        &a,
        &[
            ("global_settings", false),
            ("camera", false),
            ("light_source", false),
            ("background", false),
            ("sphere", true),
            ("box", false),
            ("cylinder", true),
            ("torus", true),
        ],
    );
    assert_eq!(why(&a.statements[4]), "uses clock");
    assert_eq!(why(&a.statements[6]), "uses clock_delta");
    assert!(a.warnings.is_empty(), "{:?}", a.warnings);
    assert_eq!(a.files, [cases().join("direct.pov")]);
}

#[test]
fn through_declare_chains() {
    let a = case("chain.pov");
    expect(
        &a,
        &[
            ("sphere", true),
            ("sphere", false),
            ("object", true),
            ("sphere", false),
            ("box", true),
        ],
    );
    assert_eq!(
        why(&a.statements[0]),
        "uses B (declared from A at chain.pov:2)"
    );
    assert_eq!(
        why(&a.statements[2]),
        "uses Ball (declared from Pos at chain.pov:7)"
    );
    let names: Vec<&str> = a
        .dynamic_identifiers
        .iter()
        .map(|(n, _)| n.as_str())
        .collect();
    assert_eq!(names, ["A", "B", "Pos", "Ball", "Arr"]);
    assert_eq!(
        a.dynamic_identifiers[0].1.text,
        "declared from clock at chain.pov:1"
    );
}

#[test]
fn through_macros() {
    let a = case("macro.pov");
    expect(
        &a,
        &[
            ("sphere", true),
            ("torus", false),
            ("box", true),
            ("object", false),
            ("object", true),
            ("cone", false),
        ],
    );
    assert_eq!(a.statements[0].in_macro.as_deref(), Some("Ball"));
    assert_eq!(a.statements[1].in_macro.as_deref(), Some("Ring"));
    assert_eq!(a.statements[3].in_macro, None);
    assert!(
        why(&a.statements[0]).contains("clock"),
        "{}",
        why(&a.statements[0])
    );
    assert!(
        why(&a.statements[2]).contains("Glob"),
        "{}",
        why(&a.statements[2])
    );
    assert!(
        why(&a.statements[4]).contains("macro Mover"),
        "{}",
        why(&a.statements[4])
    );
    let macros: Vec<&str> = a.dynamic_macros.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(macros, ["Ball", "Mover"]);
}

#[test]
fn through_loop_bounds() {
    let a = case("whileloop.pov");
    expect(
        &a,
        &[
            ("sphere", true),
            ("box", false),
            ("union", false),
            ("sphere", true),
        ],
    );
    assert!(a.statements[0].in_loop && a.statements[1].in_loop);
    assert!(!a.statements[2].in_loop);
    assert!(
        why(&a.statements[0])
            .starts_with("inside #while at whileloop.pov:3 whose condition uses N"),
        "{}",
        why(&a.statements[0])
    );
    // K's last value depends on Stop, which the loop's own body makes dynamic.
    assert!(
        why(&a.statements[3]).contains("uses K"),
        "{}",
        why(&a.statements[3])
    );
    assert_eq!(a.statements[2].assigns, ["J"]);
}

#[test]
fn conditionals_on_the_frame_number() {
    let a = case("frame.pov");
    expect(
        &a,
        &[
            ("sphere", true),
            ("box", true),
            ("cone", false),
            ("torus", true),
            ("disc", false),
            ("triangle", true),
        ],
    );
    assert_eq!(
        why(&a.statements[0]),
        "inside #if at frame.pov:2 whose condition uses frame_number"
    );
    assert!(a.statements[4].in_loop && !a.statements[3].in_loop);
    assert!(
        why(&a.statements[5]).contains("#for"),
        "{}",
        why(&a.statements[5])
    );
}

#[test]
fn rand_streams_drawn_in_dynamic_loops() {
    let a = case("rand.pov");
    expect(
        &a,
        &[
            ("sphere", false),
            ("box", true),
            ("cone", false),
            ("torus", true),
        ],
    );
    assert!(
        why(&a.statements[1]).contains("rand(S) drawn at rand.pov:8"),
        "{}",
        why(&a.statements[1])
    );
    assert!(a.statements[0].assigns.contains(&"S".to_string()));
}

#[test]
fn includes_are_followed_in_reading_order() {
    let a = case("includes.pov");
    let inc = cases().join("lib/moving.inc");
    expect(
        &a,
        &[
            ("cylinder", true),
            ("plane", false),
            ("sphere", true),
            ("box", false),
        ],
    );
    assert_eq!(a.statements[0].file, inc);
    assert_eq!(a.statements[0].line, 3);
    assert_eq!(
        text(&a.statements[0]),
        "cylinder { 0, y, 1 translate x*Speed }"
    );
    assert_eq!(a.statements[2].file, cases().join("includes.pov"));
    assert_eq!(
        why(&a.statements[2]),
        "uses Speed (declared from clock at lib/moving.inc:2)"
    );
    assert_eq!(
        a.files,
        [
            cases().join("includes.pov"),
            cases().join("lib/colors.inc"),
            inc
        ]
    );
    // `#local` in an include file stays there.
    assert!(a.dynamic_identifiers.iter().any(|(n, _)| n == "Hidden"));
    assert_eq!(a.warnings.len(), 2, "{:?}", a.warnings);
    assert!(a.warnings[0].contains("missing-file.inc"));
    assert!(a.warnings[1].contains("computed file name at includes.pov:6"));
    assert!(a.warnings[1].contains("frame_number"), "{}", a.warnings[1]);
}

#[test]
fn header_is_read_first() {
    let a = analyze(
        Path::new("chain.pov"),
        Some("moving.inc"),
        &cases(),
        &[PathBuf::from("lib")],
    )
    .unwrap();
    assert_eq!(keyword(&a.statements[0]), "cylinder");
    assert_eq!(a.files[0], cases().join("chain.pov"));
    assert_eq!(a.files[1], cases().join("lib/moving.inc"));
}

#[test]
fn missing_input_is_an_error() {
    assert!(analyze(Path::new("nope.pov"), None, &cases(), &[]).is_err());
}

#[test]
fn comments_and_strings_do_not_count() {
    let a = case("comments.pov");
    expect(&a, &[("sphere", false), ("text", false), ("box", false)]);
}

#[test]
fn annotations_override() {
    let a = case("annotations.pov");
    expect(
        &a,
        &[
            ("sphere", false),
            ("box", true),
            ("cone", true),
            ("torus", false),
            ("cylinder", false),
            ("disc", true),
        ],
    );
    let ann: Vec<_> = a.statements.iter().map(|s| s.annotation).collect();
    assert_eq!(
        ann,
        [
            Some(Annotation::Static),
            Some(Annotation::Dynamic),
            Some(Annotation::Dynamic),
            None,
            Some(Annotation::Static),
            None,
        ]
    );
    assert_eq!(why(&a.statements[1]), "annotated // pipov: dynamic");
    assert!(a.dynamic_identifiers.iter().any(|(n, _)| n == "Unused"));
    assert!(!a.dynamic_identifiers.iter().any(|(n, _)| n == "Wobble"));
}

#[test]
fn csg_children_are_part_of_their_parent() {
    let a = case("csg.pov");
    let got: Vec<(String, bool, bool)> = a
        .statements
        .iter()
        .map(|s| (keyword(s), s.unbounded, s.contains_light))
        .collect();
    let want = [
        ("union", false, false),
        ("object", false, false),
        ("union", false, true),
        ("object", false, true),
        ("plane", true, false),
        ("union", true, false),
        ("plane", false, false),
        ("intersection", false, false),
        ("box", true, false),
        ("quartic", true, false),
        ("object", true, false),
        ("#default", false, false),
        ("fog", false, false),
        ("media", false, false),
        ("intersection", false, false),
    ];
    let want: Vec<(String, bool, bool)> = want
        .iter()
        .map(|(k, u, l)| (k.to_string(), *u, *l))
        .collect();
    assert_eq!(got, want);
    assert!(a.statements.iter().all(|s| s.dynamic.is_none()));
    assert!(matches!(a.statements[13].kind, Kind::Global { .. }));
}

#[test]
fn byte_ranges_slice_exactly_the_statement() {
    for name in [
        "direct.pov",
        "chain.pov",
        "macro.pov",
        "whileloop.pov",
        "frame.pov",
        "rand.pov",
        "includes.pov",
        "comments.pov",
        "annotations.pov",
        "csg.pov",
    ] {
        let a = case(name);
        for s in &a.statements {
            let t = text(s);
            assert!(t.starts_with(&keyword(s)), "{name}: {t:?}");
            assert!(t.ends_with('}'), "{name}: {t:?}");
            let opens = t.matches('{').count();
            assert_eq!(opens, t.matches('}').count(), "{name}: {t:?}");
        }
    }
    let a = case("whileloop.pov");
    assert_eq!(
        text(&a.statements[2]),
        "union {\n  #declare J = 0;\n  #while (J < 4)\n    cylinder { 0, y, 0.1 translate x*J }\n    #declare J = J + 1;\n  #end\n}"
    );
    assert_eq!((a.statements[2].line, a.statements[2].end_line), (12, 18));
    let a = case("csg.pov");
    assert_eq!(
        text(&a.statements[11]),
        "#default { finish { ambient 0.1 } }"
    );
}

// The sample animations Debian ships (package povray-examples): a test fails, saying what to
// install, if they are missing.

/// The analysis of `animations/DIR/FILE` of POV-Ray's samples.
fn sample(dir: &str, file: &str) -> Analysis {
    let cwd = Path::new(SAMPLES).join("animations").join(dir);
    installed(cwd.join(file));
    let includes = installed(INCLUDES);
    analyze(Path::new(file), None, &cwd, &[includes]).unwrap()
}

fn main_file_statements(a: &Analysis) -> impl Iterator<Item = &SceneStatement> {
    let main = a.files[0].clone();
    a.statements.iter().filter(move |s| s.file == main)
}

#[test]
fn incremental_sample_animations_have_a_static_frame_and_moving_objects() {
    for (dir, file) in [
        ("ambient", "ambient.pov"),
        ("clockd", "clockd.pov"),
        ("diffuse", "diffuse.pov"),
        ("float1", "float1.pov"),
        ("float2", "float2.pov"),
        ("float3", "float3.pov"),
        ("float4", "float4.pov"),
        ("reflection", "reflection.pov"),
        ("speclr", "speclr.pov"),
        ("vect1", "vect1.pov"),
        ("vect2", "vect2.pov"),
        ("quilted", "plotqlt.pov"),
    ] {
        let a = sample(dir, file);
        assert!(a.warnings.is_empty(), "{file}: {:?}", a.warnings);
        let mut dynamic_objects = 0;
        for s in &a.statements {
            match &s.kind {
                Kind::Object { .. } => {
                    if s.dynamic.is_some() {
                        dynamic_objects += 1;
                        assert!(!s.unbounded, "{file}: a moving unbounded object {s:?}");
                    }
                }
                _ => assert!(s.dynamic.is_none(), "{file}: {s:#?}"),
            }
        }
        assert!(dynamic_objects >= 1, "{file}: {:#?}", a.statements);
        assert!(
            a.statements.iter().any(|s| s.kind == Kind::Camera),
            "{file}"
        );
    }
}

#[test]
fn moving_cameras_are_dynamic() {
    for (dir, file) in [
        ("camera2", "camera2.pov"),
        ("splinefollow", "splinefollow.pov"),
    ] {
        let a = sample(dir, file);
        let cameras: Vec<_> = a
            .statements
            .iter()
            .filter(|s| s.kind == Kind::Camera)
            .collect();
        assert!(
            cameras.iter().any(|s| s.dynamic.is_some()),
            "{file}: {cameras:#?}"
        );
        for s in &a.statements {
            if matches!(s.kind, Kind::Light { .. } | Kind::Global { .. }) {
                assert!(s.dynamic.is_none(), "{file}: {s:#?}");
            }
        }
    }
    let a = sample("splinefollow", "splinefollow.pov");
    // The first-person camera is the moving one; the default camera stands still.
    let cameras: Vec<_> = a
        .statements
        .iter()
        .filter(|s| s.kind == Kind::Camera)
        .collect();
    assert_eq!(cameras.len(), 2);
    assert!(cameras[0].dynamic.is_none());
    assert_eq!(why(cameras[1]), "uses clock");
    // The six aircraft follow the spline; the yellow track (a loop in a union) does not move.
    let main: Vec<_> = main_file_statements(&a).collect();
    let aircraft = main
        .iter()
        .filter(|s| text(s).starts_with("object { Aircraft"))
        .count();
    assert_eq!(aircraft, 6);
    assert!(
        main.iter()
            .filter(|s| text(s).starts_with("object { Aircraft"))
            .all(|s| s.dynamic.is_some())
    );
    let track = main.last().unwrap();
    assert_eq!(keyword(track), "union");
    assert!(track.dynamic.is_none(), "{track:#?}");
}

#[test]
fn radiosity_sample() {
    let a = sample("raddem", "raddem.pov");
    let main: Vec<_> = main_file_statements(&a).collect();
    let got: Vec<(String, bool)> = main
        .iter()
        .map(|s| (keyword(s), s.dynamic.is_some()))
        .collect();
    let want: Vec<(String, bool)> = [
        ("global_settings", false),
        ("camera", false),
        ("light_source", false),
        ("light_source", false),
        ("box", false),
        ("box", true),
    ]
    .iter()
    .map(|(k, d)| (k.to_string(), *d))
    .collect();
    assert_eq!(got, want);
    assert!(text(main[0]).contains("radiosity"));
    // The room is an inverted box: infinite as far as bounds go.
    assert!(main[4].unbounded);
}

/// Sample scenes Debian ships (the animations and the advanced scenes; all of them with
/// `PIPOV_ALL_SCENES=1`): the analysis finishes, quickly, without panicking.
#[test]
fn sample_scenes_are_analysed() {
    let root = installed(SAMPLES);
    installed(INCLUDES);
    let mut stack = if std::env::var_os("PIPOV_ALL_SCENES").is_some() {
        vec![root.to_path_buf()]
    } else {
        vec![root.join("animations"), root.join("advanced")]
    };
    let mut count = 0;
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "pov") {
                let started = std::time::Instant::now();
                let a = analyze(
                    Path::new(p.file_name().unwrap()),
                    None,
                    &dir,
                    &[PathBuf::from(INCLUDES)],
                )
                .unwrap();
                let took = started.elapsed();
                assert!(took.as_secs() < 5, "{}: {took:?}", p.display());
                if std::env::var_os("PIPOV_PRINT").is_some() {
                    println!(
                        "{:>6} ms {:>4} statements {:>3} dynamic {:>2} warnings {}",
                        took.as_millis(),
                        a.statements.len(),
                        a.statements.iter().filter(|s| s.dynamic.is_some()).count(),
                        a.warnings.len(),
                        p.display()
                    );
                }
                count += 1;
            }
        }
    }
    assert!(count > 30, "{count} scenes");
}
