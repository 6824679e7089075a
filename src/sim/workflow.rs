//! `pipov simulate`'s workflow, the one part of `sim` that touches files: it reads the costs and
//! a run report, runs the model, and writes `--paper`'s table (markdown), charts and JSON. `cli`
//! parses the command line into a [`Request`] and prints what [`run`] returns.

use std::path::{Path, PathBuf};

use crate::report::json;

/// What `pipov simulate` is asked, its command line parsed (see `pipov simulate --help`).
#[derive(Debug, Clone)]
pub struct Request {
    pub report: Option<PathBuf>,
    pub wall: Option<f64>,
    pub ranks: Vec<usize>,
    pub jobs: usize,
    pub speeds: Vec<f64>,
    pub cores: Option<f64>,
    pub background: f64,
    /// The network the costs are taken at.
    pub network: crate::sim::Network,
    /// Its name in `--paper`'s file names: `loopback`, `1g` or `10g`.
    pub network_name: &'static str,
    pub costs: Option<PathBuf>,
    pub paper: bool,
    pub out: Option<PathBuf>,
    pub json: bool,
}

/// `pipov simulate`: the costs, then a report's tasks on more ranks, or the paper's scenes. The
/// text to print on the standard output.
pub fn run(s: &Request) -> Result<String, SimulateError> {
    use crate::sim::{self, Cluster, Costs, RankSpec};
    let fail =
        |path: &Path, e: &dyn std::fmt::Display| SimulateError(format!("{}: {e}", path.display()));
    let mut costs = match &s.costs {
        Some(path) => std::fs::read(path)
            .map_err(|e| fail(path, &e))
            .and_then(|b| serde_json::from_slice::<Costs>(&b).map_err(|e| fail(path, &e)))?,
        None => sim::model_input::MEASURED_HERE,
    };
    costs.network = s.network;
    if s.paper {
        let out_dir = s.out.as_deref().expect("clap requires --out with --paper");
        return simulate_paper(&costs, s.network_name, out_dir);
    }
    let path = s
        .report
        .as_deref()
        .expect("clap requires --report without --paper");
    let report: json::RunReport = std::fs::read(path)
        .map_err(|e| fail(path, &e))
        .and_then(|b| serde_json::from_slice(&b).map_err(|e| fail(path, &e)))?;
    // The reference ran one POV-Ray per core or fewer, beside the other users' processes.
    let rate = s
        .cores
        .map_or(1.0, |c| (c / (s.jobs as f64 + s.background)).min(1.0));
    let (work, measured) = sim::fit::workload(&report, &costs, rate);
    let outside = s.wall.unwrap_or(measured.wall) - measured.pools.iter().map(|p| p.1).sum::<f64>();
    costs.launch = outside.max(0.0);
    costs.finish = 0.0;
    let cluster = |ranks: usize| Cluster {
        ranks: (0..ranks)
            .map(|k| RankSpec {
                slots: s.jobs,
                speed: s.speeds.get(k).copied().unwrap_or(1.0),
                host: if s.cores.is_some() { 0 } else { k },
            })
            .collect(),
        host_cores: match s.cores {
            Some(c) => vec![c],
            None => vec![s.jobs as f64; ranks],
        },
        host_background: vec![s.background],
    };
    let reference = s.wall.unwrap_or(measured.wall);
    let points: Vec<(usize, sim::Point)> = (s.ranks.iter())
        .map(|&r| (r, sim::point(&work, &cluster(r), &costs, reference)))
        .collect();
    if s.json {
        #[derive(serde::Serialize)]
        struct Out<'a> {
            report: &'a Path,
            measured: &'a sim::fit::Measured,
            costs: &'a Costs,
            predictions: Vec<serde_json::Value>,
        }
        let predictions = (points.iter())
            .map(|(r, p)| serde_json::json!({"ranks": r, "point": p}))
            .collect();
        let mut text = serde_json::to_string_pretty(&Out {
            report: path,
            measured: &measured,
            costs: &costs,
            predictions,
        })
        .expect("reports serialise");
        text.push('\n');
        return Ok(text);
    }
    let mut text = format!(
        "{} tasks in {} phase(s), {:.1} CPU s; reference {:.2} s ({:.2} s outside its pools)\n\
         ranks  workers   wall s  speed-up  efficiency  tail s  manager  link\n",
        measured.tasks,
        work.phases.len(),
        work.work(),
        reference,
        costs.launch
    );
    for (r, p) in &points {
        text.push_str(&format!(
            "{r:>5}  {:>7}  {:>7.2}  {:>8.2}  {:>10.2}  {:>6.2}  {:>6.1}%  {:>3.1}%\n",
            p.workers,
            p.wall,
            p.speedup,
            p.efficiency,
            p.tail,
            100.0 * p.manager_load,
            100.0 * p.link_load
        ));
    }
    Ok(text)
}

/// `pipov simulate --paper`: Table 1 beside the model's predictions, and the sweep's charts.
fn simulate_paper(
    costs: &crate::sim::Costs,
    name: &str,
    dir: &Path,
) -> Result<String, SimulateError> {
    use crate::sim::{Network, chart, paper};
    let fail =
        |path: &Path, e: &dyn std::fmt::Display| SimulateError(format!("{}: {e}", path.display()));
    std::fs::create_dir_all(dir).map_err(|e| fail(dir, &e))?;
    let table = paper::table(costs, name);
    // The sweep: each scene's longest animation (and one frame of it), every mode, both
    // networks.
    let mut curves = Vec::new();
    let mut sweeps = Vec::new();
    for (i, row) in paper::TABLE1
        .iter()
        .enumerate()
        .filter(|(_, r)| r.frames == 250)
    {
        for (m, mode) in paper::Mode::ALL.into_iter().enumerate() {
            for (net, dashed) in [(Network::GIGABIT, false), (Network::TEN_GIGABIT, true)] {
                let c = crate::sim::Costs {
                    network: net,
                    ..*costs
                };
                let points = paper::sweep(row, mode, &c);
                let label = match mode {
                    paper::Mode::Single => format!("{} single image", row.scene),
                    _ => format!("{} {} {}", row.scene, row.frames, mode.name()),
                };
                curves.push(chart::Curve {
                    label: label.clone(),
                    points: points
                        .iter()
                        .map(|p| (p.workers as f64, p.speedup, p.efficiency))
                        .collect(),
                    dashed,
                    colour: (i / 3) * 3 + m,
                });
                sweeps.push(serde_json::json!({
                    "scene": row.scene, "frames": row.frames, "mode": mode,
                    "network": if dashed { "10g" } else { "1g" }, "points": points,
                }));
            }
        }
    }
    let measured = (table.iter())
        .filter(|p| p.frames == 250 && p.speeds == "index")
        .filter_map(|p| {
            let (_, s, e) = p.paper?;
            let i = paper::TABLE1.iter().position(|r| r.scene == p.scene)?;
            let m = paper::Mode::ALL.iter().position(|&m| m == p.mode)?;
            Some(((i / 3) * 3 + m, p.point.workers as f64, s, e))
        })
        .collect();
    let figure = chart::Figure {
        title: "pipov's scale model: the paper's scenes, 1 Gbit/s (solid) and 10 Gbit/s (dashed), every worker at speed 1".into(),
        curves,
        measured,
        measured_label: "paper, Table 1 (speed index)".into(),
    };
    let write = |file: &str, bytes: &[u8]| {
        let path = dir.join(file);
        std::fs::write(&path, bytes).map_err(|e| fail(&path, &e))
    };
    write(
        "scale.svg",
        chart::svg(&figure).map_err(SimulateError)?.as_bytes(),
    )?;
    write("scale.png", &chart::png(&figure).map_err(SimulateError)?)?;
    let doc = serde_json::json!({ "costs": costs, "table": table, "sweeps": sweeps });
    write(
        "scale.json",
        serde_json::to_string_pretty(&doc)
            .expect("serialises")
            .as_bytes(),
    )?;
    let md = paper_table(&table);
    write(&format!("scale-{name}.md"), md.as_bytes())?;
    Ok(md)
}

/// Table 1 beside the model, as markdown.
fn paper_table(table: &[crate::sim::paper::Prediction]) -> String {
    let mut md = String::from(
        "| scene | frames | mode | workers | paper s | paper speed-up | paper eff. | model s | model speed-up | model eff. | uniform speed-up | uniform eff. | tail s |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for pair in table.chunks(2) {
        let [idx, uni] = pair else { continue };
        let paper = idx.paper.map_or("| - | - | - ".to_string(), |(t, s, e)| {
            format!("| {t:.0} | {s:.2} | {e:.2} ")
        });
        md.push_str(&format!(
            "| {} | {} | {} | {} {}| {:.0} | {:.2} | {:.2} | {:.2} | {:.2} | {:.1} |\n",
            idx.scene,
            idx.frames,
            idx.mode.name(),
            idx.point.workers,
            paper,
            idx.point.wall,
            idx.point.speedup,
            idx.point.efficiency,
            uni.point.speedup,
            uni.point.efficiency,
            idx.point.tail
        ));
    }
    md
}

/// `pipov simulate`: a file it could not read or write (the message names it), or a chart it
/// could not draw.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct SimulateError(pub String);
