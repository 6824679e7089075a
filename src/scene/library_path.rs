//! A scene's files found as POV-Ray finds them: the input file and each include, in the current
//! directory and then along Library_Path.

use std::path::{Path, PathBuf};

/// Where POV-Ray 3.7 finds `#include "name"` (measured with Debian's povray, cwd `.` and
/// `+L./lib`): the candidate names are tried one after another, each in the current directory
/// and then along Library_Path (entries relative to the current directory), never in the scene
/// file's own directory. A name with an extension is tried as given first, then with `.inc`
/// and `.INC` appended; a name without one is tried with `.inc` and `.INC` first, then bare
/// (so `lib/z.inc` wins over `./z` for `#include "z"`). This is the one resolver: the scan, the
/// time-dependence walk and the rewritten scene files must agree with POV-Ray and each other.
pub fn resolve_include(name: &str, cwd: &Path, library_paths: &[PathBuf]) -> Option<PathBuf> {
    resolve(name, [".inc", ".INC"], cwd, library_paths)
}

/// Where POV-Ray 3.7 finds the scene file itself (`+I`, `Input_File_Name`): as an include, with
/// `.pov` and `.POV` for extensions (measured: `+Id` reads `lib/d.pov` before `./d`, `+Id.pov`
/// reads `./d.pov`, then `lib/d.pov`).
pub fn resolve_input(input: &Path, cwd: &Path, library_paths: &[PathBuf]) -> Option<PathBuf> {
    match input.to_str() {
        Some(name) => resolve(name, [".pov", ".POV"], cwd, library_paths),
        None => Some(cwd.join(input)).filter(|p| p.is_file()),
    }
}

fn resolve(name: &str, exts: [&str; 2], cwd: &Path, library_paths: &[PathBuf]) -> Option<PathBuf> {
    let with_ext = |e: &str| format!("{name}{e}");
    let names = if Path::new(name).extension().is_some() {
        [name.to_string(), with_ext(exts[0]), with_ext(exts[1])]
    } else {
        [with_ext(exts[0]), with_ext(exts[1]), name.to_string()]
    };
    let dirs: Vec<PathBuf> = std::iter::once(cwd.to_path_buf())
        .chain(library_paths.iter().map(|d| cwd.join(d)))
        .collect();
    names
        .iter()
        .flat_map(|n| dirs.iter().map(move |d| d.join(n)))
        .find(|p| p.is_file())
}
