//! Where the frames go, checked before anything is rendered. Stock POV-Ray fails at once when it
//! cannot create its render state file beside the output (`Cannot create render state output
//! file.`, exit 1, for `+Onodir/x.png` with `nodir` missing: it creates no directory), so pipov
//! refuses too, before rendering, instead of failing at the first frame it writes.

use std::path::Path;

use super::{CommitError, DestinationError};
use crate::render::job::Job;

/// The directory of the first frame's file exists and takes a new file (a real file is created
/// and removed: permissions, a read-only mount and ACLs all show).
pub fn check_destination(job: &Job) -> Result<(), DestinationError> {
    let out = &job.options.output;
    if !out.to_file || out.to_stdout {
        return Ok(());
    }
    let first = job.frame_keys().into_iter().next().flatten();
    let Some(path) = job.final_path(first) else {
        return Ok(());
    };
    check_dir(path.parent().unwrap_or(Path::new(".")))
}

fn check_dir(dir: &Path) -> Result<(), DestinationError> {
    let dir = dir.to_path_buf();
    match std::fs::metadata(&dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(DestinationError::Missing { dir });
        }
        Err(source) => return Err(DestinationError::Unwritable { dir, source }),
        Ok(m) if !m.is_dir() => return Err(DestinationError::NotADirectory { dir }),
        Ok(_) => {}
    }
    tempfile::Builder::new()
        .prefix(".pipov-check-")
        .tempfile_in(&dir)
        .map(drop)
        .map_err(|source| DestinationError::Unwritable { dir, source })
}

/// The refusal for a directory at a frame's name (stock cannot open it either).
pub fn is_a_directory(frame: i64, path: &Path) -> CommitError {
    CommitError {
        frame,
        path: path.to_path_buf(),
        source: std::io::Error::from_raw_os_error(libc::EISDIR),
    }
}

/// Check, before rendering, that every frame can be put at its name: none is a directory.
pub fn check_destinations<'a>(
    frames: impl IntoIterator<Item = (i64, &'a Path)>,
) -> Result<(), CommitError> {
    for (frame, path) in frames {
        if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_dir()) {
            return Err(is_a_directory(frame, path));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_or_plain_file_destination_is_named() {
        let t = tempfile::tempdir().unwrap();
        let missing = t.path().join("nodir");
        let e = check_dir(&missing).unwrap_err();
        assert!(matches!(e, DestinationError::Missing { .. }));
        assert!(e.to_string().contains(&*missing.to_string_lossy()), "{e}");
        let file = t.path().join("file");
        std::fs::write(&file, b"").unwrap();
        assert!(matches!(
            check_dir(&file),
            Err(DestinationError::NotADirectory { .. })
        ));
        check_dir(t.path()).unwrap();
        // The probe file is gone.
        assert_eq!(std::fs::read_dir(t.path()).unwrap().count(), 1);
    }
}
