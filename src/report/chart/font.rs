//! The charts' one typeface: DejaVu Sans, compiled into the binary (assets/fonts, with its
//! licence), so that a PNG renders the same on a machine with no fonts installed. The SVG names
//! the family `sans-serif` and carries its text as text. Registers the font, once; draws nothing.

use std::sync::Once;

use plotters::prelude::*;

static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// Makes the embedded font the one plotters measures and draws `FAMILY` with; the drawing
/// functions call it before a backend is set up, so no chart has to remember to.
pub(super) fn register() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid font, compiled in; a failure would show at once in every chart.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// Black text of `size` pixels in the charts' typeface.
pub fn font(size: u32) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}
