//! The command line. pipov's own options are long-only (`--jobs`); every other token (`+X`/`-X`
//! switches, `KEY=VALUE`, `.ini` and `.pov` files) is POV-Ray's and goes to POV-Ray unchanged, so
//! `-j` stays POV-Ray's jitter switch. clap types live here and nowhere else.

use std::ffi::OsString;
use std::path::PathBuf;
use std::time::Duration;

use clap::{Args, CommandFactory, Parser, Subcommand, ValueEnum};

use crate::error::Error;
use crate::render::{self, Mode, RenderConfig};
use crate::report::Reporter;
use crate::report::json::{self, ReportBuilder};
use crate::verify;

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
    Render(RenderArgs),
    /// Render with pipov and with stock povray, and compare every frame.
    Verify(VerifyArgs),
    /// Print the options pipov resolved from POV-Ray's arguments, as JSON.
    Options(OptionsArgs),
    /// Compare two images, or two directories of images (decoded pixels and chunks).
    Compare(CompareArgs),
    /// Show which statements depend on time, and how each frame would be rendered.
    Analyze(AnalyzeArgs),
}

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
    fn overrides(&self) -> crate::scene::analysis::Overrides {
        crate::scene::analysis::Overrides {
            dynamic: self.dynamic.clone(),
            constant: self.constant.clone(),
        }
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
    /// POV-Ray's arguments
    #[arg(hide = true)]
    povray_args: Vec<String>,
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

#[derive(Debug, Clone, Args)]
struct RenderArgs {
    /// POV-Ray processes at once [default: three per core; incremental passes four per core]
    #[arg(long)]
    jobs: Option<usize>,
    /// How to split the work
    #[arg(long, value_enum, default_value = "auto")]
    mode: ModeArg,
    /// The POV-Ray binary
    #[arg(long, default_value = "povray")]
    povray: PathBuf,
    /// Attempts per task when POV-Ray crashes, hangs or writes garbage
    #[arg(long, default_value_t = 3)]
    attempts: u32,
    /// Kill and retry a POV-Ray run that takes longer than this many seconds
    #[arg(long)]
    task_timeout: Option<f64>,
    /// Print nothing but errors and the scene's own #debug text and warnings
    #[arg(long)]
    quiet: bool,
    /// Write a JSON report of the run (schema: docs/report-schema.json)
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
    /// Halve the probed frame ranges at least this many times, whatever the cost model says
    /// (for tests of the probe hierarchy)
    #[arg(long, hide = true, default_value_t = 0)]
    probe_levels: usize,
    #[command(flatten)]
    overrides: OverrideArgs,
    /// POV-Ray's arguments
    #[arg(hide = true)]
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
struct OptionsArgs {
    /// POV-Ray's arguments
    #[arg(hide = true)]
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
        Some("compare") => return Cli::try_parse_from(&args).map(|c| c.command),
        Some("render" | "verify" | "options" | "analyze" | "help") => (rest[0].clone(), &rest[1..]),
        Some(first) if first.starts_with("--") || first == "-h" || first == "-V" => {
            return Cli::try_parse_from(&args).map(|c| c.command);
        }
        None => return Cli::try_parse_from(&args).map(|c| c.command),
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

impl RenderArgs {
    fn config(&self) -> Result<RenderConfig, Error> {
        if self.povray_args.is_empty() {
            return Err(Error::Usage(
                "no POV-Ray arguments: give a .ini or .pov file (see pipov --help)".into(),
            ));
        }
        if self.jobs == Some(0) {
            return Err(Error::Usage("--jobs must be at least 1".into()));
        }
        let task_timeout = match self.task_timeout {
            Some(s) if s.is_finite() && s > 0.0 => Some(Duration::from_secs_f64(s)),
            Some(s) => {
                return Err(Error::Usage(format!(
                    "--task-timeout must be positive, not {s}"
                )));
            }
            None => None,
        };
        Ok(RenderConfig {
            povray_args: self.povray_args.clone(),
            jobs: self.jobs,
            mode: match self.mode {
                ModeArg::Auto => Mode::Auto,
                ModeArg::Complete => Mode::Complete,
                ModeArg::Single => Mode::Single,
                ModeArg::Incremental => Mode::Incremental,
            },
            povray: self.povray.clone(),
            max_attempts: self.attempts.max(1),
            task_timeout,
            probe_levels: self.probe_levels,
            worker_cap: None,
        })
    }
}

/// Run the command line; returns the process exit code.
pub fn main_with_args(args: Vec<OsString>) -> i32 {
    let command = match parse(args) {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 1 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    match run(command) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("pipov: error: {e}");
            e.exit_code()
        }
    }
}

fn run(command: Command) -> Result<(), Error> {
    match command {
        Command::Render(a) => {
            let cfg = a.config()?;
            render_reported(&cfg, &a).map(|_| ())
        }
        Command::Verify(v) => {
            let cfg = v.render.config()?;
            let mut prepared = render::prepare(&cfg.povray_args)?;
            prepared.overrides = v.render.overrides.overrides();
            verify::check_outputs(&prepared)?;
            let pipov_seconds = if v.no_render {
                None
            } else {
                let quiet = v.render.quiet || v.json;
                Some(
                    render_reported(
                        &cfg,
                        &RenderArgs {
                            quiet,
                            ..v.render.clone()
                        },
                    )?
                    .seconds,
                )
            };
            let mut reporter = Reporter::new(v.render.quiet || v.json);
            let temp;
            let stock_dir = match &v.stock_dir {
                Some(d) => prepared.env.cwd.join(d),
                None => {
                    temp = tempfile::Builder::new().prefix("pipov-stock-").tempdir()?;
                    temp.path().to_path_buf()
                }
            };
            let stock_seconds =
                verify::render_stock(&prepared, &cfg.povray, &stock_dir, &mut |e| {
                    reporter.event(&e)
                })?;
            let frames = verify::compare_frames(&prepared, &stock_dir, v.tolerance);
            let report = verify::VerifyReport {
                reference: verify::reference_name(&prepared),
                stock_dir: stock_dir.clone(),
                tolerance: v.tolerance,
                pipov_seconds,
                stock_seconds,
                pass: frames.iter().all(|f| f.pass),
                frames,
            };
            if v.json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&report).expect("reports serialise")
                );
            } else {
                print!("{}", verify::format_table(&report));
            }
            let bad = report.frames.iter().filter(|f| !f.pass).count();
            if bad > 0 {
                return Err(Error::Mismatch {
                    bad,
                    total: report.frames.len(),
                });
            }
            Ok(())
        }
        Command::Compare(c) => {
            let frames = verify::compare_paths(&c.a, &c.b, c.tolerance)?;
            if frames.is_empty() {
                return Err(Error::Usage(format!("no images in {}", c.a.display())));
            }
            if c.json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&frames).expect("verdicts serialise")
                );
            } else {
                for f in &frames {
                    match (&f.comparison, &f.error) {
                        (Some(cmp), _) => println!(
                            "{}: {} differing pixels, max diff {}, chunks {}",
                            f.pipov.display(),
                            cmp.differing_pixels,
                            cmp.max_channel_diff,
                            if cmp.chunk_differences.is_empty() {
                                "same".to_string()
                            } else {
                                cmp.chunk_differences.join("; ")
                            }
                        ),
                        (None, e) => {
                            println!("{}: {}", f.pipov.display(), e.as_deref().unwrap_or(""))
                        }
                    }
                }
            }
            let bad = frames.iter().filter(|f| !f.pass).count();
            if bad > 0 {
                return Err(Error::Mismatch {
                    bad,
                    total: frames.len(),
                });
            }
            Ok(())
        }
        Command::Analyze(a) => {
            let mut prepared = render::prepare(&a.povray_args)?;
            prepared.overrides = a.overrides.overrides();
            let cfg = RenderConfig {
                povray_args: a.povray_args.clone(),
                jobs: None,
                mode: Mode::Incremental,
                povray: a.povray.clone(),
                max_attempts: 3,
                task_timeout: None,
                probe_levels: 0,
                worker_cap: None,
            };
            let report = crate::report::analysis::build(&prepared, &mut |analysis| {
                render::frame_views(&cfg, &prepared, analysis, &mut |_| {})
            })?;
            if a.json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&report).expect("analyses serialise")
                );
            } else {
                print!("{}", crate::report::analysis::format_table(&report));
            }
            Ok(())
        }
        Command::Options(o) => {
            let env = crate::options::Environment::from_process()?;
            let options = crate::options::resolve(&o.povray_args, &env)
                .map_err(|e| Error::Render(e.into()))?;
            println!(
                "{}",
                serde_json::to_string_pretty(&options).expect("options serialise")
            );
            Ok(())
        }
    }
}

/// Render with progress output and, when asked, the JSON report (written whatever the outcome).
fn render_reported(cfg: &RenderConfig, a: &RenderArgs) -> Result<render::RenderSummary, Error> {
    let mut reporter = Reporter::new(a.quiet);
    let mut report = ReportBuilder::new(&cfg.povray_args, None);
    let result = render::prepare(&cfg.povray_args).and_then(|mut prepared| {
        prepared.overrides = a.overrides.overrides();
        report.set_options(&prepared.options);
        render::render(cfg, &prepared, &mut |e| {
            reporter.event(&e);
            report.event(&e);
        })
    });
    match &result {
        Ok(summary) => reporter.summary(summary),
        Err(_) => reporter.abandon(),
    }
    if let Some(path) = &a.report {
        let (outcome, error) = match &result {
            Ok(_) => ("ok", None),
            Err(render::RenderError::Interrupted) => ("interrupted", None),
            Err(e) => ("failed", Some(e.to_string())),
        };
        json::write_report(report.finish(outcome, error), path)?;
    }
    Ok(result?)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cmd(args: &[&str]) -> Result<Command, clap::Error> {
        parse(args.iter().map(OsString::from).collect())
    }

    #[test]
    fn povray_switches_stay_povray_s() {
        let Ok(Command::Render(r)) = cmd(&[
            "pipov",
            "render",
            "scene.pov",
            "-j",
            "+W640",
            "--jobs",
            "6",
            "+A0.3",
            "--mode=complete",
            "Width=3",
        ]) else {
            panic!("render parses");
        };
        assert_eq!(r.jobs, Some(6));
        assert!(matches!(r.mode, ModeArg::Complete));
        assert_eq!(
            r.povray_args,
            ["scene.pov", "-j", "+W640", "+A0.3", "Width=3"]
        );
    }

    #[test]
    fn render_is_the_default_subcommand() {
        let Ok(Command::Render(r)) = cmd(&["pipov", "scene.ini", "+KFF5", "--quiet"]) else {
            panic!("render parses");
        };
        assert!(r.quiet);
        assert_eq!(r.povray_args, ["scene.ini", "+KFF5"]);
    }

    #[test]
    fn unknown_long_option_is_rejected_by_name() {
        let e = cmd(&["pipov", "render", "scene.ini", "--jbos", "4"]).unwrap_err();
        assert!(e.to_string().contains("--jbos"), "{e}");
    }

    #[test]
    fn verify_options() {
        let Ok(Command::Verify(v)) = cmd(&[
            "pipov",
            "verify",
            "a.ini",
            "--tolerance",
            "2",
            "--json",
            "--stock-dir",
            "s",
            "-A",
        ]) else {
            panic!("verify parses");
        };
        assert_eq!(v.tolerance, 2);
        assert!(v.json);
        assert_eq!(v.stock_dir, Some(PathBuf::from("s")));
        assert_eq!(v.render.povray_args, ["a.ini", "-A"]);
    }
}
