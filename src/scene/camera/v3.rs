//! The little vector algebra the camera model needs, on POV-Ray's `[x, y, z]` triples.

pub(super) type V3 = [f64; 3];

pub(super) fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(super) fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(super) fn scale(a: V3, k: f64) -> V3 {
    a.map(|c| c * k)
}

pub(super) fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(super) fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(super) fn length(a: V3) -> f64 {
    dot(a, a).sqrt()
}

pub(super) fn normalize(a: V3, what: &str) -> Result<V3, String> {
    let l = length(a);
    if l < 1e-12 {
        return Err(format!("a zero {what} vector"));
    }
    Ok(scale(a, 1.0 / l))
}

/// POV-Ray's `rotate <a, b, c>`: about x, then y, then z, by degrees.
pub(super) fn rotate(v: V3, by: V3) -> V3 {
    let [mut x, mut y, mut z] = v;
    let (s, c) = by[0].to_radians().sin_cos();
    (y, z) = (y * c - z * s, y * s + z * c);
    let (s, c) = by[1].to_radians().sin_cos();
    (x, z) = (x * c + z * s, -x * s + z * c);
    let (s, c) = by[2].to_radians().sin_cos();
    (x, y) = (x * c - y * s, x * s + y * c);
    [x, y, z]
}
