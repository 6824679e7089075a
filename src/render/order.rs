//! Whether a job's frames can be rendered out of order and in windows: what the user's options
//! allow.

use crate::options::{FileType, Options};
use crate::render::job::Job;
use crate::render::job::unfollowed;

/// Why the frames must be rendered in order in one POV-Ray run, if they must.
pub(super) fn in_order_reason(job: &Job) -> Option<String> {
    let unknown = unfollowed(&job.facts);
    if !unknown.is_empty() {
        return Some(format!("the scene may write files: {}", unknown.join(", ")));
    }
    if !job.facts.writes_files.is_empty() {
        let places: Vec<String> = job
            .facts
            .writes_files
            .iter()
            .map(|f| f.to_string())
            .collect();
        return Some(format!("the scene writes files: {}", places.join(", ")));
    }
    // Measured: with photons, frame k of a stock run depends on the frames the same process
    // rendered before it (frame 2 alone differed from frame 2 of a run of frames 1-5 in 350 of
    // 3072 pixels, with +WT1).
    let photons: Vec<String> = job
        .facts
        .not_window_invariant
        .iter()
        .filter(|f| f.what == "photons")
        .map(|f| f.to_string())
        .collect();
    if !photons.is_empty() {
        return Some(format!(
            "photons: a stock frame depends on the frames rendered before it in the same run ({})",
            photons.join(", ")
        ));
    }
    None
}

/// Can pipov composite windows of this output into a frame identical to stock's?
pub(super) fn compositable(o: &Options) -> Result<(), String> {
    match o.output.file_type {
        FileType::Png | FileType::Tga | FileType::TgaCompressed | FileType::Ppm | FileType::Bmp => {
            Ok(())
        }
        other => Err(format!(
            "{} output cannot be composited exactly",
            other.extension()
        )),
    }
}
