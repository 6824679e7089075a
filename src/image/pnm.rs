//! Binary Netpbm frames: PPM (P6) and PGM (P5), 8-bit or 16-bit (big-endian, maxval above 255).
//! The text header with POV-Ray's comment lines is kept byte for byte.
//!
//! POV-Ray 3.7 writes grayscale output (`Grayscale_Output=on`) as a P5 file whose header says
//! maxval 255 but whose raster has two bytes (big-endian) per sample: it picks the maxval before
//! it switches to 16-bit samples. A P5 file with maxval below 256 and exactly twice the raster
//! length is read that way, so the samples are the values POV-Ray wrote.

use super::samples::{ColorLayout, Samples};

#[derive(Debug, Clone)]
pub struct PnmContainer {
    /// Magic, comments, size, maxval and the one whitespace byte before the raster.
    pub head: Vec<u8>,
    pub trailer: Vec<u8>,
    pub magic: [u8; 2],
    pub max_value: u16,
    /// 2 for maxval above 255, and for POV-Ray's grayscale files (see the module docs).
    pub bytes_per_sample: usize,
}

pub fn is_pnm(bytes: &[u8]) -> bool {
    bytes.len() >= 3
        && bytes[0] == b'P'
        && matches!(bytes[1], b'5' | b'6')
        && bytes[2].is_ascii_whitespace()
}

pub fn decode(bytes: &[u8]) -> Result<(Samples, PnmContainer), String> {
    if !is_pnm(bytes) {
        return Err("not a binary PPM or PGM file".into());
    }
    let mut pos = 2;
    let mut numbers = [0u32; 3];
    for n in numbers.iter_mut() {
        // Skip whitespace and comments.
        loop {
            match bytes.get(pos) {
                Some(b) if b.is_ascii_whitespace() => pos += 1,
                Some(b'#') => {
                    while bytes.get(pos).is_some_and(|&b| b != b'\n' && b != b'\r') {
                        pos += 1;
                    }
                }
                Some(_) => break,
                None => return Err("truncated header".into()),
            }
        }
        let start = pos;
        while bytes.get(pos).is_some_and(u8::is_ascii_digit) {
            pos += 1;
        }
        *n = std::str::from_utf8(&bytes[start..pos])
            .ok()
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| format!("bad number in header at byte {start}"))?;
    }
    if !bytes.get(pos).is_some_and(u8::is_ascii_whitespace) {
        return Err("no whitespace after maxval".into());
    }
    pos += 1;
    let [width, height, maxval] = numbers;
    if maxval == 0 || maxval > 65535 {
        return Err(format!("bad maxval {maxval}"));
    }
    let layout = if bytes[1] == b'6' {
        ColorLayout::Rgb
    } else {
        ColorLayout::Gray
    };
    let count = width as usize * height as usize * layout.channels();
    let povray_gray = layout == ColorLayout::Gray && bytes.len() - pos == 2 * count;
    let wide = maxval > 255 || povray_gray;
    let len = count * if wide { 2 } else { 1 };
    let raster = bytes.get(pos..pos + len).ok_or("truncated raster")?;
    let data: Vec<u16> = if wide {
        raster
            .chunks_exact(2)
            .map(|p| u16::from_be_bytes([p[0], p[1]]))
            .collect()
    } else {
        raster.iter().map(|&b| u16::from(b)).collect()
    };
    let samples =
        Samples::new(width, height, layout, maxval as u16, data).ok_or("bad image size")?;
    let container = PnmContainer {
        head: bytes[..pos].to_vec(),
        trailer: bytes[pos + len..].to_vec(),
        magic: [bytes[0], bytes[1]],
        max_value: maxval as u16,
        bytes_per_sample: if wide { 2 } else { 1 },
    };
    Ok((samples, container))
}

pub fn encode(container: &PnmContainer, samples: &Samples) -> Result<Vec<u8>, String> {
    let layout = if container.magic[1] == b'6' {
        ColorLayout::Rgb
    } else {
        ColorLayout::Gray
    };
    if samples.layout() != layout || samples.max_value() != container.max_value {
        return Err(format!(
            "samples ({}) do not fit the {} header",
            samples.describe(),
            String::from_utf8_lossy(&container.magic)
        ));
    }
    let mut out = container.head.clone();
    for &s in samples.data() {
        if container.bytes_per_sample == 2 {
            out.extend_from_slice(&s.to_be_bytes());
        } else {
            out.push(s as u8);
        }
    }
    out.extend_from_slice(&container.trailer);
    Ok(out)
}

/// The header's comment lines, without POV-Ray's "# Render Date:" line, and its other tokens.
fn header_parts(head: &[u8]) -> (Vec<String>, Vec<String>) {
    let text = String::from_utf8_lossy(head);
    let mut comments = Vec::new();
    let mut tokens = Vec::new();
    for line in text.lines() {
        let (body, comment) = match line.find('#') {
            Some(i) => (&line[..i], Some(line[i..].trim_end())),
            None => (line, None),
        };
        tokens.extend(body.split_ascii_whitespace().map(str::to_string));
        if let Some(c) = comment
            && !c.starts_with("# Render Date:")
        {
            comments.push(c.to_string());
        }
    }
    (comments, tokens)
}

pub fn header_differences(a: &PnmContainer, b: &PnmContainer) -> Vec<String> {
    let mut diffs = Vec::new();
    if a.magic != b.magic {
        diffs.push(format!(
            "PNM type differs: {} against {}",
            String::from_utf8_lossy(&a.magic),
            String::from_utf8_lossy(&b.magic)
        ));
    }
    if a.bytes_per_sample != b.bytes_per_sample {
        diffs.push(format!(
            "PNM bytes per sample differ: {} against {}",
            a.bytes_per_sample, b.bytes_per_sample
        ));
    }
    if a.max_value != b.max_value {
        diffs.push(format!(
            "PNM maxval differs: {} against {}",
            a.max_value, b.max_value
        ));
    }
    let (ca, _) = header_parts(&a.head);
    let (cb, _) = header_parts(&b.head);
    for c in ca.iter().filter(|c| !cb.contains(c)) {
        diffs.push(format!("PNM comment only in the first file: {c}"));
    }
    for c in cb.iter().filter(|c| !ca.contains(c)) {
        diffs.push(format!("PNM comment only in the second file: {c}"));
    }
    if diffs.is_empty() && ca != cb {
        diffs.push("PNM comment order differs".into());
    }
    if a.trailer != b.trailer {
        diffs.push("PNM data after the raster differs".into());
    }
    diffs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sixteen_bit_ppm_round_trips_with_comments() {
        let mut file = b"P6\n# Software: x\n# Render Date: 1\n2 1\n65535\n".to_vec();
        file.extend_from_slice(&[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]);
        let (samples, container) = decode(&file).unwrap();
        assert_eq!(samples.max_value(), 65535);
        assert_eq!(samples.pixel(1, 0), &[0x0607, 0x0809, 0x0a0b]);
        assert_eq!(encode(&container, &samples).unwrap(), file);

        let other = String::from_utf8_lossy(&file[..container.head.len()])
            .replace("Render Date: 1", "Render Date: 2");
        let (_, c2) = decode(&[other.as_bytes(), &file[container.head.len()..]].concat()).unwrap();
        assert!(header_differences(&container, &c2).is_empty());
        let other = String::from_utf8_lossy(&file[..container.head.len()])
            .replace("Software: x", "Software: y");
        let (_, c3) = decode(&[other.as_bytes(), &file[container.head.len()..]].concat()).unwrap();
        assert_eq!(header_differences(&container, &c3).len(), 2);
    }

    #[test]
    fn povray_gray_pgm_has_two_bytes_per_sample_under_maxval_255() {
        let file = b"P5\n2 1\n255\n\x00\x93\x00\x9b".to_vec();
        let (samples, container) = decode(&file).unwrap();
        assert_eq!(samples.data(), &[0x93, 0x9b]);
        assert_eq!(samples.max_value(), 255);
        assert_eq!(encode(&container, &samples).unwrap(), file);
    }

    #[test]
    fn pgm_8_bit() {
        let file = b"P5 3 1 255\n\x01\x02\x03".to_vec();
        let (samples, container) = decode(&file).unwrap();
        assert_eq!(samples.layout(), ColorLayout::Gray);
        assert_eq!(samples.data(), &[1, 2, 3]);
        assert_eq!(encode(&container, &samples).unwrap(), file);
    }
}
