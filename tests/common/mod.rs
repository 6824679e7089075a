//! Shared helpers for tests that run the real POV-Ray: copies of the test scenes in temporary
//! directories, stock renders, pipov runs, and frame-by-frame comparison.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn pipov_bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_pipov"))
}

/// A private copy of `dir` (relative to the repository, or absolute).
pub fn copy_scene(dir: &str) -> tempfile::TempDir {
    let src = repo().join(dir);
    let tmp = tempfile::Builder::new()
        .prefix("pipov-test-")
        .tempdir()
        .unwrap();
    copy_tree(&src, tmp.path());
    tmp
}

/// Copy the files of `src` into `dst`, subdirectories too (a scene's `lib/`).
fn copy_tree(src: &Path, dst: &Path) {
    for entry in std::fs::read_dir(src).unwrap() {
        let entry = entry.unwrap();
        let kind = entry.file_type().unwrap();
        let to = dst.join(entry.file_name());
        if kind.is_file() {
            std::fs::copy(entry.path(), to).unwrap();
        } else if kind.is_dir() {
            std::fs::create_dir_all(&to).unwrap();
            copy_tree(&entry.path(), &to);
        }
    }
}

/// Run stock povray in `cwd` with `args`, writing into `out` (created).
pub fn stock(cwd: &Path, args: &[&str], out: &Path, single_thread: bool) -> Output {
    std::fs::create_dir_all(out).unwrap();
    let mut a: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    a.push("-D".into());
    a.push(format!("+O{}/", out.display()));
    if single_thread {
        a.push("+WT1".into());
    }
    Command::new("povray")
        .args(&a)
        .current_dir(cwd)
        .output()
        .unwrap()
}

pub fn pipov(cwd: &Path, args: &[&str]) -> Output {
    Command::new(pipov_bin())
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Image files in `dir`, by name.
pub fn images(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| {
            [".png", ".tga", ".ppm", ".bmp", ".jpg"]
                .iter()
                .any(|ext| n.ends_with(ext))
        })
        .collect();
    names.sort();
    names
}

/// Assert that `ours` holds exactly the images of `stock`, each with 0 differing pixels and the
/// same chunks.
pub fn assert_same_frames(ours: &Path, stock: &Path) {
    let a = images(ours);
    let b = images(stock);
    assert!(
        !b.is_empty(),
        "stock wrote no images in {}",
        stock.display()
    );
    assert_eq!(a, b, "frame file names differ");
    for name in &a {
        let c = pipov::image::compare(&ours.join(name), &stock.join(name)).unwrap();
        assert_eq!(c.differing_pixels, 0, "{name}: {c:?}");
        assert!(
            c.chunk_differences.is_empty(),
            "{name}: {:?}",
            c.chunk_differences
        );
    }
}

/// Leftover files of pipov's in `dir`: its state directory, or an earlier version's temporaries.
pub fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("pipov-tmp") || n == ".pipov")
        .collect()
}
