//! What an executor is handed and what it hands back, as plain serde values that can cross a
//! wire (an MPI worker, a farm task): a [`WorkTask`] (the planned task, the pass's own
//! arguments, the output to expect) and a [`WorkOutput`] (the images POV-Ray wrote, its debug
//! and warning streams, its console text). The worker side checks the output against
//! [`Expect`], so that a bad output is a retryable failure wherever the task ran.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::command::{DEBUG_FILE, WARNING_FILE};
use crate::image::{self, ImageError};
use crate::plan::Task;

/// One task for a worker: the planned task, the arguments of its pass, what it must write.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct WorkTask {
    pub task: Task,
    /// Arguments after the worker's (a pass's input file and settings); empty for frames.
    pub pass_args: Vec<String>,
    pub expect: Expect,
    /// Run at the lowest CPU priority (nice 19), on what the tasks beside it leave of the
    /// cores: frames rendered while `auto`'s probes run, which are stopped if the incremental
    /// mode is chosen ([`Control::Unidle`](super::Control::Unidle) lifts it from those queued).
    #[serde(default)]
    pub idle: bool,
}

impl WorkTask {
    /// A task that renders the user's frames (or windows of them).
    pub fn frames(task: Task, expect: Expect) -> WorkTask {
        WorkTask {
            task,
            pass_args: Vec::new(),
            expect,
            idle: false,
        }
    }
}

/// The output an attempt must leave, checked by the worker after POV-Ray exited 0.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum Expect {
    /// Nothing but the exit status.
    Exit,
    /// The debug stream file (the extents pass, the reach probe).
    DebugStream,
    /// Exactly one image file, whatever its name (a probe, a reference window).
    OneImage,
    /// Exactly this many image files, whatever their names, in the order of their names (a run
    /// of probes, one per frame: POV-Ray numbers them with one width).
    Images(usize),
    /// The frames' images under their names, each decoding to `width` x `height` (a format
    /// pipov does not decode only has to be there and not empty).
    Frames {
        files: Vec<FrameFile>,
        width: u32,
        height: u32,
    },
}

/// A frame's image, named as POV-Ray names it in the output directory.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FrameFile {
    /// None for a still.
    pub frame: Option<i64>,
    pub name: String,
}

/// An image file an attempt wrote, with its encoded bytes.
#[derive(Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ImageFile {
    pub name: String,
    /// The frame it holds, where the task expected frames.
    pub frame: Option<i64>,
    pub bytes: Vec<u8>,
}

impl std::fmt::Debug for ImageFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ImageFile")
            .field("name", &self.name)
            .field("frame", &self.frame)
            .field("bytes", &self.bytes.len())
            .finish()
    }
}

/// What an attempt produced: for a success, everything [`Expect`] asked for; for a failure,
/// what it finished (the frames a run of several frames completed, in order) and its streams.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct WorkOutput {
    pub images: Vec<ImageFile>,
    /// POV-Ray's debug stream (`#debug` text), empty if it wrote none.
    pub debug: String,
    /// POV-Ray's warning stream file.
    pub warnings: String,
    /// POV-Ray's console text on stderr (messages, statistics).
    pub stderr: String,
}

impl WorkOutput {
    /// The image of this name.
    pub fn image(&self, name: &str) -> Option<&ImageFile> {
        self.images.iter().find(|i| i.name == name)
    }

    /// Take the image of this name out.
    pub fn take_image(&mut self, name: &str) -> Option<ImageFile> {
        let i = self.images.iter().position(|i| i.name == name)?;
        Some(self.images.swap_remove(i))
    }

    /// Take out the one image a pass wrote.
    pub fn take_only_image(&mut self) -> Result<ImageFile, String> {
        match self.images.len() {
            1 => Ok(self.images.remove(0)),
            n => Err(format!("expected exactly one image, found {n}")),
        }
    }

    /// The CPU seconds POV-Ray reports (its statistics: "using N thread(s) with X CPU-seconds
    /// total", once per stage and frame); None if it printed none (`-GS`).
    pub fn cpu_seconds(&self) -> Option<f64> {
        let mut total = None;
        for line in self.stderr.lines() {
            let Some(rest) = line.split(" with ").nth(1) else {
                continue;
            };
            if let Some(v) = rest
                .trim_end()
                .strip_suffix("CPU-seconds total")
                .and_then(|v| v.trim().parse::<f64>().ok())
            {
                *total.get_or_insert(0.0) += v;
            }
        }
        total
    }

    /// The deepest trace level POV-Ray's statistics report ("Max Level: N/M", once per
    /// frame); None if it printed none (`-GS`).
    pub fn max_trace_level(&self) -> Option<u32> {
        (self.stderr.lines())
            .filter_map(|l| l.split("Max Level:").nth(1))
            .filter_map(|v| v.trim().split('/').next()?.trim().parse::<u32>().ok())
            .max()
    }
}

fn read_text(path: &Path) -> String {
    std::fs::read(path)
        .map(|b| String::from_utf8_lossy(&b).into_owned())
        .unwrap_or_default()
}

/// Is this file a whole image of `width` x `height`? Its bytes if so.
fn check_image(file: &Path, width: u32, height: u32) -> Result<Vec<u8>, String> {
    let bytes = std::fs::read(file).map_err(|_| format!("{} was not written", file.display()))?;
    if bytes.is_empty() {
        return Err(format!("{} is empty", file.display()));
    }
    match image::FrameImage::from_bytes(&bytes, file) {
        Ok(img) if (img.width(), img.height()) != (width, height) => Err(format!(
            "{} is {}x{}, not {width}x{height}",
            file.display(),
            img.width(),
            img.height(),
        )),
        Ok(_) | Err(ImageError::Unsupported { .. }) => Ok(bytes),
        Err(e) => Err(e.to_string()),
    }
}

/// The image files in an attempt directory (every file but the console and stream text).
fn image_files(dir: &Path) -> Result<Vec<std::path::PathBuf>, String> {
    let mut found: Vec<std::path::PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x != "txt"))
        .collect();
    found.sort();
    Ok(found)
}

/// The output of an attempt that wrote into `dir`, checked against `expect` when POV-Ray
/// ended well (`succeeded`); for a failed attempt, the frames it finished, in order up to the
/// first that is not whole. Runs off the async loop (it reads and decodes images).
pub fn collect(dir: &Path, expect: &Expect, succeeded: bool) -> (WorkOutput, Result<(), String>) {
    let mut out = WorkOutput {
        images: Vec::new(),
        debug: read_text(&dir.join(DEBUG_FILE)),
        warnings: read_text(&dir.join(WARNING_FILE)),
        stderr: read_text(&dir.join("stderr.txt")),
    };
    let named = |p: &Path| {
        p.file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into())
    };
    // Exactly `n` image files, in the order of their names.
    let images = |out: &mut WorkOutput, n: usize| -> Result<(), String> {
        let files = image_files(dir)?;
        if files.len() != n {
            return Err(format!(
                "{}: expected {n} image(s), found {}",
                dir.display(),
                files.len()
            ));
        }
        for f in &files {
            let bytes = std::fs::read(f).map_err(|e| format!("{}: {e}", f.display()))?;
            out.images.push(ImageFile {
                name: named(f),
                frame: None,
                bytes,
            });
        }
        Ok(())
    };
    let checked = match expect {
        Expect::Exit => Ok(()),
        Expect::DebugStream if !succeeded => Ok(()),
        Expect::DebugStream => match dir.join(DEBUG_FILE).exists() {
            true => Ok(()),
            false => Err("no debug stream".into()),
        },
        Expect::OneImage if !succeeded => Ok(()),
        Expect::OneImage => images(&mut out, 1),
        Expect::Images(_) if !succeeded => Ok(()),
        Expect::Images(n) => images(&mut out, *n),
        Expect::Frames {
            files,
            width,
            height,
        } => {
            let mut result = Ok(());
            for f in files {
                match check_image(&dir.join(&f.name), *width, *height) {
                    Ok(bytes) => out.images.push(ImageFile {
                        name: f.name.clone(),
                        frame: f.frame,
                        bytes,
                    }),
                    Err(why) => {
                        result = Err(why);
                        break;
                    }
                }
            }
            result
        }
    };
    (out, checked)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_seconds_are_read_from_povray_statistics() {
        let out = |stderr: &str| WorkOutput {
            stderr: stderr.into(),
            ..Default::default()
        };
        let cpu = out(
            "  Parse Time:       0 hours  0 minutes  0 seconds (0.010 seconds)\n\
             \x20             using 1 thread(s) with 0.009 CPU-seconds total\n\
             \x20 Trace Time:       0 hours  0 minutes  5 seconds (5.017 seconds)\n\
             \x20             using 1 thread(s) with 3.309 CPU-seconds total\n",
        )
        .cpu_seconds()
        .unwrap();
        assert!((cpu - 3.318).abs() < 1e-9, "{cpu}");
        assert_eq!(out("no statistics\n").cpu_seconds(), None);
        let levels =
            "Rays:  3769   Saved:  0   Max Level: 1/5\nRays: 9   Saved: 0   Max Level: 2/5\n";
        assert_eq!(out(levels).max_trace_level(), Some(2));
        assert_eq!(out("no statistics\n").max_trace_level(), None);
    }

    #[test]
    fn tasks_and_outputs_cross_a_wire() {
        let work = WorkTask {
            task: Task {
                id: 7,
                frames: Some(crate::plan::FrameRange { first: 2, last: 3 }),
                window: None,
                weight: 2,
            },
            pass_args: vec!["+Ip.pov".into()],
            idle: true,
            expect: Expect::Frames {
                files: vec![FrameFile {
                    frame: Some(2),
                    name: "a2.png".into(),
                }],
                width: 4,
                height: 3,
            },
        };
        let text = serde_json::to_string(&work).unwrap();
        assert_eq!(serde_json::from_str::<WorkTask>(&text).unwrap(), work);
        let out = WorkOutput {
            images: vec![ImageFile {
                name: "a2.png".into(),
                frame: Some(2),
                bytes: vec![0x89, b'P', b'N', b'G'],
            }],
            debug: "frame 2\n".into(),
            warnings: String::new(),
            stderr: "using 1 thread(s) with 0.5 CPU-seconds total\n".into(),
        };
        let text = serde_json::to_string(&out).unwrap();
        let back: WorkOutput = serde_json::from_str(&text).unwrap();
        assert_eq!(back, out);
        assert_eq!(back.cpu_seconds(), Some(0.5));
    }

    #[test]
    fn a_run_of_frames_hands_back_the_frames_it_finished_in_order() {
        let d = tempfile::tempdir().unwrap();
        let png = |w: u32, h: u32| {
            let mut bytes = Vec::new();
            ::image::RgbImage::new(w, h)
                .write_to(
                    &mut std::io::Cursor::new(&mut bytes),
                    ::image::ImageFormat::Png,
                )
                .unwrap();
            bytes
        };
        std::fs::write(d.path().join("a1.png"), png(4, 3)).unwrap();
        std::fs::write(d.path().join("a2.png"), png(4, 2)).unwrap();
        std::fs::write(d.path().join("a3.png"), png(4, 3)).unwrap();
        std::fs::write(d.path().join(DEBUG_FILE), "frame 1\n").unwrap();
        let files = (1..=3)
            .map(|f| FrameFile {
                frame: Some(f),
                name: format!("a{f}.png"),
            })
            .collect();
        let expect = Expect::Frames {
            files,
            width: 4,
            height: 3,
        };
        let (out, checked) = collect(d.path(), &expect, true);
        assert!(checked.unwrap_err().contains("is 4x2, not 4x3"));
        assert_eq!(out.images.len(), 1, "frame 2 is bad, so 3 is not looked at");
        assert_eq!(out.images[0].frame, Some(1));
        assert_eq!(out.debug, "frame 1\n");
        let (out, checked) = collect(d.path(), &Expect::OneImage, true);
        assert!(checked.is_err() && out.images.is_empty());
    }
}
