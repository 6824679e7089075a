//! Frame images in POV-Ray's output formats: decode the samples exactly as written, composite
//! rectangles from partial renders into a base frame, write the result under the base's container
//! (PNG chunks, TGA/BMP/PPM headers) so it is what POV-Ray would have written, and compare frames.
//! Synchronous code only: no tokio here.
//!
//! Formats that composite: PNG (8/16-bit gray, gray+alpha, RGB, RGBA, not interlaced), TGA
//! (uncompressed and RLE, 24/32-bit true colour, 8-bit gray), BMP (uncompressed 24/32-bit) and
//! binary PPM/PGM (8/16-bit). JPEG and other kinds are decoded for comparison only.

mod bmp;
mod compare;
mod frame;
mod mask;
mod png;
mod pnm;
mod samples;
mod tga;

use serde::{Deserialize, Serialize};

pub use compare::{compare, compare_frames};
pub use frame::{FrameImage, composite, read_frame};
pub use mask::{BlockMask, Mask};
pub use samples::{ColorLayout, Samples};

/// The chunk types of a PNG file in order, consecutive IDAT chunks shown once.
pub fn png_chunk_types(path: &std::path::Path) -> Result<Vec<String>, ImageError> {
    let bytes = std::fs::read(path).map_err(|source| ImageError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    png::chunk_types(&bytes).map_err(|why| ImageError::Invalid {
        path: path.to_path_buf(),
        format: "PNG".into(),
        why,
    })
}

/// A pixel rectangle, 0-based, half-open: columns `x0..x1`, rows `y0..y1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Rect {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    #[error("cannot read {path}: {source}")]
    Read {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write {path}: {source}")]
    Write {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    #[error("{path} is not a valid {format} image: {why}")]
    Invalid {
        path: std::path::PathBuf,
        format: String,
        why: String,
    },
    #[error("cannot composite {format} images")]
    Unsupported { format: String },
    #[error("sample layouts differ: {a} against {b}")]
    LayoutMismatch { a: String, b: String },
    #[error("rectangle {rect:?} is not inside the {width}x{height} image")]
    RectOutOfBounds { rect: Rect, width: u32, height: u32 },
    #[error("image sizes differ: {a_width}x{a_height} against {b_width}x{b_height}")]
    SizeMismatch {
        a_width: u32,
        a_height: u32,
        b_width: u32,
        b_height: u32,
    },
}

/// Per-frame comparison of two images.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    pub width: u32,
    pub height: u32,
    pub differing_pixels: u64,
    /// Largest difference of one channel sample, in the file's own sample scale.
    pub max_channel_diff: u32,
    /// Mean absolute difference over all channel samples, in the file's own sample scale.
    #[serde(default)]
    pub mean_abs_error: f64,
    /// PSNR in dB over all channels (None when identical).
    pub psnr: Option<f64>,
    /// Container differences: missing or differing ancillary chunks, bit depth, colour type.
    pub chunk_differences: Vec<String>,
}
