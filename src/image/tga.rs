//! Targa frames, uncompressed (type 2/3) and run-length encoded (type 10/11): the header, image ID,
//! extension area and footer are kept byte for byte, the pixel data is rewritten. RLE data is
//! packed row by row with the packet choices of POV-Ray 3.7's Targa writer, so a rewritten frame is
//! normally byte-identical to what POV-Ray would have written (see `rle_row` for the one case where
//! it is not, and why).

use super::samples::{ColorLayout, Samples};

const HEADER_LEN: usize = 18;
const FOOTER_LEN: usize = 26;
const SIGNATURE: &[u8; 18] = b"TRUEVISION-XFILE.\0";
const EXTENSION_LEN: usize = 495;

/// Fields of the TGA 2.0 extension area: offset, length, name.
const EXTENSION_FIELDS: &[(usize, usize, &str)] = &[
    (0, 2, "extension size"),
    (2, 41, "author name"),
    (43, 324, "author comments"),
    (367, 12, "date"),
    (379, 41, "job name"),
    (420, 6, "job time"),
    (426, 41, "software id"),
    (467, 3, "software version"),
    (470, 4, "key colour"),
    (474, 4, "pixel aspect ratio"),
    (478, 4, "gamma"),
    (482, 4, "colour correction offset"),
    (486, 4, "postage stamp offset"),
    (490, 4, "scan line offset"),
    (494, 1, "attributes type"),
];

/// Extension fields that hold the render's own date and time, which always differ.
const VOLATILE_EXTENSION_FIELDS: &[&str] = &["date", "job time"];

/// Extension fields that are absolute file offsets, moved when the pixel data changes length.
const OFFSET_EXTENSION_FIELDS: &[usize] = &[482, 486, 490];

/// Recognises a Targa header the decoder below handles; other Targa kinds (colour-mapped,
/// 15/16-bit) are left to the generic decoder.
pub fn looks_like_tga(bytes: &[u8]) -> bool {
    if bytes.len() < HEADER_LEN {
        return false;
    }
    let footer = bytes.len() >= FOOTER_LEN && bytes.ends_with(SIGNATURE);
    let (cmap, kind, bpp) = (bytes[1], bytes[2], bytes[16]);
    let plausible = cmap <= 1
        && matches!(kind, 1 | 2 | 3 | 9 | 10 | 11)
        && matches!(bpp, 8 | 15 | 16 | 24 | 32);
    plausible && (footer || u16::from_le_bytes([bytes[12], bytes[13]]) > 0)
}

#[derive(Debug, Clone)]
pub struct TgaContainer {
    /// The 18-byte header, image ID and colour map: everything before the pixel data.
    pub head: Vec<u8>,
    /// Everything after the pixel data (extension area, developer area, footer).
    pub trailer: Vec<u8>,
    /// The length of the pixel data as read, to move absolute offsets in the trailer.
    pub pixel_len: usize,
    pub rle: bool,
    pub bytes_per_pixel: usize,
    pub top_down: bool,
    pub right_to_left: bool,
}

impl TgaContainer {
    /// The extension area, when the footer points to one inside the trailer.
    fn extension(&self) -> Option<&[u8]> {
        let footer = self.footer()?;
        let offset = u32::from_le_bytes([footer[0], footer[1], footer[2], footer[3]]) as usize;
        let start = offset.checked_sub(self.head.len() + self.pixel_len)?;
        self.trailer.get(start..start + EXTENSION_LEN)
    }

    fn footer(&self) -> Option<&[u8]> {
        (self.trailer.len() >= FOOTER_LEN && self.trailer.ends_with(SIGNATURE))
            .then(|| &self.trailer[self.trailer.len() - FOOTER_LEN..])
    }
}

/// Decodes an uncompressed or RLE true-colour or grayscale Targa file.
pub fn decode(bytes: &[u8]) -> Result<(Samples, TgaContainer), String> {
    if bytes.len() < HEADER_LEN {
        return Err("shorter than a Targa header".into());
    }
    let id_len = bytes[0] as usize;
    let (cmap_type, kind) = (bytes[1], bytes[2]);
    let cmap_len = u16::from_le_bytes([bytes[5], bytes[6]]) as usize;
    let cmap_entry_bits = bytes[7] as usize;
    let width = u32::from(u16::from_le_bytes([bytes[12], bytes[13]]));
    let height = u32::from(u16::from_le_bytes([bytes[14], bytes[15]]));
    let bpp = bytes[16];
    let descriptor = bytes[17];
    let layout = match (cmap_type, kind, bpp) {
        (0, 2 | 10, 24) => ColorLayout::Rgb,
        (0, 2 | 10, 32) => ColorLayout::Rgba,
        (0, 3 | 11, 8) => ColorLayout::Gray,
        _ => {
            return Err(format!(
                "Targa type {kind} with {bpp} bits per pixel and colour map type {cmap_type} is \
                 not supported"
            ));
        }
    };
    let rle = kind >= 9;
    let bytes_per_pixel = bpp as usize / 8;
    let start = HEADER_LEN + id_len + cmap_len * cmap_entry_bits.div_ceil(8);
    let count = width as usize * height as usize;
    let (stored, end) = if rle {
        decode_rle(bytes, start, count, bytes_per_pixel)?
    } else {
        let end = start + count * bytes_per_pixel;
        let data = bytes.get(start..end).ok_or("truncated pixel data")?;
        (data.to_vec(), end)
    };
    let container = TgaContainer {
        head: bytes[..start].to_vec(),
        trailer: bytes[end..].to_vec(),
        pixel_len: end - start,
        rle,
        bytes_per_pixel,
        top_down: descriptor & 0x20 != 0,
        right_to_left: descriptor & 0x10 != 0,
    };
    let channels = layout.channels();
    let mut data = vec![0u16; count * channels];
    for (i, px) in stored.chunks_exact(bytes_per_pixel).enumerate() {
        let (x, y) = container.position(i, width, height);
        let dst = &mut data[(y * width as usize + x) * channels..][..channels];
        match layout {
            ColorLayout::Gray => dst[0] = u16::from(px[0]),
            _ => {
                dst[0] = u16::from(px[2]);
                dst[1] = u16::from(px[1]);
                dst[2] = u16::from(px[0]);
                if channels == 4 {
                    dst[3] = u16::from(px[3]);
                }
            }
        }
    }
    let samples = Samples::new(width, height, layout, 255, data).ok_or("bad image size")?;
    Ok((samples, container))
}

impl TgaContainer {
    /// The pixel position of the `i`-th pixel in file order.
    fn position(&self, i: usize, width: u32, height: u32) -> (usize, usize) {
        let (w, h) = (width as usize, height as usize);
        let (row, col) = (i / w, i % w);
        let y = if self.top_down { row } else { h - 1 - row };
        let x = if self.right_to_left { w - 1 - col } else { col };
        (x, y)
    }
}

fn decode_rle(
    bytes: &[u8],
    start: usize,
    count: usize,
    bpp: usize,
) -> Result<(Vec<u8>, usize), String> {
    let mut out = Vec::with_capacity(count * bpp);
    let mut pos = start;
    while out.len() < count * bpp {
        let head = *bytes.get(pos).ok_or("truncated RLE data")?;
        pos += 1;
        let n = (head & 0x7f) as usize + 1;
        if head & 0x80 != 0 {
            let px = bytes.get(pos..pos + bpp).ok_or("truncated RLE packet")?;
            for _ in 0..n {
                out.extend_from_slice(px);
            }
            pos += bpp;
        } else {
            let px = bytes
                .get(pos..pos + n * bpp)
                .ok_or("truncated raw packet")?;
            out.extend_from_slice(px);
            pos += n * bpp;
        }
    }
    if out.len() != count * bpp {
        return Err("an RLE packet runs past the last pixel".into());
    }
    Ok((out, pos))
}

/// Writes `samples` into the container.
pub fn encode(container: &TgaContainer, samples: &Samples) -> Result<Vec<u8>, String> {
    let head = &container.head;
    let width = u32::from(u16::from_le_bytes([head[12], head[13]]));
    let height = u32::from(u16::from_le_bytes([head[14], head[15]]));
    let expected = match container.bytes_per_pixel {
        1 => ColorLayout::Gray,
        3 => ColorLayout::Rgb,
        _ => ColorLayout::Rgba,
    };
    if (width, height) != (samples.width(), samples.height())
        || samples.layout() != expected
        || samples.max_value() != 255
    {
        return Err(format!(
            "samples ({} {}x{}) do not fit the Targa header",
            samples.describe(),
            samples.width(),
            samples.height()
        ));
    }
    let (w, h) = (width as usize, height as usize);
    let bpp = container.bytes_per_pixel;
    let mut stored = vec![0u8; w * h * bpp];
    for i in 0..w * h {
        let (x, y) = container.position(i, width, height);
        let s = samples.pixel(x as u32, y as u32);
        let dst = &mut stored[i * bpp..][..bpp];
        match bpp {
            1 => dst[0] = s[0] as u8,
            _ => {
                dst[0] = s[2] as u8;
                dst[1] = s[1] as u8;
                dst[2] = s[0] as u8;
                if bpp == 4 {
                    dst[3] = s[3] as u8;
                }
            }
        }
    }
    let pixels = if container.rle {
        let mut out = Vec::with_capacity(stored.len());
        for row in stored.chunks_exact(w * bpp) {
            rle_row(row, bpp, &mut out);
        }
        out
    } else {
        stored
    };

    let mut out = Vec::with_capacity(head.len() + pixels.len() + container.trailer.len());
    out.extend_from_slice(head);
    out.extend_from_slice(&pixels);
    out.extend_from_slice(&shifted_trailer(container, pixels.len()));
    Ok(out)
}

/// The trailer with every absolute offset that points past the pixel data moved by the change in
/// pixel data length (RLE data of new samples has a new length).
fn shifted_trailer(container: &TgaContainer, new_pixel_len: usize) -> Vec<u8> {
    let mut trailer = container.trailer.clone();
    let old_end = container.head.len() + container.pixel_len;
    let delta = new_pixel_len as i64 - container.pixel_len as i64;
    if delta == 0 || container.footer().is_none() {
        return trailer;
    }
    let shift = |buf: &mut [u8], at: usize| {
        let old = u32::from_le_bytes([buf[at], buf[at + 1], buf[at + 2], buf[at + 3]]) as usize;
        if old >= old_end {
            let new = (old as i64 + delta) as u32;
            buf[at..at + 4].copy_from_slice(&new.to_le_bytes());
        }
    };
    if container.extension().is_some() {
        let footer = &trailer[trailer.len() - FOOTER_LEN..];
        let ext = u32::from_le_bytes([footer[0], footer[1], footer[2], footer[3]]) as usize;
        let ext_start = ext - old_end;
        for &field in OFFSET_EXTENSION_FIELDS {
            shift(&mut trailer, ext_start + field);
        }
    }
    let footer_at = trailer.len() - FOOTER_LEN;
    shift(&mut trailer, footer_at);
    shift(&mut trailer, footer_at + 4);
    trailer
}

/// Run-length encodes one row the way POV-Ray 3.7's `Targa::Write` does: packets never cross a
/// row, a run starts at two equal pixels (or at a lone last pixel), a raw packet ends where a run
/// of two begins, and no packet is longer than 128 pixels.
///
/// POV-Ray keeps comparing against the last pixel of a packet that stopped at 128 pixels instead
/// of the first pixel of the next packet; when that pixel differs, POV-Ray can write a run of the
/// wrong colour. Here the next packet starts from its own first pixel, so the decoded samples are
/// always the samples given; the bytes can differ from POV-Ray's only after a 128-pixel packet.
pub fn rle_row(row: &[u8], bpp: usize, out: &mut Vec<u8>) {
    let px = |i: usize| &row[i * bpp..(i + 1) * bpp];
    let len = row.len() / bpp;
    let mut start = 0;
    while start < len {
        // A lone last pixel is written as a run of one, as POV-Ray does.
        if start + 1 == len || px(start) == px(start + 1) {
            let mut count = 1;
            while count < 128 && start + count < len && px(start + count) == px(start) {
                count += 1;
            }
            out.push(0x80 | (count - 1) as u8);
            out.extend_from_slice(px(start));
            start += count;
        } else {
            // Grow while each pixel differs from the one before; a pixel equal to its successor
            // starts the next run instead, unless the packet is already full.
            let mut count = 1;
            while count < 128 && start + count < len && px(start + count) != px(start + count - 1) {
                count += 1;
            }
            if count < 128 && start + count < len {
                count -= 1;
            }
            out.push((count - 1) as u8);
            out.extend_from_slice(&row[start * bpp..(start + count) * bpp]);
            start += count;
        }
    }
}

/// Header differences between two Targa files: header fields, image ID, extension fields other
/// than the render date and time, and whether there is an extension area.
pub fn header_differences(a: &TgaContainer, b: &TgaContainer) -> Vec<String> {
    let mut diffs = Vec::new();
    let fields: &[(usize, usize, &str)] = &[
        (1, 1, "colour map type"),
        (2, 1, "image type"),
        (3, 5, "colour map specification"),
        (8, 4, "origin"),
        (16, 1, "pixel depth"),
        (17, 1, "image descriptor"),
    ];
    for &(at, len, name) in fields {
        if a.head[at..at + len] != b.head[at..at + len] {
            diffs.push(format!(
                "TGA {name} differs: {:?} against {:?}",
                &a.head[at..at + len],
                &b.head[at..at + len]
            ));
        }
    }
    if a.head[HEADER_LEN..] != b.head[HEADER_LEN..] {
        diffs.push("TGA image ID or colour map differs".into());
    }
    match (a.extension(), b.extension()) {
        (Some(ea), Some(eb)) => {
            for &(at, len, name) in EXTENSION_FIELDS {
                if !VOLATILE_EXTENSION_FIELDS.contains(&name)
                    && ea[at..at + len] != eb[at..at + len]
                {
                    diffs.push(format!("TGA extension {name} differs"));
                }
            }
        }
        (None, None) => {}
        (Some(_), None) => diffs.push("TGA extension area only in the first file".into()),
        (None, Some(_)) => diffs.push("TGA extension area only in the second file".into()),
    }
    if a.footer().is_some() != b.footer().is_some() {
        diffs.push("TGA 2.0 footer in only one file".into());
    }
    diffs
}

#[cfg(test)]
mod tests {
    use super::*;

    /// POV-Ray 3.7's packing loop (`Targa::Write`), transcribed for pixels given as one byte each,
    /// for rows where no packet reaches 128 pixels (where it and `rle_row` agree).
    fn povray_rle(row: &[u8]) -> Vec<u8> {
        let llen = row.len();
        let mut out = Vec::new();
        let (mut startx, mut cnt, mut ptype) = (0usize, 1usize, 0);
        let mut current = row[0];
        loop {
            let next = if startx + cnt < llen {
                row[startx + cnt]
            } else {
                current
            };
            let writenow;
            if current == next {
                if ptype == 0 {
                    cnt += 1;
                    writenow = cnt >= 128 || startx + cnt >= llen;
                } else {
                    cnt -= 1;
                    writenow = true;
                }
            } else if ptype == 1 || cnt <= 1 {
                current = next;
                ptype = 1;
                cnt += 1;
                writenow = cnt >= 128 || startx + cnt >= llen;
            } else {
                writenow = true;
            }
            if writenow {
                cnt = cnt.min(llen - startx);
                if ptype == 0 {
                    out.push((cnt - 1) as u8 | 0x80);
                    out.push(current);
                    current = next;
                } else {
                    out.push((cnt - 1) as u8);
                    out.extend_from_slice(&row[startx..startx + cnt]);
                }
                startx += cnt;
                ptype = 0;
                cnt = 1;
                if startx >= llen {
                    break;
                }
            }
        }
        out
    }

    fn ours(row: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        rle_row(row, 1, &mut out);
        out
    }

    #[test]
    fn rle_packs_like_povray() {
        let rows: &[&[u8]] = &[
            &[1],
            &[1, 1],
            &[1, 2],
            &[1, 2, 2],
            &[1, 1, 2],
            &[1, 2, 3, 3, 3, 4, 5, 5, 6],
            &[7, 7, 7, 7, 1, 2, 1, 2, 2, 9],
            &[0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 3],
        ];
        for row in rows {
            assert_eq!(ours(row), povray_rle(row), "row {row:?}");
        }
        // A pseudo-random row with short runs.
        let mut state = 12345u32;
        let row: Vec<u8> = (0..100)
            .map(|_| {
                state = state.wrapping_mul(1103515245).wrapping_add(12345);
                ((state >> 16) % 4) as u8
            })
            .collect();
        assert_eq!(ours(&row), povray_rle(&row));
    }

    #[test]
    fn rle_round_trips_long_rows() {
        let mut row = vec![5u8; 300];
        row.extend((0..300).map(|i| (i % 251) as u8));
        row.extend([9, 9, 1, 9, 9]);
        let packed = ours(&row);
        let (decoded, end) = decode_rle(&packed, 0, row.len(), 1).unwrap();
        assert_eq!(decoded, row);
        assert_eq!(end, packed.len());
    }

    fn tga_file(kind: u8, width: u16, height: u16, pixels: &[u8]) -> Vec<u8> {
        let mut f = vec![0u8; HEADER_LEN];
        f[2] = kind;
        f[12..14].copy_from_slice(&width.to_le_bytes());
        f[14..16].copy_from_slice(&height.to_le_bytes());
        f[16] = 24;
        f[17] = 0x20;
        f.extend_from_slice(pixels);
        let ext_at = f.len() as u32;
        let mut ext = vec![0u8; EXTENSION_LEN];
        ext[0..2].copy_from_slice(&(EXTENSION_LEN as u16).to_le_bytes());
        ext[367] = 12;
        ext[426..430].copy_from_slice(b"test");
        f.extend_from_slice(&ext);
        f.extend_from_slice(&ext_at.to_le_bytes());
        f.extend_from_slice(&[0; 4]);
        f.extend_from_slice(SIGNATURE);
        f
    }

    #[test]
    fn rewriting_rle_moves_the_extension_offset() {
        // 3x1: one raw packet of three pixels.
        let file = tga_file(10, 3, 1, &[2, 1, 2, 3, 4, 5, 6, 7, 8, 9]);
        let (mut samples, container) = decode(&file).unwrap();
        assert_eq!(samples.pixel(0, 0), &[3, 2, 1]);
        // Make all three pixels equal: the data shrinks to one run packet.
        let all = samples.pixel(0, 0).to_vec();
        samples.pixel_mut(1, 0).copy_from_slice(&all);
        samples.pixel_mut(2, 0).copy_from_slice(&all);
        let again = encode(&container, &samples).unwrap();
        let (samples2, container2) = decode(&again).unwrap();
        assert_eq!(samples2, samples);
        assert_eq!(container2.pixel_len, 4);
        assert!(container2.extension().is_some());
        assert!(header_differences(&container, &container2).is_empty());
    }

    #[test]
    fn date_is_ignored_but_software_is_not() {
        let file = tga_file(2, 1, 1, &[1, 2, 3]);
        let (_, a) = decode(&file).unwrap();
        let mut other = file.clone();
        other[HEADER_LEN + 3 + 367] = 1;
        let (_, b) = decode(&other).unwrap();
        assert!(header_differences(&a, &b).is_empty());
        other[HEADER_LEN + 3 + 426] = b'T';
        let (_, c) = decode(&other).unwrap();
        assert_eq!(
            header_differences(&a, &c),
            vec!["TGA extension software id differs"]
        );
    }
}
