use super::super::phases::{AfterFailure, Spread};
use super::super::testing::{animation, counter, extents, image};
use super::*;
use crate::plan::PhaseKind;

fn input(frames: &[i64], probe_levels: usize) -> IncrementalInput {
    IncrementalInput {
        animation: Animation {
            jobs: 2,
            pass_jobs: 4,
            ..animation(frames, image(64, 64))
        },
        probe_levels,
        marks: Marks::Exact,
        size: (64, 64),
        cameras: BTreeMap::new(),
        static_main: PathBuf::from("/s/static/main.pov"),
        supersampling: None,
        lights: Err("no lights in these tests".into()),
        no_shadow: BTreeSet::new(),
    }
}

fn run(step: Step) -> PhaseSpec {
    match step {
        Step::Run(spec) => spec,
        other => panic!("a phase expected, not {other:?}"),
    }
}

/// A 64x64 difference marking the `n` x `n` pixels at the origin.
fn marked(n: u32) -> Mask {
    let mut m = Mask::new(64, 64);
    for y in 0..n {
        for x in 0..n {
            m.set(x, y);
        }
    }
    m
}

#[test]
fn known_extents_leave_the_first_phase_the_reference_alone() {
    // `auto`'s estimate measured frames 3-8; frames 5-8 are left to the incremental mode.
    let frames: Vec<i64> = (5..=8).collect();
    let known = extents(&(3..=8).collect::<Vec<i64>>(), |_| 0, 0.0);
    let mut cost = CostModel::default();
    cost.frame_wall.add(2.0, 4);
    let mut planner = IncrementalPlanner::known(input(&frames, 1), known, cost.clone());
    let mut id = counter();
    let first = run(planner.next(&mut id).unwrap());
    assert_eq!(first.kind, PhaseKind::Extents);
    assert!(!first.tasks.is_empty());
    assert!(
        first.tasks.iter().all(|t| t.output == Output::Reference),
        "{:?}",
        first.tasks
    );
    planner.took(&BTreeMap::new(), 0.1);
    assert_eq!(planner.cost.frame_wall, cost.frame_wall);
    // No extents are handed back: the next phase probes the frames left, and only them.
    let level = run(planner.next(&mut id).unwrap());
    assert_eq!((level.kind, level.nodes), (PhaseKind::Probes, 1));
    assert_eq!(planner.extents.keys().copied().collect::<Vec<_>>(), frames);
    let probed: Vec<i64> = (level.tasks.iter())
        .flat_map(|t| {
            let f = t.task.frames.unwrap();
            f.first..=f.last
        })
        .collect();
    assert!(probed.iter().all(|f| frames.contains(f)), "{probed:?}");
}

/// Known extents that miss a frame left to render are an error, as a missing frame's
/// extents are from the pass.
#[test]
fn known_extents_must_hold_every_frame() {
    let known = extents(&[5, 6], |_| 0, 0.0);
    let mut planner = IncrementalPlanner::known(input(&[5, 6, 7], 1), known, CostModel::default());
    assert!(planner.next(&mut counter()).is_err());
}

/// Across worker ranks, the tasks are split for every rank's slots and every host's cores,
/// while the phase's jobs stay this machine's (the executor maps them onto the ranks).
#[test]
fn tasks_are_split_for_every_machine_the_executor_runs_on() {
    let frames: Vec<i64> = (1..=16).collect();
    let count = |spread| {
        let mut i = input(&frames, 1);
        // Eight 32-row blocks.
        i.animation.window = image(256, 64);
        i.animation.spread = spread;
        let first = run(IncrementalPlanner::new(i).next(&mut counter()).unwrap());
        let n = |o| first.tasks.iter().filter(|t| t.output == o).count();
        (first.jobs, n(Output::Reference), n(Output::Extents))
    };
    // This machine: its 2 cores and 4 pass jobs.
    assert_eq!(count(None), (4, 2, 4));
    let spread = Spread {
        cores: 8,
        jobs: 8,
        pass_jobs: 16,
    };
    assert_eq!(count(Some(spread)), (4, 8, 16));
}

#[test]
fn extents_and_reference_then_probe_levels_then_windows() {
    let frames: Vec<i64> = (1..=4).collect();
    let mut planner = IncrementalPlanner::new(input(&frames, 1));
    let mut id = counter();

    let first = run(planner.next(&mut id).unwrap());
    assert_eq!(first.kind, PhaseKind::Extents);
    assert_eq!(first.jobs, 4);
    assert!(first.scenes.is_empty());
    assert_eq!(
        (first.assembly, first.on_failure),
        (Assembly::None, OnFailure::Propagate)
    );
    // The reference windows first (the first phase's order), then the extents runs.
    let outputs: Vec<Output> = first.tasks.iter().map(|t| t.output).collect();
    let n_ref = outputs.iter().filter(|o| **o == Output::Reference).count();
    assert!(n_ref >= 1);
    assert!(outputs[..n_ref].iter().all(|o| *o == Output::Reference));
    assert!(outputs[n_ref..].iter().all(|o| *o == Output::Extents));
    for t in &first.tasks {
        match t.output {
            Output::Reference => assert_eq!(t.args, ["+I/s/static/main.pov"]),
            _ => assert_eq!(t.args[0], "+I/s/extents/main.pov"),
        }
    }
    let mut ids: Vec<usize> = first.tasks.iter().map(|t| t.task.id).collect();
    ids.sort();
    assert_eq!(ids, (0..first.tasks.len()).collect::<Vec<_>>());
    planner.took(&BTreeMap::new(), 0.1);
    planner.extents(extents(&frames, |_| 0, 0.0)).unwrap();

    // Level 0: the root, forced to split (`probe_levels` 1).
    let level = run(planner.next(&mut id).unwrap());
    assert_eq!(
        (level.kind, level.jobs, level.nodes),
        (PhaseKind::Probes, 2, 1)
    );
    assert_eq!(
        (level.assembly, level.on_failure),
        (Assembly::None, OnFailure::Propagate)
    );
    // The dark and bright probes share a POV-Ray run, a probe per frame.
    let names: Vec<&str> = level.scenes.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["probe-0-0-0-run"]);
    let run_of: Vec<(usize, Probe)> = (level.scenes[0].run.iter())
        .map(|(n, p, _)| (*n, *p))
        .collect();
    assert_eq!(run_of, [(0, Probe::Dark), (0, Probe::Bright)]);
    assert_eq!(level.scenes[0].first, 1);
    assert_eq!(level.tasks.len(), 1);
    let t = &level.tasks[0];
    assert_eq!(t.output, Output::ProbeRun { scene: 0 });
    assert_eq!(
        t.task.frames,
        Some(super::super::FrameRange { first: 1, last: 2 })
    );
    assert_eq!(t.args, ["+FN16", "Antialias_Threshold=0"]);
    planner.took(&BTreeMap::new(), 0.1);
    planner.marked(vec![marked(8)]);

    // Level 1: the halves, in the root's marked windows; without times, no further split.
    let level = run(planner.next(&mut id).unwrap());
    assert_eq!((level.kind, level.nodes), (PhaseKind::Probes, 2));
    // Both halves in one run per window: four probes, four frames.
    let names: Vec<&str> = level.scenes.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["probe-1-0-0-run"]);
    let run_of: Vec<(usize, Probe)> = (level.scenes[0].run.iter())
        .map(|(n, p, _)| (*n, *p))
        .collect();
    assert_eq!(
        run_of,
        [
            (0, Probe::Dark),
            (0, Probe::Bright),
            (1, Probe::Dark),
            (1, Probe::Bright)
        ]
    );
    assert!(level.tasks.iter().all(|t| t.task.frames.unwrap().last == 4));
    assert!(level.tasks.iter().all(|t| t.task.window.is_some()));
    planner.took(&BTreeMap::new(), 0.1);
    planner.marked(vec![marked(4), marked(4)]);

    let windows = run(planner.next(&mut id).unwrap());
    assert_eq!((windows.kind, windows.jobs), (PhaseKind::Windows, 4));
    assert_eq!(
        (windows.assembly, windows.on_failure),
        (
            Assembly::OnReference {
                frames: frames.clone()
            },
            OnFailure::RollBackUnfinished
        )
    );
    assert!(windows.tasks.iter().all(|t| t.output == Output::Frames));
    assert_eq!(windows.finish, Finish::All);
    assert!(windows.notes.is_empty());
    let (marked_px, rendered) = planner.pixels();
    assert!(marked_px > 0 && rendered >= marked_px);
    assert_eq!(planner.next(&mut id).unwrap(), Step::Done);
}

#[test]
fn an_interrupt_keeps_every_frame_in_every_phase() {
    use AfterFailure as A;
    for policy in [
        OnFailure::Propagate,
        OnFailure::RollBackUnfinished,
        OnFailure::FallBackToComplete,
    ] {
        assert_eq!(policy.after(true), A::Fail, "{policy:?}");
    }
    assert_eq!(OnFailure::Propagate.after(false), A::Fail);
    assert_eq!(
        OnFailure::RollBackUnfinished.after(false),
        A::RollBackUnfinished
    );
    assert_eq!(
        OnFailure::FallBackToComplete.after(false),
        A::RollBackAllAndComplete
    );
}

#[test]
fn frames_of_other_views_are_rendered_whole() {
    let frames: Vec<i64> = (1..=3).collect();
    let mut planner = IncrementalPlanner::new(input(&frames, 0));
    let mut id = counter();
    run(planner.next(&mut id).unwrap());
    planner.took(&BTreeMap::new(), 0.1);
    planner
        .extents(extents(&frames, |f| usize::from(f == 3), 0.0))
        .unwrap();
    let level = run(planner.next(&mut id).unwrap());
    assert_eq!(level.nodes, 1);
    planner.marked(vec![Mask::new(64, 64)]);
    let windows = run(planner.next(&mut id).unwrap());
    // Nothing marked: only frame 3, whole.
    let whole: Vec<&Task> = windows.tasks.iter().map(|t| &t.task).collect();
    assert_eq!(whole.len(), 1);
    assert_eq!(whole[0].window, None);
    assert_eq!(whole[0].frames.map(|r| (r.first, r.last)), Some((3, 3)));
    assert_eq!(windows.notes.len(), 1);
}

#[test]
fn a_frame_without_extents_is_an_error() {
    let frames: Vec<i64> = (1..=3).collect();
    let mut planner = IncrementalPlanner::new(input(&frames, 0));
    run(planner.next(&mut counter()).unwrap());
    let e = planner.extents(extents(&frames[..2], |_| 0, 0.0));
    assert!(matches!(e, Err(PassError::NoExtents(3))), "{e:?}");
}

#[test]
fn an_unbounded_object_is_an_error() {
    let frames: Vec<i64> = (1..=2).collect();
    let mut planner = IncrementalPlanner::new(input(&frames, 0));
    let mut id = counter();
    run(planner.next(&mut id).unwrap());
    planner.extents(extents(&frames, |_| 0, -1e10)).unwrap();
    assert!(matches!(
        planner.next(&mut id),
        Err(PassError::Unbounded { frames }) if frames == "1-2"
    ));
}

#[test]
fn frames_without_boxes_are_not_probed() {
    let frames: Vec<i64> = (1..=2).collect();
    let mut planner = IncrementalPlanner::new(input(&frames, 0));
    let mut id = counter();
    run(planner.next(&mut id).unwrap());
    let mut e = extents(&frames, |_| 0, 0.0);
    for fe in e.values_mut() {
        fe.boxes.clear();
    }
    planner.extents(e).unwrap();
    let level = run(planner.next(&mut id).unwrap());
    assert!(level.tasks.is_empty() && level.scenes.is_empty());
    assert_eq!(level.nodes, 1);
    planner.marked(vec![Mask::new(64, 64)]);
    let windows = run(planner.next(&mut id).unwrap());
    assert!(windows.tasks.is_empty());
}

/// One unit a pixel on a 64x64 image: an orthographic camera looking along z.
fn orthographic() -> View {
    View {
        kind: crate::scene::camera::CameraKind::Orthographic,
        location: [0.0, 0.0, -10.0],
        direction: [0.0, 0.0, 1.0],
        up: [0.0, 64.0, 0.0],
        right: [64.0, 0.0, 0.0],
        sky: [0.0, 1.0, 0.0],
        look_at: [0.0, 0.0, 0.0],
        angle: None,
    }
}

#[test]
fn boxes_mark_the_projected_rectangles_without_probes() {
    let frames: Vec<i64> = (1..=3).collect();
    let mut input = input(&frames, 0);
    input.marks = Marks::Boxes;
    input.cameras = BTreeMap::from([(0, Ok(orthographic()))]);
    let mut planner = IncrementalPlanner::new(input);
    let mut id = counter();
    let first = run(planner.next(&mut id).unwrap());
    assert!(
        matches!(
            first.notes[..],
            [PlanNote::Approximate {
                marks: Marks::Boxes,
                ..
            }]
        ),
        "{:?}",
        first.notes
    );
    // Boxes from (-1, -1) to (1, 1): pixels 31-32 each way (0-based), in the top left
    // block but for the dilation, which reaches the blocks right and below.
    planner.extents(extents(&frames, |_| 0, -1.0)).unwrap();
    let windows = run(planner.next(&mut id).unwrap());
    assert_eq!(windows.kind, PhaseKind::Windows, "no probe phase");
    assert_eq!(planner.marks(), Marks::Boxes);
    // The three frames share their windows: one run each window.
    let runs: Vec<(i64, i64)> = (windows.tasks.iter())
        .map(|t| t.task.frames.map(|r| (r.first, r.last)).unwrap())
        .collect();
    assert!(runs.iter().all(|r| *r == (1, 3)), "{runs:?}");
    let area: u64 = windows
        .tasks
        .iter()
        .map(|t| t.task.window.unwrap().pixels())
        .sum();
    assert_eq!(area, 64 * 64, "the four blocks around the centre");
    // The 2x2 pixels, padded and dilated by a pixel or two each way, in each frame.
    let (marked, _) = planner.pixels();
    assert!((3 * 4 * 4..=3 * 10 * 10).contains(&marked), "{marked}");
}

/// Frames `frames` with the box `boxed`, seen by camera 0 and lit by light 1 from above,
/// planned up to the phase after the first, the reference having traced to `traced`.
fn lit(frames: &[i64], traced: Option<u32>, boxed: Aabb) -> (IncrementalPlanner, PhaseSpec) {
    let mut input = input(frames, 0);
    input.cameras = BTreeMap::from([(0, Ok(orthographic()))]);
    input.lights = Ok(BTreeMap::from([(
        1,
        Ok(Light {
            points: vec![[0.0, 100.0, 0.0]],
            shadowless: false,
            place: "s.pov:2".into(),
        }),
    )]));
    let mut planner = IncrementalPlanner::new(input);
    let mut id = counter();
    run(planner.next(&mut id).unwrap());
    for _ in 0..2 {
        planner.reference_traced(traced);
    }
    let mut e = extents(frames, |_| 0, -1.0);
    for f in e.values_mut() {
        f.views.push(1);
        f.boxes[0].1 = boxed;
    }
    planner.extents(e).unwrap();
    let next = run(planner.next(&mut id).unwrap());
    (planner, next)
}

fn centred() -> Aabb {
    Aabb {
        min: [-1.0; 3],
        max: [1.0; 3],
    }
}

fn paths_note(spec: &PhaseSpec) -> String {
    (spec.notes.iter())
        .find_map(|n| match n {
            PlanNote::Paths { why } => Some(why.clone()),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no Paths note in {:?}", spec.notes))
}

#[test]
fn shadow_volumes_mark_without_probes_where_nothing_reflects() {
    let (planner, windows) = lit(&[1, 2, 3], Some(1), centred());
    assert_eq!(windows.kind, PhaseKind::Windows, "no probe phase");
    assert!(paths_note(&windows).contains("without probes"));
    assert_eq!(planner.marks(), Marks::Exact);
    // The box (pixels 31-32 each way) and its shadow straight down to the bottom edge,
    // padded: the blocks of columns 0-31 and 32-63 from the centre rows down, never the
    // top row of blocks but for the dilation reaching it.
    let rows: Vec<(u32, u32)> = (windows.tasks.iter())
        .map(|t| t.task.window.unwrap())
        .map(|w| (w.start_row, w.end_row))
        .collect();
    assert!(rows.iter().any(|r| r.1 == 64), "{rows:?}");
    let (marked, _) = planner.pixels();
    // Each frame: a strip at least the box wide from its top to the bottom.
    assert!(marked >= 3 * 2 * 32, "{marked}");
    assert!(marked < 3 * 64 * 40, "{marked}");
}

#[test]
fn shadow_volumes_bound_the_probes_where_many_frames_share_them() {
    let frames: Vec<i64> = (1..=10).collect();
    // In the top right block: the region is the right half (two blocks of four).
    let corner = Aabb {
        min: [20.0, 20.0, -1.0],
        max: [25.0, 25.0, 1.0],
    };
    let (_, probes) = lit(&frames, Some(1), corner);
    assert_eq!(probes.kind, PhaseKind::Probes);
    assert!(paths_note(&probes).contains("probing only there"));
    let area: u64 = (probes.tasks.iter())
        .map(|t| t.task.window.map_or(64 * 64, |w| w.pixels()))
        .sum();
    // Two probes (one run of both) over the region.
    assert_eq!(area, 64 * 32, "{:?}", probes.tasks);
}

#[test]
fn without_statistics_every_path_is_probed() {
    let (_, probes) = lit(&[1, 2, 3], None, centred());
    let why = paths_note(&probes);
    assert!(
        why.contains("every path") && why.contains("no statistics"),
        "{why}"
    );
}

#[test]
fn a_static_scene_that_reflects_probes_every_path() {
    let (_, probes) = lit(&[1, 2, 3], Some(2), centred());
    assert_eq!(probes.kind, PhaseKind::Probes);
    let why = paths_note(&probes);
    assert!(
        why.contains("every path") && why.contains("level 2"),
        "{why}"
    );
    assert!(probes.tasks.iter().all(|t| t.task.window.is_none()));
}

#[test]
fn boxes_fall_back_to_the_silhouette_where_the_camera_is_not_modelled() {
    let frames: Vec<i64> = (1..=2).collect();
    let mut input = input(&frames, 0);
    input.marks = Marks::Boxes;
    input.cameras = BTreeMap::from([(0, Err("fisheye camera".into()))]);
    let mut planner = IncrementalPlanner::new(input);
    let mut id = counter();
    run(planner.next(&mut id).unwrap());
    planner.extents(extents(&frames, |_| 0, -1.0)).unwrap();
    let level = run(planner.next(&mut id).unwrap());
    assert_eq!(level.kind, PhaseKind::Probes);
    assert_eq!(planner.marks(), Marks::Silhouette);
    assert!(level.scenes.iter().all(|s| s.alone));
    assert!(
        level
            .tasks
            .iter()
            .all(|t| t.args.contains(&"-A".to_string()))
    );
    planner.marked(vec![Mask::new(64, 64)]);
    // The windows phase says so.
    let windows = run(planner.next(&mut id).unwrap());
    let why = format!("{:?}", windows.notes);
    assert!(
        why.contains("fisheye camera") && why.contains("fell back"),
        "{why}"
    );
}

/// A 64x64 RGB image of 16-bit grey `v(x, y)`.
fn grey(v: impl Fn(u32, u32) -> u16) -> Samples {
    let mut data = Vec::new();
    for y in 0..64 {
        for x in 0..64 {
            data.extend([v(x, y); 3]);
        }
    }
    Samples::new(64, 64, crate::image::ColorLayout::Rgb, 65535, data).unwrap()
}

/// The root alone (no forced split, no times for the cost model), predicting.
fn predicting(frames: &[i64]) -> IncrementalPlanner {
    let mut input = input(frames, 0);
    input.supersampling = Some(Method1 {
        threshold: 0.3,
        gamma: 2.5,
        block: 32,
    });
    IncrementalPlanner::new(input)
}

#[test]
fn predicted_supersampling_probes_centres_and_every_sample_where_it_supersamples() {
    let frames: Vec<i64> = (1..=4).collect();
    let mut planner = predicting(&frames);
    let mut id = counter();
    // The first phase renders the static scene's samples, with and without antialiasing,
    // 16 bits and linear.
    let first = run(planner.next(&mut id).unwrap());
    let samples: Vec<&PhaseTask> = (first.tasks.iter())
        .filter(|t| matches!(t.output, Output::Samples { .. }))
        .collect();
    assert!(samples.iter().any(|t| t.args.contains(&"-A".to_string())));
    assert!(samples.iter().any(|t| !t.args.contains(&"-A".to_string())));
    for t in &samples {
        assert!(
            t.args.contains(&"File_Gamma=1.0".to_string()),
            "{:?}",
            t.args
        );
        assert!(t.args.contains(&"+FN16".to_string()));
    }
    planner.took(&BTreeMap::new(), 0.1);
    planner.extents(extents(&frames, |_| 0, 0.0)).unwrap();
    // An edge at column 40: the pixels beside it can be supersampled (and the image's
    // first row and column).
    let img = grey(|x, _| if x < 40 { 1000 } else { 60000 });
    planner.samples(&img, &img);
    let level = run(planner.next(&mut id).unwrap());
    assert_eq!(level.nodes, 2, "the root, and its supersampled pixels");
    let notes = format!("{:?}", level.notes);
    assert!(
        notes.contains("Probes") && notes.contains("pixel centres"),
        "{notes}"
    );
    for t in &level.tasks {
        let sc = &level.scenes[t.scene.unwrap()];
        let nodes: Vec<usize> = sc.run.iter().map(|(n, _, _)| *n).collect();
        match nodes.as_slice() {
            [0, 0] => assert_eq!(t.args, ["+FN16", "-A"]),
            [1, 1] => assert_eq!(t.args, ["+FN16", "Antialias_Threshold=0"]),
            other => panic!("{other:?}"),
        }
    }
    // The centres mark nothing; every sample marks pixels on and off the edge: only
    // those on it count.
    let mut all = Mask::new(64, 64);
    for y in 10..20 {
        for x in 30..50 {
            all.set(x, y);
        }
    }
    planner.marked(vec![Mask::new(64, 64), all]);
    let windows = loop {
        let step = run(planner.next(&mut id).unwrap());
        if step.kind == PhaseKind::Windows {
            break step;
        }
        let n = step.nodes;
        planner.marked(vec![Mask::new(64, 64); n]);
    };
    let (marked, _) = planner.pixels();
    // Columns 39 and 40 of rows 10-19, dilated by a pixel: 4 x 12.
    assert_eq!(marked, 4 * 12 * 4, "per frame, over 4 frames");
    assert!(!windows.tasks.is_empty());
}

#[test]
fn a_failed_prediction_probes_every_sample_and_says_why() {
    let frames: Vec<i64> = (1..=2).collect();
    let mut planner = predicting(&frames);
    let mut id = counter();
    run(planner.next(&mut id).unwrap());
    planner.extents(extents(&frames, |_| 0, 0.0)).unwrap();
    // A flat image whose antialiased render differs in a pixel no edge explains.
    let centres = grey(|_, _| 30000);
    let finals = grey(|x, y| if (x, y) == (20, 20) { 40000 } else { 30000 });
    planner.samples(&centres, &finals);
    let level = run(planner.next(&mut id).unwrap());
    assert_eq!(level.nodes, 1);
    assert!(
        (level.tasks.iter()).all(|t| t.args == ["+FN16", "Antialias_Threshold=0"]),
        "every sample probed"
    );
    let notes = format!("{:?}", level.notes);
    assert!(
        notes.contains("(21, 21)") && notes.contains("every sample"),
        "{notes}"
    );
}
