//! Which pixels POV-Ray 3.7's sampling method 1 can supersample, predicted from two renders of
//! the same scene, pure (docs/INCREMENTAL.md, "Cheap probes, exact under antialiasing").
//!
//! Method 1 (`TraceTask::NonAdaptiveSupersamplingM1` in POV-Ray 3.7.0.10) renders a block at a
//! time: it traces the centres of the row above the block and of the column left of it (flagged
//! as done: never supersampled), then each pixel's centre in raster order. At pixel P it encodes
//! P's centre and the *current* values of its left and upper neighbours with the antialiasing
//! gamma (`PowerLawGammaCurve`, decoding gamma `Antialias_Gamma`, applied to linear values) and
//! compares them with `Colour_Distance_RGBT` (the sum of the absolute differences of red, green,
//! blue and transmit) against the threshold: P is supersampled when either distance reaches it,
//! and so is a neighbour not yet supersampled whose distance to P reaches it. A supersampled
//! pixel's value is the mean of its centre and its `depth * depth` sub-samples.
//!
//! So P can only be supersampled when one of these can reach the threshold: its centre against
//! its left or upper neighbour's centre or final value (whichever is current at P's turn), or
//! against the centres of its right and lower neighbours in the block (their turns see P's
//! centre while P is not supersampled). The neighbours outside the block are fresh centres:
//! known from the render without antialiasing, except outside the render window, where nothing
//! is known and P counts as possibly supersampled.
//!
//! The renders are pipov's own: the static scene with the user's settings, 16 bits per channel,
//! `File_Gamma=1.0` (so the samples are linear values, whatever the scene's working gamma), no
//! alpha channel (transmit is then 0 in every pixel colour), once without antialiasing (the
//! centres) and once with (the final values). Each sample stands for the interval of values that
//! POV-Ray's rounding maps to it (an open end at 0 and at the largest value, where it clips), and
//! a comparison counts as reaching the threshold if any values in the intervals reach it: the
//! prediction is a superset of the pixels POV-Ray supersamples.

use super::Window;
use crate::image::{Mask, Samples};

/// What method 1's decisions depend on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Method1 {
    /// `Antialias_Threshold`.
    pub threshold: f64,
    /// `Antialias_Gamma` (positive).
    pub gamma: f64,
    /// `Render_Block_Size`: blocks are counted from the image's origin.
    pub block: u32,
}

/// Slack on a linear value before it is encoded: POV-Ray's single-precision arithmetic.
const VALUE_SLACK: f64 = 1e-6;

/// Slack on a distance: POV-Ray's arithmetic, and the centres' history. A centre traced by
/// method 1 can differ a little from the same centre traced without antialiasing: POV-Ray's
/// shadow cache (`Trace::TraceShadowRay`'s `lightSource*ShadowCache`, the last object that
/// fully shadowed a light, kept per thread across blocks) is tested first and without the
/// `SHADOW_TOLERANCE` check of the full test, so a shadow ray that grazes its own surface can
/// be blocked or not depending on what was traced before (the paper's balls at 768x576, frame 1
/// of the static scene: pixel (174, 449), its red channel 50898 without antialiasing, 50877
/// with, and 50877 again without antialiasing once the pixel above it is traced first).
const DISTANCE_SLACK: f64 = 0.02;

/// How far a pixel that is not supersampled may differ from its centre traced without
/// antialiasing (per channel, a share of the largest value): the centres' history as above.
const HISTORY: f64 = 0.005;

/// Per pixel and channel, the smallest and largest antialiasing-gamma-encoded value a sample
/// can stand for.
struct Encoded {
    width: usize,
    channels: usize,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Encoded {
    fn new(s: &Samples, gamma: f64) -> Encoded {
        let max = f64::from(s.max_value());
        let encode = |v: f64| v.max(0.0).powf(1.0 / gamma);
        let (mut lo, mut hi) = (Vec::new(), Vec::new());
        for &q in s.data() {
            let q = f64::from(q);
            lo.push(match q {
                0.0 => 0.0,
                _ => encode((q - 0.5) / max - VALUE_SLACK),
            });
            hi.push(if q == max {
                f64::INFINITY
            } else {
                encode((q + 0.5) / max + VALUE_SLACK)
            });
        }
        Encoded {
            width: s.width() as usize,
            channels: s.layout().channels(),
            lo,
            hi,
        }
    }

    fn at(&self, x: u32, y: u32) -> usize {
        (y as usize * self.width + x as usize) * self.channels
    }
}

/// Whether the distance between pixel `a` of `ea` and pixel `b` of `eb` can reach `threshold`.
fn can_reach(ea: &Encoded, a: usize, eb: &Encoded, b: usize, threshold: f64) -> bool {
    let mut d = 0.0;
    for c in 0..ea.channels {
        let up = eb.hi[b + c] - ea.lo[a + c];
        let down = ea.hi[a + c] - eb.lo[b + c];
        d += up.max(down).max(0.0);
    }
    d >= threshold - DISTANCE_SLACK
}

/// Why two renders cannot be read.
fn check(centres: &Samples, finals: &Samples) -> Result<(), String> {
    if (centres.width(), centres.height()) != (finals.width(), finals.height()) {
        return Err("the two renders differ in size".into());
    }
    for s in [centres, finals] {
        if s.layout().has_alpha() || s.layout().is_gray() || s.layout() != finals.layout() {
            return Err(format!("a {} render (RGB expected)", s.layout().name()));
        }
    }
    Ok(())
}

/// The pixels of `window` that method 1 can supersample, from the render without antialiasing
/// (`centres`) and the render with it (`finals`), both of the whole image (pixels outside the
/// window are not read).
pub fn supersampled(
    centres: &Samples,
    finals: &Samples,
    window: Window,
    m: &Method1,
) -> Result<Mask, String> {
    check(centres, finals)?;
    let (c, f) = (
        Encoded::new(centres, m.gamma),
        Encoded::new(finals, m.gamma),
    );
    let t = m.threshold;
    let b = m.block.max(1);
    // 0-based, inclusive.
    let (x0, x1) = (window.start_col - 1, window.end_col - 1);
    let (y0, y1) = (window.start_row - 1, window.end_row - 1);
    let mut mask = Mask::new(centres.width(), centres.height());
    for y in y0..=y1 {
        // The block's rows, clipped to the window.
        let (by0, by1) = ((y / b * b).max(y0), (y / b * b + b - 1).min(y1));
        for x in x0..=x1 {
            let (bx0, bx1) = ((x / b * b).max(x0), (x / b * b + b - 1).min(x1));
            let p = c.at(x, y);
            let possible = if x == x0 || y == y0 {
                // A neighbour outside the window: its fresh centre is unknown.
                true
            } else {
                let (l, u) = (c.at(x - 1, y), c.at(x, y - 1));
                // Inside the block a neighbour may be current as its final value; a border
                // neighbour is a fresh centre.
                can_reach(&c, p, &c, l, t)
                    || (x > bx0 && can_reach(&c, p, &f, f.at(x - 1, y), t))
                    || can_reach(&c, p, &c, u, t)
                    || (y > by0 && can_reach(&c, p, &f, f.at(x, y - 1), t))
                    || (x < bx1 && can_reach(&c, p, &c, c.at(x + 1, y), t))
                    || (y < by1 && can_reach(&c, p, &c, c.at(x, y + 1), t))
            };
            if possible {
                mask.set(x, y);
            }
        }
    }
    Ok(mask)
}

/// A pixel of `window` that the prediction says is not supersampled while the render with
/// antialiasing differs there from the one without by more than the centres' history allows:
/// the prediction is wrong for this scene (a pixel that is not supersampled is its centre
/// sample).
pub fn contradiction(
    centres: &Samples,
    finals: &Samples,
    window: Window,
    predicted: &Mask,
) -> Option<(u32, u32)> {
    let most = (HISTORY * f64::from(finals.max_value())).ceil() as u16;
    for y in window.start_row - 1..window.end_row {
        for x in window.start_col - 1..window.end_col {
            let (c, f) = (centres.pixel(x, y), finals.pixel(x, y));
            let near = c.iter().zip(f).all(|(a, b)| a.abs_diff(*b) <= most);
            if !predicted.get(x, y) && !near {
                return Some((x, y));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::ColorLayout;

    /// An RGB image of `w` x `h` 16-bit grey pixels with values `v(x, y)`.
    fn grey(w: u32, h: u32, v: impl Fn(u32, u32) -> u16) -> Samples {
        let mut data = Vec::new();
        for y in 0..h {
            for x in 0..w {
                data.extend([v(x, y); 3]);
            }
        }
        Samples::new(w, h, ColorLayout::Rgb, 65535, data).unwrap()
    }

    fn whole(w: u32, h: u32) -> Window {
        Window {
            start_row: 1,
            end_row: h,
            start_col: 1,
            end_col: w,
        }
    }

    const M: Method1 = Method1 {
        threshold: 0.3,
        gamma: 2.5,
        block: 8,
    };

    #[test]
    fn a_flat_image_is_supersampled_only_at_the_window_edges() {
        let flat = grey(16, 16, |_, _| 30000);
        let s = supersampled(&flat, &flat, whole(16, 16), &M).unwrap();
        for y in 0..16 {
            for x in 0..16 {
                assert_eq!(s.get(x, y), x == 0 || y == 0, "({x}, {y})");
            }
        }
    }

    #[test]
    fn an_edge_marks_the_pixels_on_both_sides_and_no_others() {
        // A vertical edge between columns 5 and 6: encoded, 0.1 against 0.9 per channel.
        let v = |x: u32, _| if x < 6 { 65 } else { 50000 };
        let img = grey(16, 16, v);
        let s = supersampled(&img, &img, whole(16, 16), &M).unwrap();
        for y in 1..16 {
            for x in 1..16 {
                assert_eq!(s.get(x, y), x == 5 || x == 6, "({x}, {y})");
            }
        }
    }

    #[test]
    fn a_supersampled_left_neighbour_counts_with_its_final_value() {
        // Centres flat; the final value of (3, 4) differs (it was supersampled): its right
        // neighbour compares with that value, its lower neighbour does not (it compares with
        // the centre while (3, 4) is not yet supersampled, then with the final value: both).
        let centres = grey(16, 16, |_, _| 30000);
        let finals = grey(16, 16, |x, y| if (x, y) == (3, 4) { 1000 } else { 30000 });
        let s = supersampled(&centres, &finals, whole(16, 16), &M).unwrap();
        assert!(s.get(4, 4), "right of the supersampled pixel");
        assert!(s.get(3, 5), "below the supersampled pixel");
        assert!(!s.get(3, 4), "its own centre matches its neighbours'");
        assert!(!s.get(2, 4) && !s.get(5, 4) && !s.get(4, 5));
        // Across a block border (x = 8 starts a block) the neighbour is a fresh centre.
        let finals = grey(16, 16, |x, y| if (x, y) == (7, 4) { 1000 } else { 30000 });
        let s = supersampled(&centres, &finals, whole(16, 16), &M).unwrap();
        assert!(
            !s.get(8, 4),
            "a block's left column compares with fresh centres"
        );
    }

    #[test]
    fn clipped_samples_can_be_anything_above() {
        // Both white (clipped): their values may differ by any amount.
        let img = grey(16, 16, |x, _| if x == 9 { 65535 } else { 65534 });
        let s = supersampled(&img, &img, whole(16, 16), &M).unwrap();
        assert!(s.get(9, 3) && s.get(10, 3) && s.get(8, 3));
        assert!(!s.get(12, 3));
    }

    #[test]
    fn distances_near_the_threshold_count_as_reaching_it() {
        // Encoded difference just below 0.3 / 3 per channel: it may reach the threshold
        // once the rounding of each sample is allowed for.
        let g = |e: f64| ((e.powf(2.5) * 65535.0).round()) as u16;
        let (a, b) = (g(0.5), g(0.5 + 0.1 - 1e-6));
        let img = grey(16, 16, |x, _| if x < 6 { a } else { b });
        let s = supersampled(&img, &img, whole(16, 16), &M).unwrap();
        assert!(s.get(5, 5) && s.get(6, 5));
        let (a, b) = (g(0.5), g(0.5 + 0.09));
        let img = grey(16, 16, |x, _| if x < 6 { a } else { b });
        let s = supersampled(&img, &img, whole(16, 16), &M).unwrap();
        assert!(!s.get(5, 5) && !s.get(6, 5));
    }

    #[test]
    fn a_window_leaves_the_rest_unmarked_and_its_own_edges_marked() {
        let flat = grey(16, 16, |_, _| 30000);
        let w = Window {
            start_row: 5,
            end_row: 12,
            start_col: 3,
            end_col: 10,
        };
        let s = supersampled(&flat, &flat, w, &M).unwrap();
        assert!(s.get(2, 4) && s.get(5, 4) && s.get(2, 8));
        assert!(!s.get(5, 8) && !s.get(0, 0) && !s.get(12, 8));
    }

    #[test]
    fn a_contradiction_is_found_where_an_unpredicted_pixel_differs() {
        let centres = grey(16, 16, |_, _| 30000);
        let finals = grey(16, 16, |x, y| if (x, y) == (9, 9) { 31000 } else { 30000 });
        let w = whole(16, 16);
        let s = supersampled(&centres, &finals, w, &M).unwrap();
        assert_eq!(contradiction(&centres, &finals, w, &s), Some((9, 9)));
        assert_eq!(contradiction(&centres, &centres, w, &s), None);
        // Within the centres' history: not a contradiction.
        let finals = grey(16, 16, |x, y| if (x, y) == (9, 9) { 30030 } else { 30000 });
        assert_eq!(contradiction(&centres, &finals, w, &s), None);
    }

    #[test]
    fn renders_with_alpha_or_of_other_sizes_are_refused() {
        let a = grey(16, 16, |_, _| 0);
        let b = grey(8, 16, |_, _| 0);
        assert!(supersampled(&a, &b, whole(8, 16), &M).is_err());
        let rgba = Samples::new(1, 1, ColorLayout::Rgba, 65535, vec![0; 4]).unwrap();
        assert!(supersampled(&rgba, &rgba, whole(1, 1), &M).is_err());
    }
}
