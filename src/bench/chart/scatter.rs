//! The speed-accuracy panel: one labelled point per contender, speed-up (x) against the share of
//! differing pixels (y, log), exact contenders on the "exact" line, the Pareto front.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::BenchReport;
use crate::report::chart::axis::{ErrorAxis, trim};
use crate::report::chart::{DrawResult, colour, font};

/// Vertical offsets (pixels, from the point) tried in turn for a point's label.
const LABEL_OFFSETS: [i32; 10] = [-24, 8, -46, 30, -68, 52, -90, 74, -112, 96];

/// A label's place on the chart, in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Box {
    x: i32,
    y: i32,
    w: i32,
    h: i32,
}

impl Box {
    fn new(x: i32, y: i32, w: i32, h: i32) -> Box {
        Box { x, y, w, h }
    }

    fn overlaps(&self, o: &Box) -> bool {
        self.x < o.x + o.w && o.x < self.x + self.w && self.y < o.y + o.h && o.y < self.y + self.h
    }
}

/// The panel's title: the frames, their size, the rounds and the cores measured.
fn caption(r: &BenchReport) -> String {
    let frames = r.frames.len();
    format!(
        "Speed against accuracy: {} frame{} {}x{}, {} round{}, {} cores",
        frames,
        if frames == 1 { "" } else { "s" },
        r.width,
        r.height,
        r.rounds,
        if r.rounds == 1 { "" } else { "s" },
        r.cores
    )
}

pub(super) fn speed_accuracy<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    r: &BenchReport,
) -> DrawResult<DB> {
    let axis = ErrorAxis::for_errors(r.contenders.iter().map(|c| c.error.differing_share));
    let xmax = r.contenders.iter().map(|c| c.speedup).fold(1.0, f64::max) * 1.25;
    let mut chart = ChartBuilder::on(area)
        .caption(caption(r), font(26))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(90)
        .build_cartesian_2d(0f64..xmax, (axis.bottom..axis.top).log_scale())?;
    chart
        .configure_mesh()
        .x_desc(format!("speed-up over {} (median wall time)", r.baseline))
        .y_desc("differing pixels against stock +WT1 (share, log)")
        .axis_desc_style(font(18))
        .label_style(font(15))
        .y_label_formatter(&|v| axis.label(*v))
        .x_label_formatter(&|v| format!("{}x", trim(*v)))
        .draw()?;
    // The exact line, below the axis's floor.
    let grey = RGBColor(90, 90, 90);
    chart.draw_series(DashedLineSeries::new(
        [(0.0, axis.exact), (xmax, axis.exact)],
        8,
        5,
        grey.stroke_width(2),
    ))?;
    chart.draw_series(std::iter::once(Text::new(
        "exact (0 differing pixels)",
        (xmax * 0.01, axis.exact / 1.12),
        font(15).color(&grey),
    )))?;
    // Stock's speed.
    chart.draw_series(DashedLineSeries::new(
        [(1.0, axis.bottom), (1.0, axis.top)],
        4,
        6,
        RGBColor(170, 170, 170).stroke_width(1),
    ))?;
    // The Pareto front.
    let front: Vec<(f64, f64)> = r
        .pareto_front
        .iter()
        .filter_map(|n| r.contenders.iter().find(|c| &c.name == n))
        .map(|c| (c.speedup, axis.y(c.error.differing_share)))
        .collect();
    let front_style = RGBColor(200, 30, 30);
    // A ring round each point on the front, so that a front of one point shows too.
    let rings: Vec<_> = front
        .iter()
        .map(|&p| Circle::new(p, 12, front_style.stroke_width(2)))
        .collect();
    chart.draw_series(rings)?;
    chart
        .draw_series(LineSeries::new(front, front_style.stroke_width(2)))?
        .label("Pareto front")
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], front_style.stroke_width(2)));
    // Labels go where they overlap no other label: the first free place of a few above and
    // below the point, with a leader line when it is far from it.
    let exact_label = chart.backend_coord(&(xmax * 0.01, axis.exact / 1.12));
    let mut taken = vec![Box::new(exact_label.0, exact_label.1, 190, 18)];
    let mut order: Vec<usize> = (0..r.contenders.len()).collect();
    order.sort_by(|&a, &b| r.contenders[a].speedup.total_cmp(&r.contenders[b].speedup));
    for i in order {
        let c = &r.contenders[i];
        let colour = colour(i);
        let label = format!("{} {}x", c.name, trim((c.speedup * 100.0).round() / 100.0));
        let at = (c.speedup, axis.y(c.error.differing_share));
        let (px, py) = chart.backend_coord(&at);
        let width = 9 * label.chars().count() as i32;
        let dy = LABEL_OFFSETS
            .iter()
            .copied()
            .find(|dy| {
                let b = Box::new(px + 10, py + dy, width, 18);
                !taken.iter().any(|t| t.overlaps(&b))
            })
            .unwrap_or(LABEL_OFFSETS[0]);
        taken.push(Box::new(px + 10, py + dy, width, 18));
        let leader = if dy.abs() > 30 {
            vec![(0, 0), (10, dy + 9)]
        } else {
            Vec::new()
        };
        chart.draw_series(std::iter::once(
            EmptyElement::at(at)
                + PathElement::new(leader, colour.stroke_width(1))
                + Circle::new((0, 0), 7, colour.filled())
                + Text::new(label, (10, dy), font(16).color(&colour)),
        ))?;
    }
    // Upper left: slow and wrong, where no contender worth a look sits.
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font(font(15))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_that_overlap() {
        let a = Box::new(0, 0, 50, 18);
        assert!(a.overlaps(&Box::new(40, 10, 50, 18)));
        assert!(!a.overlaps(&Box::new(50, 0, 10, 10)));
        assert!(!a.overlaps(&Box::new(0, 18, 10, 10)));
    }
}
