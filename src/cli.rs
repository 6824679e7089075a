//! The command line. pipov's own options are long-only (`--jobs`); every other token (`+X`/`-X`
//! switches, `KEY=VALUE`, `.ini` and `.pov` files) is POV-Ray's and goes to POV-Ray unchanged, so
//! `-j` stays POV-Ray's jitter switch. clap types live here and nowhere else.

use std::ffi::OsString;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

use clap::error::ErrorKind;
use clap::{Args, CommandFactory, Parser, Subcommand, ValueEnum};

use crate::bench::{self, Contender};
mod error;
use crate::farm;
use crate::plan::Mode;
use crate::plan::TaskIds;
use crate::plan::marks::Marks;
use crate::render;
use crate::render::event::RenderSummary;
use crate::render::job::{DEFAULT_ATTEMPTS, Job, RenderConfig, Resume, default_jobs};
use crate::report::json::{self, Outcome, ReportBuilder};
use crate::report::{Reporter, analysis_report};
use crate::run::{self, Backend};
use crate::scene::analysis::Overrides;
use crate::verify;
pub use error::{BROKEN_PIPE_EXIT, EX_TEMPFAIL, Error};

mod subcommands;
use subcommands::*;

#[derive(Debug, Parser)]
#[command(
    name = "pipov",
    version,
    about = "Parallel, incremental POV-Ray: renders what `povray` renders, with stock povray workers",
    after_help = "POV-Ray's arguments (+X/-X switches, KEY=VALUE, .ini and .pov files) follow the \
                  subcommand and are read as povray reads them. `pipov FILE ...` means `pipov render FILE ...`."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Render as `povray ARGS` would, over many POV-Ray workers.
    #[command(after_help = POVRAY_ARGS_HELP)]
    Render(RenderArgs),
    /// Render with pipov and with stock povray, and compare every frame.
    #[command(after_help = POVRAY_ARGS_HELP)]
    Verify(VerifyArgs),
    /// Print the options pipov resolved from POV-Ray's arguments, as JSON.
    #[command(after_help = POVRAY_ARGS_HELP)]
    Options(OptionsArgs),
    /// Compare two images, or two directories of images (decoded pixels and chunks).
    Compare(CompareArgs),
    /// Show which statements depend on time, and how each frame would be rendered.
    #[command(after_help = POVRAY_ARGS_HELP)]
    Analyze(AnalyzeArgs),
    /// Measure the best any marking could do for incremental rendering of an animation: each
    /// truly changed 32x32 block of every STEP-th stock frame rendered alone, counting POV-Ray's
    /// trace CPU time, against the frames rendered whole
    #[command(after_help = POVRAY_ARGS_HELP)]
    Bound(BoundArgs),
    /// Time and compare, in one run on this machine, stock POV-Ray, the frame-parallel peer and
    /// pipov's modes on one scene: speed-up against error, as JSON, CSV and charts
    #[command(after_help = BENCH_HELP)]
    Bench(BenchArgs),
    /// The scale model: a run report's tasks (or the paper's scenes) simulated on more worker
    /// ranks over MPI, with the costs measured on this machine (docs/SCALE.md)
    #[command(after_help = SIMULATE_HELP)]
    Simulate(SimulateArgs),
    /// Write a render as farm tasks: DIR/plan.json and DIR/tasks.txt, one `pipov task DIR K`
    /// command per task, stage by stage (docs/FARM.md)
    #[command(after_help = POVRAY_ARGS_HELP)]
    Plan(PlanArgs),
    /// Render task K of the plan in DIR on this machine, into DIR/results (exit 75 when its
    /// stage is not ready)
    Task(TaskArgs),
    /// Check every result of the plan in DIR, composite and write the frames, and the report
    Assemble(AssembleArgs),
    /// Print a plan's progress: each stage's tasks done, running, failed and left
    Status(StatusArgs),
}

/// The subcommands, for `unknown subcommand` messages.
const SUBCOMMANDS: [&str; 13] = [
    "render", "verify", "options", "compare", "analyze", "bound", "bench", "simulate", "plan",
    "task", "assemble", "status", "help",
];

const POVRAY_ARGS_HELP: &str = "POVRAY_ARGS are POV-Ray's own arguments, given as to povray \
    (`povray scene.ini +W640 +H480`) and read as povray reads them. They may come before, after \
    or among pipov's options, which are long-only (--jobs), so that POV-Ray's -X switches stay \
    POV-Ray's. Everything after `--` goes to POV-Ray.";

/// Overrides of the time-dependence analysis (like `// pipov: static|dynamic` comments).
#[derive(Debug, Clone, Default, Args)]
struct OverrideArgs {
    /// Treat this identifier as changing every frame wherever it is used (repeatable)
    #[arg(long = "dynamic", value_name = "NAME")]
    dynamic: Vec<String>,
    /// Treat this identifier as constant: its uses make nothing dynamic (repeatable; if it
    /// does change, frames will be wrong)
    #[arg(long = "static", value_name = "NAME")]
    constant: Vec<String>,
}

impl OverrideArgs {
    /// The overrides; one name cannot be both constant and changing.
    fn overrides(&self) -> Result<Overrides, Error> {
        if let Some(name) = self.dynamic.iter().find(|n| self.constant.contains(n)) {
            return Err(Error::Usage(format!(
                "'{name}' is named by both --static and --dynamic: choose one"
            )));
        }
        Ok(Overrides {
            dynamic: self.dynamic.clone(),
            constant: self.constant.clone(),
        })
    }
}

/// `--jobs`, `--attempts`: a whole number of at least 1. Negative numbers are read as values
/// (`allow_negative_numbers`) so that they get this message rather than clap's hint to write
/// `-- -1`, which would hand `-1` to POV-Ray.
fn at_least_one<T: TryFrom<u64>>(s: &str) -> Result<T, String> {
    match s.trim().parse::<i64>() {
        Ok(n) if n >= 1 => T::try_from(n as u64).map_err(|_| format!("{n} is too large")),
        Ok(n) if n < 0 => Err(format!(
            "{n} is negative: give a whole number of at least 1"
        )),
        Ok(_) => Err("give a whole number of at least 1".into()),
        Err(_) => Err(format!("'{s}' is not a whole number of at least 1")),
    }
}

/// `--task-timeout`: seconds, positive and finite.
fn positive_seconds(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        Ok(v) => Err(format!("{v} is not a positive number of seconds")),
        Err(_) => Err(format!("'{s}' is not a number of seconds")),
    }
}

#[derive(Debug, Args)]
struct AnalyzeArgs {
    #[command(flatten)]
    overrides: OverrideArgs,
    /// Print the analysis as JSON
    #[arg(long)]
    json: bool,
    /// The POV-Ray binary, run for an extents pass when a camera or light is chosen by a
    /// time-dependent condition
    #[arg(long, default_value = "povray")]
    povray: PathBuf,
    /// How `render` would split the work: `auto` decides between incremental and complete
    /// rendering at run time, from an estimate
    #[arg(long, value_enum, default_value = "auto")]
    mode: ModeArg,
    /// POV-Ray's arguments: +X/-X switches, KEY=VALUE, .ini and .pov files
    #[arg(value_name = "POVRAY_ARGS")]
    povray_args: Vec<String>,
}

#[derive(Debug, Args)]
struct PlanArgs {
    /// The task directory the plan and its tasks go to (created; it must hold no plan yet)
    #[arg(
        long,
        value_name = "DIR",
        required_unless_present = "next",
        conflicts_with = "next"
    )]
    tasks: Option<PathBuf>,
    /// Plan the next stage of the plan in DIR from the results of the stage before
    #[arg(long, value_name = "DIR")]
    next: Option<PathBuf>,
    /// The tasks the farm runs at once, which the work is split for
    #[arg(long, default_value_t = 8, allow_negative_numbers = true,
          value_parser = at_least_one::<usize>)]
    count: usize,
    /// The pipov binary the task command lines name, with --tasks or --next [default: this
    /// one, never the plan's]
    #[arg(long, value_name = "PATH")]
    pipov: Option<PathBuf>,
    /// How to split the work
    #[arg(long, value_enum, default_value = "auto")]
    mode: ModeArg,
    /// How incremental rendering marks the pixels to re-render; only `exact` gives stock's
    /// frames
    #[arg(long, value_enum, default_value = "exact")]
    marks: MarksArg,
    /// The POV-Ray binary on this machine (every task runs the `povray` on its own PATH)
    #[arg(long, default_value = "povray")]
    povray: PathBuf,
    /// Attempts per task on the machine that runs it (at least 1)
    #[arg(long, default_value_t = DEFAULT_ATTEMPTS, allow_negative_numbers = true,
          value_parser = at_least_one::<u32>)]
    attempts: u32,
    #[command(flatten)]
    overrides: OverrideArgs,
    /// POV-Ray's arguments: +X/-X switches, KEY=VALUE, .ini and .pov files
    #[arg(value_name = "POVRAY_ARGS")]
    povray_args: Vec<String>,
}

#[derive(Debug, Args)]
struct TaskArgs {
    /// The task directory `pipov plan` wrote
    dir: PathBuf,
    /// The task's number (as in DIR/tasks.txt)
    id: usize,
}

#[derive(Debug, Args)]
struct AssembleArgs {
    /// The task directory `pipov plan` wrote
    dir: PathBuf,
    /// Print nothing but errors
    #[arg(long)]
    quiet: bool,
    /// Write the JSON report here too [always: DIR/report.json]
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
}

#[derive(Debug, Args)]
struct StatusArgs {
    /// The task directory `pipov plan` wrote
    dir: PathBuf,
    /// Print only the ids of the last stage's tasks without a result, comma-separated (for
    /// `sbatch --array`)
    #[arg(long)]
    ids: bool,
}

#[derive(Debug, Args)]
struct CompareArgs {
    /// An image, or a directory of images
    a: PathBuf,
    /// The image, or directory, to compare with
    b: PathBuf,
    /// Largest channel difference that still counts as equal
    #[arg(long, default_value_t = 0)]
    tolerance: u32,
    /// Print the verdicts as JSON
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum ModeArg {
    Auto,
    Complete,
    Single,
    Incremental,
}

/// `--marks`: the incremental mode's marking strategies (`plan::marks::Marks`).
#[derive(Debug, Clone, Copy, ValueEnum)]
enum MarksArg {
    /// Provably exact: dark and bright probes tracing every sample (the default)
    Exact,
    /// Approximate: the same probes, one sample per pixel centre (misses what only
    /// antialiasing sub-samples see)
    Centre,
    /// Approximate: what the camera sees of the moving objects' boxes directly (misses their
    /// shadows, reflections and refractions)
    Silhouette,
    /// Approximate, no probes: the moving objects' boxes projected by the camera (as
    /// `silhouette` where pipov does not model the camera)
    Boxes,
}

#[derive(Debug, Clone, Args)]
struct RenderArgs {
    /// POV-Ray processes at once (at least 1) [default: three per core; incremental passes
    /// four per core]
    #[arg(long, allow_negative_numbers = true, value_parser = at_least_one::<usize>)]
    jobs: Option<usize>,
    /// How to split the work
    #[arg(long, value_enum, default_value = "auto")]
    mode: ModeArg,
    /// How incremental rendering marks the pixels to re-render; only `exact` gives stock's
    /// frames
    #[arg(long, value_enum, default_value = "exact")]
    marks: MarksArg,
    /// The POV-Ray binary
    #[arg(long, default_value = "povray")]
    povray: PathBuf,
    /// Attempts per task when POV-Ray crashes, hangs or writes garbage (at least 1)
    #[arg(long, default_value_t = DEFAULT_ATTEMPTS, allow_negative_numbers = true,
          value_parser = at_least_one::<u32>)]
    attempts: u32,
    /// Kill and retry a POV-Ray run that takes longer than this many seconds
    #[arg(long, allow_negative_numbers = true, value_parser = positive_seconds)]
    task_timeout: Option<f64>,
    /// Print nothing but errors and the scene's own #debug text and warnings
    #[arg(long)]
    quiet: bool,
    /// Write a JSON report of the run (schema: docs/report-schema.json)
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
    /// Keep the frames an earlier run of the same job committed (recorded, with a digest of
    /// every input, in .pipov/manifest.json) and render the rest; refuse if the job changed
    #[arg(long)]
    resume: bool,
    /// With --resume: render every frame again when the job changed
    #[arg(long, requires = "resume")]
    restart: bool,
    /// Halve the probed frame ranges at least this many times, whatever the cost model says
    /// (for tests of the probe hierarchy)
    #[arg(long, hide = true, default_value_t = 0)]
    probe_levels: usize,
    #[command(flatten)]
    overrides: OverrideArgs,
    /// POV-Ray's arguments: +X/-X switches, KEY=VALUE, .ini and .pov files
    #[arg(value_name = "POVRAY_ARGS")]
    povray_args: Vec<String>,
}

#[derive(Debug, Args)]
struct VerifyArgs {
    #[command(flatten)]
    render: RenderArgs,
    /// Where stock povray writes its frames [default: a temporary directory]
    #[arg(long)]
    stock_dir: Option<PathBuf>,
    /// Largest channel difference that still counts as equal
    #[arg(long, default_value_t = 0)]
    tolerance: u32,
    /// Print the report as JSON
    #[arg(long)]
    json: bool,
    /// Compare the frames already there instead of rendering them with pipov first
    #[arg(long)]
    no_render: bool,
}

#[derive(Debug, Args)]
struct BoundArgs {
    /// Measure every STEP-th frame (at least 1)
    #[arg(long, default_value_t = 5, allow_negative_numbers = true,
          value_parser = at_least_one::<usize>)]
    step: usize,
    /// POV-Ray processes at once (at least 1) [default: four per core]
    #[arg(long, allow_negative_numbers = true, value_parser = at_least_one::<usize>)]
    jobs: Option<usize>,
    /// The POV-Ray binary
    #[arg(long, default_value = "povray")]
    povray: PathBuf,
    /// Print nothing but the bound (and errors)
    #[arg(long)]
    quiet: bool,
    /// Print the figures and the bound as JSON
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    overrides: OverrideArgs,
    /// POV-Ray's arguments: +X/-X switches, KEY=VALUE, .ini and .pov files
    #[arg(value_name = "POVRAY_ARGS")]
    povray_args: Vec<String>,
}

const BENCH_HELP: &str = "Contenders: stock (povray as a user runs it, all threads), stock-wt1 \
    (+WT1, the reference every frame is compared with), xargs (one povray +SFn +EFn +WT1 per \
    frame, four at a time), complete, auto, incremental:NAME (one per marking strategy). \
    Writes OUT/bench.json (docs/bench-schema.json), OUT/bench.csv, OUT/speed-accuracy.svg and \
    .png, and each contender's frames in OUT/NAME/ (docs/BENCH.md). Exits 3 when a contender \
    meant to be exact (complete, auto, incremental:exact) differs. POVRAY_ARGS are POV-Ray's \
    own arguments, read as povray reads them; everything after `--` goes to POV-Ray.";

const SIMULATE_HELP: &str = "With --report: the report's tasks (a run with one worker rank and \
    no more POV-Ray processes than cores, so that its tasks' times are CPU times) on each count \
    of --ranks, printed as a table or --json. With --paper: the paper's Table 1 beside the \
    model's predictions at 12, 15 and 18 workers and a sweep to 1,000, written into --out as \
    scale.json, scale.md and scale-NETWORK.svg/.png. The costs are those measured here \
    (docs/SCALE.md) unless --costs names a JSON file of them.";

#[derive(Debug, Args)]
struct SimulateArgs {
    /// A run report (`pipov render --report`) whose tasks to simulate
    #[arg(long, value_name = "FILE", required_unless_present = "paper")]
    report: Option<PathBuf>,
    /// The reference run's wall time from its launch (mpirun), seconds: what it spent outside
    /// its pools becomes the launch cost [default: the report's wall time]
    #[arg(long, value_name = "SECONDS")]
    wall: Option<f64>,
    /// Worker ranks to simulate, comma-separated
    #[arg(long, value_delimiter = ',', default_value = "1,2,3")]
    ranks: Vec<usize>,
    /// POV-Ray processes per worker rank (at least 1)
    #[arg(long, default_value_t = 1, value_parser = at_least_one::<usize>)]
    jobs: usize,
    /// Speed index of each worker rank, comma-separated (ranks beyond the list at 1)
    #[arg(long, value_delimiter = ',')]
    speeds: Vec<f64>,
    /// Every rank on one host of this many cores (the check on one machine) [default: a host
    /// per rank, with a core per process]
    #[arg(long)]
    cores: Option<f64>,
    /// Other users' CPU-bound processes on that host (with --cores), the reference run's
    /// included
    #[arg(long, default_value_t = 0.0, requires = "cores")]
    background: f64,
    /// The network: loopback (measured here), 1g or 10g
    #[arg(long, default_value = "loopback")]
    network: NetworkArg,
    /// A JSON file of the costs (the `costs` object of --json's output)
    #[arg(long, value_name = "FILE")]
    costs: Option<PathBuf>,
    /// The paper's scenes, Table 1 beside the predictions (with --out)
    #[arg(long, requires = "out")]
    paper: bool,
    /// The directory for --paper's table and charts (created if missing)
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print the predictions as JSON
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum NetworkArg {
    Loopback,
    #[value(name = "1g")]
    Gigabit,
    #[value(name = "10g")]
    TenGigabit,
}

impl NetworkArg {
    fn network(self) -> crate::sim::Network {
        match self {
            NetworkArg::Loopback => crate::sim::model_input::MEASURED_HERE.network,
            NetworkArg::Gigabit => crate::sim::Network::GIGABIT,
            NetworkArg::TenGigabit => crate::sim::Network::TEN_GIGABIT,
        }
    }

    /// Its name in `--paper`'s file names.
    fn name(self) -> &'static str {
        match self {
            NetworkArg::Loopback => "loopback",
            NetworkArg::Gigabit => "1g",
            NetworkArg::TenGigabit => "10g",
        }
    }
}

#[derive(Debug, Args)]
struct BenchArgs {
    /// The directory for the results and every contender's frames (created if missing)
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Comma-separated contenders, run in this order each round [default: all]
    #[arg(long, value_name = "LIST", value_parser = contender_list)]
    contenders: Option<ContenderList>,
    /// Rounds (at least 1); each runs every contender once; medians are reported [default: 3;
    /// 1 with --matrix]
    #[arg(long, allow_negative_numbers = true, value_parser = at_least_one::<usize>)]
    rounds: Option<usize>,
    /// The stability matrix: every .ini or .pov argument is a scene, benched in its own
    /// directory (the other arguments go to each) with the marking strategies by default;
    /// writes matrix.json, matrix.md and the heat map matrix.svg/.png
    #[arg(long)]
    matrix: bool,
    /// The POV-Ray binary
    #[arg(long, default_value = "povray")]
    povray: PathBuf,
    /// Another pipov binary (the one before a refactoring, say): each pipov contender runs
    /// with it too, as NAME@against, with the same command line; the ratio of their medians
    /// follows the table
    #[arg(long, value_name = "PATH", conflicts_with = "matrix")]
    against: Option<PathBuf>,
    /// No progress on standard error, and no table on standard output
    #[arg(long)]
    quiet: bool,
    /// POV-Ray's arguments: +X/-X switches, KEY=VALUE, .ini and .pov files
    #[arg(value_name = "POVRAY_ARGS")]
    povray_args: Vec<String>,
}

/// The contenders `--contenders` names, in its order.
#[derive(Debug, Clone)]
struct ContenderList(Vec<Contender>);

/// `--contenders`: names from [`Contender::names`], comma-separated.
fn contender_list(s: &str) -> Result<ContenderList, String> {
    Contender::parse_list(s).map(ContenderList)
}

#[derive(Debug, Args)]
struct OptionsArgs {
    /// POV-Ray's arguments: +X/-X switches, KEY=VALUE, .ini and .pov files
    #[arg(value_name = "POVRAY_ARGS")]
    povray_args: Vec<String>,
}

/// Split tokens into pipov's long options (with their values) and POV-Ray's arguments.
fn split_tokens(sub: &clap::Command, tokens: &[String]) -> (Vec<String>, Vec<String>) {
    let takes_value = |name: &str| {
        sub.get_arguments().any(|a| {
            a.get_long() == Some(name)
                && a.get_action().takes_values()
                && a.get_num_args().is_none_or(|n| n.min_values() > 0)
        })
    };
    let (mut ours, mut theirs) = (Vec::new(), Vec::new());
    let mut i = 0;
    while i < tokens.len() {
        let t = &tokens[i];
        if t == "--" {
            theirs.extend(tokens[i + 1..].iter().cloned());
            break;
        }
        if let Some(long) = t.strip_prefix("--") {
            ours.push(t.clone());
            if !long.contains('=') && takes_value(long) && i + 1 < tokens.len() {
                ours.push(tokens[i + 1].clone());
                i += 1;
            }
        } else {
            theirs.push(t.clone());
        }
        i += 1;
    }
    (ours, theirs)
}

fn parse(args: Vec<OsString>) -> Result<Command, clap::Error> {
    let args: Vec<String> = args
        .into_iter()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    let mut cmd = Cli::command();
    let rest = &args[1.min(args.len())..];
    let (sub_name, tokens) = match rest.first().map(String::as_str) {
        Some("compare" | "simulate" | "task" | "assemble" | "status") => {
            return Cli::try_parse_from(&args).map(|c| c.command);
        }
        Some("render" | "verify" | "options" | "analyze" | "bound" | "bench" | "plan" | "help") => {
            (rest[0].clone(), &rest[1..])
        }
        Some(first) if first.starts_with("--") || first == "-h" || first == "-V" => {
            return Cli::try_parse_from(&args).map(|c| c.command);
        }
        None => return Cli::try_parse_from(&args).map(|c| c.command),
        Some(first) if !is_povray_arg(first) => return Err(unknown_subcommand(first)),
        Some(_) => ("render".to_string(), rest),
    };
    if sub_name == "help" {
        return Cli::try_parse_from(&args).map(|c| c.command);
    }
    let sub = cmd
        .find_subcommand_mut(&sub_name)
        .expect("a known subcommand")
        .clone();
    let (ours, theirs) = split_tokens(&sub, tokens);
    let mut argv = vec!["pipov".to_string(), sub_name];
    argv.extend(ours);
    argv.push("--".into());
    argv.extend(theirs);
    Cli::try_parse_from(argv).map(|c| c.command)
}

/// Whether `pipov FIRST ...` means `pipov render FIRST ...`: FIRST is a POV-Ray switch, a
/// `KEY=VALUE` option, an ini or scene file, or a name POV-Ray would find as a file (it reads a
/// bare name as a scene: `povray orbit` renders `orbit.pov`).
fn is_povray_arg(first: &str) -> bool {
    // `scene.ini[Section]` names a section of an ini file.
    let first = match first.find('[') {
        Some(i) if first.ends_with(']') => &first[..i],
        _ => first,
    };
    let lower = first.to_ascii_lowercase();
    first.starts_with('+')
        || first.starts_with('-')
        || first.contains('=')
        || [".ini", ".pov", ".inc"].iter().any(|e| lower.ends_with(e))
        || ["", ".pov", ".ini"]
            .iter()
            .any(|e| Path::new(&format!("{first}{e}")).exists())
}

fn unknown_subcommand(name: &str) -> clap::Error {
    let near = SUBCOMMANDS
        .iter()
        .filter(|s| edit_distance(name, s) <= 2)
        .min_by_key(|s| edit_distance(name, s));
    let hint = near.map_or(String::new(), |s| format!("; did you mean '{s}'?"));
    Cli::command().error(
        ErrorKind::InvalidSubcommand,
        format!(
            "unknown subcommand '{name}'{hint}\n\nsubcommands: {}; or give POV-Ray's arguments \
             directly (pipov scene.ini ...): there is no file {name}, {name}.pov or {name}.ini here",
            SUBCOMMANDS.join(", ")
        ),
    )
}

/// Levenshtein distance, for did-you-mean hints.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (prev + usize::from(ca != *cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            prev = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

impl RenderArgs {
    fn config(&self, backend: &Backend) -> Result<RenderConfig, Error> {
        if self.povray_args.is_empty() {
            return Err(Error::Usage(
                "no POV-Ray arguments: give a .ini or .pov file (see pipov --help)".into(),
            ));
        }
        // The counts and the time-out were checked as they were parsed.
        self.overrides.overrides()?;
        let task_timeout = self.task_timeout.map(Duration::from_secs_f64);
        Ok(RenderConfig {
            jobs: self.jobs,
            max_attempts: self.attempts,
            task_timeout,
            probe_levels: self.probe_levels,
            resume: match (self.resume, self.restart) {
                (false, _) => Resume::Off,
                (true, false) => Resume::Keep,
                (true, true) => Resume::Restart,
            },
            marks: marks_of(self.marks),
            ..RenderConfig::new(mode_of(self.mode), self.povray.clone(), backend.clone())
        })
    }

    /// The job these arguments name, with the user's overrides.
    fn job(&self) -> Result<Job, Error> {
        Ok(Job::read(&self.povray_args, self.overrides.overrides()?)?)
    }
}

fn marks_of(m: MarksArg) -> Marks {
    match m {
        MarksArg::Exact => Marks::Exact,
        MarksArg::Centre => Marks::Centre,
        MarksArg::Silhouette => Marks::Silhouette,
        MarksArg::Boxes => Marks::Boxes,
    }
}

/// Run the command line with POV-Ray processes on this machine; returns the process exit code.
pub fn main_with_args(args: Vec<OsString>) -> i32 {
    main_on(args, Backend::local())
}

/// Run the command line, its tasks carried out by `backend`; returns the process exit code.
fn main_on(args: Vec<OsString>, backend: Backend) -> i32 {
    let command = match parse(args) {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 1 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    match run(command, &backend) {
        Ok(()) => 0,
        // A closed pipe (`pipov analyze s.ini | head -1`) ends pipov quietly, as SIGPIPE ends
        // `cat`, with the status a shell gives a program SIGPIPE ended.
        Err(e) if e.is_broken_pipe() => e.exit_code(),
        Err(e) => {
            let _ = writeln!(std::io::stderr(), "pipov: error: {e}");
            e.exit_code()
        }
    }
}

/// `pipov` started by an MPI launcher (`mpirun`, `srun`): rank 0 runs the command as
/// [`main_with_args`] does, its tasks carried out by the other ranks, which run them until it
/// is done (docs/CLUSTER.md). The user's `--jobs` counts POV-Ray processes per worker rank.
#[cfg(feature = "mpi")]
pub fn main_mpi(args: Vec<OsString>) -> i32 {
    let mut cluster = match run::mpi::Cluster::init() {
        Ok(c) => c,
        Err(e) => {
            let _ = writeln!(std::io::stderr(), "pipov: error: MPI: {e}");
            return 1;
        }
    };
    let povray = std::path::PathBuf::from(long_arg(&args, "--povray").unwrap_or("povray".into()));
    if cluster.rank != 0 {
        let jobs = long_arg(&args, "--jobs").and_then(|j| j.parse().ok());
        return run::mpi::worker(cluster, jobs, &povray);
    }
    let code = match cluster.manager(&povray) {
        Ok(exec) => {
            let backend = Backend {
                deployment: exec.deployment(),
                executor: std::sync::Arc::new(exec),
            };
            main_on(args, backend)
        }
        Err(e) => {
            let _ = writeln!(std::io::stderr(), "pipov: error: MPI: {e}");
            1
        }
    };
    cluster.finish();
    code
}

/// The value of pipov's long option `name` (`--jobs N` or `--jobs=N`) among the arguments, for
/// a worker rank, which does not read the rest.
#[cfg(feature = "mpi")]
fn long_arg(args: &[OsString], name: &str) -> Option<String> {
    let args: Vec<&str> = args.iter().filter_map(|a| a.to_str()).collect();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if let Some(v) = a.strip_prefix(name).and_then(|v| v.strip_prefix('=')) {
            return Some(v.to_string());
        }
        if *a == name {
            return it.next().map(|v| v.to_string());
        }
        if *a == "--" {
            break;
        }
    }
    None
}

/// Write `text` to standard output. pipov ignores SIGPIPE (as every Rust program does), so a
/// closed pipe is an error here, which ends the program quietly ([`Error::BrokenPipe`]).
fn out(text: &str) -> Result<(), Error> {
    let mut o = std::io::stdout().lock();
    o.write_all(text.as_bytes())
        .and_then(|_| o.flush())
        .map_err(Error::stdout)
}

fn json_out<T: serde::Serialize>(value: &T) -> Result<(), Error> {
    let mut text = serde_json::to_string_pretty(value).expect("reports serialise");
    text.push('\n');
    out(&text)
}

/// One subcommand, as the data flow: options -> scene (the [`Job`]) -> plan -> run -> assemble
/// (`render::render`) -> verify -> report.
fn run(command: Command, backend: &Backend) -> Result<(), Error> {
    match command {
        Command::Render(a) => render(&a, backend),
        Command::Verify(v) => verify(&v, backend),
        Command::Analyze(a) => analyze(&a, backend),
        Command::Bound(b) => bound(&b, backend),
        Command::Bench(b) => bench(&b),
        Command::Simulate(s) => simulate(&s),
        Command::Options(o) => options(&o),
        Command::Compare(c) => compare(&c),
        Command::Plan(p) => plan(&p),
        Command::Task(t) => out(&(farm::task(&t.dir, t.id)? + "\n")),
        Command::Assemble(a) => assemble(&a),
        Command::Status(s) if s.ids => out(&(farm::ids_left(&s.dir)? + "\n")),
        Command::Status(s) => {
            let status = farm::status(&s.dir)?;
            out(&status.text)?;
            status.error.map_or(Ok(()), |e| Err(e.into()))
        }
    }
}

#[cfg(test)]
mod tests;
