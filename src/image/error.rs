//! What can go wrong reading, compositing and writing frame images; each names its file.

use super::Rect;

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
