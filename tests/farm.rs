//! Farm tasks (issue 16, docs/FARM.md): `pipov plan` writes a task directory, `xargs -P3` runs
//! its command lines stage by stage (`pipov plan --next` between stages), `pipov assemble` writes
//! the frames, and every frame equals stock `+WT1`'s, in complete, incremental, auto and
//! single-image modes. A stage not ready exits 75; a missing or edited result is listed by task
//! with its command and no frame is written; a plan edited by hand (a shell-out, a path outside
//! the directories, a changed digest, a changed task) is refused naming what, and runs nothing.
//! A result belongs to one plan; a task whose result is whole exits 0 whatever the plan's state;
//! a scene error stops every command that waits for it with exit 1 (75 is only for what can
//! still become ready); the command lines never name what the plan says the binary is.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::*;

/// `pipov plan ARGS --tasks tasks --count 3` in `d`.
fn plan(d: &Path, args: &[&str]) -> Output {
    let mut a = vec!["plan", "--tasks", "tasks", "--count", "3"];
    a.extend_from_slice(args);
    pipov(d, &a)
}

/// Run the current stage's command lines as a farm would: `xargs -P3 -L1 env` (each line's
/// words run as a command, without a shell).
fn run_stage(d: &Path) -> Output {
    run_stage_of(d, "tasks")
}

/// [`run_stage`] of the task directory `tasks` in `d`.
fn run_stage_of(d: &Path, tasks: &str) -> Output {
    let tasks = std::fs::File::open(d.join(tasks).join("tasks.txt")).unwrap();
    Command::new("xargs")
        .args(["-P3", "-L1", "env"])
        .current_dir(d)
        .stdin(tasks)
        .output()
        .unwrap()
}

/// Plan, every stage through xargs, assemble: the stages' phases.
fn farm(d: &Path, args: &[&str]) -> Vec<String> {
    let p = plan(d, args);
    assert!(p.status.success(), "plan: {}", stderr(&p));
    finish(d, "tasks");
    let a = pipov(d, &["assemble", "tasks", "--quiet"]);
    assert!(a.status.success(), "assemble: {}", stderr(&a));
    plan_json(d)["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["phase"].as_str().unwrap().to_string())
        .collect()
}

/// docs/FARM.md's loop over the task directory `tasks` in `d`, on exit codes: run the current
/// stage's lines, then `plan --next`: 0 is a new stage, or every result in once no task of the
/// last stage is left (`status --ids` says none); 75 is tasks without a result, run again; 1 is
/// the end.
fn finish(d: &Path, tasks: &str) {
    for _ in 0..20 {
        let x = run_stage_of(d, tasks);
        assert!(x.status.success(), "xargs: {}{}", stderr(&x), stdout(&x));
        let next = pipov(d, &["plan", "--next", tasks]);
        match next.status.code() {
            Some(0) => {
                let ids = pipov(d, &["status", "--ids", tasks]);
                assert!(ids.status.success(), "status --ids: {}", stderr(&ids));
                if stdout(&ids).trim().is_empty() {
                    assert!(stdout(&next).contains("every stage"), "{}", stdout(&next));
                    return;
                }
            }
            Some(75) => {}
            _ => panic!("plan --next: {}", stderr(&next)),
        }
    }
    panic!("more than 20 stages");
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn plan_json(d: &Path) -> serde_json::Value {
    read_report(&d.join("tasks/plan.json"))
}

/// The plan in `d` validates against docs/plan-schema.json.
fn assert_plan_valid(d: &Path) {
    let text = std::fs::read_to_string(repo().join("docs/plan-schema.json")).unwrap();
    let schema: serde_json::Value = serde_json::from_str(&text).unwrap();
    let v = jsonschema::validator_for(&schema).unwrap();
    let plan = plan_json(d);
    let errors: Vec<String> = (v.iter_errors(&plan))
        .map(|e| format!("{e} at {}", e.instance_path))
        .collect();
    assert!(errors.is_empty(), "{errors:#?}");
}

fn write_plan(d: &Path, plan: &serde_json::Value) {
    std::fs::write(d.join("tasks/plan.json"), plan.to_string()).unwrap();
}

/// The ids of stage `n`'s tasks (from 1).
fn stage_ids(d: &Path, n: usize) -> Vec<u64> {
    plan_json(d)["stages"][n - 1]["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["task"]["id"].as_u64().unwrap())
        .collect()
}

/// Stock `+WT1` frames of `args` in `d/stock`, compared with the frames in `d`.
fn check_against_stock(d: &Path, args: &[&str]) {
    let s = stock(d, args, &d.join("stock"), true);
    assert!(s.status.success(), "stock: {}", stderr(&s));
    let ours = d.join("ours");
    std::fs::create_dir(&ours).unwrap();
    for f in images(d) {
        std::fs::rename(d.join(&f), ours.join(&f)).unwrap();
    }
    assert!(!images(&ours).is_empty(), "no frames written");
    assert_same_frames(&ours, &d.join("stock"));
}

#[test]
fn complete_mode_through_xargs_equals_stock() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let phases = farm(d, &["orbit.ini", "--mode", "complete"]);
    assert_eq!(phases, ["complete"]);
    let tasks = std::fs::read_to_string(d.join("tasks/tasks.txt")).unwrap();
    assert_eq!(
        tasks,
        std::fs::read_to_string(d.join("tasks/tasks-1.txt")).unwrap()
    );
    // One command per task, naming this binary and the task directory.
    let first = tasks.lines().next().unwrap();
    assert!(
        first.starts_with(&pipov_bin().display().to_string()),
        "{first}"
    );
    assert!(
        first.contains(" task ") && first.contains("/tasks "),
        "{first}"
    );
    assert!(d.join("tasks/report.json").is_file());
    assert_plan_valid(d);
    check_against_stock(d, &["orbit.ini"]);
}

/// The held-out animation: the paper's Balls, small, rendered incrementally on the farm.
#[test]
fn incremental_mode_through_xargs_in_stages_equals_stock() {
    let dir = copy_scene("scenes/balls");
    let d = dir.path();
    let phases = farm(d, &["balls-small.ini", "--mode", "incremental"]);
    assert!(phases.len() >= 3, "{phases:?}");
    assert_eq!(phases[0], "extents");
    assert_eq!(phases.last().unwrap(), "windows");
    // Task ids are unique across stages; tasks.txt holds the last stage's.
    let mut all: Vec<u64> = (1..=phases.len()).flat_map(|n| stage_ids(d, n)).collect();
    let n = all.len();
    all.sort();
    all.dedup();
    assert_eq!(all.len(), n, "task ids repeat across stages");
    assert_eq!(
        std::fs::read_to_string(d.join("tasks/tasks.txt")).unwrap(),
        std::fs::read_to_string(d.join(format!("tasks/tasks-{}.txt", phases.len()))).unwrap()
    );
    assert_plan_valid(d);
    check_against_stock(d, &["balls-small.ini"]);
}

#[test]
fn auto_and_single_image_modes_through_xargs_equal_stock() {
    let dir = copy_scene("scenes/swing");
    let d = dir.path();
    let phases = farm(d, &["swing-small.ini"]);
    assert_eq!(phases[0], "estimate", "{phases:?}");
    assert_plan_valid(d);
    check_against_stock(d, &["swing-small.ini"]);

    let dir = copy_scene("scenes/test/still");
    let d = dir.path();
    let args = ["still.pov", "+W160", "+H120", "+A0.3"];
    let phases = farm(d, &args);
    assert_eq!(phases, ["single"]);
    assert!(stage_ids(d, 1).len() > 1, "the still is split into windows");
    check_against_stock(d, &args);
}

#[test]
fn a_stage_not_ready_exits_75_and_assemble_lists_what_is_missing() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let p = plan(d, &["orbit.ini", "--mode", "incremental"]);
    assert!(p.status.success(), "{}", stderr(&p));
    let stage1 = stage_ids(d, 1);
    let later = stage1.iter().max().unwrap() + 1;
    // A task of a stage not planned yet, and the next stage before this one is done.
    let t = pipov(d, &["task", "tasks", &later.to_string()]);
    assert_eq!(t.status.code(), Some(75), "{}", stderr(&t));
    assert!(stderr(&t).contains("plan --next"), "{}", stderr(&t));
    let first = stage1[0].to_string();
    let t = pipov(d, &["task", "tasks", &first]);
    assert!(t.status.success(), "{}", stderr(&t));
    let next = pipov(d, &["plan", "--next", "tasks"]);
    assert_eq!(next.status.code(), Some(75), "{}", stderr(&next));
    let missing = format!("task {}: no result", stage1[1]);
    assert!(stderr(&next).contains(&missing), "{}", stderr(&next));
    // Running a task twice is harmless.
    let again = pipov(d, &["task", "tasks", &first]);
    assert!(again.status.success(), "{}", stderr(&again));
    assert!(stdout(&again).contains("already"), "{}", stdout(&again));
    // Assemble lists every missing task with the command that runs it, and writes nothing.
    let a = pipov(d, &["assemble", "tasks"]);
    assert!(!a.status.success());
    let err = stderr(&a);
    for id in &stage1[1..] {
        assert!(err.contains(&format!("task {id}: no result")), "{err}");
        assert!(
            err.contains(&format!(" task {} {id})", d.join("tasks").display())),
            "{err}"
        );
    }
    assert!(images(d).is_empty(), "{:?}", images(d));
    let s = pipov(d, &["status", "tasks"]);
    assert!(s.status.success());
    let line = format!(
        "{} task(s): 1 done, 0 running, 0 failed, {} left",
        stage1.len(),
        stage1.len() - 1
    );
    assert!(stdout(&s).contains(&line), "{}", stdout(&s));
    let ids = pipov(d, &["status", "--ids", "tasks"]);
    let rest: Vec<String> = stage1[1..].iter().map(|i| i.to_string()).collect();
    assert_eq!(stdout(&ids).trim(), rest.join(","));
}

#[test]
fn an_edited_result_is_listed_and_rendered_again_before_any_frame_is_written() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let p = plan(d, &["orbit.ini", "--mode", "complete"]);
    assert!(p.status.success(), "{}", stderr(&p));
    assert!(run_stage(d).status.success());
    let id = stage_ids(d, 1)[2];
    let result = d.join(format!("tasks/results/{id}"));
    let png = (std::fs::read_dir(&result).unwrap())
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "png"))
        .unwrap();
    let mut bytes = std::fs::read(&png).unwrap();
    let k = bytes.len() - 20;
    bytes[k] ^= 1;
    std::fs::write(&png, &bytes).unwrap();
    let a = pipov(d, &["assemble", "tasks"]);
    assert!(!a.status.success());
    assert!(
        stderr(&a).contains(&format!("task {id}: ")),
        "{}",
        stderr(&a)
    );
    assert!(images(d).is_empty(), "{:?}", images(d));
    // The listed command replaces the bad result.
    let t = pipov(d, &["task", "tasks", &id.to_string()]);
    assert!(t.status.success(), "{}", stderr(&t));
    assert!(stdout(&t).contains("done"), "{}", stdout(&t));
    let a = pipov(d, &["assemble", "tasks", "--quiet"]);
    assert!(a.status.success(), "{}", stderr(&a));
    check_against_stock(d, &["orbit.ini"]);
}

/// Each edit of a plan, and the words its refusal must contain.
/// An edit of a plan.
type Edit = Box<dyn Fn(&mut serde_json::Value)>;

fn edits() -> Vec<(&'static str, Edit, &'static str)> {
    let arg = |a: &'static str| {
        Box::new(move |p: &mut serde_json::Value| {
            p["args"].as_array_mut().unwrap().push(a.into());
        }) as Edit
    };
    vec![
        (
            "shell-out",
            arg("Pre_Frame_Command=touch pwned"),
            "Pre_Frame_Command",
        ),
        (
            "shell-out, one word",
            arg("Post_Scene_Command=true"),
            "Post_Scene_Command",
        ),
        ("stream file", arg("+GAall.txt"), "All_File"),
        (
            "output outside",
            arg("Output_File_Name=/tmp/elsewhere/x.png"),
            "Output_File_Name",
        ),
        ("library path outside", arg("+L/etc"), "Library_Path"),
        ("INI outside", arg("/etc/povray/3.7/povray.ini"), "outside"),
        (
            "a digest",
            Box::new(|p: &mut serde_json::Value| {
                let inputs = p["job"]["inputs"].as_object_mut().unwrap();
                let k = inputs
                    .keys()
                    .find(|k| k.ends_with("orbit.pov"))
                    .unwrap()
                    .clone();
                inputs[&k] = serde_json::json!({"Ok": "0".repeat(64)});
            }),
            "orbit.pov changed",
        ),
        (
            "a task",
            Box::new(|p: &mut serde_json::Value| {
                p["stages"][0]["tasks"][0]["pass_args"] = serde_json::json!(["+GAx"]);
            }),
            "is not what its job gives",
        ),
        (
            "the directory it runs in",
            Box::new(|p: &mut serde_json::Value| p["cwd"] = "/etc".into()),
            "cwd",
        ),
        (
            "a field pipov does not know",
            Box::new(|p: &mut serde_json::Value| p["command"] = "sh".into()),
            "unknown field",
        ),
    ]
}

#[test]
fn tampered_plans_are_refused_naming_what_and_run_nothing() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let p = plan(d, &["orbit.ini", "--mode", "complete"]);
    assert!(p.status.success(), "{}", stderr(&p));
    let original = plan_json(d);
    let id = stage_ids(d, 1)[0].to_string();
    for (what, edit, says) in edits() {
        let mut plan = original.clone();
        edit(&mut plan);
        write_plan(d, &plan);
        for cmd in [
            &["task", "tasks", id.as_str()][..],
            &["plan", "--next", "tasks"],
            &["assemble", "tasks"],
        ] {
            let r = pipov(d, cmd);
            assert_eq!(r.status.code(), Some(1), "{what}: {cmd:?}: {}", stderr(&r));
            assert!(stderr(&r).contains(says), "{what}: {cmd:?}: {}", stderr(&r));
        }
        assert!(!d.join("tasks/results").exists(), "{what}: a task ran");
        assert!(!d.join("pwned").exists() && images(d).is_empty(), "{what}");
    }
    // The plan as written still runs.
    write_plan(d, &original);
    assert!(pipov(d, &["task", "tasks", &id]).status.success());
}

#[test]
fn a_failing_task_is_recorded_with_povray_s_message_and_listed_by_status() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let p = plan(d, &["orbit.ini", "--mode", "complete"]);
    assert!(p.status.success(), "{}", stderr(&p));
    // The scene breaks on the farm after planning: the digest refuses it before POV-Ray runs.
    let scene = std::fs::read_to_string(d.join("orbit.pov")).unwrap();
    std::fs::write(
        d.join("orbit.pov"),
        format!("{scene}\nsphere {{ <0,0,0> }}\n"),
    )
    .unwrap();
    let id = stage_ids(d, 1)[0].to_string();
    let t = pipov(d, &["task", "tasks", &id]);
    assert_eq!(t.status.code(), Some(1));
    assert!(stderr(&t).contains("orbit.pov changed"), "{}", stderr(&t));
    // Planned with the broken scene: POV-Ray's error, with file and line, is kept and shown.
    let dir = copy_scene("scenes/test/parse-error");
    let d = dir.path();
    let ini = images_or_ini(d);
    let p = plan(d, &[ini.as_str(), "--mode", "complete", "--attempts", "1"]);
    if !p.status.success() {
        // The scan refuses some broken scenes before anything runs: said with the file.
        assert!(stderr(&p).contains(".pov"), "{}", stderr(&p));
        return;
    }
    // Frame 3 has the parse error.
    let id = (plan_json(d)["stages"][0]["tasks"]
        .as_array()
        .unwrap()
        .iter())
    .find(|t| t["task"]["frames"]["first"] == 3)
    .map(|t| t["task"]["id"].to_string())
    .unwrap();
    let t = pipov(d, &["task", "tasks", &id]);
    assert_eq!(t.status.code(), Some(1));
    assert!(
        stderr(&t).contains("parse-error.pov' line 6: Parse Error"),
        "{}",
        stderr(&t)
    );
    let s = stdout(&pipov(d, &["status", "tasks"]));
    assert!(s.contains(&format!("failed {id}: ")), "{s}");
}

/// The scene file of a test scene directory (its .ini if it has one).
fn images_or_ini(d: &Path) -> String {
    let names: Vec<PathBuf> = (std::fs::read_dir(d).unwrap())
        .map(|e| e.unwrap().path())
        .collect();
    let pick = |ext: &str| {
        names
            .iter()
            .find(|p| p.extension().is_some_and(|x| x == ext))
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
    };
    pick("ini").or_else(|| pick("pov")).unwrap()
}

#[test]
fn a_task_run_from_another_directory_is_refused() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    assert!(
        plan(d, &["orbit.ini", "--mode", "complete"])
            .status
            .success()
    );
    let id = stage_ids(d, 1)[0].to_string();
    let tasks = d.join("tasks").display().to_string();
    let r = pipov(&d.join("tasks"), &["task", &tasks, &id]);
    assert_eq!(r.status.code(), Some(1));
    assert!(
        stderr(&r).contains("the plan was made in"),
        "{}",
        stderr(&r)
    );
}

/// The reach probe is a stage too, and every machine reads its markers (the plan's nonce):
/// the scene's guarded `#fopen ... write` never runs, so it renders incrementally, as
/// `pipov render` would.
#[test]
fn the_reach_probe_is_a_stage_and_its_answer_holds_on_every_machine() {
    let dir = copy_scene("scenes/matrix/guarded-fopen-off");
    let d = dir.path();
    let ini = "guarded-fopen-off.ini";
    let phases = farm(d, &[ini, "--mode", "incremental"]);
    assert_eq!(phases, ["reach", "extents", "windows"]);
    assert!(!d.join("frames.log").exists());
    check_against_stock(d, &[ini]);
}

/// While a task runs, `pipov status` counts it as running, with its host and PID (its
/// heartbeat); once it is done, as done, and the heartbeat is gone.
#[test]
fn status_shows_a_running_task_by_its_heartbeat() {
    let dir = copy_scene("scenes/demo");
    let d = dir.path();
    let p = plan(d, &["demo.ini", "+KFF2", "--mode", "complete"]);
    assert!(p.status.success(), "{}", stderr(&p));
    let id = stage_ids(d, 1)[0].to_string();
    let mut task = Command::new(pipov_bin())
        .args(["task", "tasks", &id])
        .current_dir(d)
        .spawn()
        .unwrap();
    let pid = task.id().to_string();
    let t0 = std::time::Instant::now();
    let mut seen = String::new();
    while t0.elapsed() < std::time::Duration::from_secs(60) {
        seen = stdout(&pipov(d, &["status", "tasks"]));
        if seen.contains(" 1 running") || task.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(seen.contains(&format!("running {id} (")), "{seen}");
    assert!(seen.contains(&format!(" {pid}, ")), "{seen}");
    assert!(task.wait().unwrap().success());
    let s = stdout(&pipov(d, &["status", "tasks"]));
    assert!(s.contains(" 1 done, 0 running"), "{s}");
    assert!(!d.join(format!("tasks/running/{id}")).exists());
}

/// `orbit.pov` in `d` with another colour for its mirror ball.
fn recolour(d: &Path) {
    let pov = d.join("orbit.pov");
    let scene = std::fs::read_to_string(&pov).unwrap();
    let edited = scene.replace("color rgb 0.9", "color rgb <0.9, 0.7, 0.1>");
    assert_ne!(scene, edited);
    std::fs::write(&pov, edited).unwrap();
}

/// A result belongs to one plan: a new plan is not made in a directory that holds an old plan's
/// results, and results of another plan (another job, or the same job planned again) are
/// refused by `plan --next`, `assemble` and `task`, naming the task and the result.
#[test]
fn a_result_belongs_to_one_plan() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let args = ["orbit.ini", "--mode", "complete"];
    let p = plan(d, &args);
    assert!(p.status.success(), "{}", stderr(&p));
    assert!(run_stage(d).status.success());
    recolour(d);
    std::fs::remove_file(d.join("tasks/plan.json")).unwrap();
    let again = plan(d, &args);
    assert_eq!(again.status.code(), Some(1), "{}", stderr(&again));
    assert!(
        stderr(&again).contains("holds results"),
        "{}",
        stderr(&again)
    );
    assert!(!d.join("tasks/plan.json").exists());

    // The old scene's results beside a plan of the new one.
    let mut a = vec!["plan", "--tasks", "new", "--count", "3"];
    a.extend_from_slice(&args);
    let p = pipov(d, &a);
    assert!(p.status.success(), "{}", stderr(&p));
    std::fs::rename(d.join("tasks/results"), d.join("new/results")).unwrap();
    let new_ids: Vec<u64> = read_report(&d.join("new/plan.json"))["stages"][0]["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["task"]["id"].as_u64().unwrap())
        .collect();
    let id = new_ids[0];
    let named = format!(
        "task {id}: {}: the result of another plan",
        d.join("new/results").join(id.to_string()).display()
    );
    for cmd in [
        &["plan", "--next", "new"][..],
        &["assemble", "new"],
        &["task", "new", &id.to_string()],
    ] {
        let r = pipov(d, cmd);
        assert_eq!(r.status.code(), Some(1), "{cmd:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(&named), "{cmd:?}: {}", stderr(&r));
    }
    assert!(images(d).is_empty(), "{:?}", images(d));

    // Gone, the plan renders the new scene.
    std::fs::remove_dir_all(d.join("new/results")).unwrap();
    finish(d, "new");
    let r = pipov(d, &["assemble", "new", "--quiet"]);
    assert!(r.status.success(), "{}", stderr(&r));

    // The same job planned again is another plan: its nonce binds the results too.
    let mut a = vec!["plan", "--tasks", "same", "--count", "3"];
    a.extend_from_slice(&args);
    assert!(pipov(d, &a).status.success());
    let copied = Command::new("cp")
        .args(["-a", "new/results", "same/results"])
        .current_dir(d)
        .status()
        .unwrap();
    assert!(copied.success());
    let r = pipov(d, &["task", "same", &id.to_string()]);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    assert!(stderr(&r).contains("another plan"), "{}", stderr(&r));
    check_against_stock(d, &["orbit.ini"]);
}

/// A task whose result is whole exits 0 at once, whatever the plan's state: after the next
/// stage is planned, and after the whole plan is done (a farm manager that runs it again, or
/// Slurm requeueing it, must not loop on 75).
#[test]
fn a_task_whose_result_is_whole_exits_0_whatever_the_plan_s_state() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let p = plan(d, &["orbit.ini", "--mode", "incremental"]);
    assert!(p.status.success(), "{}", stderr(&p));
    assert!(run_stage(d).status.success());
    let next = pipov(d, &["plan", "--next", "tasks"]);
    assert!(next.status.success(), "{}", stderr(&next));
    assert!(plan_json(d)["stages"].as_array().unwrap().len() >= 2);
    let first = stage_ids(d, 1)[0].to_string();
    let again = pipov(d, &["task", "tasks", &first]);
    assert_eq!(again.status.code(), Some(0), "{}", stderr(&again));
    assert!(stdout(&again).contains("already"), "{}", stdout(&again));
    finish(d, "tasks");
    for id in [stage_ids(d, 1)[0], stage_ids(d, 2)[0]] {
        let again = pipov(d, &["task", "tasks", &id.to_string()]);
        assert_eq!(again.status.code(), Some(0), "{id}: {}", stderr(&again));
        assert!(stdout(&again).contains("already"), "{}", stdout(&again));
    }
    let a = pipov(d, &["assemble", "tasks", "--quiet"]);
    assert!(a.status.success(), "{}", stderr(&a));
    check_against_stock(d, &["orbit.ini"]);
}

/// A scene error (`#error` at frame 3) is recorded as the scene's, and `plan --next`,
/// `assemble` and `status` exit 1 naming the task and POV-Ray's message; a crash is the
/// machine's: `plan --next` exits 75 until the task is run again.
#[test]
fn a_scene_error_ends_the_plan_with_exit_1_and_a_crash_does_not() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let pov = d.join("orbit.pov");
    let scene = std::fs::read_to_string(&pov).unwrap();
    let broken = "#if (frame_number = 3)\n  #error \"frame 3 is broken\"\n#end\n";
    std::fs::write(&pov, format!("{scene}{broken}")).unwrap();
    let p = plan(d, &["orbit.ini", "--mode", "complete", "--attempts", "1"]);
    assert!(p.status.success(), "{}", stderr(&p));
    let tasks = plan_json(d)["stages"][0]["tasks"].clone();
    let of_frame = |f: i64| {
        (tasks.as_array().unwrap().iter())
            .find(|t| t["task"]["frames"]["first"].as_i64() == Some(f))
            .map(|t| t["task"]["id"].as_u64().unwrap())
            .unwrap()
    };
    let bad = of_frame(3);
    let x = run_stage(d);
    assert!(!x.status.success(), "the stage with #error succeeded");
    let named = format!("task {bad}: File '");
    let message = "Parse halted by #error directive: frame 3 is broken";
    for cmd in [&["plan", "--next", "tasks"][..], &["assemble", "tasks"]] {
        let r = pipov(d, cmd);
        assert_eq!(r.status.code(), Some(1), "{cmd:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(&named), "{cmd:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(message), "{cmd:?}: {}", stderr(&r));
    }
    let s = pipov(d, &["status", "tasks"]);
    assert_eq!(s.status.code(), Some(1), "{}", stderr(&s));
    assert!(
        stdout(&s).contains(&format!("failed {bad}: ")),
        "{}",
        stdout(&s)
    );
    assert!(stderr(&s).contains(&named) && stderr(&s).contains(message));
    assert!(images(d).is_empty(), "{:?}", images(d));
    let record = read_report(&d.join(format!("tasks/failed/{bad}")));
    assert_eq!(record["kind"], "scene", "{record}");

    // A crash (a stand-in povray that segfaults once) is not the scene's.
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let p = plan(d, &["orbit.ini", "--mode", "complete", "--attempts", "1"]);
    assert!(p.status.success(), "{}", stderr(&p));
    let bin = d.join("bin");
    std::fs::create_dir(&bin).unwrap();
    std::os::unix::fs::symlink(
        repo().join("tests/support/fault-povray"),
        bin.join("povray"),
    )
    .unwrap();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap());
    let state = d.join("state");
    std::fs::create_dir(&state).unwrap();
    let env = [
        ("PATH", path.as_str()),
        ("FAULT", "crash"),
        ("FAULT_TIMES", "1"),
        ("FAULT_STATE", state.to_str().unwrap()),
    ];
    let id = stage_ids(d, 1)[0].to_string();
    let t = pipov_under(&[], d, &["task", "tasks", &id], &env);
    assert_eq!(t.status.code(), Some(1), "{}", stderr(&t));
    let record = read_report(&d.join(format!("tasks/failed/{id}")));
    assert_eq!(record["kind"], "transient", "{record}");
    let next = pipov(d, &["plan", "--next", "tasks"]);
    assert_eq!(next.status.code(), Some(75), "{}", stderr(&next));
    assert!(
        stderr(&next).contains(&format!("task {id}: ")),
        "{}",
        stderr(&next)
    );
    finish(d, "tasks");
    assert!(!d.join(format!("tasks/failed/{id}")).exists());
}

/// The command lines `plan --next` writes name `--pipov` or this binary, never the plan's
/// `pipov` field; a `--pipov` with control characters is refused.
#[test]
fn plan_next_never_writes_the_plan_s_pipov_into_the_task_lists() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let p = plan(d, &["orbit.ini", "--mode", "incremental"]);
    assert!(p.status.success(), "{}", stderr(&p));
    let evil = |d: &Path| {
        let mut plan = plan_json(d);
        plan["pipov"] = "/tmp/x/evil.sh".into();
        write_plan(d, &plan);
    };
    let run_directly = |d: &Path, n: usize| {
        for id in stage_ids(d, n) {
            let t = pipov(d, &["task", "tasks", &id.to_string()]);
            assert!(t.status.success(), "{}", stderr(&t));
        }
    };
    evil(d);
    run_directly(d, 1);
    let bad = pipov(
        d,
        &["plan", "--next", "tasks", "--pipov", "/opt/p\nevil.sh"],
    );
    assert_eq!(bad.status.code(), Some(1), "{}", stderr(&bad));
    assert!(
        stderr(&bad).contains("control characters"),
        "{}",
        stderr(&bad)
    );
    assert_eq!(plan_json(d)["stages"].as_array().unwrap().len(), 1);
    let other = pipov(
        d,
        &["plan", "--next", "tasks", "--pipov", "/opt/other/pipov"],
    );
    assert!(other.status.success(), "{}", stderr(&other));
    let lines = std::fs::read_to_string(d.join("tasks/tasks.txt")).unwrap();
    assert!(!lines.is_empty());
    for line in lines.lines() {
        assert!(line.starts_with("/opt/other/pipov task "), "{line}");
    }
    evil(d);
    run_directly(d, 2);
    let next = pipov(d, &["plan", "--next", "tasks"]);
    assert!(next.status.success(), "{}", stderr(&next));
    let lines = std::fs::read_to_string(d.join("tasks/tasks.txt")).unwrap();
    let ours = format!("{} task ", pipov_bin().display());
    for line in lines.lines() {
        assert!(line.starts_with(&ours), "{line}");
    }
    let all: String = (std::fs::read_dir(d.join("tasks")).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "txt"))
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    assert!(!all.contains("evil"), "{all}");
}

/// A directory without plan.json is said to be no task directory, by every command.
#[test]
fn a_directory_without_a_plan_is_no_task_directory() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let missing = d.join("missing/D");
    for (cmd, where_) in [
        (vec!["assemble"], &missing),
        (vec!["status"], &d.to_path_buf()),
        (vec!["status", "--ids"], &d.to_path_buf()),
        (vec!["task"], &missing),
        (vec!["plan", "--next"], &d.to_path_buf()),
    ] {
        let mut a = cmd.clone();
        let w = where_.display().to_string();
        a.push(&w);
        if cmd == ["task"] {
            a.push("1");
        }
        let r = pipov(d, &a);
        assert_eq!(r.status.code(), Some(1), "{a:?}: {}", stderr(&r));
        let says = format!("{w} is not a task directory (no plan.json)");
        assert!(stderr(&r).contains(&says), "{a:?}: {}", stderr(&r));
    }
    let r = pipov(d, &["assemble", "."]);
    assert!(
        stderr(&r).contains(". is not a task directory"),
        "{}",
        stderr(&r)
    );
    assert!(!d.join("report.json").exists(), "assemble wrote a report");
}

/// Whoever can write the task directory can plant links in it: a task never writes its result,
/// its failure or its heartbeat through one, and says which directory it could not use.
#[test]
fn nothing_is_written_through_a_link_planted_in_a_task_directory() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let p = plan(d, &["orbit.ini", "+KFF2", "--mode", "complete"]);
    assert!(p.status.success(), "{}", stderr(&p));
    let elsewhere = tempfile::tempdir().unwrap();
    for sub in ["results", "failed", "running"] {
        let target = elsewhere.path().join(sub);
        std::fs::create_dir(&target).unwrap();
        std::os::unix::fs::symlink(&target, d.join("tasks").join(sub)).unwrap();
    }
    let ids = stage_ids(d, 1);
    let id = ids[0].to_string();
    let t = pipov(d, &["task", "tasks", &id]);
    assert_eq!(t.status.code(), Some(1), "{}", stderr(&t));
    let says = "tasks/results: a link, which pipov never writes through";
    assert!(stderr(&t).contains(says), "{}", stderr(&t));
    for sub in ["results", "failed", "running"] {
        let written: Vec<_> = std::fs::read_dir(elsewhere.path().join(sub))
            .unwrap()
            .collect();
        assert!(written.is_empty(), "{sub}: {written:?}");
    }
    // The links gone, the same commands finish the plan, and the frames are stock's.
    for sub in ["results", "failed", "running"] {
        std::fs::remove_file(d.join("tasks").join(sub)).unwrap();
    }
    finish(d, "tasks");
    let a = pipov(d, &["assemble", "tasks", "--quiet"]);
    assert!(a.status.success(), "assemble: {}", stderr(&a));
    check_against_stock(d, &["orbit.ini", "+KFF2"]);
}
