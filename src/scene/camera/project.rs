//! Where a box's camera rays land on the image: the box's corners (or, where it reaches behind
//! the camera's plane, the vertices of its part inside the view) carried onto the image plane as
//! `CreateCameraRay` builds rays, then widened to whole pixels and one more each side.

use super::v3::{V3, add, cross, dot, length, scale, sub};
use super::{CameraKind, Projection, View};
use crate::scene::Aabb;

impl View {
    /// See [`Camera::project`].
    pub fn project(&self, b: &Aabb, width: u32, height: u32) -> Projection {
        if b.is_unbounded() || width == 0 || height == 0 {
            return Projection::Everywhere;
        }
        let (r, u, d) = (self.right, self.up, self.direction);
        let det = dot(r, cross(u, d));
        let (ua, ub, uc) = (cross(u, d), cross(d, r), cross(r, u));
        // Each corner as `location + a right + b up + c direction`.
        let corners: Vec<V3> = (0..8)
            .map(|k| {
                let p = [0, 1, 2].map(|i| if k >> i & 1 == 0 { b.min[i] } else { b.max[i] });
                let q = sub(p, self.location);
                [dot(q, ua) / det, dot(q, ub) / det, dot(q, uc) / det]
            })
            .collect();
        let nearest = corners.iter().fold(f64::INFINITY, |m, c| m.min(c[2]));
        let farthest = corners.iter().fold(f64::NEG_INFINITY, |m, c| m.max(c[2]));
        // A ray goes forwards only: `c` is its distance along `direction`.
        if farthest <= 0.0 {
            return Projection::Outside;
        }
        // Where on the image plane (x0, y0 in -0.5..0.5 across the image) the box lands.
        let (w, h) = (f64::from(width), f64::from(height));
        let plane: Vec<(f64, f64)> = if nearest > 0.0 {
            // In front: the image of a convex box is the hull of its corners' images.
            corners.iter().map(|c| self.on_plane(*c)).collect()
        } else {
            // Reaching behind the camera's plane, where the image is unbounded: the part of
            // the box inside the view (one pixel wider each side), by its vertices.
            let inside = (0..3).all(|i| {
                let pad = 1e-9 * (1.0 + b.min[i].abs().max(b.max[i].abs()));
                b.min[i] - pad <= self.location[i] && self.location[i] <= b.max[i] + pad
            });
            if inside && self.kind == CameraKind::Perspective {
                return Projection::Everywhere;
            }
            let mut planes = box_planes(b);
            planes.extend(self.view_planes(1.0 / w, 1.0 / h, det));
            let mut on = Vec::new();
            for p in vertices(&planes) {
                let q = sub(p, self.location);
                let c = [dot(q, ua) / det, dot(q, ub) / det, dot(q, uc) / det];
                if self.kind == CameraKind::Perspective && c[2] <= 1e-12 {
                    return Projection::Everywhere;
                }
                on.push(self.on_plane(c));
            }
            if on.is_empty() {
                return Projection::Outside;
            }
            on
        };
        // The box is convex and in front: its image is the hull of its corners' images.
        let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in &plane {
            (x_lo, x_hi) = (x_lo.min(x), x_hi.max(x));
            (y_lo, y_hi) = (y_lo.min(y), y_hi.max(y));
        }
        pixels((x_lo, x_hi), (y_lo, y_hi), width, height)
    }
}

/// The pixels of an image of `width` x `height` whose rays can land within `x` and `y` on the
/// image plane (x0, y0 in -0.5..0.5 across the image; infinite bounds reach the edges).
pub(super) fn pixels(x: (f64, f64), y: (f64, f64), width: u32, height: u32) -> Projection {
    let (w, h) = (f64::from(width), f64::from(height));
    // In pixels: column c spans [c, c + 1) from the left edge, row r [r, r + 1) from the
    // top (`CreateCameraRay`: x0 = (col + 0.5) / width - 0.5, y0 = 0.5 - (row + 0.5) /
    // height for a pixel's centre).
    let (x0, x1, y0, y1) = (
        (x.0 + 0.5) * w,
        (x.1 + 0.5) * w,
        (0.5 - y.1) * h,
        (0.5 - y.0) * h,
    );
    if [x0, x1, y0, y1].iter().any(|v| v.is_nan()) {
        return Projection::Everywhere;
    }
    // Far outside is as good as at infinity (and keeps the slack of `span` small).
    let (fw, fh) = (w + 2.0, h + 2.0);
    let cols = span(x0.clamp(-fw, 2.0 * fw), x1.clamp(-fw, 2.0 * fw), width);
    let rows = span(y0.clamp(-fh, 2.0 * fh), y1.clamp(-fh, 2.0 * fh), height);
    match (cols, rows) {
        (Some((start_col, end_col)), Some((start_row, end_row))) => Projection::Rect {
            start_col,
            end_col,
            start_row,
            end_row,
        },
        _ => Projection::Outside,
    }
}

impl View {
    /// Where the point `location + a right + b up + c direction` lands on the image plane.
    fn on_plane(&self, [a, b, c]: V3) -> (f64, f64) {
        match self.kind {
            CameraKind::Perspective => (a / c, b / c),
            CameraKind::Orthographic => (a, b),
        }
    }

    /// The half-spaces of the points in front of the camera whose rays land within `dx` and
    /// `dy` (fractions of the image's width and height) of the image (`det` is right . (up x
    /// direction)).
    fn view_planes(&self, dx: f64, dy: f64, det: f64) -> Vec<Half> {
        let (r, u, d) = (self.right, self.up, self.direction);
        let (ua, ub, uc) = (
            scale(cross(u, d), 1.0 / det),
            scale(cross(d, r), 1.0 / det),
            scale(cross(r, u), 1.0 / det),
        );
        let (x_lo, x_hi, y_lo, y_hi) = (-0.5 - dx, 0.5 + dx, -0.5 - dy, 0.5 + dy);
        // Each as `n . (p - location) <= k`.
        let relative: Vec<(V3, f64)> = match self.kind {
            // x_lo <= a / c <= x_hi, the same for b, and c >= 0.
            CameraKind::Perspective => vec![
                (sub(scale(uc, x_lo), ua), 0.0),
                (sub(ua, scale(uc, x_hi)), 0.0),
                (sub(scale(uc, y_lo), ub), 0.0),
                (sub(ub, scale(uc, y_hi)), 0.0),
                (scale(uc, -1.0), 0.0),
            ],
            CameraKind::Orthographic => vec![
                (scale(ua, -1.0), -x_lo),
                (ua, x_hi),
                (scale(ub, -1.0), -y_lo),
                (ub, y_hi),
                (scale(uc, -1.0), 0.0),
            ],
        };
        relative
            .into_iter()
            .map(|(n, k)| (n, k + dot(n, self.location)))
            .collect()
    }
}

/// A half-space: the points `p` with `n . p <= k`.
type Half = (V3, f64);

/// A box's six half-spaces.
fn box_planes(b: &Aabb) -> Vec<Half> {
    let mut out = Vec::new();
    for i in 0..3 {
        let mut n = [0.0; 3];
        n[i] = 1.0;
        out.push((n, b.max[i]));
        out.push((scale(n, -1.0), -b.min[i]));
    }
    out
}

/// The vertices of the bounded intersection of `planes`: every point where three of them
/// meet that lies in all of them (within rounding, which can only add points).
fn vertices(planes: &[Half]) -> Vec<V3> {
    let mut out = Vec::new();
    let n = planes.len();
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                let ((a, ka), (b, kb), (c, kc)) = (planes[i], planes[j], planes[k]);
                let det = dot(a, cross(b, c));
                if det.abs() <= 1e-12 * length(a) * length(b) * length(c) {
                    continue;
                }
                let p = scale(
                    add(
                        add(scale(cross(b, c), ka), scale(cross(c, a), kb)),
                        scale(cross(a, b), kc),
                    ),
                    1.0 / det,
                );
                let holds = planes.iter().all(|&(m, km)| {
                    dot(m, p) <= km + 1e-9 * (length(m) * length(p) + km.abs() + 1.0)
                });
                if holds {
                    out.push(p);
                }
            }
        }
    }
    out
}

/// The 1-based pixels of `n` that can see [lo, hi] (in pixels from the image's edge): those
/// whose area meets it, and one more each side (antialiasing samples, jittered, reach into
/// the neighbouring pixel); None if none.
pub(super) fn span(lo: f64, hi: f64, n: u32) -> Option<(u32, u32)> {
    let slack = 1e-6 * (1.0 + lo.abs().max(hi.abs()));
    let n = f64::from(n);
    let first = ((lo - slack).floor() - 1.0).max(0.0);
    let last = ((hi + slack).floor() + 1.0).min(n - 1.0);
    if first > last {
        return None;
    }
    Some((first as u32 + 1, last as u32 + 1))
}
