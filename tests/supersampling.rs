//! pipov's prediction of the pixels POV-Ray 3.7's sampling method 1 supersamples
//! (`plan::supersampling`), tested one way on real renders, since POV-Ray does not print its
//! decisions: every pixel predicted not to be supersampled must equal, in the antialiased
//! render, the same pixel of the render without antialiasing (a pixel that is not supersampled
//! is its centre sample). And the prediction must not be trivial: POV-Ray's own count of
//! supersampled pixels bounds it from below, and most of the image stays unpredicted.

mod common;

use std::path::Path;
use std::process::Command;

use common::{copy_scene, run_povray};
use pipov::image::{Samples, read_frame};
use pipov::plan::Window;
use pipov::plan::supersampling::{Method1, contradiction, supersampled};

/// Render `args` in `dir` into `out` (16 bits, linear, one thread), with or without
/// antialiasing; POV-Ray's count of supersampled pixels from its statistics.
fn render(dir: &Path, args: &[&str], antialias: bool, out: &Path) -> (Samples, Option<u64>) {
    let mut a: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    a.extend(
        ["+FN16", "File_Gamma=1.0", "-D", "+WT1"]
            .iter()
            .map(|s| s.to_string()),
    );
    a.push(if antialias { "+A" } else { "-A" }.to_string());
    a.push(format!("+O{}", out.display()));
    let o = run_povray(Command::new("povray").args(&a).current_dir(dir));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "povray {a:?} failed: {err}");
    // "Pixels:  127900   Samples:  353214   Smpls/Pxl: 2.76"
    let samples = err.lines().find_map(|l| {
        let l = l.trim_start();
        let rest = l.strip_prefix("Pixels:")?;
        let mut w = rest.split_whitespace();
        let _pixels: u64 = w.next()?.parse().ok()?;
        (w.next()? == "Samples:").then_some(())?;
        w.next()?.parse().ok()
    });
    (read_frame(out).unwrap().samples().clone(), samples)
}

/// Render the scene of `dir` (`args`: its file and options) both ways, predict, and check.
fn check(dir: &str, args: &[&str], threshold: f64, depth: u64) {
    let tmp = copy_scene(dir);
    let t = format!("Antialias_Threshold={threshold}");
    let d = format!("Antialias_Depth={depth}");
    let mut all: Vec<&str> = args.to_vec();
    all.extend([t.as_str(), d.as_str()]);
    let (centres, _) = render(tmp.path(), &all, false, &tmp.path().join("centres.png"));
    let (finals, subsamples) = render(tmp.path(), &all, true, &tmp.path().join("finals.png"));
    let (w, h) = (centres.width(), centres.height());
    let window = Window {
        start_row: 1,
        end_row: h,
        start_col: 1,
        end_col: w,
    };
    let m = Method1 {
        threshold,
        gamma: 2.5,
        block: 32,
    };
    let predicted = supersampled(&centres, &finals, window, &m).unwrap();
    if let Some((x, y)) = contradiction(&centres, &finals, window, &predicted) {
        panic!(
            "{dir}: pixel ({x}, {y}) is supersampled (centre {:?}, final {:?}; left {:?}/{:?}, \
             up {:?}/{:?}) where the prediction says it is not",
            centres.pixel(x, y),
            finals.pixel(x, y),
            centres.pixel(x.saturating_sub(1), y),
            finals.pixel(x.saturating_sub(1), y),
            centres.pixel(x, y.saturating_sub(1)),
            finals.pixel(x, y.saturating_sub(1)),
        );
    }
    let pixels = u64::from(w) * u64::from(h);
    let n = predicted.count();
    // POV-Ray counts each supersampled pixel's sub-samples.
    let truly = subsamples.expect("POV-Ray's statistics") / (depth * depth);
    assert!(
        n >= truly,
        "{dir}: {n} pixels predicted, POV-Ray supersampled {truly}"
    );
    assert!(
        n < pixels * 3 / 4,
        "{dir}: {n} of {pixels} pixels predicted: the prediction says little"
    );
    eprintln!("{dir}: predicted {n} of {pixels} pixels, POV-Ray supersampled {truly}");
}

#[test]
fn the_demo_scene() {
    check(
        "scenes/demo",
        &["demo.pov", "+W200", "+H150", "+K0.3"],
        0.2,
        3,
    );
}

#[test]
fn the_balls_at_full_size() {
    check(
        "scenes/balls",
        &["balls.pov", "+W768", "+H576", "+K0"],
        0.3,
        3,
    );
}

#[test]
fn glass_and_mirrors_at_a_low_threshold_and_depth_4() {
    check(
        "scenes/magglass",
        &["magglass.pov", "+W320", "+H240", "+K0.5"],
        0.1,
        4,
    );
}
