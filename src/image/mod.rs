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
mod error;
mod frame;
mod mask;
mod png;
mod pnm;
mod rect;
mod samples;
mod tga;

pub use compare::{Comparison, compare, compare_frames};
pub use error::ImageError;
pub use frame::{FrameImage, composite, read_frame};
pub use mask::{BlockMask, Mask};
pub use png::png_chunk_types;
pub use rect::Rect;
pub use samples::{ColorLayout, Samples};
