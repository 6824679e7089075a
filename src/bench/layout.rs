//! Where everything of one bench goes (docs/BENCH.md, "Files in DIR").

use std::path::{Path, PathBuf};

use super::{BenchError, Contender};
use crate::render::job::Job;

#[derive(Debug, Clone)]
pub(super) struct Layout {
    pub out: PathBuf,
    /// The file name of each frame, as POV-Ray names it in any directory.
    pub frame_names: Vec<PathBuf>,
}

impl Layout {
    /// The output directory, created, with its `logs/` and `reports/`.
    pub fn create(out: PathBuf, job: &Job) -> Result<Layout, BenchError> {
        make_dir(&out)?;
        let out = std::fs::canonicalize(&out).unwrap_or(out);
        let frame_names = job
            .frame_keys()
            .into_iter()
            .filter_map(|f| {
                let path = job.options.output_path_in(&out, f);
                path.file_name().map(PathBuf::from)
            })
            .collect();
        let layout = Layout { out, frame_names };
        make_dir(&layout.out.join("logs"))?;
        make_dir(&layout.out.join("reports"))?;
        Ok(layout)
    }

    /// The reference frames (stock `+WT1`).
    pub fn reference(&self) -> PathBuf {
        self.out.join("reference")
    }

    /// A contender's own frames.
    pub fn frames(&self, c: &Contender) -> PathBuf {
        self.out.join(c.slug())
    }

    /// Where a contender's frames of the last round are: stock-wt1 with one round rendered
    /// only the reference.
    pub fn last_frames(&self, c: &Contender) -> PathBuf {
        let own = self.frames(c);
        if *c == Contender::StockWt1 && !own.exists() {
            self.reference()
        } else {
            own
        }
    }

    pub fn report(&self, c: &Contender) -> PathBuf {
        self.out.join("reports").join(format!("{}.json", c.slug()))
    }

    /// Every run's times, a JSON line each as the run ends.
    pub fn runs(&self) -> PathBuf {
        self.out.join(RUNS_FILE)
    }

    pub fn log(&self, c: &Contender) -> PathBuf {
        self.out.join("logs").join(format!("{}.stderr", c.slug()))
    }
}

pub(super) fn make_dir(dir: &Path) -> Result<(), BenchError> {
    std::fs::create_dir_all(dir).map_err(|source| BenchError::Dir {
        path: dir.to_path_buf(),
        source,
    })
}

/// Each run's times, written as soon as it ends: what a bench that fails later still leaves.
pub const RUNS_FILE: &str = "runs.jsonl";
