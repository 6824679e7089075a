use super::super::testing::{animation, counter, extents, image as window};
use super::*;
use crate::plan::PhaseKind;

#[test]
fn bands_are_whole_block_rows_covering_the_window_once() {
    let bands = row_bands(window(150, 40), 32, 8);
    // 5 block rows, one per band.
    let rows: Vec<(u32, u32)> = bands.iter().map(|b| (b.start_row, b.end_row)).collect();
    assert_eq!(rows, [(1, 32), (33, 64), (65, 96), (97, 128), (129, 150)]);
    let bands = row_bands(window(576, 768), 32, 8);
    assert_eq!(bands.len(), 6, "18 block rows in bands of 3");
    assert!(bands.windows(2).all(|p| p[1].start_row == p[0].end_row + 1));
    assert_eq!(bands.last().unwrap().end_row, 576);
}

/// A 256x256 image in 8 bands of 32 rows, each band timed at 1 s but the first at
/// `first_band` s; frames at 1 s of CPU per 65536 pixels (a frame), probes at `probe` s
/// for the same pixels.
fn measured(first_band: f64, probe: f64) -> (Estimate, FrameTimes, Rate) {
    let w = window(256, 256);
    let bands = row_bands(w, 32, ESTIMATE_BANDS);
    let mut times = FrameTimes::default();
    for b in &bands {
        let task = Task {
            id: 0,
            frames: Some(FrameRange { first: 1, last: 1 }),
            window: Some(*b),
            weight: b.pixels(),
        };
        let cpu = if b.start_row == 1 { first_band } else { 1.0 };
        times.frame_done(&task, Some(cpu));
    }
    let frame = times.frame.seconds;
    let mut probe_cpu = Rate::default();
    probe_cpu.add(probe * frame, 65536);
    let estimate = Estimate {
        window: w,
        block: 32,
        bands,
    };
    (estimate, times, probe_cpu)
}

/// Low-resolution (64x64) differences marking the pixels `x0..x1` of rows `y0..y1`.
fn low_marks(x: std::ops::Range<u32>, y: std::ops::Range<u32>) -> Mask {
    let mut m = Mask::new(64, 64);
    for yy in y {
        for xx in x.clone() {
            m.set(xx, yy);
        }
    }
    m
}

#[test]
fn a_small_cheap_mark_chooses_incremental_rendering() {
    let (estimate, times, probe_cpu) = measured(1.0, 4.0);
    // One low pixel, dilated to 3x3, scaled up: 12x12 pixels in one block of the second
    // band (1/8 of the time).
    let choice = estimate
        .choose(&low_marks(9..10, 9..10), &times, probe_cpu, 100, None, None)
        .unwrap();
    assert!(choice.incremental, "{}", choice.why);
    // 1 + 2 x 4 + 100 x 1.25 x (1/8 of the band's time, 1/8 of the frame's).
    assert!(choice.why.starts_with("estimated at 11%"), "{}", choice.why);
    assert!(choice.why.contains("blocks marked: 2% of the image"));
}

#[test]
fn predicted_supersampling_counts_centre_probes_and_every_sample_where_it_can_supersample() {
    let (estimate, times, probe_cpu) = measured(1.0, 4.0);
    let small = low_marks(9..10, 9..10);
    // A render of the centres at half a frame's cost per pixel; one low pixel that can be
    // supersampled: its render block, 1/64 of the image.
    let mut sampled = LowSampled::default();
    sampled.centre_cpu.add(0.5 * times.frame.seconds, 65536);
    sampled.supersampled = Some(low_marks(0..1, 0..1));
    // 2 + 0.5 (the reference and the two sample renders) + 2 x (0.5 + 4/64) + 1.95 (the
    // marked blocks, as without the prediction).
    let c = (estimate.choose(&small, &times, probe_cpu, 100, Some(&sampled), None)).unwrap();
    assert!(c.why.starts_with("estimated at 6%"), "{}", c.why);
    assert!(
        c.why.contains(
            "a probe of the centres costs 0.50 frames, one of every sample 4.0, over the \
                 2% of the image"
        ),
        "{}",
        c.why
    );
    // A failed prediction counts every sample of every block: 2.5 + 2 x 4.5 + 1.95.
    sampled.supersampled = None;
    let c = (estimate.choose(&small, &times, probe_cpu, 100, Some(&sampled), None)).unwrap();
    assert!(c.why.starts_with("estimated at 13%"), "{}", c.why);
    // Without a time for the centres, the threshold-0 probes are counted, as before.
    let c = (estimate.choose(
        &small,
        &times,
        probe_cpu,
        100,
        Some(&LowSampled::default()),
        None,
    ))
    .unwrap();
    assert!(c.why.starts_with("estimated at 11%"), "{}", c.why);
}

#[test]
fn the_margin_decides_between_both_sides() {
    // The whole first band marked: 1/8 of the image.
    let marked = low_marks(0..64, 2..5);
    // Its cost at the band average: 1 + 2q + n x 0.125 x 1.25 with n = 100, q = 4:
    // 24.6% of complete, incremental.
    let (estimate, times, probe_cpu) = measured(1.0, 4.0);
    let c = estimate
        .choose(&marked, &times, probe_cpu, 100, None, None)
        .unwrap();
    assert!(c.incremental, "{}", c.why);
    // The first band holds nearly all the cost: the marked share of the cost is 0.9 of
    // the frame's (x 1.25 caps at 1): above the margin, complete.
    let (estimate, times, probe_cpu) = measured(63.0, 4.0);
    let c = estimate
        .choose(&marked, &times, probe_cpu, 100, None, None)
        .unwrap();
    assert!(!c.incremental, "{}", c.why);
    // Just below and just above 80%: 1 + 2q + 100 x 0.15625 = 80 -/+ 0.5.
    for (q, incremental) in [(31.6875 - 0.25, true), (31.6875 + 0.25, false)] {
        let (estimate, times, probe_cpu) = measured(1.0, q);
        let c = estimate
            .choose(&marked, &times, probe_cpu, 100, None, None)
            .unwrap();
        assert_eq!(c.incremental, incremental, "q = {q}: {}", c.why);
    }
}

#[test]
fn each_frame_pays_its_runs_frames() {
    let (estimate, times, probe_cpu) = measured(1.0, 4.0);
    let small = low_marks(9..10, 9..10);
    // A frame traces in 8 CPU seconds; a frame of a run costs 2 s, a quarter of a frame:
    // (11 + 100 x 2.5 x 0.25) / (100 x 1.25) = 59%.
    let c = (estimate.choose(&small, &times, probe_cpu, 100, None, Some(2.0))).unwrap();
    assert!(c.why.starts_with("estimated at 59%"), "{}", c.why);
    assert!(
        c.why.contains("a frame of a run costs 0.25 frames"),
        "{}",
        c.why
    );
    assert!(c.incremental, "{}", c.why);
    // Where a frame's runs cost more than its tracing saves, complete rendering.
    let c = (estimate.choose(&small, &times, probe_cpu, 100, None, Some(4.0))).unwrap();
    assert!(!c.incremental, "{}", c.why);
}

#[test]
fn no_estimate_without_cpu_times() {
    let (estimate, _, probe_cpu) = measured(1.0, 4.0);
    let why = estimate
        .choose(
            &low_marks(0..1, 0..1),
            &FrameTimes::default(),
            probe_cpu,
            10,
            None,
            None,
        )
        .unwrap_err();
    assert!(why.contains("no CPU times"), "{why}");
}

/// Frames 1..=`last` of a `rows` x `cols` image, 2 cores, 6 workers, 8 for the passes.
fn input(last: i64, rows: u32, cols: u32) -> (Animation, AutoInput) {
    let frames: Vec<i64> = (1..=last).collect();
    let auto = AutoInput {
        in_order: None,
        size: (cols, rows),
        user_jobs: None,
    };
    (animation(&frames, window(rows, cols)), auto)
}

#[test]
fn the_estimate_numbers_extents_then_bands_then_the_rest() {
    let (input, _) = input(12, 96, 64);
    let mut id = counter();
    let plan = EstimatePlan::new(&input, &None, &mut id);
    assert_eq!(plan.early, 2);
    // 10 frames over 8 runs: chunks of 2.
    assert_eq!(plan.extents.len(), 5);
    assert_eq!(plan.bands.len(), 3, "3 block rows, one band each");
    assert_eq!(plan.band_tasks.len(), 6);
    let ids: Vec<usize> = plan
        .first_phase()
        .iter()
        .chain(&plan.rest)
        .map(|t| t.id)
        .collect();
    assert_eq!(ids, (0..ids.len()).collect::<Vec<_>>());
    // The rest covers frames 3-12 once each (the last two in halves).
    let mut rest: Vec<i64> = plan.rest.iter().map(|t| t.frames.unwrap().first).collect();
    rest.dedup();
    rest.sort();
    rest.dedup();
    assert_eq!(rest, (3..=12).collect::<Vec<_>>());
    assert_eq!(plan.first_jobs(None, 2), 9);
    assert_eq!(plan.first_jobs(Some(3), 2), 3);
    let probes = estimate_probe_tasks(1, low_resolution(64, 96), &mut id);
    assert_eq!(probes.len(), 2);
    assert_eq!(probes[0].weight, 16 * 24);
    assert_eq!(probes[1].id, probes[0].id + 1);
}

fn run(next: AutoNext) -> PhaseSpec {
    match next {
        AutoNext::Run(spec) => spec,
        other => panic!("a phase expected, not {other:?}"),
    }
}

#[test]
fn where_supersampling_is_predicted_the_estimate_renders_the_static_scene_small() {
    let (anim, auto) = input(50, 256, 256);
    let frames = anim.frames.clone();
    let mut id = counter();
    let low = LowSamples {
        method: Method1 {
            threshold: 0.3,
            gamma: 2.5,
            block: 32,
        },
        static_main: PathBuf::from("/s/static/main.pov"),
    };
    let mut planner = AutoPlanner::new(&anim, &auto, Some(low), &mut id);
    let _ = run(planner.next(&mut id));
    let early = planner.plan().early;
    planner
        .extents(extents(&frames[early..], |_| 0, 0.0))
        .unwrap();
    let second = run(planner.next(&mut id));
    let samples: Vec<&PhaseTask> = (second.tasks.iter())
        .filter(|t| matches!(t.output, Output::EstimateSamples { .. }))
        .collect();
    assert_eq!(samples.len(), 2);
    for (t, antialiased) in samples.iter().zip([false, true]) {
        assert_eq!(t.output, Output::EstimateSamples { antialiased });
        assert_eq!(t.args[0], "+I/s/static/main.pov");
        assert!(t.args.contains(&"+FN16".to_string()));
        assert!(t.args.contains(&"+W64".to_string()) && t.args.contains(&"+H64".to_string()));
        assert_eq!(t.args.contains(&"-A".to_string()), !antialiased);
        assert!(
            !second.droppable.contains(&t.task.id),
            "the choice waits for them"
        );
    }
    // Their CPU times: the centres' count, per low pixel.
    planner.sample_done(&samples[0].task, Some(2.0), false);
    planner.sample_done(&samples[1].task, Some(9.0), true);
    assert_eq!(planner.low_sampled.centre_cpu.seconds, 2.0);
    assert_eq!(planner.low_sampled.centre_cpu.units, 64 * 64);
}

/// The first phase: the extents runs, then the bands, into an assembler of every frame.
fn assert_first_phase(planner: &AutoPlanner, first: &PhaseSpec, frames: &[i64]) {
    assert_eq!((first.kind, first.jobs), (PhaseKind::Estimate, 8 + 2 * 2));
    let n_ext = planner.plan().extents.len();
    assert!(
        first.tasks[..n_ext]
            .iter()
            .all(|t| t.output == Output::Extents)
    );
    assert!(
        first.tasks[n_ext..]
            .iter()
            .all(|t| t.output == Output::Frames)
    );
    assert!(
        first.tasks[..n_ext]
            .iter()
            .all(|t| t.args[0] == "+I/s/extents/main.pov")
    );
    assert_eq!(
        first.assembly,
        Assembly::New {
            frames: frames.to_vec(),
            tasks: planner.plan().frame_tasks()
        }
    );
    assert_eq!(
        (first.finish, first.on_failure),
        (Finish::Keep, OnFailure::FallBackToComplete)
    );
}

/// A missing frame's extents is an error; an unbounded box leaves the frames to complete
/// rendering.
fn assert_extents_checked(planner: &AutoPlanner, frames: &[i64], id: &mut dyn FnMut() -> usize) {
    let early = planner.plan().early;
    let mut missing = planner.clone();
    let e = missing.extents(extents(&frames[early + 1..], |_| 0, 0.0));
    assert!(matches!(e, Err(PassError::NoExtents(3))), "{e:?}");
    let mut unbounded = planner.clone();
    unbounded
        .extents(extents(&frames[early..], |_| 0, -1e10))
        .unwrap();
    assert_eq!(
        unbounded.next(id),
        AutoNext::Complete {
            note: Some("auto: a dynamic object is unbounded".into())
        }
    );
}

/// The second phase: the low probes of the frames' `boxes`, numbered after the `used` ids of
/// the first phase, then the other frames, droppable.
fn assert_second_phase(planner: &AutoPlanner, second: &PhaseSpec, used: usize, boxes: usize) {
    assert_eq!(
        (second.kind, second.jobs),
        (PhaseKind::Estimate, 6),
        "complete's workers"
    );
    let ids: Vec<usize> = second.tasks[..2].iter().map(|t| t.task.id).collect();
    assert_eq!(
        ids,
        [used, used + 1],
        "numbered after the first phase's tasks"
    );
    assert_eq!(
        second.tasks[0].output,
        Output::Estimate { probe: Probe::Dark }
    );
    assert_eq!(
        second.tasks[1].output,
        Output::Estimate {
            probe: Probe::Bright
        }
    );
    assert!(second.tasks[0].args.contains(&"+W64".to_string()));
    assert_eq!(second.scenes.len(), 2);
    assert_eq!(second.scenes[0].boxes.len(), boxes);
    let rest: Vec<usize> = planner.plan().rest.iter().map(|t| t.id).collect();
    assert_eq!(second.droppable, rest);
    assert_eq!(
        (&second.assembly, second.finish),
        (&Assembly::Same, Finish::Done)
    );
}

#[test]
fn the_planner_probes_after_the_first_phase_chooses_mid_phase_then_hands_on() {
    let (anim, auto) = input(50, 256, 256);
    let frames = anim.frames.clone();
    let mut id = counter();
    let mut planner = AutoPlanner::new(&anim, &auto, None, &mut id);

    let first = run(planner.next(&mut id));
    assert_first_phase(&planner, &first, &frames);
    let used = first.tasks.len() + planner.plan().rest.len();
    let early = planner.plan().early;
    assert_extents_checked(&planner, &frames, &mut id);

    // The second phase: the low probes of the boxes, then the other frames, droppable.
    planner
        .extents(extents(&frames[early..], |_| 0, 0.0))
        .unwrap();
    let second = run(planner.next(&mut id));
    assert_second_phase(&planner, &second, used, frames.len() - early);

    // Without times, no estimate: complete rendering, announced.
    let mut untimed = planner.clone();
    let left = |f: &[i64]| f.len();
    let announce = untimed.choose(&Mask::new(64, 64), &left);
    assert!(!announce.incremental && !announce.drop);
    assert!(
        matches!(&announce.note, PlanNote::NotIncremental { why } if why.contains("no CPU times"))
    );
    assert_eq!(untimed.next(&mut id), AutoNext::Complete { note: None });

    // The times handed back make the estimate.
    let mut times = FrameTimes::default();
    let mut probe_cpu = Rate::default();
    for b in &planner.plan().band_tasks.clone() {
        planner.frame_done(b, Some(1.0));
        times.frame_done(b, Some(1.0));
    }
    let probes: Vec<Task> = second.tasks[..2].iter().map(|t| t.task.clone()).collect();
    for p in &probes {
        planner.probe_done(p, Some(0.5));
        probe_cpu.add(0.5, p.weight);
    }
    planner.probe_done(&probes[0], None);
    let estimate = Estimate {
        window: anim.window,
        block: 32,
        bands: planner.plan().bands.clone(),
    };
    let marked = low_marks(0..64, 2..5);
    let want = estimate
        // 48 frames left: those being rendered by complete rendering's workers too, which
        // the choice stops.
        .choose(&marked, &times, probe_cpu, 48, None, None)
        .expect("an estimate");
    assert!(want.incremental, "{want:?}");
    let announce = planner.choose(&marked, &left);
    assert_eq!(
        announce,
        Announce {
            incremental: true,
            note: PlanNote::Auto { why: want.why },
            jobs: 8,
            drop: true
        }
    );
    // The first phase's extents runs fit the cost model: 3 s of wall time, 1 of it
    // start-up, for each run's frames.
    let runs: Vec<Task> = planner
        .plan()
        .extents
        .iter()
        .map(|e| e.task.clone())
        .collect();
    let took: BTreeMap<usize, Took> = (runs.iter())
        .map(|t| {
            (
                t.id,
                Took {
                    wall: 3.0,
                    core: 0.1,
                },
            )
        })
        .collect();
    planner.took(&took, 1.0);
    let mut cost = CostModel::default();
    cost.fit_extents(&runs, &took, 1.0);
    assert_eq!(cost.frame_wall.units, (frames.len() - early) as u64);
    // The frames the estimate did not write are left to the incremental mode, with the
    // extents and that cost model.
    planner.written(vec![1, 2, 3]);
    assert_eq!(
        planner.next(&mut id),
        AutoNext::Incremental {
            frames: (4..=50).collect(),
            known: Some(Known {
                extents: extents(&frames[early..], |_| 0, 0.0),
                cost,
            }),
        }
    );
}
