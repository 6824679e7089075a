//! How far one frame is from the reference's: the comparison `verify` makes (differing pixels,
//! the largest channel difference, the mean absolute error, PSNR; `image::compare_frames`) and
//! SSIM from the `image-compare` crate (the mean over 8x8 windows, the lowest of the colour
//! channels), over the colour channels at 8 bits.

use serde::{Deserialize, Serialize};

use crate::image::{self, ColorLayout, FrameImage, Samples};

/// One frame against the reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameError {
    pub frame: Option<i64>,
    pub pixels: u64,
    pub differing_pixels: u64,
    /// `differing_pixels / pixels`.
    pub differing_share: f64,
    /// In the file's own sample scale (255 for 8-bit PNG).
    pub max_channel_diff: u32,
    /// Over every channel sample, in the file's own sample scale.
    pub mean_abs_error: f64,
    /// dB over every channel sample; None when the frames are identical (infinite).
    pub psnr: Option<f64>,
    /// 1 when identical.
    pub ssim: f64,
}

/// Compare `frame`'s image with the reference's.
pub fn frame_error(
    frame: Option<i64>,
    image: &FrameImage,
    reference: &FrameImage,
) -> Result<FrameError, String> {
    let c = image::compare_frames(image, reference).map_err(|e| e.to_string())?;
    let pixels = u64::from(c.width) * u64::from(c.height);
    let ssim = if c.differing_pixels == 0 {
        1.0
    } else {
        ssim(image.samples(), reference.samples())?
    };
    Ok(FrameError {
        frame,
        pixels,
        differing_pixels: c.differing_pixels,
        differing_share: c.differing_pixels as f64 / pixels.max(1) as f64,
        max_channel_diff: c.max_channel_diff,
        mean_abs_error: c.mean_abs_error,
        psnr: c.psnr,
        ssim,
    })
}

/// SSIM of the colour channels of two frames of one size, at 8 bits.
pub fn ssim(a: &Samples, b: &Samples) -> Result<f64, String> {
    let (ra, rb) = (rgb8(a), rgb8(b));
    image_compare::rgb_similarity_structure(&image_compare::Algorithm::MSSIMSimple, &ra, &rb)
        .map(|s| s.score)
        .map_err(|e| format!("SSIM: {e}"))
}

/// The colour of every pixel as 8-bit RGB (gray repeated; alpha left out).
fn rgb8(s: &Samples) -> ::image::RgbImage {
    let max = u32::from(s.max_value());
    let to8 = |v: u16| ((u32::from(v) * 255 + max / 2) / max) as u8;
    let channels = s.layout().channels();
    let mut out = Vec::with_capacity(s.width() as usize * s.height() as usize * 3);
    for px in s.data().chunks_exact(channels) {
        match s.layout() {
            ColorLayout::Gray | ColorLayout::GrayAlpha => out.extend([to8(px[0]); 3]),
            ColorLayout::Rgb | ColorLayout::Rgba => out.extend(px[..3].iter().map(|&v| to8(v))),
        }
    }
    ::image::RgbImage::from_raw(s.width(), s.height(), out).expect("width x height x 3 samples")
}

/// What a contender's frames add up to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ErrorSummary {
    pub frames: usize,
    pub differing_pixels: u64,
    /// Differing pixels over all the pixels of all frames: the chart's error.
    pub differing_share: f64,
    pub frames_differing: usize,
    pub max_channel_diff: u32,
    /// Mean of the frames' mean absolute errors.
    pub mean_abs_error: f64,
    /// The lowest frame's PSNR; None when every frame is identical.
    pub worst_psnr: Option<f64>,
    pub worst_ssim: f64,
    pub mean_ssim: f64,
}

pub fn summarise(frames: &[FrameError]) -> ErrorSummary {
    let n = frames.len().max(1) as f64;
    let pixels: u64 = frames.iter().map(|f| f.pixels).sum();
    let differing_pixels = frames.iter().map(|f| f.differing_pixels).sum();
    ErrorSummary {
        frames: frames.len(),
        differing_pixels,
        differing_share: differing_pixels as f64 / pixels.max(1) as f64,
        frames_differing: frames.iter().filter(|f| f.differing_pixels > 0).count(),
        max_channel_diff: frames.iter().map(|f| f.max_channel_diff).max().unwrap_or(0),
        mean_abs_error: frames.iter().map(|f| f.mean_abs_error).sum::<f64>() / n,
        worst_psnr: frames.iter().filter_map(|f| f.psnr).reduce(f64::min),
        worst_ssim: frames.iter().map(|f| f.ssim).fold(1.0, f64::min),
        mean_ssim: if frames.is_empty() {
            1.0
        } else {
            frames.iter().map(|f| f.ssim).sum::<f64>() / n
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An 8-bit RGB PNG of `w` x `h`, a smooth gradient, decoded as pipov decodes frames.
    fn frame(w: u32, h: u32, change: impl Fn(u32, u32, &mut [u8; 3])) -> FrameImage {
        let mut img = ::image::RgbImage::new(w, h);
        for (x, y, p) in img.enumerate_pixels_mut() {
            let mut c = [
                (x * 7 % 256) as u8,
                (y * 5 % 256) as u8,
                ((x + y) % 256) as u8,
            ];
            change(x, y, &mut c);
            *p = ::image::Rgb(c);
        }
        let mut bytes = Vec::new();
        img.write_to(
            &mut std::io::Cursor::new(&mut bytes),
            ::image::ImageFormat::Png,
        )
        .unwrap();
        FrameImage::from_bytes(&bytes, std::path::Path::new("t.png")).unwrap()
    }

    #[test]
    fn identical_frames_have_no_error_and_infinite_psnr() {
        let a = frame(32, 24, |_, _, _| {});
        let e = frame_error(Some(3), &a, &a).unwrap();
        assert_eq!(e.differing_pixels, 0);
        assert_eq!(e.max_channel_diff, 0);
        assert_eq!(e.mean_abs_error, 0.0);
        assert_eq!(e.psnr, None);
        assert_eq!(e.ssim, 1.0);
        // The crate agrees that identical frames are fully similar.
        assert!((ssim(a.samples(), a.samples()).unwrap() - 1.0).abs() < 1e-12);
        let s = summarise(&[e]);
        assert_eq!(s.worst_psnr, None);
        assert_eq!(s.differing_share, 0.0);
    }

    #[test]
    fn one_pixel_off_by_ten_in_one_channel() {
        let a = frame(32, 24, |_, _, _| {});
        let b = frame(32, 24, |x, y, c| {
            if (x, y) == (5, 6) {
                c[1] += 10;
            }
        });
        let e = frame_error(Some(1), &b, &a).unwrap();
        assert_eq!(e.pixels, 32 * 24);
        assert_eq!(e.differing_pixels, 1);
        assert_eq!(e.differing_share, 1.0 / 768.0);
        assert_eq!(e.max_channel_diff, 10);
        let samples = 32.0 * 24.0 * 3.0;
        assert!((e.mean_abs_error - 10.0 / samples).abs() < 1e-12);
        let psnr = 10.0 * (255.0f64 * 255.0 / (100.0 / samples)).log10();
        assert!((e.psnr.unwrap() - psnr).abs() < 1e-9, "{e:?}");
        assert!(e.ssim < 1.0 && e.ssim > 0.9, "{e:?}");
        let s = summarise(&[e.clone(), frame_error(Some(2), &a, &a).unwrap()]);
        assert_eq!(s.differing_pixels, 1);
        assert_eq!(s.frames_differing, 1);
        assert_eq!(s.differing_share, 1.0 / 1536.0);
        assert_eq!(s.worst_psnr, e.psnr);
        assert_eq!(s.worst_ssim, e.ssim);
    }
}
