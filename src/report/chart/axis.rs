//! The charts' axes: a log axis of shares (0 to 1, errors say) that has a place for zero, below
//! its floor, where a log axis has none; and the labels of ticks (trimmed numbers, percentages,
//! powers of ten, whole frame numbers). Pure values and text: draws nothing, and takes plain
//! numbers, not a tool's report.

/// Where the log error axis starts and where exact results are drawn, below it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorAxis {
    /// The lowest labelled value (a power of ten).
    pub floor: f64,
    /// Where a zero error is drawn: half a decade below the floor.
    pub exact: f64,
    /// The axis's bottom and top.
    pub bottom: f64,
    pub top: f64,
}

impl ErrorAxis {
    /// An axis for these errors (shares of differing pixels, zeros included).
    pub fn for_errors(errors: impl Iterator<Item = f64>) -> ErrorAxis {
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
    pub fn y(&self, error: f64) -> f64 {
        if error > 0.0 {
            error.max(self.floor)
        } else {
            self.exact
        }
    }

    pub fn label(&self, v: f64) -> String {
        if v < self.floor * 0.999 {
            String::new()
        } else if v >= 0.01 {
            format!("{}%", trim(v * 100.0))
        } else {
            format!("1e{}", v.log10().round())
        }
    }
}

/// `v` to three decimals at most, without trailing zeros: a tick reads `1.5x`, not `1.500x`.
pub fn trim(v: f64) -> String {
    let s = format!("{v:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// A frame number on the per-frame panels' x axis: whole numbers only.
pub fn frame_tick(v: &f64) -> String {
    if (v - v.round()).abs() < 1e-6 {
        format!("{}", v.round())
    } else {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_frame_numbers_only() {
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
