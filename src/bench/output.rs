//! `bench.json` and `bench.csv` as bytes (pure), and writing a file whole: under a temporary
//! name in its directory, then renamed, so a reader never sees half of one.

use std::io::Write;
use std::path::Path;

use super::BenchError;
use super::bench_report::BenchReport;
use super::contender::Contender;
use super::measure::RunTimes;

/// The human summary: one line per contender.
pub fn format_table(r: &BenchReport) -> String {
    // Twins' names (`incremental:silhouette@against`) are longer than the usual column.
    let w = (r.contenders.iter())
        .map(|c| c.name.len())
        .fold(20, usize::max);
    let mut s = format!(
        "{} round(s) on {} cores; median wall and CPU time; speed-up over {}; every frame \
         against stock +WT1\n",
        r.rounds, r.cores, r.baseline
    );
    s.push_str(&format!(
        "{:<w$} {:>9} {:>9} {:>8} {:>12} {:>9} {:>9} {:>8}  {}\n",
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
            "{:<w$} {:>9.2} {:>9.2} {:>7.2}x {:>12} {:>9} {:>9} {:>8.5}  {}\n",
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
    if let Some(a) = &r.against {
        s.push_str(&format!("@against: {}\n", a.binary.display()));
        for t in &a.ratios {
            s.push_str(&format!(
                "{}: {:.3}x the time of {} (CPU {:.3}x)\n",
                t.contender, t.wall_ratio, t.twin, t.cpu_ratio
            ));
        }
    }
    s
}

pub fn json(report: &BenchReport) -> Vec<u8> {
    let mut text = serde_json::to_vec_pretty(report).expect("bench reports serialise");
    text.push(b'\n');
    text
}

/// The CSV header: one row per contender and frame; the contender's own figures repeat on each
/// of its rows.
pub const CSV_HEADER: &str = "contender,meant_exact,exact,wall_seconds,cpu_seconds,speedup,\
frame,pixels,differing_pixels,differing_share,max_channel_diff,mean_abs_error,psnr,ssim,frame_seconds";

pub fn csv(report: &BenchReport) -> Vec<u8> {
    let mut s = String::from(CSV_HEADER);
    s.push('\n');
    for c in &report.contenders {
        for f in &c.frames {
            let e = &f.error;
            s.push_str(&format!(
                "{},{},{},{:.3},{:.3},{:.4},{},{},{},{:.6e},{},{:.6},{},{:.6},{}\n",
                c.name,
                c.meant_exact,
                c.exact,
                c.wall_seconds,
                c.cpu_seconds,
                c.speedup,
                e.frame.map_or(String::new(), |n| n.to_string()),
                e.pixels,
                e.differing_pixels,
                e.differing_share,
                e.max_channel_diff,
                e.mean_abs_error,
                e.psnr.map_or("inf".to_string(), |p| format!("{p:.3}")),
                e.ssim,
                f.seconds.map_or(String::new(), |t| format!("{t:.3}")),
            ));
        }
    }
    s.into_bytes()
}

/// One line of `runs.jsonl`: a run's times as soon as it ended (round 0: the reference's own
/// run).
pub fn run_line(round: usize, contender: &Contender, times: &RunTimes) -> String {
    let line = serde_json::json!({
        "round": round,
        "contender": contender.to_string(),
        "wall_seconds": times.wall_seconds,
        "cpu_seconds": times.cpu_seconds,
    });
    format!("{line}\n")
}

/// Append a run's line to `path`, synced, so that it survives a bench that fails later.
pub fn append_run(
    path: &Path,
    round: usize,
    contender: &Contender,
    times: &RunTimes,
) -> Result<(), BenchError> {
    let err = |source| BenchError::Write {
        path: path.to_path_buf(),
        source,
    };
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(err)?;
    f.write_all(run_line(round, contender, times).as_bytes())
        .and_then(|_| f.sync_data())
        .map_err(err)
}

/// Write `bytes` to `path` whole.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), BenchError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let err = |source| BenchError::Write {
        path: path.to_path_buf(),
        source,
    };
    use std::os::unix::fs::PermissionsExt;
    let mut tmp = tempfile::Builder::new()
        .prefix(".bench-")
        .permissions(std::fs::Permissions::from_mode(0o644))
        .tempfile_in(dir)
        .map_err(err)?;
    tmp.write_all(bytes).map_err(err)?;
    tmp.persist(path).map_err(|e| err(e.error))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::bench_report::sample;

    #[test]
    fn the_json_validates_against_its_schema() {
        let schema: serde_json::Value =
            serde_json::from_str(include_str!("../../docs/bench-schema.json")).unwrap();
        let v = jsonschema::validator_for(&schema).unwrap();
        let doc: serde_json::Value = serde_json::from_slice(&json(&sample::report())).unwrap();
        let errors: Vec<String> = v
            .iter_errors(&doc)
            .map(|e| format!("{e} at {}", e.instance_path))
            .collect();
        assert!(errors.is_empty(), "{errors:#?}");
        // An approximate contender's PSNR is a number; an exact one's is null (infinite).
        assert_eq!(doc["contenders"][3]["frames"][0]["psnr"], 40.0);
        assert!(doc["contenders"][1]["frames"][0]["psnr"].is_null());
    }

    #[test]
    fn with_against_the_json_and_the_table_have_each_ratio() {
        let r = sample::against();
        let doc: serde_json::Value = serde_json::from_slice(&json(&r)).unwrap();
        let schema: serde_json::Value =
            serde_json::from_str(include_str!("../../docs/bench-schema.json")).unwrap();
        let v = jsonschema::validator_for(&schema).unwrap();
        assert!(
            v.is_valid(&doc),
            "{:#?}",
            v.iter_errors(&doc).collect::<Vec<_>>()
        );
        assert_eq!(doc["against"]["binary"], "/old/pipov");
        assert_eq!(doc["against"]["ratios"][0]["twin"], "complete@against");
        assert!(
            (serde_json::to_value(sample::report()).unwrap())
                .get("against")
                .is_none(),
            "no field without --against"
        );
        let table = format_table(&r);
        let lines: Vec<&str> = table.lines().collect();
        assert_eq!(lines[lines.len() - 2], "@against: /old/pipov");
        assert_eq!(
            lines[lines.len() - 1],
            "complete: 0.800x the time of complete@against (CPU 2.000x)"
        );
        assert!(lines[4].starts_with("complete@against "), "{table}");
    }

    #[test]
    fn one_csv_row_per_contender_and_frame() {
        let text = String::from_utf8(csv(&sample::report())).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], CSV_HEADER);
        assert_eq!(lines.len(), 1 + 5 * 4);
        let columns = CSV_HEADER.split(',').count();
        assert!(lines.iter().all(|l| l.split(',').count() == columns));
        assert!(lines[1].starts_with("stock,false,false,10.000,15.000,1.0000,1,10000,1,"));
        assert!(lines[5].contains(",inf,1.000000,"), "{}", lines[5]);
    }

    #[test]
    fn a_run_line_is_one_json_object() {
        let t = RunTimes {
            wall_seconds: 1.5,
            cpu_seconds: 0.5,
            frame_seconds: Vec::new(),
        };
        let line = run_line(2, &Contender::Xargs, &t);
        assert!(line.ends_with('\n') && line.lines().count() == 1);
        let v: serde_json::Value = serde_json::from_str(&line).unwrap();
        assert_eq!(v["round"], 2);
        assert_eq!(v["contender"], "xargs");
        assert_eq!(v["wall_seconds"], 1.5);
    }
}
