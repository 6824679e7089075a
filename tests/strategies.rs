//! Marking strategies on the stability matrix (docs/INCREMENTAL.md, "Marking strategies"), both
//! sides of each one's argument: where it says a strategy is exact, its frames equal stock's;
//! where it is known to miss, its frames differ from stock's (the changed pixels fall outside
//! its marks: the reference shows through). `exact` is the matrix itself (tests/incremental.rs).
//! One test per case (see tests/common for [`Case`]).

mod common;

use common::*;

/// A case of the matrix rendered incrementally with the marking strategy `marks`.
fn marked(name: &str, marks: &str) -> Case {
    Case::matrix(name)
        .mode(Mode::Incremental)
        .marks(marks)
        .expect(Expect::Incremental)
}

cases! {
    /// `centre` traces what the final render traces at pixel centres: without antialiasing
    /// that is every sample, so it is exact.
    centre_without_antialiasing_mirror: marked("mirror-only", "centre").args(&["-A"]);
    centre_without_antialiasing_glass: marked("glass-only", "centre").args(&["-A"]);
    centre_without_antialiasing_far_shadow:
        marked("far-shadow-point", "centre").args(&["-A"]);
    centre_without_antialiasing_texture: marked("texture-change", "centre").args(&["-A"]);
    centre_without_antialiasing_fog: marked("fog", "centre").args(&["-A"]);
    /// With antialiasing, a bar that no pixel centre sees and the sub-samples do is missed.
    centre_misses_what_only_sub_samples_see: marked("subpixel-moving", "centre").misses();
    /// ... which the exact strategy finds.
    exact_finds_what_only_sub_samples_see: marked("subpixel-moving", "exact");

    /// `silhouette` sees what the camera sees of the boxes: exact where the moving object
    /// casts no shadow and nothing reflects or refracts it.
    silhouette_where_only_the_camera_sees_the_object:
        marked("direct-only", "silhouette");
    /// It misses what is seen only in a mirror, through glass, or as a far shadow.
    silhouette_misses_a_mirror_image: marked("mirror-only", "silhouette").misses();
    silhouette_misses_a_refracted_image: marked("glass-only", "silhouette").misses();
    silhouette_misses_a_far_shadow: marked("far-shadow-point", "silhouette").misses();

    /// `boxes` marks the rectangles the boxes project to: exact where `silhouette` is (they
    /// hold the silhouette), and it misses what `silhouette` misses.
    boxes_where_only_the_camera_sees_the_object: marked("direct-only", "boxes");
    boxes_on_what_only_sub_samples_see: marked("subpixel-moving", "boxes");
    boxes_misses_a_mirror_image: marked("mirror-only", "boxes").misses();
    boxes_misses_a_refracted_image: marked("glass-only", "boxes").misses();
}

/// Under a camera pipov does not model (fisheye), `boxes` marks as `silhouette` and says so.
#[test]
fn boxes_fall_back_to_the_silhouette_under_a_fisheye_camera() {
    let done = Case::matrix("fisheye-direct")
        .mode(Mode::Incremental)
        .ours(&["--marks", "boxes"])
        .expect(Expect::Incremental)
        .same_as_stock();
    let r = done.report();
    assert_eq!(r["incremental"]["marks"], "silhouette");
    let n = notes(r);
    assert!(
        n.contains("fell back to `silhouette`") && n.contains("fisheye"),
        "{n}"
    );
}
