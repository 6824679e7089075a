//! POV-Ray's options as POV-Ray itself resolves them: `.ini` files (with `[section]` selection),
//! `+X`/`-X` switches, `KEY=VALUE` tokens, the povray.ini lookup (`$POVINI`, `./povray.ini`,
//! `~/.povray/3.7/povray.ini`, `/etc/povray/3.7/povray.ini`), later settings overriding earlier ones,
//! and the names of the output files. Pure: reads files, never runs POV-Ray.
//!
//! Workers get the user's arguments verbatim followed by pipov's own overrides, so POV-Ray resolves
//! every option itself; this model only has to know what pipov plans with (resolution, window,
//! antialiasing, frames and clock, output names and format) and which options it must refuse.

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

#[derive(Debug, thiserror::Error)]
pub enum OptionsError {
    #[error("cannot read ini file {path}: {source}")]
    ReadIni {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("ini file {path} has no section [{section}]")]
    MissingSection { path: PathBuf, section: String },
    #[error("bad value for {option}: {value:?} ({why})")]
    BadValue {
        option: String,
        value: String,
        why: String,
    },
    #[error("no input file: give a .pov or .ini file, or Input_File_Name")]
    NoInput,
    #[error("{option} is not supported by pipov: {why}")]
    Refused { option: String, why: String },
}

/// Output image formats POV-Ray 3.7 can write (`Output_File_Type`, `+F?`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FileType {
    /// `N`: PNG.
    Png,
    /// `T`: uncompressed Targa.
    Tga,
    /// `C`: run-length compressed Targa.
    TgaCompressed,
    /// `P`: PPM (PGM for grayscale).
    Ppm,
    /// `B`: BMP.
    Bmp,
    /// `J`: JPEG (lossy).
    Jpeg,
    /// `E`: OpenEXR.
    Exr,
    /// `H`: Radiance HDR.
    Hdr,
}

impl FileType {
    /// The extension POV-Ray appends to output names (`.png`, `.tga`, ...).
    pub fn extension(self) -> &'static str {
        match self {
            FileType::Png => "png",
            FileType::Tga | FileType::TgaCompressed => "tga",
            FileType::Ppm => "ppm",
            FileType::Bmp => "bmp",
            FileType::Jpeg => "jpg",
            FileType::Exr => "exr",
            FileType::Hdr => "hdr",
        }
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
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Output {
    /// `Output_to_File`.
    pub to_file: bool,
    /// `+O-`: the image goes to standard output.
    pub to_stdout: bool,
    pub file_type: FileType,
    /// Bits per colour channel (`+FN16` gives 16).
    pub bit_depth: u8,
    /// `Output_Alpha` (`+UA`).
    pub alpha: bool,
    /// `Output_File_Name` as given (a file name or a directory ending in `/`), if any.
    pub file_name: Option<String>,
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
    /// `Dither` (`+UD`).
    pub dither: bool,
    /// `Continue_Trace` (`+C`).
    pub continue_trace: bool,
    /// `Library_Path` entries, in order.
    pub library_paths: Vec<PathBuf>,
    /// `Work_Threads` (`+WT`), if given.
    pub work_threads: Option<u32>,
    /// `Debug_Console` (`+GD`/`-GD`): whether `#debug` text is shown.
    pub debug_console: bool,
    /// `Include_Header` (`+HI`), if any.
    pub include_header: Option<String>,
    /// `Declare=NAME=VALUE` constants, in order.
    pub declares: Vec<(String, String)>,
}

impl Options {
    /// True when POV-Ray runs its animation loop (Final_Frame != Initial_Frame or clock set up so):
    /// then output names carry the frame number.
    pub fn is_animation(&self) -> bool {
        unimplemented_yet()
    }

    /// The frames POV-Ray would render, in order, with their clock values (subset applied).
    pub fn frames(&self) -> Vec<Frame> {
        unimplemented_yet()
    }

    /// The file POV-Ray would write for `frame` (None for a still), relative to the working
    /// directory unless `Output_File_Name` is absolute. None when output goes nowhere or to stdout.
    pub fn output_path(&self, frame: Option<i64>) -> Option<PathBuf> {
        let _ = frame;
        unimplemented_yet()
    }

    /// The file name POV-Ray would write for `frame` if `Output_File_Name` were the directory `dir`.
    pub fn output_path_in(&self, dir: &Path, frame: Option<i64>) -> PathBuf {
        let _ = (dir, frame);
        unimplemented_yet()
    }
}

/// Resolve POV-Ray arguments exactly as `povray ARGS` would, in `env`.
pub fn resolve(args: &[String], env: &Environment) -> Result<Options, OptionsError> {
    let _ = (args, env);
    unimplemented_yet()
}

fn unimplemented_yet() -> ! {
    panic!("options model under construction")
}
