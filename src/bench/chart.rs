//! The charts of `pipov bench`, drawn with plotters into SVG text and PNG bytes: speed-up over
//! the baseline (x) against error (y, log: the share of differing pixels) with one labelled point
//! per contender, exact contenders on a marked line below the axis's floor, and the Pareto front;
//! under it, per-frame panels (seconds per frame, error per frame, and marked against truly
//! changed pixels of incremental runs). The text is drawn with DejaVu Sans compiled into the
//! binary (assets/fonts), so the PNG needs no installed font. Pure: returns bytes, writes nothing.

use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::results::BenchReport;

pub const WIDTH: u32 = 1400;
pub const HEIGHT: u32 = 1050;

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// Colours of the contenders, in their order (Okabe-Ito, readable by the colour-blind).
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 0, 0),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 158, 115),
    RGBColor(213, 94, 0),
    RGBColor(0, 114, 178),
    RGBColor(204, 121, 167),
    RGBColor(120, 120, 120),
];

fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn register_font() {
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
    let img =
        ::image::RgbImage::from_raw(WIDTH, HEIGHT, rgb).expect("a buffer of the chart's size");
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        ::image::ImageFormat::Png,
    )
    .map_err(|e| e.to_string())?;
    Ok(bytes)
}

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

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Where the log error axis starts and where exact results are drawn, below it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ErrorAxis {
    /// The lowest labelled value (a power of ten).
    floor: f64,
    /// Where a zero error is drawn: half a decade below the floor.
    exact: f64,
    /// The axis's bottom and top.
    bottom: f64,
    top: f64,
}

impl ErrorAxis {
    /// An axis for these errors (shares of differing pixels, zeros included).
    fn for_errors(errors: impl Iterator<Item = f64>) -> ErrorAxis {
        let nonzero: Vec<f64> = errors.filter(|e| *e > 0.0).collect();
        let low = nonzero.iter().copied().fold(f64::INFINITY, f64::min);
        let high = nonzero.iter().copied().fold(0.0, f64::max);
        let floor = if low.is_finite() {
            10f64.powf(low.log10().floor()).min(1e-2)
        } else {
            1e-6
        };
        let half = 10f64.sqrt();
        // Half a decade above the largest error, for its label; never far above 100%.
        let top = if high > 0.0 {
            (10f64.powf(high.log10().ceil()) * half)
                .min(1.2)
                .max(floor * 100.0)
        } else {
            floor * 1e4
        };
        ErrorAxis {
            floor,
            exact: floor / half,
            bottom: floor / half / half,
            top,
        }
    }

    /// Where `error` is drawn.
    fn y(&self, error: f64) -> f64 {
        if error > 0.0 {
            error.max(self.floor)
        } else {
            self.exact
        }
    }

    fn label(&self, v: f64) -> String {
        if v < self.floor * 0.999 {
            String::new()
        } else if v >= 0.01 {
            format!("{}%", trim(v * 100.0))
        } else {
            format!("1e{}", v.log10().round())
        }
    }
}

fn trim(v: f64) -> String {
    let s = format!("{v:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, r: &BenchReport) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(HEIGHT * 58 / 100);
    speed_accuracy(&top, r)?;
    let panels = bottom.split_evenly((1, 3));
    seconds_per_frame(&panels[0], r)?;
    error_per_frame(&panels[1], r)?;
    marked_against_changed(&panels[2], r)?;
    Ok(())
}

fn font(size: u32) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

fn speed_accuracy<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    r: &BenchReport,
) -> DrawResult<DB> {
    let axis = ErrorAxis::for_errors(r.contenders.iter().map(|c| c.error.differing_share));
    let xmax = r.contenders.iter().map(|c| c.speedup).fold(1.0, f64::max) * 1.25;
    let frames = r.frames.len();
    let caption = format!(
        "Speed against accuracy: {} frame{} {}x{}, {} round{}, {} cores",
        frames,
        if frames == 1 { "" } else { "s" },
        r.width,
        r.height,
        r.rounds,
        if r.rounds == 1 { "" } else { "s" },
        r.cores
    );
    let mut chart = ChartBuilder::on(area)
        .caption(caption, font(26))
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

/// A frame number on the per-frame panels' x axis: whole numbers only.
fn frame_tick(v: &f64) -> String {
    if (v - v.round()).abs() < 1e-6 {
        format!("{}", v.round())
    } else {
        String::new()
    }
}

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

fn seconds_per_frame<DB: DrawingBackend>(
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

fn error_per_frame<DB: DrawingBackend>(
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

fn marked_against_changed<DB: DrawingBackend>(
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

    #[test]
    fn labels_that_overlap() {
        let a = Box::new(0, 0, 50, 18);
        assert!(a.overlaps(&Box::new(40, 10, 50, 18)));
        assert!(!a.overlaps(&Box::new(50, 0, 10, 10)));
        assert!(!a.overlaps(&Box::new(0, 18, 10, 10)));
        assert_eq!(frame_tick(&3.0), "3");
        assert_eq!(frame_tick(&2.5), "");
    }

    #[test]
    fn exact_results_sit_below_the_floor() {
        let a = ErrorAxis::for_errors([0.0, 0.003, 0.0002].into_iter());
        assert_eq!(a.floor, 1e-4);
        assert!(a.exact < a.floor && a.bottom < a.exact);
        assert_eq!(a.y(0.0), a.exact);
        assert_eq!(a.y(0.003), 0.003);
        assert_eq!(a.label(a.exact), "");
        assert_eq!(a.label(1e-4), "1e-4");
        assert_eq!(a.label(0.1), "10%");
        // All exact: an axis all the same.
        let a = ErrorAxis::for_errors([0.0, 0.0].into_iter());
        assert_eq!(a.floor, 1e-6);
        assert!(a.top > a.floor);
    }
}
