//! `vidloc synth`: render a synthetic scene with a progress bar (the one progress policy).

pub use vidloc_synth::{SceneChoice, SynthOptions, SynthReport};

use std::path::Path;

use crate::AppError;

/// Renders `scene` into `out`, a bar on stderr over its frames (hidden when quiet).
pub fn render(scene: SceneChoice, opts: &SynthOptions, out: &Path) -> Result<SynthReport, AppError> {
    let total = (opts.sequences * opts.frames) as u64;
    let pb = vidloc_data::progress::bar(total, &format!("rendering {scene}"));
    let report = scene.render(opts, out, &|| pb.inc(1));
    pb.finish_and_clear();
    report.map_err(|source| AppError::Synth {
        scene: scene.to_string(),
        dir: out.to_path_buf(),
        source,
    })
}
