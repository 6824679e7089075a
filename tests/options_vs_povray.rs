//! The proof that `pipov::options` resolves arguments as POV-Ray does: every case runs the real
//! `povray` (Debian 3.7.0.10) with the same arguments in a fresh directory (the fixtures of
//! `tests/options-cases/` copied in, `$HOME` and `$POVINI` under the test's control), reads the
//! option summary it prints on stderr and the `#debug` line the fixture scene prints per frame,
//! and compares them with what `resolve` says. Nothing expected is written down here: the
//! numbers come from POV-Ray.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

use pipov::options::{Environment, FileType, Options, resolve};

const POVRAY: &str = "/usr/bin/povray";
const SYSTEM_INI: &str = "/etc/povray/3.7/povray.ini";

struct Case {
    name: &'static str,
    args: &'static [&'static str],
    /// `$POVINI`, relative to the case directory.
    povini: Option<&'static str>,
    /// Files written into the case directory before the run (path, contents).
    files: &'static [(&'static str, &'static str)],
}

const fn case(name: &'static str, args: &'static [&'static str]) -> Case {
    Case {
        name,
        args,
        povini: None,
        files: &[],
    }
}

const CASES: &[Case] = &[
    case("plain switches", &["d.pov", "+W64", "+H48"]),
    case("system ini defaults", &["d.pov", "+W32", "+H24"]),
    case("ini with comments, spacing, switches", &["d.pov", "a.ini"]),
    case("ini section", &["d.pov", "a.ini[Low]"]),
    case(
        "ini section, quoted, case-insensitive",
        &["d.pov", "\"a.ini[high]\""],
    ),
    case("ini section that does not exist", &["d.pov", "a.ini[None]"]),
    case("nested ini line with section", &["d.pov", "n.ini"]),
    case(
        "Include_Ini and unquoted value with spaces",
        &["d.pov", "sp.ini"],
    ),
    case("Library_Path list finds an ini; quoted names", &["q.ini"]),
    case("ini name without extension", &["d.pov", "a"]),
    case(
        "switch after ini overrides it",
        &["d.pov", "a.ini", "+W100", "-A"],
    ),
    case(
        "ini after switch overrides it",
        &["+W100", "+H50", "d.pov", "a.ini"],
    ),
    case("library path switch then ini", &["d.pov", "+Llib", "l.ini"]),
    case(
        "library path as KEY=VALUE then bare ini",
        &["d.pov", "Library_Path=lib", "l"],
    ),
    Case {
        povini: Some("pi.ini"),
        ..case("$POVINI replaces the system ini", &["d.pov"])
    },
    Case {
        povini: Some("missing.ini"),
        files: &[("povray.ini", "Width=19\nHeight=7\n")],
        ..case("$POVINI missing falls back to ./povray.ini", &["d.pov"])
    },
    Case {
        files: &[
            ("povray.ini", "Width=21\nHeight=9\n+A0.5\n"),
            ("home/.povray/3.7/povray.ini", "Width=99\nHeight=99\n"),
        ],
        ..case("./povray.ini before the user ini", &["d.pov"])
    },
    Case {
        files: &[(
            "home/.povray/3.7/povray.ini",
            "Width=33\nHeight=3\nAntialias=t\n",
        )],
        ..case("user ini before the system ini", &["d.pov"])
    },
    case(
        "case-insensitive switches and AA settings",
        &[
            "d.pov", "+w32", "+h24", "+a0.1", "+am2", "+r4", "+j0.5", "+ag1.8",
        ],
    ),
    case("AA on then off", &["d.pov", "+W16", "+H12", "+A0.2", "-A"]),
    case(
        "minus switch with value, then plus",
        &["d.pov", "+W16", "+H12", "-a0.4", "+a"],
    ),
    case(
        "AA by ini keys on the command line",
        &[
            "d.pov",
            "Width=16",
            "Height=12",
            "Antialias=on",
            "Sampling_Method=2",
            "Antialias_Depth=5",
            "Jitter=off",
            "Antialias_Gamma=1.8",
            "Antialias_Threshold=0.05",
        ],
    ),
    case(
        "fractional window",
        &[
            "d.pov", "+W64", "+H48", "+SR0.5", "+ER1", "+SC0.25", "+EC0.75",
        ],
    ),
    case(
        "pixel window, +EC1 means last",
        &["d.pov", "+W64", "+H48", "+SR10", "+ER20", "+SC1", "+EC1"],
    ),
    case(
        "window by ini keys, mixed",
        &[
            "d.pov",
            "+W64",
            "+H48",
            "Start_Row=0.2",
            "End_Row=0.6",
            "Start_Column=3",
            "End_Column=60",
        ],
    ),
    case(
        "non-integer pixel window",
        &[
            "d.pov", "+W64", "+H48", "+SR1.9", "+ER2.9", "+SC.1", "+EC0.33",
        ],
    ),
    case(
        "output name without extension",
        &["sub/d.pov", "+W8", "+H6", "+Ofoo"],
    ),
    case(
        "output name, other case extension",
        &["sub/d.pov", "+W8", "+H6", "+Ofoo.PNG"],
    ),
    case(
        "output name, other type's extension",
        &["sub/d.pov", "+W8", "+H6", "+Ofoo.tga"],
    ),
    case(
        "output name is a directory",
        &["sub/d.pov", "+W8", "+H6", "+Oout/"],
    ),
    case(
        "output name is only the extension",
        &["sub/d.pov", "+W8", "+H6", "+O.png"],
    ),
    case(
        "default output next to the input",
        &["sub/d.v1.pov", "+W8", "+H6"],
    ),
    case("Targa", &["d.pov", "+W8", "+H6", "+FT"]),
    case(
        "RLE Targa with alpha",
        &["d.pov", "+W8", "+H6", "+FC", "+UA"],
    ),
    case("PPM, BMP", &["d.pov", "+W8", "+H6", "+FP", "+FB"]),
    case("JPEG", &["d.pov", "+W8", "+H6", "+FJ"]),
    case("EXR", &["d.pov", "+W8", "+H6", "+FE"]),
    case("HDR", &["d.pov", "+W8", "+H6", "+FH"]),
    case("16-bit PNG", &["d.pov", "+W8", "+H6", "+FN16"]),
    case(
        "5-bit PNG with alpha",
        &["d.pov", "+W8", "+H6", "+fn5", "+ua"],
    ),
    case("grayscale PNG", &["d.pov", "+W8", "+H6", "+FNg"]),
    case("Bits_Per_Color and type by ini", &["d.pov", "t5.ini"]),
    case("no output file", &["d.pov", "+W8", "+H6", "-F"]),
    case(
        "Output_to_File=off",
        &["d.pov", "+W8", "+H6", "Output_to_File=off"],
    ),
    case("image to stdout", &["d.pov", "+W8", "+H6", "+O-", "+FT"]),
    case("animation, 1 digit", &["d.pov", "+W8", "+H6", "+KFF3"]),
    case(
        "animation with subset and cyclic",
        &[
            "d.pov", "+W8", "+H6", "+KFI2", "+KFF12", "+SF4", "+EF6", "+KC",
        ],
    ),
    case(
        "fractional subset",
        &["d.pov", "+W8", "+H6", "+KFF10", "+SF0.5", "+EF0.75"],
    ),
    case(
        "3-digit padding",
        &["d.pov", "+W8", "+H6", "+KFF100", "+SF98", "+EF99"],
    ),
    case(
        "cyclic pads to final+1",
        &["d.pov", "+W8", "+H6", "+KFF9", "+KC", "+SF8"],
    ),
    case(
        "negative initial frame",
        &["d.pov", "+W8", "+H6", "+KFI-3", "+KFF2"],
    ),
    case(
        "one-frame animation, NaN clock",
        &["d.pov", "+W8", "+H6", "+KFI3"],
    ),
    case(
        "clock range and frame step",
        &[
            "d.pov",
            "+W8",
            "+H6",
            "+KFF5",
            "+KI0.5",
            "+KF2.5",
            "Frame_Step=2",
        ],
    ),
    case(
        "Initial_Frame=0 is a still",
        &["d.pov", "+W8", "+H6", "+KFI0"],
    ),
    case("still with clock", &["d.pov", "+W8", "+H6", "+K0.5"]),
    case(
        "subset beyond the final frame",
        &["d.pov", "+W8", "+H6", "+KFF10", "+SF12", "+EF13"],
    ),
    case(
        "frame number longer than the padding",
        &["d.pov", "+W8", "+H6", "+Oabc", "+KFF9", "+SF12", "+EF12"],
    ),
    case(
        "animation into a directory from a subdirectory scene",
        &[
            "sub/d.pov",
            "+W8",
            "+H6",
            "+KFF12",
            "+Oout/q.png",
            "+SF3",
            "+EF4",
        ],
    ),
    case(
        "animation ini, cyclic, fractional subset, step",
        &["d.pov", "anim.ini"],
    ),
    case("animation ini section", &["d.pov", "anim.ini[two]"]),
    case("+A1 is not a 3.7 switch", &["d.pov", "+W8", "+H6", "+A1"]),
    case("// is not an INI comment", &["d.pov", "c1.ini"]),
    case("unknown KEY=VALUE", &["d.pov", "+W8", "+H6", "Nonsense=3"]),
    case("ini not on the library path", &["d.pov", "l.ini"]),
    case("no input file", &["+W8", "+H6"]),
];

/// What POV-Ray printed, per frame.
#[derive(Debug, Default)]
struct Seen {
    failed: bool,
    input: Option<String>,
    resolution: Option<String>,
    library_paths: Vec<String>,
    outputs: Vec<String>,
    antialias: Option<String>,
    frames_line: Option<(i64, i64)>,
    debug: Vec<(i64, String)>,
    stderr: String,
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

fn setup(c: &Case) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_dir(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/options-cases"),
        dir.path(),
    );
    std::fs::create_dir_all(dir.path().join("home")).unwrap();
    for (name, text) in c.files {
        let p = dir.path().join(name);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    dir
}

fn args_of(c: &Case) -> Vec<String> {
    let mut a: Vec<String> = c.args.iter().map(|s| s.to_string()).collect();
    // as pipov's workers get it: the user's arguments, then overrides
    a.push("-D".into());
    a
}

fn run_povray(c: &Case, dir: &Path) -> Seen {
    let mut cmd = Command::new(POVRAY);
    cmd.args(args_of(c))
        .current_dir(dir)
        .env("HOME", dir.join("home"))
        .env_remove("POVINI")
        .env_remove("POVINC");
    if let Some(p) = c.povini {
        cmd.env("POVINI", p);
    }
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("run {POVRAY}: {e} (apt-get install povray, or ci/install)"));
    parse(&String::from_utf8_lossy(&out.stderr))
}

/// Undo the console's wrapping at 80 columns: a continuation line starts with one space.
fn unwrap_lines(text: &str) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for l in text.lines() {
        let continuation = l.starts_with(' ') && !l.starts_with("  ");
        match lines.last_mut() {
            Some(prev) if continuation && !prev.is_empty() => {
                prev.push(' ');
                prev.push_str(l.trim_start());
            }
            _ => lines.push(l.to_string()),
        }
    }
    lines
}

fn parse(stderr: &str) -> Seen {
    let mut s = Seen {
        stderr: stderr.to_string(),
        ..Seen::default()
    };
    let lines = unwrap_lines(stderr);
    let mut in_libs = false;
    for l in &lines {
        if l.contains("Problem with option setting") || l.contains("Fatal error") {
            s.failed = true;
        }
        if in_libs {
            if let Some(p) = l.strip_prefix("    ") {
                if s.outputs.is_empty() {
                    s.library_paths.push(p.to_string());
                }
                continue;
            }
            in_libs = false;
        }
        if l.trim() == "Library paths:" {
            in_libs = s.outputs.is_empty();
        } else if let Some(v) = l.strip_prefix("  Input file: ") {
            s.input.get_or_insert_with(|| v.to_string());
        } else if let Some(v) = l.strip_prefix("  Image resolution.....") {
            s.resolution.get_or_insert_with(|| v.to_string());
        } else if let Some(v) = l.strip_prefix("  Output file") {
            s.outputs.push(v.trim_start_matches('.').to_string());
        } else if let Some(v) = l.strip_prefix("  Antialiasing.........") {
            s.antialias.get_or_insert_with(|| v.to_string());
        } else if let Some(v) = l.strip_prefix("  Initial Frame:") {
            let nums: Vec<i64> = v
                .split_whitespace()
                .filter_map(|w| w.parse().ok())
                .collect();
            s.frames_line.get_or_insert((nums[0], nums[1]));
        } else if let Some(v) = l.strip_prefix("PIPOV frame=") {
            let (n, clock) = v.split_once(" clock=").unwrap();
            s.debug.push((n.parse().unwrap(), clock.trim().to_string()));
        }
    }
    s
}

fn type_name(t: FileType) -> &'static str {
    match t {
        FileType::Png => "PNG",
        FileType::Tga => "Targa",
        FileType::TgaCompressed => "RLE Targa",
        FileType::Ppm => "PPM",
        FileType::Bmp => "BMP",
        FileType::Jpeg => "JPEG",
        FileType::Exr => "EXR",
        FileType::Hdr => "HDR",
    }
}

/// "NAME, 24 bpp PNG" -> (NAME, "24 bpp PNG").
fn split_output(v: &str) -> (String, String) {
    for (i, _) in v.match_indices(", ") {
        let rest = &v[i + 2..];
        if rest.starts_with(|c: char| c.is_ascii_digit()) || rest.starts_with("grayscale") {
            return (v[..i].to_string(), rest.to_string());
        }
    }
    (v.to_string(), String::new())
}

/// The antialiasing settings as POV-Ray's option summary shows them.
fn antialias_line(o: &Options) -> String {
    let aa = &o.antialias;
    if !aa.enabled {
        "Off".to_string()
    } else {
        let jitter = if aa.jitter {
            format!("{:.2}", aa.jitter_amount)
        } else {
            "Off".into()
        };
        format!(
            "On  (Method {}, Threshold {:.3}, Depth {}, Jitter {jitter}, Gamma {:.2})",
            aa.method, aa.threshold, aa.depth, aa.gamma
        )
    }
}

/// The output's format as POV-Ray's option summary shows it after the file name.
fn format_line(o: &Options) -> String {
    let out = &o.output;
    let alpha = if out.alpha { " with alpha" } else { "" };
    let t = type_name(out.file_type);
    if out.file_type == FileType::Jpeg {
        let q = out
            .compression
            .filter(|q| *q > 1)
            .unwrap_or(85)
            .clamp(0, 100);
        format!(
            "{} bpp, quality {q}%{alpha} {t}",
            8 * if out.alpha { 4 } else { 3 }
        )
    } else if out.grayscale {
        format!("grayscale{alpha} {t}")
    } else {
        let bpp = u32::from(out.bit_depth) * if out.alpha { 4 } else { 3 };
        format!("{bpp} bpp{alpha} {t}")
    }
}

fn compare(c: &Case, o: &Options, seen: &Seen) -> Vec<String> {
    let mut bad = Vec::new();
    let mut check = |what: &str, pov: String, ours: String| {
        if pov != ours {
            bad.push(format!("{what}: povray {pov:?}, pipov {ours:?}"));
        }
    };
    check(
        "input file",
        seen.input.clone().unwrap_or_default(),
        o.input_file.to_string_lossy().into_owned(),
    );
    let w = o.window;
    check(
        "resolution",
        seen.resolution.clone().unwrap_or_default(),
        format!(
            "{} by {} (rows {} to {}, columns {} to {}).",
            o.width, o.height, w.start_row, w.end_row, w.start_col, w.end_col
        ),
    );
    check(
        "library paths",
        seen.library_paths.join(":"),
        o.library_paths
            .iter()
            .map(|p| p.to_string_lossy().into_owned())
            .collect::<Vec<_>>()
            .join(":"),
    );
    check(
        "antialiasing",
        seen.antialias.clone().unwrap_or_default(),
        antialias_line(o),
    );

    // frames and clocks, from the scene's own #debug line
    let frames = o.frames();
    check(
        "frame numbers",
        format!("{:?}", seen.debug.iter().map(|d| d.0).collect::<Vec<_>>()),
        format!("{:?}", frames.iter().map(|f| f.number).collect::<Vec<_>>()),
    );
    for (d, f) in seen.debug.iter().zip(&frames) {
        let ours = if f.clock.is_nan() {
            "nan".to_string()
        } else {
            format!("{:.9}", f.clock)
        };
        let pov = d.1.trim_start_matches('-');
        let pov = if pov == "nan" { pov } else { d.1.as_str() };
        check(&format!("clock of frame {}", d.0), pov.to_string(), ours);
    }
    if let Some((i, f)) = seen.frames_line {
        check(
            "Initial/Final Frame",
            format!("{i} {f}"),
            format!("{} {}", o.animation.initial_frame, o.animation.final_frame),
        );
    }

    // output file per frame
    let disabled = seen.outputs.iter().all(|v| v.starts_with(": Disabled"));
    if disabled {
        check(
            "output",
            "disabled".into(),
            if o.output.to_file {
                "enabled"
            } else {
                "disabled"
            }
            .into(),
        );
    } else {
        for (i, v) in seen.outputs.iter().enumerate() {
            let (name, rest) = split_output(v);
            let frame = frames.get(i).map(|f| f.number);
            let ours_name = if o.output.to_stdout {
                "stdout".to_string()
            } else {
                o.output_path(if o.is_animation() { frame } else { None })
                    .map(|p| p.to_string_lossy().into_owned())
                    .unwrap_or_default()
            };
            check(&format!("output name #{i}"), name, ours_name);
            check(&format!("output format #{i}"), rest, format_line(o));
        }
    }
    let _ = c;
    bad
}

#[test]
fn options_match_povray() {
    assert!(
        Path::new(POVRAY).exists(),
        "{POVRAY} is needed for this test: apt-get install povray povray-includes \
         povray-examples (or run ci/install)"
    );
    assert!(CASES.len() >= 30);
    let failures = Mutex::new(Vec::<String>::new());
    let next = Mutex::new(0usize);
    std::thread::scope(|scope| {
        for _ in 0..12 {
            scope.spawn(|| {
                loop {
                    let i = {
                        let mut n = next.lock().unwrap();
                        *n += 1;
                        *n - 1
                    };
                    let Some(c) = CASES.get(i) else { break };
                    let dir = setup(c);
                    let seen = run_povray(c, dir.path());
                    let env = Environment {
                        cwd: dir.path().to_path_buf(),
                        povini: c.povini.map(PathBuf::from),
                        home: Some(dir.path().join("home")),
                        system_ini: PathBuf::from(SYSTEM_INI),
                    };
                    let ours = resolve(&args_of(c), &env);
                    let problems = match (&ours, seen.failed) {
                        (Err(_), true) => Vec::new(),
                        (Err(e), false) => vec![format!("pipov refused ({e}) but povray ran")],
                        (Ok(_), true) => vec!["povray failed but pipov accepted".to_string()],
                        (Ok(o), false) => compare(c, o, &seen),
                    };
                    if !problems.is_empty() {
                        failures.lock().unwrap().push(format!(
                            "case '{}' {:?}:\n  {}\n--- povray stderr (tail) ---\n{}",
                            c.name,
                            c.args,
                            problems.join("\n  "),
                            tail(&seen.stderr, 25)
                        ));
                    }
                }
            });
        }
    });
    let failures = failures.into_inner().unwrap();
    assert!(
        failures.is_empty(),
        "{} of {} cases differ from povray:\n\n{}",
        failures.len(),
        CASES.len(),
        failures.join("\n\n")
    );
}

fn tail(s: &str, n: usize) -> String {
    let lines: Vec<&str> = s.lines().collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}
