//! Pixel marks: one bit per pixel (a frame's slice of the paper's 3D bitset), built from the
//! differences between two renders, dilated, and reduced to render blocks.

use serde::{Deserialize, Serialize};

use super::{FrameImage, ImageError};

/// One bit per pixel, rows top-down.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Mask {
    pub width: u32,
    pub height: u32,
    bits: Vec<u64>,
}

impl Mask {
    pub fn new(width: u32, height: u32) -> Mask {
        let n = (width as usize * height as usize).div_ceil(64);
        Mask {
            width,
            height,
            bits: vec![0; n],
        }
    }

    fn index(&self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }

    pub fn get(&self, x: u32, y: u32) -> bool {
        let i = self.index(x, y);
        self.bits[i / 64] >> (i % 64) & 1 == 1
    }

    pub fn set(&mut self, x: u32, y: u32) {
        let i = self.index(x, y);
        self.bits[i / 64] |= 1 << (i % 64);
    }

    pub fn count(&self) -> u64 {
        self.bits.iter().map(|w| u64::from(w.count_ones())).sum()
    }

    pub fn union_with(&mut self, o: &Mask) {
        for (a, b) in self.bits.iter_mut().zip(&o.bits) {
            *a |= *b;
        }
    }

    pub fn intersect_with(&mut self, o: &Mask) {
        for (a, b) in self.bits.iter_mut().zip(&o.bits) {
            *a &= *b;
        }
    }

    /// Every pixel whose samples (any channel, alpha included) differ between `a` and `b`.
    pub fn from_difference(a: &FrameImage, b: &FrameImage) -> Result<Mask, ImageError> {
        let (sa, sb) = (a.samples(), b.samples());
        if (sa.width(), sa.height()) != (sb.width(), sb.height()) {
            return Err(ImageError::SizeMismatch {
                a_width: sa.width(),
                a_height: sa.height(),
                b_width: sb.width(),
                b_height: sb.height(),
            });
        }
        if sa.layout() != sb.layout() || sa.max_value() != sb.max_value() {
            return Err(ImageError::LayoutMismatch {
                a: sa.describe(),
                b: sb.describe(),
            });
        }
        let mut m = Mask::new(sa.width(), sa.height());
        for y in 0..sa.height() {
            for x in 0..sa.width() {
                if sa.pixel(x, y) != sb.pixel(x, y) {
                    m.set(x, y);
                }
            }
        }
        Ok(m)
    }

    /// Grow by `r` pixels in every direction (8-connected).
    pub fn dilate(&self, r: u32) -> Mask {
        let mut out = Mask::new(self.width, self.height);
        for y in 0..self.height {
            for x in 0..self.width {
                if !self.get(x, y) {
                    continue;
                }
                for yy in y.saturating_sub(r)..=(y + r).min(self.height - 1) {
                    for xx in x.saturating_sub(r)..=(x + r).min(self.width - 1) {
                        out.set(xx, yy);
                    }
                }
            }
        }
        out
    }

    /// Which `block` x `block` blocks (counted from the image origin) hold a marked pixel.
    pub fn blocks(&self, block: u32) -> BlockMask {
        let block = block.max(1);
        let bw = self.width.div_ceil(block);
        let bh = self.height.div_ceil(block);
        let mut cells = vec![false; (bw * bh) as usize];
        for y in 0..self.height {
            for x in 0..self.width {
                if self.get(x, y) {
                    cells[((y / block) * bw + x / block) as usize] = true;
                }
            }
        }
        BlockMask {
            block,
            columns: bw,
            rows: bh,
            cells,
        }
    }
}

/// Marked render blocks of one frame.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct BlockMask {
    pub block: u32,
    pub columns: u32,
    pub rows: u32,
    pub cells: Vec<bool>,
}

impl BlockMask {
    pub fn get(&self, col: u32, row: u32) -> bool {
        self.cells[(row * self.columns + col) as usize]
    }

    pub fn count(&self) -> usize {
        self.cells.iter().filter(|c| **c).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_count_dilate_blocks() {
        let mut m = Mask::new(70, 40);
        m.set(0, 0);
        m.set(69, 39);
        assert_eq!(m.count(), 2);
        let d = m.dilate(1);
        assert_eq!(d.count(), 4 + 4);
        assert!(d.get(1, 1) && d.get(68, 38) && !d.get(2, 2));
        let b = d.blocks(32);
        assert_eq!((b.columns, b.rows), (3, 2));
        assert!(b.get(0, 0) && b.get(2, 1));
        assert_eq!(b.count(), 2);
        let mut u = Mask::new(70, 40);
        u.union_with(&d);
        assert_eq!(u, d);
    }
}
