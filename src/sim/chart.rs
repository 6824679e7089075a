//! The scale model's charts: speed-up (log-log) and efficiency (log x) against workers, one line
//! per curve of the model, and the paper's measured points as rings, drawn on the shared chart
//! stack (`report::chart`: SVG text and PNG bytes, DejaVu Sans compiled in) as `pipov bench`'s
//! are. Pure: returns bytes, writes nothing.

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use crate::report::chart::{DrawResult, colour, font};

pub const WIDTH: u32 = 1600;
pub const HEIGHT: u32 = 700;

/// One line of the chart: (workers, speed-up, efficiency).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64, f64)>,
    /// Drawn dashed (the second network, say).
    pub dashed: bool,
    /// Its colour's index (curves of one scene share it).
    pub colour: usize,
}

/// What the chart shows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Figure {
    pub title: String,
    pub curves: Vec<Curve>,
    /// Measured points: (label's colour index, workers, speed-up, efficiency).
    pub measured: Vec<(usize, f64, f64, f64)>,
    pub measured_label: String,
}

pub fn svg(f: &Figure) -> Result<String, String> {
    crate::report::chart::svg((WIDTH, HEIGHT), |root| draw(root, f))
}

pub fn png(f: &Figure) -> Result<Vec<u8>, String> {
    crate::report::chart::png((WIDTH, HEIGHT), |root| draw(root, f))
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, f: &Figure) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let root = root.titled(&f.title, font(24))?;
    let (left, right) = root.split_horizontally(WIDTH / 2);
    let xmax = (f.curves.iter().flat_map(|c| c.points.iter().map(|p| p.0))).fold(2.0, f64::max);
    let smax = (f.curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)))
        .chain(f.measured.iter().map(|m| m.2))
        .fold(2.0, f64::max)
        * 1.5;
    let mut speed = ChartBuilder::on(&left)
        .margin(16)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d((1f64..xmax).log_scale(), (0.8f64..smax).log_scale())?;
    speed
        .configure_mesh()
        .x_desc("workers (log)")
        .y_desc("speed-up (log)")
        .axis_desc_style(font(18))
        .label_style(font(14))
        .draw()?;
    // The ideal: speed-up = workers.
    let grey = RGBColor(150, 150, 150);
    speed.draw_series(DashedLineSeries::new(
        [(1.0, 1.0), (xmax, xmax)],
        6,
        6,
        grey.stroke_width(1),
    ))?;
    let mut eff = ChartBuilder::on(&right)
        .margin(16)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d((1f64..xmax).log_scale(), 0f64..1.15)?;
    eff.configure_mesh()
        .x_desc("workers (log)")
        .y_desc("efficiency: speed-up / summed speed index")
        .axis_desc_style(font(18))
        .label_style(font(14))
        .draw()?;
    for c in &f.curves {
        let col = colour(c.colour);
        let style = col.stroke_width(2);
        let s: Vec<(f64, f64)> = c.points.iter().map(|p| (p.0, p.1)).collect();
        let e: Vec<(f64, f64)> = c.points.iter().map(|p| (p.0, p.2)).collect();
        if c.dashed {
            speed.draw_series(DashedLineSeries::new(s, 7, 5, style))?;
            eff.draw_series(DashedLineSeries::new(e, 7, 5, style))?;
        } else {
            speed.draw_series(LineSeries::new(s, style))?;
            eff.draw_series(LineSeries::new(e, style))?
                .label(c.label.clone())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
        }
    }
    let rings = |i: usize, x: f64, y: f64| Circle::new((x, y), 6, colour(i).stroke_width(2));
    speed.draw_series(f.measured.iter().map(|m| rings(m.0, m.1, m.2)))?;
    eff.draw_series(f.measured.iter().map(|m| rings(m.0, m.1, m.3)))?
        .label(f.measured_label.clone())
        .legend(|(x, y)| Circle::new((x + 10, y), 6, BLACK.stroke_width(2)));
    eff.configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .label_font(font(14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_curves_and_points_as_svg_and_png() {
        let f = Figure {
            title: "scale".into(),
            curves: vec![Curve {
                label: "swing complete".into(),
                points: vec![(1.0, 1.0, 1.0), (10.0, 9.0, 0.9), (100.0, 50.0, 0.5)],
                dashed: false,
                colour: 1,
            }],
            measured: vec![(1, 12.0, 11.0, 0.87)],
            measured_label: "paper, Table 1".into(),
        };
        let svg = svg(&f).unwrap();
        assert!(svg.contains("swing complete") && svg.contains("paper, Table 1"));
        let img = ::image::load_from_memory(&png(&f).unwrap()).unwrap();
        assert_eq!((img.width(), img.height()), (WIDTH, HEIGHT));
    }
}
