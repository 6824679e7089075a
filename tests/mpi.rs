//! Across ranks over MPI (cargo feature `mpi`, run by `ci/test-mpi`): `mpirun -n 3
//! --oversubscribe pipov render ...` on this one machine (rank 0 the manager, ranks 1 and 2
//! workers, `--jobs` pinned per worker rank since the ranks share the cores), every mode's
//! frames equal to stock `+WT1`'s.
#![cfg(feature = "mpi")]

mod common;

use std::ffi::OsString;
use std::path::Path;
use std::process::{Child, Command, Output};
use std::time::{Duration, Instant};

use common::*;

/// `mpirun` with `ranks` ranks on this machine, as root too (the CI machine's user).
fn mpirun(ranks: &str) -> Vec<&str> {
    vec![
        "mpirun",
        "--allow-run-as-root",
        "--oversubscribe",
        "--bind-to",
        "none",
        "-n",
        ranks,
    ]
}

fn across(scene: &str, mode: Mode) -> Case {
    Case::scene(scene)
        .under(&mpirun("3"))
        .jobs(&["2"])
        .mode(mode)
        .stock_one_thread()
}

cases! {
    demo_complete: across("scenes/demo", Mode::Complete).args(&["+W160", "+H120", "+KFF6"]);
    demo_incremental: across("scenes/demo", Mode::Incremental)
        .args(&["+W160", "+H120", "+KFF6"])
        .expect(Expect::Incremental);
    demo_auto: across("scenes/demo", Mode::Auto).args(&["+W160", "+H120", "+KFF8"]);
    still_single: across("scenes/test/still", Mode::Single)
        .ini("still.pov")
        .args(&["+W96", "+H72"]);
    orbit_incremental: across("scenes/test/orbit", Mode::Incremental)
        .ini("orbit.ini")
        .args(&["+KFF4"]);
    // The paper's scenes, small (as tests/incremental.rs renders them locally).
    papers_balls_incremental: across("scenes/balls", Mode::Incremental)
        .ini("balls-small.ini")
        .expect(Expect::Incremental);
    papers_magglass_incremental: across("scenes/magglass", Mode::Incremental)
        .ini("magglass-small.ini")
        .expect(Expect::Incremental);
    papers_swing_incremental: across("scenes/swing", Mode::Incremental)
        .ini("swing-small.ini")
        .expect(Expect::Incremental);
    papers_balls_complete: across("scenes/balls", Mode::Complete).ini("balls-small.ini");
    papers_swing_auto: across("scenes/swing", Mode::Auto).ini("swing-small.ini");
    // The stability matrix's cases that tests/incremental.rs renders incrementally, and two
    // of its fallbacks.
    mirror_only: matrix("mirror-only");
    glass_only: matrix("glass-only");
    far_shadow_point: matrix("far-shadow-point");
    far_shadow_area: matrix("far-shadow-area");
    texture_change: matrix("texture-change");
    macro_motion: matrix("macro-motion");
    while_motion: matrix("while-motion");
    include_motion: matrix("include-motion");
    one_frame: matrix("one-frame");
    no_shadow: matrix("no-shadow");
    no_reflection: matrix("no-reflection");
    no_image: matrix("no-image");
    fog: matrix("fog");
    direct_only: matrix("direct-only");
    reads_data: matrix("reads-data");
    library_path_include: matrix("library-path-include");
    uncalled_macro_fopen: matrix("uncalled-macro-fopen");
    moving_camera_falls_back: Case::matrix("moving-camera")
        .under(&mpirun("3"))
        .jobs(&["2"])
        .mode(Mode::Incremental)
        .expect(Expect::Complete("camera"));
    radiosity_falls_back: Case::matrix("radiosity")
        .under(&mpirun("3"))
        .jobs(&["2"])
        .mode(Mode::Incremental)
        .stock_one_thread()
        .expect(Expect::Complete("radiosity"));
}

/// A case of the stability matrix, incremental across the ranks.
fn matrix(name: &str) -> Case {
    Case::matrix(name)
        .under(&mpirun("3"))
        .jobs(&["2"])
        .mode(Mode::Incremental)
        .expect(Expect::Incremental)
}

/// The report counts the tasks the worker ranks carried out: every one succeeded, and both
/// worker ranks took some (the pool's workers are slots on them).
#[test]
fn both_worker_ranks_render() {
    let done = across("scenes/demo", Mode::Complete)
        .args(&["+W160", "+H120", "+KFF8"])
        .same_as_stock();
    assert_eq!(
        worker_ranks(done.report()),
        [1, 2].into(),
        "{}",
        done.report()
    );
    // The phase ran on both ranks' slots: --jobs 2 on each.
    assert_eq!(done.report()["jobs"], 4);
    // Per worker rank and per host: every task ran on rank 1 or 2, on this one host.
    let report = done.report();
    let tasks = report["tasks"].as_array().unwrap();
    let total: u64 = (report["workers"].as_array().unwrap().iter())
        .map(|w| w["tasks"].as_u64().unwrap())
        .sum();
    assert_eq!(total as usize, tasks.len());
    let hosts = report["hosts"].as_array().unwrap();
    assert_eq!(hosts.len(), 1, "{hosts:?}");
    assert_eq!(hosts[0]["workers"], 2);
    assert!(hosts[0]["busy_seconds"].as_f64().unwrap() > 0.0);
}

#[test]
fn a_crashed_worker_is_retried_across_ranks() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let r = fault_run(&mpirun("3"), d, "crash", 1, &[]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(stderr(&r).contains("retrying"), "{}", stderr(&r));
    let s = stock(d, &["orbit.ini", "+KFF4"], &d.join("stock"), true);
    assert!(s.status.success());
    assert_same_frames(d, &d.join("stock"));
}

#[test]
fn a_worker_that_keeps_crashing_fails_the_run_cleanly_across_ranks() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    std::fs::write(d.join("orbit2.png"), b"an earlier frame").unwrap();
    let r = fault_run(&mpirun("3"), d, "crash", 1000, &["--attempts", "2"]);
    assert!(!r.status.success(), "{}", stderr(&r));
    let text = stderr(&r);
    assert!(text.contains("frame 1"), "{text}");
    assert!(text.contains("signal 11"), "{text}");
    assert_eq!(
        std::fs::read(d.join("orbit2.png")).unwrap(),
        b"an earlier frame"
    );
    assert!(leftovers(d).is_empty(), "{:?}", leftovers(d));
}

/// Heterogeneous workers: POV-Ray on rank 2 starts 1.5 s late (a slower machine); the ranks
/// ask for tasks as they finish, so rank 1 carries out more of them, and the frames are stock's.
#[test]
fn a_slower_rank_takes_fewer_tasks() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let slow = repo().join("tests/support/slow-rank-povray");
    let povray = format!("--povray={}", slow.display());
    let report = d.join("report.json");
    let report_arg = format!("--report={}", report.display());
    let r = pipov_under(
        &mpirun("3"),
        d,
        &[
            "render",
            "orbit.ini",
            "+KFF12",
            "--mode",
            "complete",
            "--jobs",
            "1",
            &povray,
            &report_arg,
        ],
        &[("SLOW_RANK", "2"), ("SLOW_SECONDS", "1.5")],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let s = stock(d, &["orbit.ini", "+KFF12"], &d.join("stock"), true);
    assert!(s.status.success());
    assert_same_frames(d, &d.join("stock"));
    // One slot on each worker rank: worker 0 is rank 1's, worker 1 rank 2's.
    let rep = read_report(&report);
    let tasks = rep["tasks"].as_array().unwrap();
    let on = |w: u64| {
        tasks
            .iter()
            .filter(|t| t["worker"].as_u64() == Some(w))
            .count()
    };
    assert!(
        on(0) > on(1),
        "rank 1 {} tasks, rank 2 {}: {rep}",
        on(0),
        on(1)
    );
    assert!(on(1) > 0, "the slower rank took no task: {rep}");
}

/// A worker rank whose POV-Ray is another version is refused before anything renders, naming
/// the rank, its host and both versions; no frame is written.
#[test]
fn a_rank_with_another_povray_is_refused() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let other = repo().join("tests/support/other-version-povray");
    let povray = format!("--povray={}", other.display());
    let r = pipov_under(
        &mpirun("3"),
        d,
        &["render", "orbit.ini", "+KFF4", "--jobs", "1", &povray],
        &[("OTHER_RANK", "2")],
    );
    assert!(!r.status.success());
    let text = stderr(&r);
    assert!(text.contains("rank 2 on "), "{text}");
    assert!(
        text.contains("POV-Ray 3.8.0") && text.contains("POV-Ray 3.7"),
        "{text}"
    );
    assert!(images(d).is_empty(), "{:?}", images(d));
}

/// Rank 2 reads another copy of the scene file (a bind mount in a mount namespace of its own,
/// as another host would): refused before anything renders, naming the file, the rank and its
/// host. Needs root for the mount, as in CI.
#[test]
fn a_rank_that_reads_other_scene_files_is_refused() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path().canonicalize().unwrap();
    let scene = d.join("orbit.pov");
    let other = d.join("other.pov");
    let text = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(&other, format!("{text}\n// edited on another host\n")).unwrap();
    let r = under_mpirun_rank2_mounting(
        &d,
        "mount --bind \"$1\" \"$2\"",
        &[&other, &scene],
        &["render", "orbit.ini", "+KFF4", "--jobs", "1"],
        &[],
    );
    assert!(!r.status.success());
    let text = stderr(&r);
    let want = format!("rank 2 on {} reads another {}", hostname(), scene.display());
    assert!(text.contains(&want), "{want}: {text}");
    assert!(images(&d).is_empty(), "{:?}", images(&d));
}

/// pipov with `args` in `d` under `mpirun -n 3`, every rank with `env` added to its
/// environment; rank 2 in a mount namespace of its own (another host's view of the files), where
/// the shell command `mount` runs first with `mount_args` as `$1`, `$2`, ...
/// `env` goes to pipov (by `env K=V`), not to `mpirun`: MPI's own session directory (under
/// mpirun's `TMPDIR`) must stay visible to rank 2, as a host's own is to its ranks.
fn under_mpirun_rank2_mounting(
    d: &Path,
    mount: &str,
    mount_args: &[&Path],
    args: &[&str],
    env: &[(&str, &Path)],
) -> Output {
    let pipov = pipov_bin();
    let launcher = mpirun("2");
    let shift = mount_args.len();
    let mut command = vec![OsString::from("env")];
    for (k, v) in env {
        let mut kv = OsString::from(format!("{k}="));
        kv.push(v);
        command.push(kv);
    }
    command.push(pipov.into());
    command.extend(args.iter().map(OsString::from));
    Command::new(launcher[0])
        .args(&launcher[1..])
        .args(&command)
        .args([":", "-n", "1", "unshare", "--mount", "sh", "-c"])
        .arg(format!("{mount} && shift {shift} && exec \"$@\""))
        .arg("sh")
        .args(mount_args)
        .args(&command)
        .current_dir(d)
        .output()
        .unwrap()
}

fn hostname() -> String {
    let out = Command::new("hostname").output().unwrap();
    String::from_utf8_lossy(&out.stdout).trim().to_string()
}

/// pipov's arguments of the demo run that tests stop halfway.
const DEMO: [&str; 10] = [
    "render", "demo.ini", "+W160", "+H120", "+KFF24", "--mode", "complete", "--jobs", "1",
    "--quiet",
];

/// `mpirun -n 3 pipov render demo.ini +W160 +H120 +KFF24 --mode complete --jobs 1` and `extra`
/// in `d`, started; returns once `frames` frames are on disk.
fn demo_under_way(d: &Path, frames: usize, extra: &[&str]) -> Child {
    let launcher = mpirun("3");
    let child = Command::new(launcher[0])
        .args(&launcher[1..])
        .arg(pipov_bin())
        .args(DEMO)
        .args(extra)
        .current_dir(d)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while images(d).len() < frames && t0.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(20));
    }
    child
}

/// The frames in `d` equal stock's of the same name (rendered into `d/stock`), and there are
/// `at_least` of them and not every one of the 24.
fn frames_so_far_are_stocks(d: &Path, at_least: usize) {
    let kept = images(d);
    assert!(kept.len() >= at_least && kept.len() < 24, "{kept:?}");
    let s = stock(
        d,
        &["demo.ini", "+W160", "+H120", "+KFF24"],
        &d.join("stock"),
        true,
    );
    assert!(s.status.success());
    for name in &kept {
        let c = pipov::image::compare(&d.join(name), &d.join("stock").join(name)).unwrap();
        assert_eq!(c.differing_pixels, 0, "{name}: {c:?}");
        assert!(c.chunk_differences.is_empty(), "{name}: {c:?}");
    }
}

/// The pipov process of MPI rank `rank` among the processes in `d`.
fn rank_process(d: &Path, rank: u32) -> Option<i32> {
    let want = format!("OMPI_COMM_WORLD_RANK={rank}");
    processes_in(d).into_iter().find_map(|pid| {
        let comm = std::fs::read_to_string(format!("/proc/{pid}/comm")).ok()?;
        let env = std::fs::read(format!("/proc/{pid}/environ")).ok()?;
        let has = env.split(|&b| b == 0).any(|v| v == want.as_bytes());
        (comm.trim() == "pipov" && has).then(|| pid.parse().ok())?
    })
}

/// A worker rank killed in the middle (its host lost): OpenMPI ends the job, the run fails
/// saying which rank, every POV-Ray stops, and the frames committed before stay, whole and
/// stock's.
#[test]
fn a_lost_rank_ends_the_run_and_the_committed_frames_stay() {
    let dir = copy_scene("scenes/demo");
    let d = dir.path().canonicalize().unwrap();
    let child = demo_under_way(&d, 3, &[]);
    lose_rank_2(&d, child);
    std::thread::sleep(Duration::from_millis(300));
    assert!(processes_in(&d).is_empty(), "{:?}", processes_in(&d));
    frames_so_far_are_stocks(&d, 3);
    a_later_run_goes_on(&d);
}

/// Kill worker rank 2 of the run `child` in `d` (its host lost): the run fails, saying which
/// rank.
fn lose_rank_2(d: &Path, child: Child) {
    let rank2 = rank_process(d, 2).expect("rank 2 runs");
    unsafe {
        libc::kill(rank2, libc::SIGKILL);
    }
    let out = child.wait_with_output().unwrap();
    assert!(!out.status.success());
    let text = stderr(&out);
    assert!(text.contains("rank 2"), "{text}");
}

/// `--resume` after a lost worker rank: the first run, killed halfway as above, recorded the
/// frames it committed; the resumed run (across the ranks again) keeps exactly those, rendering
/// none of them again, renders the rest, and every frame is stock `+WT1`'s.
#[test]
fn a_run_that_lost_a_rank_resumes_to_stock_s_frames() {
    let dir = copy_scene("scenes/demo");
    let d = dir.path().canonicalize().unwrap();
    let child = demo_under_way(&d, 6, &["--resume"]);
    // The manifest is written at most every second: wait until it records some frames.
    let t0 = Instant::now();
    while recorded_frames(&d).len() < 6 && t0.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(20));
    }
    lose_rank_2(&d, child);
    let committed = recorded_frames(&d);
    assert!(
        committed.len() >= 6 && committed.len() < 24,
        "{committed:?}"
    );
    let report = d.join("resumed.json");
    let report_arg = format!("--report={}", report.display());
    let r = pipov_under(
        &mpirun("3"),
        &d,
        &[&DEMO[..], &["--resume", &report_arg]].concat(),
        &[],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let rep = read_report(&report);
    let kept: Vec<i64> = (rep["kept"].as_array().unwrap().iter())
        .map(|f| f.as_i64().unwrap())
        .collect();
    assert_eq!(kept, committed, "kept: {}", rep["kept"]);
    let mut rendered: Vec<i64> = (rep["frames"].as_array().unwrap().iter())
        .map(|f| f["frame"].as_i64().unwrap())
        .collect();
    rendered.sort();
    let mut all = [&kept[..], &rendered[..]].concat();
    all.sort();
    assert_eq!(all, (1..=24).collect::<Vec<_>>(), "rendered {rendered:?}");
    // No task of the resumed run renders a kept frame.
    for t in rep["tasks"].as_array().unwrap() {
        let (first, last) = (t["frames"]["first"].as_i64(), t["frames"]["last"].as_i64());
        let (first, last) = (first.unwrap(), last.unwrap());
        assert!(
            !kept.iter().any(|k| (first..=last).contains(k)),
            "task {t} renders a kept frame"
        );
    }
    assert!(worker_ranks(&rep).contains(&2), "{}", rep["workers"]);
    let s = stock(
        &d,
        &["demo.ini", "+W160", "+H120", "+KFF24"],
        &d.join("stock"),
        true,
    );
    assert!(s.status.success());
    assert_same_frames(&d, &d.join("stock"));
}

/// After mpirun ended the job, as after `kill -9` of pipov: no temporary under a frame's
/// name, at most the state directory, which the next run reads; with `+C` it renders the
/// rest, all of it stock's, and leaves nothing behind.
fn a_later_run_goes_on(d: &Path) {
    let left = leftovers(d);
    assert!(left.iter().all(|n| n == ".pipov"), "{left:?}");
    let r = pipov(d, &["render", "demo.ini", "+W160", "+H120", "+KFF24", "+C"]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(leftovers(d).is_empty(), "{:?}", leftovers(d));
    assert_same_frames(d, &d.join("stock"));
}

/// Ctrl-C on `mpirun`: every rank and every POV-Ray stops, and the frames finished before it
/// stay, whole and stock's. OpenMPI 4.1 kills the ranks a few milliseconds after it stops
/// them (measured), so pipov cannot clean up: the next run does, as after `kill -9`.
#[test]
fn ctrl_c_on_mpirun_stops_every_povray() {
    let dir = copy_scene("scenes/demo");
    let d = dir.path().canonicalize().unwrap();
    let child = demo_under_way(&d, 3, &[]);
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    let out = child.wait_with_output().unwrap();
    assert!(!out.status.success());
    std::thread::sleep(Duration::from_millis(300));
    assert!(processes_in(&d).is_empty(), "{:?}", processes_in(&d));
    frames_so_far_are_stocks(&d, 3);
    a_later_run_goes_on(&d);
}

/// Rank 2 does not see the manager's scratch directory (an empty file system over `TMPDIR` in a
/// mount namespace of its own, as on a host that does not share it): the manager sends it the
/// pass scenes, and it renders its share of every phase without a failed attempt; the frames
/// are stock's.
#[test]
fn a_rank_that_does_not_share_tmpdir_gets_the_scratch_files() {
    let dir = copy_scene("scenes/demo");
    let d = dir.path().canonicalize().unwrap();
    let tmp = d.join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let report = d.join("report.json");
    let report_arg = format!("--report={}", report.display());
    let args = [
        "render",
        "demo.ini",
        "+W160",
        "+H120",
        "+KFF6",
        "--mode",
        "incremental",
        "--jobs",
        "2",
        &report_arg,
    ];
    let r = under_mpirun_rank2_mounting(
        &d,
        "mount -t tmpfs tmpfs \"$1\"",
        &[&tmp],
        &args,
        &[("TMPDIR", &tmp)],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let rep = read_report(&report);
    assert_eq!(worker_ranks(&rep), [1, 2].into(), "{}", rep["workers"]);
    for w in rep["workers"].as_array().unwrap() {
        assert_eq!(
            w["attempts"], w["tasks"],
            "a failed attempt: {}",
            rep["workers"]
        );
    }
    assert!(phases(&rep).contains(&"windows"), "{:?}", phases(&rep));
    let s = stock(
        &d,
        &["demo.ini", "+W160", "+H120", "+KFF6"],
        &d.join("stock"),
        true,
    );
    assert!(s.status.success());
    assert_same_frames(&d, &d.join("stock"));
}
