//! `pipov bench --matrix`: the stability table. Each scene (a `.ini` or `.pov` file, rendered in
//! its own directory, as a user would there) is benched with the marking strategies, one round
//! by default; the table says, per scene and contender, whether its frames equal stock's and the
//! worst error, and the heat map colours it (docs/BENCH.md, "The stability matrix").

use std::path::{Path, PathBuf};

use super::bench_report::{MatrixCell, MatrixReport, MatrixRow, cell_text};
use super::chart;
use super::output::write_file;
use super::{BenchConfig, BenchError, BenchEvent, BenchReport, Contender, bench};
use crate::options::Environment;
use crate::render::job::Job;
use crate::scene::analysis::Overrides;

/// The files `pipov bench --matrix` writes in its output directory, beside a directory per scene.
pub const JSON_FILE: &str = "matrix.json";
pub const TABLE_FILE: &str = "matrix.md";
pub const SVG_FILE: &str = "matrix.svg";
pub const PNG_FILE: &str = "matrix.png";

/// Bench every scene of `scenes` (each with `args` after it) as `cfg` says, each into a
/// directory of its own under `cfg.out`, and write the table and the heat map there.
pub fn matrix(
    scenes: &[PathBuf],
    args: &[String],
    cfg: &BenchConfig,
    on_event: &mut dyn FnMut(BenchEvent),
) -> Result<MatrixReport, BenchError> {
    let cwd = std::env::current_dir().map_err(BenchError::Cwd)?;
    let out = cwd.join(&cfg.out);
    let mut rows = Vec::new();
    for (i, scene) in scenes.iter().enumerate() {
        let path = cwd.join(scene);
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let dir = path.parent().map(Path::to_path_buf).unwrap_or(cwd.clone());
        let mut scene_args = vec![
            path.file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .into(),
        ];
        scene_args.extend(args.iter().cloned());
        let env = Environment {
            cwd: dir,
            ..Environment::from_process().map_err(BenchError::Cwd)?
        };
        let job = Job::read_in(&scene_args, Overrides::default(), env).map_err(|e| {
            BenchError::Scene {
                scene: scene.clone(),
                why: e.to_string(),
            }
        })?;
        let scene_cfg = BenchConfig {
            out: out.join(&name),
            ..cfg.clone()
        };
        // Each step named with its scene; the matrix finishes once, at the end.
        let which = format!("{name} ({}/{})", i + 1, scenes.len());
        let mut events = |e: BenchEvent| match e {
            BenchEvent::Step { what } => on_event(BenchEvent::Step {
                what: format!("{which}: {what}"),
            }),
            BenchEvent::Finished => {}
            e => on_event(e),
        };
        // A scene that fails (stock fails on it) is a row that says so; an interrupt ends all.
        match bench(&job, &scene_cfg, &mut events) {
            Ok(report) => rows.push(row(&name, &report)),
            Err(e) if e.is_interrupted() => return Err(e),
            Err(e) => rows.push(MatrixRow {
                scene: name,
                dir: scene_cfg.out,
                error: Some(short(&e.to_string())),
                cells: Vec::new(),
            }),
        }
    }
    let report = MatrixReport {
        schema: "pipov-bench-matrix".into(),
        version: 1,
        contenders: cfg.contenders.iter().map(Contender::to_string).collect(),
        rows,
    };
    super::layout::make_dir(&out)?;
    let json = serde_json::to_vec_pretty(&report).expect("the matrix serialises");
    write_file(&out.join(JSON_FILE), &json)?;
    write_file(&out.join(TABLE_FILE), table(&report).as_bytes())?;
    let svg = chart::heatmap::svg(&report).map_err(BenchError::Chart)?;
    write_file(&out.join(SVG_FILE), svg.as_bytes())?;
    let png = chart::heatmap::png(&report).map_err(BenchError::Chart)?;
    write_file(&out.join(PNG_FILE), &png)?;
    on_event(BenchEvent::Finished);
    Ok(report)
}

/// An error in a line: its first, and the first that names an error after it (POV-Ray's parse
/// error at the end of the log a failed contender's error quotes).
fn short(e: &str) -> String {
    let mut lines = e.lines().map(str::trim);
    let first = lines.next().unwrap_or_default();
    match lines.find(|l| l.contains("Error")) {
        Some(l) => format!("{} {l}", first.split(';').next().unwrap_or(first)),
        None => first.to_string(),
    }
}

/// A scene's row from its bench.
fn row(scene: &str, r: &BenchReport) -> MatrixRow {
    MatrixRow {
        scene: scene.to_string(),
        dir: r.out_dir.clone(),
        error: None,
        cells: (r.contenders.iter())
            .map(|c| MatrixCell {
                contender: c.name.clone(),
                meant_exact: c.meant_exact,
                exact: c.exact,
                differing_share: c.error.differing_share,
                frames_differing: c.error.frames_differing,
                frames: c.error.frames,
                max_channel_diff: c.error.max_channel_diff,
                worst_psnr: c.error.worst_psnr,
                speedup: c.speedup,
                mode: c.mode.clone(),
            })
            .collect(),
    }
}

/// The table as Markdown: a row per scene, a column per contender.
pub fn table(r: &MatrixReport) -> String {
    let mut t = format!("| scene | {} |\n", r.contenders.join(" | "));
    t.push_str(&format!("|---|{}\n", "---|".repeat(r.contenders.len())));
    for row in &r.rows {
        let cells: Vec<String> = match &row.error {
            Some(e) => vec![format!("not benched: {e}"); r.contenders.len()],
            None => row.cells.iter().map(cell_text).collect(),
        };
        t.push_str(&format!("| `{}` | {} |\n", row.scene, cells.join(" | ")));
    }
    t
}

/// A made-up matrix, for the unit tests of the table and the heat map.
#[cfg(test)]
pub(super) fn made_up() -> MatrixReport {
    let cell = |contender: &str, share: f64| MatrixCell {
        contender: contender.into(),
        meant_exact: contender == "incremental:exact",
        exact: share == 0.0,
        differing_share: share,
        frames_differing: usize::from(share > 0.0) * 5,
        frames: 5,
        max_channel_diff: if share > 0.0 { 156 } else { 0 },
        worst_psnr: (share > 0.0).then_some(31.0),
        speedup: 1.2,
        mode: Some("incremental".into()),
    };
    let contenders = ["incremental:exact", "incremental:silhouette"];
    MatrixReport {
        schema: "pipov-bench-matrix".into(),
        version: 1,
        contenders: contenders.iter().map(|c| c.to_string()).collect(),
        rows: vec![
            MatrixRow {
                scene: "mirror-only".into(),
                dir: "m/mirror-only".into(),
                error: None,
                cells: vec![cell(contenders[0], 0.0), cell(contenders[1], 0.012)],
            },
            MatrixRow {
                scene: "direct-only".into(),
                dir: "m/direct-only".into(),
                error: None,
                cells: vec![cell(contenders[0], 0.0), cell(contenders[1], 0.0)],
            },
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_has_a_row_per_scene_and_says_exact_or_the_error() {
        let t = table(&made_up());
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), 4);
        assert_eq!(
            lines[0],
            "| scene | incremental:exact | incremental:silhouette |"
        );
        assert_eq!(
            lines[2],
            "| `mirror-only` | exact | 1.200% (5/5 frames, max 156) |"
        );
        assert_eq!(lines[3], "| `direct-only` | exact | exact |");
    }
}
