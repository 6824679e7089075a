//! The scratch directories of runs (`pipov-XXXXXX` under `$TMPDIR`): each is marked with the
//! run that made it, so that a later run can remove the scratch of a killed run and the
//! `/tmp/pov<PID>` image buffers its POV-Ray children left (their PIDs are in `children`).
//! Each attempt of a task works in a directory of its own in the run's scratch.

use std::io::Write;
use std::os::unix::ffi::OsStrExt;
use std::os::unix::fs::MetadataExt;
use std::path::Path;

use super::RunError;
use super::owner::{Owner, start_time};

/// A private temporary directory (mode 0700) for one run's worker files.
pub fn scratch_dir() -> Result<tempfile::TempDir, RunError> {
    tempfile::Builder::new()
        .prefix("pipov-")
        .permissions(std::os::unix::fs::PermissionsExt::from_mode(0o700))
        .tempdir()
        .and_then(|mut t| {
            let keep = std::env::var_os("PIPOV_KEEP").is_some();
            if keep {
                t.disable_cleanup(true);
                // Never a panic on a closed stderr.
                let _ = writeln!(std::io::stderr(), "scratch {}", t.path().display());
            }
            // So that a later run cleans up after this one if it is killed.
            mark_scratch(t.path(), keep)?;
            Ok(t)
        })
        .map_err(RunError::Scratch)
}

/// In a scratch directory: who made it (an [`Owner`] line).
pub(super) const SCRATCH_OWNER: &str = "owner";
/// In a scratch directory kept for debugging (`PIPOV_KEEP`).
pub(super) const SCRATCH_KEEP: &str = "keep";

/// Mark a new scratch directory as this process's, so that a later run can clean it up if this
/// one is killed; `keep`: it is kept for debugging (`PIPOV_KEEP`), so a later run removes only
/// what its killed POV-Ray children left in `/tmp`, not the directory.
pub fn mark_scratch(scratch: &Path, keep: bool) -> std::io::Result<()> {
    if keep {
        std::fs::write(scratch.join(SCRATCH_KEEP), b"")?;
    }
    std::fs::write(scratch.join(SCRATCH_OWNER), Owner::current().line())
}

/// Clean up after killed runs of this user on this host: the `/tmp/pov<PID>` buffers their
/// POV-Ray children left (of PIDs no longer running) and their scratch directories in `tmp`.
pub fn clean_dead_scratch(tmp: &Path) -> usize {
    let mut removed = 0;
    let Ok(entries) = std::fs::read_dir(tmp) else {
        return 0;
    };
    // SAFETY: geteuid cannot fail.
    let uid = unsafe { libc::geteuid() };
    for entry in entries.flatten() {
        let scratch = entry.path();
        if !entry.file_name().as_bytes().starts_with(b"pipov-")
            || !std::fs::symlink_metadata(&scratch)
                .is_ok_and(|m| m.file_type().is_dir() && m.uid() == uid)
        {
            continue;
        }
        let owner = std::fs::read_to_string(scratch.join(SCRATCH_OWNER)).ok();
        let Some(owner) = owner.as_deref().and_then(Owner::parse) else {
            continue;
        };
        if !owner.is_gone() {
            continue;
        }
        let children = std::fs::read_to_string(scratch.join(crate::run::CHILDREN_FILE));
        for pid in children.iter().flat_map(|t| t.lines()) {
            if let Ok(pid) = pid.trim().parse::<u32>()
                && start_time(pid).is_none()
                && crate::run::remove_image_buffer(pid)
            {
                removed += 1;
            }
        }
        if scratch.join(SCRATCH_KEEP).exists() {
            let _ = std::fs::remove_file(scratch.join(SCRATCH_OWNER));
        } else if std::fs::remove_dir_all(&scratch).is_ok() {
            removed += 1;
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    use super::super::owner::dead_pid;

    #[test]
    fn a_killed_runs_scratch_and_buffers_are_removed() {
        let tmp = tempfile::tempdir().unwrap();
        let scratch = tmp.path().join("pipov-dead");
        std::fs::create_dir(&scratch).unwrap();
        std::fs::write(
            scratch.join(SCRATCH_OWNER),
            Owner {
                pid: dead_pid(),
                ..Owner::current()
            }
            .line(),
        )
        .unwrap();
        let child = dead_pid();
        let buffer = PathBuf::from(format!("/tmp/pov{child}"));
        std::fs::write(&buffer, b"an image buffer").unwrap();
        std::fs::write(
            scratch.join(crate::run::CHILDREN_FILE),
            format!("{child}\n"),
        )
        .unwrap();
        let live = tmp.path().join("pipov-live");
        std::fs::create_dir(&live).unwrap();
        mark_scratch(&live, false).unwrap();
        assert_eq!(clean_dead_scratch(tmp.path()), 2);
        assert!(!buffer.exists());
        assert!(!scratch.exists());
        assert!(live.exists());
    }
}
