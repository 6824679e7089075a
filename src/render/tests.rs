//! `render` driven by the fake executor (`run::fake`): no POV-Ray. The fake hands back made-up
//! images of each task's frames and window; the frames pipov assembles from them must be the
//! fake's whole frames, retries and failures must behave as with POV-Ray.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use super::*;
use crate::plan::{PlanNote, Task};
use crate::render::job::testing::job_in;
use crate::run::fake::{Fake, FakeResult, FakeScene};
use crate::run::{Event, Expect, Failure, PovrayMessage, WorkOutput, WorkTask};

fn scene() -> FakeScene {
    FakeScene {
        width: 64,
        height: 64,
        pixel: |f, x, y| [(x * 4) as u8, (y * 4) as u8, (f.unwrap_or(0) * 40) as u8],
    }
}

const SPHERE: &str = "camera { location <0, 0, -5> look_at 0 }\nsphere { <clock, 0, 0>, 1 }\n";
const ANIMATION: [&str; 5] = ["+Is.pov", "+W64", "+H64", "+KFI1", "+KFF4"];

fn config(mode: Mode, jobs: usize, fake: Fake) -> RenderConfig {
    RenderConfig {
        jobs: Some(jobs),
        mode,
        // Looked up on PATH, never started: the fake carries the tasks out.
        povray: "true".into(),
        max_attempts: 3,
        task_timeout: Some(Duration::from_secs(60)),
        probe_levels: 0,
        marks: crate::plan::marks::Marks::Exact,
        worker_cap: None,
        executor: Arc::new(fake),
        deployment: crate::run::Deployment::here(),
        resume: crate::render::job::Resume::Off,
        reach_nonce: None,
    }
}

/// The fake scene's answer to every task.
fn faithful() -> Fake {
    let s = scene();
    Fake::new(move |w: &WorkTask, _| FakeResult::ok(s.render(w)))
}

/// The samples of an image file, to compare frames whatever their containers.
fn samples(bytes: &[u8]) -> Vec<u16> {
    crate::image::FrameImage::from_bytes(bytes, Path::new("x"))
        .unwrap()
        .samples()
        .data()
        .to_vec()
}

/// What the run did, in a few words per event.
#[derive(Default)]
struct Seen {
    windows: usize,
    retried: usize,
    written: Vec<Option<i64>>,
    rolled_back: Vec<Option<i64>>,
}

fn run(cfg: &RenderConfig, job: &Job) -> (Result<RenderSummary, RenderError>, Seen) {
    let mut seen = Seen::default();
    let result = render(cfg, job, &mut |e| match e {
        RenderEvent::Planned { tasks, .. } => {
            seen.windows += tasks.iter().filter(|t| t.window.is_some()).count();
        }
        RenderEvent::Pool(Event::Failed {
            will_retry: true, ..
        }) => seen.retried += 1,
        RenderEvent::FrameWritten { frame, .. } => seen.written.push(frame),
        RenderEvent::RolledBack { frame } => seen.rolled_back.push(frame),
        _ => {}
    });
    (result, seen)
}

/// These frames of `job` pipov wrote equal the fake scene's (`scene()`).
fn assert_frames_are_the_fakes(job: &Job, frames: &[Option<i64>]) {
    assert_frames_are(job, frames, &scene());
}

/// These frames of `job` pipov wrote equal `fake`'s.
fn assert_frames_are(job: &Job, frames: &[Option<i64>], fake: &FakeScene) {
    for &f in frames {
        let file = job.final_path(f).unwrap();
        let got = std::fs::read(&file).unwrap();
        assert_eq!(samples(&got), samples(&fake.frame(f)), "{}", file.display());
    }
}

#[test]
fn complete_mode_assembles_the_fakes_halves_into_its_frames() {
    let (_d, job) = job_in(SPHERE, &ANIMATION);
    let (result, seen) = run(&config(Mode::Complete, 4, faithful()), &job);
    let summary = result.unwrap();
    assert_eq!(summary.frames_written, 4);
    assert!(seen.windows >= 2, "the last frames are split in halves");
    assert_frames_are_the_fakes(&job, &job.frame_keys());
}

#[test]
fn single_mode_assembles_a_still_from_windows() {
    let (_d, job) = job_in(SPHERE, &["+Is.pov", "+W64", "+H64"]);
    let (result, seen) = run(&config(Mode::Single, 2, faithful()), &job);
    assert_eq!(result.unwrap().frames_written, 1);
    assert!(seen.windows >= 2, "the still is cut into row windows");
    assert_frames_are_the_fakes(&job, &[None]);
}

#[test]
fn a_crashed_task_is_retried() {
    let (_d, job) = job_in(SPHERE, &ANIMATION);
    let s = scene();
    let crashes = Arc::new(AtomicUsize::new(0));
    let counted = crashes.clone();
    let fake = Fake::new(move |w: &WorkTask, attempt| -> FakeResult {
        // Frame 2's first attempt crashes; its second hands back garbage; the third is good.
        let frame_2 = w.task.frames.is_some_and(|r| r.first == 2);
        match (frame_2, attempt) {
            (true, 1) => {
                counted.fetch_add(1, Ordering::SeqCst);
                FakeResult::failed(
                    Failure::Crashed {
                        code: None,
                        signal: Some(11),
                        stderr_tail: String::new(),
                    },
                    WorkOutput::default(),
                )
            }
            (true, 2) => FakeResult::failed(
                Failure::BadOutput {
                    why: "s2.png is empty".into(),
                },
                WorkOutput::default(),
            ),
            _ => FakeResult::ok(s.render(w)),
        }
    });
    let (result, seen) = run(&config(Mode::Complete, 2, fake), &job);
    assert_eq!(result.unwrap().frames_written, 4);
    assert_eq!(crashes.load(Ordering::SeqCst), 1);
    assert_eq!(seen.retried, 2);
    assert_frames_are_the_fakes(&job, &job.frame_keys());
}

fn parse_error() -> Failure {
    Failure::Povray {
        message: PovrayMessage {
            file: Some("s.pov".into()),
            line: Some(2),
            message: "Parse Error: No matching } in 'sphere'".into(),
        },
    }
}

#[test]
fn a_failure_keeps_the_frames_before_it_and_puts_back_the_others() {
    let (d, job) = job_in(SPHERE, &ANIMATION);
    for f in [1, 4] {
        std::fs::write(job.final_path(Some(f)).unwrap(), b"an earlier frame").unwrap();
    }
    let s = scene();
    let fake = Fake::new(move |w: &WorkTask, _| -> FakeResult {
        match w.task.frames.is_some_and(|r| r.first == 2) {
            true => FakeResult::failed(parse_error(), WorkOutput::default()),
            false => FakeResult::ok(s.render(w)),
        }
    });
    // One worker: frame 1, then frame 2 fails, and the halves of frames 3 and 4 are cancelled.
    let (result, seen) = run(&config(Mode::Complete, 1, fake), &job);
    match result {
        Err(RenderError::Frame {
            frame: Some(2),
            failure,
        }) => assert_eq!(failure, parse_error()),
        other => panic!("{other:?}"),
    }
    assert_eq!(seen.written, [Some(1)]);
    assert_frames_are_the_fakes(&job, &[Some(1)]);
    assert_eq!(
        std::fs::read(job.final_path(Some(4)).unwrap()).unwrap(),
        b"an earlier frame"
    );
    assert!(!job.final_path(Some(2)).unwrap().exists());
    // Nothing of pipov's is left but the manifest, for `--resume`: it records frame 1 alone.
    let state_dir = d.path().join(state::STATE_DIR);
    let left: Vec<_> = (std::fs::read_dir(&state_dir).unwrap())
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, [manifest::MANIFEST]);
    let m = manifest::Manifest::read(&state_dir).unwrap().unwrap();
    let recorded: Vec<_> = m.frames.values().map(|f| f.frame).collect();
    assert_eq!(recorded, [Some(1)]);
    assert!(!m.resume);
}

#[test]
fn a_failed_run_of_frames_keeps_the_frames_it_finished() {
    // A scene that writes a file renders its frames in order in one run.
    let text = format!("#fopen F \"log.txt\" append\n#write (F, clock)\n{SPHERE}");
    let (_d, job) = job_in(&text, &ANIMATION);
    let s = scene();
    let fake = Fake::new(move |w: &WorkTask, _| -> FakeResult {
        assert_eq!(w.task.frames.map(|r| (r.first, r.last)), Some((1, 4)));
        // POV-Ray finished frames 1 and 2, then failed at frame 3.
        let mut output = s.render(w);
        output.images.retain(|i| i.frame.is_some_and(|f| f <= 2));
        FakeResult::failed(parse_error(), output)
    });
    let (result, seen) = run(&config(Mode::Complete, 2, fake), &job);
    assert!(
        matches!(result, Err(RenderError::Frame { frame: Some(3), .. })),
        "{result:?}"
    );
    assert_eq!(seen.written, [Some(1), Some(2)]);
    assert_frames_are_the_fakes(&job, &[Some(1), Some(2)]);
    assert!(!job.final_path(Some(3)).unwrap().exists());
}

#[test]
fn frame_tasks_expect_every_frame_of_their_run_at_the_image_size() {
    let (_d, job) = job_in(SPHERE, &ANIMATION);
    let task = Task {
        id: 0,
        frames: Some(crate::plan::FrameRange { first: 2, last: 3 }),
        window: None,
        weight: 1,
    };
    match assemble::expect(&job, &task) {
        Expect::Frames {
            files,
            width,
            height,
        } => {
            assert_eq!((width, height), (64, 64));
            let names: Vec<(Option<i64>, &str)> =
                files.iter().map(|f| (f.frame, f.name.as_str())).collect();
            assert_eq!(names, [(Some(2), "s2.png"), (Some(3), "s3.png")]);
        }
        other => panic!("{other:?}"),
    }
}

/// Pixel (x, y) of the made-up animation: the static scene everywhere but the top left 16x16
/// pixels, where frame f's moving object is (the static scene itself for `None`).
fn moving(f: Option<i64>, x: u32, y: u32) -> [u8; 3] {
    match f {
        Some(f) if x < 16 && y < 16 => [(x * 4) as u8, 255, (f * 40) as u8],
        _ => [(x * 2) as u8, (y * 2) as u8, 0],
    }
}

/// The made-up animation at `size` x `size`.
fn animation(size: u32) -> FakeScene {
    FakeScene {
        width: size,
        height: size,
        pixel: moving,
    }
}

/// A probe of the made-up animation at `size` x `size` (of `full`): dark or bright where the
/// moving object can be, the static scene elsewhere, rendered in `window`.
fn probe_image(dark: bool, size: u32, full: u32, window: Option<crate::plan::Window>) -> Vec<u8> {
    let reach = 16 * size / full;
    let inside = |x: u32, y: u32| {
        window.is_none_or(|w| {
            x + 1 >= w.start_col && x < w.end_col && y + 1 >= w.start_row && y < w.end_row
        })
    };
    let img = ::image::RgbImage::from_fn(size, size, |x, y| {
        ::image::Rgb(match (inside(x, y), x < reach && y < reach) {
            (false, _) => [0; 3],
            (true, true) if dark => [0; 3],
            (true, true) => [255; 3],
            (true, false) => moving(None, x, y),
        })
    });
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        ::image::ImageFormat::Png,
    )
    .unwrap();
    bytes
}

/// The fake's answers to every pass of incremental rendering and `auto`'s estimate, for the
/// made-up animation at `size` x `size`: the extents pass prints a box per frame, the reference
/// windows are the static scene, the dark and bright probes differ where the object can be, the
/// frames' windows are the animation's. Every image costs a microsecond of CPU a pixel.
fn incremental_fake(size: u32) -> Fake {
    Fake::new(incremental_answer(size))
}

/// [`incremental_fake`]'s answer to a task.
fn incremental_answer(size: u32) -> impl Fn(&WorkTask, u32) -> FakeResult + Send + Sync + 'static {
    let frames = animation(size);
    move |w: &WorkTask, _: u32| {
        let arg = |p: &str| w.pass_args.iter().find_map(|a| a.strip_prefix(p));
        let input = arg("+I").unwrap_or_default();
        let image = |bytes: Vec<u8>, pixels: u64| WorkOutput {
            images: vec![crate::run::ImageFile {
                name: "p.png".into(),
                frame: None,
                bytes,
            }],
            stderr: format!(
                "  Trace Time: ...\n   using 1 thread(s) with {:.6} CPU-seconds total\n",
                pixels as f64 * 1e-6
            ),
            ..Default::default()
        };
        if input.contains("/extents/") {
            let r = w.task.frames.unwrap();
            let debug = (r.first..=r.last)
                .map(|f| {
                    format!(
                        "\n{}0@@\n-1\n-1\n-1\n1\n1\n1\n\n{}{f}@@\n",
                        crate::passes::EXTENT_MARKER,
                        crate::passes::FRAME_MARKER
                    )
                })
                .collect();
            FakeResult::ok(WorkOutput {
                debug,
                ..Default::default()
            })
        } else if input.contains("/static/") {
            let pixels = w.task.window.map_or(0, |w| w.pixels());
            FakeResult::ok(image(frames.window(None, w.task.window), pixels))
        } else if let Expect::Images(n) = w.expect {
            // A run of probes: dark and bright by turns, node by node.
            let pixels = w.task.window.map_or(u64::from(size * size), |w| w.pixels());
            let mut out = image(Vec::new(), pixels * n as u64);
            out.images = (0..n)
                .map(|i| crate::run::ImageFile {
                    name: format!("p{i:02}.png"),
                    frame: None,
                    bytes: probe_image(i % 2 == 0, size, size, w.task.window),
                })
                .collect();
            FakeResult::ok(out)
        } else if input.contains("/probe-") || input.contains("/estimate-") {
            let at = arg("+W").map_or(size, |v| v.parse().unwrap());
            let dark = input.contains("-0/");
            let pixels = w.task.window.map_or(u64::from(at * at), |w| w.pixels());
            FakeResult::ok(image(probe_image(dark, at, size, w.task.window), pixels))
        } else {
            assert!(w.pass_args.is_empty(), "{w:?}");
            if w.task.window.is_none() {
                // Whole frames take a while, as real ones do: `auto`'s choice, made when its
                // probes are in, comes before the frames rendered meanwhile are all done.
                std::thread::sleep(std::time::Duration::from_millis(10));
            }
            FakeResult::ok(frames.render(w))
        }
    }
}

#[test]
fn incremental_rendering_composites_the_marked_windows_on_the_reference() {
    let (_d, job) = job_in(SPHERE, &ANIMATION);
    let mut written = 0;
    let mut rendered = None;
    let cfg = config(Mode::Incremental, 2, incremental_fake(64));
    let summary = render(&cfg, &job, &mut |e| match e {
        RenderEvent::FrameWritten { .. } => written += 1,
        RenderEvent::Incremental { stats } => rendered = Some(stats.rendered_pixels),
        RenderEvent::Planned { notes, .. } => {
            // Only the exact marks' models (samples and paths).
            let others: Vec<_> = (notes.iter())
                .filter(|n| !matches!(n, PlanNote::Probes { .. } | PlanNote::Paths { .. }))
                .collect();
            assert!(others.is_empty(), "{notes:?}");
        }
        _ => {}
    })
    .unwrap();
    assert_eq!(summary.frames_written, 4);
    assert_eq!(written, 4);
    // Only the top left block (the marks dilated by a pixel, on the 32-pixel block grid).
    assert_eq!(rendered, Some(4 * 32 * 32));
    assert_frames_are(&job, &job.frame_keys(), &animation(64));
}

#[test]
fn auto_estimates_from_the_fakes_probes_and_statistics_and_chooses_incremental() {
    let args = ["+Is.pov", "+W128", "+H128", "+KFI1", "+KFF12"];
    let (_d, job) = job_in(SPHERE, &args);
    let mut auto = Vec::new();
    let mut phases = Vec::new();
    let cfg = config(Mode::Auto, 2, incremental_fake(128));
    let summary = render(&cfg, &job, &mut |e| {
        if let RenderEvent::Planned { phase, .. } = &e {
            phases.push(phase.to_string());
        }
        if let RenderEvent::Chosen { mode, notes, .. } = e {
            auto.push((mode, notes.to_vec()));
        }
    })
    .unwrap();
    assert_eq!(summary.frames_written, 12);
    // One 32x32 block of 128x128 marked, a probe costing a frame: incremental pays.
    assert_eq!(auto.len(), 1, "{auto:?}");
    assert_eq!(auto[0].0, Mode::Incremental, "{auto:?}");
    // The frames the estimate did not render completely are rendered incrementally.
    assert_eq!(phases.first().map(String::as_str), Some("estimate"));
    assert!(phases.contains(&"windows".to_string()), "{phases:?}");
    assert_frames_are(&job, &job.frame_keys(), &animation(128));
}

#[test]
fn a_failed_estimate_puts_back_its_frames_and_renders_completely() {
    let args = ["+Is.pov", "+W128", "+H128", "+KFI1", "+KFF12"];
    let (_d, job) = job_in(SPHERE, &args);
    let answer = incremental_answer(128);
    // The estimate's probes fail, after the first frames were written in bands.
    let fake = Fake::new(move |w: &WorkTask, n| {
        match w.pass_args.iter().any(|a| a.contains("/estimate-")) {
            true => FakeResult::failed(parse_error(), WorkOutput::default()),
            false => answer(w, n),
        }
    });
    let cfg = config(Mode::Auto, 2, fake);
    let mut phases = Vec::new();
    let mut why = Vec::new();
    let mut rolled_back = Vec::new();
    let summary = render(&cfg, &job, &mut |e| match e {
        RenderEvent::Planned { phase, notes, .. } => {
            phases.push(phase.to_string());
            why.extend(notes.iter().map(|n| format!("{n:?}")));
        }
        RenderEvent::Chosen { notes, .. } => {
            phases.push("chosen".into());
            why.extend(notes.iter().map(|n| format!("{n:?}")));
        }
        RenderEvent::RolledBack { frame } => rolled_back.push(frame),
        _ => {}
    })
    .unwrap();
    assert_eq!(phases, ["estimate", "estimate", "complete"], "{phases:?}");
    assert!(!rolled_back.is_empty(), "the bands' frames are put back");
    assert!(
        why.iter().any(|w| w.contains("auto: the estimate failed")),
        "{why:?}"
    );
    assert_eq!(summary.frames_written, 12);
    assert_frames_are(&job, &job.frame_keys(), &animation(128));
}

#[test]
fn a_failed_window_keeps_the_frames_before_it_and_puts_back_the_others() {
    let (_d, job) = job_in(SPHERE, &ANIMATION);
    std::fs::write(job.final_path(Some(4)).unwrap(), b"an earlier frame").unwrap();
    let answer = incremental_answer(64);
    let fake = Fake::new(move |w: &WorkTask, n| {
        let window_of_3 = w.pass_args.is_empty()
            && w.task.window.is_some()
            && w.task.frames.is_some_and(|r| r.first == 3);
        match window_of_3 {
            // After frame 4's window is in: frame 4 is still not kept.
            true => {
                std::thread::sleep(Duration::from_millis(200));
                FakeResult::failed(parse_error(), WorkOutput::default())
            }
            false => answer(w, n),
        }
    });
    let (result, seen) = run(&config(Mode::Incremental, 2, fake), &job);
    assert!(
        matches!(result, Err(RenderError::Frame { frame: Some(3), .. })),
        "{result:?}"
    );
    assert_eq!(seen.written, [Some(1), Some(2)]);
    for f in [1, 2] {
        let got = std::fs::read(job.final_path(Some(f)).unwrap()).unwrap();
        assert_eq!(samples(&got), samples(&animation(64).frame(Some(f))));
    }
    assert!(!job.final_path(Some(3)).unwrap().exists());
    assert_eq!(
        std::fs::read(job.final_path(Some(4)).unwrap()).unwrap(),
        b"an earlier frame"
    );
}

/// `auto` over the made-up animation (12 frames at 128x128) with `fake`: the phases planned,
/// the notes of every `Planned` event, the frames put back, and the summary.
fn auto_run(fake: Fake) -> (Vec<String>, Vec<String>, usize, RenderSummary) {
    let args = ["+Is.pov", "+W128", "+H128", "+KFI1", "+KFF12"];
    let (_d, job) = job_in(SPHERE, &args);
    let cfg = config(Mode::Auto, 2, fake);
    let (mut phases, mut notes, mut rolled_back) = (Vec::new(), Vec::new(), 0);
    let summary = render(&cfg, &job, &mut |e| match e {
        RenderEvent::Planned {
            phase, notes: n, ..
        } => {
            phases.push(phase.to_string());
            notes.extend(n.iter().map(|n| format!("{n:?}")));
        }
        RenderEvent::Chosen { notes: n, .. } => {
            phases.push("chosen".into());
            notes.extend(n.iter().map(|n| format!("{n:?}")));
        }
        RenderEvent::RolledBack { .. } => rolled_back += 1,
        _ => {}
    })
    .unwrap();
    assert_frames_are(&job, &job.frame_keys(), &animation(128));
    (phases, notes, rolled_back, summary)
}

#[test]
fn auto_keeps_the_estimates_frames_when_it_chooses_complete_rendering() {
    let answer = incremental_answer(128);
    // The low probes differ everywhere: every block is marked, incremental rendering cannot pay.
    let fake = Fake::new(move |w: &WorkTask, n| {
        let input = w.pass_args.iter().find_map(|a| a.strip_prefix("+I"));
        match input.filter(|i| i.contains("/estimate-")) {
            Some(i) => FakeResult::ok(WorkOutput {
                images: vec![crate::run::ImageFile {
                    name: "p.png".into(),
                    frame: None,
                    bytes: probe_image(i.contains("-0/"), 32, 16, None),
                }],
                stderr: "   using 1 thread(s) with 0.001 CPU-seconds total\n".into(),
                ..Default::default()
            }),
            None => answer(w, n),
        }
    });
    let (phases, notes, rolled_back, summary) = auto_run(fake);
    // Complete rendering chosen, the frames queued behind the probes render every frame left.
    assert_eq!(phases, ["estimate", "estimate", "chosen"]);
    assert!(
        notes.iter().any(|n| n.contains("NotIncremental")),
        "{notes:?}"
    );
    assert_eq!(rolled_back, 0, "the estimate's frames are kept");
    assert_eq!(summary.frames_written, 12);
}

#[test]
fn auto_renders_the_rest_completely_when_an_object_is_unbounded() {
    let answer = incremental_answer(128);
    // The extents pass reports an unbounded box (an infinite plane moving).
    let fake = Fake::new(move |w: &WorkTask, n| {
        let mut result = answer(w, n);
        let out = &mut result.output;
        out.debug = out.debug.replace("\n-1\n-1\n-1\n", "\n-1e30\n-1\n-1\n");
        result
    });
    let (phases, notes, rolled_back, summary) = auto_run(fake);
    assert_eq!(phases, ["estimate", "complete"]);
    assert!(
        notes
            .iter()
            .any(|n| n.contains("auto: a dynamic object is unbounded")),
        "{notes:?}"
    );
    assert_eq!(rolled_back, 0, "the bands' frames are kept");
    assert_eq!(summary.frames_written, 12);
}
