//! Windows bitmap frames, uncompressed 24- and 32-bit (POV-Ray writes BGR, or BGRA with `+UA`,
//! bottom-up): the headers before the pixel array and anything after it are kept byte for byte.
//! Other bitmap kinds (palette, bit fields, RLE) are left to the generic decoder.

use super::samples::{ColorLayout, Samples};

#[derive(Debug, Clone)]
pub struct BmpContainer {
    /// File header, info header and anything up to the pixel array.
    pub head: Vec<u8>,
    pub trailer: Vec<u8>,
    pub bytes_per_pixel: usize,
    pub top_down: bool,
}

pub fn is_bmp(bytes: &[u8]) -> bool {
    bytes.len() >= 26 && bytes.starts_with(b"BM")
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn row_stride(width: usize, bpp: usize) -> usize {
    (width * bpp).div_ceil(4) * 4
}

pub fn decode(bytes: &[u8]) -> Result<(Samples, BmpContainer), String> {
    if bytes.len() < 54 {
        return Err("shorter than a bitmap header".into());
    }
    let offset = u32_at(bytes, 10) as usize;
    let info_len = u32_at(bytes, 14);
    if !matches!(info_len, 40 | 52 | 56 | 108 | 124) {
        return Err(format!("info header of {info_len} bytes is not supported"));
    }
    let width = u32_at(bytes, 18) as i32;
    let height = u32_at(bytes, 22) as i32;
    let bits = u16::from_le_bytes([bytes[28], bytes[29]]);
    let compression = u32_at(bytes, 30);
    let layout = match (bits, compression) {
        (24, 0) => ColorLayout::Rgb,
        (32, 0) => ColorLayout::Rgba,
        _ => {
            return Err(format!(
                "{bits}-bit bitmaps with compression {compression} are not supported"
            ));
        }
    };
    if width <= 0 || height == 0 {
        return Err(format!("bad size {width}x{height}"));
    }
    let (w, h) = (width as usize, height.unsigned_abs() as usize);
    let bpp = usize::from(bits / 8);
    let stride = row_stride(w, bpp);
    let end = offset + stride * h;
    let pixels = bytes.get(offset..end).ok_or("truncated pixel array")?;
    let container = BmpContainer {
        head: bytes[..offset].to_vec(),
        trailer: bytes[end..].to_vec(),
        bytes_per_pixel: bpp,
        top_down: height < 0,
    };
    let c = layout.channels();
    let mut data = vec![0u16; w * h * c];
    for (file_row, row) in pixels.chunks_exact(stride).enumerate() {
        let y = if container.top_down {
            file_row
        } else {
            h - 1 - file_row
        };
        for (x, px) in row[..w * bpp].chunks_exact(bpp).enumerate() {
            let dst = &mut data[(y * w + x) * c..][..c];
            dst[0] = u16::from(px[2]);
            dst[1] = u16::from(px[1]);
            dst[2] = u16::from(px[0]);
            if c == 4 {
                dst[3] = u16::from(px[3]);
            }
        }
    }
    let samples = Samples::new(w as u32, h as u32, layout, 255, data).ok_or("bad image size")?;
    Ok((samples, container))
}

pub fn encode(container: &BmpContainer, samples: &Samples) -> Result<Vec<u8>, String> {
    let head = &container.head;
    let width = u32_at(head, 18) as usize;
    let height = (u32_at(head, 22) as i32).unsigned_abs() as usize;
    let bpp = container.bytes_per_pixel;
    let layout = if bpp == 4 {
        ColorLayout::Rgba
    } else {
        ColorLayout::Rgb
    };
    if (width, height) != (samples.width() as usize, samples.height() as usize)
        || samples.layout() != layout
        || samples.max_value() != 255
    {
        return Err(format!(
            "samples ({} {}x{}) do not fit the bitmap header",
            samples.describe(),
            samples.width(),
            samples.height()
        ));
    }
    let stride = row_stride(width, bpp);
    let mut out = Vec::with_capacity(head.len() + stride * height + container.trailer.len());
    out.extend_from_slice(head);
    for file_row in 0..height {
        let y = if container.top_down {
            file_row
        } else {
            height - 1 - file_row
        };
        let row_start = out.len();
        for s in samples.row(y as u32).chunks_exact(layout.channels()) {
            out.extend_from_slice(&[s[2] as u8, s[1] as u8, s[0] as u8]);
            if bpp == 4 {
                out.push(s[3] as u8);
            }
        }
        out.resize(row_start + stride, 0);
    }
    out.extend_from_slice(&container.trailer);
    Ok(out)
}

/// Header differences: every header byte is deterministic in POV-Ray's bitmaps, so any change in
/// the named fields (or elsewhere before the pixels) counts.
pub fn header_differences(a: &BmpContainer, b: &BmpContainer) -> Vec<String> {
    let fields: &[(usize, usize, &str)] = &[
        (2, 4, "file size"),
        (10, 4, "pixel data offset"),
        (14, 4, "info header size"),
        (26, 2, "planes"),
        (28, 2, "bits per pixel"),
        (30, 4, "compression"),
        (34, 4, "image size"),
        (38, 8, "resolution"),
        (46, 8, "palette size"),
    ];
    let mut diffs = Vec::new();
    if a.head.len() != b.head.len() {
        diffs.push(format!(
            "BMP headers differ in length: {} against {} bytes",
            a.head.len(),
            b.head.len()
        ));
        return diffs;
    }
    for &(at, len, name) in fields {
        if a.head[at..at + len] != b.head[at..at + len] {
            diffs.push(format!("BMP {name} differs"));
        }
    }
    if diffs.is_empty() && (a.head != b.head) {
        diffs.push("BMP header bytes differ".into());
    }
    if a.trailer != b.trailer {
        diffs.push("BMP data after the pixel array differs".into());
    }
    diffs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bmp_file(bits: u16, width: i32, height: i32, pixels: &[u8]) -> Vec<u8> {
        let mut f = vec![0u8; 54];
        f[0..2].copy_from_slice(b"BM");
        f[2..6].copy_from_slice(&((54 + pixels.len()) as u32).to_le_bytes());
        f[10..14].copy_from_slice(&54u32.to_le_bytes());
        f[14..18].copy_from_slice(&40u32.to_le_bytes());
        f[18..22].copy_from_slice(&width.to_le_bytes());
        f[22..26].copy_from_slice(&height.to_le_bytes());
        f[26..28].copy_from_slice(&1u16.to_le_bytes());
        f[28..30].copy_from_slice(&bits.to_le_bytes());
        f.extend_from_slice(pixels);
        f
    }

    #[test]
    fn bottom_up_padded_rows_round_trip() {
        // 1x2, 24-bit: each row is 3 bytes plus 1 of padding; the first stored row is the bottom.
        let file = bmp_file(24, 1, 2, &[1, 2, 3, 0, 4, 5, 6, 0]);
        let (samples, container) = decode(&file).unwrap();
        assert_eq!(samples.pixel(0, 1), &[3, 2, 1]);
        assert_eq!(samples.pixel(0, 0), &[6, 5, 4]);
        assert_eq!(encode(&container, &samples).unwrap(), file);
    }

    #[test]
    fn top_down_32_bit_keeps_alpha() {
        let file = bmp_file(32, 2, -1, &[1, 2, 3, 4, 5, 6, 7, 8]);
        let (samples, container) = decode(&file).unwrap();
        assert_eq!(samples.layout(), ColorLayout::Rgba);
        assert_eq!(samples.pixel(1, 0), &[7, 6, 5, 8]);
        assert_eq!(encode(&container, &samples).unwrap(), file);
    }
}
