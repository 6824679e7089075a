//! Complete-animation mode against stock POV-Ray, with the real povray. One test per case.

mod common;

use common::*;

cases! {
    orbit_equals_stock_at_several_job_counts:
        Case::scene("scenes/test/orbit").mode(Mode::Complete).jobs(&["1", "3", "8"]);
}

#[test]
fn default_names_and_debug_text_once_per_frame() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    // 12 frames: two-digit padding, named after the input file, in the working directory.
    let r = pipov(d, &["orbit.ini", "+KFF12", "--jobs", "4"]);
    assert!(r.status.success(), "{}", stderr(&r));
    let names = images(d);
    let expected: Vec<String> = (1..=12).map(|n| format!("orbit{n:02}.png")).collect();
    assert_eq!(names, expected);
    let text = stderr(&r);
    for n in 1..=12 {
        let line = format!("orbit frame {n} clock");
        assert_eq!(text.matches(&line).count(), 1, "{line:?} in:\n{text}");
    }
    let s = stock(d, &["orbit.ini", "+KFF12"], &d.join("stock"), false);
    assert!(s.status.success());
    assert_same_frames(d, &d.join("stock"));
}

/// Three frames of orbit with `extra`, in pipov's default mode with 4 jobs.
fn orbit3(extra: &[&str]) -> Case {
    Case::scene("scenes/test/orbit")
        .args(&["+KFF3"])
        .args(extra)
        .jobs(&["4"])
}

cases! {
    // Other formats, bit depths and alpha.
    png16: orbit3(&["+FN16"]);
    png_alpha: orbit3(&["+UA", "+FN"]);
    targa: orbit3(&["+FT"]);
    targa_rle: orbit3(&["+FC"]);
    ppm: orbit3(&["+FP"]);
    bmp: orbit3(&["+FB"]);
    /// JPEG is lossy, so pipov renders it in whole frames only; the decoded pixels are then
    /// POV-Ray's own.
    jpeg: orbit3(&["+FJ"]);
    adaptive_antialiasing: orbit3(&["+AM2", "+R2"]);
    no_antialiasing: orbit3(&["-A"]);
}

#[test]
fn an_input_in_a_subdirectory_resolves_and_names_output_as_stock() {
    // Run from the parent: includes resolve against the working directory, output goes next to
    // the input file.
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    std::fs::create_dir_all(d.join("sub")).unwrap();
    std::fs::rename(d.join("orbit.pov"), d.join("sub/orbit.pov")).unwrap();
    std::fs::write(
        d.join("extra.inc"),
        "sphere { <0, 2.5, 1>, 0.3 pigment { color rgb <1, 1, 0> } }\n",
    )
    .unwrap();
    let mut pov = std::fs::read_to_string(d.join("sub/orbit.pov")).unwrap();
    pov.push_str("#include \"extra.inc\"\n");
    std::fs::write(d.join("sub/orbit.pov"), pov).unwrap();
    let r = pipov(
        d,
        &[
            "sub/orbit.pov",
            "+KFF3",
            "+W64",
            "+H48",
            "+A0.1",
            "--jobs",
            "3",
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(
        images(&d.join("sub")),
        ["orbit1.png", "orbit2.png", "orbit3.png"]
    );
    let s = stock(
        d,
        &["sub/orbit.pov", "+KFF3", "+W64", "+H48", "+A0.1"],
        &d.join("stock"),
        false,
    );
    assert!(s.status.success(), "{}", stderr(&s));
    assert_same_frames(&d.join("sub"), &d.join("stock"));
}

#[test]
fn stdout_output_in_frame_order() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let r = pipov(d, &["orbit.ini", "+KFF4", "+O-", "--jobs", "4"]);
    assert!(r.status.success(), "{}", stderr(&r));
    let s = run_povray(
        std::process::Command::new("povray")
            .args(["orbit.ini", "+KFF4", "+O-", "-D"])
            .current_dir(d),
    );
    assert!(s.status.success());
    let ours = split_pngs(&r.stdout);
    let theirs = split_pngs(&s.stdout);
    assert_eq!(ours.len(), 4);
    assert_eq!(theirs.len(), 4);
    for (i, (a, b)) in ours.iter().zip(&theirs).enumerate() {
        let pa = d.join(format!("a{i}.png"));
        let pb = d.join(format!("b{i}.png"));
        std::fs::write(&pa, a).unwrap();
        std::fs::write(&pb, b).unwrap();
        let c = pipov::image::compare(&pa, &pb).unwrap();
        assert_eq!(c.differing_pixels, 0, "frame {i}");
    }
    assert!(
        images(d)
            .iter()
            .all(|n| n.starts_with('a') || n.starts_with('b'))
    );
}

/// Split a stream of concatenated PNG files.
fn split_pngs(bytes: &[u8]) -> Vec<Vec<u8>> {
    let mut files = Vec::new();
    let mut start = 0;
    let mut p = 8;
    while p + 8 <= bytes.len() {
        let len = u32::from_be_bytes(bytes[p..p + 4].try_into().unwrap()) as usize;
        let kind = &bytes[p + 4..p + 8];
        p += 12 + len;
        if kind == b"IEND" {
            files.push(bytes[start..p].to_vec());
            start = p;
            p += 8;
        }
    }
    files
}

#[test]
fn radiosity_renders_whole_frames_against_stock_single_thread() {
    let dir = copy_scene("scenes/test/radiosity");
    let d = dir.path();
    let r = pipov(d, &["radiosity.ini", "--jobs", "3"]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(stderr(&r).contains("radiosity"), "says why: {}", stderr(&r));
    let s = stock(d, &["radiosity.ini"], &d.join("stock"), true);
    assert!(s.status.success());
    assert_same_frames(d, &d.join("stock"));
}

#[test]
fn a_scene_that_writes_a_file_writes_it_as_stock_does() {
    let dir = copy_scene("scenes/test/writer");
    let d = dir.path();
    let r = pipov(d, &["writer.ini", "--jobs", "4"]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(stderr(&r).contains("in order"), "{}", stderr(&r));
    let ours = std::fs::read_to_string(d.join("writer-log.txt")).unwrap();
    let s = stock(d, &["writer.ini"], &d.join("stock"), false);
    assert!(s.status.success());
    let theirs = std::fs::read_to_string(d.join("writer-log.txt")).unwrap();
    assert_eq!(ours, theirs);
    assert_eq!(ours.lines().count(), 5);
    assert_same_frames(d, &d.join("stock"));
}

#[test]
fn a_scene_that_reads_a_data_file_works() {
    let dir = copy_scene("scenes/test/reader");
    let d = dir.path();
    let r = pipov(d, &["reader.ini", "--jobs", "4"]);
    assert!(r.status.success(), "{}", stderr(&r));
    let s = stock(d, &["reader.ini"], &d.join("stock"), false);
    assert!(s.status.success());
    assert_same_frames(d, &d.join("stock"));
}

#[test]
fn a_parse_error_at_one_frame_fails_like_stock() {
    let dir = copy_scene("scenes/test/parse-error");
    let d = dir.path();
    // An earlier run's frame 4 is there: like stock, the failed run must leave it alone.
    std::fs::write(d.join("parse-error4.png"), b"earlier frame").unwrap();
    let r = pipov(d, &["parse-error.ini", "--jobs", "4"]);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    let text = stderr(&r);
    assert!(text.contains("frame 3"), "{text}");
    assert!(text.contains("parse-error.pov' line 6"), "{text}");
    assert!(text.contains("Parse Error"), "{text}");
    assert_eq!(
        std::fs::read(d.join("parse-error4.png")).unwrap(),
        b"earlier frame"
    );
    std::fs::remove_file(d.join("parse-error4.png")).unwrap();
    let s = stock(d, &["parse-error.ini"], &d.join("stock"), false);
    assert_eq!(s.status.code(), Some(1));
    assert_same_frames(d, &d.join("stock"));
    // Nothing of pipov's but the manifest of the frames before 3, for `--resume`.
    assert_eq!(leftovers(d), [".pipov"]);
    assert_eq!(state_files(d), ["manifest.json"]);
    assert_eq!(recorded_frames(d), [1, 2]);
}
