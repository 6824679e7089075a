//! The POV-Ray binary, and what pipov assumes of the machine it runs on: the cores, and the idle
//! start-up time of one POV-Ray process.

use std::path::{Path, PathBuf};
use std::time::Duration;

use super::RunError;

/// The idle start-up time of one POV-Ray process (measured: ../shared/povray-notes.md).
pub const POVRAY_STARTUP: Duration = Duration::from_millis(700);

pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The POV-Ray binary `povray` names, looked up; a clear error naming the package if missing.
pub fn povray_program(povray: &Path) -> Result<PathBuf, RunError> {
    find_program(povray).ok_or_else(|| RunError::PovrayMissing {
        program: povray.to_path_buf(),
    })
}

/// Look `program` up as a shell would (without running one).
pub fn find_program(program: &Path) -> Option<PathBuf> {
    if program.components().count() > 1 {
        return program.is_file().then(|| program.to_path_buf());
    }
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join(program))
            .find(|p| p.is_file())
    })
}

/// The first line of `program --version` that names POV-Ray (POV-Ray's version, its build).
pub fn povray_version(program: &std::path::Path) -> Result<String, String> {
    let out = std::process::Command::new(program)
        .arg("--version")
        .stdin(std::process::Stdio::null())
        .output()
        .map_err(|e| format!("{}: {e}", program.display()))?;
    let text = [out.stdout, out.stderr].concat();
    (String::from_utf8_lossy(&text).lines())
        .find(|l| l.contains("POV-Ray"))
        .map(|l| l.trim().to_string())
        .ok_or_else(|| format!("{} --version names no POV-Ray", program.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_program_is_looked_up_as_a_shell_would() {
        assert!(find_program(Path::new("sh")).is_some());
        assert!(find_program(Path::new("/bin/sh")).is_some());
        assert!(find_program(Path::new("./no-such-program-here")).is_none());
        assert!(find_program(Path::new("no-such-program-here")).is_none());
        assert!(cores() >= 1);
    }
}
