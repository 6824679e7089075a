//! The image formats POV-Ray 3.7 writes, as its options name them.

use serde::{Deserialize, Serialize};

/// Output image formats POV-Ray 3.7 can write (`Output_File_Type`, `+F?`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FileType {
    /// `N`: PNG.
    Png,
    /// `T`: uncompressed Targa.
    Tga,
    /// `C`: run-length compressed Targa.
    TgaCompressed,
    /// `P`: PPM (PGM for grayscale).
    Ppm,
    /// `B`: BMP.
    Bmp,
    /// `J`: JPEG (lossy).
    Jpeg,
    /// `E`: OpenEXR.
    Exr,
    /// `H`: Radiance HDR.
    Hdr,
}

impl FileType {
    /// The extension POV-Ray appends to output names (`.png`, `.tga`, ...).
    pub fn extension(self) -> &'static str {
        match self {
            FileType::Png => "png",
            FileType::Tga | FileType::TgaCompressed => "tga",
            FileType::Ppm => "ppm",
            FileType::Bmp => "bmp",
            FileType::Jpeg => "jpg",
            FileType::Exr => "exr",
            FileType::Hdr => "hdr",
        }
    }
}
