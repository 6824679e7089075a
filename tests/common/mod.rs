//! Shared helpers for tests that run the real POV-Ray: copies of the test scenes in temporary
//! directories, stock renders, pipov runs, and frame-by-frame comparison.
//!
//! An end-to-end case is one [`Case`], written as a sentence and run by [`Case::same_as_stock`]:
//!
//! ```ignore
//! Case::scene("scenes/matrix/fog")          // copied to a temporary directory; fog.ini
//!     .args(&["+KFF4"])                     // to stock and to pipov
//!     .mode(Mode::Incremental)              // pipov's --mode (none: pipov's default, auto)
//!     .stock_one_thread()                   // the reference is stock +WT1
//!     .expect(Expect::Incremental)          // the path the run took, read from its report
//!     .same_as_stock();                     // every frame: decoded values and PNG chunks
//! ```
//!
//! [`cases!`] makes one `#[test]` per case, so that a failure names its scene. POV-Ray and its
//! sample scenes are required: a test that needs them fails, saying what to install.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// What a test that needs POV-Ray or its sample scenes says when they are missing.
pub const INSTALL: &str = "POV-Ray 3.7, its includes and its sample scenes are needed: \
     apt-get install povray povray-includes povray-examples (or run ci/install)";

/// POV-Ray's sample scenes, where Debian's povray-examples installs them.
pub const SAMPLES: &str = "/usr/share/povray-3.7/scenes";

/// POV-Ray's standard include files (Debian's povray-includes).
pub const INCLUDES: &str = "/usr/share/povray-3.7/include";

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn pipov_bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_pipov"))
}

/// `path`, which POV-Ray's packages install; fails the test, saying what to install, if it is
/// not there.
pub fn installed(path: impl AsRef<Path>) -> PathBuf {
    let path = path.as_ref();
    assert!(path.exists(), "{} is missing. {INSTALL}", path.display());
    path.to_path_buf()
}

/// A private copy of `dir` (relative to the repository, or absolute).
pub fn copy_scene(dir: &str) -> tempfile::TempDir {
    let src = repo().join(dir);
    if src.starts_with("/usr/share") {
        installed(&src);
    }
    assert!(src.is_dir(), "{}: no such scene directory", src.display());
    let tmp = tempfile::Builder::new()
        .prefix("pipov-test-")
        .tempdir()
        .unwrap();
    copy_tree(&src, tmp.path());
    tmp
}

/// Copy the files of `src` into `dst`, subdirectories too (a scene's `lib/`).
fn copy_tree(src: &Path, dst: &Path) {
    for entry in std::fs::read_dir(src).unwrap() {
        let entry = entry.unwrap();
        let kind = entry.file_type().unwrap();
        let to = dst.join(entry.file_name());
        if kind.is_file() {
            std::fs::copy(entry.path(), to).unwrap();
        } else if kind.is_dir() {
            std::fs::create_dir_all(&to).unwrap();
            copy_tree(&entry.path(), &to);
        }
    }
}

/// Run `cmd` (stock POV-Ray); fails the test, saying what to install, if it cannot start.
pub fn run_povray(cmd: &mut Command) -> Output {
    cmd.output()
        .unwrap_or_else(|e| panic!("cannot run povray: {e}. {INSTALL}"))
}

/// Run stock povray in `cwd` with `args`, writing into `out` (created).
pub fn stock(cwd: &Path, args: &[&str], out: &Path, single_thread: bool) -> Output {
    std::fs::create_dir_all(out).unwrap();
    let mut a: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    a.push("-D".into());
    a.push(format!("+O{}/", out.display()));
    if single_thread {
        a.push("+WT1".into());
    }
    run_povray(Command::new("povray").args(&a).current_dir(cwd))
}

pub fn pipov(cwd: &Path, args: &[&str]) -> Output {
    pipov_under(&[], cwd, args, &[])
}

/// pipov with `args` in `cwd`, started by `launcher` (say `mpirun -n 3`; none when empty), with
/// `env` added to its environment.
pub fn pipov_under(launcher: &[&str], cwd: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut cmd = match launcher.split_first() {
        Some((program, rest)) => {
            let mut c = Command::new(program);
            c.args(rest).arg(pipov_bin());
            c
        }
        None => Command::new(pipov_bin()),
    };
    cmd.args(args)
        .current_dir(cwd)
        .envs(env.iter().copied())
        .output()
        .unwrap()
}

/// `pipov render orbit.ini +KFF4 --jobs 2` in `d` (under `launcher`, if any), its POV-Ray the
/// stand-in `tests/support/fault-povray` that injects `fault` ("crash", "hang", "garbage") the
/// first `times` attempts.
pub fn fault_run(launcher: &[&str], d: &Path, fault: &str, times: u32, extra: &[&str]) -> Output {
    let state = d.join(format!("state-{fault}-{times}"));
    std::fs::create_dir_all(&state).unwrap();
    let fake = repo().join("tests/support/fault-povray");
    let povray = format!("--povray={}", fake.display());
    let mut args = vec!["render", "orbit.ini", "+KFF4", "--jobs", "2", &povray];
    args.extend_from_slice(extra);
    let times = times.to_string();
    let state = state.to_str().unwrap();
    let env = [
        ("FAULT", fault),
        ("FAULT_TIMES", &times),
        ("FAULT_STATE", state),
    ];
    pipov_under(launcher, d, &args, &env)
}

/// Processes whose working directory is `dir`.
pub fn processes_in(dir: &Path) -> Vec<String> {
    let mut found = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        if let Ok(cwd) = std::fs::read_link(e.path().join("cwd"))
            && cwd == dir
        {
            found.push(e.file_name().to_string_lossy().into_owned());
        }
    }
    found
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Image files in `dir`, by name.
pub fn images(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| {
            [".png", ".tga", ".ppm", ".bmp", ".jpg"]
                .iter()
                .any(|ext| n.ends_with(ext))
        })
        .collect();
    names.sort();
    names
}

/// How the images in `ours` differ from those of `stock`, at the first frame that differs (in
/// decoded samples or in chunks), or None if they are the same frames.
pub fn frames_differ(ours: &Path, stock: &Path) -> Option<String> {
    let a = images(ours);
    let b = images(stock);
    if b.is_empty() {
        return Some(format!("stock wrote no images in {}", stock.display()));
    }
    if a != b {
        return Some(format!("frame file names differ: ours {a:?}, stock {b:?}"));
    }
    for name in &a {
        let c = match pipov::image::compare(&ours.join(name), &stock.join(name)) {
            Ok(c) => c,
            Err(e) => return Some(format!("first differing frame {name}: cannot compare: {e}")),
        };
        if c.differing_pixels != 0 {
            return Some(format!("first differing frame {name}: {c:?}"));
        }
        if !c.chunk_differences.is_empty() {
            return Some(format!(
                "first differing frame {name}: chunks {:?}",
                c.chunk_differences
            ));
        }
    }
    None
}

/// Assert that `ours` holds exactly the images of `stock`, each with 0 differing pixels and the
/// same chunks.
pub fn assert_same_frames(ours: &Path, stock: &Path) {
    if let Some(d) = frames_differ(ours, stock) {
        panic!("{d}");
    }
}

/// Leftover files of pipov's in `dir`: its state directory, or an earlier version's temporaries.
pub fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("pipov-tmp") || n == ".pipov")
        .collect()
}

/// The names in `dir`'s state directory `.pipov/` (none if there is none).
pub fn state_files(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir.join(".pipov")) else {
        return Vec::new();
    };
    let mut names: Vec<String> = (entries.flatten())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// The frames `dir/.pipov/manifest.json` records as committed, in order (none while there is
/// no manifest or it cannot be read).
pub fn recorded_frames(dir: &Path) -> Vec<i64> {
    let Ok(bytes) = std::fs::read(dir.join(".pipov/manifest.json")) else {
        return Vec::new();
    };
    let Ok(m) = serde_json::from_slice::<serde_json::Value>(&bytes) else {
        return Vec::new();
    };
    let mut frames: Vec<i64> = (m["frames"].as_object().into_iter().flatten())
        .filter_map(|(_, f)| f["frame"].as_i64())
        .collect();
    frames.sort();
    frames
}

/// After a run that failed or was interrupted: nothing of pipov's in `dir` but, if it committed
/// frames, its manifest (for `--resume`), recording only frames that are there.
pub fn assert_at_most_the_manifest_left(dir: &Path) {
    let left = leftovers(dir);
    assert!(left.iter().all(|n| n == ".pipov"), "{left:?}");
    if !left.is_empty() {
        assert_eq!(state_files(dir), ["manifest.json"]);
    }
    let on_disk = images(dir);
    for f in recorded_frames(dir) {
        assert!(
            on_disk.iter().any(|n| n.contains(&f.to_string())),
            "frame {f} is recorded, not there: {on_disk:?}"
        );
    }
}

/// The JSON run report at `path`.
pub fn read_report(path: &Path) -> serde_json::Value {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_slice(&bytes).unwrap()
}

/// The phase of every task in a run report.
pub fn phases(r: &serde_json::Value) -> Vec<&str> {
    r["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["phase"].as_str().unwrap())
        .collect()
}

/// The MPI worker ranks that carried out some of the report's tasks (its `workers` section).
pub fn worker_ranks(r: &serde_json::Value) -> std::collections::BTreeSet<i64> {
    (r["workers"].as_array().unwrap().iter())
        .filter(|w| w["tasks"].as_u64().unwrap() > 0)
        .filter_map(|w| w["rank"].as_i64())
        .collect()
}

/// Every plan note of a run report, as text.
pub fn notes(r: &serde_json::Value) -> String {
    r["notes"].to_string()
}

/// Why the report says the run was not incremental (in every frame), if it says so.
pub fn fallback_reason(r: &serde_json::Value) -> Option<String> {
    r["notes"].as_array().unwrap().iter().find_map(|n| {
        n.get("NotIncremental")
            .map(|w| w["why"].as_str().unwrap().to_string())
    })
}

/// The reasons of the report's notes of one kind (`InOrder`, `WholeFrames`, ...).
pub fn held<'a>(r: &'a serde_json::Value, kind: &str) -> Vec<&'a str> {
    r["notes"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|n| n[kind]["why"].as_str())
        .collect()
}

/// pipov's `--mode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Auto,
    Complete,
    Incremental,
    Single,
}

impl Mode {
    fn arg(self) -> &'static str {
        match self {
            Mode::Auto => "auto",
            Mode::Complete => "complete",
            Mode::Incremental => "incremental",
            Mode::Single => "single",
        }
    }
}

/// The path a run must have taken, as its report tells it.
#[derive(Debug, Clone, Copy)]
pub enum Expect {
    /// Incremental in every frame: extents were measured, the incremental figures are there
    /// (marked pixels covering the changed ones), and no note says otherwise.
    Incremental,
    /// Incremental for some frames, the others completely, with a note naming this.
    Partly(&'static str),
    /// Falls back to complete rendering (no extents); the reason names this.
    Complete(&'static str),
    /// Frames cut into windows: neither in order nor held to whole frames.
    Windows,
    /// Whole frames, for a reason naming this, and not in order.
    WholeFrames(&'static str),
}

impl Expect {
    /// What is wrong with report `r` for this path, if anything.
    fn check(self, r: &serde_json::Value) -> Result<(), String> {
        let phases = phases(r);
        let reason = fallback_reason(r);
        let fail = |what: String| Err(format!("{what}; phases {phases:?}, notes {}", notes(r)));
        match self {
            Expect::Incremental => {
                if reason.is_some() {
                    return fail(format!("fell back: {reason:?}"));
                }
                if !phases.contains(&"extents") {
                    return fail("no extents phase".into());
                }
                let inc = &r["incremental"];
                if !inc.is_object() {
                    return fail("no incremental figures".into());
                }
                let marked = inc["marked_pixels"].as_u64().unwrap();
                let changed = inc["changed_pixels"].as_u64().unwrap();
                if marked < changed {
                    return fail(format!("marked {marked} < changed {changed}"));
                }
            }
            Expect::Partly(why) => {
                match &reason {
                    None => return fail("no note".into()),
                    Some(n) if !n.contains(why) => return fail(format!("note lacks {why:?}")),
                    Some(_) => {}
                }
                if !(phases.contains(&"extents") && phases.contains(&"windows")) {
                    return fail("no extents or no windows phase".into());
                }
                if !r["incremental"].is_object() {
                    return fail("no incremental figures".into());
                }
            }
            Expect::Complete(why) => {
                match &reason {
                    None => return fail("did not fall back".into()),
                    Some(n) if !n.contains(why) => return fail(format!("reason lacks {why:?}")),
                    Some(_) => {}
                }
                if phases.contains(&"extents") {
                    return fail("an extents phase".into());
                }
            }
            Expect::Windows => {
                if !held(r, "InOrder").is_empty() || !held(r, "WholeFrames").is_empty() {
                    return fail("in order or whole frames".into());
                }
            }
            Expect::WholeFrames(what) => {
                if !held(r, "InOrder").is_empty() {
                    return fail("in order".into());
                }
                if !held(r, "WholeFrames").iter().any(|w| w.contains(what)) {
                    return fail(format!("no whole frames for {what}"));
                }
            }
        }
        Ok(())
    }
}

/// One end-to-end case: a scene rendered by pipov and by stock POV-Ray, every frame compared.
#[derive(Debug, Clone)]
pub struct Case {
    scene: String,
    input: Option<String>,
    args: Vec<String>,
    ours: Vec<String>,
    mode: Option<Mode>,
    jobs: Vec<String>,
    expect: Option<Expect>,
    stock_one_thread: bool,
    /// `--marks`, if given.
    marks: Option<String>,
    /// The strategy is known to miss changed pixels here: the frames must differ from stock's.
    misses: bool,
    /// The command pipov runs under (`mpirun -n 3 ...`), if any.
    launcher: Vec<String>,
}

/// One pipov run of a case.
#[derive(Debug)]
pub struct Run {
    /// Its `--jobs`, if the case gave any.
    pub jobs: Option<String>,
    /// Where its frames are.
    pub out: PathBuf,
    pub report: serde_json::Value,
}

/// A case that passed: its copy of the scene (with `stock/` in it) and pipov's runs.
#[derive(Debug)]
pub struct Done {
    pub copy: tempfile::TempDir,
    pub runs: Vec<Run>,
}

impl Done {
    /// The report of the (first) run.
    pub fn report(&self) -> &serde_json::Value {
        &self.runs[0].report
    }
}

impl Case {
    /// The scene directory `dir` (relative to the repository, or absolute); its input is the
    /// ini file named after the directory unless [`Case::ini`] says otherwise.
    pub fn scene(dir: &str) -> Case {
        Case {
            scene: dir.to_string(),
            input: None,
            args: Vec::new(),
            ours: Vec::new(),
            mode: None,
            jobs: Vec::new(),
            expect: None,
            stock_one_thread: false,
            marks: None,
            misses: false,
            launcher: Vec::new(),
        }
    }

    /// A case of the stability matrix (`scenes/matrix/NAME`, `NAME.ini`).
    pub fn matrix(name: &str) -> Case {
        Case::scene(&format!("scenes/matrix/{name}"))
    }

    /// A sample scene of POV-Ray's (`/usr/share/povray-3.7/scenes/PATH`).
    pub fn sample(path: &str) -> Case {
        Case::scene(&format!("{SAMPLES}/{path}"))
    }

    /// The input file, the first argument of both renders (an ini file or a scene).
    pub fn ini(mut self, file: &str) -> Case {
        self.input = Some(file.to_string());
        self
    }

    /// POV-Ray arguments for both renders, after the input.
    pub fn args(mut self, args: &[&str]) -> Case {
        self.args.extend(args.iter().map(|a| a.to_string()));
        self
    }

    /// Arguments for pipov only.
    pub fn ours(mut self, args: &[&str]) -> Case {
        self.ours.extend(args.iter().map(|a| a.to_string()));
        self
    }

    pub fn mode(mut self, mode: Mode) -> Case {
        self.mode = Some(mode);
        self
    }

    /// Run pipov once with each of these `--jobs`, each compared with the one stock render.
    pub fn jobs(mut self, jobs: &[&str]) -> Case {
        self.jobs = jobs.iter().map(|j| j.to_string()).collect();
        self
    }

    /// The path every run must take.
    pub fn expect(mut self, expect: Expect) -> Case {
        self.expect = Some(expect);
        self
    }

    /// Mark with this strategy (`--marks`); the report must name it, and an approximate one
    /// must say so in a note.
    pub fn marks(mut self, name: &str) -> Case {
        self.marks = Some(name.to_string());
        self.ours(&["--marks", name])
    }

    /// The strategy is known to miss changed pixels in this scene: its frames must differ
    /// from stock's (a comparison that cannot see the wrong pixels would be a defect).
    pub fn misses(mut self) -> Case {
        self.misses = true;
        self
    }

    /// Compare with stock `+WT1`: with several threads stock is not repeatable on some scenes
    /// (radiosity, jitter, some of the paper's scenes).
    /// Run pipov under `launcher` (its program and arguments, pipov's path and arguments
    /// after them): `mpirun -n 3`.
    pub fn under(mut self, launcher: &[&str]) -> Case {
        self.launcher = launcher.iter().map(|a| a.to_string()).collect();
        self
    }

    pub fn stock_one_thread(mut self) -> Case {
        self.stock_one_thread = true;
        self
    }

    fn input(&self) -> String {
        self.input.clone().unwrap_or_else(|| {
            let name = Path::new(&self.scene).file_name().unwrap();
            format!("{}.ini", name.to_string_lossy())
        })
    }

    /// The scene, its arguments, the mode and the jobs, for failure messages.
    fn label(&self, jobs: Option<&str>) -> String {
        let mut l = format!("{} {}", self.scene, self.input());
        for a in self.args.iter().chain(&self.ours) {
            l.push(' ');
            l.push_str(a);
        }
        let mode = self.mode.map_or("default (auto)", Mode::arg);
        l.push_str(&format!(" [mode {mode}"));
        if let Some(j) = jobs {
            l.push_str(&format!(", jobs {j}"));
        }
        if self.stock_one_thread {
            l.push_str(", against stock +WT1");
        }
        if self.misses {
            l.push_str(", expected to miss");
        }
        l.push(']');
        l
    }

    /// Render the case with stock POV-Ray and with pipov (`--report`, once per `--jobs`), in a
    /// copy of the scene; assert that every run succeeded, wrote exactly stock's frames (decoded
    /// samples and chunks), left nothing of its own in the output directory and took the
    /// expected path. The message of a failure names the scene, the mode and the first
    /// differing frame.
    pub fn same_as_stock(self) -> Done {
        let copy = copy_scene(&self.scene);
        let d = copy.path();
        let input = self.input();
        let mut args = vec![input.as_str()];
        args.extend(self.args.iter().map(String::as_str));
        let stock_out = d.join("stock");
        let s = stock(d, &args, &stock_out, self.stock_one_thread);
        assert!(
            s.status.success(),
            "{}: stock failed: {}",
            self.label(None),
            stderr(&s)
        );
        let jobs: Vec<Option<&str>> = if self.jobs.is_empty() {
            vec![None]
        } else {
            self.jobs.iter().map(|j| Some(j.as_str())).collect()
        };
        let mut runs = Vec::new();
        for j in jobs {
            let label = self.label(j);
            let name = j.map_or_else(|| "ours".to_string(), |j| format!("ours-jobs{j}"));
            let out = d.join(&name);
            std::fs::create_dir_all(&out).unwrap();
            let o = format!("+O{}/", out.display());
            let report = d.join(format!("{name}.json"));
            let report_arg = format!("--report={}", report.display());
            let mut ours = args.clone();
            ours.extend(["--quiet", report_arg.as_str(), o.as_str()]);
            if let Some(m) = self.mode {
                ours.extend(["--mode", m.arg()]);
            }
            if let Some(j) = j {
                ours.extend(["--jobs", j]);
            }
            ours.extend(self.ours.iter().map(String::as_str));
            let launcher: Vec<&str> = self.launcher.iter().map(String::as_str).collect();
            let r = pipov_under(&launcher, d, &ours, &[]);
            assert!(r.status.success(), "{label}: pipov failed: {}", stderr(&r));
            match frames_differ(&out, &stock_out) {
                Some(diff) if !self.misses => panic!("{label}: {diff}"),
                None if self.misses => panic!("{label}: the frames equal stock's, not missed"),
                _ => {}
            }
            let left = leftovers(&out);
            assert!(left.is_empty(), "{label}: left {left:?}");
            let report = read_report(&report);
            if let Some(e) = self.expect
                && let Err(what) = e.check(&report)
            {
                panic!("{label}: expected {e:?}: {what}");
            }
            if let Some(m) = &self.marks {
                let ran = report["incremental"]["marks"].as_str();
                assert_eq!(ran, Some(m.as_str()), "{label}: the strategy that ran");
                let approximate = notes(&report).contains("Approximate");
                assert_eq!(approximate, m != "exact", "{label}: {}", notes(&report));
            }
            runs.push(Run {
                jobs: j.map(str::to_string),
                out,
                report,
            });
        }
        Done { copy, runs }
    }
}

/// One `#[test]` per case: `name: case;`, each case a [`Case`] run by [`Case::same_as_stock`].
/// Attributes and doc comments before a name go to its test.
#[allow(unused_macros)]
macro_rules! cases {
    ($($(#[$attr:meta])* $name:ident: $case:expr;)*) => {
        $(
            $(#[$attr])*
            #[test]
            fn $name() {
                $case.same_as_stock();
            }
        )*
    };
}
#[allow(unused_imports)]
pub(crate) use cases;
