//! What the walker decides on small scenes, one rule each: which statements depend on time
//! and why, which identifiers and macros, what it follows and what it reports it could not.

use std::path::Path;

use super::*;
use crate::scene::analysis::Overrides;

/// What a walk of a scene found.
struct Walked {
    records: Vec<SceneStatement>,
    files: Vec<PathBuf>,
    dynamic_identifiers: Vec<(String, Why)>,
    dynamic_macros: Vec<(String, Why)>,
    warnings: Vec<String>,
    unfollowed: Vec<Unfollowed>,
    saw_write: bool,
    saw_read: bool,
}

impl Walked {
    /// The statement that starts on `line` of the input (`s.pov`).
    fn at(&self, line: u32) -> &SceneStatement {
        self.records
            .iter()
            .find(|s| s.line == line && s.file.ends_with("s.pov"))
            .unwrap_or_else(|| panic!("no statement at line {line}: {:#?}", self.records))
    }

    /// Why the statement on `line` is dynamic (None: static).
    fn why(&self, line: u32) -> Option<&str> {
        self.at(line).dynamic.as_ref().map(|w| w.text.as_str())
    }

    fn dynamic_ident(&self, name: &str) -> Option<&str> {
        self.dynamic_identifiers
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, w)| w.text.as_str())
    }
}

/// Walk `s.pov` (the first file) with the other files beside it, as `analyze_model` does
/// for an input without a header.
fn walk_with(files: &[(&str, &str)], overrides: Overrides) -> Walked {
    let d = tempfile::tempdir().unwrap();
    for (name, text) in files {
        let p = d.path().join(name);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    let model = SceneModel::read(Path::new("s.pov"), None, d.path(), &[], &[]).unwrap();
    let mut w = Walker::new(&model, false);
    w.overrides = overrides;
    let main = w.load(0);
    w.walk_file(main);
    Walked {
        records: w.records,
        files: w.files.iter().map(|f| f.path.clone()).collect(),
        dynamic_identifiers: w.dynamic_identifiers,
        dynamic_macros: w.dynamic_macros,
        warnings: w.warnings,
        unfollowed: w.unfollowed,
        saw_write: w.saw_write,
        saw_read: w.saw_read,
    }
}

fn walk(scene: &str) -> Walked {
    walk_with(&[("s.pov", scene)], Overrides::default())
}

#[test]
fn an_object_using_the_clock_is_dynamic_and_one_that_does_not_is_static() {
    let w = walk("sphere { <clock, 0, 0>, 1 }\nbox { 0, 1 }\ncone { 0, frame_number, y, 0 }\n");
    assert_eq!(w.records.len(), 3);
    assert_eq!(w.why(1), Some("uses clock"));
    assert_eq!(w.why(2), None);
    assert_eq!(w.why(3), Some("uses frame_number"));
    assert_eq!(
        w.at(1).kind,
        Kind::Object {
            keyword: "sphere".into()
        }
    );
    assert!(!w.at(1).in_loop && w.at(1).in_macro.is_none());
}

#[test]
fn a_declare_from_the_clock_makes_its_users_dynamic_through_a_chain() {
    let w = walk(
        "#declare X = clock * 2;\n#declare Y = X + 1;\n#declare Z = 3;\n\
             sphere { <Y, 0, 0>, 1 }\nsphere { <Z, 0, 0>, 1 }\n",
    );
    let why = w.why(4).unwrap();
    assert!(why.starts_with("uses Y"), "{why}");
    assert_eq!(w.why(5), None);
    assert!(w.dynamic_ident("X").unwrap().contains("clock"));
    assert!(w.dynamic_ident("Y").unwrap().contains("X"));
    assert_eq!(w.dynamic_ident("Z"), None);
}

#[test]
fn a_declare_made_constant_again_makes_later_users_static() {
    let w = walk("#declare X = clock;\nsphere { <X, 0, 0>, 1 }\n#declare X = 2;\nbox { -X, X }\n");
    assert!(w.why(2).is_some());
    assert_eq!(w.why(4), None, "{:#?}", w.records);
}

#[test]
fn a_macro_called_with_the_clock_is_dynamic_and_its_body_marked() {
    let w = walk(
        "#macro M(P)\n  sphere { <P, 0, 0>, 1 }\n#end\n\
             #macro N(P)\n  box { 0, P }\n#end\n\
             M(clock)\nN(2)\n",
    );
    let sphere = w.at(2);
    assert_eq!(sphere.in_macro.as_deref(), Some("M"));
    let why = sphere.dynamic.as_ref().unwrap().text.as_str();
    assert!(why.contains("macro M"), "{why}");
    assert_eq!(w.at(5).in_macro.as_deref(), Some("N"));
    assert_eq!(w.why(5), None);
    let macros: Vec<&str> = w.dynamic_macros.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(macros, ["M"]);
}

#[test]
fn a_macro_called_only_with_constants_stays_static() {
    let w = walk("#macro M(P)\n  sphere { <P, 0, 0>, 1 }\n#end\nM(1)\nM(2)\n");
    assert_eq!(w.why(2), None);
    assert!(w.dynamic_macros.is_empty());
}

#[test]
fn an_if_on_the_clock_makes_its_body_dynamic() {
    let w = walk(
        "#if (clock > 0.5)\n  sphere { 0, 1 }\n#else\n  torus { 1, 0.1 }\n#end\n\
             box { 0, 1 }\n#if (1)\n  cone { 0, 1, y, 0 }\n#end\n",
    );
    let why = w.why(2).unwrap();
    assert!(why.contains("inside #if") && why.contains("clock"), "{why}");
    assert!(w.why(4).is_some(), "the #else branch too");
    assert_eq!(w.why(6), None);
    assert_eq!(w.why(8), None, "a constant condition");
}

#[test]
fn a_declare_inside_an_if_on_the_clock_is_dynamic_after_it() {
    let w = walk("#declare R = 1;\n#if (clock > 0.5)\n  #declare R = 2;\n#end\nsphere { 0, R }\n");
    assert!(w.why(5).unwrap().contains("R"), "{:?}", w.why(5));
    assert!(w.dynamic_ident("R").is_some());
}

#[test]
fn a_switch_on_the_clock_makes_its_clauses_dynamic() {
    let w = walk(
        "#switch (frame_number)\n#case (1)\n  sphere { 0, 1 }\n#break\n#else\n  box { 0, 1 }\n#end\n",
    );
    assert!(w.why(3).unwrap().contains("#switch"), "{:?}", w.why(3));
    assert!(w.why(6).is_some());
}

#[test]
fn loops_mark_their_statements_and_a_time_dependent_bound_makes_them_dynamic() {
    let w = walk(
        "#declare I = 0;\n#while (I < clock * 10)\n  sphere { <I, 0, 0>, 0.1 }\n  #declare I = I + 1;\n#end\n\
             #for (J, 0, 3)\n  box { J, J + 1 }\n#end\n",
    );
    let s = w.at(3);
    assert!(s.in_loop);
    assert!(
        s.dynamic.as_ref().unwrap().text.contains("#while"),
        "{s:#?}"
    );
    let b = w.at(7);
    assert!(b.in_loop);
    assert_eq!(b.dynamic, None, "a constant #for range");
}

#[test]
fn includes_are_followed_where_they_happen() {
    let w = walk_with(
        &[
            (
                "s.pov",
                "#include \"moves.inc\"\nbox { 0, 1 }\nsphere { <P, 0, 0>, 1 }\n",
            ),
            (
                "moves.inc",
                "#declare P = clock;\ncylinder { 0, P * y, 1 }\n",
            ),
        ],
        Overrides::default(),
    );
    assert_eq!(w.files.len(), 2);
    assert!(w.files[1].ends_with("moves.inc"));
    let inc: Vec<&SceneStatement> = w
        .records
        .iter()
        .filter(|s| s.file.ends_with("moves.inc"))
        .collect();
    assert_eq!(inc.len(), 1);
    assert!(inc[0].dynamic.is_some());
    assert_eq!(w.why(2), None);
    assert!(w.why(3).unwrap().contains("uses P"), "{:?}", w.why(3));
    assert!(w.unfollowed.is_empty(), "{:?}", w.unfollowed);
}

#[test]
fn an_include_by_a_computed_or_missing_name_is_reported_not_followed() {
    let w = walk("#include concat(\"a\", \".inc\")\n#include \"gone.inc\"\nsphere { 0, 1 }\n");
    let whys: Vec<NotFollowed> = w.unfollowed.iter().map(|u| u.why).collect();
    assert_eq!(whys, [NotFollowed::ComputedName, NotFollowed::NotFound]);
    assert_eq!(w.unfollowed[0].place.line, 1);
    assert_eq!(w.unfollowed[1].place.line, 2);
    assert_eq!(w.warnings.len(), 2, "{:?}", w.warnings);
    assert_eq!(w.files.len(), 1);
}

#[test]
fn cameras_lights_and_globals_have_their_kinds() {
    let w = walk(
        "camera { location <0, 1, -4> look_at 0 }\nlight_source { <3, 5, -4> color rgb 1 }\n\
             global_settings { assumed_gamma 1 }\nfog { distance 5 }\n\
             union { light_source { 0 color rgb 1 } sphere { 0, 1 } }\n",
    );
    assert_eq!(w.at(1).kind, Kind::Camera);
    assert_eq!(w.at(2).kind, Kind::Light { in_object: false });
    assert_eq!(
        w.at(3).kind,
        Kind::Global {
            keyword: "global_settings".into()
        }
    );
    assert_eq!(
        w.at(4).kind,
        Kind::Global {
            keyword: "fog".into()
        }
    );
    let u = w.at(5);
    assert!(u.contains_light, "{u:#?}");
    assert!(!w.at(2).contains_light);
    assert!(w.records.iter().all(|s| s.dynamic.is_none()));
}

#[test]
fn a_moving_camera_is_dynamic() {
    let w = walk("camera { location <clock, 1, -4> look_at 0 }\n");
    assert_eq!(w.at(1).kind, Kind::Camera);
    assert_eq!(w.why(1), Some("uses clock"));
}

#[test]
fn planes_and_objects_made_of_them_are_unbounded_unless_bounded() {
    let w = walk(
        "plane { y, 0 }\nsphere { 0, 1 }\n#declare Floor = plane { y, -1 }\nobject { Floor }\n\
             intersection { plane { y, 0 } sphere { 0, 1 } bounded_by { sphere { 0, 1 } } }\n\
             object { Floor clipped_by { sphere { 0, 2 } } }\n",
    );
    assert!(w.at(1).unbounded);
    assert!(!w.at(2).unbounded);
    assert!(w.at(4).unbounded, "through an identifier: {:#?}", w.at(4));
    assert!(!w.at(5).unbounded, "bounded_by: {:#?}", w.at(5));
    assert!(!w.at(6).unbounded, "clipped_by: {:#?}", w.at(6));
}

#[test]
fn annotations_decide_over_the_text() {
    let w = walk(
        "// pipov: static\nsphere { <clock, 0, 0>, 1 }\nbox { -1, 1 } // pipov: dynamic\n\
             cone { 0, 1, y, 0 }\n",
    );
    assert_eq!(w.why(2), None);
    assert_eq!(w.at(2).annotation, Some(Annotation::Static));
    assert_eq!(w.why(3), Some("annotated // pipov: dynamic"));
    assert_eq!(w.at(3).annotation, Some(Annotation::Dynamic));
    assert_eq!(w.at(4).annotation, None);
    assert_eq!(w.why(4), None);
}

#[test]
fn overrides_name_identifiers_static_or_dynamic() {
    let scene = "#declare K = clock * 0;\n#declare R = 0.5;\nsphere { <K, 0, 0>, 1 }\n\
                     sphere { 0, R }\n";
    let plain = walk(scene);
    assert!(plain.why(3).is_some());
    assert_eq!(plain.why(4), None);
    let o = Overrides {
        dynamic: vec!["R".into()],
        constant: vec!["K".into()],
    };
    let w = walk_with(&[("s.pov", scene)], o);
    assert_eq!(w.why(3), None, "--static K");
    assert_eq!(w.why(4), Some("uses R (given as --dynamic)"));
}

#[test]
fn comments_and_strings_naming_the_clock_do_not_count() {
    let w = walk(
        "// clock\n/* clock */ sphere { 0, 1 }\n#declare T = \"clock\";\ntext { ttf \"a.ttf\" T 1, 0 }\n",
    );
    assert_eq!(w.why(2), None);
    assert_eq!(w.why(4), None);
    assert!(
        w.dynamic_identifiers.is_empty(),
        "{:?}",
        w.dynamic_identifiers
    );
}

#[test]
fn a_random_stream_drawn_under_a_time_dependent_condition_makes_later_draws_dynamic() {
    let w = walk(
        "#declare S = seed(1);\nsphere { <rand(S), 0, 0>, 1 }\n\
             #if (clock > 0.5)\n  #declare A = rand(S);\n#end\nbox { 0, rand(S) }\n",
    );
    assert_eq!(w.why(2), None, "drawn before anything depends on time");
    let why = w.why(6).unwrap();
    assert!(why.contains("rand(S)"), "{why}");
    assert!(w.at(2).assigns.contains(&"S".to_string()), "{:?}", w.at(2));
}

#[test]
fn file_writes_and_reads_are_seen() {
    let w = walk("#fopen F \"log.txt\" write\n#write (F, \"x\")\n#fclose F\nsphere { 0, 1 }\n");
    assert!(w.saw_write && !w.saw_read);
    let w = walk("#fopen F \"data.txt\" read\n#read (F, V)\nsphere { 0, V }\n");
    assert!(w.saw_read && !w.saw_write);
    assert_eq!(
        w.why(3),
        None,
        "a file no frame writes: the same in every frame"
    );
}
