//! The camera model (`scene::camera`) against stock POV-Ray: for each camera statement, a
//! scene with that camera, a black background and one emissive white box is rendered with and
//! without antialiasing, and every pixel the box lights must lie inside the rectangle the model
//! projects the box to, which may be at most two pixels larger than the lit pixels on each side.

mod common;

use std::path::Path;
use std::process::Command;

use pipov::scene::Aabb;
use pipov::scene::SceneModel;
use pipov::scene::analysis::{Kind, Overrides};
use pipov::scene::camera::{Camera, Projection, camera};

/// How much larger than the lit pixels the rectangle may be, on each side.
const SLACK: u32 = 2;

/// Antialiasing settings each case is rendered with: none, method 1 with every pixel
/// supersampled (threshold 0) to depth 3, method 2 likewise.
const SAMPLING: &[&[&str]] = &[
    &["-A"],
    &["+A0.0", "+AM1", "+R3"],
    &["+A0.0", "+AM2", "+R3"],
];

struct Case {
    name: &'static str,
    /// SDL before the camera (declarations).
    before: &'static str,
    camera: &'static str,
    /// The box's corners.
    min: [f64; 3],
    max: [f64; 3],
    size: (u32, u32),
}

const fn case(
    name: &'static str,
    before: &'static str,
    camera: &'static str,
    min: [f64; 3],
    max: [f64; 3],
) -> Case {
    Case {
        name,
        before,
        camera,
        min,
        max,
        size: (80, 60),
    }
}

fn cases() -> Vec<Case> {
    let mut cases = setting_cases();
    cases.extend(written_cases());
    cases
}

/// The camera's settings, one or two at a time.
fn setting_cases() -> Vec<Case> {
    vec![
        case(
            "defaults",
            "",
            "camera { }",
            [-0.3, -0.2, 3.0],
            [0.4, 0.3, 4.0],
        ),
        case(
            "look_at off axis",
            "",
            "camera { location <3, 2, -6> look_at <1, 0.5, 0> }",
            [-0.5, 0.0, -0.5],
            [0.5, 1.0, 0.5],
        ),
        case(
            "angle",
            "",
            "camera { location <0, 1, -8> look_at 0 angle 35 }",
            [0.2, -0.3, -0.4],
            [1.0, 0.6, 0.4],
        ),
        case(
            "sky",
            "",
            "camera { location <0, 0, -6> look_at 0 sky <1, 1, 0> }",
            [0.5, 0.2, -0.3],
            [1.3, 0.7, 0.3],
        ),
        Case {
            size: (90, 50),
            ..case(
                "right from the image size",
                "",
                "camera { location <0, 0.5, -5> right x*image_width/image_height look_at 0 }",
                [-1.8, -0.5, -0.5],
                [-1.0, 0.2, 0.5],
            )
        },
        case(
            "left-handed right",
            "",
            "camera { location <0, 0, -5> right -x*4/3 look_at 0 }",
            [0.6, 0.3, -0.3],
            [1.4, 0.9, 0.3],
        ),
        case(
            "orthographic",
            "",
            "camera { orthographic location <0, 0, -10> look_at 0 }",
            [1.0, -2.0, -1.0],
            [3.0, -0.5, 1.0],
        ),
        case(
            "orthographic with angle",
            "",
            "camera { orthographic location <2, 3, -10> look_at 0 angle 40 }",
            [-1.0, -1.0, -1.0],
            [0.5, 0.0, 1.0],
        ),
    ]
}

/// Cameras as real scenes write them: through identifiers, transformed, out of order, with
/// degenerate vectors, and boxes behind the camera or past the image's edge.
fn written_cases() -> Vec<Case> {
    vec![
        case(
            "declared identifiers",
            "#declare CamLoc = <-2, 3, -7>;\n#declare Target = <0.5, 0, 0>;\n\
             #declare Zoom = 1.5;\n#declare Dir = z*Zoom;\n",
            "camera { location CamLoc direction Dir look_at Target }",
            [0.0, -0.5, -0.5],
            [1.0, 0.5, 0.5],
        ),
        case(
            "skewed direction, no look_at",
            "",
            "camera { location <0, 0, -5> direction <0.2, 0.1, 1> up y*0.8 right x*1.2 }",
            [0.2, 0.2, -0.5],
            [0.9, 0.6, 0.5],
        ),
        case(
            "rotate and translate",
            "",
            "camera { location <0, 0, -6> look_at 0 rotate <10, 30, 0> translate <1, 0, 0> }",
            [-0.4, -0.4, -0.4],
            [0.6, 0.2, 0.4],
        ),
        // 3.5's fixed order: transformations after look_at, angle after right, whatever the
        // order written.
        case(
            "written out of order",
            "",
            "camera { translate <1.5, 0, 0> angle 60 look_at 0 right x*2 location <0, 0, -6> }",
            [0.6, -0.4, -0.4],
            [1.4, 0.6, 0.4],
        ),
        case(
            "declared camera",
            "#declare Cam = camera { location <0, 2, -6> look_at 0 angle 50 }\n",
            "camera { Cam rotate y*20 }",
            [-0.5, 0.0, -0.5],
            [0.3, 0.9, 0.5],
        ),
        case(
            "straight down",
            "",
            "camera { location <0, 8, 0> look_at 0 }",
            [0.5, -0.5, 0.5],
            [1.5, 0.5, 1.5],
        ),
        // As POV-Ray's prism3.inc writes it: up parallel to direction, taken as left-handed.
        case(
            "up parallel to direction",
            "",
            "camera { location <-10, 10, -10> right x*image_width/image_height up z \
             look_at <0, 0, 0> angle 20 }",
            [0.5, -0.5, -0.5],
            [1.5, 1.0, 0.5],
        ),
        // As fractal3.pov writes it: sky and up z, looking down.
        case(
            "sky and up z, looking down",
            "",
            "camera { location <0, 3.3, 0> up <0, 0, 1> right x*image_width/image_height \
             sky <0, 0, 1> look_at <0, 0, 0> }",
            [0.3, -0.2, 0.2],
            [0.9, 0.2, 0.6],
        ),
        case(
            "from behind the camera into the view",
            "",
            "camera { location <0, 0, -5> look_at 0 }",
            [0.5, -0.2, -7.0],
            [1.5, 0.2, -2.0],
        ),
        case(
            "orthographic, from behind the camera",
            "",
            "camera { orthographic location <0, 0, -5> look_at 0 }",
            [-1.0, 0.5, -9.0],
            [0.5, 1.5, -3.0],
        ),
        // Standard include files save and restore `#version` and declare many names.
        case(
            "with standard includes",
            "#include \"colors.inc\"\n#include \"transforms.inc\"\n#include \"math.inc\"\n\
             #declare Eye = <1, 1.5, -4>;\n",
            "camera { location Eye look_at <0, 0.5, 0> right x*image_width/image_height }",
            [-0.6, 0.0, -0.3],
            [0.2, 0.8, 0.5],
        ),
        case(
            "past the image's edge",
            "",
            "camera { location <0, 0, -5> look_at 0 }",
            [-4.0, -0.3, -0.5],
            [-2.0, 0.5, 0.5],
        ),
    ]
}

fn scene_text(before: &str, cam: &str, b: &Aabb) -> String {
    let v = |p: [f64; 3]| format!("<{}, {}, {}>", p[0], p[1], p[2]);
    format!(
        "#version 3.7;\nglobal_settings {{ assumed_gamma 1 }}\nbackground {{ rgb 0 }}\n{before}\
         {cam}\nbox {{ {}, {} pigment {{ rgb 1 }} finish {{ emission 1 ambient 0 diffuse 0 }} }}\n",
        v(b.min),
        v(b.max)
    )
}

/// The model of the scene's camera statement.
fn model(dir: &Path) -> Result<Camera, String> {
    let libs = [common::installed(common::INCLUDES)];
    let m = SceneModel::read(Path::new("scene.pov"), None, dir, &libs, &[]).unwrap();
    let a = m.analysis(&Overrides::default());
    let s = a
        .statements
        .iter()
        .find(|s| s.kind == Kind::Camera)
        .expect("a camera statement");
    camera(&m, s)
}

/// The lit pixels' bounding box (1-based cols and rows, inclusive), or None if none is lit.
fn lit(png: &Path) -> Option<(u32, u32, u32, u32)> {
    let img = image::open(png)
        .unwrap_or_else(|e| panic!("{}: {e}", png.display()))
        .to_rgb8();
    let mut b: Option<(u32, u32, u32, u32)> = None;
    for (x, y, p) in img.enumerate_pixels() {
        if p.0.iter().any(|&c| c > 0) {
            let (c, r) = (x + 1, y + 1);
            b = Some(match b {
                None => (c, c, r, r),
                Some((c0, c1, r0, r1)) => (c0.min(c), c1.max(c), r0.min(r), r1.max(r)),
            });
        }
    }
    b
}

/// Render `dir/scene.pov` at `size` with `sampling` into `dir/NAME.png`.
fn render(dir: &Path, size: (u32, u32), sampling: &[&str], name: &str) -> std::path::PathBuf {
    let ini = dir.join("empty.ini");
    std::fs::write(&ini, "").unwrap();
    let out = dir.join(format!("{name}.png"));
    let mut args: Vec<String> = ["+Iscene.pov", "-D", "-GA", "+FN8", "-UA", "+WT1"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    args.push(format!("+L{}", common::INCLUDES));
    args.push(format!("+W{}", size.0));
    args.push(format!("+H{}", size.1));
    args.push(format!("+O{}", out.display()));
    args.extend(sampling.iter().map(|s| s.to_string()));
    let o = common::run_povray(
        Command::new("povray")
            .args(&args)
            .env("POVINI", &ini)
            .current_dir(dir),
    );
    assert!(
        o.status.success(),
        "povray {args:?} failed in {}: {}\n{}",
        dir.display(),
        common::stderr(&o)
            .lines()
            .rev()
            .take(3)
            .collect::<Vec<_>>()
            .join("\n"),
        std::fs::read_to_string(dir.join("scene.pov")).unwrap_or_default()
    );
    out
}

/// What one case found: per sampling, the lit box and the rectangle.
fn check(c: &Case) -> Result<String, String> {
    let d = tempfile::Builder::new()
        .prefix("pipov-camera-")
        .tempdir()
        .unwrap();
    let b = Aabb {
        min: c.min,
        max: c.max,
    };
    std::fs::write(
        d.path().join("scene.pov"),
        scene_text(c.before, c.camera, &b),
    )
    .unwrap();
    let cam = model(d.path()).map_err(|e| format!("{}: no model: {e}", c.name))?;
    let (w, h) = c.size;
    let Projection::Rect {
        start_col,
        end_col,
        start_row,
        end_row,
    } = cam.project(&b, w, h)
    else {
        return Err(format!("{}: {:?}", c.name, cam.project(&b, w, h)));
    };
    let mut found = Vec::new();
    for (k, sampling) in SAMPLING.iter().enumerate() {
        let png = render(d.path(), c.size, sampling, &format!("out{k}"));
        let Some((c0, c1, r0, r1)) = lit(&png) else {
            return Err(format!("{}: nothing lit with {sampling:?}", c.name));
        };
        let what = format!(
            "{} {sampling:?}: lit cols {c0}..{c1} rows {r0}..{r1}, projected cols \
             {start_col}..{end_col} rows {start_row}..{end_row}",
            c.name
        );
        if c0 < start_col || c1 > end_col || r0 < start_row || r1 > end_row {
            return Err(format!("{what}: a lit pixel outside"));
        }
        let margins = [c0 - start_col, end_col - c1, r0 - start_row, end_row - r1];
        if margins.iter().any(|&m| m > SLACK) {
            return Err(format!("{what}: not tight (margins {margins:?})"));
        }
        found.push(format!("{what} margins {margins:?}"));
    }
    Ok(found.join("\n"))
}

#[test]
fn projected_rectangles_hold_every_lit_pixel_and_little_more() {
    let cases = cases();
    let results: Vec<Result<String, String>> = std::thread::scope(|s| {
        let handles: Vec<_> = cases.iter().map(|c| s.spawn(|| check(c))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for r in &results {
        match r {
            Ok(t) => eprintln!("{t}"),
            Err(e) => eprintln!("FAILED {e}"),
        }
    }
    let failed: Vec<&String> = results.iter().filter_map(|r| r.as_ref().err()).collect();
    assert!(failed.is_empty(), "{failed:#?}");
}

/// A box beside the view lights nothing, and the model says so.
#[test]
fn a_box_beside_the_view_is_outside_and_lights_nothing() {
    let d = tempfile::tempdir().unwrap();
    let b = Aabb {
        min: [4.0, -0.5, -0.5],
        max: [5.0, 0.5, 0.5],
    };
    let cam = "camera { location <0, 0, -5> look_at 0 }";
    std::fs::write(d.path().join("scene.pov"), scene_text("", cam, &b)).unwrap();
    let c = model(d.path()).unwrap();
    assert_eq!(c.project(&b, 80, 60), Projection::Outside);
    let png = render(d.path(), (80, 60), &["+A0.0", "+AM1", "+R3"], "out");
    assert_eq!(lit(&png), None);
}

/// Cameras whose rays the model does not know are errors that say why.
#[test]
fn fisheye_and_focal_blur_are_not_modelled() {
    for (cam, says) in [
        (
            "camera { fisheye location <0, 0, -5> look_at 0 angle 180 }",
            "fisheye",
        ),
        (
            "camera { location <0, 0, -5> look_at 0 aperture 0.5 blur_samples 20 focal_point 0 }",
            "aperture",
        ),
    ] {
        let d = tempfile::tempdir().unwrap();
        let b = Aabb {
            min: [0.0; 3],
            max: [1.0; 3],
        };
        std::fs::write(d.path().join("scene.pov"), scene_text("", cam, &b)).unwrap();
        let got = model(d.path());
        assert!(
            got.as_ref().is_err_and(|e| e.contains(says)),
            "{cam}: {got:?}"
        );
    }
}
