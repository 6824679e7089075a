//! The shadow-volume model of the exact marks (docs/INCREMENTAL.md, "The shadow-volume
//! model"): where the static scene traces no ray beyond a camera ray's first hit, the marks
//! are bounded by what sees the moving objects' boxes and their shadow volumes, and the frames
//! still equal stock's; where it reflects or refracts, every path is probed, and the report
//! says which model ran.

mod common;

use common::*;

/// The case rendered incrementally, checked against stock; the report's notes.
fn paths(name: &str) -> String {
    let done = Case::matrix(name)
        .mode(Mode::Incremental)
        .expect(Expect::Incremental)
        .same_as_stock();
    notes(done.report())
}

/// A shadow cast from far outside the view, the only change each frame sees.
#[test]
fn a_far_shadow_of_a_point_light_is_inside_its_volume() {
    let n = paths("far-shadow-point");
    assert!(n.contains("its shadow volumes"), "{n}");
}

/// An area light: the volume holds the rays to every point of its rectangle.
#[test]
fn a_far_soft_shadow_of_an_area_light_is_inside_its_volume() {
    let n = paths("far-shadow-area");
    assert!(n.contains("its shadow volumes"), "{n}");
}

/// Over matte surfaces the region is each frame's own, and it is marked without probes.
#[test]
fn a_ball_over_matte_surfaces_is_marked_without_probes() {
    let n = paths("direct-only");
    assert!(n.contains("marking them without probes"), "{n}");
}

/// A mirror in the static scene: POV-Ray traces reflected rays, and every path is probed.
#[test]
fn a_static_mirror_sends_the_marks_back_to_probing_every_path() {
    let n = paths("mirror-only");
    assert!(
        n.contains("every path is probed") && n.contains("trace level 2"),
        "{n}"
    );
}

/// A static glass: rays go on through it, and every path is probed.
#[test]
fn a_static_glass_sends_the_marks_back_to_probing_every_path() {
    let n = paths("glass-only");
    assert!(n.contains("every path is probed"), "{n}");
}

/// The bench scene of the model: a ball bouncing beside a matte still life under an area
/// light. Its region is a part of the image, the probes run only there, and the frames are
/// stock's.
#[test]
fn a_bouncing_ball_beside_a_matte_still_life_is_probed_within_its_region() {
    let done = Case::scene("scenes/shadows")
        .ini("shadows-small.ini")
        .args(&["+KFF12", "+W96", "+H72"])
        .mode(Mode::Incremental)
        .expect(Expect::Incremental)
        .same_as_stock();
    let n = notes(done.report());
    assert!(n.contains("its shadow volumes"), "{n}");
    assert!(!n.contains("100.0% of the image per frame"), "{n}");
}
