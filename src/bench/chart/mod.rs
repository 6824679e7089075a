//! The charts of `pipov bench`, drawn with plotters into SVG text and PNG bytes: speed-up over
//! the baseline (x) against error (y, log: the share of differing pixels) with one labelled point
//! per contender, exact contenders on a marked line below the axis's floor, and the Pareto front;
//! under it, per-frame panels (seconds per frame, error per frame, and marked against truly
//! changed pixels of incremental runs). The text is drawn with DejaVu Sans compiled into the
//! binary (assets/fonts), so the PNG needs no installed font. Pure: returns bytes, writes nothing.

mod axis;
mod frames;
pub mod heatmap;
mod scatter;

use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::results::BenchReport;

/// The figure's size in pixels.
pub const WIDTH: u32 = 1400;
pub const HEIGHT: u32 = 1050;

static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// Colours of the contenders, in their order (Okabe-Ito, readable by the colour-blind, and a
/// brown and a purple: every default contender a colour of its own).
const PALETTE: [RGBColor; 10] = [
    RGBColor(0, 0, 0),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 158, 115),
    RGBColor(213, 94, 0),
    RGBColor(0, 114, 178),
    RGBColor(204, 121, 167),
    RGBColor(120, 120, 120),
    RGBColor(140, 81, 10),
    RGBColor(90, 40, 140),
];

pub(crate) fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid font, compiled in; a failure would show at once in every chart.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// The chart as SVG text.
pub fn svg(report: &BenchReport) -> Result<String, String> {
    register_font();
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (WIDTH, HEIGHT)).into_drawing_area();
        draw(&root, report).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(text)
}

/// The chart as a PNG file's bytes.
pub fn png(report: &BenchReport) -> Result<Vec<u8>, String> {
    register_font();
    let mut rgb = vec![0u8; WIDTH as usize * HEIGHT as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (WIDTH, HEIGHT)).into_drawing_area();
        draw(&root, report).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    encode_png(WIDTH, HEIGHT, rgb)
}

/// A `width` x `height` RGB buffer as a PNG file's bytes.
pub(crate) fn encode_png(width: u32, height: u32, rgb: Vec<u8>) -> Result<Vec<u8>, String> {
    let img = ::image::RgbImage::from_raw(width, height, rgb).expect("a buffer of the size");
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        ::image::ImageFormat::Png,
    )
    .map_err(|e| e.to_string())?;
    Ok(bytes)
}

pub(super) type DrawResult<DB> =
    Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, r: &BenchReport) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(HEIGHT * 58 / 100);
    scatter::speed_accuracy(&top, r)?;
    let panels = bottom.split_evenly((1, 3));
    frames::seconds_per_frame(&panels[0], r)?;
    frames::error_per_frame(&panels[1], r)?;
    frames::marked_against_changed(&panels[2], r)?;
    Ok(())
}

pub(crate) fn font(size: u32) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::results::sample::report;

    #[test]
    fn draws_every_contender_as_svg_and_png() {
        let r = report();
        let svg = svg(&r).unwrap();
        for c in &r.contenders {
            assert!(svg.contains(&c.name), "{}", c.name);
        }
        assert!(svg.contains("Pareto front") && svg.contains("marked"));
        let png = png(&r).unwrap();
        let img = ::image::load_from_memory(&png).unwrap();
        assert_eq!((img.width(), img.height()), (WIDTH, HEIGHT));
        // Not blank: the points are drawn in colour.
        let rgb = img.to_rgb8();
        assert!(rgb.pixels().any(|p| p.0 == [230, 159, 0]));
    }
}
