//! The charts of `pipov bench`: speed-up over the baseline (x) against error (y, log: the share
//! of differing pixels) with one labelled point per contender, exact contenders on a marked line
//! below the axis's floor, and the Pareto front; under it, per-frame panels (seconds per frame,
//! error per frame, and marked against truly changed pixels of incremental runs); and the
//! stability matrix's heat map. Only bench's own figures: the backends, the font, the palette
//! and the axes are the shared stack's (`report::chart`). Pure: returns bytes, writes nothing.

mod frames;
pub mod heatmap;
mod scatter;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::bench_report::BenchReport;
use crate::report::chart::DrawResult;

/// The figure's size in pixels.
pub const WIDTH: u32 = 1400;
pub const HEIGHT: u32 = 1050;

/// The chart as SVG text.
pub fn svg(report: &BenchReport) -> Result<String, String> {
    crate::report::chart::svg((WIDTH, HEIGHT), |root| draw(root, report))
}

/// The chart as a PNG file's bytes.
pub fn png(report: &BenchReport) -> Result<Vec<u8>, String> {
    crate::report::chart::png((WIDTH, HEIGHT), |root| draw(root, report))
}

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::bench_report::sample::report;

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
