//! The reach probe: where the only reasons to render a scene's frames in order are statements
//! that may or may not run (`scene::reach_questions`), POV-Ray parses every frame of a copy of
//! the scene in which each of them is replaced by a marker (`passes::reach_markers`), before any
//! frame is rendered. No marker in any frame: none of them runs, and the scene renders as if
//! they were absent. A marker, or a probe that fails in any way: the in-order answer stands. The
//! probe writes nothing of the user's: its images go nowhere (`-F`), its streams to its scratch
//! directory (docs/DESIGN.md, "Asking POV-Ray").

use std::collections::BTreeMap;
use std::time::Instant;

use super::RenderError;
use super::incremental_run::pass_work;
use super::phase::{Phase, PhaseHandlers, run_phase};
use super::{compositable, in_order_reason};
use crate::passes::{self, ReachAnswer};
use crate::plan::{FrameRange, PhaseKind, PlanNote, ReachAsked, Task, TaskIds};
use crate::plan::{list, split_evenly};
use crate::render::event::RenderEvent;
use crate::render::job::{Job, RenderConfig};
use crate::run::{Event, Expect, WorkerArgs, povray_program, scratch_dir};
use crate::scene::Finding;
use crate::scene::reach_questions::{Question, questions};

/// What the probe found.
pub struct Reach {
    /// The scene as if the statements asked about were absent: none of them runs in any frame.
    pub cleared: Option<Job>,
    /// What was asked and answered (None: nothing was asked).
    pub note: Option<PlanNote>,
}

impl Reach {
    fn nothing() -> Reach {
        Reach {
            cleared: None,
            note: None,
        }
    }
}

/// Ask POV-Ray, over `frames` (empty for a still), whether the statements that hold `job` to
/// the in-order path run, where the scan leaves that open and nothing else holds it there;
/// the note, if any, is also sent as a [`RenderEvent::RunNote`]. Only what would stop any
/// render (an interrupt, no povray, no scratch directory) is an error: a probe that fails in
/// any other way keeps the in-order answer.
pub fn ask(
    cfg: &RenderConfig,
    job: &Job,
    frames: &[i64],
    jobs: usize,
    ids: &mut TaskIds,
    on_event: &mut dyn FnMut(RenderEvent),
) -> Result<Reach, RenderError> {
    let o = &job.options;
    // The header is not rewritten: a statement in it would run for real.
    if in_order_reason(job).is_none() || o.include_header.is_some() {
        return Ok(Reach::nothing());
    }
    let asked = match questions(&job.scene, &job.facts) {
        Ok(q) if !q.is_empty() => q,
        _ => return Ok(Reach::nothing()),
    };
    let cleared = without(job, &asked);
    if in_order_reason(&cleared).is_some() || !splits(&cleared, frames) {
        return Ok(Reach::nothing());
    }
    let started = Instant::now();
    let (answer, error) = probe(cfg, job, &asked, frames, jobs, ids, on_event);
    let millis = started.elapsed().as_millis() as u64;
    // A marker printed is an answer, however the probe ended; otherwise the probe must have
    // ended well and parsed every frame to its end.
    let answer = match error {
        // What would stop any render stops this one.
        Some(e @ (RenderError::Interrupted | RenderError::Run(_))) => return Err(e),
        _ if !answer.reached.is_empty() => Ok(answer),
        Some(e) => Err(e.to_string()),
        None => check(&answer, frames).map(|()| answer),
    };
    let ran_in = |q: &Question, a: &ReachAnswer| -> Vec<i64> {
        a.reached
            .get(&q.id)
            .map(|fs| fs.iter().copied().collect())
            .unwrap_or_default()
    };
    let rows: Vec<ReachAsked> = asked
        .iter()
        .map(|q| ReachAsked {
            statement: q.finding.to_string(),
            ran_in: answer.as_ref().map_or(Vec::new(), |a| ran_in(q, a)),
        })
        .collect();
    let n = asked.len();
    let what = if n == 1 {
        format!("whether {} runs", asked[0].finding)
    } else {
        format!("whether any of {n} statements runs")
    };
    let (why, none_ran) = match &answer {
        Err(e) => (
            format!("asked POV-Ray {what}; the probe failed ({e}), so the frames render in order"),
            false,
        ),
        Ok(a) if a.reached.is_empty() => (
            format!(
                "asked POV-Ray {what}: none runs in {}, so the scene renders as if {} absent",
                if frames.is_empty() {
                    "the image"
                } else {
                    "any frame"
                },
                if n == 1 { "it were" } else { "they were" }
            ),
            true,
        ),
        Ok(a) => {
            let ran: Vec<String> = rows
                .iter()
                .filter(|r| !r.ran_in.is_empty())
                .map(|r| match frames.is_empty() {
                    true => r.statement.clone(),
                    false => format!("{} in frames {}", r.statement, list(&r.ran_in)),
                })
                .collect();
            debug_assert!(!a.reached.is_empty());
            (
                format!(
                    "asked POV-Ray {what}: it runs ({}), so the frames render in order",
                    ran.join("; ")
                ),
                false,
            )
        }
    };
    let note = PlanNote::Reach {
        why,
        asked: rows,
        none_ran,
        millis,
    };
    on_event(RenderEvent::RunNote { note: &note });
    Ok(Reach {
        cleared: none_ran.then_some(cleared),
        note: Some(note),
    })
}

/// Whether rendering `frames` of `job` out of order can be more than one task: several frames,
/// or one split into windows. Otherwise the in-order answer costs nothing and is not asked.
fn splits(job: &Job, frames: &[i64]) -> bool {
    let o = &job.options;
    frames.len() > 1
        || (job.window_invariant() && !o.animation.field_render && compositable(o).is_ok())
}

/// `job` without the findings of `asked`, which are listed as unreached instead.
fn without(job: &Job, asked: &[Question]) -> Job {
    let findings: Vec<&Finding> = asked.iter().map(|q| &q.finding).collect();
    let mut facts = job.facts.clone();
    facts.writes_files.retain(|f| !findings.contains(&f));
    facts.unresolved_includes.retain(|f| !findings.contains(&f));
    for f in &findings {
        let f = Finding {
            what: format!("{} (POV-Ray reached it in no frame)", f.what),
            place: f.place.clone(),
        };
        if !facts.unreached.contains(&f) {
            facts.unreached.push(f);
        }
    }
    job.with_facts(facts)
}

/// Every frame must have been parsed to its end: a frame that stopped early may have stopped
/// before a statement it would have reached.
fn check(a: &ReachAnswer, frames: &[i64]) -> Result<(), String> {
    if frames.is_empty() {
        return match a.ended.is_empty() {
            true => Err("the image was not parsed to its end".into()),
            false => Ok(()),
        };
    }
    let missing: Vec<i64> = frames
        .iter()
        .copied()
        .filter(|f| !a.ended.contains(f))
        .collect();
    match missing.is_empty() {
        true => Ok(()),
        false => Err(format!(
            "frames {} were not parsed to their end",
            list(&missing)
        )),
    }
}

/// Run the probe: the frames split into one run per worker, each parsing its frames and
/// tracing one pixel of each.
fn probe(
    cfg: &RenderConfig,
    job: &Job,
    asked: &[Question],
    frames: &[i64],
    jobs: usize,
    ids: &mut TaskIds,
    on_event: &mut dyn FnMut(RenderEvent),
) -> (ReachAnswer, Option<RenderError>) {
    let o = &job.options;
    let fail = |e| (ReachAnswer::default(), Some(e));
    let povray = match povray_program(&cfg.povray) {
        Ok(p) => p,
        Err(e) => return fail(e.into()),
    };
    let scratch = match scratch_dir() {
        Ok(s) => s,
        Err(e) => return fail(e.into()),
    };
    let s = scratch.path();
    let nonce = cfg.reach_nonce.clone().unwrap_or_else(passes::reach_nonce);
    let main = match passes::write_reach(&job.scene, asked, &nonce, &s.join("reach")) {
        Ok(m) => m,
        Err(e) => {
            return fail(RenderError::WritePass {
                what: "the reach probe",
                source: e,
            });
        }
    };
    let worker = WorkerArgs {
        povray,
        cwd: job.env.cwd.clone(),
        user_args: o.args.clone(),
        animation: !frames.is_empty(),
    };
    // POV-Ray idles at start-up and between frames: more runs than cores, as in the extents
    // pass, unless the user chose how many.
    let jobs = cfg
        .jobs
        .unwrap_or_else(|| jobs.max(4 * cfg.deployment.cores));
    let runs: Vec<Option<FrameRange>> = if frames.is_empty() {
        vec![None]
    } else {
        split_evenly(frames, jobs)
            .into_iter()
            .map(|c| {
                Some(FrameRange {
                    first: c[0],
                    last: *c.last().expect("runs are not empty"),
                })
            })
            .collect()
    };
    let spec = probe_args(&main, o.width, o.height);
    let tasks: Vec<Task> = runs
        .into_iter()
        .map(|frames| Task {
            id: ids.next_id(),
            frames,
            window: None,
            weight: frames.map_or(1, |r| (r.last - r.first + 1) as u64),
        })
        .collect();
    let specs: BTreeMap<usize, Vec<String>> = tasks.iter().map(|t| (t.id, spec.clone())).collect();
    let mut answer = ReachAnswer::default();
    // A failed run's markers count too: a statement reached is reached, however the run
    // ended (a `#write` to a replaced `#fopen`'s file fails just after its marker).
    let mut failed_texts: Vec<(i64, String)> = Vec::new();
    let firsts: BTreeMap<usize, i64> = tasks
        .iter()
        .map(|t| (t.id, t.frames.map_or(0, |r| r.first)))
        .collect();
    let first_of = |task: usize| firsts.get(&task).copied().unwrap_or(0);
    let ran = run_phase(
        cfg,
        jobs,
        frames.len().max(1),
        Phase {
            kind: PhaseKind::Reach,
            tasks: pass_work(tasks, &specs, |_| Expect::DebugStream),
            notes: Vec::new(),
            worker,
            droppable: None,
        },
        s,
        PhaseHandlers {
            on_event: &mut |e| {
                if let RenderEvent::Pool(Event::Failed { output, task, .. }) = &e {
                    failed_texts.push((first_of(*task), output.debug.clone()));
                }
                on_event(e)
            },
            done: &mut |task, output, _| {
                passes::read_reach(&output.debug, &nonce, first_of(task.id), &mut answer);
                Ok(None)
            },
            failed: None,
        },
    );
    for (first, text) in &failed_texts {
        passes::read_reach(text, &nonce, *first, &mut answer);
    }
    (answer, ran.err())
}

/// The probe's own arguments, after the worker's: the copy as input, the user's image size
/// (the scene sees `image_width` and `image_height`) but one pixel traced without
/// antialiasing, no image written, the debug stream on.
fn probe_args(main: &std::path::Path, width: u32, height: u32) -> Vec<String> {
    // A whole pixel number of at least 2 is a pixel; an end of exactly 1 is the fraction 1.0,
    // the last row or column, which is pixel 1 only when the image is one pixel high or wide.
    let row = height.min(2);
    let col = width.min(2);
    vec![
        format!("+I{}", main.display()),
        "-A".into(),
        "-F".into(),
        "+GD".into(),
        format!("+SR{row}"),
        format!("+ER{row}"),
        format!("+SC{col}"),
        format!("+EC{col}"),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    #[test]
    fn the_probe_traces_one_pixel_at_the_users_size_and_writes_no_image() {
        let a = probe_args(&PathBuf::from("/s/reach/x.pov"), 640, 480);
        assert_eq!(
            a,
            [
                "+I/s/reach/x.pov",
                "-A",
                "-F",
                "+GD",
                "+SR2",
                "+ER2",
                "+SC2",
                "+EC2"
            ]
        );
        let one = probe_args(&PathBuf::from("x.pov"), 1, 1);
        assert_eq!(&one[4..], ["+SR1", "+ER1", "+SC1", "+EC1"]);
    }

    #[test]
    fn every_frame_must_end() {
        let mut a = ReachAnswer::default();
        a.ended.extend([1, 2, 4]);
        assert_eq!(
            check(&a, &[1, 2, 3, 4, 5]),
            Err("frames 3, 5 were not parsed to their end".into())
        );
        a.ended.extend([3, 5]);
        assert_eq!(check(&a, &[1, 2, 3, 4, 5]), Ok(()));
        assert!(check(&ReachAnswer::default(), &[]).is_err());
    }
}

#[cfg(test)]
mod eligibility_tests {
    use super::*;

    /// An animation of `scene` (3 frames of 16x16) in a directory of its own.
    fn animation_job(scene: &str) -> (tempfile::TempDir, Job) {
        crate::render::job::testing::job_in(scene, &["+Is.pov", "+W16", "+H16", "+KFI1", "+KFF3"])
    }

    /// An include the analysis cannot follow refuses incremental rendering, unless the reach
    /// probe proved it never runs; the analysis is computed once for both questions, and from
    /// the files as `Job::read` read them.
    #[test]
    fn an_include_the_probe_cleared_does_not_refuse_incremental_rendering() {
        let (d, job) = animation_job(
            "#if (clock > 2)\n#include concat(\"x\", \".inc\")\n#end\nsphere { <clock, 0, 5>, 1 }\n",
        );
        std::fs::remove_file(d.path().join("s.pov")).unwrap();
        let refused = super::super::eligibility(&job).unwrap_err();
        assert!(refused.contains("computed file name"), "{refused}");
        let asked = questions(&job.scene, &job.facts).unwrap();
        assert_eq!(asked.len(), 1);
        // As `ask` clears the scene when no marker was printed in any frame.
        let cleared = without(&job, &asked);
        let a = super::super::eligibility(&cleared).unwrap();
        assert_eq!(a.unfollowed.len(), 1, "still not followed, but never run");
        assert_eq!(job.scene.analyses(), 1);
    }

    /// The probe clears only what it asked about: an include the walk does not follow because
    /// includes nest too deeply is followed by the scan, never asked about, and still refuses
    /// incremental rendering.
    #[test]
    fn only_what_the_probe_asked_about_is_cleared() {
        let (d, job) = animation_job(
            "#if (clock > 2)\n#include concat(\"x\", \".inc\")\n#end\n#include \"r.inc\"\nsphere { <clock, 0, 5>, 1 }\n",
        );
        std::fs::write(
            d.path().join("r.inc"),
            "#if (clock > 5) #include \"r.inc\" #end\n",
        )
        .unwrap();
        let job = Job::read_in(&job.options.args, Default::default(), job.env.clone()).unwrap();
        let asked = questions(&job.scene, &job.facts).unwrap();
        assert_eq!(asked.len(), 1, "only the computed include is asked about");
        let cleared = without(&job, &asked);
        let refused = super::super::eligibility(&cleared).unwrap_err();
        assert!(refused.contains("nested too deeply"), "{refused}");
    }
}
