//! Each subcommand's work, as the data flow: options -> scene (the [`Job`]) -> plan -> run ->
//! assemble (`render::render`) -> verify -> report. [`run`](super::run) dispatches to them.

use super::*;

/// `pipov plan`: the plan and its first stage, or (`--next`) the next stage.
pub(super) fn plan(p: &PlanArgs) -> Result<(), Error> {
    let said = match (&p.next, &p.tasks) {
        (Some(dir), _) => {
            if !p.povray_args.is_empty() {
                return Err(Error::Usage(
                    "--next plans from the plan's own job: give no POV-Ray arguments".into(),
                ));
            }
            farm::next(dir, p.pipov.as_deref())?
        }
        (None, Some(dir)) => {
            if p.povray_args.is_empty() {
                return Err(Error::Usage(
                    "no POV-Ray arguments: give a .ini or .pov file (see pipov plan --help)".into(),
                ));
            }
            farm::plan(&farm::PlanRequest {
                dir: dir.clone(),
                count: p.count,
                pipov: p.pipov.clone(),
                mode: mode_of(p.mode),
                marks: marks_of(p.marks),
                overrides: p.overrides.overrides()?,
                povray: p.povray.clone(),
                attempts: p.attempts,
                args: p.povray_args.clone(),
            })?
        }
        (None, None) => unreachable!("clap requires --tasks or --next"),
    };
    out(&(said + "\n"))
}

/// `pipov assemble`: the frames written from the results, with progress and the report.
pub(super) fn assemble(a: &AssembleArgs) -> Result<(), Error> {
    farm::task_dir(&a.dir)?;
    let mut files = vec![json::ReportFile::create(&a.dir.join("report.json"))?];
    if let Some(r) = &a.report {
        files.push(json::ReportFile::create(r)?);
    }
    let mut reporter = Reporter::new(a.quiet);
    let mut builder = ReportBuilder::new(&[], None);
    let mut started = false;
    let result = farm::assemble(&a.dir, &mut |e| {
        reporter.event(&e);
        builder.event(&e);
        started = true;
    });
    match &result {
        Ok((job, summary)) => {
            builder.set_options(&job.options);
            reporter.summary(summary);
        }
        Err(_) if started => reporter.abandon(),
        Err(_) => {}
    }
    let result = result.map_err(Error::from);
    let (outcome, error) = match &result {
        Ok(_) => (Outcome::Ok, None),
        Err(e) if e.exit_code() == 2 => (Outcome::Interrupted, None),
        Err(e) => (Outcome::Failed, Some(e.to_string())),
    };
    let report = builder.finish(outcome, error).clone();
    for f in files {
        f.write(&report)?;
    }
    result.map(drop)
}

/// `pipov render`: the job, rendered and reported. The report's file comes first, so that a job
/// that cannot be read is in the report too.
pub(super) fn render(a: &RenderArgs, backend: &Backend) -> Result<(), Error> {
    let cfg = a.config(backend)?;
    let mut report = RunReport::create(a)?;
    let result = a
        .job()
        .and_then(|job| render_reported(&cfg, &job, a.quiet, &mut report.builder));
    report.close(&result)?;
    result.map(drop)
}

/// `pipov verify`: the job, rendered by pipov (unless `--no-render`) and by stock POV-Ray, and
/// every frame compared.
pub(super) fn verify(v: &VerifyArgs, backend: &Backend) -> Result<(), Error> {
    let cfg = v.render.config(backend)?;
    let job = v.render.job()?;
    verify::check_outputs(&job)?;
    let quiet = v.render.quiet || v.json;
    let pipov_seconds = if v.no_render {
        None
    } else {
        let mut report = RunReport::create(&v.render)?;
        let result = render_reported(&cfg, &job, quiet, &mut report.builder);
        report.close(&result)?;
        Some(result?.seconds)
    };
    let stock = verify::VerifyConfig {
        povray: cfg.povray.clone(),
        stock_dir: v.stock_dir.clone(),
        tolerance: v.tolerance,
    };
    let mut reporter = Reporter::new(quiet);
    let report = verify::against_stock(&job, &stock, pipov_seconds, &mut |e| reporter.event(&e))?;
    if v.json {
        json_out(&report)?;
    } else {
        out(&verify::format_table(&report))?;
    }
    all_pass(&report.frames)
}

/// `pipov analyze`: the job, the reach probe asked as `render` would ask it, and how `render`
/// would render each frame.
pub(super) fn analyze(a: &AnalyzeArgs, backend: &Backend) -> Result<(), Error> {
    let job = Job::read(&a.povray_args, a.overrides.overrides()?)?;
    let cfg = RenderConfig::new(mode_of(a.mode), a.povray.clone(), backend.clone());
    // As `render` would, before deciding anything per frame.
    let reach = render::ask_reach(
        &cfg,
        &job,
        &job.frames,
        default_jobs(cfg.mode),
        &mut TaskIds::default(),
        &mut |_| {},
    )?;
    let job = reach.cleared.unwrap_or(job);
    let mut report = analysis_report::build(&job, cfg.mode, &mut |analysis| {
        render::frame_views(&cfg, &job, analysis, &mut |_| {})
    })?;
    report.reach = reach.note;
    if a.json {
        json_out(&report)
    } else {
        out(&analysis_report::format_table(&report))
    }
}

/// `pipov bound`: the job, and the best incremental rendering could do for it.
pub(super) fn bound(b: &BoundArgs, backend: &Backend) -> Result<(), Error> {
    if b.povray_args.is_empty() {
        return Err(Error::Usage(
            "no POV-Ray arguments: give the animation's .ini or .pov file".into(),
        ));
    }
    let job = Job::read(&b.povray_args, b.overrides.overrides()?)?;
    let cfg = verify::bound::BoundConfig {
        povray: b.povray.clone(),
        step: b.step,
        jobs: b.jobs.unwrap_or(4 * run::cores()),
        executor: backend.executor.clone(),
    };
    let mut reporter = Reporter::new(b.quiet || b.json);
    let bound = verify::bound::measure(&job, &cfg, &mut |e| reporter.event(&e))?;
    if b.json {
        json_out(&bound)
    } else if b.quiet {
        out(&format!("{:.3}\n", bound.bound))
    } else {
        out(&verify::bound::format_bound(&bound))
    }
}

/// `pipov simulate`: the workflow is `sim::workflow`'s; this prints what it returns.
pub(super) fn simulate(s: &SimulateArgs) -> Result<(), Error> {
    let request = crate::sim::workflow::Request {
        report: s.report.clone(),
        wall: s.wall,
        ranks: s.ranks.clone(),
        jobs: s.jobs,
        speeds: s.speeds.clone(),
        cores: s.cores,
        background: s.background,
        network: s.network.network(),
        network_name: s.network.name(),
        costs: s.costs.clone(),
        paper: s.paper,
        out: s.out.clone(),
        json: s.json,
    };
    out(&crate::sim::workflow::run(&request)?)
}

/// `pipov bench`: the job, rendered by every contender, timed and compared.
pub(super) fn bench(b: &BenchArgs) -> Result<(), Error> {
    if b.povray_args.is_empty() {
        return Err(Error::Usage(
            "no POV-Ray arguments: give the scene's .ini or .pov file".into(),
        ));
    }
    if b.matrix {
        return bench_matrix(b);
    }
    let job = Job::read(&b.povray_args, Overrides::default())?;
    let cfg = bench::BenchConfig {
        povray: b.povray.clone(),
        out: b.out.clone(),
        contenders: b.contenders.clone().map_or_else(Contender::all, |l| l.0),
        rounds: b.rounds.unwrap_or(3),
        against: b.against.clone(),
    };
    let mut progress = bench::BenchProgress::new(b.quiet);
    let result = bench::bench(&job, &cfg, &mut |e| progress.event(&e));
    progress.finish();
    let report = result?;
    if !b.quiet {
        out(&bench::format_table(&report))?;
    }
    match report.exact_frames_differing() {
        (0, _) => Ok(()),
        (bad, total) => Err(Error::Mismatch { bad, total }),
    }
}

/// `pipov bench --matrix`: each scene argument benched with the marking strategies (or the
/// contenders named), the table on standard output.
pub(super) fn bench_matrix(b: &BenchArgs) -> Result<(), Error> {
    let is_scene =
        |a: &&String| !a.starts_with(['+', '-']) && (a.ends_with(".ini") || a.ends_with(".pov"));
    let scenes: Vec<PathBuf> = b
        .povray_args
        .iter()
        .filter(is_scene)
        .map(PathBuf::from)
        .collect();
    if scenes.is_empty() {
        return Err(Error::Usage(
            "--matrix: give the scenes' .ini or .pov files".into(),
        ));
    }
    let args: Vec<String> = (b.povray_args.iter())
        .filter(|a| !is_scene(a))
        .cloned()
        .collect();
    let strategies = || Marks::ALL.map(Contender::Incremental).to_vec();
    let cfg = bench::BenchConfig {
        povray: b.povray.clone(),
        out: b.out.clone(),
        contenders: b.contenders.clone().map_or_else(strategies, |l| l.0),
        rounds: b.rounds.unwrap_or(1),
        against: None,
    };
    let mut progress = bench::BenchProgress::new(b.quiet);
    let result = bench::matrix::matrix(&scenes, &args, &cfg, &mut |e| progress.event(&e));
    progress.finish();
    let report = result?;
    if !b.quiet {
        out(&bench::matrix::table(&report))?;
    }
    // The frames of the contenders meant to be exact, and those that differ.
    let exact = || {
        (report.rows.iter())
            .flat_map(|r| &r.cells)
            .filter(|c| c.meant_exact)
    };
    match exact().map(|c| c.frames_differing).sum() {
        0 => Ok(()),
        bad => Err(Error::Mismatch {
            bad,
            total: exact().map(|c| c.frames).sum(),
        }),
    }
}

/// `pipov options`: the options of the job, as JSON.
pub(super) fn options(o: &OptionsArgs) -> Result<(), Error> {
    let job = Job::read(&o.povray_args, Overrides::default())?;
    json_out(&job.options)
}

/// `pipov compare`: two images, or two directories of images.
pub(super) fn compare(c: &CompareArgs) -> Result<(), Error> {
    let frames = verify::compare_paths(&c.a, &c.b, c.tolerance)?;
    if frames.is_empty() {
        return Err(Error::Usage(format!("no images in {}", c.a.display())));
    }
    if c.json {
        json_out(&frames)?;
    } else {
        out(&verify::format_verdicts(&frames))?;
    }
    all_pass(&frames)
}

/// A mismatch error unless every frame passed.
pub(super) fn all_pass(frames: &[verify::FrameVerdict]) -> Result<(), Error> {
    match frames.iter().filter(|f| !f.pass).count() {
        0 => Ok(()),
        bad => Err(Error::Mismatch {
            bad,
            total: frames.len(),
        }),
    }
}

pub(super) fn mode_of(m: ModeArg) -> Mode {
    match m {
        ModeArg::Auto => Mode::Auto,
        ModeArg::Complete => Mode::Complete,
        ModeArg::Single => Mode::Single,
        ModeArg::Incremental => Mode::Incremental,
    }
}

/// The JSON report of a run (`--report`): its file is created before anything is read or
/// rendered (a long run must not end in "cannot write"), and written whatever the outcome.
struct RunReport {
    file: Option<json::ReportFile>,
    builder: ReportBuilder,
}

impl RunReport {
    fn create(a: &RenderArgs) -> Result<RunReport, Error> {
        let file = a
            .report
            .as_deref()
            .map(json::ReportFile::create)
            .transpose()?;
        Ok(RunReport {
            file,
            builder: ReportBuilder::new(&a.povray_args, None),
        })
    }

    /// Write the report (if one was asked for), closed with the run's outcome.
    fn close<T>(mut self, result: &Result<T, Error>) -> Result<(), Error> {
        let Some(file) = self.file else {
            return Ok(());
        };
        let (outcome, error) = match result {
            Ok(_) => (Outcome::Ok, None),
            Err(e) if e.exit_code() == 2 => (Outcome::Interrupted, None),
            Err(e) => (Outcome::Failed, Some(e.to_string())),
        };
        file.write(self.builder.finish(outcome, error))?;
        Ok(())
    }
}

/// Render `job` with progress output, feeding `report`. Where the frames go is checked before
/// anything is rendered.
pub(super) fn render_reported(
    cfg: &RenderConfig,
    job: &Job,
    quiet: bool,
    report: &mut ReportBuilder,
) -> Result<RenderSummary, Error> {
    let mut reporter = Reporter::new(quiet);
    report.set_options(&job.options);
    let result = (|| -> Result<RenderSummary, Error> {
        render::check_destination(job)?;
        reporter.start(job.frame_keys().len(), job.window_pixels());
        Ok(render::render(cfg, job, &mut |e| {
            reporter.event(&e);
            report.event(&e);
        })?)
    })();
    match &result {
        Ok(summary) => reporter.summary(summary),
        Err(_) => reporter.abandon(),
    }
    result
}
