//! Marks to windows: the rectangles that cover the marked blocks of a frame.

use super::Window;
use crate::image::BlockMask;

/// Cover the marked blocks with rectangles: runs of marked blocks per block row, merged with the
/// run above when they span the same columns.
pub fn cover(blocks: &BlockMask, window: Window) -> Vec<Window> {
    let b = blocks.block;
    let mut done: Vec<(u32, u32, u32, u32)> = Vec::new(); // (c0, c1, r0, r1) inclusive blocks
    let mut open: Vec<(u32, u32, u32, u32)> = Vec::new();
    for row in 0..blocks.rows {
        let mut runs = Vec::new();
        let mut col = 0;
        while col < blocks.columns {
            if blocks.get(col, row) {
                let start = col;
                while col < blocks.columns && blocks.get(col, row) {
                    col += 1;
                }
                runs.push((start, col - 1));
            } else {
                col += 1;
            }
        }
        let mut next_open = Vec::new();
        for (c0, c1) in runs {
            match open.iter().position(|o| o.0 == c0 && o.1 == c1) {
                Some(i) => {
                    let mut o = open.remove(i);
                    o.3 = row;
                    next_open.push(o);
                }
                None => next_open.push((c0, c1, row, row)),
            }
        }
        done.append(&mut open);
        open = next_open;
    }
    done.append(&mut open);
    done.into_iter()
        .filter_map(|(c0, c1, r0, r1)| {
            let w = Window {
                start_row: (r0 * b + 1).max(window.start_row),
                end_row: ((r1 + 1) * b).min(window.end_row),
                start_col: (c0 * b + 1).max(window.start_col),
                end_col: ((c1 + 1) * b).min(window.end_col),
            };
            (w.start_row <= w.end_row && w.start_col <= w.end_col).then_some(w)
        })
        .collect()
}
