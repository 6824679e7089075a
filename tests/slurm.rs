//! pipov as a Slurm job (cargo feature `mpi`, run by `ci/test-slurm`, which starts a one-node
//! Slurm cluster of this machine and sets `SLURM_CONF`): `sbatch` runs
//! tests/support/pipov.sbatch, whose `srun --mpi=pmix` starts three ranks (the manager and two
//! worker ranks, `--jobs 2` each), and every frame equals stock `+WT1`'s; `srun` alone does
//! the same. Without a Slurm to submit to every test fails, saying so: none is skipped.
#![cfg(feature = "mpi")]

mod common;

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

use common::*;

/// Fails the test unless Slurm answers and its node can run jobs.
fn slurm_up() {
    let conf = std::env::var("SLURM_CONF")
        .map_or("SLURM_CONF unset".into(), |c| format!("SLURM_CONF={c}"));
    let no = |why: String| -> ! {
        panic!("no Slurm to submit to ({conf}): {why}; ci/test-slurm starts one")
    };
    let out = match Command::new("sinfo").args(["-h", "-o", "%T"]).output() {
        Ok(o) => o,
        Err(e) => no(format!("cannot run sinfo: {e}")),
    };
    let state = String::from_utf8_lossy(&out.stdout).trim().to_string();
    if !out.status.success() {
        no(format!("sinfo failed: {}", stderr(&out)));
    }
    let ready = ["idle", "mixed", "allocated", "completing"];
    if !ready.contains(&state.as_str()) {
        no(format!("the node is {state:?}"));
    }
}

fn support(name: &str) -> String {
    repo()
        .join("tests/support")
        .join(name)
        .display()
        .to_string()
}

/// A case whose pipov runs as a batch job: `sbatch --wait pipov.sbatch pipov render ...`.
fn by_sbatch(scene: &str, mode: Mode) -> Case {
    slurm_up();
    Case::scene(scene)
        .under(&[&support("sbatch-wait"), &support("pipov.sbatch")])
        .jobs(&["2"])
        .mode(mode)
        .stock_one_thread()
}

/// Slurm's record of the one batch job submitted from `dir`, on one line: `slurm-ID.job`,
/// written there by sbatch-wait as the job ended.
fn job_record(dir: &Path) -> String {
    let records: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("slurm-") && n.ends_with(".job"))
        .collect();
    assert_eq!(
        records.len(),
        1,
        "one job in {}: {records:?}",
        dir.display()
    );
    std::fs::read_to_string(dir.join(&records[0])).unwrap()
}

/// The job completed with exit code 0, as a batch job, on the one node.
fn assert_completed(dir: &Path) {
    let job = job_record(dir);
    for field in [
        "JobState=COMPLETED",
        "ExitCode=0:0",
        "BatchFlag=1",
        "NumNodes=1",
    ] {
        assert!(job.contains(field), "{field} not in {job}");
    }
}

/// Both worker ranks carried out tasks (not one pipov per rank: a plain run has no rank 2).
fn assert_both_ranks(report: &serde_json::Value) {
    let ranks = worker_ranks(report);
    assert_eq!(ranks, BTreeSet::from([1, 2]), "{}", report["workers"]);
}

#[test]
fn demo_complete_by_sbatch() {
    let done = by_sbatch("scenes/demo", Mode::Complete)
        .args(&["+W160", "+H120", "+KFF6"])
        .same_as_stock();
    assert_completed(done.copy.path());
    assert_both_ranks(done.report());
}

#[test]
fn orbit_incremental_by_sbatch() {
    let done = by_sbatch("scenes/test/orbit", Mode::Incremental)
        .ini("orbit.ini")
        .args(&["+KFF4"])
        .expect(Expect::Incremental)
        .same_as_stock();
    assert_completed(done.copy.path());
    assert_both_ranks(done.report());
}

/// `srun` alone makes its own allocation and starts the three ranks.
#[test]
fn demo_complete_by_srun() {
    slurm_up();
    let done = Case::scene("scenes/demo")
        .args(&["+W160", "+H120", "+KFF8"])
        .under(&[
            "srun",
            "--mpi=pmix",
            "--ntasks=3",
            "--overcommit",
            "--cpu-bind=none",
        ])
        .jobs(&["2"])
        .mode(Mode::Complete)
        .stock_one_thread()
        .same_as_stock();
    assert_both_ranks(done.report());
}

/// A pipov run that fails fails its job: sbatch --wait says so, the job's output has pipov's
/// message, Slurm records the job as failed, and no rank is left waiting.
#[test]
fn a_failing_run_fails_its_job() {
    slurm_up();
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let bin = pipov_bin();
    let r = Command::new(support("sbatch-wait"))
        .arg(support("pipov.sbatch"))
        .arg(&bin)
        .args(["render", "missing.ini", "--jobs", "1"])
        .current_dir(d)
        .output()
        .unwrap();
    assert!(!r.status.success(), "{}", stderr(&r));
    let text = stderr(&r);
    assert!(text.contains("cannot read ini file missing.ini"), "{text}");
    let job = job_record(d);
    assert!(job.contains("JobState=FAILED"), "{job}");
    assert!(!job.contains("ExitCode=0:0"), "{job}");
    assert!(images(d).is_empty(), "{:?}", images(d));
}

/// Farm tasks as Slurm job arrays (docs/FARM.md): `pipov plan`, then for each stage
/// `sbatch --wait --array=$(pipov status --ids DIR)` of tests/support/pipov-task.sbatch and
/// `pipov plan --next` (branching on its exit code), then `pipov assemble`: every frame equals
/// stock `+WT1`'s, in complete and incremental modes.
fn farm_by_sbatch_array(scene: &str, args: &[&str], mode: &str) {
    slurm_up();
    let dir = copy_scene(scene);
    let d = dir.path();
    let bin = pipov_bin();
    let mut plan = vec!["plan", "--tasks", "tasks", "--count", "2", "--mode", mode];
    plan.extend_from_slice(args);
    let p = pipov(d, &plan);
    assert!(p.status.success(), "plan: {}", stderr(&p));
    let mut stages = 0;
    loop {
        stages += 1;
        assert!(stages <= 20, "more than 20 stages");
        let ids = pipov(d, &["status", "--ids", "tasks"]);
        let ids = String::from_utf8_lossy(&ids.stdout).trim().to_string();
        assert!(!ids.is_empty(), "a stage without tasks");
        let r = Command::new("sbatch")
            .args(["--wait", "--parsable", &format!("--array={ids}")])
            .arg(support("pipov-task.sbatch"))
            .arg(&bin)
            .arg(d.join("tasks"))
            .current_dir(d)
            .output()
            .unwrap();
        let logs: String = (std::fs::read_dir(d).unwrap())
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "out"))
            .map(|p| std::fs::read_to_string(p).unwrap_or_default())
            .collect();
        assert!(r.status.success(), "sbatch: {}{logs}", stderr(&r));
        // As docs/FARM.md's loop: 0 is the next stage or every result in (no ids left), 75
        // tasks to run again, anything else the end.
        let next = pipov(d, &["plan", "--next", "tasks"]);
        assert!(
            matches!(next.status.code(), Some(0 | 75)),
            "plan --next: {}",
            stderr(&next)
        );
        let left = pipov(d, &["status", "--ids", "tasks"]);
        if next.status.success() && String::from_utf8_lossy(&left.stdout).trim().is_empty() {
            break;
        }
    }
    let a = pipov(d, &["assemble", "tasks", "--quiet"]);
    assert!(a.status.success(), "assemble: {}", stderr(&a));
    let mut stock_args = vec![];
    stock_args.extend_from_slice(args);
    let s = stock(d, &stock_args, &d.join("stock"), true);
    assert!(s.status.success(), "stock: {}", stderr(&s));
    let ours = d.join("ours");
    std::fs::create_dir(&ours).unwrap();
    for f in images(d) {
        std::fs::rename(d.join(&f), ours.join(&f)).unwrap();
    }
    assert!(!images(&ours).is_empty());
    assert_same_frames(&ours, &d.join("stock"));
    if mode == "incremental" {
        assert!(stages >= 3, "{stages} stage(s)");
    }
}

#[test]
fn farm_tasks_complete_by_sbatch_array() {
    farm_by_sbatch_array("scenes/test/orbit", &["orbit.ini", "+KFF6"], "complete");
}

#[test]
fn farm_tasks_incremental_by_sbatch_array() {
    farm_by_sbatch_array("scenes/test/orbit", &["orbit.ini", "+KFF6"], "incremental");
}
