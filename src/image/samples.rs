//! Decoded samples of one frame, exactly as the file stores them: no gamma, no scaling, no
//! premultiplication. Rows run top to bottom and channels are in R, G, B, A order whatever the
//! container's byte order, so samples from any two files with the same layout can be copied.

use super::{ImageError, Rect};

/// Which channels a pixel has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorLayout {
    Gray,
    GrayAlpha,
    Rgb,
    Rgba,
}

impl ColorLayout {
    pub fn channels(self) -> usize {
        match self {
            ColorLayout::Gray => 1,
            ColorLayout::GrayAlpha => 2,
            ColorLayout::Rgb => 3,
            ColorLayout::Rgba => 4,
        }
    }

    pub fn has_alpha(self) -> bool {
        matches!(self, ColorLayout::GrayAlpha | ColorLayout::Rgba)
    }

    pub fn is_gray(self) -> bool {
        matches!(self, ColorLayout::Gray | ColorLayout::GrayAlpha)
    }

    pub fn name(self) -> &'static str {
        match self {
            ColorLayout::Gray => "gray",
            ColorLayout::GrayAlpha => "gray+alpha",
            ColorLayout::Rgb => "RGB",
            ColorLayout::Rgba => "RGBA",
        }
    }
}

/// The pixel samples of a frame, one `u16` per channel sample whatever the stored depth.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Samples {
    width: u32,
    height: u32,
    layout: ColorLayout,
    /// The largest value a sample can take: 255 or 65535 for PNG, the maxval for PNM.
    max_value: u16,
    data: Vec<u16>,
}

impl Samples {
    /// Wraps `data`; its length must be `width * height * channels`.
    pub fn new(
        width: u32,
        height: u32,
        layout: ColorLayout,
        max_value: u16,
        data: Vec<u16>,
    ) -> Option<Samples> {
        let expected = (width as usize)
            .checked_mul(height as usize)?
            .checked_mul(layout.channels())?;
        (data.len() == expected && max_value > 0).then_some(Samples {
            width,
            height,
            layout,
            max_value,
            data,
        })
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    pub fn layout(&self) -> ColorLayout {
        self.layout
    }

    pub fn max_value(&self) -> u16 {
        self.max_value
    }

    /// 8 when every sample fits a byte, else 16.
    pub fn bit_depth(&self) -> u8 {
        if self.max_value <= 255 { 8 } else { 16 }
    }

    pub fn data(&self) -> &[u16] {
        &self.data
    }

    /// The samples of one pixel.
    pub fn pixel(&self, x: u32, y: u32) -> &[u16] {
        let c = self.layout.channels();
        let start = (y as usize * self.width as usize + x as usize) * c;
        &self.data[start..start + c]
    }

    pub fn pixel_mut(&mut self, x: u32, y: u32) -> &mut [u16] {
        let c = self.layout.channels();
        let start = (y as usize * self.width as usize + x as usize) * c;
        &mut self.data[start..start + c]
    }

    /// The samples of row `y`.
    pub fn row(&self, y: u32) -> &[u16] {
        let len = self.width as usize * self.layout.channels();
        let start = y as usize * len;
        &self.data[start..start + len]
    }

    /// A human description such as "RGB 8-bit".
    pub fn describe(&self) -> String {
        match self.max_value {
            255 => format!("{} 8-bit", self.layout.name()),
            65535 => format!("{} 16-bit", self.layout.name()),
            m => format!("{} maxval {m}", self.layout.name()),
        }
    }

    /// Copies `rect` from `other`, which must have the same size and sample layout.
    pub fn copy_rect_from(&mut self, other: &Samples, rect: Rect) -> Result<(), ImageError> {
        if (self.width, self.height) != (other.width, other.height) {
            return Err(ImageError::SizeMismatch {
                a_width: self.width,
                a_height: self.height,
                b_width: other.width,
                b_height: other.height,
            });
        }
        if (self.layout, self.max_value) != (other.layout, other.max_value) {
            return Err(ImageError::LayoutMismatch {
                a: self.describe(),
                b: other.describe(),
            });
        }
        if rect.x0 > rect.x1 || rect.y0 > rect.y1 || rect.x1 > self.width || rect.y1 > self.height {
            return Err(ImageError::RectOutOfBounds {
                rect,
                width: self.width,
                height: self.height,
            });
        }
        let c = self.layout.channels();
        let row_len = self.width as usize * c;
        let (start, end) = (rect.x0 as usize * c, rect.x1 as usize * c);
        for y in rect.y0 as usize..rect.y1 as usize {
            let row = y * row_len;
            self.data[row + start..row + end].copy_from_slice(&other.data[row + start..row + end]);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(width: u32, height: u32, offset: u16) -> Samples {
        let data = (0..width * height * 3)
            .map(|i| (i as u16).wrapping_add(offset) % 256)
            .collect();
        Samples::new(width, height, ColorLayout::Rgb, 255, data).unwrap()
    }

    #[test]
    fn copy_rect_copies_only_the_rect() {
        let mut a = ramp(5, 4, 0);
        let b = ramp(5, 4, 7);
        let rect = Rect {
            x0: 1,
            y0: 1,
            x1: 3,
            y1: 4,
        };
        a.copy_rect_from(&b, rect).unwrap();
        let orig = ramp(5, 4, 0);
        for y in 0..4 {
            for x in 0..5 {
                let inside = (1..3).contains(&x) && (1..4).contains(&y);
                let expected = if inside {
                    b.pixel(x, y)
                } else {
                    orig.pixel(x, y)
                };
                assert_eq!(a.pixel(x, y), expected, "pixel {x},{y}");
            }
        }
    }

    #[test]
    fn copy_rect_checks_size_layout_and_bounds() {
        let mut a = ramp(5, 4, 0);
        let small = ramp(4, 4, 0);
        let all = Rect {
            x0: 0,
            y0: 0,
            x1: 5,
            y1: 4,
        };
        assert!(matches!(
            a.copy_rect_from(&small, all),
            Err(ImageError::SizeMismatch { .. })
        ));
        let gray = Samples::new(5, 4, ColorLayout::Gray, 255, vec![0; 20]).unwrap();
        assert!(matches!(
            a.copy_rect_from(&gray, all),
            Err(ImageError::LayoutMismatch { .. })
        ));
        let deep = Samples::new(5, 4, ColorLayout::Rgb, 65535, vec![0; 60]).unwrap();
        assert!(matches!(
            a.copy_rect_from(&deep, all),
            Err(ImageError::LayoutMismatch { .. })
        ));
        let b = ramp(5, 4, 1);
        let outside = Rect { x1: 6, ..all };
        assert!(matches!(
            a.copy_rect_from(&b, outside),
            Err(ImageError::RectOutOfBounds { .. })
        ));
    }
}
