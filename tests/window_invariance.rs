//! Which POV-Ray features are window-invariant, measured rather than remembered: each scene in
//! `scenes/features/` (one feature that samples or caches, and a plain control) is rendered by
//! stock POV-Ray with one thread, whole and in two windows on the render-block grid, and the
//! scan's list (`pipov::scene::NOT_WINDOW_INVARIANT`) is checked against what this measures.

mod common;

use std::path::Path;
use std::process::Command;

use common::*;

const SIZE: u32 = 64;

/// Render `scene` at 64x64 (AA 0.3, one thread) with `window`, into `out`.
fn render(d: &Path, scene: &str, window: &[&str], out: &str) -> pipov::image::FrameImage {
    let o = run_povray(
        Command::new("povray")
            .args([
                &format!("+I{scene}"),
                "+W64",
                "+H64",
                "+A0.3",
                "+WT1",
                "-D",
                "+FN",
                &format!("+O{out}"),
            ])
            .args(window)
            .current_dir(d),
    );
    assert!(o.status.success(), "{scene}: {}", stderr(&o));
    pipov::image::read_frame(&d.join(out)).unwrap()
}

/// Pixels of the rectangle (0-based, exclusive ends) that differ between two images.
fn differing(a: &pipov::image::FrameImage, b: &pipov::image::FrameImage, r: [u32; 4]) -> usize {
    let (sa, sb) = (a.samples(), b.samples());
    (r[1]..r[3])
        .flat_map(|y| (r[0]..r[2]).map(move |x| (x, y)))
        .filter(|&(x, y)| sa.pixel(x, y) != sb.pixel(x, y))
        .count()
}

struct Measured {
    name: String,
    repeatable: bool,
    /// Differing pixels in rows 33-64 rendered alone, and in the block rows 1-32 x cols 33-64.
    window_diffs: [usize; 2],
    flagged: Vec<String>,
}

fn measure(d: &Path, scene: &str) -> Measured {
    let whole = render(d, scene, &[], "whole.png");
    let again = render(d, scene, &[], "again.png");
    let full = [0, 0, SIZE, SIZE];
    let rows = render(d, scene, &["+SR33", "+ER64"], "rows.png");
    let block = render(d, scene, &["+SR1", "+ER32", "+SC33", "+EC64"], "block.png");
    let facts = pipov::scene::scan(Path::new(scene), None, d, &[], &[]).unwrap();
    Measured {
        name: scene.trim_end_matches(".pov").to_string(),
        repeatable: differing(&whole, &again, full) == 0,
        window_diffs: [
            differing(&whole, &rows, [0, 32, SIZE, SIZE]),
            differing(&whole, &block, [32, 0, SIZE, 32]),
        ],
        flagged: facts
            .not_window_invariant
            .iter()
            .map(|f| f.what.clone())
            .collect(),
    }
}

#[test]
fn the_scans_list_covers_every_feature_measured_not_window_invariant() {
    let copy = copy_scene("scenes/features");
    let d = copy.path();
    let mut scenes: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".pov"))
        .collect();
    scenes.sort();
    let measured: Vec<Measured> = scenes.iter().map(|s| measure(d, s)).collect();
    let mut failures = Vec::new();
    for m in &measured {
        eprintln!(
            "{:16} repeatable {:5} window diffs {:?} flagged {:?}",
            m.name, m.repeatable, m.window_diffs, m.flagged
        );
        // Single-threaded stock must be repeatable, or nothing can be compared with it.
        if !m.repeatable {
            failures.push(format!("{}: two whole +WT1 renders differ", m.name));
        }
        if m.window_diffs != [0, 0] && m.flagged.is_empty() {
            failures.push(format!(
                "{}: windows differ from the whole render ({:?} pixels) but the scan does not flag it",
                m.name, m.window_diffs
            ));
        }
    }
    // The control is window-invariant and not flagged, so the measurement can tell both apart.
    let plain = measured.iter().find(|m| m.name == "plain").unwrap();
    assert_eq!(plain.window_diffs, [0, 0], "the control");
    assert!(plain.flagged.is_empty(), "the control: {:?}", plain.flagged);
    // Every keyword of the scan has a feature scene here.
    for keyword in pipov::scene::NOT_WINDOW_INVARIANT {
        if !measured
            .iter()
            .any(|m| m.flagged.iter().any(|f| f == keyword))
        {
            failures.push(format!("{keyword}: no feature scene uses it"));
        }
    }
    // A flag the measurement does not bear out costs speed, not exactness: each such keyword
    // must have a feature scene where it is measured not window-invariant, or a reason here.
    let conservative = [
        // A stock frame with photons depends on the frames rendered before it in the same
        // process (docs/DESIGN.md): flagged for that, window-invariant within one frame.
        "photons",
    ];
    for keyword in pipov::scene::NOT_WINDOW_INVARIANT {
        let borne_out = measured
            .iter()
            .any(|m| m.window_diffs != [0, 0] && m.flagged.iter().any(|f| f == keyword));
        if !borne_out && !conservative.contains(keyword) {
            failures.push(format!(
                "{keyword}: flagged, but no feature scene measures it as not window-invariant"
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
