//! Bounding boxes of dynamic objects, as POV-Ray printed them in the extents pass, and the
//! scene's own `#debug` text of each frame, separated from pipov's markers.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::{EXTENT_MARKER, FRAME_MARKER, VIEW_MARKER};
use crate::scene::Aabb;

/// What one frame of the extents pass printed.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FrameExtents {
    /// (statement id, box) for every dynamic object instance added in this frame.
    pub boxes: Vec<(usize, Aabb)>,
    /// The camera and light statements executed in this frame, in order.
    pub views: Vec<usize>,
    /// The scene's own `#debug` text of this frame, exactly as POV-Ray printed it.
    pub debug: String,
}

/// Frame number -> what it printed.
pub type Extents = BTreeMap<i64, FrameExtents>;

/// Split the debug stream of an extents pass into frames.
pub fn parse_extents(text: &str) -> Result<Extents, String> {
    let mut out = Extents::new();
    let mut current = FrameExtents::default();
    let mut rest = text;
    loop {
        let next = [EXTENT_MARKER, FRAME_MARKER, VIEW_MARKER]
            .iter()
            .filter_map(|m| rest.find(&format!("\n{m}")).map(|at| (at, *m)))
            .min();
        let Some((at, marker)) = next else { break };
        let is_frame = marker == FRAME_MARKER;
        current.debug.push_str(&rest[..at]);
        let after = &rest[at + 1..];
        let (line, tail) = after
            .split_once('\n')
            .ok_or_else(|| "unterminated pipov marker".to_string())?;
        rest = tail;
        if marker == VIEW_MARKER {
            let id = line
                .strip_prefix(VIEW_MARKER)
                .and_then(|l| l.strip_suffix("@@"))
                .and_then(|n| n.trim().parse::<usize>().ok())
                .ok_or_else(|| format!("bad view marker {line:?}"))?;
            current.views.push(id);
        } else if is_frame {
            let n = line
                .strip_prefix(FRAME_MARKER)
                .and_then(|l| l.strip_suffix("@@"))
                .and_then(|n| n.trim().parse::<i64>().ok())
                .ok_or_else(|| format!("bad frame marker {line:?}"))?;
            out.insert(n, std::mem::take(&mut current));
        } else {
            // POV-Ray wraps long debug lines, so each coordinate is printed on a line of its own.
            let mut values = [0f64; 6];
            for v in values.iter_mut() {
                let (num, tail) = rest
                    .split_once('\n')
                    .ok_or_else(|| format!("short extent after {line:?}"))?;
                *v = num
                    .trim()
                    .parse()
                    .map_err(|_| format!("bad extent value {num:?} after {line:?}"))?;
                rest = tail;
            }
            let id = line
                .strip_prefix(EXTENT_MARKER)
                .and_then(|l| l.strip_suffix("@@"))
                .and_then(|n| n.trim().parse::<usize>().ok())
                .ok_or_else(|| format!("bad extent marker {line:?}"))?;
            current.boxes.push((
                id,
                Aabb {
                    min: [values[0], values[1], values[2]],
                    max: [values[3], values[4], values[5]],
                },
            ));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_boxes_and_user_debug_text_apart() {
        let text = "hello 1\n@@pipov-view 0@@\n\n@@pipov-ext 3@@\n-1.000000000\n0.000000000\n-1.000000000\n1.000000000\n2.000000000\n1.000000000\nno newline\n@@pipov-frame 1@@\n\n@@pipov-frame 2@@\n";
        let e = parse_extents(text).unwrap();
        assert_eq!(e.len(), 2);
        assert_eq!(e[&1].debug, "hello 1no newline");
        assert_eq!(
            e[&1].boxes,
            [(
                3,
                Aabb {
                    min: [-1.0, 0.0, -1.0],
                    max: [1.0, 2.0, 1.0]
                }
            )]
        );
        assert_eq!(e[&1].views, [0]);
        assert!(e[&2].boxes.is_empty());
        assert_eq!(e[&2].debug, "");
    }

    #[test]
    fn unbounded_and_padding() {
        let b = Aabb {
            min: [-2e10, 0.0, 0.0],
            max: [1.0, 1.0, 1.0],
        };
        assert!(b.is_unbounded());
        let p = Aabb {
            min: [0.0; 3],
            max: [1.0; 3],
        }
        .padded();
        assert!(p.min[0] < 0.0 && p.max[0] > 1.0);
    }
}
