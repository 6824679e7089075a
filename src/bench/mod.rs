//! `pipov bench`: render one scene, on this machine and in one run, with every contender (stock
//! POV-Ray as a user runs it, single-threaded stock, the frame-parallel peer, pipov's modes and
//! incremental marking strategies), time each over interleaved rounds, compare every frame with
//! single-threaded stock's, and write `bench.json`, `bench.csv` and the speed-accuracy charts.
//! With `--against`, each pipov contender also runs with another pipov binary, as its twin.
//!
//! The flow is one way: contenders -> command lines (`contender`, pure) -> timed runs
//! (`measure`) -> per-frame errors (`metrics`) -> results (`bench_report`, pure) -> files
//! (`output`, `chart`). pipov's own modes run as child processes of this binary, as a user would
//! run them, so the bench times what a user gets (and never imports `render`); nothing goes
//! through a shell. It prints nothing: progress is events (`bench_progress` shows them).

pub mod bench_progress;
pub mod bench_report;
pub mod chart;
pub mod contender;
mod error;
mod layout;
pub mod matrix;
pub mod measure;
pub mod metrics;
pub mod output;

use std::path::{Path, PathBuf};

use crate::image::{self, FrameImage};
use crate::render::job::Job;
use crate::report::json::RunReport;
use crate::run;
use crate::verify;

pub use bench_progress::{BenchEvent, BenchProgress};
pub use bench_report::BenchReport;
pub use contender::{Contender, strategy_args};
pub use error::BenchError;
pub use output::format_table;

use bench_report::{BENCH_VERSION, ContenderResult, FrameResult, Reference};
use contender::Setup;
pub use layout::RUNS_FILE;
use layout::{Layout, make_dir};
use measure::RunTimes;
use metrics::FrameError;

/// What to bench.
#[derive(Debug, Clone)]
pub struct BenchConfig {
    /// The POV-Ray binary (a name is looked up on PATH).
    pub povray: PathBuf,
    /// Where everything goes (created if missing), relative to the job's directory.
    pub out: PathBuf,
    /// The contenders, in the order they run in each round.
    pub contenders: Vec<Contender>,
    /// Rounds (at least 1): each renders every contender once, in order.
    pub rounds: usize,
    /// Another pipov binary (a name is looked up on PATH): each pipov contender gets a twin,
    /// `NAME@against`, that runs it with the same command line.
    pub against: Option<PathBuf>,
}

/// The files `pipov bench` writes in its output directory.
pub const JSON_FILE: &str = "bench.json";
pub const CSV_FILE: &str = "bench.csv";
pub const SVG_FILE: &str = "speed-accuracy.svg";
pub const PNG_FILE: &str = "speed-accuracy.png";

/// Bench `job` as `cfg` says, writing the results into `cfg.out`: the rounds, the comparison of
/// every frame, the figures, the files.
pub fn bench(
    job: &Job,
    cfg: &BenchConfig,
    on_event: &mut dyn FnMut(BenchEvent),
) -> Result<BenchReport, BenchError> {
    verify::check_outputs(job)?;
    let against = cfg.against.as_deref().map(other_binary).transpose()?;
    let cfg = &BenchConfig {
        contenders: contender::with_twins(&cfg.contenders, against.is_some()),
        ..cfg.clone()
    };
    let setup = Setup {
        povray: run::find_program(&cfg.povray)
            .ok_or_else(|| BenchError::PovrayMissing(cfg.povray.clone()))?,
        pipov: std::env::current_exe().map_err(BenchError::OwnBinary)?,
        against,
        cwd: job.env.cwd.clone(),
        povray_args: job.options.args.clone(),
        frames: job.frames.clone(),
    };
    let layout = Layout::create(job.env.cwd.join(&cfg.out), job)?;
    output::write_file(&layout.runs(), b"")?;
    measure::catch_interrupts();
    let (reference, times) = render_rounds(cfg, &setup, &layout, on_event)?;
    let errors = compare_all(job, cfg, &layout, on_event)?;
    let mut report = figures(job, cfg, &layout, reference, times, errors)?;
    report.against = setup.against.map(|binary| bench_report::Against {
        binary,
        ratios: bench_report::twin_ratios(&report.contenders),
    });
    measure::check_interrupt(|| "the comparisons".into())?;
    on_event(BenchEvent::Step {
        what: "charts".into(),
    });
    write_files(&layout, &report)?;
    on_event(BenchEvent::Finished);
    Ok(report)
}

/// Every round of every contender, in turn; the reference's times and each contender's times,
/// round by round. The first round of stock-wt1 renders the reference; without stock-wt1 among
/// the contenders, a run of its own does, first.
fn render_rounds(
    cfg: &BenchConfig,
    setup: &Setup,
    layout: &Layout,
    on_event: &mut dyn FnMut(BenchEvent),
) -> Result<(RunTimes, Vec<Vec<RunTimes>>), BenchError> {
    let rounds = cfg.rounds.max(1);
    let n = cfg.contenders.len();
    let wt1_is_contender = cfg.contenders.contains(&Contender::StockWt1);
    on_event(BenchEvent::Started {
        steps: rounds * n + usize::from(!wt1_is_contender) + n + 1,
    });
    let mut reference = None;
    if !wt1_is_contender {
        on_event(BenchEvent::Step {
            what: "reference: stock-wt1".into(),
        });
        let wt1 = Contender::StockWt1;
        let t = run_contender(&wt1, setup, layout, &layout.reference())?;
        output::append_run(&layout.runs(), 0, &wt1, &t)?;
        reference = Some(t);
    }
    let mut times: Vec<Vec<RunTimes>> = vec![Vec::new(); n];
    for round in 1..=rounds {
        for i in contender::round_order(&cfg.contenders, round) {
            let c = &cfg.contenders[i];
            on_event(BenchEvent::Step {
                what: format!("round {round}/{rounds}: {c}"),
            });
            let renders_reference = *c == Contender::StockWt1 && reference.is_none();
            let dir = if renders_reference {
                layout.reference()
            } else {
                layout.frames(c)
            };
            let t = run_contender(c, setup, layout, &dir)?;
            output::append_run(&layout.runs(), round, c, &t)?;
            if renders_reference {
                reference = Some(t.clone());
            }
            times[i].push(t);
        }
    }
    Ok((reference.expect("the reference was rendered"), times))
}

/// One timed run of `c` into `dir`. Its frames of an earlier round are removed first, so that
/// none can stand in for one this run does not write; nothing else in `dir` is touched (it may
/// be a directory of the user's).
fn run_contender(
    c: &Contender,
    setup: &Setup,
    layout: &Layout,
    dir: &Path,
) -> Result<RunTimes, BenchError> {
    make_dir(dir)?;
    for name in &layout.frame_names {
        let frame = dir.join(name);
        match std::fs::remove_file(&frame) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(BenchError::Write {
                    path: frame,
                    source: e,
                });
            }
            _ => {}
        }
    }
    let launch = contender::launch(c, setup, dir, &layout.report(c));
    measure::run(&launch, &layout.log(c), &c.to_string())
}

/// Every contender's frames of the last round against the reference's.
fn compare_all(
    job: &Job,
    cfg: &BenchConfig,
    layout: &Layout,
    on_event: &mut dyn FnMut(BenchEvent),
) -> Result<Vec<Vec<FrameError>>, BenchError> {
    let read = |c: &Contender, path: &Path| -> Result<FrameImage, BenchError> {
        image::read_frame(path).map_err(|e| BenchError::Frame {
            contender: c.to_string(),
            path: path.to_path_buf(),
            why: e.to_string(),
        })
    };
    let mut all = Vec::new();
    for c in &cfg.contenders {
        measure::check_interrupt(|| format!("the comparison of {c}"))?;
        on_event(BenchEvent::Step {
            what: format!("compare: {c}"),
        });
        let dir = layout.last_frames(c);
        let mut errors = Vec::new();
        for frame in job.frame_keys() {
            let ref_path = job.options.output_path_in(&layout.reference(), frame);
            let reference = read(&Contender::StockWt1, &ref_path)?;
            let path = job.options.output_path_in(&dir, frame);
            let image = read(c, &path)?;
            let e = metrics::frame_error(frame, &image, &reference).map_err(|why| {
                BenchError::Frame {
                    contender: c.to_string(),
                    path: path.clone(),
                    why,
                }
            })?;
            errors.push(e);
        }
        all.push(errors);
    }
    Ok(all)
}

/// The figures of the whole bench, from the times and the errors.
fn figures(
    job: &Job,
    cfg: &BenchConfig,
    layout: &Layout,
    reference: RunTimes,
    times: Vec<Vec<RunTimes>>,
    errors: Vec<Vec<FrameError>>,
) -> Result<BenchReport, BenchError> {
    let (baseline, baseline_wall_seconds) = baseline(cfg, &times, &reference);
    let mut contenders = Vec::new();
    for ((c, runs), errors) in cfg.contenders.iter().zip(times).zip(errors) {
        contenders.push(result_of(c, runs, errors, layout, baseline_wall_seconds)?);
    }
    let points: Vec<(f64, f64)> = contenders
        .iter()
        .map(|c| (c.speedup, c.error.differing_share))
        .collect();
    let pareto_front = bench_report::pareto_front(&points)
        .into_iter()
        .map(|i| contenders[i].name.clone())
        .collect();
    Ok(BenchReport {
        schema: "pipov-bench".into(),
        version: BENCH_VERSION,
        pipov_version: env!("CARGO_PKG_VERSION").into(),
        povray_args: job.options.args.clone(),
        out_dir: layout.out.clone(),
        rounds: cfg.rounds.max(1),
        cores: run::cores(),
        frames: job.frame_keys(),
        width: job.options.width,
        height: job.options.height,
        reference: Reference {
            contender: Contender::StockWt1.to_string(),
            dir: layout.reference(),
            wall_seconds: reference.wall_seconds,
            cpu_seconds: reference.cpu_seconds,
        },
        baseline,
        baseline_wall_seconds,
        pass: contenders.iter().all(|c| c.exact || !c.meant_exact),
        contenders,
        pareto_front,
        against: None,
    })
}

/// The `--against` binary, looked up as POV-Ray is and made absolute (the contenders may start
/// in another directory): it must be a file this user may run.
fn other_binary(path: &Path) -> Result<PathBuf, BenchError> {
    use std::os::unix::fs::PermissionsExt;
    let err = |why: &str| BenchError::Against {
        path: path.to_path_buf(),
        why: why.into(),
    };
    let missing = match path.components().count() {
        1 => "not found on PATH",
        _ => "no such file",
    };
    let found = run::find_program(path).ok_or_else(|| err(missing))?;
    let meta = std::fs::metadata(&found).map_err(|e| err(&e.to_string()))?;
    if meta.permissions().mode() & 0o111 == 0 {
        return Err(err("not executable"));
    }
    std::path::absolute(&found).map_err(|e| err(&e.to_string()))
}

/// `stock`'s median wall time if it ran, else `stock-wt1`'s (the reference run's if it is not
/// a contender).
fn baseline(cfg: &BenchConfig, times: &[Vec<RunTimes>], reference: &RunTimes) -> (String, f64) {
    for c in [Contender::Stock, Contender::StockWt1] {
        if let Some(i) = cfg.contenders.iter().position(|x| *x == c) {
            return (c.to_string(), median_wall(&times[i]));
        }
    }
    (Contender::StockWt1.to_string(), reference.wall_seconds)
}

fn median_wall(runs: &[RunTimes]) -> f64 {
    bench_report::median(&runs.iter().map(|t| t.wall_seconds).collect::<Vec<_>>())
}

/// A pipov contender's run report of its last round.
fn read_report(c: &Contender, path: &Path) -> Result<RunReport, BenchError> {
    let err = |why: String| BenchError::Report {
        contender: c.to_string(),
        path: path.to_path_buf(),
        why,
    };
    let bytes = std::fs::read(path).map_err(|e| err(e.to_string()))?;
    serde_json::from_slice(&bytes).map_err(|e| err(e.to_string()))
}

/// One contender's figures.
fn result_of(
    c: &Contender,
    runs: Vec<RunTimes>,
    errors: Vec<FrameError>,
    layout: &Layout,
    baseline_wall_seconds: f64,
) -> Result<ContenderResult, BenchError> {
    let report = c
        .is_pipov()
        .then(|| read_report(c, &layout.report(c)))
        .transpose()?;
    let last = runs.last();
    let frame_seconds = |frame: Option<i64>| match (&report, last) {
        (Some(r), _) => bench_report::frame_seconds(r, frame),
        (None, Some(t)) => frame
            .and_then(|f| t.frame_seconds.iter().find(|(n, _)| *n == f))
            .map(|(_, s)| *s),
        (None, None) => None,
    };
    let error = metrics::summarise(&errors);
    let frames = errors
        .into_iter()
        .map(|error| FrameResult {
            seconds: frame_seconds(error.frame),
            error,
        })
        .collect();
    let wall_seconds = median_wall(&runs);
    let cpu: Vec<f64> = runs.iter().map(|t| t.cpu_seconds).collect();
    Ok(ContenderResult {
        name: c.to_string(),
        meant_exact: c.meant_exact(),
        exact: error.differing_pixels == 0,
        dir: layout.last_frames(c),
        report: report.as_ref().map(|_| layout.report(c)),
        mode: report
            .as_ref()
            .and_then(|r| r.mode)
            .map(|m| format!("{m:?}")),
        wall_seconds,
        cpu_seconds: bench_report::median(&cpu),
        runs,
        speedup: baseline_wall_seconds / wall_seconds.max(1e-9),
        error,
        frames,
        incremental: report.as_ref().and_then(bench_report::mark_shares),
    })
}

/// `bench.json`, `bench.csv` and the charts, each written whole.
fn write_files(layout: &Layout, report: &BenchReport) -> Result<(), BenchError> {
    let out = &layout.out;
    output::write_file(&out.join(JSON_FILE), &output::json(report))?;
    output::write_file(&out.join(CSV_FILE), &output::csv(report))?;
    let svg = chart::svg(report).map_err(BenchError::Chart)?;
    output::write_file(&out.join(SVG_FILE), svg.as_bytes())?;
    let png = chart::png(report).map_err(BenchError::Chart)?;
    output::write_file(&out.join(PNG_FILE), &png)
}
