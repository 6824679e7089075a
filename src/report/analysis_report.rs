//! `pipov analyze`: the scene's statements with their time dependence, and how `render` in a
//! given mode would render each frame (incrementally, completely and why, or left to `auto`'s
//! estimate at run time), as a table or JSON.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::plan::Mode;
use crate::plan::PlanNote;
use crate::render::RenderError;
use crate::render::job::Job;
use crate::scene::analysis::{Analysis, Kind};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StatementRow {
    pub place: String,
    pub kind: String,
    pub dynamic: bool,
    pub why: Option<String>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FrameRow {
    pub frame: i64,
    /// "incremental", "complete", "single", or "auto" (auto chooses at run time, from an
    /// estimate, between incremental and complete rendering).
    pub mode: String,
    pub reason: Option<String>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct AnalysisReport {
    pub input: String,
    pub files: Vec<String>,
    pub statements: Vec<StatementRow>,
    pub frames: Vec<FrameRow>,
    pub warnings: Vec<String>,
    /// What the reach probe asked POV-Ray, and its answer (None: nothing was asked).
    #[serde(default)]
    pub reach: Option<PlanNote>,
}

/// The camera and light statements each frame executes (an extents pass); asked for only when
/// a camera or light is chosen by a time-dependent condition.
pub type ViewsOf<'a> = dyn FnMut(&Analysis) -> Result<BTreeMap<i64, Vec<usize>>, RenderError> + 'a;

pub fn build(job: &Job, mode: Mode, views_of: &mut ViewsOf) -> Result<AnalysisReport, RenderError> {
    let o = &job.options;
    // Computed once: the eligibility below takes the same analysis.
    let a = job.scene.analysis(&job.overrides);
    // What `render --mode MODE` does before looking at single frames.
    let eligible = match mode {
        Mode::Complete => Err("--mode complete".to_string()),
        Mode::Single => Err("--mode single: single-image mode, frame after frame".to_string()),
        Mode::Auto | Mode::Incremental => crate::render::eligibility(job),
    };
    let eligible = match (mode, eligible) {
        (Mode::Auto, Ok(a)) => {
            match crate::render::auto_declines(job, job.frames.len(), crate::run::cores()) {
                Some(why) => Err(format!("auto: {why}")),
                None => Ok(a),
            }
        }
        (_, e) => e,
    };
    let fallback = if mode == Mode::Single {
        "single"
    } else {
        "complete"
    };
    let chosen = if mode == Mode::Auto {
        "auto"
    } else {
        "incremental"
    };
    let statements = a
        .statements
        .iter()
        .map(|s| StatementRow {
            place: format!("{}:{}", s.file.display(), s.line),
            kind: match &s.kind {
                Kind::Object { keyword } => keyword.clone(),
                Kind::Light { .. } => "light_source".into(),
                Kind::Camera => "camera".into(),
                Kind::Global { keyword } => keyword.clone(),
            },
            dynamic: s.dynamic.is_some(),
            why: s.dynamic.as_ref().map(|w| w.text.clone()),
        })
        .collect();
    // A camera cut: which frames see the first frame's cameras and lights is known only from
    // POV-Ray itself, as when rendering.
    let views = match &eligible {
        Ok(inc)
            if inc.statements.iter().any(|s| {
                matches!(s.kind, Kind::Camera | Kind::Light { .. }) && s.dynamic.is_some()
            }) =>
        {
            Some(views_of(inc)?)
        }
        _ => None,
    };
    let first = job.frames.first().copied();
    let frames = job
        .frames
        .iter()
        .map(|&f| {
            let (mode, reason) = match (&eligible, &views) {
                (Err(why), _) => (fallback, Some(why.clone())),
                (Ok(_), Some(v)) if first.is_some_and(|first| v.get(&f) != v.get(&first)) => (
                    "complete",
                    Some(format!(
                        "its camera or lights differ from frame {}'s",
                        first.unwrap_or_default()
                    )),
                ),
                (Ok(_), _) if mode == Mode::Auto => (
                    chosen,
                    Some(
                        "incremental or complete: auto decides at run time, from an estimate \
                         made while the first frames render"
                            .into(),
                    ),
                ),
                (Ok(_), _) => (chosen, None),
            };
            FrameRow {
                frame: f,
                mode: mode.into(),
                reason,
            }
        })
        .collect();
    Ok(AnalysisReport {
        input: o.input_file.display().to_string(),
        files: a.files.iter().map(|f| f.display().to_string()).collect(),
        statements,
        frames,
        warnings: a.warnings.clone(),
        reach: None,
    })
}

pub fn format_table(r: &AnalysisReport) -> String {
    let mut s = format!("scene {} ({} file(s))\n", r.input, r.files.len());
    s.push_str(&format!(
        "{:<40}  {:<16}  {:<8}  why\n",
        "statement", "kind", "time"
    ));
    for st in &r.statements {
        s.push_str(&format!(
            "{:<40}  {:<16}  {:<8}  {}\n",
            st.place,
            st.kind,
            if st.dynamic { "dynamic" } else { "static" },
            st.why.as_deref().unwrap_or("")
        ));
    }
    s.push_str(&format!("{:>8}  {:<12}  reason\n", "frame", "mode"));
    for f in &r.frames {
        s.push_str(&format!(
            "{:>8}  {:<12}  {}\n",
            f.frame,
            f.mode,
            f.reason.as_deref().unwrap_or("")
        ));
    }
    if let Some(PlanNote::Reach {
        why, asked, millis, ..
    }) = &r.reach
    {
        s.push_str(&format!(
            "reach probe ({:.1} s): {why}\n",
            *millis as f64 / 1000.0
        ));
        for a in asked {
            let ran = match a.ran_in.is_empty() {
                true => "not reached".to_string(),
                false => format!("reached in frame(s) {:?}", a.ran_in),
            };
            s.push_str(&format!("  {}: {ran}\n", a.statement));
        }
    }
    for w in &r.warnings {
        s.push_str(&format!("warning: {w}\n"));
    }
    s
}
