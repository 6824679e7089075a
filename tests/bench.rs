//! `pipov bench` on a tiny animation with the real POV-Ray: its `bench.json` validates against
//! docs/bench-schema.json, the exact contenders give 0 differing pixels, `bench.csv` has a row per
//! contender and frame, and the charts are there with every contender's label; `--against` this
//! very binary gives each pipov contender an exact twin and the ratio of their times; an unknown
//! contender, or an `--against` that is no program, is refused by name; an interrupt stops the
//! running contender and ends with status 2.

mod common;

use std::path::Path;

use common::*;

/// 3 frames of orbit at 64x48 (antialiasing on): a few seconds per contender.
const SCENE: [&str; 4] = ["orbit.ini", "+W64", "+H48", "+KFF3"];

fn bench(dir: &Path, contenders: &str) -> std::process::Output {
    let mut args: Vec<&str> = vec!["bench"];
    args.extend(SCENE);
    args.extend(["--out", "out", "--rounds", "1", "--contenders", contenders]);
    pipov(dir, &args)
}

fn valid_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(repo().join("docs/bench-schema.json")).unwrap();
    let schema: serde_json::Value = serde_json::from_str(&text).unwrap();
    let v = jsonschema::validator_for(&schema).unwrap();
    let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    let errors: Vec<String> = v
        .iter_errors(&doc)
        .map(|e| format!("{e} at {}", e.instance_path))
        .collect();
    assert!(errors.is_empty(), "{errors:#?}");
    doc
}

fn names(doc: &serde_json::Value) -> Vec<&str> {
    doc["contenders"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect()
}

/// The CSV's rows (header left out) as (contender, frame).
fn csv_rows(path: &Path) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let frame = header.iter().position(|h| *h == "frame").unwrap();
    lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.len(), header.len(), "{l}");
            (cells[0].to_string(), cells[frame].to_string())
        })
        .collect()
}

/// `runs.jsonl`'s (round, contender) pairs, in the order the runs ended.
fn runs(out: &Path) -> Vec<(u64, String)> {
    std::fs::read_to_string(out.join("runs.jsonl"))
        .unwrap()
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            assert!(v["wall_seconds"].as_f64().unwrap() > 0.0, "{l}");
            (
                v["round"].as_u64().unwrap(),
                v["contender"].as_str().unwrap().to_string(),
            )
        })
        .collect()
}

fn assert_charts(out: &Path, labels: &[&str]) {
    let png = image::open(out.join("speed-accuracy.png")).unwrap();
    assert_eq!((png.width(), png.height()), (1400, 1050));
    let svg = std::fs::read_to_string(out.join("speed-accuracy.svg")).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..60.min(svg.len())]);
    for label in labels {
        assert!(svg.contains(label), "no label {label} in the SVG");
    }
    assert!(svg.contains("exact (0 differing pixels)"));
}

#[test]
fn exact_contenders_give_no_differing_pixel() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let r = bench(d, "stock-wt1,complete,incremental:exact");
    assert!(r.status.success(), "{}", stderr(&r));
    let out = d.join("out");
    let doc = valid_json(&out.join("bench.json"));
    assert_eq!(names(&doc), ["stock-wt1", "complete", "incremental:exact"]);
    assert_eq!(doc["baseline"], "stock-wt1");
    assert_eq!(doc["frames"], serde_json::json!([1, 2, 3]));
    assert_eq!(doc["pass"], true);
    for c in doc["contenders"].as_array().unwrap() {
        assert_eq!(c["error"]["differing_pixels"], 0, "{}", c["name"]);
        assert_eq!(c["exact"], true);
        for f in c["frames"].as_array().unwrap() {
            assert_eq!(f["differing_pixels"], 0);
            assert_eq!(f["psnr"], serde_json::Value::Null);
            assert_eq!(f["ssim"], 1.0);
        }
    }
    let inc = &doc["contenders"][2];
    assert_eq!(inc["meant_exact"], true);
    assert_eq!(inc["mode"], "Incremental");
    assert!(inc["incremental"]["marked_share"].as_f64().unwrap() > 0.0);
    assert!(inc["frames"][0]["seconds"].as_f64().is_some());
    // stock-wt1 is the reference: its first (here only) round rendered it.
    assert!(out.join("reference/orbit1.png").is_file());
    let rows = csv_rows(&out.join("bench.csv"));
    assert_eq!(rows.len(), 3 * 3);
    assert_eq!(rows[0], ("stock-wt1".to_string(), "1".to_string()));
    assert_eq!(rows[8], ("incremental:exact".to_string(), "3".to_string()));
    assert_charts(&out, &["stock-wt1", "complete", "incremental:exact"]);
    let round = |name: &str| (1, name.to_string());
    assert_eq!(
        runs(&out),
        [
            round("stock-wt1"),
            round("complete"),
            round("incremental:exact")
        ]
    );
    // The table on standard output names every contender.
    let table = String::from_utf8_lossy(&r.stdout);
    assert!(
        table.contains("incremental:exact") && table.contains("Pareto front"),
        "{table}"
    );
}

#[test]
fn stock_and_the_frame_parallel_peer_against_a_reference_of_its_own() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    // What is already in a contender's directory stays, but for its frames.
    std::fs::create_dir_all(d.join("out/xargs")).unwrap();
    std::fs::write(d.join("out/xargs/notes.txt"), "mine").unwrap();
    let r = bench(d, "stock,xargs");
    assert!(r.status.success(), "{}", stderr(&r));
    let out = d.join("out");
    let doc = valid_json(&out.join("bench.json"));
    assert_eq!(names(&doc), ["stock", "xargs"]);
    assert_eq!(doc["baseline"], "stock");
    assert_eq!(doc["contenders"][0]["speedup"], 1.0);
    // stock-wt1 is no contender, so the reference had a run of its own.
    assert!(doc["reference"]["wall_seconds"].as_f64().unwrap() > 0.0);
    assert!(out.join("reference/orbit3.png").is_file());
    let xargs = &doc["contenders"][1];
    assert_eq!(xargs["meant_exact"], false);
    assert_eq!(xargs["report"], serde_json::Value::Null);
    // One POV-Ray process per frame, each timed.
    for f in xargs["frames"].as_array().unwrap() {
        assert!(f["seconds"].as_f64().unwrap() > 0.0, "{f}");
    }
    // Stock's measured error is there (orbit is deterministic: 0).
    assert!(doc["contenders"][0]["error"]["differing_pixels"].is_u64());
    assert_eq!(csv_rows(&out.join("bench.csv")).len(), 2 * 3);
    assert_eq!(
        std::fs::read_to_string(out.join("xargs/notes.txt")).unwrap(),
        "mine"
    );
    assert_charts(&out, &["stock", "xargs"]);
    assert_eq!(
        runs(&out),
        [
            (0, "stock-wt1".into()),
            (1, "stock".into()),
            (1, "xargs".into())
        ]
    );
    // Progress goes to standard error, a line per step off a terminal.
    assert!(stderr(&r).contains("round 1/1: xargs"), "{}", stderr(&r));
}

#[test]
fn against_this_very_binary_each_pipov_contender_has_an_exact_twin() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let mut args: Vec<&str> = vec!["bench"];
    args.extend(SCENE);
    args.extend(["--out", "out", "--rounds", "2", "--contenders"]);
    args.extend([
        "stock-wt1,complete",
        "--against",
        env!("CARGO_BIN_EXE_pipov"),
    ]);
    let r = pipov(d, &args);
    assert!(r.status.success(), "{}", stderr(&r));
    let out = d.join("out");
    let doc = valid_json(&out.join("bench.json"));
    assert_eq!(names(&doc), ["stock-wt1", "complete", "complete@against"]);
    assert_eq!(doc["pass"], true);
    let twin = &doc["contenders"][2];
    assert_eq!(twin["meant_exact"], true);
    assert_eq!(twin["exact"], true);
    assert_eq!(doc["contenders"][1]["exact"], true);
    assert_eq!(twin["mode"], "Complete");
    assert!(out.join("complete-against/orbit3.png").is_file());
    assert!(out.join("reports/complete-against.json").is_file());
    let ratio = &doc["against"]["ratios"][0];
    assert_eq!(
        (&ratio["contender"], &ratio["twin"]),
        (&"complete".into(), &"complete@against".into())
    );
    assert!(ratio["wall_ratio"].as_f64().unwrap() > 0.0, "{ratio}");
    assert_eq!(doc["against"]["ratios"].as_array().unwrap().len(), 1);
    // The second round runs the other binary first; stock keeps its place.
    let round = |n: u64, name: &str| (n, name.to_string());
    assert_eq!(
        runs(&out),
        [
            round(1, "stock-wt1"),
            round(1, "complete"),
            round(1, "complete@against"),
            round(2, "stock-wt1"),
            round(2, "complete@against"),
            round(2, "complete"),
        ]
    );
    assert_eq!(csv_rows(&out.join("bench.csv")).len(), 3 * 3);
    assert_charts(&out, &["complete@against"]);
    let table = String::from_utf8_lossy(&r.stdout);
    assert!(
        table.contains("complete: ") && table.contains("x the time of complete@against"),
        "{table}"
    );
}

#[test]
fn an_against_that_is_no_program_is_refused_by_name() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    for (path, why) in [
        ("./orbit.ini", "not executable"),
        ("old/pipov", "no such file"),
    ] {
        let r = pipov(
            d,
            &["bench", "orbit.ini", "--out", "out", "--against", path],
        );
        assert_eq!(r.status.code(), Some(1));
        let e = stderr(&r);
        assert!(e.contains(&format!("--against {path}: {why}")), "{e}");
        assert!(!d.join("out").exists(), "nothing was rendered");
    }
}

#[test]
fn an_unknown_contender_is_refused_by_name() {
    let dir = copy_scene("scenes/test/orbit");
    let r = bench(dir.path(), "stock,incremental:fast");
    assert_eq!(r.status.code(), Some(1));
    let e = stderr(&r);
    assert!(e.contains("unknown contender 'incremental:fast'"), "{e}");
    assert!(
        e.contains("stock-wt1") && e.contains("incremental:exact"),
        "{e}"
    );
    assert!(!dir.path().join("out").exists(), "nothing was rendered");
}

/// Processes whose command line names `dir` (the bench's POV-Ray children write there).
fn processes_naming(dir: &Path) -> Vec<String> {
    let needle = dir.to_string_lossy().into_owned();
    let mut found = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        if let Ok(cmd) = std::fs::read(e.path().join("cmdline")) {
            let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
            if cmd.contains(&needle) {
                found.push(cmd);
            }
        }
    }
    found
}

#[test]
fn an_interrupt_stops_the_contender_and_ends_with_status_2() {
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let child = std::process::Command::new(pipov_bin())
        .args([
            "bench",
            "orbit.ini",
            "+W320",
            "+H240",
            "+KFF6",
            "--out",
            "out",
        ])
        .args(["--rounds", "1", "--contenders", "complete"])
        .current_dir(d)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The reference run (stock +WT1, six frames) is under way.
    let until = std::time::Instant::now() + std::time::Duration::from_secs(20);
    while !d.join("out/reference").exists() && std::time::Instant::now() < until {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    std::thread::sleep(std::time::Duration::from_millis(800));
    // SAFETY: a signal to our own child.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    let r = child.wait_with_output().unwrap();
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("interrupted during the run of "),
        "{}",
        stderr(&r)
    );
    assert!(!d.join("out/bench.json").exists());
    assert_eq!(processes_naming(d), Vec::<String>::new());
}

#[test]
fn a_failing_contender_is_named_with_what_it_printed() {
    use std::os::unix::fs::PermissionsExt;
    let dir = copy_scene("scenes/test/orbit");
    let d = dir.path();
    let fake = d.join("fake-povray");
    std::fs::write(
        &fake,
        "#!/bin/sh\necho \"File 'orbit.pov' line 3: Parse Error: made up\" >&2\nexit 1\n",
    )
    .unwrap();
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let fake = fake.to_string_lossy().into_owned();
    let r = pipov(
        d,
        &[
            "bench",
            "orbit.ini",
            "+KFF2",
            "--out",
            "out",
            "--povray",
            &fake,
            "--contenders",
            "stock",
        ],
    );
    assert_eq!(r.status.code(), Some(1));
    let e = stderr(&r);
    assert!(e.contains("stock-wt1 failed"), "{e}");
    assert!(e.contains("Parse Error: made up"), "{e}");
    assert!(d.join("out/logs/stock-wt1.stderr").is_file());
    assert!(!d.join("out/bench.json").exists());
}

/// `--matrix` over two matrix scenes: a row each, exact where the strategy's argument holds,
/// the miss of `silhouette` in the mirror shown, the table and the heat map written; the exit
/// status is 0 since every contender meant to be exact is.
#[test]
fn the_matrix_has_a_row_per_scene_and_shows_each_strategys_misses() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for scene in ["mirror-only", "direct-only"] {
        let copy = copy_scene(&format!("scenes/matrix/{scene}"));
        std::fs::rename(copy.path(), d.join(scene)).unwrap();
    }
    let o = pipov(
        d,
        &[
            "bench",
            "--matrix",
            "mirror-only/mirror-only.ini",
            "direct-only/direct-only.ini",
            "--out",
            "m",
            "--contenders",
            "incremental:exact,incremental:silhouette",
            "--quiet",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("m/matrix.json")).unwrap()).unwrap();
    let exact = |row: usize, col: usize| m["rows"][row]["cells"][col]["exact"].as_bool();
    assert_eq!(m["rows"][0]["scene"], "mirror-only");
    assert_eq!(m["rows"][1]["scene"], "direct-only");
    assert_eq!(
        (exact(0, 0), exact(0, 1)),
        (Some(true), Some(false)),
        "{m:#}"
    );
    assert_eq!(
        (exact(1, 0), exact(1, 1)),
        (Some(true), Some(true)),
        "{m:#}"
    );
    let table = std::fs::read_to_string(d.join("m/matrix.md")).unwrap();
    assert_eq!(table.lines().count(), 4, "{table}");
    assert!(
        table.contains("| `direct-only` | exact | exact |"),
        "{table}"
    );
    let png = ::image::open(d.join("m/matrix.png")).unwrap();
    assert!(png.width() > 500 && png.height() > 100);
    let svg = std::fs::read_to_string(d.join("m/matrix.svg")).unwrap();
    assert!(svg.contains("mirror-only") && svg.contains("incremental:silhouette"));
    // Each scene's own bench is there.
    assert!(d.join("m/mirror-only/bench.json").exists());
}
