//! The one drawing stack under every chart pipov writes (`pipov bench`'s figures, its stability
//! matrix, `pipov simulate`'s scale model): a drawing closure rendered into SVG text or PNG
//! bytes with plotters, the text in DejaVu Sans compiled into the binary (`font`), the colours
//! of the series (`palette`), and the axes' ticks and labels (`axis`). A chart writes only its
//! own drawing code; the backends are set up here, once, so the SVG and the PNG of one figure
//! cannot drift apart.
//!
//! Pure: returns text and bytes, writes nothing. It knows no bench or sim types (each tool
//! draws its own figures on top of it), and imports nothing from the tools above it.

pub mod axis;
mod font;
mod palette;

use plotters::coord::Shift;
use plotters::prelude::*;

pub use font::font;
pub use palette::colour;

/// What drawing on a backend's area gives: plotters' error is the backend's own type.
pub type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// The whole canvas of an SVG drawing and of a PNG one: what a chart's drawing closure is given.
pub type SvgArea<'b> = DrawingArea<SVGBackend<'b>, Shift>;
pub type PngArea<'b> = DrawingArea<BitMapBackend<'b>, Shift>;

/// `draw` on a `size` canvas, as SVG text.
pub fn svg(
    size: (u32, u32),
    draw: impl for<'b> FnOnce(&SvgArea<'b>) -> DrawResult<SVGBackend<'b>>,
) -> Result<String, String> {
    font::register();
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        draw(&root).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(text)
}

/// `draw` on a `size` canvas, as a PNG file's bytes.
pub fn png(
    size: (u32, u32),
    draw: impl for<'b> FnOnce(&PngArea<'b>) -> DrawResult<BitMapBackend<'b>>,
) -> Result<Vec<u8>, String> {
    font::register();
    let (width, height) = size;
    let mut rgb = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw(&root).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    encode_png(width, height, rgb)
}

/// A `width` x `height` RGB buffer as a PNG file's bytes.
fn encode_png(width: u32, height: u32, rgb: Vec<u8>) -> Result<Vec<u8>, String> {
    let img = ::image::RgbImage::from_raw(width, height, rgb).expect("a buffer of the size");
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        ::image::ImageFormat::Png,
    )
    .map_err(|e| e.to_string())?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labelled<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, text: &str) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        root.draw(&Text::new(text, (10, 10), font(20)))?;
        root.draw(&Rectangle::new([(10, 40), (30, 60)], colour(1).filled()))
    }

    #[test]
    fn one_drawing_as_svg_text_and_png_bytes() {
        let svg = svg((120, 80), |root| labelled(root, "a label")).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("a label"));
        let png = png((120, 80), |root| labelled(root, "a label")).unwrap();
        let img = ::image::load_from_memory(&png).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (120, 80));
        assert_eq!(img.get_pixel(20, 50).0, [230, 159, 0]);
        // The text is drawn with the embedded font: some pixel of it is dark.
        assert!(img.pixels().any(|p| p.0.iter().all(|&c| c < 100)));
    }
}
