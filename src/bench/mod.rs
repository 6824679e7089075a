//! `pipov bench`: render one scene, on this machine and in one run, with every contender (stock
//! POV-Ray as a user runs it, single-threaded stock, the frame-parallel peer, pipov's modes and
//! incremental marking strategies), time each over interleaved rounds, compare every frame with
//! single-threaded stock's, and write `bench.json`, `bench.csv` and the speed-accuracy charts.
//!
//! The flow is one way: contenders -> command lines (`contender`, pure) -> timed runs
//! (`measure`) -> per-frame errors (`metrics`) -> results (`results`, pure) -> files (`output`,
//! `chart`). pipov's own modes run as child processes of this binary, as a user would run them,
//! so the bench times what a user gets (and never imports `render`); nothing goes through a
//! shell. It prints nothing: progress is events (`progress` shows them).

pub mod chart;
pub mod contender;
pub mod measure;
pub mod metrics;
pub mod output;
pub mod progress;
pub mod results;

use std::path::{Path, PathBuf};
use std::process::ExitStatus;

use crate::image::{self, FrameImage};
use crate::job::Job;
use crate::report::json::RunReport;
use crate::run;
use crate::verify::{self, VerifyError};

pub use contender::{Contender, STRATEGIES, strategy_args};
pub use progress::{BenchEvent, BenchProgress};
pub use results::BenchReport;

use contender::{Launch, Setup};
use measure::RunTimes;
use metrics::FrameError;
use results::{BENCH_VERSION, ContenderResult, FrameResult, Reference};

#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Verify(#[from] VerifyError),
    #[error("povray not found ({0}): install it with `apt-get install povray`")]
    PovrayMissing(PathBuf),
    #[error("cannot find pipov's own binary: {0}")]
    OwnBinary(std::io::Error),
    #[error("cannot start {program}: {source}")]
    Spawn {
        program: PathBuf,
        source: std::io::Error,
    },
    #[error("{contender} failed ({status}); its standard error ({log}) ends:\n{tail}")]
    Failed {
        contender: String,
        status: String,
        log: PathBuf,
        tail: String,
    },
    #[error("interrupted while {contender} ran")]
    Interrupted { contender: String },
    #[error("cannot create the directory {path}: {source}")]
    Dir {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot compare {contender}'s frame {path}: {why}")]
    Frame {
        contender: String,
        path: PathBuf,
        why: String,
    },
    #[error("cannot read {contender}'s run report {path}: {why}")]
    Report {
        contender: String,
        path: PathBuf,
        why: String,
    },
    #[error("cannot draw the charts: {0}")]
    Chart(String),
}

impl BenchError {
    /// A contender's process that ended badly, with the end of what it printed on `log`.
    pub fn failed(contender: &str, status: ExitStatus, log: &Path) -> BenchError {
        use std::os::unix::process::ExitStatusExt;
        // POV-Ray and pipov exit 2 when interrupted; a signal ends a child the same way.
        if status.code() == Some(2) || status.signal() == Some(libc::SIGINT) {
            return BenchError::Interrupted {
                contender: contender.into(),
            };
        }
        let text = std::fs::read_to_string(log).unwrap_or_default();
        let lines: Vec<&str> = text.lines().collect();
        let tail = lines[lines.len().saturating_sub(15)..].join("\n");
        BenchError::Failed {
            contender: contender.into(),
            status: status.to_string(),
            log: log.to_path_buf(),
            tail,
        }
    }

    pub fn is_interrupted(&self) -> bool {
        matches!(self, BenchError::Interrupted { .. })
    }
}

/// What to bench.
#[derive(Debug, Clone)]
pub struct BenchConfig {
    /// The POV-Ray binary (a name is looked up on PATH).
    pub povray: PathBuf,
    /// Where everything goes (created if missing).
    pub out: PathBuf,
    /// The contenders, in the order they run in each round.
    pub contenders: Vec<Contender>,
    /// Rounds (at least 1): each renders every contender once, in order.
    pub rounds: usize,
}

/// The files `pipov bench` writes in its output directory.
pub const JSON_FILE: &str = "bench.json";
pub const CSV_FILE: &str = "bench.csv";
pub const SVG_FILE: &str = "speed-accuracy.svg";
pub const PNG_FILE: &str = "speed-accuracy.png";
/// The reference frames (stock `+WT1`), beside each contender's own directory.
pub const REFERENCE_DIR: &str = "reference";

/// Bench `job` as `cfg` says, writing the results into `cfg.out`.
pub fn bench(
    job: &Job,
    cfg: &BenchConfig,
    on_event: &mut dyn FnMut(BenchEvent),
) -> Result<BenchReport, BenchError> {
    verify::check_outputs(job)?;
    measure::catch_interrupts();
    let out = job.env.cwd.join(&cfg.out);
    make_dir(&out)?;
    let out = std::fs::canonicalize(&out).unwrap_or(out);
    for dir in [out.join("logs"), out.join("reports")] {
        make_dir(&dir)?;
    }
    let setup = Setup {
        povray: run::find_program(&cfg.povray)
            .ok_or_else(|| BenchError::PovrayMissing(cfg.povray.clone()))?,
        pipov: std::env::current_exe().map_err(BenchError::OwnBinary)?,
        cwd: job.env.cwd.clone(),
        povray_args: job.options.args.clone(),
        frames: job.frames.clone(),
    };
    let reference_dir = out.join(REFERENCE_DIR);
    let wt1_is_contender = cfg.contenders.contains(&Contender::StockWt1);
    let rounds = cfg.rounds.max(1);
    let n = cfg.contenders.len();
    on_event(BenchEvent::Started {
        steps: rounds * n + usize::from(!wt1_is_contender) + n + 1,
    });

    let mut reference = None;
    if !wt1_is_contender {
        on_event(BenchEvent::Step {
            what: "reference: stock-wt1".into(),
        });
        let t = run_contender(&Contender::StockWt1, &setup, &out, &reference_dir)?;
        reference = Some(t);
    }
    let mut times: Vec<Vec<RunTimes>> = vec![Vec::new(); n];
    for round in 1..=rounds {
        for (i, c) in cfg.contenders.iter().enumerate() {
            on_event(BenchEvent::Step {
                what: format!("round {round}/{rounds}: {c}"),
            });
            // The first round of stock-wt1 renders the reference.
            let dir = if *c == Contender::StockWt1 && reference.is_none() {
                reference_dir.clone()
            } else {
                out.join(c.slug())
            };
            let t = run_contender(c, &setup, &out, &dir)?;
            if *c == Contender::StockWt1 && reference.is_none() {
                reference = Some(t.clone());
            }
            times[i].push(t);
        }
    }
    let reference_times = reference.expect("the reference was rendered");

    let mut contenders = Vec::new();
    let errors = compare_all(job, cfg, &out, &reference_dir, on_event)?;
    for ((c, runs), errors) in cfg.contenders.iter().zip(times).zip(errors) {
        contenders.push(result_of(c, runs, errors, &out, &reference_dir)?);
    }
    let (baseline, baseline_wall_seconds) = baseline(&contenders, &reference_times);
    for c in &mut contenders {
        c.speedup = baseline_wall_seconds / c.wall_seconds.max(1e-9);
    }
    let points: Vec<(f64, f64)> = contenders
        .iter()
        .map(|c| (c.speedup, c.error.differing_share))
        .collect();
    let pareto_front = results::pareto_front(&points)
        .into_iter()
        .map(|i| contenders[i].name.clone())
        .collect();
    let report = BenchReport {
        schema: "pipov-bench".into(),
        version: BENCH_VERSION,
        pipov_version: env!("CARGO_PKG_VERSION").into(),
        povray_args: job.options.args.clone(),
        out_dir: out.clone(),
        rounds,
        cores: run::cores(),
        frames: job.frame_keys(),
        width: job.options.width,
        height: job.options.height,
        reference: Reference {
            contender: Contender::StockWt1.to_string(),
            dir: reference_dir,
            wall_seconds: reference_times.wall_seconds,
            cpu_seconds: reference_times.cpu_seconds,
        },
        baseline,
        baseline_wall_seconds,
        pass: contenders.iter().all(|c| c.exact || !c.meant_exact),
        contenders,
        pareto_front,
    };
    on_event(BenchEvent::Step {
        what: "charts".into(),
    });
    output::write_file(&out.join(JSON_FILE), &output::json(&report))?;
    output::write_file(&out.join(CSV_FILE), &output::csv(&report))?;
    output::write_file(
        &out.join(SVG_FILE),
        chart::svg(&report).map_err(BenchError::Chart)?.as_bytes(),
    )?;
    output::write_file(
        &out.join(PNG_FILE),
        &chart::png(&report).map_err(BenchError::Chart)?,
    )?;
    on_event(BenchEvent::Finished);
    Ok(report)
}

fn make_dir(dir: &Path) -> Result<(), BenchError> {
    std::fs::create_dir_all(dir).map_err(|source| BenchError::Dir {
        path: dir.to_path_buf(),
        source,
    })
}

/// One timed run of `c` into `dir` (emptied first, so that no frame of an earlier round can
/// stand in for a missing one).
fn run_contender(
    c: &Contender,
    setup: &Setup,
    out: &Path,
    dir: &Path,
) -> Result<RunTimes, BenchError> {
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(|source| BenchError::Dir {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    make_dir(dir)?;
    let launch: Launch = contender::launch(c, setup, dir, &report_path(out, c));
    let log = out.join("logs").join(format!("{}.stderr", c.slug()));
    measure::run(&launch, &log, &c.to_string())
}

fn report_path(out: &Path, c: &Contender) -> PathBuf {
    out.join("reports").join(format!("{}.json", c.slug()))
}

/// Where a contender's frames of the last round are (stock-wt1 with one round: the reference).
fn frames_dir(c: &Contender, out: &Path, reference_dir: &Path) -> PathBuf {
    let own = out.join(c.slug());
    if *c == Contender::StockWt1 && !own.exists() {
        reference_dir.to_path_buf()
    } else {
        own
    }
}

/// Every contender's frames against the reference's, frame by frame (each reference frame read
/// once).
fn compare_all(
    job: &Job,
    cfg: &BenchConfig,
    out: &Path,
    reference_dir: &Path,
    on_event: &mut dyn FnMut(BenchEvent),
) -> Result<Vec<Vec<FrameError>>, BenchError> {
    let keys = job.frame_keys();
    let read = |c: &Contender, path: &Path| -> Result<FrameImage, BenchError> {
        image::read_frame(path).map_err(|e| BenchError::Frame {
            contender: c.to_string(),
            path: path.to_path_buf(),
            why: e.to_string(),
        })
    };
    let mut errors: Vec<Vec<FrameError>> = vec![Vec::new(); cfg.contenders.len()];
    for (i, c) in cfg.contenders.iter().enumerate() {
        on_event(BenchEvent::Step {
            what: format!("compare: {c}"),
        });
        let dir = frames_dir(c, out, reference_dir);
        for &frame in &keys {
            let ref_path = job.options.output_path_in(reference_dir, frame);
            let reference = read(&Contender::StockWt1, &ref_path)?;
            let path = job.options.output_path_in(&dir, frame);
            let e = metrics::frame_error(frame, &read(c, &path)?, &reference).map_err(|why| {
                BenchError::Frame {
                    contender: c.to_string(),
                    path: path.clone(),
                    why,
                }
            })?;
            errors[i].push(e);
        }
    }
    Ok(errors)
}

/// One contender's figures (its speed-up is filled in once the baseline is known).
fn result_of(
    c: &Contender,
    runs: Vec<RunTimes>,
    errors: Vec<FrameError>,
    out: &Path,
    reference_dir: &Path,
) -> Result<ContenderResult, BenchError> {
    let report_file = report_path(out, c);
    let report: Option<RunReport> = if c.is_pipov() {
        let text = std::fs::read(&report_file).map_err(|e| BenchError::Report {
            contender: c.to_string(),
            path: report_file.clone(),
            why: e.to_string(),
        })?;
        Some(
            serde_json::from_slice(&text).map_err(|e| BenchError::Report {
                contender: c.to_string(),
                path: report_file.clone(),
                why: e.to_string(),
            })?,
        )
    } else {
        None
    };
    let last = runs.last();
    let frames = errors
        .into_iter()
        .map(|error| {
            let seconds = match (&report, last) {
                (Some(r), _) => results::frame_seconds(r, error.frame),
                (None, Some(t)) => error
                    .frame
                    .and_then(|f| t.frame_seconds.iter().find(|(n, _)| *n == f))
                    .map(|(_, s)| *s),
                (None, None) => None,
            };
            FrameResult { error, seconds }
        })
        .collect::<Vec<_>>();
    let frame_errors: Vec<FrameError> = frames.iter().map(|f| f.error.clone()).collect();
    let error = metrics::summarise(&frame_errors);
    let wall: Vec<f64> = runs.iter().map(|t| t.wall_seconds).collect();
    let cpu: Vec<f64> = runs.iter().map(|t| t.cpu_seconds).collect();
    Ok(ContenderResult {
        name: c.to_string(),
        meant_exact: c.meant_exact(),
        exact: error.differing_pixels == 0,
        dir: frames_dir(c, out, reference_dir),
        report: report.is_some().then_some(report_file),
        mode: report
            .as_ref()
            .and_then(|r| r.mode)
            .map(|m| format!("{m:?}")),
        wall_seconds: results::median(&wall),
        cpu_seconds: results::median(&cpu),
        runs,
        speedup: 0.0,
        error,
        frames,
        incremental: report.as_ref().and_then(results::mark_shares),
    })
}

/// `stock`'s median wall time if it ran, else `stock-wt1`'s (the reference run's if it is not
/// a contender).
fn baseline(contenders: &[ContenderResult], reference: &RunTimes) -> (String, f64) {
    for name in ["stock", "stock-wt1"] {
        if let Some(c) = contenders.iter().find(|c| c.name == name) {
            return (name.into(), c.wall_seconds);
        }
    }
    ("stock-wt1".into(), reference.wall_seconds)
}

/// The human summary: one line per contender.
pub fn format_table(r: &BenchReport) -> String {
    let mut s = format!(
        "{} round(s) on {} cores; median wall and CPU time; speed-up over {}; every frame \
         against stock +WT1\n",
        r.rounds, r.cores, r.baseline
    );
    s.push_str(&format!(
        "{:<20} {:>9} {:>9} {:>8} {:>12} {:>9} {:>9} {:>8}  {}\n",
        "contender",
        "wall s",
        "cpu s",
        "speed-up",
        "differing",
        "max diff",
        "PSNR dB",
        "SSIM",
        "exact"
    ));
    for c in &r.contenders {
        let e = &c.error;
        s.push_str(&format!(
            "{:<20} {:>9.2} {:>9.2} {:>7.2}x {:>12} {:>9} {:>9} {:>8.5}  {}\n",
            c.name,
            c.wall_seconds,
            c.cpu_seconds,
            c.speedup,
            e.differing_pixels,
            e.max_channel_diff,
            e.worst_psnr.map_or("inf".into(), |p| format!("{p:.2}")),
            e.worst_ssim,
            match (c.exact, c.meant_exact) {
                (true, _) => "yes",
                (false, true) => "NO (meant to be exact)",
                (false, false) => "no",
            }
        ));
    }
    s.push_str(&format!("Pareto front: {}\n", r.pareto_front.join(", ")));
    s
}
