//! POV-Ray's options as POV-Ray itself resolves them: `.ini` files (with `[section]` selection),
//! `+X`/`-X` switches, `KEY=VALUE` tokens, the povray.ini lookup (`$POVINI`, `./povray.ini`,
//! `~/.povray/3.7/povray.ini`, `/etc/povray/3.7/povray.ini`), later settings overriding earlier ones,
//! and the names of the output files. Pure: reads files, never runs POV-Ray.
//!
//! Workers get the user's arguments verbatim followed by pipov's own overrides, so POV-Ray resolves
//! every option itself; this model only has to know what pipov plans with (resolution, window,
//! antialiasing, frames and clock, output names and format) and which options it must refuse.
//!
//! The rules here were read in the POV-Ray 3.7 source and then measured on Debian's
//! `povray` 3.7.0.10; `tests/options_vs_povray.rs` compares this model with the real binary and
//! `docs/OPTIONS.md` lists every option and what pipov does with it.

mod error;
mod file_type;
mod naming;
mod parser;
mod tables;

pub use error::OptionsError;
pub use file_type::FileType;
pub use naming::render_state_path;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// Where POV-Ray looks for its configuration, captured once so that resolving is pure.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Environment {
    /// The directory POV-Ray would run in (pipov's current directory).
    pub cwd: PathBuf,
    /// `$POVINI`, if set.
    pub povini: Option<PathBuf>,
    /// `$HOME`, if set.
    pub home: Option<PathBuf>,
    /// The system-wide povray.ini (`/etc/povray/3.7/povray.ini` on Debian).
    pub system_ini: PathBuf,
}

impl Environment {
    pub fn from_process() -> std::io::Result<Environment> {
        Ok(Environment {
            cwd: std::env::current_dir()?,
            povini: std::env::var_os("POVINI").map(PathBuf::from),
            home: std::env::var_os("HOME").map(PathBuf::from),
            system_ini: PathBuf::from("/etc/povray/3.7/povray.ini"),
        })
    }
}

/// A pixel window, 1-based and inclusive, as POV-Ray prints it ("rows 1 to 48, columns 1 to 64").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PixelWindow {
    pub start_row: u32,
    pub end_row: u32,
    pub start_col: u32,
    pub end_col: u32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Antialias {
    pub enabled: bool,
    /// `Sampling_Method`: 1 (non-recursive, the default) or 2 (adaptive recursive).
    pub method: u8,
    pub threshold: f64,
    pub depth: u32,
    pub jitter: bool,
    pub jitter_amount: f64,
    pub gamma: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Animation {
    pub initial_frame: i64,
    pub final_frame: i64,
    pub initial_clock: f64,
    pub final_clock: f64,
    /// `Subset_Start_Frame` resolved to a frame number, if given.
    pub subset_start: Option<i64>,
    /// `Subset_End_Frame` resolved to a frame number, if given.
    pub subset_end: Option<i64>,
    pub frame_step: i64,
    pub cyclic: bool,
    pub field_render: bool,
    pub odd_field: bool,
    /// `Clock` (`+K`): the clock of a still (the animation loop replaces it per frame).
    pub clock: f64,
    /// Whether POV-Ray runs its animation loop: not when `Initial_Frame` and `Final_Frame`
    /// (each 0 when unset) are both 0 or both 1. `+KFF5` alone, or `+KFI3 +KFF3`, is a
    /// one-frame animation whose file name carries the frame number.
    pub animation_loop: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Output {
    /// `Output_to_File`.
    pub to_file: bool,
    /// `+O-`: the image goes to standard output.
    pub to_stdout: bool,
    pub file_type: FileType,
    /// Bits per colour channel as written: `Bits_Per_Color` (`+FN16` gives 16) clipped to
    /// 5..=16; always 8 for JPEG.
    pub bit_depth: u8,
    /// `Output_Alpha` (`+UA`).
    pub alpha: bool,
    /// `Output_File_Name` as given (a file name or a directory ending in `/`), if any.
    pub file_name: Option<String>,
    /// `Grayscale_Output` (`+FNg`, `+FPg`).
    pub grayscale: bool,
    /// `Compression` (JPEG quality, PNG compression), if given.
    pub compression: Option<i32>,
}

/// One frame of an animation (or the single frame of a still).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    pub number: i64,
    pub clock: f64,
}

/// Everything pipov knows about a POV-Ray invocation after resolving it as POV-Ray would.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Options {
    /// The user's POV-Ray arguments, verbatim, in order (passed on to every worker).
    pub args: Vec<String>,
    /// `Input_File_Name`, as POV-Ray will open it (relative to the working directory).
    pub input_file: PathBuf,
    pub width: u32,
    pub height: u32,
    /// The render window (`+SR/+ER/+SC/+EC`) in pixels; the whole image when not given.
    pub window: PixelWindow,
    pub antialias: Antialias,
    /// `Render_Block_Size` (default 32): the grid that exact windows must be aligned to.
    pub render_block_size: u32,
    pub animation: Animation,
    pub output: Output,
    /// `Dither` (`+TH`; note `+UD` is `Draw_Vistas`, not dithering).
    pub dither: bool,
    /// `Continue_Trace` (`+C`).
    pub continue_trace: bool,
    /// `Library_Path` entries, in order, duplicates removed (as POV-Ray does); relative entries
    /// are relative to the working directory.
    pub library_paths: Vec<PathBuf>,
    /// `Work_Threads` (`+WT`), if given.
    pub work_threads: Option<u32>,
    /// `Debug_Console` (`+GD`/`-GD`): whether `#debug` text is shown.
    pub debug_console: bool,
    /// `Include_Header` (`+HI`), if any.
    pub include_header: Option<String>,
    /// The language version set by an option (`Version=`, `+MV`), if one is.
    pub version: Option<f32>,
    /// `Declare=NAME=VALUE` constants, in order.
    pub declares: Vec<(String, String)>,
    /// The INI files POV-Ray reads for these options (povray.ini first, if one is found), as
    /// paths it opens.
    #[serde(default)]
    pub ini_files: Vec<PathBuf>,
}

impl Options {
    /// True when POV-Ray runs its animation loop (see [`Animation::animation_loop`]): then
    /// output names carry the frame number.
    pub fn is_animation(&self) -> bool {
        self.animation.animation_loop
    }

    /// The frames POV-Ray would render, in order, with their clock values (subset applied).
    /// A still is one frame numbered 0 (`frame_number` is 0 in a still) at `Clock`.
    pub fn frames(&self) -> Vec<Frame> {
        let a = &self.animation;
        if !a.animation_loop {
            return vec![Frame {
                number: 0,
                clock: a.clock,
            }];
        }
        let (initial, last) = a.effective_range();
        let start = a.subset_start.unwrap_or(initial);
        let end = a
            .subset_end
            .unwrap_or(if a.cyclic { last - 1 } else { last });
        let delta = a.clock_delta();
        let step = a.frame_step.max(1);
        let clock_of = |n: i64| ((delta * (n - initial) as f64) + a.initial_clock) as f32 as f64;
        let mut frames = vec![Frame {
            number: start,
            clock: clock_of(start),
        }];
        let mut n = start;
        while n + step <= end {
            n += step;
            frames.push(Frame {
                number: n,
                clock: clock_of(n),
            });
        }
        frames
    }

    /// Digits of the frame number in output names: the width of the final frame number (one
    /// more than `Final_Frame` for a cyclic animation).
    pub fn frame_digits(&self) -> usize {
        let mut digits = 1;
        let mut i = self.animation.effective_range().1;
        while i >= 10 {
            digits += 1;
            i /= 10;
        }
        digits
    }

    /// The file POV-Ray would write for `frame` (None for a still), relative to the working
    /// directory unless `Output_File_Name` is absolute. None when output goes nowhere or to stdout.
    /// For a still the frame is ignored.
    pub fn output_path(&self, frame: Option<i64>) -> Option<PathBuf> {
        if !self.output.to_file || self.output.to_stdout {
            return None;
        }
        Some(PathBuf::from(naming::output_file_name(
            self.output.file_name.as_deref(),
            &self.input_file.to_string_lossy(),
            &self.extension(),
            self.numbered(frame),
        )))
    }

    /// The file name POV-Ray would write for `frame` if `Output_File_Name` were the directory `dir`.
    pub fn output_path_in(&self, dir: &Path, frame: Option<i64>) -> PathBuf {
        let dir = format!("{}/", dir.to_string_lossy());
        PathBuf::from(naming::output_file_name(
            Some(&dir),
            &self.input_file.to_string_lossy(),
            &self.extension(),
            self.numbered(frame),
        ))
    }

    fn extension(&self) -> String {
        format!(".{}", self.output.file_type.extension())
    }

    fn numbered(&self, frame: Option<i64>) -> Option<(i64, usize)> {
        if self.is_animation() {
            frame.map(|f| (f, self.frame_digits()))
        } else {
            None
        }
    }
}

impl Animation {
    /// `(initial, final)` as the animation loop uses them: `Initial_Frame` at least 0,
    /// `Final_Frame` at least `Initial_Frame`, plus one for a cyclic animation.
    pub fn effective_range(&self) -> (i64, i64) {
        let initial = self.initial_frame.max(0);
        let last = self.final_frame.max(initial) + i64::from(self.cyclic);
        (initial, last)
    }

    /// `clock_delta`: (Final_Clock - Initial_Clock) / (final - initial), in POV-Ray's
    /// precision (the clocks are 32-bit floats, the quotient a double). NaN or infinite for a
    /// one-frame animation, as in POV-Ray.
    pub fn clock_delta(&self) -> f64 {
        let (initial, last) = self.effective_range();
        let span = (self.final_clock as f32 - self.initial_clock as f32) as f64;
        span / (last - initial) as f64
    }
}

/// Options that cannot work when many POV-Ray processes render parts of one job, with why.
const REFUSED_STRINGS: &[(&str, &str, &str)] = &[
    (
        "All_File",
        "+GA<file>",
        "every worker would write the same stream file",
    ),
    (
        "Debug_File",
        "+GD<file>",
        "every worker would write the same stream file",
    ),
    (
        "Fatal_File",
        "+GF<file>",
        "every worker would write the same stream file",
    ),
    (
        "Render_File",
        "+GR<file>",
        "every worker would write the same stream file",
    ),
    (
        "Statistic_File",
        "+GS<file>",
        "every worker would write the same stream file",
    ),
    (
        "Warning_File",
        "+GW<file>",
        "every worker would write the same stream file",
    ),
    (
        "Create_Ini",
        "+GI<file>",
        "every worker would write the same INI file",
    ),
    (
        "Pre_Scene_Command",
        "Pre_Scene_Command",
        "shell-outs would run once per worker, not once per scene",
    ),
    (
        "Pre_Frame_Command",
        "Pre_Frame_Command",
        "shell-outs would run once per worker task, not once per frame",
    ),
    (
        "Post_Frame_Command",
        "Post_Frame_Command",
        "shell-outs would run on partial scratch images, once per task",
    ),
    (
        "Post_Scene_Command",
        "Post_Scene_Command",
        "shell-outs would run once per worker, not once per scene",
    ),
    (
        "User_Abort_Command",
        "User_Abort_Command",
        "shell-outs would run once per worker",
    ),
    (
        "Fatal_Error_Command",
        "Fatal_Error_Command",
        "shell-outs would run once per worker",
    ),
];

const REFUSED_FLAGS: &[(&str, &str, &str)] = &[
    (
        "Radiosity_To_File",
        "+RFO",
        "every worker would write the same radiosity cache file",
    ),
    (
        "Real_Time_Raytracing",
        "+RTR",
        "real-time raytracing writes no frames",
    ),
    (
        "Clockless_Animation",
        "+KLA",
        "clockless animation keeps one parsed scene across frames, which split runs cannot",
    ),
];

fn refused(option: &str, why: &str) -> OptionsError {
    OptionsError::Refused {
        option: option.to_string(),
        why: why.to_string(),
    }
}

/// The povray.ini POV-Ray reads (only the first that exists): `$POVINI`,
/// `./povray.ini`, `~/.povray/3.7/povray.ini`, the system one, `~/.povrayrc`.
/// (`vfe/unix/unixoptions.cpp`, `Process_povray_ini`; measured.)
fn povray_ini(env: &Environment) -> Option<String> {
    let exists = |name: &str| {
        let p = Path::new(name);
        let p = if p.is_absolute() {
            p.to_path_buf()
        } else {
            env.cwd.join(p)
        };
        p.is_file()
    };
    let mut candidates: Vec<String> = Vec::new();
    if let Some(p) = &env.povini {
        candidates.push(p.to_string_lossy().into_owned());
    }
    candidates.push("./povray.ini".into());
    let home = env
        .home
        .as_ref()
        .map(|h| h.to_string_lossy().into_owned())
        .filter(|h| !h.is_empty());
    if let Some(h) = &home {
        candidates.push(format!("{h}/.povray/3.7/povray.ini"));
    }
    candidates.push(env.system_ini.to_string_lossy().into_owned());
    if let Some(h) = &home {
        candidates.push(format!("{h}/.povrayrc"));
    }
    candidates.into_iter().find(|c| exists(c))
}

/// The povray.ini POV-Ray started in `env` reads, if any, as the path it opens.
pub fn povray_ini_file(env: &Environment) -> Option<PathBuf> {
    povray_ini(env).map(|p| env.cwd.join(p))
}

/// Where Debian's POV-Ray keeps its include files; added when no povray.ini is found.
const DEFAULT_LIBRARY_PATH: &str = "/usr/share/povray-3.7/include";

/// Resolve POV-Ray arguments exactly as `povray ARGS` would, in `env`.
/// Whether `key` is one of POV-Ray's INI keys (compared without case).
pub fn is_ini_key(key: &str) -> bool {
    tables::ini_key(key).is_some()
}

/// The attributes `args` set, with the INI files they name but without povray.ini (this
/// machine's own), each with how it was written (`+W320`, `Width=320 in a.ini`): what a farm
/// plan's arguments bring in, for its allowlist. Library paths and declarations count as
/// `Library_Path` and `Declare`.
pub fn attributes_set_by(
    args: &[String],
    cwd: &std::path::Path,
) -> Result<Vec<(String, String)>, OptionsError> {
    let mut parser = parser::Parser::new(cwd);
    for a in args {
        parser
            .parse_command(a)
            .map_err(|e| e.into_options_error(a))?;
    }
    let st = parser.store;
    let mut set: Vec<(String, String)> = (st.origin.iter())
        .map(|(attr, how)| (attr.to_string(), how.clone()))
        .collect();
    for p in &st.library_paths {
        set.push(("Library_Path".into(), p.clone()));
    }
    if let Some((name, value)) = st.declares.first() {
        set.push(("Declare".into(), format!("{name}={value}")));
    }
    set.sort();
    Ok(set)
}

pub fn resolve(args: &[String], env: &Environment) -> Result<Options, OptionsError> {
    if let Some(a) = args
        .iter()
        .find(|a| tables::UNIX_ONLY_ARGS.contains(&a.as_str()))
    {
        return Err(refused(a, "POV-Ray prints information and renders nothing"));
    }
    let mut parser = parser::Parser::new(&env.cwd);
    let ini = povray_ini(env);
    if let Some(ini) = &ini {
        parser
            .parse_file(ini)
            .map_err(|e| e.into_options_error(ini))?;
    }
    for a in args {
        parser
            .parse_command(a)
            .map_err(|e| e.into_options_error(a))?;
    }
    let ini_files = parser.ini_files;
    let st = parser.store;

    refuse_unsupported(&st)?;

    let input = st.str("Input_File_Name").ok_or(OptionsError::NoInput)?;
    if input == "-" || input == "stdin" {
        return Err(refused(
            "Input_File_Name=-",
            "workers cannot share the scene from standard input",
        ));
    }
    let file_name = st
        .str("Output_File_Name")
        .filter(|n| !n.is_empty())
        .map(str::to_string);
    if file_name.as_deref() == Some("stderr") {
        return Err(refused(
            "Output_File_Name=stderr",
            "the image would mix with POV-Ray's messages",
        ));
    }

    let positive = |attr: &str, default: i32| -> Result<u32, OptionsError> {
        let v = st.int(attr).unwrap_or(default);
        u32::try_from(v)
            .ok()
            .filter(|v| *v > 0)
            .ok_or_else(|| OptionsError::BadValue {
                option: attr.to_string(),
                value: v.to_string(),
                why: "must be at least 1".into(),
            })
    };
    let width = positive("Width", 160)?;
    let height = positive("Height", 120)?;
    let window = pixel_window(&st, width, height)?;

    let block = st.int("Render_Block_Size").unwrap_or(32);
    if block < 4 {
        return Err(OptionsError::BadValue {
            option: "Render_Block_Size".into(),
            value: block.to_string(),
            why: "POV-Ray refuses block sizes below 4".into(),
        });
    }

    let antialias = antialias(&st);

    let animation = animation(&st);

    let output = output(&st, file_name);

    let library_paths = library_paths(&st, ini.is_none());

    Ok(Options {
        args: args.to_vec(),
        input_file: PathBuf::from(input),
        width,
        height,
        window,
        antialias,
        render_block_size: block as u32,
        animation,
        output,
        dither: st.bool("Dither").unwrap_or(false),
        continue_trace: st.bool("Continue_Trace").unwrap_or(false),
        library_paths,
        work_threads: st
            .int("Work_Threads")
            .and_then(|t| u32::try_from(t).ok())
            .filter(|t| *t > 0),
        debug_console: st.bool("Debug_Console").unwrap_or(true),
        include_header: st
            .str("Include_Header")
            .filter(|h| !h.is_empty())
            .map(str::to_string),
        declares: st.declares.clone(),
        version: st.float("Version"),
        ini_files,
    })
}

/// Refuse the options pipov cannot honour when they are set.
fn refuse_unsupported(st: &parser::Store) -> Result<(), OptionsError> {
    for (attr, switch, why) in REFUSED_STRINGS {
        if st.str(attr).is_some_and(|v| !v.trim().is_empty()) {
            let how = st.origin.get(attr).cloned().unwrap_or_default();
            return Err(refused(&format!("{attr} ({switch}): {how}"), why));
        }
    }
    for (attr, switch, why) in REFUSED_FLAGS {
        if st.bool(attr) == Some(true) {
            return Err(refused(&format!("{attr} ({switch})"), why));
        }
    }
    Ok(())
}

/// The antialiasing options, clamped as POV-Ray clamps them.
fn antialias(st: &parser::Store) -> Antialias {
    let enabled = st.bool("Antialias").unwrap_or(false);
    let jitter_amount = f64::from(st.float("Jitter_Amount").unwrap_or(1.0).clamp(0.0, 1.0));
    let jitter = st.bool("Jitter").unwrap_or(true) && jitter_amount > 0.0;
    Antialias {
        enabled,
        method: st.int("Sampling_Method").unwrap_or(1).clamp(0, 3) as u8,
        threshold: f64::from(
            st.float("Antialias_Threshold")
                .unwrap_or(0.3)
                .clamp(0.0, 1.0),
        ),
        depth: st.int("Antialias_Depth").unwrap_or(3).clamp(1, 9) as u32,
        jitter,
        jitter_amount: if jitter { jitter_amount } else { 0.0 },
        gamma: f64::from(st.float("Antialias_Gamma").unwrap_or(2.5)),
    }
}

/// The output options; `file_name`: `Output_File_Name`, unless empty.
fn output(st: &parser::Store, file_name: Option<String>) -> Output {
    let file_type = st
        .str("Output_File_Type")
        .and_then(|c| parser::file_type_code(c.as_bytes()[0]))
        .unwrap_or(FileType::Png);
    let bits = st.int("Bits_Per_Color").unwrap_or(8).clamp(5, 16) as u8;
    Output {
        to_file: st.bool("Output_To_File").unwrap_or(true),
        to_stdout: matches!(file_name.as_deref(), Some("-" | "stdout")),
        file_type,
        bit_depth: if file_type == FileType::Jpeg { 8 } else { bits },
        alpha: st.bool("Output_Alpha").unwrap_or(false),
        file_name,
        grayscale: st.bool("Grayscale_Output").unwrap_or(false),
        compression: st.int("Compression"),
    }
}

/// The library paths in order, each once; POV-Ray's default last when no `povray.ini` is
/// read (`no_ini`).
fn library_paths(st: &parser::Store, no_ini: bool) -> Vec<PathBuf> {
    let mut library_paths: Vec<PathBuf> = Vec::new();
    let mut all = st.library_paths.clone();
    if no_ini {
        all.push(DEFAULT_LIBRARY_PATH.into());
    }
    for p in all {
        let p = PathBuf::from(p);
        if !library_paths.contains(&p) {
            library_paths.push(p);
        }
    }
    library_paths
}

/// The render window, as POV-Ray computes it (`View::StartRender`, and the same formula in the
/// option summary): a start in [0,1) or an end in [0,1] is a fraction of the size (start pixel
/// `int(size * f)`, end pixel `int(size * f) - 1`, 0-based), anything else a 1-based pixel.
fn pixel_window(st: &parser::Store, width: u32, height: u32) -> Result<PixelWindow, OptionsError> {
    let start = |attr: &str, size: u32| -> i64 {
        let f = st.float(attr).unwrap_or(1.0);
        if (0.0..1.0).contains(&f) {
            (f64::from(size) * f64::from(f)) as i64
        } else {
            (f64::from(f) - 1.0) as i64
        }
    };
    let end = |attr: &str, size: u32| -> i64 {
        let f = st.float(attr).unwrap_or(size as f32);
        if (0.0..=1.0).contains(&f) {
            (f64::from(size) * f64::from(f)) as i64 - 1
        } else {
            (f64::from(f) - 1.0) as i64
        }
    };
    let (top, bottom) = (start("Start_Row", height), end("End_Row", height));
    let (left, right) = (start("Start_Column", width), end("End_Column", width));
    let h = i64::from(height);
    let w = i64::from(width);
    if top < 0 || left < 0 || top >= h || left >= w {
        return Err(OptionsError::BadValue {
            option: "Start_Row/Start_Column".into(),
            value: format!("row {} column {}", top + 1, left + 1),
            why: "POV-Ray stops with \"Invalid start column or row\"".into(),
        });
    }
    if bottom < top || right < left || bottom >= h || right >= w {
        return Err(OptionsError::BadValue {
            option: "End_Row/End_Column".into(),
            value: format!("row {} column {}", bottom + 1, right + 1),
            why: "POV-Ray stops with \"Invalid end column or row\"".into(),
        });
    }
    Ok(PixelWindow {
        start_row: (top + 1) as u32,
        end_row: (bottom + 1) as u32,
        start_col: (left + 1) as u32,
        end_col: (right + 1) as u32,
    })
}

/// The animation settings, with subsets resolved as `AnimationProcessing` does: a subset value
/// of 0 or >= 1 is a frame number (truncated), one in (0,1) a fraction of the frame count;
/// starts below `Initial_Frame` become `Initial_Frame`, ends below the start become the start,
/// and nothing is clamped to `Final_Frame` (`+KFF10 +SF12 +EF15` renders frames 12 to 15).
fn animation(st: &parser::Store) -> Animation {
    let initial_raw = st.int("Initial_Frame");
    let final_raw = st.int("Final_Frame");
    let still = matches!(
        (initial_raw.unwrap_or(0), final_raw.unwrap_or(0)),
        (0, 0) | (1, 1)
    );
    let mut a = Animation {
        initial_frame: i64::from(initial_raw.unwrap_or(1)),
        final_frame: i64::from(final_raw.unwrap_or(1)),
        initial_clock: f64::from(st.float("Initial_Clock").unwrap_or(0.0)),
        final_clock: f64::from(st.float("Final_Clock").unwrap_or(1.0)),
        subset_start: None,
        subset_end: None,
        frame_step: i64::from(st.int("Frame_Step").unwrap_or(1).max(1)),
        cyclic: st.bool("Cyclic_Animation").unwrap_or(false),
        field_render: st.bool("Field_Render").unwrap_or(false),
        odd_field: st.bool("Odd_Field").unwrap_or(false),
        clock: f64::from(st.float("Clock").unwrap_or(0.0)),
        animation_loop: !still,
    };
    let (initial, last) = a.effective_range();
    let resolve = |f: f32| -> i64 {
        let f = f.max(0.0);
        if f == 0.0 || f >= 1.0 {
            f as i32 as i64
        } else {
            (((last - initial + 1) as i32) as f32 * f) as i32 as i64
        }
    };
    let subset = |attr: &str| -> Option<f32> {
        match st.get(attr) {
            Some(parser::Value::Float(f)) => Some(*f),
            Some(parser::Value::Int(i)) => Some(*i as f32),
            _ => None,
        }
    };
    if let Some(f) = subset("Subset_Start_Frame") {
        a.subset_start = Some(resolve(f).max(initial));
    }
    if let Some(f) = subset("Subset_End_Frame") {
        let start = a.subset_start.unwrap_or(initial);
        a.subset_end = Some(resolve(f).max(start));
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env_in(dir: &Path) -> Environment {
        Environment {
            cwd: dir.to_path_buf(),
            povini: None,
            home: Some(dir.join("home")),
            system_ini: dir.join("no-system.ini"),
        }
    }

    fn resolve_in(dir: &Path, args: &[&str]) -> Result<Options, OptionsError> {
        let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        resolve(&args, &env_in(dir))
    }

    #[test]
    fn defaults_without_any_ini() {
        let d = tempfile::tempdir().unwrap();
        let o = resolve_in(d.path(), &["s.pov"]).unwrap();
        assert_eq!((o.width, o.height), (160, 120));
        assert_eq!(o.output.file_type, FileType::Png);
        assert_eq!(o.library_paths, vec![PathBuf::from(DEFAULT_LIBRARY_PATH)]);
        assert!(!o.is_animation());
        assert_eq!(
            o.frames(),
            vec![Frame {
                number: 0,
                clock: 0.0
            }]
        );
        assert_eq!(o.output_path(None), Some(PathBuf::from("s.png")));
    }

    #[test]
    fn povray_ini_lookup_takes_the_first_that_exists() {
        let d = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(d.path().join("home/.povray/3.7")).unwrap();
        std::fs::write(d.path().join("home/.povray/3.7/povray.ini"), "Width=33\n").unwrap();
        std::fs::write(d.path().join("pi.ini"), "Width=22\n").unwrap();
        let mut env = env_in(d.path());
        let args = vec!["s.pov".to_string()];
        assert_eq!(resolve(&args, &env).unwrap().width, 33);
        std::fs::write(d.path().join("povray.ini"), "Width=11\n").unwrap();
        assert_eq!(resolve(&args, &env).unwrap().width, 11);
        env.povini = Some("pi.ini".into());
        assert_eq!(resolve(&args, &env).unwrap().width, 22);
        env.povini = Some("missing.ini".into());
        assert_eq!(resolve(&args, &env).unwrap().width, 11);
    }

    #[test]
    fn nested_inis_resolve_against_the_working_directory() {
        let d = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(d.path().join("s")).unwrap();
        std::fs::write(d.path().join("s/n.ini"), "Height=7\nx.ini\n").unwrap();
        std::fs::write(d.path().join("x.ini"), "Width=55\n[Big]\nWidth=99\n").unwrap();
        std::fs::write(d.path().join("s/x.ini"), "Width=66\n").unwrap();
        let o = resolve_in(d.path(), &["s.pov", "s/n.ini"]).unwrap();
        assert_eq!((o.width, o.height), (55, 7));
        let o = resolve_in(d.path(), &["s.pov", "\"x.ini[big]\""]).unwrap();
        assert_eq!(o.width, 99);
        let o = resolve_in(d.path(), &["s.pov", "x"]).unwrap();
        assert_eq!(o.width, 55);
    }

    #[test]
    fn windows_fractions_and_pixels() {
        let d = tempfile::tempdir().unwrap();
        let w = |a: &[&str]| {
            let mut v = vec!["s.pov", "+W64", "+H48"];
            v.extend_from_slice(a);
            resolve_in(d.path(), &v).map(|o| o.window)
        };
        let pw = |sr, er, sc, ec| PixelWindow {
            start_row: sr,
            end_row: er,
            start_col: sc,
            end_col: ec,
        };
        assert_eq!(
            w(&["+SR0.5", "+ER1", "+SC0.25", "+EC0.75"]).unwrap(),
            pw(25, 48, 17, 48)
        );
        assert_eq!(
            w(&["+SR10", "+ER20", "+SC1", "+EC1"]).unwrap(),
            pw(10, 20, 1, 64)
        );
        assert_eq!(
            w(&["+SR1.9", "+ER2.9", "+SC0.1", "+EC0.33"]).unwrap(),
            pw(1, 2, 7, 21)
        );
        assert!(w(&["+SR100"]).is_err());
        assert!(w(&["+ER0"]).is_err());
    }

    #[test]
    fn frames_clock_subset_cyclic() {
        let d = tempfile::tempdir().unwrap();
        let o = resolve_in(
            d.path(),
            &["s.pov", "+KFI2", "+KFF12", "+SF4", "+EF6", "+KC"],
        )
        .unwrap();
        let f = o.frames();
        assert_eq!(
            f.iter().map(|f| f.number).collect::<Vec<_>>(),
            vec![4, 5, 6]
        );
        assert_eq!(f[0].clock, (2.0f64 / 11.0) as f32 as f64);
        assert_eq!(o.output_path(Some(4)), Some(PathBuf::from("s04.png")));
        let o = resolve_in(d.path(), &["s.pov", "+KFF10", "+SF0.5", "+EF0.75"]).unwrap();
        assert_eq!(
            o.frames().iter().map(|f| f.number).collect::<Vec<_>>(),
            vec![5, 6, 7]
        );
        let o = resolve_in(d.path(), &["s.pov", "+KFF5"]).unwrap();
        assert!(o.is_animation());
        let o = resolve_in(d.path(), &["s.pov", "+KFI1", "+KFF1"]).unwrap();
        assert!(!o.is_animation());
        let o = resolve_in(d.path(), &["s.pov", "+KFI3"]).unwrap();
        assert!(o.is_animation());
        assert_eq!(o.frames().len(), 1);
        assert!(o.frames()[0].clock.is_nan());
        let o = resolve_in(d.path(), &["s.pov", "+KFF9", "Frame_Step=4"]).unwrap();
        assert_eq!(
            o.frames().iter().map(|f| f.number).collect::<Vec<_>>(),
            vec![1, 5, 9]
        );
    }

    #[test]
    fn refusals_name_the_option() {
        let d = tempfile::tempdir().unwrap();
        for a in [
            "+GFfatal.txt",
            "Debug_File=x",
            "All_File=y",
            "+GIout.ini",
            "+RFO",
            "-h",
        ] {
            match resolve_in(d.path(), &["s.pov", a]) {
                Err(OptionsError::Refused { option, .. }) => assert!(!option.is_empty()),
                other => panic!("{a}: {other:?}"),
            }
        }
        assert!(resolve_in(d.path(), &["s.pov", "+GD", "-GA", "+GF"]).is_ok());
        assert!(matches!(
            resolve_in(d.path(), &["+W3"]),
            Err(OptionsError::NoInput)
        ));
    }

    #[test]
    fn output_in_directory_for_stock_renders() {
        let d = tempfile::tempdir().unwrap();
        let o = resolve_in(d.path(), &["sub/s.pov", "+KFF100", "+FT"]).unwrap();
        assert_eq!(
            o.output_path_in(Path::new("/tmp/stock"), Some(7)),
            PathBuf::from("/tmp/stock/s007.tga")
        );
        assert_eq!(o.output_path(Some(7)), Some(PathBuf::from("sub/s007.tga")));
        let o = resolve_in(d.path(), &["s.pov", "+O-"]).unwrap();
        assert!(o.output.to_stdout);
        assert_eq!(o.output_path(None), None);
    }
}
