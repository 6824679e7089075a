//! PNG frames: the chunk list is kept as read and only the image data (IDAT) is re-encoded, so a
//! composited frame carries the IHDR, gAMA, sRGB, sBIT, oFFs, tIME and tEXt chunks of the partial
//! render it was built on, in their order.

use std::io::Write;

use flate2::Crc;
use flate2::write::ZlibEncoder;

use super::ImageError;
use super::samples::{ColorLayout, Samples};

const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

/// libpng splits its image data into IDAT chunks of this size; doing the same keeps the chunk
/// structure of a rewritten frame close to POV-Ray's.
const IDAT_CHUNK_SIZE: usize = 8192;

pub fn is_png(bytes: &[u8]) -> bool {
    bytes.starts_with(&SIGNATURE)
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Chunk {
    pub kind: [u8; 4],
    pub data: Vec<u8>,
}

impl Chunk {
    pub fn name(&self) -> String {
        String::from_utf8_lossy(&self.kind).into_owned()
    }

    fn is(&self, kind: &[u8; 4]) -> bool {
        &self.kind == kind
    }

    /// The keyword of a text chunk (tEXt, zTXt, iTXt), which tells chunks of one type apart.
    fn text_keyword(&self) -> Option<String> {
        if !(self.is(b"tEXt") || self.is(b"zTXt") || self.is(b"iTXt")) {
            return None;
        }
        let end = self.data.iter().position(|&b| b == 0)?;
        Some(String::from_utf8_lossy(&self.data[..end]).into_owned())
    }
}

/// Splits a PNG file into its chunks, checking the signature, lengths and CRCs.
pub fn parse_chunks(bytes: &[u8]) -> Result<Vec<Chunk>, String> {
    if !is_png(bytes) {
        return Err("no PNG signature".into());
    }
    let mut chunks = Vec::new();
    let mut pos = SIGNATURE.len();
    loop {
        let head = bytes
            .get(pos..pos + 8)
            .ok_or_else(|| format!("truncated chunk header at byte {pos}"))?;
        let len = u32::from_be_bytes([head[0], head[1], head[2], head[3]]) as usize;
        let kind = [head[4], head[5], head[6], head[7]];
        let data = bytes
            .get(pos + 8..pos + 8 + len)
            .ok_or_else(|| format!("truncated {} chunk at byte {pos}", chunk_name(&kind)))?;
        let crc = bytes
            .get(pos + 8 + len..pos + 12 + len)
            .ok_or_else(|| format!("truncated {} chunk CRC", chunk_name(&kind)))?;
        if u32::from_be_bytes([crc[0], crc[1], crc[2], crc[3]]) != chunk_crc(&kind, data) {
            return Err(format!(
                "bad CRC in {} chunk at byte {pos}",
                chunk_name(&kind)
            ));
        }
        chunks.push(Chunk {
            kind,
            data: data.to_vec(),
        });
        pos += 12 + len;
        if &kind == b"IEND" {
            return Ok(chunks);
        }
    }
}

fn chunk_name(kind: &[u8; 4]) -> String {
    String::from_utf8_lossy(kind).into_owned()
}

fn chunk_crc(kind: &[u8; 4], data: &[u8]) -> u32 {
    let mut crc = Crc::new();
    crc.update(kind);
    crc.update(data);
    crc.sum()
}

fn push_chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend_from_slice(&(data.len() as u32).to_be_bytes());
    out.extend_from_slice(kind);
    out.extend_from_slice(data);
    out.extend_from_slice(&chunk_crc(kind, data).to_be_bytes());
}

/// The IHDR fields that matter for comparison and rewriting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ihdr {
    pub width: u32,
    pub height: u32,
    pub bit_depth: u8,
    pub color_type: u8,
    pub compression: u8,
    pub filter: u8,
    pub interlace: u8,
}

impl Ihdr {
    fn parse(chunk: &Chunk) -> Result<Ihdr, String> {
        let d = &chunk.data;
        if !chunk.is(b"IHDR") || d.len() != 13 {
            return Err("the first chunk is not a valid IHDR".into());
        }
        Ok(Ihdr {
            width: u32::from_be_bytes([d[0], d[1], d[2], d[3]]),
            height: u32::from_be_bytes([d[4], d[5], d[6], d[7]]),
            bit_depth: d[8],
            color_type: d[9],
            compression: d[10],
            filter: d[11],
            interlace: d[12],
        })
    }

    /// The layout when the samples can be kept exactly as stored (8- or 16-bit, no palette).
    fn direct_layout(&self) -> Option<ColorLayout> {
        if self.bit_depth != 8 && self.bit_depth != 16 {
            return None;
        }
        match self.color_type {
            0 => Some(ColorLayout::Gray),
            2 => Some(ColorLayout::Rgb),
            4 => Some(ColorLayout::GrayAlpha),
            6 => Some(ColorLayout::Rgba),
            _ => None,
        }
    }
}

fn color_type_name(color_type: u8) -> String {
    match color_type {
        0 => "gray".into(),
        2 => "RGB".into(),
        3 => "palette".into(),
        4 => "gray+alpha".into(),
        6 => "RGBA".into(),
        n => format!("unknown ({n})"),
    }
}

/// What is needed to write a PNG frame again: every chunk but the image data, and where the image
/// data went.
#[derive(Debug, Clone)]
pub struct PngContainer {
    pub ihdr: Ihdr,
    /// All chunks except IDAT, in file order (IHDR first, IEND last).
    pub chunks: Vec<Chunk>,
    /// Index in `chunks` before which the IDAT chunks are written.
    pub idat_at: usize,
    /// False for palette, sub-byte, and interlaced images: their samples are decoded (expanded)
    /// for comparison only.
    pub compositable: bool,
    /// The file as read, for images that are not compositable (their samples never change).
    pub original: Option<Vec<u8>>,
}

/// Decodes a PNG file: the samples as stored and the container to rewrite it.
pub fn decode(bytes: &[u8]) -> Result<(Samples, PngContainer), String> {
    let all = parse_chunks(bytes)?;
    let ihdr = Ihdr::parse(all.first().ok_or("no chunks")?)?;
    let mut chunks = Vec::new();
    let mut idat_at = None;
    for chunk in all {
        if chunk.is(b"IDAT") {
            if idat_at.is_none() {
                idat_at = Some(chunks.len());
            }
        } else {
            chunks.push(chunk);
        }
    }
    let idat_at = idat_at.ok_or("no IDAT chunk")?;
    let direct = ihdr.direct_layout();
    let compositable = direct.is_some() && ihdr.interlace == 0;

    let mut decoder = ::png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(if direct.is_some() {
        ::png::Transformations::IDENTITY
    } else {
        ::png::Transformations::EXPAND
    });
    let mut reader = decoder.read_info().map_err(|e| e.to_string())?;
    let size = reader
        .output_buffer_size()
        .ok_or("image too large to decode")?;
    let mut buf = vec![0u8; size];
    let info = reader.next_frame(&mut buf).map_err(|e| e.to_string())?;
    buf.truncate(info.buffer_size());
    let layout = match info.color_type {
        ::png::ColorType::Grayscale => ColorLayout::Gray,
        ::png::ColorType::GrayscaleAlpha => ColorLayout::GrayAlpha,
        ::png::ColorType::Rgb => ColorLayout::Rgb,
        ::png::ColorType::Rgba => ColorLayout::Rgba,
        ::png::ColorType::Indexed => return Err("palette image was not expanded".into()),
    };
    let (max_value, data): (u16, Vec<u16>) = match info.bit_depth {
        ::png::BitDepth::Sixteen => (
            65535,
            buf.chunks_exact(2)
                .map(|p| u16::from_be_bytes([p[0], p[1]]))
                .collect(),
        ),
        ::png::BitDepth::Eight => (255, buf.iter().map(|&b| u16::from(b)).collect()),
        other => return Err(format!("unexpected decoded bit depth {other:?}")),
    };
    // Rows may be padded in the output buffer only for sub-byte depths, which were expanded.
    let samples = Samples::new(info.width, info.height, layout, max_value, data)
        .ok_or("decoded data does not match the image size")?;
    Ok((
        samples,
        PngContainer {
            ihdr,
            chunks,
            idat_at,
            compositable,
            original: (!compositable).then(|| bytes.to_vec()),
        },
    ))
}

/// Writes `samples` into the container: every kept chunk byte for byte, new IDAT chunks where the
/// old ones were.
pub fn encode(container: &PngContainer, samples: &Samples) -> Result<Vec<u8>, String> {
    if let Some(original) = &container.original {
        return Ok(original.clone());
    }
    let layout = container
        .ihdr
        .direct_layout()
        .filter(|_| container.compositable)
        .ok_or("palette, sub-byte and interlaced PNG files cannot be rewritten")?;
    let depth = if samples.max_value() == 255 { 8 } else { 16 };
    if layout != samples.layout()
        || depth != container.ihdr.bit_depth
        || (samples.max_value() != 255 && samples.max_value() != 65535)
        || (samples.width(), samples.height()) != (container.ihdr.width, container.ihdr.height)
    {
        return Err(format!(
            "samples ({} {}x{}) do not fit the PNG header",
            samples.describe(),
            samples.width(),
            samples.height()
        ));
    }
    let idat = compress_image_data(samples).map_err(|e| e.to_string())?;
    let mut out = Vec::with_capacity(idat.len() + 1024);
    out.extend_from_slice(&SIGNATURE);
    for (i, chunk) in container.chunks.iter().enumerate() {
        if i == container.idat_at {
            for part in idat.chunks(IDAT_CHUNK_SIZE) {
                push_chunk(&mut out, b"IDAT", part);
            }
        }
        push_chunk(&mut out, &chunk.kind, &chunk.data);
    }
    Ok(out)
}

/// Filters each row with the filter of least absolute sum (libpng's heuristic) and deflates.
fn compress_image_data(samples: &Samples) -> std::io::Result<Vec<u8>> {
    let bytes_per_sample = if samples.max_value() > 255 { 2 } else { 1 };
    let bpp = samples.layout().channels() * bytes_per_sample;
    let mut encoder = ZlibEncoder::new(Vec::new(), flate2::Compression::default());
    let mut prev = vec![0u8; samples.width() as usize * bpp];
    let mut cur = Vec::with_capacity(prev.len());
    let mut best = Vec::with_capacity(prev.len() + 1);
    let mut trial = Vec::with_capacity(prev.len() + 1);
    for y in 0..samples.height() {
        cur.clear();
        for &s in samples.row(y) {
            if bytes_per_sample == 2 {
                cur.extend_from_slice(&s.to_be_bytes());
            } else {
                cur.push(s as u8);
            }
        }
        let mut best_score = u64::MAX;
        for filter in 0..5u8 {
            apply_filter(filter, &cur, &prev, bpp, &mut trial);
            let score: u64 = trial[1..]
                .iter()
                .map(|&b| u64::from((b as i8).unsigned_abs()))
                .sum();
            if score < best_score {
                best_score = score;
                std::mem::swap(&mut best, &mut trial);
            }
        }
        encoder.write_all(&best)?;
        std::mem::swap(&mut prev, &mut cur);
    }
    encoder.finish()
}

fn apply_filter(filter: u8, cur: &[u8], prev: &[u8], bpp: usize, out: &mut Vec<u8>) {
    out.clear();
    out.push(filter);
    for i in 0..cur.len() {
        let a = if i >= bpp { cur[i - bpp] } else { 0 };
        let b = prev[i];
        let c = if i >= bpp { prev[i - bpp] } else { 0 };
        let predicted = match filter {
            0 => 0,
            1 => a,
            2 => b,
            3 => ((u16::from(a) + u16::from(b)) / 2) as u8,
            _ => paeth(a, b, c),
        };
        out.push(cur[i].wrapping_sub(predicted));
    }
}

fn paeth(a: u8, b: u8, c: u8) -> u8 {
    let p = i16::from(a) + i16::from(b) - i16::from(c);
    let (pa, pb, pc) = (
        (p - i16::from(a)).abs(),
        (p - i16::from(b)).abs(),
        (p - i16::from(c)).abs(),
    );
    if pa <= pb && pa <= pc {
        a
    } else if pb <= pc {
        b
    } else {
        c
    }
}

/// A chunk's identity for comparison: its type, plus the keyword for text chunks, plus an
/// occurrence number when one identity repeats.
fn keyed(chunks: &[Chunk]) -> Vec<(String, &Chunk)> {
    let mut out: Vec<(String, &Chunk)> = Vec::new();
    for chunk in chunks {
        let base = match chunk.text_keyword() {
            Some(k) => format!("{}({k})", chunk.name()),
            None => chunk.name(),
        };
        let seen = out
            .iter()
            .filter(|(k, _)| k == &base || k.starts_with(&format!("{base}#")))
            .count();
        let key = if seen == 0 {
            base
        } else {
            format!("{base}#{}", seen + 1)
        };
        out.push((key, chunk));
    }
    out
}

/// True when two same-keyed chunks differ in more than what always differs between two renders:
/// tIME, and the "Render Date:" line of the tEXt Comment.
fn chunks_differ(a: &Chunk, b: &Chunk) -> bool {
    if a.is(b"tIME") {
        return false;
    }
    if a.is(b"tEXt") && a.text_keyword().as_deref() == Some("Comment") {
        return without_render_date(&a.data) != without_render_date(&b.data);
    }
    a.data != b.data
}

/// Drops every line that starts with "Render Date:".
pub fn without_render_date(text: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(text.len());
    for line in text.split_inclusive(|&b| b == b'\n') {
        // In a tEXt chunk the first line starts after the keyword's NUL.
        let body = match line.iter().position(|&b| b == 0) {
            Some(nul) => {
                out.extend_from_slice(&line[..=nul]);
                &line[nul + 1..]
            }
            None => line,
        };
        if !body.starts_with(b"Render Date:") {
            out.extend_from_slice(body);
        }
    }
    out
}

/// Container differences between two PNG files: IHDR fields other than the size, kept chunks
/// present in one only or with other contents, and chunk order.
pub fn header_differences(a: &PngContainer, b: &PngContainer) -> Vec<String> {
    let mut diffs = Vec::new();
    let (ha, hb) = (a.ihdr, b.ihdr);
    if ha.bit_depth != hb.bit_depth {
        diffs.push(format!(
            "IHDR bit depth differs: {} against {}",
            ha.bit_depth, hb.bit_depth
        ));
    }
    if ha.color_type != hb.color_type {
        diffs.push(format!(
            "IHDR colour type differs: {} against {}",
            color_type_name(ha.color_type),
            color_type_name(hb.color_type)
        ));
    }
    if ha.compression != hb.compression || ha.filter != hb.filter {
        diffs.push("IHDR compression or filter method differs".into());
    }
    if ha.interlace != hb.interlace {
        diffs.push(format!(
            "IHDR interlace method differs: {} against {}",
            ha.interlace, hb.interlace
        ));
    }

    let skip = |c: &Chunk| c.is(b"IHDR") || c.is(b"IEND");
    let ka: Vec<_> = keyed(&a.chunks)
        .into_iter()
        .filter(|(_, c)| !skip(c))
        .collect();
    let kb: Vec<_> = keyed(&b.chunks)
        .into_iter()
        .filter(|(_, c)| !skip(c))
        .collect();
    let ignored = |c: &Chunk| c.is(b"tIME");
    for (key, chunk) in &ka {
        match kb.iter().find(|(k, _)| k == key) {
            None if !ignored(chunk) => diffs.push(format!("chunk {key} only in the first file")),
            Some((_, other)) if chunks_differ(chunk, other) => {
                diffs.push(format!("chunk {key} differs"))
            }
            _ => {}
        }
    }
    for (key, chunk) in &kb {
        if !ignored(chunk) && !ka.iter().any(|(k, _)| k == key) {
            diffs.push(format!("chunk {key} only in the second file"));
        }
    }

    // Order of the chunks both files have, with the image data as one entry.
    let sequence = |c: &PngContainer| -> Vec<String> {
        let mut seq: Vec<String> = keyed(&c.chunks).into_iter().map(|(k, _)| k).collect();
        seq.insert(c.idat_at, "IDAT".into());
        seq
    };
    let (sa, sb) = (sequence(a), sequence(b));
    let order = |this: &[String], other: &[String]| -> Vec<String> {
        this.iter().filter(|k| other.contains(k)).cloned().collect()
    };
    let (oa, ob) = (order(&sa, &sb), order(&sb, &sa));
    if oa != ob {
        diffs.push(format!(
            "chunk order differs: {} against {}",
            oa.join(" "),
            ob.join(" ")
        ));
    }
    diffs
}

/// The chunk types of a PNG file in order, consecutive IDAT chunks shown once.
pub fn chunk_types(bytes: &[u8]) -> Result<Vec<String>, String> {
    let mut types: Vec<String> = Vec::new();
    for chunk in parse_chunks(bytes)? {
        if !(chunk.is(b"IDAT") && types.last().is_some_and(|t| t == "IDAT")) {
            types.push(chunk.name());
        }
    }
    Ok(types)
}

/// The chunk types of a PNG file in order, consecutive IDAT chunks shown once.
pub fn png_chunk_types(path: &std::path::Path) -> Result<Vec<String>, ImageError> {
    let bytes = std::fs::read(path).map_err(|source| ImageError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    chunk_types(&bytes).map_err(|why| ImageError::Invalid {
        path: path.to_path_buf(),
        format: "PNG".into(),
        why,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A PNG file in POV-Ray's chunk layout, made with the png crate's low-level chunk writer.
    fn povray_like_png(depth: ::png::BitDepth, color: ::png::ColorType, pixels: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = ::png::Encoder::new(&mut out, 4, 3);
            enc.set_depth(depth);
            enc.set_color(color);
            let mut w = enc.write_header().unwrap();
            w.write_chunk(::png::chunk::ChunkType(*b"gAMA"), &[0, 0, 0xb1, 0x8f])
                .unwrap();
            w.write_chunk(
                ::png::chunk::ChunkType(*b"tIME"),
                &[7, 234, 12, 12, 20, 9, 42],
            )
            .unwrap();
            w.write_chunk(
                ::png::chunk::ChunkType(*b"tEXt"),
                b"Comment\0Render Date: 2026-12-12 20:09:42Z\nPlatform: x86_64",
            )
            .unwrap();
            w.write_image_data(pixels).unwrap();
        }
        out
    }

    fn replace_chunk(bytes: &[u8], kind: &[u8; 4], data: Option<&[u8]>) -> Vec<u8> {
        let mut out = SIGNATURE.to_vec();
        for c in parse_chunks(bytes).unwrap() {
            if &c.kind == kind {
                if let Some(d) = data {
                    push_chunk(&mut out, kind, d);
                }
            } else {
                push_chunk(&mut out, &c.kind, &c.data);
            }
        }
        out
    }

    #[test]
    fn rewrite_keeps_chunks_and_samples_8_and_16_bit() {
        let rgb8: Vec<u8> = (0..36).map(|i| (i * 7) as u8).collect();
        let rgba16: Vec<u8> = (0..96).map(|i| (i * 13) as u8).collect();
        for (depth, color, pixels) in [
            (::png::BitDepth::Eight, ::png::ColorType::Rgb, &rgb8),
            (::png::BitDepth::Sixteen, ::png::ColorType::Rgba, &rgba16),
        ] {
            let file = povray_like_png(depth, color, pixels);
            let (samples, container) = decode(&file).unwrap();
            let again = encode(&container, &samples).unwrap();
            assert_eq!(chunk_types(&again).unwrap(), chunk_types(&file).unwrap());
            let (samples2, container2) = decode(&again).unwrap();
            assert_eq!(samples, samples2);
            assert_eq!(container.chunks, container2.chunks);
            assert!(header_differences(&container, &container2).is_empty());
        }
    }

    #[test]
    fn decoded_16_bit_samples_are_big_endian_values() {
        let pixels: Vec<u8> = (0..72).map(|i| i as u8).collect();
        let file = povray_like_png(::png::BitDepth::Sixteen, ::png::ColorType::Rgb, &pixels);
        let (samples, _) = decode(&file).unwrap();
        assert_eq!(samples.max_value(), 65535);
        assert_eq!(&samples.data()[..2], &[0x0001, 0x0203]);
    }

    #[test]
    fn time_and_render_date_are_ignored_but_other_changes_are_not() {
        let pixels = vec![9u8; 36];
        let file = povray_like_png(::png::BitDepth::Eight, ::png::ColorType::Rgb, &pixels);
        let (_, base) = decode(&file).unwrap();
        let diff = |other: Vec<u8>| header_differences(&base, &decode(&other).unwrap().1);

        let later = replace_chunk(&file, b"tIME", Some(&[7, 234, 12, 12, 21, 0, 0]));
        assert!(diff(later).is_empty());
        let other_date = replace_chunk(
            &file,
            b"tEXt",
            Some(b"Comment\0Render Date: 2027-01-01 00:00:00Z\nPlatform: x86_64"),
        );
        assert!(diff(other_date).is_empty());

        let other_platform = replace_chunk(
            &file,
            b"tEXt",
            Some(b"Comment\0Render Date: 2026-12-12 20:09:42Z\nPlatform: arm64"),
        );
        assert_eq!(diff(other_platform), vec!["chunk tEXt(Comment) differs"]);
        let no_gamma = replace_chunk(&file, b"gAMA", None);
        assert_eq!(diff(no_gamma), vec!["chunk gAMA only in the first file"]);
    }

    #[test]
    fn palette_images_are_expanded_and_kept_as_read() {
        let mut file = Vec::new();
        {
            let mut enc = ::png::Encoder::new(&mut file, 2, 1);
            enc.set_color(::png::ColorType::Indexed);
            enc.set_palette(vec![1, 2, 3, 4, 5, 6]);
            let mut w = enc.write_header().unwrap();
            w.write_image_data(&[1, 0]).unwrap();
        }
        let (samples, container) = decode(&file).unwrap();
        assert!(!container.compositable);
        assert_eq!(samples.data(), &[4, 5, 6, 1, 2, 3]);
        assert_eq!(encode(&container, &samples).unwrap(), file);
    }

    #[test]
    fn render_date_line_is_removed_from_comment() {
        assert_eq!(
            without_render_date(b"Comment\0Render Date: x\nPlatform: y\n"),
            b"Comment\0Platform: y\n".to_vec()
        );
    }
}
