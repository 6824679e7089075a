//! Comparison of two frames: decoded samples (never file bytes, which carry render dates) and the
//! containers around them.

use std::path::Path;

use super::frame::{Container, FrameImage, read_frame};
use super::samples::{ColorLayout, Samples};
use serde::{Deserialize, Serialize};

use super::{ImageError, bmp, png, pnm, tga};

/// Compares the frames in two files: differing pixels, the largest channel difference, PSNR, and
/// container differences (see [`compare_frames`]).
pub fn compare(a: &Path, b: &Path) -> Result<Comparison, ImageError> {
    compare_frames(&read_frame(a)?, &read_frame(b)?)
}

/// Compares two decoded frames. Frames of different sizes are an error. Samples of different
/// layouts are compared after widening both to a common one (gray to RGB, a missing alpha as
/// opaque, 8-bit scaled to 16-bit), and the layout difference is reported.
///
/// Container differences ignore what always differs between two renders of one frame: the PNG
/// tIME chunk, the "Render Date:" line of the PNG tEXt Comment and of the PNM header comments,
/// and the date and job time of the Targa extension area. JPEG containers are not compared.
pub fn compare_frames(a: &FrameImage, b: &FrameImage) -> Result<Comparison, ImageError> {
    let (sa, sb) = (a.samples(), b.samples());
    if (sa.width(), sa.height()) != (sb.width(), sb.height()) {
        return Err(ImageError::SizeMismatch {
            a_width: sa.width(),
            a_height: sa.height(),
            b_width: sb.width(),
            b_height: sb.height(),
        });
    }
    let mut chunk_differences = container_differences(a, b);
    let (samples, max) = if (sa.layout(), sa.max_value()) == (sb.layout(), sb.max_value()) {
        ((sa.data().to_vec(), sb.data().to_vec()), sa.max_value())
    } else {
        if !matches!(
            (a.container(), b.container()),
            (Container::Png(_), Container::Png(_))
        ) {
            chunk_differences.push(format!(
                "sample layout differs: {} against {}",
                sa.describe(),
                sb.describe()
            ));
        }
        let layout = common_layout(sa.layout(), sb.layout());
        let max = sa.max_value().max(sb.max_value());
        ((widen(sa, layout, max), widen(sb, layout, max)), max)
    };
    let channels = samples.0.len() / (sa.width() as usize * sa.height() as usize).max(1);
    let mut differing_pixels = 0u64;
    let mut max_channel_diff = 0u32;
    let mut squared = 0f64;
    let mut absolute = 0f64;
    for (pa, pb) in samples
        .0
        .chunks_exact(channels.max(1))
        .zip(samples.1.chunks_exact(channels.max(1)))
    {
        let mut differs = false;
        for (&x, &y) in pa.iter().zip(pb) {
            let d = u32::from(x.abs_diff(y));
            if d > 0 {
                differs = true;
                max_channel_diff = max_channel_diff.max(d);
                squared += f64::from(d) * f64::from(d);
                absolute += f64::from(d);
            }
        }
        differing_pixels += u64::from(differs);
    }
    let psnr = (differing_pixels > 0).then(|| {
        let mse = squared / samples.0.len() as f64;
        10.0 * (f64::from(max) * f64::from(max) / mse).log10()
    });
    Ok(Comparison {
        width: sa.width(),
        height: sa.height(),
        differing_pixels,
        max_channel_diff,
        mean_abs_error: absolute / samples.0.len().max(1) as f64,
        psnr,
        chunk_differences,
    })
}

fn container_differences(a: &FrameImage, b: &FrameImage) -> Vec<String> {
    match (a.container(), b.container()) {
        (Container::Png(x), Container::Png(y)) => png::header_differences(x, y),
        (Container::Tga(x), Container::Tga(y)) => tga::header_differences(x, y),
        (Container::Bmp(x), Container::Bmp(y)) => bmp::header_differences(x, y),
        (Container::Pnm(x), Container::Pnm(y)) => pnm::header_differences(x, y),
        _ if a.format_name() == b.format_name() => Vec::new(),
        _ => vec![format!(
            "format differs: {} against {}",
            a.format_name(),
            b.format_name()
        )],
    }
}

fn common_layout(a: ColorLayout, b: ColorLayout) -> ColorLayout {
    match (a.is_gray() && b.is_gray(), a.has_alpha() || b.has_alpha()) {
        (true, false) => ColorLayout::Gray,
        (true, true) => ColorLayout::GrayAlpha,
        (false, false) => ColorLayout::Rgb,
        (false, true) => ColorLayout::Rgba,
    }
}

/// The samples in `layout` at the scale of `max`.
fn widen(s: &Samples, layout: ColorLayout, max: u16) -> Vec<u16> {
    let own = u32::from(s.max_value());
    let scale = |v: u16| ((u32::from(v) * u32::from(max) + own / 2) / own) as u16;
    let channels = s.layout().channels();
    let mut out = Vec::with_capacity(s.data().len() / channels * layout.channels());
    for px in s.data().chunks_exact(channels) {
        let (color, alpha): (&[u16], u16) = match s.layout() {
            ColorLayout::Gray => (&px[..1], s.max_value()),
            ColorLayout::GrayAlpha => (&px[..1], px[1]),
            ColorLayout::Rgb => (&px[..3], s.max_value()),
            ColorLayout::Rgba => (&px[..3], px[3]),
        };
        if layout.is_gray() {
            out.push(scale(color[0]));
        } else if color.len() == 1 {
            out.extend([scale(color[0]); 3]);
        } else {
            out.extend(color.iter().map(|&v| scale(v)));
        }
        if layout.has_alpha() {
            out.push(scale(alpha));
        }
    }
    out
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn widening_gray_8_bit_to_rgba_16_bit() {
        let s = Samples::new(1, 1, ColorLayout::Gray, 255, vec![255]).unwrap();
        assert_eq!(
            widen(&s, ColorLayout::Rgba, 65535),
            vec![65535, 65535, 65535, 65535]
        );
        let s = Samples::new(1, 1, ColorLayout::Rgba, 255, vec![1, 2, 3, 4]).unwrap();
        assert_eq!(
            widen(&s, ColorLayout::Rgba, 65535),
            vec![257, 514, 771, 1028]
        );
    }

    #[test]
    fn common_layout_keeps_colour_and_alpha() {
        assert_eq!(
            common_layout(ColorLayout::Gray, ColorLayout::Rgb),
            ColorLayout::Rgb
        );
        assert_eq!(
            common_layout(ColorLayout::GrayAlpha, ColorLayout::Gray),
            ColorLayout::GrayAlpha
        );
        assert_eq!(
            common_layout(ColorLayout::GrayAlpha, ColorLayout::Rgb),
            ColorLayout::Rgba
        );
    }
}
