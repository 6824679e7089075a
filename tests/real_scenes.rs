//! The real-scene animations under `scenes/` (POV-Ray's own samples with a moving object added),
//! rendered small under `pipov` (auto) against stock `+WT1`: 0 differing pixels in every frame,
//! and the way each is rendered is the one its features call for. Speed is measured by
//! `ci/bench real`, not here. One test per scene.

mod common;

use common::*;

/// Four frames of `scenes/NAME` (clock 0, 1/3, 2/3, 1), small, in pipov's default mode.
fn real(name: &str) -> Case {
    Case::scene(&format!("scenes/{name}"))
        .args(&["+W64", "+H48", "+KFF4"])
        .stock_one_thread()
}

cases! {
    // Scenes that use no sampling feature get windows.
    woodbox: real("woodbox").expect(Expect::Windows);
    pawns: real("pawns").expect(Expect::Windows);
    biscuit: real("biscuit").expect(Expect::Windows);
    sombrero: real("sombrero").expect(Expect::Windows);
    swirlbox: real("swirlbox").expect(Expect::Windows);
    wineglass: real("wineglass").expect(Expect::Windows);
    landscape: real("landscape").expect(Expect::Windows);
    infinitybox: real("infinitybox").expect(Expect::Windows);
    whiltile: real("whiltile").expect(Expect::Windows);
    // Scenes with jitter or radiosity render whole frames.
    diffract: real("diffract").expect(Expect::WholeFrames("jitter"));
    lamppost: real("lamppost").expect(Expect::WholeFrames("jitter"));
    object_pattern: real("object_pattern").expect(Expect::WholeFrames("radiosity"));
}
