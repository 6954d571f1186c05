//! `vidloc dataset bench-load` as a library call: the stored size from the split's first frame,
//! the training view (square random crop with colour jitter), a throw-away cache directory unless
//! one is given, the three passes of [`bench_load`] and the lines the command prints.

use std::path::{Path, PathBuf};

use vidloc_cache::{LoadBench, bench_load};
use vidloc_data::image::{ColorJitter, CropMode, InputMode, Normalization, StoreSpec, View, image_size};
use vidloc_data::{DataError, Dataset, Split};

/// What to measure.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadBenchRequest {
    /// Split to load.
    pub split: Split,
    /// Input channels.
    pub mode: InputMode,
    /// Stored resolution: the shorter side, pixels.
    pub shorter_side: u32,
    /// Square random crop, pixels.
    pub crop: u32,
    /// Cache directory (`None`: a temporary one, removed afterwards, so the first pass decodes).
    pub cache_dir: Option<PathBuf>,
    /// Seed of the augmentation streams.
    pub seed: u64,
}

/// A finished measurement and what it was run on.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadBenchReport {
    pub dataset: String,
    pub request: LoadBenchRequest,
    pub spec: StoreSpec,
    pub bench: LoadBench,
    pub cpu_threads: usize,
}

/// Runs [`bench_load`] on `dataset` as `request` says.
pub fn bench_dataset(dataset: &Dataset, request: &LoadBenchRequest) -> Result<LoadBenchReport, DataError> {
    let root = &dataset.root;
    let first = dataset
        .frames(request.split)
        .next()
        .ok_or_else(|| DataError::file(root, format!("the {} split has no frames", request.split)))?;
    let (w, h) = if request.mode.uses_color() {
        image_size(&first.color).map_err(DataError::from)?
    } else {
        let depth = first
            .depth
            .as_ref()
            .ok_or_else(|| DataError::file(root, "the dataset has no depth images"))?;
        image_size(depth).map_err(DataError::from)?
    };
    let spec = StoreSpec::shorter_side(w, h, request.shorter_side, request.mode);
    let view = View {
        width: request.crop,
        height: request.crop,
        crop: CropMode::Random,
        jitter: Some(ColorJitter::default()),
        norm: Normalization::IMAGENET,
    };
    let tmp;
    let cache_dir: &Path = match &request.cache_dir {
        Some(d) => d,
        None => {
            tmp = tempfile::tempdir().map_err(|e| DataError::io(&std::env::temp_dir(), e))?;
            tmp.path()
        }
    };
    let bench = bench_load(dataset, request.split, &spec, &view, cache_dir, request.seed)?;
    Ok(LoadBenchReport {
        dataset: dataset.name.clone(),
        request: request.clone(),
        spec,
        bench,
        cpu_threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
    })
}

impl LoadBenchReport {
    /// The lines `vidloc dataset bench-load` prints.
    pub fn render(&self) -> String {
        let (r, b, spec) = (&self.request, &self.bench, &self.spec);
        let first_label = if b.first_pass_was_cached {
            "first pass (cache existed)"
        } else {
            "first pass (decode)"
        };
        format!(
            "{} {} split: {} frames, stored {}x{} {}, tensors {}x{}x{}, cache {:.1} MiB, {} CPU threads\n\
             {first_label:<28} {:>10.1} frames/s\n\
             {:<28} {:>10.1} frames/s\n\
             {:<28} {:>10.1} frames/s\n",
            self.dataset,
            r.split,
            b.frames,
            spec.width,
            spec.height,
            spec.mode,
            r.mode.channels(),
            r.crop.min(spec.height),
            r.crop.min(spec.width),
            b.cache_bytes as f64 / (1024.0 * 1024.0),
            self.cpu_threads,
            b.first_pass_fps,
            "cached pass (file read)",
            b.cached_pass_fps,
            "in-memory epoch",
            b.in_memory_fps,
        )
    }
}
