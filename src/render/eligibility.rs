//! Whether a scene can be rendered incrementally (and exactly), and whether `auto` would try:
//! pure questions of the job's options, its scene facts and the time-dependence analysis, asked
//! by `render`, `analyze` and `bound` alike.

use std::sync::Arc;

use crate::options::FileType;
use crate::render::job::Job;
use crate::scene::analysis::{Analysis, Kind};

/// Whether the whole animation can be rendered incrementally; the analysis if so.
pub fn eligibility(job: &Job) -> Result<Arc<Analysis>, String> {
    if job.frames.is_empty() {
        return Err("a still has nothing to reuse".into());
    }
    if !job.window_invariant() {
        return Err(format!(
            "not window-invariant: {}",
            job.not_window_invariant.join(", ")
        ));
    }
    if !job.facts.writes_files.is_empty() {
        return Err("the scene writes files".into());
    }
    match job.options.output.file_type {
        FileType::Png | FileType::Tga | FileType::TgaCompressed | FileType::Ppm | FileType::Bmp => {
        }
        other => {
            return Err(format!(
                "{} output cannot be composited exactly",
                other.extension()
            ));
        }
    }
    if job.options.animation.field_render {
        return Err("field rendering".into());
    }
    if job.options.include_header.is_some() {
        return Err("an Include_Header is not analysed yet".into());
    }
    let a = job.scene.analysis(&job.overrides);
    // An include the reach probe proved never runs in any frame adds nothing.
    if let Some(what) = a.unfollowed.iter().find(|u| !job.never_runs(u)) {
        return Err(format!(
            "the analysis cannot follow the whole scene: {what}"
        ));
    }
    for s in &a.statements {
        let Some(why) = &s.dynamic else { continue };
        let at = format!("{} line {}", s.file.display(), s.line);
        // A camera or light that is only chosen by a time-dependent condition (a camera cut)
        // is checked frame by frame from the extents pass; one whose own values depend on time
        // changes every frame.
        let chosen_only = why.text.starts_with("inside");
        match &s.kind {
            Kind::Camera if chosen_only => {}
            Kind::Light { .. } if chosen_only => {}
            Kind::Camera => return Err(format!("the camera moves ({at}: {})", why.text)),
            Kind::Light { .. } => return Err(format!("a light changes ({at}: {})", why.text)),
            Kind::Global { keyword } => {
                return Err(format!("{keyword} changes ({at}: {})", why.text));
            }
            Kind::Object { keyword } => {
                if s.unbounded {
                    return Err(format!("an unbounded {keyword} changes ({at})"));
                }
                if s.contains_light {
                    return Err(format!("a light inside a {keyword} changes ({at})"));
                }
            }
        }
    }
    Ok(a)
}

/// The frames after the estimate's first ones that incremental rendering needs, at the least,
/// to pay back what it costs before it renders a window, with antialiasing: the reference
/// (a final frame of the static scene) and the two sample renders (another final frame and
/// one without antialiasing, ~1.4 frames) are ~2.4 frames; below `AUTO_MARGIN` (0.8) of the
/// frames left that takes more than 3 frames even if nothing were marked. Below it, `auto` renders
/// completely without estimating; above it, the estimate decides (docs/INCREMENTAL.md).
pub const AUTO_MIN_LEFT_AA: usize = 4;
/// The same without antialiasing: the reference alone, one frame.
pub const AUTO_MIN_LEFT: usize = 2;
/// Why `auto` renders `frames` frames of this scene completely without estimating on `cores`
/// cores (the estimate renders the first `cores` frames itself), if it does (`analyze` says
/// the same).
pub fn auto_declines(job: &Job, frames: usize, cores: usize) -> Option<String> {
    let o = &job.options;
    let left = if o.antialias.enabled {
        AUTO_MIN_LEFT_AA
    } else {
        AUTO_MIN_LEFT
    };
    let min = cores.max(1) + left;
    if frames < min {
        return Some(format!(
            "{frames} frames are too few to pay for the reference and the probes (at least {min})"
        ));
    }
    let w = &o.window;
    let pixels = u64::from(w.end_row + 1 - w.start_row) * u64::from(w.end_col + 1 - w.start_col);
    if pixels != u64::from(o.width) * u64::from(o.height) {
        return Some("a partial image is not estimated".into());
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The job of `scene` with `args`, 16x16, in a directory of its own.
    fn job(scene: &str, args: &[&str]) -> (tempfile::TempDir, Job) {
        let mut all = vec!["+Is.pov", "+W16", "+H16"];
        all.extend(args);
        crate::render::job::testing::job_in(scene, &all)
    }

    const MOVING: &str = "camera { location <0, 0, -5> look_at 0 }\nsphere { <clock, 0, 0>, 1 }\n";

    #[test]
    fn an_animation_with_a_moving_object_is_eligible() {
        let (_d, j) = job(MOVING, &["+KFI1", "+KFF12", "-A"]);
        assert!(eligibility(&j).is_ok());
        assert_eq!(auto_declines(&j, 12, 2), None);
        assert_eq!(auto_declines(&j, 4, 2), None);
        // With antialiasing, 5 frames on 2 cores (3 after the estimate's first two) cannot pay
        // for the reference and the sample renders; 6 can.
        let (_d, j) = job(MOVING, &["+KFI1", "+KFF12", "+A"]);
        let why = auto_declines(&j, 5, 2).unwrap();
        assert!(why.contains("at least 6"), "{why}");
        assert_eq!(auto_declines(&j, 6, 2), None);
        assert!(auto_declines(&j, 6, 4).is_some());
    }

    #[test]
    fn what_refuses_incremental_rendering_is_named() {
        let (_d, still) = job(MOVING, &[]);
        assert_eq!(
            eligibility(&still).unwrap_err(),
            "a still has nothing to reuse"
        );
        let camera = "camera { location <clock, 0, -5> look_at 0 }\nsphere { 0, 1 }\n";
        let (_d, j) = job(camera, &["+KFI1", "+KFF3"]);
        let why = eligibility(&j).unwrap_err();
        assert!(why.starts_with("the camera moves"), "{why}");
        let (_d, j) = job(MOVING, &["+KFI1", "+KFF3", "+FJ"]);
        assert!(
            eligibility(&j)
                .unwrap_err()
                .contains("cannot be composited")
        );
        let (_d, j) = job(MOVING, &["+KFI1", "+KFF3", "-A", "+SR2"]);
        assert_eq!(
            auto_declines(&j, 20, 2).as_deref(),
            Some("a partial image is not estimated")
        );
    }
}
