//! What `pipov bench` found, as plain values (serialised as `bench.json`, docs/bench-schema.json),
//! and the pure arithmetic over them: medians, speed-ups, the Pareto front, the time per frame
//! out of a run report.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::contender::AGAINST_SUFFIX;
use super::measure::RunTimes;
use super::metrics::{ErrorSummary, FrameError};
use crate::report::json::RunReport;

/// Bumped whenever a field of `bench.json` changes meaning or goes away.
pub const BENCH_VERSION: u32 = 1;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BenchReport {
    /// Always `"pipov-bench"`.
    pub schema: String,
    pub version: u32,
    pub pipov_version: String,
    pub povray_args: Vec<String>,
    pub out_dir: PathBuf,
    pub rounds: usize,
    pub cores: usize,
    /// The frames every contender rendered (null for a still's one image).
    pub frames: Vec<Option<i64>>,
    pub width: u32,
    pub height: u32,
    pub reference: Reference,
    /// The contender every speed-up is over: `stock` if it ran, else `stock-wt1`.
    pub baseline: String,
    pub baseline_wall_seconds: f64,
    pub contenders: Vec<ContenderResult>,
    /// The contenders no other is both faster than and at most as wrong as, fastest last.
    pub pareto_front: Vec<String>,
    /// Every contender meant to be exact gave 0 differing pixels.
    pub pass: bool,
    /// With `--against`: the other binary, and each pipov contender's times over its twin's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub against: Option<Against>,
}

impl BenchReport {
    /// Frames that differ from the reference among those of the contenders meant to be exact,
    /// and how many frames those contenders rendered.
    pub fn exact_frames_differing(&self) -> (usize, usize) {
        let exact = self.contenders.iter().filter(|c| c.meant_exact);
        exact.fold((0, 0), |(bad, total), c| {
            (bad + c.error.frames_differing, total + c.error.frames)
        })
    }
}

/// The frames everything is compared with: stock POV-Ray with `+WT1`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Reference {
    pub contender: String,
    pub dir: PathBuf,
    /// Its own run's times (the first round of `stock-wt1`, or a run of its own).
    pub wall_seconds: f64,
    pub cpu_seconds: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ContenderResult {
    pub name: String,
    /// `complete`, `auto`, `incremental:exact`: must give 0 differing pixels.
    pub meant_exact: bool,
    /// It gave 0 differing pixels in every frame.
    pub exact: bool,
    /// Where its frames of the last round are.
    pub dir: PathBuf,
    /// Its run report of the last round (pipov contenders only).
    pub report: Option<PathBuf>,
    /// How pipov rendered it, from its report (`Complete`, `Incremental`, ...).
    pub mode: Option<String>,
    /// Every round's times, in order.
    pub runs: Vec<RunTimes>,
    /// Medians over the rounds.
    pub wall_seconds: f64,
    pub cpu_seconds: f64,
    /// The baseline's median wall time over this one's.
    pub speedup: f64,
    pub error: ErrorSummary,
    pub frames: Vec<FrameResult>,
    /// Marked, truly changed and re-rendered shares of all frames' pixels, where its run
    /// report has them (an incremental run).
    pub incremental: Option<MarkShares>,
}

/// This binary against another (`--against`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Against {
    /// The other pipov binary, which ran the twins (`NAME@against`).
    pub binary: PathBuf,
    pub ratios: Vec<TwinRatio>,
}

/// A pipov contender's median times over its twin's: below 1, this binary was faster.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TwinRatio {
    pub contender: String,
    pub twin: String,
    pub wall_ratio: f64,
    pub cpu_ratio: f64,
}

/// For each contender with a twin (`NAME@against`) among `contenders`, in their order, the ratio
/// of its medians over the twin's.
pub fn twin_ratios(contenders: &[ContenderResult]) -> Vec<TwinRatio> {
    let ratio = |this: f64, other: f64| this / other.max(1e-9);
    contenders
        .iter()
        .filter_map(|c| {
            let twin_name = format!("{}{AGAINST_SUFFIX}", c.name);
            let twin = contenders.iter().find(|t| t.name == twin_name)?;
            Some(TwinRatio {
                contender: c.name.clone(),
                twin: twin_name,
                wall_ratio: ratio(c.wall_seconds, twin.wall_seconds),
                cpu_ratio: ratio(c.cpu_seconds, twin.cpu_seconds),
            })
        })
        .collect()
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FrameResult {
    #[serde(flatten)]
    pub error: FrameError,
    /// Seconds spent on this frame, where known: the wall time of its own process (the
    /// frame-parallel peer), or the task seconds pipov's report gives it (a task over several
    /// frames shared out evenly), in the last round.
    pub seconds: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MarkShares {
    pub marked_share: f64,
    pub changed_share: f64,
    pub rendered_share: f64,
    pub changed_block_share: f64,
}

pub fn median(values: &[f64]) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// The indices of the points (speed-up, error) that no other point dominates (at least as fast
/// and at most as wrong, and better in one), by speed-up, slowest first.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let dominates =
        |a: (f64, f64), b: (f64, f64)| a.0 >= b.0 && a.1 <= b.1 && (a.0 > b.0 || a.1 < b.1);
    let mut front: Vec<usize> = (0..points.len())
        .filter(|&i| !points.iter().any(|&p| dominates(p, points[i])))
        .collect();
    front.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0));
    front
}

/// Seconds of task time per frame from a run report: each task's last attempt, shared out
/// evenly over the frames it covered.
pub fn frame_seconds(report: &RunReport, frame: Option<i64>) -> Option<f64> {
    let mut total = None;
    for t in &report.tasks {
        let Some(seconds) = t.seconds else { continue };
        let share = match (t.frames, frame) {
            (Some(r), Some(f)) if (r.first..=r.last).contains(&f) => {
                seconds / (r.last - r.first + 1) as f64
            }
            (None, None) => seconds,
            _ => continue,
        };
        *total.get_or_insert(0.0) += share;
    }
    total
}

/// The marked, changed and re-rendered shares an incremental run's report gives.
pub fn mark_shares(report: &RunReport) -> Option<MarkShares> {
    let inc = report.incremental.as_ref()?;
    let pixels = (inc.frames as u64 * inc.pixels_per_frame).max(1) as f64;
    let blocks = (inc.frames as u64 * inc.blocks_per_frame).max(1) as f64;
    Some(MarkShares {
        marked_share: inc.marked_pixels as f64 / pixels,
        changed_share: inc.changed_pixels as f64 / pixels,
        rendered_share: inc.rendered_pixels as f64 / pixels,
        changed_block_share: inc.changed_blocks as f64 / blocks,
    })
}

/// A made-up bench for tests of what is drawn and counted.
#[cfg(test)]
pub mod sample {
    use super::*;
    use crate::bench::metrics;

    /// A bench of 4 frames: stock, two exact contenders and two approximate ones.
    pub fn report() -> BenchReport {
        let contender = |name: &str, speedup: f64, differing: u64, marks: bool| {
            let frames: Vec<FrameResult> = (1..=4)
                .map(|f| FrameResult {
                    error: FrameError {
                        frame: Some(f),
                        pixels: 10_000,
                        differing_pixels: differing * f as u64,
                        differing_share: (differing * f as u64) as f64 / 1e4,
                        max_channel_diff: if differing > 0 { 40 } else { 0 },
                        mean_abs_error: differing as f64 / 1e3,
                        psnr: (differing > 0).then_some(40.0),
                        ssim: if differing > 0 { 0.99 } else { 1.0 },
                    },
                    seconds: Some(1.0 / speedup),
                })
                .collect();
            let errors: Vec<FrameError> = frames.iter().map(|f| f.error.clone()).collect();
            ContenderResult {
                name: name.into(),
                meant_exact: differing == 0,
                exact: differing == 0,
                dir: "/b".into(),
                report: None,
                mode: None,
                runs: vec![RunTimes {
                    wall_seconds: 10.0 / speedup,
                    cpu_seconds: 15.0,
                    frame_seconds: Vec::new(),
                }],
                wall_seconds: 10.0 / speedup,
                cpu_seconds: 15.0,
                speedup,
                error: metrics::summarise(&errors),
                frames,
                incremental: marks.then_some(MarkShares {
                    marked_share: 0.29,
                    changed_share: 0.042,
                    rendered_share: 0.33,
                    changed_block_share: 0.147,
                }),
            }
        };
        BenchReport {
            schema: "pipov-bench".into(),
            version: 1,
            pipov_version: "0".into(),
            povray_args: vec!["demo.ini".into()],
            out_dir: "/b".into(),
            rounds: 3,
            cores: 2,
            frames: (1..=4).map(Some).collect(),
            width: 100,
            height: 100,
            reference: Reference {
                contender: "stock-wt1".into(),
                dir: "/b/reference".into(),
                wall_seconds: 14.0,
                cpu_seconds: 14.0,
            },
            baseline: "stock".into(),
            baseline_wall_seconds: 10.0,
            contenders: vec![
                contender("stock", 1.0, 1, false),
                contender("complete", 1.37, 0, false),
                contender("incremental:exact", 1.29, 0, true),
                contender("incremental:centre", 1.9, 3, true),
                contender("incremental:boxes", 2.6, 40, true),
            ],
            pareto_front: vec![
                "complete".into(),
                "incremental:centre".into(),
                "incremental:boxes".into(),
            ],
            pass: true,
            against: None,
        }
    }

    /// The same bench with `--against`: `complete` and its twin, `complete@against`, a little
    /// slower.
    pub fn against() -> BenchReport {
        let mut r = report();
        let mut twin = r.contenders[1].clone();
        twin.name = "complete@against".into();
        twin.wall_seconds *= 1.25;
        twin.cpu_seconds *= 0.5;
        r.contenders.insert(2, twin);
        r.against = Some(Against {
            binary: "/old/pipov".into(),
            ratios: twin_ratios(&r.contenders),
        });
        r
    }
}

/// The matrix's results (docs/bench-schema.json does not cover it: this is its own, small
/// format, `schema` "pipov-bench-matrix").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MatrixReport {
    pub schema: String,
    pub version: u32,
    /// The contenders, the columns.
    pub contenders: Vec<String>,
    pub rows: Vec<MatrixRow>,
}

/// One scene: its name (the scene file's stem) and one cell per contender.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MatrixRow {
    pub scene: String,
    /// The bench's own directory, with its `bench.json`.
    pub dir: PathBuf,
    /// Why the scene could not be benched (stock fails on it, say); then no cells.
    pub error: Option<String>,
    pub cells: Vec<MatrixCell>,
}

/// One contender on one scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MatrixCell {
    pub contender: String,
    pub meant_exact: bool,
    /// No frame has a differing pixel.
    pub exact: bool,
    /// Differing pixels over all the pixels of all frames.
    pub differing_share: f64,
    pub frames_differing: usize,
    pub frames: usize,
    pub max_channel_diff: u32,
    /// The lowest frame's PSNR (None: every frame identical).
    pub worst_psnr: Option<f64>,
    pub speedup: f64,
    /// The mode the run took, from its report (`complete` where the scene is not incremental).
    pub mode: Option<String>,
}

/// What a cell says: `exact`, or the share of differing pixels and the frames they are in.
pub fn cell_text(c: &MatrixCell) -> String {
    match c.exact {
        true => "exact".into(),
        false => format!(
            "{:.3}% ({}/{} frames, max {})",
            100.0 * c.differing_share,
            c.frames_differing,
            c.frames,
            c.max_channel_diff
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differing_frames_of_exact_contenders_are_counted() {
        let mut r = sample::report();
        assert_eq!(r.exact_frames_differing(), (0, 8));
        r.contenders[1].error.frames_differing = 2;
        assert_eq!(r.exact_frames_differing(), (2, 8));
    }

    #[test]
    fn a_contender_with_a_twin_has_the_ratio_of_their_medians() {
        let r = sample::against();
        let ratios = twin_ratios(&r.contenders);
        assert_eq!(ratios.len(), 1, "{ratios:?}");
        let t = &ratios[0];
        assert_eq!(
            (t.contender.as_str(), t.twin.as_str()),
            ("complete", "complete@against")
        );
        assert!((t.wall_ratio - 0.8).abs() < 1e-12, "{t:?}");
        assert!((t.cpu_ratio - 2.0).abs() < 1e-12, "{t:?}");
        assert!(twin_ratios(&sample::report().contenders).is_empty());
    }

    #[test]
    fn medians() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0]), 2.5);
        assert_eq!(median(&[]), 0.0);
    }

    #[test]
    fn the_front_keeps_what_nothing_beats() {
        // stock (1, 0.01), complete (1.4, 0), auto (1.3, 0): auto is beaten by complete;
        // a fast approximate one (2.5, 0.001) joins; a slow wrong one (0.8, 0.1) does not.
        let points = [
            (1.0, 0.01),
            (1.4, 0.0),
            (1.3, 0.0),
            (2.5, 0.001),
            (0.8, 0.1),
        ];
        assert_eq!(pareto_front(&points), [1, 3]);
        // Ties: two equal points do not dominate each other.
        assert_eq!(pareto_front(&[(1.0, 0.0), (1.0, 0.0)]), [0, 1]);
        assert!(pareto_front(&[]).is_empty());
    }
}
