//! A directory held open, and files made, read, renamed and removed relative to it (`openat`,
//! `mkdirat`, `renameat`, `linkat`, `unlinkat`), never through a link: what pipov keeps of its
//! own beside the frames (`.pipov/`) and in a farm's task directory (`results/`, `failed/`,
//! `running/`) lies in directories that anyone who can write their parent could swap for a
//! link between a check and a use. Holding the checked directory's descriptor makes every later
//! name resolve inside it; `O_NOFOLLOW` on every last component refuses a link planted inside.

use std::ffi::{OsStr, OsString};
use std::io::{Read, Write};
use std::os::fd::{AsFd, OwnedFd};
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};

use rustix::fs::{AtFlags, FileType, Mode, OFlags, RenameFlags};

/// What an entry of a directory is (a link is never followed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    File,
    Dir,
    Link,
    Other,
}

/// An open directory; the path is only for messages.
#[derive(Debug)]
pub struct DirFd {
    fd: OwnedFd,
    path: PathBuf,
}

fn os(e: rustix::io::Errno) -> std::io::Error {
    e.into()
}

const DIR_FLAGS: OFlags = OFlags::DIRECTORY
    .union(OFlags::NOFOLLOW)
    .union(OFlags::CLOEXEC)
    .union(OFlags::RDONLY);

impl DirFd {
    /// Open the directory at `path`; a link at its last component is refused (`ELOOP` or
    /// `ENOTDIR`).
    pub fn open(path: &Path) -> std::io::Result<DirFd> {
        let fd = rustix::fs::open(path, DIR_FLAGS, Mode::empty()).map_err(os)?;
        Ok(DirFd {
            fd,
            path: path.to_path_buf(),
        })
    }

    /// Open the directory at `path`, following links (a user's own output directory may be
    /// one, as stock follows it).
    pub fn open_following(path: &Path) -> std::io::Result<DirFd> {
        let flags = OFlags::DIRECTORY | OFlags::CLOEXEC | OFlags::RDONLY;
        let fd = rustix::fs::open(path, flags, Mode::empty()).map_err(os)?;
        Ok(DirFd {
            fd,
            path: path.to_path_buf(),
        })
    }

    /// Open the directory at `path` following links only above its last `levels` components,
    /// which must be directories, not links: `open_under("out/.pipov/tasks", 2)` follows `out`
    /// (the user's, as stock would) and refuses a link at `.pipov` or at `tasks`.
    pub fn open_under(path: &Path, levels: usize) -> std::io::Result<DirFd> {
        let mut names = Vec::new();
        let mut root = path;
        for _ in 0..levels {
            match (root.parent(), root.file_name()) {
                (Some(parent), Some(name)) => {
                    names.push(name);
                    root = parent;
                }
                _ => return Err(std::io::Error::from_raw_os_error(libc::EINVAL)),
            }
        }
        let root = if root.as_os_str().is_empty() {
            Path::new(".")
        } else {
            root
        };
        let mut dir = DirFd::open_following(root)?;
        for name in names.into_iter().rev() {
            dir = dir.open_sub(name)?;
        }
        dir.path = path.to_path_buf();
        Ok(dir)
    }

    /// The directory holding `path`, opened as [`DirFd::open_under`] opens it with `levels`
    /// components not followed (0: followed), and `path`'s last name in it.
    pub fn parent_of(path: &Path, levels: usize) -> std::io::Result<(DirFd, &OsStr)> {
        let name = path
            .file_name()
            .ok_or_else(|| std::io::Error::from_raw_os_error(libc::EINVAL))?;
        let parent = path.parent().unwrap_or(Path::new("."));
        Ok((DirFd::open_under(parent, levels)?, name))
    }

    /// The path it was opened at, for messages.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// `name` in this directory, as a path, for messages and for programs that take paths.
    pub fn join(&self, name: impl AsRef<OsStr>) -> PathBuf {
        self.path.join(name.as_ref())
    }

    /// The owner's user id and the mode bits of the directory itself.
    pub fn owner_and_mode(&self) -> std::io::Result<(u32, u32)> {
        let st = rustix::fs::fstat(&self.fd).map_err(os)?;
        Ok((st.st_uid, st.st_mode & 0o7777))
    }

    /// Set the directory's mode bits.
    pub fn set_mode(&self, mode: u32) -> std::io::Result<()> {
        rustix::fs::fchmod(&self.fd, Mode::from_raw_mode(mode)).map_err(os)
    }

    /// The subdirectory `name`, created with `mode` if missing; a link or anything but a
    /// directory there is refused.
    pub fn sub(&self, name: impl AsRef<OsStr>, mode: u32) -> std::io::Result<DirFd> {
        self.make_dir(name.as_ref(), mode)?;
        self.open_sub(name)
    }

    /// Make the directory `name` with `mode` (less the umask); false if something is there.
    pub fn make_dir(&self, name: impl AsRef<OsStr>, mode: u32) -> std::io::Result<bool> {
        match rustix::fs::mkdirat(&self.fd, name.as_ref(), Mode::from_raw_mode(mode)) {
            Ok(()) => Ok(true),
            Err(rustix::io::Errno::EXIST) => Ok(false),
            Err(e) => Err(os(e)),
        }
    }

    /// The existing subdirectory `name`; a link there is refused.
    pub fn open_sub(&self, name: impl AsRef<OsStr>) -> std::io::Result<DirFd> {
        let fd =
            rustix::fs::openat(&self.fd, name.as_ref(), DIR_FLAGS, Mode::empty()).map_err(os)?;
        Ok(DirFd {
            fd,
            path: self.path.join(name.as_ref()),
        })
    }

    /// A new subdirectory under an unused name `prefix<random>` (mode 0700).
    pub fn new_sub(&self, prefix: &str) -> std::io::Result<(String, DirFd)> {
        loop {
            let name = format!("{prefix}{}", random_suffix());
            match rustix::fs::mkdirat(&self.fd, name.as_str(), Mode::from_raw_mode(0o700)) {
                Ok(()) => {
                    let sub = self.open_sub(&name)?;
                    return Ok((name, sub));
                }
                Err(rustix::io::Errno::EXIST) => continue,
                Err(e) => return Err(os(e)),
            }
        }
    }

    /// Open `name` for writing, created exclusively (`O_EXCL`: never through a link) with
    /// `mode` (less the umask).
    pub fn create_new(&self, name: impl AsRef<OsStr>, mode: u32) -> std::io::Result<std::fs::File> {
        let flags = OFlags::WRONLY | OFlags::CREATE | OFlags::EXCL | OFlags::CLOEXEC;
        let fd = rustix::fs::openat(&self.fd, name.as_ref(), flags, Mode::from_raw_mode(mode))
            .map_err(os)?;
        Ok(std::fs::File::from(fd))
    }

    /// Write `bytes` as `name`, whole or not at all: written and synced under an exclusive
    /// temporary name, then renamed over `name` (which replaces a link there, never writes
    /// through it).
    pub fn write_replace(&self, name: impl AsRef<OsStr>, bytes: &[u8]) -> std::io::Result<()> {
        self.write_replace_as(name, bytes, ".new.")
    }

    /// [`DirFd::write_replace`] with the temporary named `tmp_prefix<random>` (a name the
    /// directory's clean-up knows).
    pub fn write_replace_as(
        &self,
        name: impl AsRef<OsStr>,
        bytes: &[u8],
        tmp_prefix: &str,
    ) -> std::io::Result<()> {
        let name = name.as_ref();
        let (tmp, mut file) = loop {
            let tmp = format!("{tmp_prefix}{}", random_suffix());
            match self.create_new(&tmp, 0o600) {
                Ok(f) => break (tmp, f),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(e),
            }
        };
        let written = file.write_all(bytes).and_then(|_| file.sync_all());
        let renamed = written.and_then(|_| self.rename(&tmp, self, name));
        if renamed.is_err() {
            let _ = self.remove_file(&tmp);
        }
        renamed
    }

    /// Open the file `name` for reading and writing, created with `mode` if missing; a link
    /// there is refused.
    pub fn open_rw(&self, name: impl AsRef<OsStr>, mode: u32) -> std::io::Result<std::fs::File> {
        let flags = OFlags::RDWR | OFlags::CREATE | OFlags::NOFOLLOW | OFlags::CLOEXEC;
        let fd = rustix::fs::openat(&self.fd, name.as_ref(), flags, Mode::from_raw_mode(mode))
            .map_err(os)?;
        Ok(std::fs::File::from(fd))
    }

    /// Whether `name` is the file `file` has open (not replaced since it was opened).
    pub fn is_same_file(&self, name: impl AsRef<OsStr>, file: &std::fs::File) -> bool {
        let here = rustix::fs::statat(&self.fd, name.as_ref(), AtFlags::SYMLINK_NOFOLLOW);
        match (here, rustix::fs::fstat(file)) {
            (Ok(a), Ok(b)) => (a.st_dev, a.st_ino) == (b.st_dev, b.st_ino),
            _ => false,
        }
    }

    /// Open the file `name` for reading; a link there is refused.
    pub fn open_file(&self, name: impl AsRef<OsStr>) -> std::io::Result<std::fs::File> {
        let flags = OFlags::RDONLY | OFlags::NOFOLLOW | OFlags::CLOEXEC;
        let fd = rustix::fs::openat(&self.fd, name.as_ref(), flags, Mode::empty()).map_err(os)?;
        Ok(std::fs::File::from(fd))
    }

    /// The bytes of the file `name`; a link there is refused.
    pub fn read(&self, name: impl AsRef<OsStr>) -> std::io::Result<Vec<u8>> {
        let mut bytes = Vec::new();
        self.open_file(name)?.read_to_end(&mut bytes)?;
        Ok(bytes)
    }

    /// What `name` is, without following a link; None if nothing is there.
    pub fn kind(&self, name: impl AsRef<OsStr>) -> std::io::Result<Option<Kind>> {
        match rustix::fs::statat(&self.fd, name.as_ref(), AtFlags::SYMLINK_NOFOLLOW) {
            Ok(st) => Ok(Some(kind_of(FileType::from_raw_mode(st.st_mode)))),
            Err(rustix::io::Errno::NOENT) => Ok(None),
            Err(e) => Err(os(e)),
        }
    }

    /// The size of `name` (of a link: of the link itself); None if nothing is there.
    pub fn len(&self, name: impl AsRef<OsStr>) -> std::io::Result<Option<u64>> {
        match rustix::fs::statat(&self.fd, name.as_ref(), AtFlags::SYMLINK_NOFOLLOW) {
            Ok(st) => Ok(Some(st.st_size as u64)),
            Err(rustix::io::Errno::NOENT) => Ok(None),
            Err(e) => Err(os(e)),
        }
    }

    /// Rename `from` here to `to` in `dir` (replacing what is there).
    pub fn rename(
        &self,
        from: impl AsRef<OsStr>,
        dir: &DirFd,
        to: impl AsRef<OsStr>,
    ) -> std::io::Result<()> {
        rustix::fs::renameat(&self.fd, from.as_ref(), &dir.fd, to.as_ref()).map_err(os)
    }

    /// Rename `from` here to `to` in `dir`, failing with `AlreadyExists` if `to` is there.
    pub fn rename_new(
        &self,
        from: impl AsRef<OsStr>,
        dir: &DirFd,
        to: impl AsRef<OsStr>,
    ) -> std::io::Result<()> {
        rustix::fs::renameat_with(
            &self.fd,
            from.as_ref(),
            &dir.fd,
            to.as_ref(),
            RenameFlags::NOREPLACE,
        )
        .map_err(os)
    }

    /// A hard link `to` in `dir` to the file `from` here (a link at `from` is linked itself,
    /// not followed).
    pub fn hard_link(
        &self,
        from: impl AsRef<OsStr>,
        dir: &DirFd,
        to: impl AsRef<OsStr>,
    ) -> std::io::Result<()> {
        rustix::fs::linkat(
            &self.fd,
            from.as_ref(),
            &dir.fd,
            to.as_ref(),
            AtFlags::empty(),
        )
        .map_err(os)
    }

    /// Remove the file (or link) `name`.
    pub fn remove_file(&self, name: impl AsRef<OsStr>) -> std::io::Result<()> {
        rustix::fs::unlinkat(&self.fd, name.as_ref(), AtFlags::empty()).map_err(os)
    }

    /// Remove the empty directory `name`.
    pub fn remove_dir(&self, name: impl AsRef<OsStr>) -> std::io::Result<()> {
        rustix::fs::unlinkat(&self.fd, name.as_ref(), AtFlags::REMOVEDIR).map_err(os)
    }

    /// Remove `name` and, if it is a directory, everything in it; links are removed, never
    /// followed.
    pub fn remove_all(&self, name: impl AsRef<OsStr>) -> std::io::Result<()> {
        let name = name.as_ref();
        if self.kind(name)? != Some(Kind::Dir) {
            return self.remove_file(name);
        }
        let sub = self.open_sub(name)?;
        for entry in sub.raw_entries()? {
            sub.remove_all(&entry)?;
        }
        self.remove_dir(name)
    }

    /// The names in the directory, whatever their bytes (for names pipov did not choose).
    pub fn raw_entries(&self) -> std::io::Result<Vec<OsString>> {
        let mut dir = rustix::fs::Dir::read_from(&self.fd).map_err(os)?;
        let mut out = Vec::new();
        while let Some(entry) = dir.read() {
            let entry = entry.map_err(os)?;
            let name = entry.file_name().to_bytes();
            if name != b"." && name != b".." {
                out.push(std::ffi::OsStr::from_bytes(name).to_os_string());
            }
        }
        out.sort();
        Ok(out)
    }

    /// Sync the directory itself (a rename in it reaches the disk).
    pub fn sync(&self) -> std::io::Result<()> {
        rustix::fs::fsync(&self.fd).map_err(os)
    }
}

impl AsFd for DirFd {
    fn as_fd(&self) -> std::os::fd::BorrowedFd<'_> {
        self.fd.as_fd()
    }
}

fn kind_of(t: FileType) -> Kind {
    match t {
        FileType::RegularFile => Kind::File,
        FileType::Directory => Kind::Dir,
        FileType::Symlink => Kind::Link,
        _ => Kind::Other,
    }
}

/// Twelve random letters and digits (from the kernel's random source), for names nobody can
/// predict.
pub fn random_suffix() -> String {
    const CHARS: &[u8] = b"abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
    let mut bytes = [0u8; 12];
    let mut filled = 0;
    while filled < bytes.len() {
        match rustix::rand::getrandom(&mut bytes[filled..], rustix::rand::GetRandomFlags::empty()) {
            Ok(n) => filled += n,
            Err(rustix::io::Errno::INTR) => {}
            Err(e) => panic!("the kernel's random source failed: {e}"),
        }
    }
    bytes
        .iter()
        .map(|b| CHARS[*b as usize % CHARS.len()] as char)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_is_written_or_removed_through_a_planted_link() {
        let d = tempfile::tempdir().unwrap();
        let elsewhere = tempfile::tempdir().unwrap();
        std::fs::write(elsewhere.path().join("precious"), b"keep").unwrap();
        let root = DirFd::open(d.path()).unwrap();
        std::os::unix::fs::symlink(elsewhere.path(), d.path().join("tasks")).unwrap();
        std::os::unix::fs::symlink(elsewhere.path().join("precious"), d.path().join("f")).unwrap();
        // A linked directory is neither opened nor made.
        assert!(root.sub("tasks", 0o700).is_err());
        assert!(root.open_sub("tasks").is_err());
        assert!(DirFd::open(&d.path().join("tasks")).is_err());
        // A linked file is not read; replacing it replaces the link.
        assert!(root.read("f").is_err());
        assert!(root.create_new("f", 0o600).is_err());
        root.write_replace("f", b"new").unwrap();
        assert_eq!(root.kind("f").unwrap(), Some(Kind::File));
        assert_eq!(root.read("f").unwrap(), b"new");
        // Removing a tree removes the link, not what it points at.
        root.remove_all("tasks").unwrap();
        assert_eq!(root.kind("tasks").unwrap(), None);
        assert_eq!(
            std::fs::read(elsewhere.path().join("precious")).unwrap(),
            b"keep"
        );
    }

    #[test]
    fn a_directory_swapped_for_a_link_after_it_was_opened_is_not_followed() {
        let d = tempfile::tempdir().unwrap();
        let elsewhere = tempfile::tempdir().unwrap();
        let state = d.path().join("state");
        std::fs::create_dir(&state).unwrap();
        let held = DirFd::open(&state).unwrap();
        std::fs::rename(&state, d.path().join("moved")).unwrap();
        std::os::unix::fs::symlink(elsewhere.path(), &state).unwrap();
        held.write_replace("x", b"mine").unwrap();
        assert_eq!(std::fs::read_dir(elsewhere.path()).unwrap().count(), 0);
        assert_eq!(std::fs::read(d.path().join("moved/x")).unwrap(), b"mine");
    }

    #[test]
    fn only_the_levels_above_are_followed() {
        let d = tempfile::tempdir().unwrap();
        let real = d.path().join("real");
        std::fs::create_dir_all(real.join("state/tasks")).unwrap();
        std::os::unix::fs::symlink(&real, d.path().join("out")).unwrap();
        let out = d.path().join("out");
        assert!(DirFd::open_under(&out.join("state/tasks"), 2).is_ok());
        std::os::unix::fs::symlink(real.join("state"), real.join("linked")).unwrap();
        assert!(DirFd::open_under(&out.join("linked/tasks"), 2).is_err());
        assert!(DirFd::open_under(&out.join("linked/tasks"), 1).is_ok());
    }

    #[test]
    fn renames_links_and_listings_stay_in_their_directories() {
        let d = tempfile::tempdir().unwrap();
        let root = DirFd::open(d.path()).unwrap();
        let sub = root.sub("s", 0o700).unwrap();
        root.write_replace("a", b"1").unwrap();
        root.hard_link("a", &sub, "b").unwrap();
        assert!(root.rename_new("a", &sub, "b").is_err());
        root.rename_new("a", &sub, "c").unwrap();
        assert_eq!(sub.raw_entries().unwrap(), ["b", "c"]);
        assert_eq!(sub.kind("c").unwrap(), Some(Kind::File));
        assert_eq!(sub.len("b").unwrap(), Some(1));
        let (name, _) = root.new_sub(".new.").unwrap();
        assert!(name.starts_with(".new.") && name.len() == 17, "{name}");
        assert_ne!(random_suffix(), random_suffix());
    }
}
