//! One frame file: its decoded samples and the container they go back into.

use std::path::{Path, PathBuf};

use super::samples::{ColorLayout, Samples};
use super::{ImageError, Rect, bmp, png, pnm, tga};

/// The container of a frame: what to write around the samples.
#[derive(Debug, Clone)]
pub(crate) enum Container {
    Png(png::PngContainer),
    Tga(tga::TgaContainer),
    Bmp(bmp::BmpContainer),
    Pnm(pnm::PnmContainer),
    /// A format decoded for comparison only (JPEG, palette bitmaps, ...): the file as read.
    Other {
        format: &'static str,
        bytes: Vec<u8>,
    },
}

/// A frame read from a file: its samples exactly as stored and its container.
#[derive(Debug, Clone)]
pub struct FrameImage {
    samples: Samples,
    container: Container,
}

/// Reads a frame, detecting the format by content.
pub fn read_frame(path: &Path) -> Result<FrameImage, ImageError> {
    let bytes = std::fs::read(path).map_err(|source| ImageError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    FrameImage::from_bytes(&bytes, path)
}

fn invalid(path: &Path, format: &str, why: impl Into<String>) -> ImageError {
    ImageError::Invalid {
        path: path.to_path_buf(),
        format: format.to_string(),
        why: why.into(),
    }
}

impl FrameImage {
    /// Decodes a frame from memory; `path` only names it in errors.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<FrameImage, ImageError> {
        if png::is_png(bytes) {
            let (samples, c) = png::decode(bytes).map_err(|why| invalid(path, "PNG", why))?;
            return Ok(FrameImage {
                samples,
                container: Container::Png(c),
            });
        }
        if pnm::is_pnm(bytes) {
            let format = if bytes[1] == b'6' { "PPM" } else { "PGM" };
            let (samples, c) = pnm::decode(bytes).map_err(|why| invalid(path, format, why))?;
            return Ok(FrameImage {
                samples,
                container: Container::Pnm(c),
            });
        }
        if bytes.starts_with(&[0xff, 0xd8, 0xff]) {
            return Self::other(bytes, path, "JPEG", ::image::ImageFormat::Jpeg);
        }
        if bytes.starts_with(&[0x76, 0x2f, 0x31, 0x01]) {
            return Err(ImageError::Unsupported {
                format: "OpenEXR".into(),
            });
        }
        if bytes.starts_with(b"#?RADIANCE") || bytes.starts_with(b"#?RGBE") {
            return Err(ImageError::Unsupported {
                format: "Radiance HDR".into(),
            });
        }
        if bmp::is_bmp(bytes) {
            return match bmp::decode(bytes) {
                Ok((samples, c)) => Ok(FrameImage {
                    samples,
                    container: Container::Bmp(c),
                }),
                Err(_) => Self::other(bytes, path, "BMP", ::image::ImageFormat::Bmp),
            };
        }
        if bytes.starts_with(b"P") && bytes.len() > 2 && matches!(bytes[1], b'1'..=b'4') {
            return Self::other(bytes, path, "PNM", ::image::ImageFormat::Pnm);
        }
        // Targa has no magic number; it comes last.
        if tga::looks_like_tga(bytes) {
            return match tga::decode(bytes) {
                Ok((samples, c)) => Ok(FrameImage {
                    samples,
                    container: Container::Tga(c),
                }),
                Err(_) => Self::other(bytes, path, "TGA", ::image::ImageFormat::Tga),
            };
        }
        Err(invalid(path, "image", "unknown image format"))
    }

    /// Decodes a format kept for comparison only.
    fn other(
        bytes: &[u8],
        path: &Path,
        format: &'static str,
        kind: ::image::ImageFormat,
    ) -> Result<FrameImage, ImageError> {
        use ::image::DynamicImage as D;
        let decoded = ::image::load_from_memory_with_format(bytes, kind)
            .map_err(|e| invalid(path, format, e.to_string()))?;
        let (w, h) = (decoded.width(), decoded.height());
        let widen = |v: &[u8]| v.iter().map(|&b| u16::from(b)).collect::<Vec<u16>>();
        let (layout, max, data) = match decoded {
            D::ImageLuma8(i) => (ColorLayout::Gray, 255, widen(i.as_raw())),
            D::ImageLumaA8(i) => (ColorLayout::GrayAlpha, 255, widen(i.as_raw())),
            D::ImageRgb8(i) => (ColorLayout::Rgb, 255, widen(i.as_raw())),
            D::ImageRgba8(i) => (ColorLayout::Rgba, 255, widen(i.as_raw())),
            D::ImageLuma16(i) => (ColorLayout::Gray, 65535, i.into_raw()),
            D::ImageLumaA16(i) => (ColorLayout::GrayAlpha, 65535, i.into_raw()),
            D::ImageRgb16(i) => (ColorLayout::Rgb, 65535, i.into_raw()),
            D::ImageRgba16(i) => (ColorLayout::Rgba, 65535, i.into_raw()),
            other => {
                let i = other.to_rgba16();
                (ColorLayout::Rgba, 65535, i.into_raw())
            }
        };
        let samples = Samples::new(w, h, layout, max, data)
            .ok_or_else(|| invalid(path, format, "decoded size mismatch"))?;
        Ok(FrameImage {
            samples,
            container: Container::Other {
                format,
                bytes: bytes.to_vec(),
            },
        })
    }

    pub fn width(&self) -> u32 {
        self.samples.width()
    }

    pub fn height(&self) -> u32 {
        self.samples.height()
    }

    /// "PNG", "TGA", "BMP", "PPM", "PGM", "JPEG", "PNM" (ASCII or bitmap Netpbm).
    pub fn format_name(&self) -> &'static str {
        match &self.container {
            Container::Png(_) => "PNG",
            Container::Tga(_) => "TGA",
            Container::Bmp(_) => "BMP",
            Container::Pnm(c) if c.magic[1] == b'6' => "PPM",
            Container::Pnm(_) => "PGM",
            Container::Other { format, .. } => format,
        }
    }

    /// True when rectangles can be copied in and the frame written back in its own container.
    pub fn can_composite(&self) -> bool {
        match &self.container {
            Container::Png(c) => c.compositable,
            Container::Tga(_) | Container::Bmp(_) | Container::Pnm(_) => true,
            Container::Other { .. } => false,
        }
    }

    /// The decoded samples, exactly as stored.
    pub fn samples(&self) -> &Samples {
        &self.samples
    }

    /// Mutable samples, for callers that build pixels themselves (tests, masks).
    pub fn samples_mut(&mut self) -> Result<&mut Samples, ImageError> {
        self.require_composite()?;
        Ok(&mut self.samples)
    }

    /// The chunk types of a PNG frame in file order (consecutive IDAT chunks shown once).
    pub fn png_chunk_types(&self) -> Option<Vec<String>> {
        let Container::Png(c) = &self.container else {
            return None;
        };
        let mut types: Vec<String> = c.chunks.iter().map(png::Chunk::name).collect();
        types.insert(c.idat_at, "IDAT".into());
        Some(types)
    }

    pub(crate) fn container(&self) -> &Container {
        &self.container
    }

    fn require_composite(&self) -> Result<(), ImageError> {
        if self.can_composite() {
            Ok(())
        } else {
            Err(ImageError::Unsupported {
                format: self.describe_format(),
            })
        }
    }

    fn describe_format(&self) -> String {
        match &self.container {
            Container::Png(_) => "palette, sub-byte or interlaced PNG".into(),
            _ => self.format_name().into(),
        }
    }

    /// Copies `rect` of `other`'s samples into this frame. Both must have the same size and
    /// sample layout (channels and depth); this frame's container must allow rewriting.
    pub fn copy_rect_from(&mut self, other: &FrameImage, rect: Rect) -> Result<(), ImageError> {
        self.require_composite()?;
        self.samples.copy_rect_from(&other.samples, rect)
    }

    /// The file this frame's container makes with its current samples.
    pub fn encode(&self) -> Result<Vec<u8>, ImageError> {
        let result = match &self.container {
            Container::Png(c) => png::encode(c, &self.samples),
            Container::Tga(c) => tga::encode(c, &self.samples),
            Container::Bmp(c) => bmp::encode(c, &self.samples),
            Container::Pnm(c) => pnm::encode(c, &self.samples),
            // Samples of these cannot change (`copy_rect_from` refuses), so the file is as read.
            Container::Other { bytes, .. } => Ok(bytes.clone()),
        };
        result.map_err(|why| ImageError::Invalid {
            path: PathBuf::new(),
            format: self.format_name().into(),
            why,
        })
    }

    /// Writes the frame to `path` through a temporary file in the same directory, renamed into
    /// place, so a reader never sees half a frame.
    pub fn write_to(&self, path: &Path) -> Result<(), ImageError> {
        let bytes = self.encode().map_err(|e| match e {
            ImageError::Invalid { format, why, .. } => ImageError::Invalid {
                path: path.to_path_buf(),
                format,
                why,
            },
            other => other,
        })?;
        let write_err = |source| ImageError::Write {
            path: path.to_path_buf(),
            source,
        };
        let name = path.file_name().ok_or_else(|| {
            write_err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "no file name",
            ))
        })?;
        let mut tmp_name = std::ffi::OsString::from(".");
        tmp_name.push(name);
        // Unique per process and per call: several threads may write frames at once.
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        tmp_name.push(format!(".pipov-{}-{n}.tmp", std::process::id()));
        let tmp = path.with_file_name(tmp_name);
        std::fs::write(&tmp, &bytes).map_err(write_err)?;
        std::fs::rename(&tmp, path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            write_err(e)
        })
    }
}

/// Reads `base`, copies each part's rectangle from its file into it (in order, so a later part
/// wins where rectangles overlap), and writes the result to `out` in `base`'s container.
pub fn composite(base: &Path, parts: &[(PathBuf, Rect)], out: &Path) -> Result<(), ImageError> {
    let mut frame = read_frame(base)?;
    frame.require_composite()?;
    // One file often holds several rectangles of a frame: decode it once.
    let mut last: Option<(&Path, FrameImage)> = None;
    for (part, rect) in parts {
        if last.as_ref().is_none_or(|(p, _)| *p != part.as_path()) {
            last = Some((part.as_path(), read_frame(part)?));
        }
        if let Some((_, other)) = &last {
            frame.copy_rect_from(other, *rect)?;
        }
    }
    frame.write_to(out)
}
