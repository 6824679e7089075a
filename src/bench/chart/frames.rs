//! The per-frame panels: seconds per frame, differing pixels per frame, and marked against truly
//! changed pixels of incremental runs.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::BenchReport;
use crate::report::chart::axis::{ErrorAxis, frame_tick, trim};
use crate::report::chart::{DrawResult, colour, font};

/// The first and last frame numbers, for the per-frame panels' x axis (a still is frame 0).
fn frame_span(r: &BenchReport) -> (f64, f64) {
    let numbers: Vec<f64> = r.frames.iter().map(|f| f.unwrap_or(0) as f64).collect();
    let lo = numbers.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = numbers.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if lo.is_finite() {
        (lo - 0.5, hi + 0.5)
    } else {
        (-0.5, 0.5)
    }
}

pub(super) fn seconds_per_frame<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    r: &BenchReport,
) -> DrawResult<DB> {
    let (x0, x1) = frame_span(r);
    let ymax = r
        .contenders
        .iter()
        .flat_map(|c| c.frames.iter().filter_map(|f| f.seconds))
        .fold(0.0, f64::max);
    let mut chart = ChartBuilder::on(area)
        .caption("seconds per frame (its processes' time)", font(18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, 0f64..(ymax * 1.4).max(0.1))?;
    chart
        .configure_mesh()
        .x_desc("frame")
        .axis_desc_style(font(14))
        .label_style(font(12))
        .x_label_formatter(&frame_tick)
        .draw()?;
    if ymax == 0.0 {
        area.draw(&Text::new("no per-frame times", (60, 80), font(14)))?;
    }
    for (i, c) in r.contenders.iter().enumerate() {
        let points: Vec<(f64, f64)> = c
            .frames
            .iter()
            .filter_map(|f| f.seconds.map(|s| (f.error.frame.unwrap_or(0) as f64, s)))
            .collect();
        if points.is_empty() {
            continue;
        }
        let colour = colour(i);
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(2)).point_size(3))?
            .label(c.name.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], colour.stroke_width(2)));
    }
    if ymax > 0.0 {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(font(12))
            .background_style(WHITE.mix(0.8))
            .draw()?;
    }
    Ok(())
}

pub(super) fn error_per_frame<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    r: &BenchReport,
) -> DrawResult<DB> {
    let (x0, x1) = frame_span(r);
    let axis = ErrorAxis::for_errors(
        r.contenders
            .iter()
            .flat_map(|c| c.frames.iter().map(|f| f.error.differing_share)),
    );
    let mut chart = ChartBuilder::on(area)
        .caption("differing pixels per frame (share)", font(18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, (axis.bottom..axis.top).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("frame")
        .axis_desc_style(font(14))
        .label_style(font(12))
        .x_label_formatter(&frame_tick)
        .y_label_formatter(&|v| axis.label(*v))
        .draw()?;
    let grey = RGBColor(90, 90, 90);
    chart.draw_series(DashedLineSeries::new(
        [(x0, axis.exact), (x1, axis.exact)],
        6,
        4,
        grey.stroke_width(1),
    ))?;
    chart.draw_series(std::iter::once(Text::new(
        "exact",
        (x0, axis.exact * 1.25),
        font(12).color(&grey),
    )))?;
    for (i, c) in r.contenders.iter().enumerate() {
        let points: Vec<(f64, f64)> = c
            .frames
            .iter()
            .map(|f| {
                (
                    f.error.frame.unwrap_or(0) as f64,
                    axis.y(f.error.differing_share),
                )
            })
            .collect();
        chart.draw_series(LineSeries::new(points, colour(i).stroke_width(2)).point_size(3))?;
    }
    Ok(())
}

pub(super) fn marked_against_changed<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    r: &BenchReport,
) -> DrawResult<DB> {
    let runs: Vec<_> = r
        .contenders
        .iter()
        .filter_map(|c| c.incremental.as_ref().map(|m| (c.name.clone(), m.clone())))
        .collect();
    let ymax = runs
        .iter()
        .map(|(_, m)| m.marked_share.max(m.rendered_share).max(m.changed_share))
        .fold(0.0, f64::max);
    let n = runs.len().max(1);
    let names: Vec<String> = runs.iter().map(|(n, _)| n.clone()).collect();
    let mut chart = ChartBuilder::on(area)
        .caption("marked against truly changed pixels", font(18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(0f64..n as f64, 0f64..(ymax * 1.45).max(0.05))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n * 2 + 1)
        .x_label_formatter(&|v| {
            let i = (*v - 0.5).round();
            if (*v - 0.5 - i).abs() < 0.01 && i >= 0.0 {
                names.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        // Room above the bars for the legend, but no share above 100%.
        .y_label_formatter(&|v| {
            if *v <= 1.0 + 1e-9 {
                format!("{}%", trim(*v * 100.0))
            } else {
                String::new()
            }
        })
        .axis_desc_style(font(14))
        .label_style(font(12))
        .draw()?;
    if runs.is_empty() {
        area.draw(&Text::new("no incremental runs", (60, 80), font(14)))?;
        return Ok(());
    }
    let bars = [
        ("truly changed", RGBColor(0, 158, 115)),
        ("marked", RGBColor(230, 159, 0)),
        ("re-rendered", RGBColor(0, 114, 178)),
    ];
    for (k, (label, colour)) in bars.iter().enumerate() {
        let colour = *colour;
        let rects: Vec<Rectangle<(f64, f64)>> = runs
            .iter()
            .enumerate()
            .map(|(i, (_, m))| {
                let v = [m.changed_share, m.marked_share, m.rendered_share][k];
                let x = i as f64 + 0.15 + 0.23 * k as f64;
                Rectangle::new([(x, 0.0), (x + 0.2, v)], colour.filled())
            })
            .collect();
        chart
            .draw_series(rects)?
            .label(*label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], colour.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(font(12))
        .background_style(WHITE.mix(0.8))
        .draw()?;
    Ok(())
}
