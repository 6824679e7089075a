//! Scene analysis for incremental rendering: split the scene into statements, follow `#include`,
//! and decide for each statement that adds something to the scene (object, light, camera, global
//! setting) whether it can change from frame to frame. POV-Ray stays the evaluator: this only
//! tracks what depends on time, conservatively (when in doubt, dynamic).

mod dependence;
pub(crate) mod lexer;
mod walker;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::Ordering;

use super::{Place, SceneError, SceneModel};

pub use dependence::{
    Analysis, Annotation, Kind, NotFollowed, Overrides, SceneStatement, Unfollowed, Why,
};

/// [`analyze_with`] without overrides.
pub fn analyze(
    input: &Path,
    header: Option<&str>,
    cwd: &Path,
    library_paths: &[PathBuf],
) -> Result<Analysis, SceneError> {
    analyze_with(input, header, cwd, library_paths, &Overrides::default())
}

/// Analyse `input` (relative to `cwd`), after `header` (POV-Ray's `Include_Header`), and every
/// file they include, resolved as POV-Ray resolves them: `cwd`, then each of `library_paths`
/// taken relative to `cwd`. Reads the files; pipov itself reads them once, into a
/// [`SceneModel`], and asks it ([`SceneModel::analysis`]).
pub fn analyze_with(
    input: &Path,
    header: Option<&str>,
    cwd: &Path,
    library_paths: &[PathBuf],
    overrides: &Overrides,
) -> Result<Analysis, SceneError> {
    let model = SceneModel::read(input, header, cwd, library_paths, &[])?;
    Ok(analyze_model(&model, overrides))
}

/// The analysis is the model's to keep: computed once per overrides, whoever asks.
impl SceneModel {
    /// The time-dependence analysis with `overrides` (docs/ANALYSIS.md), computed once: asked
    /// again with the same overrides, the same analysis.
    pub fn analysis(&self, overrides: &Overrides) -> Arc<Analysis> {
        let mut cached = self.analysis.lock().expect("the analysis lock");
        if let Some((o, a)) = cached.as_ref()
            && o == overrides
        {
            return Arc::clone(a);
        }
        self.analyses.fetch_add(1, Ordering::Relaxed);
        let a = Arc::new(analyze_model(self, overrides));
        *cached = Some((overrides.clone(), Arc::clone(&a)));
        a
    }
}

/// The analysis of the model's files, the header (if any) first, then the input.
pub(super) fn analyze_model(model: &SceneModel, overrides: &Overrides) -> Analysis {
    let mut scene_writes = false;
    loop {
        let mut w = walker::Walker::new(model, scene_writes);
        w.overrides = overrides.clone();
        // The model's first file is the input.
        let main = w.load(0);
        if let Some(h) = &model.header {
            match model.header_file() {
                Some(m) => {
                    let hf = w.load(m);
                    w.walk_file(hf);
                }
                None => w
                    .warnings
                    .push(format!("Include_Header {h}: file not found, not followed")),
            }
        }
        w.walk_file(main);
        // A #read may see what an earlier frame wrote: found out only at the end, so walk
        // again knowing it.
        if w.saw_write && w.saw_read && !scene_writes {
            scene_writes = true;
            continue;
        }
        return Analysis {
            files: w.files.iter().map(|f| f.path.clone()).collect(),
            statements: w.records,
            dynamic_identifiers: w.dynamic_identifiers,
            dynamic_macros: w.dynamic_macros,
            warnings: w.warnings,
            unfollowed: w.unfollowed,
        };
    }
}
