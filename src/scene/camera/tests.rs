use std::path::Path;

use super::*;
use crate::scene::analysis::Overrides;

/// The model of the scene `text`'s last camera statement (other files: `more`).
fn model_of(text: &str, more: &[(&str, &str)]) -> Result<Camera, String> {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("s.pov"), text).unwrap();
    for (name, t) in more {
        std::fs::write(d.path().join(name), t).unwrap();
    }
    let m = SceneModel::read(Path::new("s.pov"), None, d.path(), &[], &[]).unwrap();
    let a = m.analysis(&Overrides::default());
    let s = a
        .statements
        .iter()
        .rfind(|s| s.kind == Kind::Camera)
        .expect("a camera statement");
    camera(&m, s)
}

fn view_of(text: &str) -> View {
    model_of(text, &[]).unwrap().view(80, 60).unwrap()
}

fn near(a: V3, b: V3) -> bool {
    (0..3).all(|i| (a[i] - b[i]).abs() < 1e-9)
}

pub(super) fn cube(centre: V3, half: f64) -> Aabb {
    Aabb {
        min: centre.map(|c| c - half),
        max: centre.map(|c| c + half),
    }
}

pub(super) fn rect(p: Projection) -> (u32, u32, u32, u32) {
    match p {
        Projection::Rect {
            start_col,
            end_col,
            start_row,
            end_row,
        } => (start_col, end_col, start_row, end_row),
        other => panic!("{other:?}"),
    }
}

#[test]
fn defaults_are_povrays() {
    let v = view_of("camera { }\n");
    assert_eq!(v.kind, CameraKind::Perspective);
    assert!(near(v.location, [0.0; 3]));
    assert!(near(v.direction, [0.0, 0.0, 1.0]));
    assert!(near(v.up, [0.0, 1.0, 0.0]));
    assert!(near(v.right, [1.33, 0.0, 0.0]));
}

#[test]
fn look_at_angle_sky_and_handedness() {
    let v = view_of("camera { location <0, 0, -5> look_at 0 }\n");
    assert!(near(v.direction, [0.0, 0.0, 1.0]));
    assert!(near(v.right, [1.33, 0.0, 0.0]));
    // angle acts before look_at whatever the order: the direction's length is kept.
    let v = view_of("camera { look_at <5, 0, 0> angle 90 location 0 }\n");
    assert!(near(v.direction, [0.665, 0.0, 0.0]), "{v:?}");
    assert!(near(v.right, [0.0, 0.0, -1.33]), "{v:?}");
    assert!(near(v.up, [0.0, 1.0, 0.0]));
    let v = view_of("camera { sky x look_at <0, 0, 1> }\n");
    assert!(near(v.up, [1.0, 0.0, 0.0]), "{v:?}");
    assert!(near(v.right, [0.0, -1.33, 0.0]), "{v:?}");
    let v = view_of("camera { right -1.33*x location -5*z look_at 0 }\n");
    assert!(
        near(v.right, [-1.33, 0.0, 0.0]),
        "left-handed stays so: {v:?}"
    );
    // Up parallel to direction: POV-Ray takes it as left-handed (prism3.inc, fractal3.pov).
    let v = view_of("camera { location <0, 3.3, 0> up z sky z look_at 0 }\n");
    assert!(near(v.right, [-1.33, 0.0, 0.0]), "{v:?}");
    assert!(near(v.up, [0.0, 0.0, 1.0]), "{v:?}");
    // Straight down: sky and view parallel, POV-Ray keeps the right vector given.
    let v = view_of("camera { location 5*y look_at 0 }\n");
    assert!(near(v.right, [1.33, 0.0, 0.0]), "{v:?}");
    assert!(near(v.up, [0.0, 0.0, 1.0]), "{v:?}");
}

#[test]
fn identifiers_image_size_and_transforms() {
    let cam = model_of(
        "#declare Loc = <0, 2, -5>;\n#declare Aspect = image_width/image_height;\n\
         camera { location Loc right x*Aspect look_at <0, 2, 0> }\n",
        &[],
    )
    .unwrap();
    assert!(near(cam.view(200, 100).unwrap().right, [2.0, 0.0, 0.0]));
    assert!(near(cam.view(80, 60).unwrap().location, [0.0, 2.0, -5.0]));
    let v = view_of("camera { location <0, 0, -5> look_at 0 rotate y*90 translate y }\n");
    assert!(near(v.location, [-5.0, 1.0, 0.0]), "{v:?}");
    assert!(near(v.direction, [1.0, 0.0, 0.0]), "{v:?}");
    let c = model_of(
        "#declare Cam = camera { location <0, 0, -5> look_at 0 }\ncamera { Cam translate x }\n",
        &[],
    )
    .unwrap();
    assert!(near(c.view(80, 60).unwrap().location, [1.0, 0.0, -5.0]));
}

#[test]
fn what_it_cannot_model_is_an_error_naming_it() {
    for (text, says) in [
        ("camera { fisheye angle 180 }", "fisheye"),
        ("camera { spherical }", "spherical"),
        ("camera { cylinder 1 }", "cylinder"),
        ("camera { ultra_wide_angle }", "ultra_wide_angle"),
        ("camera { panoramic }", "panoramic"),
        ("camera { omnimax }", "omnimax"),
        (
            "camera { aperture 0.4 blur_samples 20 focal_point 0 }",
            "aperture",
        ),
        ("camera { normal { bumps 0.5 } }", "normal"),
        ("camera { location <clock, 0, -5> }", "clock"),
        ("camera { location Nowhere }", "Nowhere"),
        ("#if (1) #declare L = 1; #end\ncamera { location L }", "L"),
        ("camera { #if (1) location 1 #end }", "#if"),
        ("#macro M() <0, 0, -5> #end\ncamera { location M() }", "M"),
        ("camera { Unknown_Cam }", "Unknown_Cam"),
        ("camera { matrix <1,0,0,0,1,0,0,0,1,0,0,0> }", "matrix"),
        ("#version 3.1;\ncamera { }", "version"),
        ("#default { camera { location -z } }\ncamera { }", "default"),
        ("camera { location 0 look_at 0 }", "look_at"),
        (
            "#include concat(\"c\", \"am.inc\")\ncamera { location -5*z }",
            "cannot follow",
        ),
    ] {
        let got = model_of(&format!("{text}\n"), &[]);
        assert!(
            got.as_ref().is_err_and(|e| e.contains(says)),
            "{text}: {got:?}"
        );
    }
    // Declared again in an include: not bound once.
    let twice = model_of(
        "#declare L = -5*z;\n#include \"l.inc\"\ncamera { location L }\n",
        &[("l.inc", "#declare L = -6*z;\n")],
    );
    assert!(twice.is_err(), "{twice:?}");
    assert!(model_of("#version 3.7;\ncamera { orthographic angle }\n", &[]).is_ok());
    // An identifier is a value, not the next modifier.
    let c = model_of(
        "#declare Zoom = 60;\ncamera { orthographic angle Zoom location -5*z }\n",
        &[],
    )
    .unwrap();
    assert_eq!(c.view(80, 60).unwrap().angle, Some(60.0));
}

#[test]
fn a_box_straight_ahead_projects_to_the_centre_symmetrically() {
    let cam = model_of("camera { location <0, 0, -5> look_at 0 }\n", &[]).unwrap();
    let (w, h) = (80, 60);
    let (c0, c1, r0, r1) = rect(cam.project(&cube([0.0; 3], 0.5), w, h));
    assert_eq!(c0 - 1, w - c1, "left and right margins");
    assert_eq!(r0 - 1, h - r1, "top and bottom margins");
    // Front face at distance 4.5, 1 wide: 1 / 4.5 / 1.33 of the width, 1 / 4.5 of the height.
    let (wide, high) = (80.0 / 4.5 / 1.33, 60.0 / 4.5);
    assert!((f64::from(c1 - c0 + 1) - wide).abs() <= 4.0, "{c0}..{c1}");
    assert!((f64::from(r1 - r0 + 1) - high).abs() <= 4.0, "{r0}..{r1}");
    // Up is up: a box above the axis lands in the top rows; right is right.
    let (_, _, _, r1) = rect(cam.project(&cube([0.0, 1.5, 0.0], 0.2), w, h));
    assert!(r1 < 30, "{r1}");
    let (c0, _, _, _) = rect(cam.project(&cube([1.5, 0.0, 0.0], 0.2), w, h));
    assert!(c0 > 40, "{c0}");
}

#[test]
fn behind_straddling_beside_and_unbounded() {
    let cam = model_of("camera { location <0, 0, -5> look_at 0 }\n", &[]).unwrap();
    assert_eq!(
        cam.project(&cube([0.0, 0.0, -8.0], 1.0), 80, 60),
        Projection::Outside
    );
    assert_eq!(
        cam.project(&cube([0.0, 0.0, -5.0], 1.0), 80, 60),
        Projection::Everywhere
    );
    assert_eq!(
        cam.project(&cube([20.0, 0.0, 0.0], 1.0), 80, 60),
        Projection::Outside
    );
    // Reaching from behind the camera into the view: the part in view, up to the right edge.
    let long = Aabb {
        min: [0.5, -0.2, -7.0],
        max: [1.5, 0.2, -2.0],
    };
    let (c0, c1, r0, r1) = rect(cam.project(&long, 80, 60));
    assert_eq!(c1, 80);
    assert!(c0 > 45 && r0 > 5 && r1 < 55, "{c0} {r0} {r1}");
    // Reaching behind the camera beside the view.
    let beside = Aabb {
        min: [3.0, -0.2, -7.0],
        max: [4.0, 0.2, -4.0],
    };
    assert_eq!(cam.project(&beside, 80, 60), Projection::Outside);
    let plane = Aabb {
        min: [-2e10, -1.0, -2e10],
        max: [2e10, 0.0, 2e10],
    };
    assert_eq!(cam.project(&plane, 80, 60), Projection::Everywhere);
}

#[test]
fn orthographic_sizes_the_view_at_look_ats_distance() {
    let cam = model_of(
        "camera { orthographic location <0, 0, -5> look_at 0 }\n",
        &[],
    )
    .unwrap();
    let v = cam.view(80, 60).unwrap();
    assert!(near(v.right, [6.65, 0.0, 0.0]), "{v:?}");
    assert!(near(v.up, [0.0, 5.0, 0.0]), "{v:?}");
    // The same box near and far covers the same pixels.
    let near_box = rect(cam.project(&cube([0.0, 0.0, -3.0], 0.5), 80, 60));
    let far_box = rect(cam.project(&cube([0.0, 0.0, 30.0], 0.5), 80, 60));
    assert_eq!(near_box, far_box);
    let (c0, c1, _, _) = near_box;
    assert!((f64::from(c1 - c0 + 1) - 80.0 / 6.65).abs() <= 4.0);
    assert_eq!(
        cam.project(&cube([0.0, 0.0, -9.0], 0.5), 80, 60),
        Projection::Outside
    );
}

/// A name given by `Declare=` may have any value where the camera reads it.
#[test]
fn a_name_given_by_declare_is_unknown() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(
        d.path().join("s.pov"),
        "#declare Loc = -5*z;\ncamera { location Loc }\n",
    )
    .unwrap();
    let read = |declared: &[String]| {
        let m = SceneModel::read(Path::new("s.pov"), None, d.path(), &[], declared).unwrap();
        let a = m.analysis(&Overrides::default());
        camera(&m, &a.statements[0])
    };
    assert!(read(&[]).is_ok());
    let got = read(&["Loc".to_string()]);
    assert!(got.as_ref().is_err_and(|e| e.contains("Loc")), "{got:?}");
}
