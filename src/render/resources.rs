//! Will a run fit on this machine? Checked before any POV-Ray process starts, so that a huge
//! image is refused, or runs on fewer workers, instead of filling the memory or `/tmp`.
//!
//! Measured with Debian's POV-Ray 3.7 (`../shared/povray-notes.md`, docs/DESIGN.md): every
//! POV-Ray process keeps a buffer file of 20 bytes a pixel of the whole image in `/tmp`
//! (`/tmp/pov<PID>`; `TMPDIR` is ignored), whatever window it renders (960,000,024 bytes at
//! 8000x6000 for a 32-row window), while its resident memory stays small (15-30 MB from
//! 1000x750 to 8000x6000, plus what the scene itself holds). pipov decodes whole frames, two
//! bytes a sample: one per worker whose output is being checked, and up to four in the manager
//! while a frame is composited and encoded.

use std::path::Path;

/// Bytes of `/tmp` a POV-Ray process uses per pixel of the whole image (measured).
pub const POVRAY_TMP_BYTES_PER_PIXEL: u64 = 20;
/// The header of that buffer file (measured: 960,000,024 bytes at 8000x6000).
const POVRAY_TMP_HEADER: u64 = 24;
/// Resident memory of one POV-Ray process apart from the scene's own (measured at most 30 MB;
/// twice that, for the scene).
pub const POVRAY_BASE_MEMORY: u64 = 64 << 20;
/// Whole decoded frames the manager may hold at once (reference, composite, part, encoding).
const MANAGER_IMAGES: u64 = 4;
/// Use at most this share of what is free.
const HEADROOM: f64 = 0.9;

/// What one run needs, per worker and in the manager.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Need {
    pub width: u32,
    pub height: u32,
    /// `/tmp` bytes per POV-Ray process.
    pub per_worker_tmp: u64,
    /// Memory per POV-Ray process and the check of its output.
    pub per_worker_memory: u64,
    /// Memory of the manager.
    pub manager_memory: u64,
}

impl Need {
    pub fn new(width: u32, height: u32, channels: u32) -> Need {
        let pixels = u64::from(width) * u64::from(height);
        let image = pixels * u64::from(channels) * 2;
        Need {
            width,
            height,
            per_worker_tmp: pixels * POVRAY_TMP_BYTES_PER_PIXEL + POVRAY_TMP_HEADER,
            per_worker_memory: POVRAY_BASE_MEMORY + image,
            manager_memory: MANAGER_IMAGES * image,
        }
    }
}

/// What this machine has free.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Machine {
    /// `MemAvailable` of `/proc/meminfo`.
    pub memory_available: u64,
    /// Free bytes of the file system that holds `/tmp`.
    pub tmp_free: u64,
    /// `/tmp` is a tmpfs: its files take memory too.
    pub tmp_in_memory: bool,
}

/// How many of `jobs` workers fit: `Ok(n)` with `1 <= n <= jobs`, or why not even one does.
pub fn workers_that_fit(need: &Need, machine: &Machine, jobs: usize) -> Result<usize, String> {
    let memory = (machine.memory_available as f64 * HEADROOM) as u64;
    let tmp = (machine.tmp_free as f64 * HEADROOM) as u64;
    let per_worker_memory = need.per_worker_memory
        + if machine.tmp_in_memory {
            need.per_worker_tmp
        } else {
            0
        };
    let by_memory = memory.saturating_sub(need.manager_memory) / per_worker_memory.max(1);
    let by_tmp = tmp / need.per_worker_tmp.max(1);
    let fit = by_memory.min(by_tmp).min(jobs as u64) as usize;
    if fit >= 1 {
        return Ok(fit);
    }
    let mut why = Vec::new();
    if by_tmp == 0 {
        why.push(format!(
            "each POV-Ray process keeps a {} buffer in /tmp (20 bytes a pixel of the whole image, \
             whatever its window) and /tmp has {} free",
            size(need.per_worker_tmp),
            size(machine.tmp_free)
        ));
    }
    if by_memory == 0 {
        why.push(format!(
            "pipov needs {} of memory to check and composite frames of this size, and {} more \
             per POV-Ray process, with {} available",
            size(need.manager_memory),
            size(per_worker_memory),
            size(machine.memory_available)
        ));
    }
    Err(format!(
        "a {}x{} image does not fit on this machine: {}",
        need.width,
        need.height,
        why.join("; ")
    ))
}

/// Bytes for people: "1.5 GB".
pub fn size(bytes: u64) -> String {
    const UNITS: [&str; 5] = ["bytes", "kB", "MB", "GB", "TB"];
    let mut v = bytes as f64;
    let mut unit = 0;
    while v >= 1000.0 && unit + 1 < UNITS.len() {
        v /= 1000.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{bytes} bytes")
    } else {
        format!("{v:.1} {}", UNITS[unit])
    }
}

/// What this machine has free now; None where it cannot be read (then nothing is checked).
pub fn machine() -> Option<Machine> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok()?;
    let memory_available = meminfo.lines().find_map(|l| {
        let kb = l.strip_prefix("MemAvailable:")?.trim().strip_suffix("kB")?;
        kb.trim().parse::<u64>().ok().map(|k| k * 1024)
    })?;
    let (tmp_free, tmp_in_memory) = file_system(Path::new("/tmp"))?;
    Some(Machine {
        memory_available,
        tmp_free,
        tmp_in_memory,
    })
}

/// Free bytes for an unprivileged user, and whether it is a tmpfs.
fn file_system(path: &Path) -> Option<(u64, bool)> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(path.as_os_str().as_bytes()).ok()?;
    // SAFETY: `c` is a valid NUL-terminated path and `s` a properly sized out-parameter.
    let mut s: libc::statfs = unsafe { std::mem::zeroed() };
    if unsafe { libc::statfs(c.as_ptr(), &mut s) } != 0 {
        return None;
    }
    const TMPFS_MAGIC: i64 = 0x0102_1994;
    let free = (s.f_bavail as u64).saturating_mul(s.f_bsize as u64);
    Some((free, s.f_type as i64 == TMPFS_MAGIC))
}

#[cfg(test)]
mod tests {
    use super::*;

    const GB: u64 = 1_000_000_000;

    fn machine(memory: u64, tmp: u64, tmp_in_memory: bool) -> Machine {
        Machine {
            memory_available: memory,
            tmp_free: tmp,
            tmp_in_memory,
        }
    }

    #[test]
    fn small_images_keep_every_worker() {
        let need = Need::new(640, 480, 3);
        assert_eq!(
            workers_that_fit(&need, &machine(20 * GB, 50 * GB, false), 6),
            Ok(6)
        );
    }

    #[test]
    fn the_tmp_buffers_cut_the_workers() {
        // 8000x6000: 960 MB of /tmp per process.
        let need = Need::new(8000, 6000, 3);
        assert_eq!(need.per_worker_tmp, 960_000_024);
        assert_eq!(
            workers_that_fit(&need, &machine(20 * GB, 3 * GB, false), 6),
            Ok(2)
        );
        // On a tmpfs the buffers are memory too: (18 GB - 4 x 288 MB) / (0.36 + 0.96 GB) = 12,
        // and its 3 GB still allow two.
        assert_eq!(
            workers_that_fit(&need, &machine(20 * GB, 3 * GB, true), 6),
            Ok(2)
        );
        assert_eq!(
            workers_that_fit(&need, &machine(3 * GB, 20 * GB, true), 6),
            Ok(1)
        );
    }

    #[test]
    fn an_image_that_cannot_fit_is_refused_with_the_figures() {
        let need = Need::new(100_000, 100_000, 3);
        let why = workers_that_fit(&need, &machine(23 * GB, 79 * GB, false), 6).unwrap_err();
        assert!(why.contains("100000x100000"), "{why}");
        assert!(why.contains("200.0 GB buffer in /tmp"), "{why}");
        assert!(why.contains("79.0 GB free"), "{why}");
        assert!(why.contains("240.0 GB of memory"), "{why}");
    }

    #[test]
    fn this_machine_can_be_read() {
        let m = super::machine().expect("/proc/meminfo and /tmp");
        assert!(m.memory_available > 0 && m.tmp_free > 0, "{m:?}");
    }
}
