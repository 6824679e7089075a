//! Putting finished frames under their final names without ever leaving a half-written file
//! there: write to a temporary name in the same directory, then rename. A file the frame replaces
//! is moved aside first, so that a failed run can put it back (stock POV-Ray leaves the frames at
//! and after a failing frame untouched, and so must pipov).

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
#[error("cannot write frame {path}: {source}")]
pub struct CommitError {
    pub path: PathBuf,
    pub source: std::io::Error,
}

/// The frames this run has put in place, and what they replaced.
#[derive(Debug, Default)]
pub struct Committer {
    /// frame number -> (final path, where the replaced file was moved, if any)
    written: BTreeMap<i64, (PathBuf, Option<PathBuf>)>,
}

fn temp_name(path: &Path, tag: &str) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.{tag}.pipov-tmp", std::process::id()))
}

impl Committer {
    /// Write `bytes` as frame `frame` at `path`.
    pub fn commit_bytes(
        &mut self,
        frame: i64,
        path: &Path,
        bytes: &[u8],
    ) -> Result<(), CommitError> {
        let err = |source| CommitError {
            path: path.to_path_buf(),
            source,
        };
        let tmp = temp_name(path, "new");
        let result = (|| {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(bytes)?;
            f.sync_all()?;
            Ok(())
        })();
        if let Err(e) = result {
            let _ = std::fs::remove_file(&tmp);
            return Err(err(e));
        }
        self.put_in_place(frame, path, &tmp).map_err(err)
    }

    /// Copy the file `from` (in scratch space) to frame `frame` at `path`.
    pub fn commit_file(&mut self, frame: i64, path: &Path, from: &Path) -> Result<(), CommitError> {
        let bytes = std::fs::read(from).map_err(|source| CommitError {
            path: from.to_path_buf(),
            source,
        })?;
        self.commit_bytes(frame, path, &bytes)
    }

    fn put_in_place(&mut self, frame: i64, path: &Path, tmp: &Path) -> std::io::Result<()> {
        let backup = if path.exists() && !self.written.contains_key(&frame) {
            let b = temp_name(path, "old");
            std::fs::rename(path, &b)?;
            Some(b)
        } else {
            None
        };
        if let Err(e) = std::fs::rename(tmp, path) {
            let _ = std::fs::remove_file(tmp);
            if let Some(b) = &backup {
                let _ = std::fs::rename(b, path);
            }
            return Err(e);
        }
        let previous = self.written.remove(&frame).and_then(|(_, b)| b);
        self.written
            .insert(frame, (path.to_path_buf(), backup.or(previous)));
        Ok(())
    }

    /// Put back what frames `first..` replaced (or remove them where nothing was there before).
    pub fn roll_back_from(&mut self, first: i64) {
        let doomed: Vec<i64> = self.written.range(first..).map(|(f, _)| *f).collect();
        for frame in doomed {
            if let Some((path, backup)) = self.written.remove(&frame) {
                match backup {
                    Some(b) => {
                        let _ = std::fs::rename(&b, &path);
                    }
                    None => {
                        let _ = std::fs::remove_file(&path);
                    }
                }
            }
        }
    }

    /// The run is over: the replaced files are no longer needed.
    pub fn finish(&mut self) {
        for (_, (_, backup)) in std::mem::take(&mut self.written) {
            if let Some(b) = backup {
                let _ = std::fs::remove_file(b);
            }
        }
    }

    pub fn written(&self) -> impl Iterator<Item = (&i64, &PathBuf)> {
        self.written.iter().map(|(f, (p, _))| (f, p))
    }
}

impl Drop for Committer {
    fn drop(&mut self) {
        self.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commit_replace_and_roll_back() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a1.png");
        let b = dir.path().join("a2.png");
        std::fs::write(&a, b"old a").unwrap();
        let mut c = Committer::default();
        c.commit_bytes(1, &a, b"new a").unwrap();
        c.commit_bytes(2, &b, b"new b").unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"new a");
        c.roll_back_from(1);
        assert_eq!(std::fs::read(&a).unwrap(), b"old a");
        assert!(!b.exists());
        c.finish();
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "no temporary or backup file is left");
    }

    #[test]
    fn finish_drops_backups_keeps_frames() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a1.png");
        std::fs::write(&a, b"old").unwrap();
        let mut c = Committer::default();
        c.commit_bytes(1, &a, b"new").unwrap();
        c.commit_bytes(1, &a, b"newer").unwrap();
        c.finish();
        assert_eq!(std::fs::read(&a).unwrap(), b"newer");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
