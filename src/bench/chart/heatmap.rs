//! The stability matrix's heat map: a row per scene, a column per contender, each cell coloured
//! by its error (the share of differing pixels, on a log scale from 1e-6 to 10%) and labelled
//! with it; exact cells are green and say `exact`.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::super::bench_report::{MatrixCell, MatrixReport, cell_text};
use crate::report::chart::{DrawResult, font};

const LABEL_WIDTH: i32 = 260;
const CELL_WIDTH: i32 = 260;
const CELL_HEIGHT: i32 = 30;
const HEADER: i32 = 90;
/// The shares the colour scale spans.
const FLOOR: f64 = 1e-6;
const CEILING: f64 = 0.1;

/// The figure's size for a matrix of `rows` scenes and `columns` contenders.
pub fn size(rows: usize, columns: usize) -> (u32, u32) {
    let w = LABEL_WIDTH + CELL_WIDTH * columns as i32 + 20;
    let h = HEADER + CELL_HEIGHT * rows as i32 + 50;
    (w as u32, h as u32)
}

/// A cell's colour: green when exact, else from yellow (small errors) to red.
pub fn colour(c: &MatrixCell) -> RGBColor {
    if c.exact {
        return RGBColor(0, 158, 115);
    }
    let t = ((c.differing_share.max(FLOOR).log10() - FLOOR.log10())
        / (CEILING.log10() - FLOOR.log10()))
    .clamp(0.0, 1.0);
    let mix = |a: u8, b: u8| (f64::from(a) + t * (f64::from(b) - f64::from(a))) as u8;
    RGBColor(mix(240, 213), mix(228, 50), mix(66, 0))
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, r: &MatrixReport) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    root.draw(&Text::new(
        "Stability: frames against stock +WT1 (share of differing pixels)",
        (10, 10),
        font(22),
    ))?;
    for (j, name) in r.contenders.iter().enumerate() {
        let x = LABEL_WIDTH + CELL_WIDTH * j as i32 + 8;
        root.draw(&Text::new(name.as_str(), (x, HEADER - 30), font(17)))?;
    }
    for (i, row) in r.rows.iter().enumerate() {
        let y = HEADER + CELL_HEIGHT * i as i32;
        root.draw(&Text::new(row.scene.as_str(), (10, y + 6), font(16)))?;
        if let Some(e) = &row.error {
            let x = LABEL_WIDTH + 6;
            root.draw(&Text::new(
                format!("not benched: {e}"),
                (x, y + 6),
                font(14),
            ))?;
        }
        for (j, cell) in row.cells.iter().enumerate() {
            let x = LABEL_WIDTH + CELL_WIDTH * j as i32;
            let rect = [(x, y), (x + CELL_WIDTH - 2, y + CELL_HEIGHT - 2)];
            root.draw(&Rectangle::new(rect, colour(cell).filled()))?;
            root.draw(&Text::new(cell_text(cell), (x + 6, y + 6), font(14)))?;
        }
    }
    let y = HEADER + CELL_HEIGHT * r.rows.len() as i32 + 14;
    root.draw(&Text::new(
        "green: exact (0 differing pixels); yellow to red: 1e-6 to 10% of the pixels differ",
        (10, y),
        font(15),
    ))?;
    Ok(())
}

/// The heat map as SVG text.
pub fn svg(r: &MatrixReport) -> Result<String, String> {
    let size = size(r.rows.len(), r.contenders.len());
    crate::report::chart::svg(size, |root| draw(root, r))
}

/// The heat map as a PNG file's bytes.
pub fn png(r: &MatrixReport) -> Result<Vec<u8>, String> {
    let size = size(r.rows.len(), r.contenders.len());
    crate::report::chart::png(size, |root| draw(root, r))
}

#[cfg(test)]
mod tests {
    use super::super::super::matrix::made_up;
    use super::*;

    #[test]
    fn draws_a_cell_per_scene_and_contender() {
        let r = made_up();
        let svg = svg(&r).unwrap();
        for label in [
            "mirror-only",
            "direct-only",
            "incremental:silhouette",
            "exact",
        ] {
            assert!(svg.contains(label), "{label}");
        }
        let png = png(&r).unwrap();
        let img = ::image::load_from_memory(&png).unwrap();
        assert_eq!((img.width(), img.height()), size(2, 2));
        // The exact cell is green, the missing one is not.
        let green = colour(&r.rows[1].cells[1]);
        let red = colour(&r.rows[0].cells[1]);
        assert_eq!(green, RGBColor(0, 158, 115));
        assert_ne!(red, green);
    }
}
