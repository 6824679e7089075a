//! An axis-aligned box in scene units: what the extents pass prints for a dynamic object, what
//! the camera projects onto the image, and what a shadow is swept from.

use serde::{Deserialize, Serialize};

/// An axis-aligned box in scene units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

/// Beyond this POV-Ray's extents mean "unbounded" (its BOUND_HUGE is 2e10).
const UNBOUNDED: f64 = 1e9;

impl Aabb {
    pub fn union(&self, o: &Aabb) -> Aabb {
        let mut b = *self;
        for i in 0..3 {
            b.min[i] = b.min[i].min(o.min[i]);
            b.max[i] = b.max[i].max(o.max[i]);
        }
        b
    }

    pub fn is_unbounded(&self) -> bool {
        self.min
            .iter()
            .chain(&self.max)
            .any(|v| !v.is_finite() || v.abs() >= UNBOUNDED)
    }

    /// The box grown so that printing at 9 decimals can only have made it larger.
    pub fn padded(&self) -> Aabb {
        let mut b = *self;
        for i in 0..3 {
            let pad = 1e-6 + 1e-7 * (b.max[i] - b.min[i]).abs();
            b.min[i] -= pad;
            b.max[i] += pad;
        }
        b
    }

    /// SDL for a vector.
    pub fn sdl(v: [f64; 3]) -> String {
        format!("<{:.9}, {:.9}, {:.9}>", v[0], v[1], v[2])
    }
}
