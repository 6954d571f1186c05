//! Inference with a trained run: what `vidloc eval`, `vidloc demo` and validation call, and
//! the frame-at-a-time [`Relocalizer`] of `vidloc predict` and `vidloc serve` (see [`stream`]).
//!
//! ```no_run
//! # use burn::prelude::Device;
//! # fn demo(seq: &vidloc_data::Sequence) -> Result<(), vidloc_nn::inference::InferenceError> {
//! use vidloc_nn::inference::TrainedModel;
//! let model = TrainedModel::load("runs/room".as_ref(), &Device::flex())?;
//! let poses = model.predict_sequence(seq)?;            // one CamToWorld per frame
//! let study = model.predict_sequence_with_window(seq, 50)?;
//! let samples = model.mc_dropout(seq, 20, 7)?;         // 20 sampled poses per frame
//! let mixtures = model.mixture_sequence(seq)?;          // vidloc-mdn runs only
//! # Ok(()) }
//! ```
//!
//! Rules:
//! * **PoseNet** predicts every frame on its own (frames are batched for speed only).
//! * **VidLoc** runs a sliding window of `T` frames (`clip.length` of the run, or the length
//!   given to [`TrainedModel::predict_sequence_with_window`]) over the video, frames spaced
//!   `clip.skip` apart as in training: the sequence is split into `skip` interleaved
//!   subsequences (frames `o, o + skip, …`), windows start every ⌈T/4⌉ frames of each
//!   ([`WINDOW_HOP_DIVISOR`]; the last is aligned to the sequence end), and **each frame takes the
//!   estimate of the window in which it is most central** ([`vidloc_data::clips::sliding_windows`]):
//!   the bidirectional head knows least about the frames at a window's ends, so a frame away
//!   from the sequence ends is read where it has at least 3T/8 frames of context on either
//!   side. A (sub)sequence shorter than `T` is one window of its own length. The CNN runs once
//!   per frame; only the sequence head runs per window (four times per frame).
//! * **Mixture** output per frame is taken from the same window as the point estimate.
//! * Inputs are prepared as in training ([`crate::pipeline`], centre crop); translations
//!   are de-normalised with the run's `pose_stats.json`.
//! * **MC dropout** (Bayesian PoseNet): `n` forward passes with dropout on (batch-norm still in
//!   inference mode), masks drawn from a generator seeded with `seed + pass`
//!   ([`Stochastic::Seeded`]); per frame the mean pose of the
//!   passes (translation mean, quaternion eigen-mean) and the per-axis translation variance (m²).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use burn::module::Module;
use burn::prelude::*;
use rand::SeedableRng;
use vidloc_data::image::{StoreSpec, View};
use vidloc_data::{DataError, PoseStats, Sequence, clips};
use vidloc_geometry::{CamToWorld, Pose, Quat, mean_quaternion, mean_translation};

use crate::backbone::Backbone;
use crate::checkpoint::{self, CheckpointError};
use crate::config::{ConfigError, TrainConfig};
use crate::heads::{MixtureParams, POSE_DIM, Stochastic};
use crate::model::{Network, PoseNet, PoseNormalizer, SequenceOutput, VidLoc, head_forward};
use crate::pipeline;

pub mod latency;
pub mod stream;
pub use stream::{Estimate, InputFrame, Relocalizer, StepTiming, StreamOptions, Uncertainty};

/// Frames per forward pass of PoseNet (it has no temporal window).
const POSENET_CHUNK: usize = 32;
/// Upper bound on frames per forward pass (windows are batched up to this).
const FRAMES_PER_PASS: usize = 64;
/// Upper bound on feature vectors per pass of the VidLoc head (windows are batched up to this).
const HEAD_FRAMES_PER_PASS: usize = 2048;

/// Why a prediction failed.
#[derive(Debug, thiserror::Error)]
pub enum InferenceError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    #[error(transparent)]
    Data(#[from] DataError),
    #[error("{path}: {reason}")]
    Run { path: PathBuf, reason: String },
    #[error("{0}")]
    Usage(String),
}

/// One component of a frame's pose mixture, in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MixtureComponent {
    /// Mixing weight (the weights of a frame sum to 1).
    pub weight: f64,
    /// Component mean: position in metres and unit quaternion.
    pub mean: CamToWorld,
    /// Standard deviation of the position per axis, metres.
    pub sigma_translation_m: [f64; 3],
    /// Standard deviation of the quaternion components `w, x, y, z` (unitless).
    pub sigma_quaternion: [f64; 4],
}

/// The pose mixture of one frame, components in the network's order.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameMixture {
    pub components: Vec<MixtureComponent>,
}

/// A trained network with everything needed to turn frames into poses.
#[derive(Debug)]
pub struct TrainedModel {
    network: Network,
    normalizer: PoseNormalizer,
    config: TrainConfig,
    depth_units_per_metre: f64,
    device: Device,
    /// The training data's colour camera where it is not a pinhole (`lens.json`).
    lens: Option<vidloc_data::lens::CameraLens>,
    /// Backbone features of the sequences seen so far: an evaluation asks for the same test
    /// sequence once per method, window length and MC-dropout run, and the CNN is deterministic.
    features: Mutex<HashMap<FeatureKey, Arc<Vec<f32>>>>,
    /// Streaming VidLoc: the recurrent weights as the LSTM stepper reads them, copied once on
    /// first use and shared by every [`Relocalizer`] of the model (a copy per relocalizer cost
    /// each `vidloc serve` session 2 MB at hidden size 256).
    stepper: OnceLock<Arc<crate::lstm::LstmStepper>>,
}

/// A sequence's identity for the feature cache: its name and every frame's image files, each with
/// its size and modification time (a file rewritten in place is a different frame).
type FeatureKey = (String, Vec<(FileStamp, Option<FileStamp>)>);

/// A file's path, length and modification time (`None` where the file cannot be read: then
/// decoding it reports the error).
type FileStamp = (PathBuf, Option<(u64, std::time::SystemTime)>);

fn stamp(path: &Path) -> FileStamp {
    let meta = std::fs::metadata(path).ok();
    let stamp = meta.and_then(|m| Some((m.len(), m.modified().ok()?)));
    (path.to_path_buf(), stamp)
}

/// Sequences whose features the cache holds at most (it is emptied when full).
const CACHED_SEQUENCES: usize = 32;

impl TrainedModel {
    /// Loads a run directory written by `vidloc train`: `config.toml`, `pose_stats.json` and the
    /// `best` checkpoint (the `last` one if no validation ever ran).
    pub fn load(run_dir: &Path, device: &Device) -> Result<TrainedModel, InferenceError> {
        checkpoint::verify_run(run_dir)?;
        let config = TrainConfig::load(&run_dir.join(checkpoint::CONFIG_FILE), &[])?;
        let stats_path = run_dir.join(checkpoint::POSE_STATS_FILE);
        let stats = PoseStats::load(&stats_path)?;
        let dir = checkpoint::existing(run_dir, checkpoint::BEST)
            .or_else(|| checkpoint::existing(run_dir, checkpoint::LAST))
            .ok_or_else(|| InferenceError::Run {
                path: run_dir.to_path_buf(),
                reason: "no checkpoint (checkpoints/best or checkpoints/last); has training run?".into(),
            })?;
        let state = checkpoint::read_state(&dir)?;
        let network = Network::new(&config.model, config.data.input.channels(), device);
        let network = checkpoint::load_network(&dir, network)?;
        let mut model = TrainedModel::from_parts(
            network.valid(),
            PoseNormalizer { stats },
            config,
            state.depth_units_per_metre,
            device,
        );
        let lens_path = run_dir.join(checkpoint::LENS_FILE);
        if lens_path.is_file() {
            model.lens = Some(vidloc_data::lens::CameraLens::load(&lens_path)?);
        }
        Ok(model)
    }

    /// Wraps a network in memory (validation during training uses this).
    pub fn from_parts(
        network: Network,
        normalizer: PoseNormalizer,
        config: TrainConfig,
        depth_units_per_metre: f64,
        device: &Device,
    ) -> TrainedModel {
        TrainedModel {
            network,
            normalizer,
            config,
            depth_units_per_metre,
            device: device.clone(),
            lens: None,
            features: Mutex::new(HashMap::new()),
            stepper: OnceLock::new(),
        }
    }

    /// The shared LSTM stepper of a VidLoc model (`None` for PoseNet).
    fn lstm_stepper(&self) -> Option<Arc<crate::lstm::LstmStepper>> {
        match &self.network {
            Network::VidLoc(net) => Some(
                self.stepper
                    .get_or_init(|| Arc::new(net.head.lstm().stepper()))
                    .clone(),
            ),
            Network::PoseNet(_) => None,
        }
    }

    /// The training data's colour camera where it is not a pinhole (the run's `lens.json`):
    /// new frames from that camera are undistorted with it before they reach the network, as
    /// the training frames were (`vidloc_frames::SourceOptions::lens`).
    pub fn lens(&self) -> Option<&vidloc_data::lens::CameraLens> {
        self.lens.as_ref()
    }

    /// The run's configuration.
    pub fn config(&self) -> &TrainConfig {
        &self.config
    }

    /// The run's translation statistics.
    pub fn normalizer(&self) -> &PoseNormalizer {
        &self.normalizer
    }

    /// The network (inference mode).
    pub fn network(&self) -> &Network {
        &self.network
    }

    /// Whether the network reads windows of frames (VidLoc) rather than single frames.
    pub fn is_sequence_model(&self) -> bool {
        self.config.model.kind.is_sequence()
    }

    /// The default evaluation window: `clip.length` for VidLoc, 1 for PoseNet.
    pub fn default_window(&self) -> usize {
        if self.is_sequence_model() {
            self.config.clip.length
        } else {
            1
        }
    }

    /// One pose per frame of `seq` (windows of the run's clip length for VidLoc).
    pub fn predict_sequence(&self, seq: &Sequence) -> Result<Vec<CamToWorld>, InferenceError> {
        self.predict_sequence_with_window(seq, self.default_window())
    }

    /// One pose per frame with VidLoc windows of `window` frames (the window-length study);
    /// PoseNet ignores `window`.
    pub fn predict_sequence_with_window(
        &self,
        seq: &Sequence,
        window: usize,
    ) -> Result<Vec<CamToWorld>, InferenceError> {
        let features = self.sequence_features(seq)?;
        let outputs = self.head_outputs(&features, seq.frames.len(), window, Stochastic::Off)?;
        Ok(self.average_poses(&outputs))
    }

    /// Bayesian PoseNet: `n_samples` stochastic passes with dropout on (pass `k` seeded with
    /// `seed + k`); per frame, its `n_samples` sampled poses. Their mean and spread are
    /// `vidloc_eval::bayesian::aggregate_samples`'s job.
    pub fn mc_dropout(
        &self,
        seq: &Sequence,
        n_samples: usize,
        seed: u64,
    ) -> Result<Vec<Vec<CamToWorld>>, InferenceError> {
        if n_samples == 0 {
            return Err(InferenceError::Usage(
                "MC dropout needs at least one sample".into(),
            ));
        }
        // Dropout sits after the backbone, which is deterministic: it runs once per frame and
        // only the head runs per pass.
        let features = self.sequence_features(seq)?;
        let n = seq.frames.len();
        let mut samples: Vec<Vec<CamToWorld>> = vec![Vec::with_capacity(n_samples); n];
        for pass in 0..n_samples {
            let mode = Stochastic::Seeded(seed.wrapping_add(pass as u64));
            let outputs = self.head_outputs(&features, n, self.default_window(), mode)?;
            for (frame, pose) in self.average_poses(&outputs).into_iter().enumerate() {
                samples[frame].push(pose);
            }
        }
        Ok(samples)
    }

    /// Per-frame mixture parameters in metres (vidloc-mdn runs only).
    pub fn mixture_sequence(&self, seq: &Sequence) -> Result<Vec<FrameMixture>, InferenceError> {
        let features = self.sequence_features(seq)?;
        let outputs = self.head_outputs(
            &features,
            seq.frames.len(),
            self.default_window(),
            Stochastic::Off,
        )?;
        outputs
            .into_iter()
            .map(|frame| match frame.into_iter().next() {
                Some(WindowOutput::Mixture(m)) => Ok(m),
                _ => Err(InferenceError::Usage(format!(
                    "the run's model is {:?}, which has no mixture output",
                    self.config.model.kind
                ))),
            })
            .collect()
    }

    /// The backbone features of every frame of `seq` (`[frames × dim]` row-major), from the
    /// cache when this model has seen the sequence before.
    fn sequence_features(&self, seq: &Sequence) -> Result<Arc<Vec<f32>>, InferenceError> {
        let key: FeatureKey = (
            seq.name.clone(),
            seq.frames
                .iter()
                .map(|f| (stamp(&f.color), f.depth.as_deref().map(stamp)))
                .collect(),
        );
        if let Some(found) = self.cache().get(&key) {
            return Ok(Arc::clone(found));
        }
        let source = self.sequence_source(seq)?;
        let features = Arc::new(self.frame_features(&source, self.network.backbone())?);
        let mut cache = self.cache();
        if cache.len() >= CACHED_SEQUENCES {
            cache.clear();
        }
        cache.insert(key, Arc::clone(&features));
        Ok(features)
    }

    /// The feature cache (a panic elsewhere while it was held leaves it usable: it is only a cache).
    fn cache(&self) -> std::sync::MutexGuard<'_, HashMap<FeatureKey, Arc<Vec<f32>>>> {
        self.features
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// The frame source of a sequence, decoding frames from their image files.
    fn sequence_source<'a>(&'a self, seq: &'a Sequence) -> Result<FrameSource<'a>, InferenceError> {
        let first = seq
            .frames
            .first()
            .ok_or_else(|| InferenceError::Usage(format!("sequence {} has no frames", seq.name)))?;
        let spec = pipeline::store_spec(&self.config, first)?;
        Ok(FrameSource::Files {
            seq,
            spec,
            view: pipeline::eval_view(&self.config),
            units: self.depth_units_per_metre,
        })
    }

    /// Runs the network over covering windows; per frame, the outputs of every window that
    /// contains it.
    pub(crate) fn run_windows(
        &self,
        source: &FrameSource<'_>,
        window: usize,
        mode: Stochastic,
    ) -> Result<Vec<Vec<WindowOutput>>, InferenceError> {
        let n = source.len();
        if n == 0 {
            return Ok(Vec::new());
        }
        if window == 0 {
            return Err(InferenceError::Usage("window length must be at least 1".into()));
        }
        // The CNN sees every frame once; only the head runs per window.
        let features = self.frame_features(source, self.network.backbone())?;
        self.head_outputs(&features, n, window, mode)
    }

    /// The head over the backbone features of `n` frames (`[n × dim]` row-major): VidLoc's over
    /// covering windows of `window` frames, PoseNet's frame by frame; per frame, its outputs.
    pub(crate) fn head_outputs(
        &self,
        frame_features: &[f32],
        n: usize,
        window: usize,
        mode: Stochastic,
    ) -> Result<Vec<Vec<WindowOutput>>, InferenceError> {
        match &self.network {
            Network::VidLoc(net) => self.head_windows(net, frame_features, n, window, mode),
            Network::PoseNet(net) => self.posenet_head(net, frame_features, n, mode),
        }
    }

    /// PoseNet's head over per-frame features, in the batches of `POSENET_CHUNK`-frame windows
    /// the whole network once ran in (so MC-dropout draws its masks in the same shapes and order).
    fn posenet_head(
        &self,
        net: &PoseNet,
        frame_features: &[f32],
        n: usize,
        mode: Stochastic,
    ) -> Result<Vec<Vec<WindowOutput>>, InferenceError> {
        let mut per_frame: Vec<Vec<WindowOutput>> = (0..n).map(|_| Vec::new()).collect();
        if n == 0 {
            return Ok(per_frame);
        }
        let dim = net.backbone.out_dim();
        let window = POSENET_CHUNK.min(n);
        let windows = clips::covering_windows(n, window)?;
        for (g, group) in windows.chunks((FRAMES_PER_PASS / window).max(1)).enumerate() {
            let mut values = Vec::with_capacity(group.len() * window * dim);
            for &i in group.iter().flatten() {
                values.extend_from_slice(&frame_features[i * dim..(i + 1) * dim]);
            }
            let features =
                Tensor::<2>::from_data(TensorData::new(values, [group.len() * window, dim]), &self.device);
            let poses =
                net.head
                    .forward(features, mode.part(g as u64))
                    .reshape([group.len(), window, POSE_DIM]);
            scatter_outputs(
                &SequenceOutput::Pose(poses),
                group,
                &self.normalizer,
                &mut per_frame,
            );
        }
        Ok(per_frame)
    }

    /// VidLoc's head over the covering windows of `n` frames whose backbone features are
    /// `frame_features` (`[n × dim]` row-major); per frame, the outputs of every window containing it.
    pub(crate) fn head_windows(
        &self,
        net: &VidLoc,
        frame_features: &[f32],
        n: usize,
        window: usize,
        mode: Stochastic,
    ) -> Result<Vec<Vec<WindowOutput>>, InferenceError> {
        let mut per_frame: Vec<Vec<WindowOutput>> = (0..n).map(|_| Vec::new()).collect();
        if n == 0 {
            return Ok(per_frame);
        }
        if window == 0 {
            return Err(InferenceError::Usage("window length must be at least 1".into()));
        }
        let dim = net.backbone.out_dim();
        let skip = self.config.clip.skip.max(1).min(n);
        // Head calls of this pass so far: a seeded pass gives each its own masks.
        let mut calls = 0u64;
        for offset in 0..skip {
            // Frames `offset, offset + skip, …`: the spacing the head was trained on.
            let frames: Vec<usize> = (offset..n).step_by(skip).collect();
            let length = window.min(frames.len());
            let sliding = clips::sliding_windows(frames.len(), length, window_hop(length))?;
            let windows: Vec<Vec<usize>> = sliding
                .windows
                .iter()
                .map(|w| w.iter().map(|&i| frames[i]).collect())
                .collect();
            let per_pass = (HEAD_FRAMES_PER_PASS / length).max(1);
            for (g, group) in windows.chunks(per_pass).enumerate() {
                let mut values = Vec::with_capacity(group.len() * length * dim);
                for &i in group.iter().flatten() {
                    values.extend_from_slice(&frame_features[i * dim..(i + 1) * dim]);
                }
                let input =
                    Tensor::<3>::from_data(TensorData::new(values, [group.len(), length, dim]), &self.device);
                let output = head_forward(net, input, mode.part(calls));
                calls += 1;
                // Each frame takes the estimate of the one window it is most central in.
                let owned = |w: usize, k: usize| {
                    let w = g * per_pass + w;
                    sliding.owner[sliding.windows[w][k]] == (w, k)
                };
                scatter_outputs_where(&output, group, &self.normalizer, &mut per_frame, owned);
            }
        }
        Ok(per_frame)
    }

    /// Frames `frames` of `source` as one input batch `[frames, C, H, W]`.
    fn images(&self, source: &FrameSource<'_>, frames: &[usize]) -> Result<Tensor<4>, InferenceError> {
        let [width, height] = self.config.data.crop;
        let channels = self.config.data.input.channels();
        let mut pixels = Vec::with_capacity(frames.len() * channels * (width * height) as usize);
        for &i in frames {
            pixels.extend(source.chw(i)?);
        }
        Ok(Tensor::<4>::from_data(
            TensorData::new(pixels, [frames.len(), channels, height as usize, width as usize]),
            &self.device,
        ))
    }

    /// The backbone's feature vector of every frame of `source`, `[frames × dim]` row-major.
    fn frame_features(
        &self,
        source: &FrameSource<'_>,
        backbone: &Backbone,
    ) -> Result<Vec<f32>, InferenceError> {
        let mut values = Vec::with_capacity(source.len() * backbone.out_dim());
        let all: Vec<usize> = (0..source.len()).collect();
        for chunk in all.chunks(FRAMES_PER_PASS) {
            values.extend(to_vec(backbone.forward(self.images(source, chunk)?)));
        }
        Ok(values)
    }

    /// Averages each frame's window estimates into one pose.
    pub(crate) fn average_poses(&self, outputs: &[Vec<WindowOutput>]) -> Vec<CamToWorld> {
        outputs
            .iter()
            .map(|estimates| {
                let poses: Vec<CamToWorld> = estimates.iter().map(WindowOutput::point).collect();
                average(&poses)
            })
            .collect()
    }
}

/// Where frames come from: image files of a sequence, or a decoded frame store (validation).
pub(crate) enum FrameSource<'a> {
    Files {
        seq: &'a Sequence,
        spec: StoreSpec,
        view: View,
        units: f64,
    },
    Store {
        store: &'a vidloc_cache::FrameStore,
        range: std::ops::Range<usize>,
        view: View,
    },
}

impl FrameSource<'_> {
    fn len(&self) -> usize {
        match self {
            FrameSource::Files { seq, .. } => seq.frames.len(),
            FrameSource::Store { range, .. } => range.len(),
        }
    }

    /// Frame `i`'s `C×H×W` tensor (centre crop: no random draws).
    fn chw(&self, i: usize) -> Result<Vec<f32>, DataError> {
        let mut no_rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        match self {
            FrameSource::Files {
                seq,
                spec,
                view,
                units,
            } => {
                let stored = spec.decode_sequence_frame(seq, i, *units)?;
                Ok(view.tensor(&stored, spec.mode, &mut no_rng))
            }
            FrameSource::Store { store, range, view } => store.tensor(range.start + i, view, &mut no_rng),
        }
    }
}

/// One window's estimate for one frame.
#[derive(Debug, Clone)]
pub(crate) enum WindowOutput {
    Pose(CamToWorld),
    Mixture(FrameMixture),
}

impl WindowOutput {
    /// The single pose: the estimate, or the mean of the heaviest mixture component.
    fn point(&self) -> CamToWorld {
        match self {
            WindowOutput::Pose(p) => *p,
            WindowOutput::Mixture(m) => {
                m.components
                    .iter()
                    .max_by(|a, b| a.weight.total_cmp(&b.weight))
                    .expect("a mixture has components")
                    .mean
            }
        }
    }
}

/// VidLoc's evaluation windows of `T` frames start every ⌈T / `WINDOW_HOP_DIVISOR`⌉ frames.
///
/// Measured on the demo's aliased scene (seeds 0–2, the demo's VidLoc runs, windows of 100 and 200
/// frames): reading each frame from its most central window cut the median translation error by
/// 2–9 % against contiguous windows (seed 0, T = 200: 0.785 → 0.772 m with ⌈T/2⌉, 0.743 m with
/// ⌈T/4⌉), at two (four) head passes per frame instead of one.
pub const WINDOW_HOP_DIVISOR: usize = 4;

fn window_hop(length: usize) -> usize {
    length.div_ceil(WINDOW_HOP_DIVISOR)
}

/// Distributes a forward pass over windows `group` into per-frame lists.
fn scatter_outputs(
    output: &SequenceOutput,
    group: &[Vec<usize>],
    normalizer: &PoseNormalizer,
    per_frame: &mut [Vec<WindowOutput>],
) {
    scatter_outputs_where(output, group, normalizer, per_frame, |_, _| true);
}

/// [`scatter_outputs`], keeping only the outputs at `(window in group, position)` for which
/// `keep` holds.
fn scatter_outputs_where(
    output: &SequenceOutput,
    group: &[Vec<usize>],
    normalizer: &PoseNormalizer,
    per_frame: &mut [Vec<WindowOutput>],
    keep: impl Fn(usize, usize) -> bool,
) {
    match output {
        SequenceOutput::Pose(poses) => {
            let values = to_vec(poses.clone());
            let mut rows = values.chunks_exact(POSE_DIM);
            for (w, win) in group.iter().enumerate() {
                for (k, &frame) in win.iter().enumerate() {
                    let row = rows.next().expect("one output row per input frame");
                    if keep(w, k) {
                        per_frame[frame].push(WindowOutput::Pose(normalizer.pose(row)));
                    }
                }
            }
        }
        SequenceOutput::Mixture(mixture) => {
            let frames = mixture_frames(mixture, normalizer);
            let mut frames = frames.into_iter();
            for (w, win) in group.iter().enumerate() {
                for (k, &frame) in win.iter().enumerate() {
                    let m = frames.next().expect("one mixture per input frame");
                    if keep(w, k) {
                        per_frame[frame].push(WindowOutput::Mixture(m));
                    }
                }
            }
        }
    }
}

fn to_vec<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.try_into_vec_as::<f32>().expect("float tensor data")
}

/// Mixture parameters `[B, T, ...]` → one [`FrameMixture`] per (batch, time), row-major.
fn mixture_frames(mixture: &MixtureParams, normalizer: &PoseNormalizer) -> Vec<FrameMixture> {
    let [batch, time, m, _] = mixture.means.dims();
    let weights = to_vec(burn::tensor::activation::softmax(mixture.logits.clone(), 2));
    let means = to_vec(mixture.means.clone());
    let sigmas = to_vec(mixture.log_sigma.clone().exp());
    let scale = normalizer.translation_scale();
    (0..batch * time)
        .map(|bt| FrameMixture {
            components: (0..m)
                .map(|k| {
                    let row = (bt * m + k) * POSE_DIM;
                    let mean = &means[row..row + POSE_DIM];
                    let sigma = &sigmas[row..row + POSE_DIM];
                    MixtureComponent {
                        weight: weights[bt * m + k] as f64,
                        mean: normalizer.pose(mean),
                        sigma_translation_m: std::array::from_fn(|a| sigma[a] as f64 * scale[a]),
                        sigma_quaternion: std::array::from_fn(|a| sigma[3 + a] as f64),
                    }
                })
                .collect(),
        })
        .collect()
}

/// Mean pose: translation mean and quaternion eigen-mean.
pub(crate) fn average(poses: &[CamToWorld]) -> CamToWorld {
    if let [only] = poses {
        return *only;
    }
    let positions: Vec<[f64; 3]> = poses.iter().map(CamToWorld::position).collect();
    let rotations: Vec<Quat> = poses.iter().map(CamToWorld::orientation).collect();
    let t = mean_translation(&positions).expect("every frame has at least one estimate");
    let q = mean_quaternion(&rotations).expect("every frame has at least one estimate");
    CamToWorld(Pose::new(q, t))
}
