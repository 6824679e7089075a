//! Across ranks over MPI (cargo feature `mpi`, run by `ci/test-mpi`): `mpirun -n 3
//! --oversubscribe pipov render ...` on this one machine (rank 0 the manager, ranks 1 and 2
//! workers, `--jobs` pinned per worker rank since the ranks share the cores), every mode's
//! frames equal to stock `+WT1`'s.
#![cfg(feature = "mpi")]

mod common;

use std::path::Path;
use std::process::Command;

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
}

/// The report counts the tasks the worker ranks carried out: every one succeeded, and both
/// worker ranks took some (the pool's workers are slots on them).
#[test]
fn both_worker_ranks_render() {
    let done = across("scenes/demo", Mode::Complete)
        .args(&["+W160", "+H120", "+KFF8"])
        .same_as_stock();
    // Two slots on each of the two worker ranks: 0 and 1 on rank 1, 2 and 3 on rank 2.
    let ranks = worker_ranks(done.report(), 2);
    assert_eq!(ranks, [1, 2].into(), "{}", done.report()["tasks"]);
}

/// `pipov render orbit.ini +KFF4` under `mpirun -n 3`, its POV-Ray the stand-in that injects
/// `fault` the first `times` attempts (tests/faults.rs).
fn fault_run(d: &Path, fault: &str, times: u32, extra: &[&str]) -> std::process::Output {
    let state = d.join(format!("state-{fault}-{times}"));
    std::fs::create_dir_all(&state).unwrap();
    let fake = repo().join("tests/support/fault-povray");
    let povray = format!("--povray={}", fake.display());
    let mut args = vec!["render", "orbit.ini", "+KFF4", "--jobs", "2", &povray];
    args.extend_from_slice(extra);
    let launcher = mpirun("3");
    Command::new(launcher[0])
        .args(&launcher[1..])
        .arg(pipov_bin())
        .args(&args)
        .current_dir(d)
        .env("FAULT", fault)
        .env("FAULT_TIMES", times.to_string())
        .env("FAULT_STATE", &state)
        .output()
        .unwrap()
}

#[test]
fn a_crashed_worker_is_retried_across_ranks() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let r = fault_run(d, "crash", 1, &[]);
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
    let r = fault_run(d, "crash", 1000, &["--attempts", "2"]);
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
    let launcher = mpirun("3");
    let r = Command::new(launcher[0])
        .args(&launcher[1..])
        .arg(pipov_bin())
        .args([
            "render",
            "orbit.ini",
            "+KFF12",
            "--mode",
            "complete",
            "--jobs",
            "1",
        ])
        .args([povray.as_str(), report_arg.as_str()])
        .current_dir(d)
        .env("SLOW_RANK", "2")
        .env("SLOW_SECONDS", "1.5")
        .output()
        .unwrap();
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
    let launcher = mpirun("3");
    let r = Command::new(launcher[0])
        .args(&launcher[1..])
        .arg(pipov_bin())
        .args([
            "render",
            "orbit.ini",
            "+KFF4",
            "--jobs",
            "1",
            povray.as_str(),
        ])
        .current_dir(d)
        .env("OTHER_RANK", "2")
        .output()
        .unwrap();
    assert!(!r.status.success());
    let text = stderr(&r);
    assert!(text.contains("rank 2 on "), "{text}");
    assert!(
        text.contains("POV-Ray 3.8.0") && text.contains("POV-Ray 3.7"),
        "{text}"
    );
    assert!(images(d).is_empty(), "{:?}", images(d));
}
