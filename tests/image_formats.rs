//! Real POV-Ray renders in every output format pipov composites: a frame assembled from partial
//! renders (row windows and column windows on the 32-pixel block grid) must decode to the stock
//! frame's samples and carry the stock frame's chunks and headers. Also checks that `compare`
//! really reports changed pixels and missing or changed chunks.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use pipov::image::{ImageError, Rect, compare, composite, png_chunk_types, read_frame};

const SCENE: &str = r#"
camera { location <0, 2, -6> look_at <0, 0.5, 0> }
light_source { <5, 10, -5> color rgb 1 }
plane { y, 0 pigment { checker color rgb 1 color rgb <0.2, 0.3, 0.8> } }
sphere { <-1.2, 0.8, 0>, 0.8 pigment { color rgb <1, 0.2, 0.2> } finish { specular 0.6 } }
sphere { <1.2, 0.6, 0.5>, 0.6 pigment { color rgbt <0.2, 1, 0.2, 0.5> } }
sphere { <0, 0.4, -1.2>, 0.4 pigment { color rgb <1, 1, 0.2> } finish { reflection 0.3 } }
"#;

const WIDTH: u32 = 64;
const HEIGHT: u32 = 48;

/// POV-Ray starts (~0.7 s of latency each) overlap: all renders of a test are started first and
/// waited for together.
struct Batch {
    dir: PathBuf,
    children: Vec<(String, Child)>,
}

impl Batch {
    fn new(dir: &Path) -> Batch {
        std::fs::write(dir.join("scene.pov"), SCENE).unwrap();
        // Pin the ini file so no user or system povray.ini changes the defaults.
        std::fs::write(dir.join("pinned.ini"), "").unwrap();
        Batch {
            dir: dir.to_path_buf(),
            children: Vec::new(),
        }
    }

    /// Starts a render of the scene to `out` with `args` on top of the common options.
    fn render(&mut self, out: &str, size: (u32, u32), args: &[&str]) -> PathBuf {
        let path = self.dir.join(out);
        let child = Command::new("/usr/bin/povray")
            .current_dir(&self.dir)
            .env("POVINI", self.dir.join("pinned.ini"))
            .args(["-D", "-V", "+A0.3", "-GA"])
            .arg(format!("+W{}", size.0))
            .arg(format!("+H{}", size.1))
            .args(args)
            .arg("+Iscene.pov")
            .arg(format!("+O{out}"))
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| {
                panic!(
                    "cannot start /usr/bin/povray: {e}. POV-Ray 3.7 is needed: apt-get install \
                     povray povray-includes povray-examples (or run ci/install)"
                )
            });
        self.children.push((out.to_string(), child));
        path
    }

    fn wait(self) {
        for (out, child) in self.children {
            let result = child.wait_with_output().unwrap();
            assert!(
                result.status.success(),
                "povray for {out} failed: {}",
                String::from_utf8_lossy(&result.stderr)
            );
        }
    }
}

fn rows(y0: u32, y1: u32) -> Rect {
    Rect {
        x0: 0,
        y0,
        x1: WIDTH,
        y1,
    }
}

fn cols(x0: u32, x1: u32) -> Rect {
    Rect {
        x0,
        y0: 0,
        x1,
        y1: HEIGHT,
    }
}

/// One output format: its name, file extension and POV-Ray options.
struct Format {
    name: &'static str,
    ext: &'static str,
    args: &'static [&'static str],
}

const FORMATS: &[Format] = &[
    Format {
        name: "png8",
        ext: "png",
        args: &["+FN8"],
    },
    Format {
        name: "png16",
        ext: "png",
        args: &["+FN16"],
    },
    Format {
        name: "png_alpha",
        ext: "png",
        args: &["+FN8", "+UA"],
    },
    Format {
        name: "png16_alpha",
        ext: "png",
        args: &["+FN16", "+UA"],
    },
    Format {
        name: "png_gray",
        ext: "png",
        args: &["+FN8", "Grayscale_Output=on"],
    },
    Format {
        name: "tga",
        ext: "tga",
        args: &["+FT"],
    },
    Format {
        name: "tga_rle",
        ext: "tga",
        args: &["+FC"],
    },
    Format {
        name: "tga_rle_alpha",
        ext: "tga",
        args: &["+FC", "+UA"],
    },
    Format {
        name: "ppm",
        ext: "ppm",
        args: &["+FP"],
    },
    Format {
        name: "ppm16",
        ext: "ppm",
        args: &["+FP16"],
    },
    Format {
        name: "pgm",
        ext: "ppm",
        args: &["+FP", "Grayscale_Output=on"],
    },
    Format {
        name: "bmp",
        ext: "bmp",
        args: &["+FB"],
    },
    Format {
        name: "bmp_alpha",
        ext: "bmp",
        args: &["+FB", "+UA"],
    },
];

/// The files of one format: the stock frame and four partial renders.
struct Renders {
    full: PathBuf,
    top: PathBuf,
    bottom: PathBuf,
    left: PathBuf,
    right: PathBuf,
}

fn render_windows(
    batch: &mut Batch,
    stem: &str,
    ext: &str,
    size: (u32, u32),
    args: &[&str],
) -> Renders {
    let mut go = |window: &str, extra: &[&str]| {
        let all: Vec<&str> = args.iter().chain(extra).copied().collect();
        batch.render(&format!("{stem}_{window}.{ext}"), size, &all)
    };
    let last_row = format!("+ER{}", size.1);
    let last_col = format!("+EC{}", size.0);
    Renders {
        full: go("full", &[]),
        top: go("top", &["+SR1", "+ER32"]),
        bottom: go("bottom", &["+SR33", &last_row]),
        left: go("left", &["+SC1", "+EC32"]),
        right: go("right", &["+SC33", &last_col]),
    }
}

/// Byte ranges of `stock` that hold the render date, which legitimately differs.
fn date_ranges(ext: &str, stock: &[u8]) -> Vec<std::ops::Range<usize>> {
    match ext {
        "tga" => {
            let footer = &stock[stock.len() - 26..];
            let ext_at = u32::from_le_bytes(footer[..4].try_into().unwrap()) as usize;
            vec![ext_at + 367..ext_at + 379, ext_at + 420..ext_at + 426]
        }
        "ppm" => {
            let text = &stock[..200.min(stock.len())];
            let key = b"# Render Date:";
            let start = text.windows(key.len()).position(|w| w == key).unwrap();
            let end = start + text[start..].iter().position(|&b| b == b'\n').unwrap();
            std::iter::once(start..end).collect()
        }
        _ => Vec::new(),
    }
}

/// Checks one composited frame against the stock frame; returns what is wrong.
fn check(label: &str, ext: &str, stock: &Path, made: &Path) -> Vec<String> {
    let mut problems = Vec::new();
    let c = match compare(stock, made) {
        Ok(c) => c,
        Err(e) => return vec![format!("{label}: compare failed: {e}")],
    };
    if c.differing_pixels != 0 || !c.chunk_differences.is_empty() {
        problems.push(format!("{label}: {c:?}"));
    }
    let (a, b) = (std::fs::read(stock).unwrap(), std::fs::read(made).unwrap());
    if ext == "png" {
        let (ta, tb) = (
            png_chunk_types(stock).unwrap(),
            png_chunk_types(made).unwrap(),
        );
        if ta != tb {
            problems.push(format!("{label}: chunks {tb:?}, stock {ta:?}"));
        }
    } else if a.len() != b.len() {
        problems.push(format!("{label}: {} bytes, stock {}", b.len(), a.len()));
    } else {
        // Headers are kept and pixel data re-encoded as POV-Ray does: only the date may differ.
        let allowed = date_ranges(ext, &a);
        let stray = (0..a.len())
            .filter(|&i| a[i] != b[i] && !allowed.iter().any(|r| r.contains(&i)))
            .count();
        if stray > 0 {
            problems.push(format!(
                "{label}: {stray} bytes differ outside the render date"
            ));
        }
    }
    problems
}

/// The wide Targa frames, composited by rows and by columns, against the stock frame; what
/// is wrong.
fn check_wide_rle(dir: &Path, wide: &Renders) -> Vec<String> {
    let mut problems = Vec::new();
    let out = dir.join("wide_rle_rows.tga");
    composite(
        &wide.top,
        &[
            (
                wide.top.clone(),
                Rect {
                    x0: 0,
                    y0: 0,
                    x1: 320,
                    y1: 32,
                },
            ),
            (
                wide.bottom.clone(),
                Rect {
                    x0: 0,
                    y0: 32,
                    x1: 320,
                    y1: 40,
                },
            ),
        ],
        &out,
    )
    .unwrap();
    problems.extend(check("wide RLE rows", "tga", &wide.full, &out));
    let out = dir.join("wide_rle_cols.tga");
    composite(
        &wide.left,
        &[
            (
                wide.left.clone(),
                Rect {
                    x0: 0,
                    y0: 0,
                    x1: 32,
                    y1: 40,
                },
            ),
            (
                wide.right.clone(),
                Rect {
                    x0: 32,
                    y0: 0,
                    x1: 320,
                    y1: 40,
                },
            ),
        ],
        &out,
    )
    .unwrap();
    problems.extend(check("wide RLE cols", "tga", &wide.full, &out));
    problems
}

#[test]
fn partial_renders_composite_to_the_stock_frame_in_every_format() {
    let tmp = tempfile::tempdir().unwrap();
    let mut batch = Batch::new(tmp.path());
    let renders: Vec<(&Format, Renders)> = FORMATS
        .iter()
        .map(|f| {
            let r = render_windows(&mut batch, f.name, f.ext, (WIDTH, HEIGHT), f.args);
            (f, r)
        })
        .collect();
    // Wide enough for RLE packets to reach POV-Ray's 128-pixel limit (the black sky).
    let wide = render_windows(&mut batch, "wide_rle", "tga", (320, 40), &["+FC"]);
    batch.wait();

    let mut problems = Vec::new();
    for (format, r) in &renders {
        let frame = read_frame(&r.full).unwrap();
        assert!(frame.can_composite(), "{}: cannot composite", format.name);
        assert_eq!((frame.width(), frame.height()), (WIDTH, HEIGHT));

        let by_rows = tmp
            .path()
            .join(format!("{}_rows.{}", format.name, format.ext));
        composite(
            &r.top,
            &[
                (r.top.clone(), rows(0, 32)),
                (r.bottom.clone(), rows(32, HEIGHT)),
            ],
            &by_rows,
        )
        .unwrap();
        problems.extend(check(
            &format!("{} rows", format.name),
            format.ext,
            &r.full,
            &by_rows,
        ));

        let by_cols = tmp
            .path()
            .join(format!("{}_cols.{}", format.name, format.ext));
        composite(
            &r.right,
            &[
                (r.left.clone(), cols(0, 32)),
                (r.right.clone(), cols(32, WIDTH)),
            ],
            &by_cols,
        )
        .unwrap();
        problems.extend(check(
            &format!("{} cols", format.name),
            format.ext,
            &r.full,
            &by_cols,
        ));

        // The partial render alone is not the frame: compare must see the black rows.
        let partial = compare(&r.full, &r.top).unwrap();
        if partial.differing_pixels == 0 || partial.psnr.is_none() {
            problems.push(format!("{}: partial render compares equal", format.name));
        }
    }

    problems.extend(check_wide_rle(tmp.path(), &wide));

    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Rewrites a PNG file chunk by chunk: `edit` gets each chunk's type and data and returns the
/// data to keep, or None to drop the chunk.
fn edit_png(bytes: &[u8], mut edit: impl FnMut(&[u8], &[u8]) -> Option<Vec<u8>>) -> Vec<u8> {
    let mut out = bytes[..8].to_vec();
    let mut pos = 8;
    while pos < bytes.len() {
        let len = u32::from_be_bytes(bytes[pos..pos + 4].try_into().unwrap()) as usize;
        let kind = &bytes[pos + 4..pos + 8];
        let data = &bytes[pos + 8..pos + 8 + len];
        if let Some(new) = edit(kind, data) {
            let mut crc = flate2::Crc::new();
            crc.update(kind);
            crc.update(&new);
            out.extend_from_slice(&(new.len() as u32).to_be_bytes());
            out.extend_from_slice(kind);
            out.extend_from_slice(&new);
            out.extend_from_slice(&crc.sum().to_be_bytes());
        }
        pos += 12 + len;
    }
    out
}

/// One changed sample of the PNG and Targa frames is found, and measured.
fn assert_one_changed_sample_found(dir: &Path, png: &Path, tga: &Path) {
    for (stock, name) in [(png, "changed.png"), (tga, "changed.tga")] {
        let mut frame = read_frame(stock).unwrap();
        let px = frame.samples_mut().unwrap().pixel_mut(10, 20);
        px[1] = if px[1] >= 128 { px[1] - 7 } else { px[1] + 7 };
        let changed = dir.join(name);
        frame.write_to(&changed).unwrap();
        let c = compare(stock, &changed).unwrap();
        assert_eq!(c.differing_pixels, 1, "{name}: {c:?}");
        assert_eq!(c.max_channel_diff, 7, "{name}: {c:?}");
        let expected = 10.0 * (255.0f64 * 255.0 / (49.0 / (64.0 * 48.0 * 3.0))).log10();
        assert!((c.psnr.unwrap() - expected).abs() < 1e-9, "{name}: {c:?}");
        let mean = 7.0 / (64.0 * 48.0 * 3.0);
        assert!((c.mean_abs_error - mean).abs() < 1e-12, "{name}: {c:?}");
        assert!(c.chunk_differences.is_empty(), "{name}: {c:?}");
        assert_eq!(compare(stock, stock).unwrap().psnr, None);
    }
}

/// PNG chunks: a missing one, a changed one, and the two that always differ.
fn assert_png_chunks_compared(dir: &Path, png: &Path) {
    let bytes = std::fs::read(png).unwrap();
    let write = |name: &str, data: Vec<u8>| {
        let path = dir.join(name);
        std::fs::write(&path, data).unwrap();
        path
    };
    let no_sbit = write(
        "no_sbit.png",
        edit_png(&bytes, |k, d| (k != b"sBIT").then(|| d.to_vec())),
    );
    let c = compare(png, &no_sbit).unwrap();
    assert_eq!(c.differing_pixels, 0);
    assert_eq!(
        c.chunk_differences,
        vec!["chunk sBIT only in the first file"]
    );

    let other_software = write(
        "software.png",
        edit_png(&bytes, |k, d| {
            Some(if k == b"tEXt" && d.starts_with(b"Software\0") {
                b"Software\0pipov".to_vec()
            } else {
                d.to_vec()
            })
        }),
    );
    let c = compare(png, &other_software).unwrap();
    assert_eq!(c.chunk_differences, vec!["chunk tEXt(Software) differs"]);

    let other_date = write(
        "date.png",
        edit_png(&bytes, |k, d| {
            Some(match k {
                b"tIME" => vec![7, 200, 1, 1, 0, 0, 0],
                b"tEXt" if d.starts_with(b"Comment\0") => {
                    let text = String::from_utf8_lossy(d);
                    let start = text.find("Render Date:").unwrap();
                    let end = start + text[start..].find('\n').unwrap();
                    format!(
                        "{}Render Date: 1999-01-01 00:00:00Z{}",
                        &text[..start],
                        &text[end..]
                    )
                    .into_bytes()
                }
                _ => d.to_vec(),
            })
        }),
    );
    let c = compare(png, &other_date).unwrap();
    assert!(c.chunk_differences.is_empty(), "{c:?}");
}

#[test]
fn compare_detects_changed_pixels_and_chunks() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let mut batch = Batch::new(dir);
    let png = batch.render("full.png", (WIDTH, HEIGHT), &["+FN8"]);
    let png16 = batch.render("full16.png", (WIDTH, HEIGHT), &["+FN16"]);
    let tga = batch.render("full.tga", (WIDTH, HEIGHT), &["+FC"]);
    let jpeg = batch.render("full.jpg", (WIDTH, HEIGHT), &["+FJ"]);
    let jpeg_top = batch.render("top.jpg", (WIDTH, HEIGHT), &["+FJ", "+SR1", "+ER32"]);
    batch.wait();

    assert_one_changed_sample_found(dir, &png, &tga);
    assert_png_chunks_compared(dir, &png);

    // Bit depth: reported, samples compared on the 16-bit scale, compositing refused.
    let c = compare(&png, &png16).unwrap();
    assert!(
        c.chunk_differences.iter().any(|d| d.contains("bit depth")),
        "{c:?}"
    );
    let mut frame = read_frame(&png).unwrap();
    let deep = read_frame(&png16).unwrap();
    assert!(matches!(
        frame.copy_rect_from(&deep, rows(0, 32)),
        Err(ImageError::LayoutMismatch { .. })
    ));

    // A changed Targa extension field.
    let write = |name: &str, data: Vec<u8>| {
        let path = dir.join(name);
        std::fs::write(&path, data).unwrap();
        path
    };
    let mut tga_bytes = std::fs::read(&tga).unwrap();
    let footer = tga_bytes.len() - 26;
    let ext_at = u32::from_le_bytes(tga_bytes[footer..footer + 4].try_into().unwrap()) as usize;
    tga_bytes[ext_at + 426] = b'X';
    let other_tga = write("software.tga", tga_bytes);
    let c = compare(&tga, &other_tga).unwrap();
    assert_eq!(
        c.chunk_differences,
        vec!["TGA extension software id differs"]
    );

    // JPEG: decoded and compared, never composited.
    let frame = read_frame(&jpeg).unwrap();
    assert_eq!(frame.format_name(), "JPEG");
    assert!(!frame.can_composite());
    assert_eq!(compare(&jpeg, &jpeg).unwrap().differing_pixels, 0);
    assert!(compare(&jpeg, &jpeg_top).unwrap().differing_pixels > 0);
    let err = composite(
        &jpeg,
        &[(jpeg_top.clone(), rows(0, 32))],
        &dir.join("x.jpg"),
    );
    assert!(
        matches!(err, Err(ImageError::Unsupported { .. })),
        "{err:?}"
    );
}
