//! `pipov verify`: render the same frames with stock `povray` and compare them with pipov's,
//! frame by frame (decoded samples and container chunks). The reference is stock POV-Ray with
//! `+WT1`, the one stock run that is repeatable on every scene. `bound` measures, against stock,
//! the best incremental rendering could do for a scene.

pub mod bound;
mod stock_run;

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::image::{self, Comparison};
use crate::render::RenderError;
use crate::render::event::RenderEvent;
use crate::render::job::Job;
use crate::run;

#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    #[error("verify needs the frames in files; this run writes {0}")]
    NoFiles(&'static str),
    #[error("cannot create the stock directory {path}: {source}")]
    StockDir {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot create a private temporary directory for stock's frames in {dir}: {source}")]
    StockTemp {
        dir: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot read the directory {path}: {source}")]
    ReadDir {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("stock povray failed: {0}")]
    Stock(RenderError),
    #[error(transparent)]
    Render(#[from] RenderError),
}

/// One frame's verdict.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FrameVerdict {
    pub frame: Option<i64>,
    pub pipov: PathBuf,
    pub stock: PathBuf,
    pub comparison: Option<Comparison>,
    /// Why the frames could not be compared (missing, unreadable).
    pub error: Option<String>,
    pub pass: bool,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct VerifyReport {
    /// "stock povray +WT1" (and, for a scene that is not window-invariant, why).
    pub reference: String,
    pub stock_dir: PathBuf,
    pub tolerance: u32,
    pub pipov_seconds: Option<f64>,
    pub stock_seconds: f64,
    pub frames: Vec<FrameVerdict>,
    pub pass: bool,
}

/// What `verify` compares against: stock POV-Ray, and how closely.
#[derive(Debug, Clone)]
pub struct VerifyConfig {
    /// The POV-Ray binary (a name is looked up on PATH).
    pub povray: PathBuf,
    /// Where stock writes its frames (relative to the job's directory); None: a private
    /// temporary directory, removed at the end.
    pub stock_dir: Option<PathBuf>,
    /// Largest channel difference that still counts as equal.
    pub tolerance: u32,
}

/// Render `job` with stock POV-Ray and compare every frame with pipov's (already on disk;
/// `pipov_seconds`: how long pipov took to render them, if it did in this run).
pub fn against_stock(
    job: &Job,
    cfg: &VerifyConfig,
    pipov_seconds: Option<f64>,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<VerifyReport, VerifyError> {
    let temp;
    let stock_dir = match &cfg.stock_dir {
        Some(d) => job.env.cwd.join(d),
        None => {
            temp = stock_temp_dir()?;
            temp.path().to_path_buf()
        }
    };
    let stock_seconds = render_stock(job, &cfg.povray, &stock_dir, on_event)?;
    let frames = compare_frames(job, &stock_dir, cfg.tolerance);
    Ok(VerifyReport {
        reference: reference_name(job),
        stock_dir,
        tolerance: cfg.tolerance,
        pipov_seconds,
        stock_seconds,
        pass: frames.iter().all(|f| f.pass),
        frames,
    })
}

/// A private (0700) temporary directory for stock's frames, removed when dropped.
pub fn stock_temp_dir() -> Result<tempfile::TempDir, VerifyError> {
    use std::os::unix::fs::PermissionsExt;
    tempfile::Builder::new()
        .prefix("pipov-stock-")
        .permissions(std::fs::Permissions::from_mode(0o700))
        .tempdir()
        .map_err(|source| VerifyError::StockTemp {
            dir: std::env::temp_dir(),
            source,
        })
}

/// Run stock POV-Ray into `stock_dir`; returns the wall time.
pub fn render_stock(
    job: &Job,
    povray: &Path,
    stock_dir: &Path,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<f64, VerifyError> {
    let program = run::povray_program(povray).map_err(|e| VerifyError::Render(e.into()))?;
    std::fs::create_dir_all(stock_dir).map_err(|source| VerifyError::StockDir {
        path: stock_dir.to_path_buf(),
        source,
    })?;
    let inv = run::stock_invocation(&program, &job.env.cwd, &job.options.args, stock_dir, true);
    let started = Instant::now();
    stock_run::run_one(inv, on_event).map_err(|e| match e {
        RenderError::Interrupted => VerifyError::Render(e),
        other => VerifyError::Stock(other),
    })?;
    Ok(started.elapsed().as_secs_f64())
}

/// Compare pipov's frames with the stock frames in `stock_dir`.
pub fn compare_frames(job: &Job, stock_dir: &Path, tolerance: u32) -> Vec<FrameVerdict> {
    job.frame_keys()
        .into_iter()
        .map(|frame| {
            let pipov = job.final_path(frame).unwrap_or_else(|| PathBuf::from("-"));
            let stock = job.options.output_path_in(stock_dir, frame);
            verdict(frame, pipov, stock, tolerance)
        })
        .collect()
}

/// Compare two images, or every image of directory `a` with the file of the same name in `b`.
pub fn compare_paths(a: &Path, b: &Path, tolerance: u32) -> Result<Vec<FrameVerdict>, VerifyError> {
    let pairs: Vec<(PathBuf, PathBuf)> = if a.is_dir() {
        let mut names: Vec<_> = std::fs::read_dir(a)
            .map_err(|source| VerifyError::ReadDir {
                path: a.to_path_buf(),
                source,
            })?
            .filter_map(|e| e.ok())
            .map(|e| e.file_name())
            .filter(|n| {
                let n = n.to_string_lossy();
                [".png", ".tga", ".ppm", ".pgm", ".bmp", ".jpg"]
                    .iter()
                    .any(|ext| n.ends_with(ext))
            })
            .collect();
        names.sort();
        names
            .into_iter()
            .map(|n| (a.join(&n), b.join(&n)))
            .collect()
    } else {
        vec![(a.to_path_buf(), b.to_path_buf())]
    };
    Ok(pairs
        .into_iter()
        .map(|(pa, pb)| verdict(None, pa, pb, tolerance))
        .collect())
}

fn verdict(frame: Option<i64>, pipov: PathBuf, stock: PathBuf, tolerance: u32) -> FrameVerdict {
    match image::compare(&pipov, &stock) {
        Ok(c) => {
            let pass = c.max_channel_diff <= tolerance && c.chunk_differences.is_empty();
            FrameVerdict {
                frame,
                pipov,
                stock,
                comparison: Some(c),
                error: None,
                pass,
            }
        }
        Err(e) => FrameVerdict {
            frame,
            pipov,
            stock,
            comparison: None,
            error: Some(e.to_string()),
            pass: false,
        },
    }
}

/// Which stock run is the reference for this scene, in words. It is always single-threaded:
/// stock POV-Ray 3.7 with several threads is not repeatable on some scenes that use none of
/// the random features (measured: balls, a ±1 difference in one pixel of some frames, other
/// frames in another run), while with one thread it is.
pub fn reference_name(job: &Job) -> String {
    if job.window_invariant() {
        "stock povray +WT1".into()
    } else {
        format!(
            "stock povray +WT1 (not window-invariant: {})",
            job.not_window_invariant.join(", ")
        )
    }
}

pub fn check_outputs(job: &Job) -> Result<(), VerifyError> {
    let out = &job.options.output;
    if out.to_stdout {
        return Err(VerifyError::NoFiles("to standard output (+O-)"));
    }
    if !out.to_file {
        return Err(VerifyError::NoFiles("no files (Output_to_File=off)"));
    }
    Ok(())
}

/// One line per verdict of `pipov compare`.
pub fn format_verdicts(frames: &[FrameVerdict]) -> String {
    let mut s = String::new();
    for f in frames {
        match (&f.comparison, &f.error) {
            (Some(cmp), _) => s.push_str(&format!(
                "{}: {} differing pixels, max diff {}, chunks {}\n",
                f.pipov.display(),
                cmp.differing_pixels,
                cmp.max_channel_diff,
                if cmp.chunk_differences.is_empty() {
                    "same".to_string()
                } else {
                    cmp.chunk_differences.join("; ")
                }
            )),
            (None, e) => s.push_str(&format!(
                "{}: {}\n",
                f.pipov.display(),
                e.as_deref().unwrap_or("")
            )),
        }
    }
    s
}

/// Human table of a report.
pub fn format_table(r: &VerifyReport) -> String {
    let mut s = String::new();
    s.push_str(&format!("reference: {}\n", r.reference));
    s.push_str(&format!(
        "{:>8}  {:>10}  {:>8}  {:>9}  {:<8}  {}\n",
        "frame", "differing", "max diff", "PSNR dB", "chunks", "verdict"
    ));
    for f in &r.frames {
        let frame = f.frame.map_or_else(
            || {
                f.pipov
                    .file_name()
                    .map_or("-".into(), |n| n.to_string_lossy().into_owned())
            },
            |n| n.to_string(),
        );
        match (&f.comparison, &f.error) {
            (Some(c), _) => {
                let psnr = c.psnr.map_or("inf".to_string(), |p| format!("{p:.2}"));
                let chunks = if c.chunk_differences.is_empty() {
                    "same".to_string()
                } else {
                    c.chunk_differences.join("; ")
                };
                s.push_str(&format!(
                    "{:>8}  {:>10}  {:>8}  {:>9}  {:<8}  {}\n",
                    frame,
                    c.differing_pixels,
                    c.max_channel_diff,
                    psnr,
                    chunks,
                    if f.pass { "ok" } else { "DIFFERENT" }
                ));
            }
            (None, Some(e)) => s.push_str(&format!("{frame:>8}  {e}\n")),
            (None, None) => {}
        }
    }
    let bad = r.frames.iter().filter(|f| !f.pass).count();
    s.push_str(&format!(
        "{} of {} frames equal to the reference (tolerance {})",
        r.frames.len() - bad,
        r.frames.len(),
        r.tolerance
    ));
    if let Some(p) = r.pipov_seconds {
        s.push_str(&format!(
            "; pipov {p:.2} s, the reference run {:.2} s ({:.2}x)",
            r.stock_seconds,
            r.stock_seconds / p.max(1e-9)
        ));
    }
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    #[test]
    fn stock_frames_go_to_a_private_directory() {
        let d = stock_temp_dir().unwrap();
        let mode = std::fs::metadata(d.path()).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o700);
    }
}
