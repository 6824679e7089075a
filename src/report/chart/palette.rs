//! The colours of a chart's series, in order. Only colours: which series gets which is the
//! chart's choice.

use plotters::style::RGBColor;

/// Okabe-Ito, readable by the colour-blind, and a brown and a purple: ten series (every default
/// contender of `pipov bench`) each a colour of its own before they repeat.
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

/// The `i`-th series' colour; past the last, they come round again.
pub fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}
