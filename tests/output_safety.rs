//! The user's output directory: planted links, a directory at a frame's name, a full disk, two
//! runs at once, and what a killed run leaves (in `.pipov/` and POV-Ray's `/tmp/pov<PID>`
//! buffers). Kept frames are compared with stock POV-Ray.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use common::*;

/// Every name in `dir`, sorted (hidden ones too).
fn all_names(dir: &Path) -> Vec<String> {
    let mut n: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    n.sort();
    n
}

fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .unwrap()
        .trim()
        .to_string()
}

fn assert_frame_is_stock(ours: &Path, stock: &Path) {
    let c = pipov::image::compare(ours, stock).unwrap();
    assert_eq!(c.differing_pixels, 0, "{}: {c:?}", ours.display());
}

/// No pipov file is left in `dir`: no state directory, nothing hidden.
fn assert_nothing_of_pipovs(dir: &Path) {
    assert_nothing_of_pipovs_but(dir, &[]);
}

/// No hidden name in `dir` but `but`.
fn assert_nothing_of_pipovs_but(dir: &Path, but: &[&str]) {
    let hidden: Vec<String> = all_names(dir)
        .into_iter()
        .filter(|n| n.starts_with('.'))
        .collect();
    assert_eq!(hidden, but);
}

#[test]
fn a_planted_link_at_a_temporary_name_is_never_followed() {
    let dir = copy_scene("scenes/test/still");
    let d = dir.path();
    let ww = d.join("ww");
    std::fs::create_dir(&ww).unwrap();
    let victim = d.join("victim");
    std::fs::write(&victim, b"precious").unwrap();
    let victim2 = d.join("victim2");
    std::fs::write(&victim2, b"precious too").unwrap();
    // Stock replaces a link at the output name without following it.
    std::os::unix::fs::symlink(&victim2, ww.join("x.png")).unwrap();
    let mut child = Command::new(pipov_bin())
        .args(["render", "still.pov", "+W32", "+H24", "+Oww/x.png"])
        .current_dir(d)
        .spawn()
        .unwrap();
    // The names an earlier pipov used, planted before it writes anything.
    let pid = child.id();
    for tag in ["new", "old"] {
        std::os::unix::fs::symlink(&victim, ww.join(format!(".x.png.{pid}.{tag}.pipov-tmp")))
            .unwrap();
    }
    assert!(child.wait().unwrap().success());
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
    assert_eq!(std::fs::read(&victim2).unwrap(), b"precious too");
    let x = ww.join("x.png");
    assert!(std::fs::symlink_metadata(&x).unwrap().file_type().is_file());
    assert!(!ww.join(".pipov").exists());
    let s = stock(d, &["still.pov", "+W32", "+H24"], &d.join("stock"), false);
    assert!(s.status.success());
    assert_frame_is_stock(&x, &d.join("stock/still.png"));
}

#[test]
fn a_directory_at_a_frame_name_is_refused_before_rendering() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    std::fs::create_dir(d.join("orbit3.png")).unwrap();
    std::fs::write(d.join("orbit3.png/keep"), b"").unwrap();
    let r = pipov(d, &["render", "orbit.ini", "+KFF4", "--mode", "complete"]);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    let text = stderr(&r);
    assert!(
        text.contains("cannot write frame") && text.contains("orbit3.png"),
        "{text}"
    );
    assert!(text.contains("Is a directory"), "{text}");
    // Refused before anything was rendered: no frame written, the directory as it was.
    assert_eq!(images(d), ["orbit3.png"]);
    assert_eq!(all_names(&d.join("orbit3.png")), ["keep"]);
    assert_nothing_of_pipovs(d);

    // A still too.
    let dir = copy_scene("scenes/test/still");
    let d = dir.path();
    std::fs::create_dir(d.join("isdir.png")).unwrap();
    std::fs::write(d.join("isdir.png/keep"), b"").unwrap();
    let r = pipov(d, &["render", "still.pov", "+W32", "+H24", "+Oisdir.png"]);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    assert!(stderr(&r).contains("isdir.png"), "{}", stderr(&r));
    assert_eq!(all_names(&d.join("isdir.png")), ["keep"]);
    assert_nothing_of_pipovs(d);
}

/// Run pipov on the orbit scene (8 frames) with the disk "full" from frame `from` on.
fn orbit_with_enospc_from_in(d: &Path, from: i64, mode: &str) -> Output {
    Command::new(pipov_bin())
        .args(["render", "orbit.ini", "+KFF8", "--mode", mode])
        .args(["--report", "run.json"])
        .current_dir(d)
        .env("PIPOV_TEST_ENOSPC_FROM", from.to_string())
        .output()
        .unwrap()
}

#[test]
fn a_full_disk_keeps_the_frames_before_the_first_that_could_not_be_written_complete() {
    full_disk_in("complete");
}

#[test]
fn a_full_disk_keeps_the_frames_before_the_first_that_could_not_be_written_incremental() {
    full_disk_in("incremental");
}

fn full_disk_in(mode: &str) {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    std::fs::write(d.join("orbit6.png"), b"an earlier frame").unwrap();
    let r = orbit_with_enospc_from_in(d, 5, mode);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    let text = stderr(&r);
    assert!(text.contains("orbit5.png"), "{text}");
    assert!(text.contains("No space left on device"), "{text}");
    // Frames 1-4 stay, as stock keeps what it wrote before the disk filled; from 5 on, every
    // frame is as it was before the run.
    assert_eq!(
        images(d),
        [
            "orbit1.png",
            "orbit2.png",
            "orbit3.png",
            "orbit4.png",
            "orbit6.png"
        ]
    );
    assert_eq!(
        std::fs::read(d.join("orbit6.png")).unwrap(),
        b"an earlier frame"
    );
    // Nothing of pipov's but the manifest of frames 1-4, for `--resume`.
    assert_nothing_of_pipovs_but(d, &[".pipov"]);
    assert_eq!(state_files(d), ["manifest.json"]);
    assert_eq!(recorded_frames(d), [1, 2, 3, 4]);
    // The report lists the frames on disk, not those written and put back.
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("run.json")).unwrap()).unwrap();
    let mut listed: Vec<i64> = report["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["frame"].as_i64().unwrap())
        .collect();
    listed.sort();
    assert_eq!(listed, [1, 2, 3, 4], "{mode}");
    let s = stock(d, &["orbit.ini", "+KFF8"], &d.join("stock"), false);
    assert!(s.status.success());
    for n in 1..=4 {
        let name = format!("orbit{n}.png");
        assert_frame_is_stock(&d.join(&name), &d.join("stock").join(&name));
    }
}

/// The frames 5 and 6 of an earlier render, which this run replaces.
fn earlier_frames(d: &Path) {
    for n in [5, 6] {
        std::fs::write(
            d.join(format!("orbit{n}.png")),
            format!("earlier frame {n}"),
        )
        .unwrap();
    }
}

/// After a run that could not keep the file frame 5 replaces (and failed there, as on a full
/// disk), frame 5 is removed by hand and the animation rendered again: nothing of the failed
/// run is ever put back, and every frame is stock's.
fn unkept_backup_then_render_again(d: &Path, first: Output) {
    let text = stderr(&first);
    assert_eq!(first.status.code(), Some(1), "{text}");
    assert!(text.contains("orbit5.png"), "{text}");
    assert!(text.contains("Operation not permitted"), "{text}");
    // Frames 1-4 stay; 5 and 6 are as they were; no backup that is not the frame is left.
    assert_eq!(
        images(d),
        [
            "orbit1.png",
            "orbit2.png",
            "orbit3.png",
            "orbit4.png",
            "orbit5.png",
            "orbit6.png"
        ]
    );
    assert_eq!(
        std::fs::read(d.join("orbit5.png")).unwrap(),
        b"earlier frame 5"
    );
    assert_eq!(
        std::fs::read(d.join("orbit6.png")).unwrap(),
        b"earlier frame 6"
    );
    // Nothing of pipov's but the manifest of the frames it kept, for `--resume`.
    assert_at_most_the_manifest_left(d);
    std::fs::remove_file(d.join("orbit5.png")).unwrap();
    let again = pipov(d, &["render", "orbit.ini", "+KFF8", "--mode", "complete"]);
    let text = stderr(&again);
    assert!(again.status.success(), "{text}");
    assert!(!text.contains("put back"), "{text}");
    let s = stock(d, &["orbit.ini", "+KFF8"], &d.join("stock"), true);
    assert!(s.status.success());
    for n in 1..=8 {
        let name = format!("orbit{n}.png");
        assert_frame_is_stock(&d.join(&name), &d.join("stock").join(&name));
    }
    assert_nothing_of_pipovs(d);
}

#[test]
fn a_file_that_cannot_be_kept_leaves_no_backup_that_is_not_the_frame() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    earlier_frames(d);
    let first = Command::new(pipov_bin())
        .args(["render", "orbit.ini", "+KFF8", "--mode", "complete"])
        .current_dir(d)
        .env("PIPOV_TEST_EPERM_BACKUP_FROM", "5")
        .output()
        .unwrap();
    unkept_backup_then_render_again(d, first);
}

#[test]
fn an_immutable_frame_leaves_no_backup_that_is_not_the_frame() {
    // `chattr +i` needs root and a file system that has the flag (CI runs as root); the
    // injected EPERM above runs everywhere.
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    earlier_frames(d);
    let frame = d.join("orbit5.png");
    let chattr = |flag: &str| {
        Command::new("chattr")
            .arg(flag)
            .arg(&frame)
            .output()
            .is_ok_and(|o| o.status.success())
    };
    // SAFETY: geteuid cannot fail.
    if unsafe { libc::geteuid() } != 0 || !chattr("+i") {
        eprintln!("skipped: chattr +i needs root and a file system with the flag");
        return;
    }
    let first = pipov(d, &["render", "orbit.ini", "+KFF8", "--mode", "complete"]);
    // Unlocked before anything can fail, so that the directory can be removed.
    chattr("-i");
    unkept_backup_then_render_again(d, first);
}

/// Unmounts when dropped, so that a failing test leaves no mount behind.
struct Mount(PathBuf);

impl Drop for Mount {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn a_real_full_disk_keeps_the_frames_before_the_first_that_could_not_be_written() {
    // Not about POV-Ray: mounting the small disk needs root (CI runs as root), and a container
    // may refuse it even to root; either way the simulated full disk above still runs.
    // SAFETY: geteuid cannot fail.
    if unsafe { libc::geteuid() } != 0 {
        eprintln!("skipped: mounting a small tmpfs needs root (CI runs as root)");
        return;
    }
    let dir = copy_scene("scenes/demo");
    let d = dir.path();
    let mnt = d.join("mnt");
    std::fs::create_dir(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=240k", "tmpfs"])
        .arg(&mnt)
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("skipped: cannot mount a tmpfs here");
        return;
    }
    let _mount = Mount(mnt.clone());
    // 24 frames of about 24 KB into 240 KB.
    let out = format!("+O{}/", mnt.display());
    let r = pipov(
        d,
        &[
            "render", "demo.ini", "+W160", "+H120", &out, "--mode", "complete",
        ],
    );
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    let text = stderr(&r);
    assert!(text.contains("No space left on device"), "{text}");
    let kept = images(&mnt);
    let first_lost = kept.len() + 1;
    assert!(
        text.contains(&format!("demo{first_lost:02}.png")),
        "{text} {kept:?}"
    );
    // Frames 1..k-1 stay, whole; nothing from k on, nothing of pipov's but the manifest
    // (where it fitted), for `--resume`.
    assert!(
        kept.len() >= 2,
        "frames written before the disk filled stay: {kept:?}"
    );
    let expected: Vec<String> = (1..first_lost).map(|n| format!("demo{n:02}.png")).collect();
    assert_eq!(kept, expected);
    for name in &kept {
        pipov::image::read_frame(&mnt.join(name)).unwrap();
    }
    assert_at_most_the_manifest_left(&mnt);
}

/// Start pipov on the demo in `d` (complete mode) and wait until it holds its lock.
fn start_demo(d: &Path, size: &[&str], povray: &str, env: &[(&str, &Path)]) -> std::process::Child {
    let mut args = vec!["render", "demo.ini", "--mode", "complete", "--jobs", "2"];
    args.extend_from_slice(size);
    let povray = format!("--povray={povray}");
    args.push(&povray);
    let mut cmd = Command::new(pipov_bin());
    cmd.args(&args).current_dir(d);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let child = cmd.spawn().unwrap();
    let lock = d.join(".pipov/lock");
    let t0 = Instant::now();
    while !lock.exists() {
        assert!(t0.elapsed() < Duration::from_secs(20), "no lock appeared");
        std::thread::sleep(Duration::from_millis(20));
    }
    child
}

/// Whether a POV-Ray worker (not one asked its version) runs in `d`.
fn rendering_in(d: &Path) -> bool {
    processes_in(d).iter().any(|pid| {
        let comm = std::fs::read_to_string(format!("/proc/{pid}/comm")).unwrap_or_default();
        let cmdline = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default();
        comm.trim() == "povray" && !String::from_utf8_lossy(&cmdline).contains("--version")
    })
}

#[test]
fn a_second_run_into_the_same_directory_is_refused_and_a_stale_lock_taken_over() {
    let dir = copy_scene("scenes/demo");
    let d = dir.path();
    let mut first = start_demo(d, &["+W320", "+H240"], "povray", &[]);
    // Its SIGINT below comes once it renders (its pool handles the signal from then on).
    let t0 = Instant::now();
    while !rendering_in(d) {
        assert!(t0.elapsed() < Duration::from_secs(20), "no POV-Ray started");
        std::thread::sleep(Duration::from_millis(20));
    }
    let r = pipov(
        d,
        &["render", "demo.ini", "+W32", "+H24", "--mode", "complete"],
    );
    let text = stderr(&r);
    unsafe {
        libc::kill(first.id() as i32, libc::SIGINT);
    }
    assert_eq!(first.wait().unwrap().code(), Some(2));
    assert_eq!(r.status.code(), Some(1), "{text}");
    assert!(
        text.contains(&format!("process {}", first.id())) && text.contains(&host()),
        "{text}"
    );
    assert_at_most_the_manifest_left(d);

    // The lock of a run that is gone (a reaped child's PID) is taken over, with a note.
    let mut gone = Command::new("true").spawn().unwrap();
    gone.wait().unwrap();
    std::fs::create_dir_all(d.join(".pipov")).unwrap();
    std::fs::write(
        d.join(".pipov/lock"),
        format!("{} {} 1\n", gone.id(), host()),
    )
    .unwrap();
    let r = pipov(
        d,
        &[
            "render", "demo.ini", "+W32", "+H24", "+KFF2", "--mode", "complete",
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(stderr(&r).contains("took over the lock"), "{}", stderr(&r));
    assert_nothing_of_pipovs(d);
}

/// PIDs a stand-in recorded.
fn recorded_pids(file: &Path) -> Vec<u32> {
    std::fs::read_to_string(file)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| l.trim().parse().ok())
        .collect()
}

fn buffer(pid: u32) -> PathBuf {
    PathBuf::from(format!("/tmp/pov{pid}"))
}

#[test]
fn a_killed_workers_image_buffer_is_removed() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let state = d.join("fault-state");
    std::fs::create_dir(&state).unwrap();
    let pids = d.join("pids");
    let fake = repo().join("tests/support/buffer-povray");
    let r = Command::new(pipov_bin())
        .args([
            "render",
            "orbit.ini",
            "+KFF2",
            "--jobs",
            "2",
            "--task-timeout",
            "3",
        ])
        .arg(format!("--povray={}", fake.display()))
        .current_dir(d)
        .env("FAULT", "hang")
        .env("FAULT_TIMES", "1")
        .env("FAULT_STATE", &state)
        .env("BUFFER_PIDS", &pids)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(stderr(&r).contains("killed"), "{}", stderr(&r));
    let pids = recorded_pids(&pids);
    assert!(pids.len() >= 3, "{pids:?}");
    for pid in pids {
        assert!(!buffer(pid).exists(), "/tmp/pov{pid} was left");
    }
}

#[test]
fn after_kill_9_the_next_run_cleans_up_and_puts_back_what_is_missing() {
    let dir = copy_scene("scenes/demo");
    let d = dir.path();
    let tmp = tempfile::tempdir().unwrap();
    let pids = d.join("pids");
    let fault = d.join("fault-state");
    std::fs::create_dir(&fault).unwrap();
    for n in 1..=24 {
        std::fs::write(d.join(format!("demo{n:02}.png")), b"an earlier frame").unwrap();
    }
    let fake = repo().join("tests/support/buffer-povray");
    let env: [(&str, &Path); 3] = [
        ("TMPDIR", tmp.path()),
        ("BUFFER_PIDS", &pids),
        ("FAULT_STATE", &fault),
    ];
    let mut first = start_demo(d, &["+W160", "+H120"], &fake.display().to_string(), &env);
    // Wait until it has replaced a frame, then kill it where it stands.
    let t0 = Instant::now();
    let replaced = |n: u32| {
        std::fs::read(d.join(format!("demo{n:02}.png"))).is_ok_and(|b| b.starts_with(b"\x89PNG"))
    };
    while !(1..=24).any(replaced) {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "no frame was written"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    unsafe {
        libc::kill(first.id() as i32, libc::SIGKILL);
    }
    first.wait().unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let state = d.join(".pipov");
    let left = all_names(&state);
    assert!(left.contains(&"lock".to_string()), "{left:?}");
    let backups: Vec<&String> = left.iter().filter(|n| n.starts_with("old.")).collect();
    assert!(!backups.is_empty(), "{left:?}");
    let killed_buffers: Vec<u32> = recorded_pids(&pids)
        .into_iter()
        .filter(|&p| buffer(p).exists())
        .collect();
    assert!(
        !killed_buffers.is_empty(),
        "the killed children left their buffers"
    );
    assert!(
        !all_names(tmp.path()).is_empty(),
        "the killed run left its scratch"
    );
    // As if it had been killed between moving a frame aside and putting the new one in place.
    let frame = backups[0].splitn(3, '.').nth(2).unwrap().to_string();
    std::fs::remove_file(d.join(&frame)).unwrap();

    // The next run (+C: keep every frame there) cleans up and renders nothing.
    let r = Command::new(pipov_bin())
        .args([
            "render", "demo.ini", "+W160", "+H120", "+C", "--mode", "complete",
        ])
        .current_dir(d)
        .env("TMPDIR", tmp.path())
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    let text = stderr(&r);
    assert!(text.contains("took over the lock"), "{text}");
    assert!(text.contains("put back 1 frame"), "{text}");
    assert_eq!(std::fs::read(d.join(&frame)).unwrap(), b"an earlier frame");
    assert_nothing_of_pipovs(d);
    for pid in killed_buffers {
        assert!(!buffer(pid).exists(), "/tmp/pov{pid} was left");
    }
    assert!(
        all_names(tmp.path()).is_empty(),
        "{:?}",
        all_names(tmp.path())
    );
    // Every frame there is whole: an earlier one, or one the killed run finished.
    for n in 1..=24 {
        let f = d.join(format!("demo{n:02}.png"));
        let b = std::fs::read(&f).unwrap();
        if b != b"an earlier frame" {
            pipov::image::read_frame(&f).unwrap();
        }
    }
}

#[test]
fn a_missing_output_directory_is_named_before_rendering() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let r = pipov(d, &["render", "orbit.ini", "+KFF2", "+Onope/x"]);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    let text = stderr(&r);
    assert!(
        text.contains(&format!(
            "cannot write frames in {}: no such directory",
            d.join("nope").display()
        )),
        "{text}"
    );
    // Refused before a task was planned.
    assert!(!text.contains("task(s)"), "{text}");
}

#[test]
fn a_real_povrays_image_buffer_left_by_kill_9_is_removed_by_the_next_run() {
    // At 4000x4000 POV-Ray 3.7 keeps a 320 MB (sparse) buffer at /tmp/pov<PID>; killed with
    // pipov, it leaves it behind.
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let tmp = tempfile::tempdir().unwrap();
    let mut first = Command::new(pipov_bin())
        .args(["render", "orbit.ini", "+KFF2", "+W4000", "+H4000"])
        .args(["--mode", "complete", "--jobs", "1"])
        .current_dir(d)
        .env("TMPDIR", tmp.path())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let pids = loop {
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "povray kept no buffer"
        );
        std::thread::sleep(Duration::from_millis(50));
        let Some(scratch) = std::fs::read_dir(tmp.path()).unwrap().flatten().next() else {
            continue;
        };
        let pids = recorded_pids(&scratch.path().join("children"));
        if !pids.is_empty() && pids.iter().all(|&p| buffer(p).exists()) {
            break pids;
        }
    };
    unsafe {
        libc::kill(first.id() as i32, libc::SIGKILL);
    }
    first.wait().unwrap();
    std::thread::sleep(Duration::from_millis(500));
    assert!(
        pids.iter().all(|&p| buffer(p).exists()),
        "the killed povray left its buffer"
    );

    let r = Command::new(pipov_bin())
        .args([
            "render",
            "orbit.ini",
            "+KFF2",
            "+W32",
            "+H24",
            "--mode",
            "complete",
        ])
        .current_dir(d)
        .env("TMPDIR", tmp.path())
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    for pid in pids {
        assert!(!buffer(pid).exists(), "/tmp/pov{pid} was left");
    }
    assert!(
        all_names(tmp.path()).is_empty(),
        "{:?}",
        all_names(tmp.path())
    );
    assert_nothing_of_pipovs(d);
}
