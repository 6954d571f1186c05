//! One frame in, one pose out: the [`Relocalizer`] behind `vidloc predict` and `vidloc serve`.
//!
//! **Streaming** ([`Relocalizer::streaming`]). Frame `t` may use only frames `≤ t + L`, where
//! `L` is the lag ([`StreamOptions::lag`]):
//!
//! * per new frame the backbone runs **once**; its feature vector (for VidLoc, the LSTM's input
//!   projection of it, see below) goes into a ring buffer that
//!   holds the last `T · skip` frames (`T` = [`StreamOptions::window`], by default the run's
//!   `clip.length`; `skip` = the run's `clip.skip`);
//! * after frame `t` arrives, the pose of frame `u = t − L` is emitted. The BiLSTM reads the
//!   window of up to `T` cached frames spaced `skip` apart that ends at the newest frame
//!   `≤ t` of `u`'s spacing (`t − (L mod skip)`), and the output at `u`'s step is taken. With
//!   `L = 0` this is causal: the estimate of the newest frame, from its past only. A larger `L`
//!   gives the backward LSTM `⌊L / skip⌋` future steps of context at `L` frames of delay.
//!   `⌊L / skip⌋ < T` is required (the frame must lie inside its window);
//! * the first `L` pushes emit nothing; [`Relocalizer::finish`] emits the last `L` frames at the
//!   end of a stream, each from the window ending at the stream's last frame of its spacing;
//! * near the start of a stream a window holds fewer than `T` frames (all there are).
//!
//! The estimate is what the BiLSTM head gives on that window (the function `vidloc eval` runs
//! on a window), computed incrementally: the LSTM's input projection is done once per frame
//! and cached instead of the features, and only the recurrence steps the emitted step depends
//! on run ([`crate::lstm::step`]: the forward direction over the window up to frame `u`, the
//! backward one from the window's end down to `u`, one step for `L = 0`). The forward state is
//! not carried from frame to frame: each window starts from a zero state at its first frame,
//! as the training clips did. Results agree with the full head pass to float rounding.
//!
//! **Offline** ([`Relocalizer::offline`]): frames are only encoded while they arrive;
//! [`Relocalizer::finish`] then estimates every frame as
//! [`TrainedModel::predict_sequence_with_window`] does (covering windows, averaged), the
//! protocol of `vidloc eval`.
//!
//! **PoseNet** has no window: each frame's pose is emitted when it arrives, in both modes; lag
//! and window are ignored.
//!
//! **Uncertainty**: the mixture of the emitted step for a mixture-density run; with
//! [`StreamOptions::mc_samples`] `= n > 0`, the `n` poses of `n` head passes with dropout on
//! (Monte-Carlo dropout; the backbone has no dropout, so it still runs once per frame). The
//! device generator is seeded with `seed + u·n + k` for pass `k` of frame `u` (offline: `seed +
//! k` for pass `k` over the sequence, as [`TrainedModel::mc_dropout`]), so results repeat.
//! The pose is then the mean of the samples (translation mean, quaternion eigen-mean).
//!
//! Every frame of a stream must have the size of the first one (its size fixes the stored
//! frame size, as in training), and must carry depth when the run reads depth.
//!
//! ```no_run
//! # fn demo(frames: Vec<vidloc_nn::inference::InputFrame>) -> Result<(), vidloc_nn::inference::InferenceError> {
//! use std::sync::Arc;
//! use burn::prelude::Device;
//! use vidloc_nn::inference::{Relocalizer, StreamOptions, TrainedModel};
//!
//! let model = Arc::new(TrainedModel::load("runs/vidloc-room".as_ref(), &Device::flex())?);
//! let options = StreamOptions { lag: 5, ..StreamOptions::default() };
//! let mut relocalizer = Relocalizer::streaming(model, options)?;
//! for frame in &frames {
//!     // From the sixth frame on: the pose of the frame five frames back.
//!     if let Some(estimate) = relocalizer.push(frame)? {
//!         println!("frame {} at {:.3} s: {:?}", estimate.frame, estimate.timestamp, estimate.pose);
//!     }
//! }
//! for estimate in relocalizer.finish()? {
//!     println!("frame {}: {:?}", estimate.frame, estimate.pose); // the last five frames
//! }
//! # Ok(()) }
//! ```

use std::collections::VecDeque;
use std::sync::Arc;
use std::time::{Duration, Instant};

use burn::prelude::*;
use rand::SeedableRng;
use vidloc_data::image::{DepthImage, RgbImage, StoreSpec, View};
use vidloc_geometry::CamToWorld;

use super::{FrameMixture, InferenceError, TrainedModel, WindowOutput, average, scatter_outputs, to_vec};
use crate::heads::Stochastic;
use crate::lstm::LstmStepper;
use crate::model::{Network, VidLoc, head_readout};
use crate::pipeline;

/// One decoded input frame.
#[derive(Debug, Clone, PartialEq)]
pub struct InputFrame {
    /// Colour, 8-bit RGB (needed unless the run reads depth only).
    pub rgb: Option<RgbImage>,
    /// Depth in metres (needed when the run reads depth).
    pub depth: Option<DepthImage>,
    /// Seconds.
    pub timestamp: f64,
}

/// How a [`Relocalizer`] runs (default: causal, the run's window, no MC dropout).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StreamOptions {
    /// Frames of delay `L`: after frame `t` the pose of frame `t − L` is emitted (0: causal).
    pub lag: usize,
    /// Frames `T` the BiLSTM reads (`None`: the run's `clip.length`).
    pub window: Option<usize>,
    /// Monte-Carlo dropout passes per frame (0: dropout off, one pass).
    pub mc_samples: usize,
    /// Seed of the dropout passes.
    pub seed: u64,
}

/// What the model says about the certainty of a pose.
#[derive(Debug, Clone, PartialEq)]
pub enum Uncertainty {
    /// The model has no uncertainty output (PoseNet, VidLoc without MC dropout).
    None,
    /// The mixture the mixture-density head gave for the frame.
    Mixture(FrameMixture),
    /// The poses of the Monte-Carlo dropout passes (their spread is the uncertainty).
    Samples(Vec<CamToWorld>),
}

/// The pose of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Index of the frame in the stream (0-based, in push order); with a lag, earlier than the
    /// frame just pushed.
    pub frame: usize,
    /// The frame's timestamp, seconds.
    pub timestamp: f64,
    /// Camera-to-world pose, metres.
    pub pose: CamToWorld,
    pub uncertainty: Uncertainty,
}

/// Where the time of the last [`Relocalizer::push`] went, milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepTiming {
    /// Fitting the frame to the stored size (resize, crop) and making the input tensor.
    pub prepare_ms: f64,
    /// The backbone on the frame.
    pub backbone_ms: f64,
    /// Everything after: the LSTM's input projection and recurrences and the output layer
    /// (VidLoc), or the regressor (PoseNet).
    pub head_ms: f64,
}

/// A cached frame: its index, timestamp and what the head reads of it.
#[derive(Debug, Clone)]
struct Cached {
    frame: usize,
    timestamp: f64,
    /// Streaming VidLoc: the LSTM's input projection of the frame (`8H`); otherwise the
    /// backbone features.
    values: Vec<f32>,
}

/// Turns frames into poses one at a time (see the module documentation for the semantics).
#[derive(Debug)]
pub struct Relocalizer {
    model: Arc<TrainedModel>,
    options: StreamOptions,
    offline: bool,
    window: usize,
    skip: usize,
    view: View,
    /// Streaming VidLoc: the LSTM recurrences on cached projections (shared by the model's
    /// relocalizers).
    stepper: Option<Arc<LstmStepper>>,
    /// Stored frame size, fixed by the first frame, with that frame's pixel size.
    spec: Option<(StoreSpec, (u32, u32))>,
    /// The most recent frames (streaming: at most `window · skip`; offline: all), oldest first.
    cache: VecDeque<Cached>,
    /// Frames pushed so far.
    pushed: usize,
    /// Where the last push's time went.
    timing: StepTiming,
    /// The next frame whose estimate is due.
    next_emit: usize,
}

impl Relocalizer {
    /// A streaming relocalizer: a pose per pushed frame, `options.lag` frames behind.
    pub fn streaming(
        model: Arc<TrainedModel>,
        options: StreamOptions,
    ) -> Result<Relocalizer, InferenceError> {
        Relocalizer::new(model, options, false)
    }

    /// An offline relocalizer: frames are encoded as they come, all poses come from
    /// [`Relocalizer::finish`] (PoseNet: from [`Relocalizer::push`], as in streaming).
    pub fn offline(model: Arc<TrainedModel>, options: StreamOptions) -> Result<Relocalizer, InferenceError> {
        Relocalizer::new(model, options, true)
    }

    fn new(
        model: Arc<TrainedModel>,
        options: StreamOptions,
        offline: bool,
    ) -> Result<Relocalizer, InferenceError> {
        let window = options.window.unwrap_or_else(|| model.default_window());
        if window == 0 {
            return Err(InferenceError::Usage("window length must be at least 1".into()));
        }
        let skip = model.config.clip.skip.max(1);
        if model.is_sequence_model() && !offline && options.lag / skip >= window {
            return Err(InferenceError::Usage(format!(
                "lag {} needs a window of more than {} frames at clip.skip {skip} (window is {window})",
                options.lag,
                options.lag / skip
            )));
        }
        let view = pipeline::eval_view(&model.config);
        let stepper = if offline { None } else { model.lstm_stepper() };
        Ok(Relocalizer {
            model,
            options,
            offline,
            window,
            skip,
            view,
            stepper,
            spec: None,
            cache: VecDeque::new(),
            pushed: 0,
            timing: StepTiming::default(),
            next_emit: 0,
        })
    }

    /// The window `T` in use.
    pub fn window(&self) -> usize {
        self.window
    }

    /// The lag `L` in use (0 for PoseNet, whose poses never wait).
    pub fn lag(&self) -> usize {
        if self.model.is_sequence_model() {
            self.options.lag
        } else {
            0
        }
    }

    /// Frames pushed so far.
    pub fn frames_pushed(&self) -> usize {
        self.pushed
    }

    /// Where the time of the last [`Relocalizer::push`] went.
    pub fn last_step_timing(&self) -> StepTiming {
        self.timing
    }

    /// Adds the next frame of the stream; returns the estimate that became due (none during
    /// the first `L` frames of a stream, and none in offline mode for VidLoc).
    pub fn push(&mut self, frame: &InputFrame) -> Result<Option<Estimate>, InferenceError> {
        let features = self.encode(frame)?;
        let head_started = Instant::now();
        let estimate = self.add(features, frame.timestamp);
        self.timing.head_ms = ms_since(head_started);
        estimate
    }

    /// Caches the frame just encoded; the estimate that became due.
    fn add(&mut self, features: Vec<f32>, timestamp: f64) -> Result<Option<Estimate>, InferenceError> {
        let values = match (&self.model.network, &self.stepper) {
            (Network::VidLoc(net), Some(_)) => self.project(net, features),
            _ => features,
        };
        let index = self.pushed;
        if !self.model.is_sequence_model() {
            self.cache.clear();
        }
        self.cache.push_back(Cached {
            frame: index,
            timestamp,
            values,
        });
        self.pushed += 1;
        if !self.model.is_sequence_model() {
            self.next_emit = self.pushed;
            return self.posenet_estimate(index).map(Some);
        }
        if self.offline {
            return Ok(None);
        }
        if self.cache.capacity() <= self.window * self.skip {
            // Sized by the window on the first frame (not before: an idle relocalizer holds
            // nothing), so that the ring never regrows.
            self.cache
                .reserve_exact(self.window * self.skip + 1 - self.cache.len());
        }
        while self.cache.len() > self.window * self.skip {
            self.cache.pop_front();
        }
        if index < self.options.lag {
            return Ok(None);
        }
        let due = index - self.options.lag;
        self.next_emit = due + 1;
        self.sequence_estimate(due, index).map(Some)
    }

    /// Ends the stream: the estimates still due (streaming: the last `L` frames; offline: every
    /// frame), in frame order. The relocalizer then starts a new stream.
    pub fn finish(&mut self) -> Result<Vec<Estimate>, InferenceError> {
        let out = if !self.model.is_sequence_model() {
            Vec::new()
        } else if self.offline {
            self.offline_estimates()?
        } else {
            let last = self.pushed.saturating_sub(1);
            (self.next_emit..self.pushed)
                .map(|u| self.sequence_estimate(u, last))
                .collect::<Result<Vec<_>, _>>()?
        };
        self.cache.clear();
        self.spec = None;
        self.pushed = 0;
        self.next_emit = 0;
        Ok(out)
    }

    /// The backbone features of one frame (and the time of its first two stages).
    fn encode(&mut self, frame: &InputFrame) -> Result<Vec<f32>, InferenceError> {
        let started = Instant::now();
        let mode = self.model.config.data.input;
        let index = self.pushed;
        let size = match (mode.uses_color(), &frame.rgb, &frame.depth) {
            (true, Some(rgb), _) => (rgb.width, rgb.height),
            (false, _, Some(depth)) => (depth.width, depth.height),
            _ => {
                return Err(InferenceError::Usage(format!(
                    "frame {index} has no {} image, which the run's input mode {mode} needs",
                    if mode.uses_color() { "colour" } else { "depth" }
                )));
            }
        };
        if mode.uses_depth() && frame.depth.is_none() {
            return Err(InferenceError::Usage(format!(
                "frame {index} has no depth image, which the run's input mode {mode} needs"
            )));
        }
        let spec = match self.spec {
            Some((spec, first)) if first == size => spec,
            Some((_, first)) => {
                return Err(InferenceError::Usage(format!(
                    "frame {index} is {}x{} but the stream started with {}x{} frames",
                    size.0, size.1, first.0, first.1
                )));
            }
            None => {
                let spec = pipeline::store_spec_for_size(&self.model.config, size.0, size.1);
                self.spec = Some((spec, size));
                spec
            }
        };
        let stored = spec.fit(frame.rgb.as_ref(), frame.depth.as_ref());
        let mut no_rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let pixels = self.view.tensor(&stored, spec.mode, &mut no_rng);
        let [width, height] = self.model.config.data.crop;
        let input = Tensor::<4>::from_data(
            TensorData::new(pixels, [1, mode.channels(), height as usize, width as usize]),
            &self.model.device,
        );
        let backbone = match &self.model.network {
            Network::PoseNet(net) => &net.backbone,
            Network::VidLoc(net) => &net.backbone,
        };
        let backbone_started = Instant::now();
        let features = to_vec(backbone.forward(input));
        self.timing.prepare_ms = ms(backbone_started - started);
        self.timing.backbone_ms = ms_since(backbone_started);
        Ok(features)
    }

    /// The LSTM's input projection of one frame's features (`8H`).
    fn project(&self, net: &VidLoc, features: Vec<f32>) -> Vec<f32> {
        let dim = features.len();
        let x = Tensor::<2>::from_data(TensorData::new(features, [1, dim]), &self.model.device);
        to_vec(net.head.lstm().project_frames(x))
    }

    /// Seeds the device for dropout pass `pass` of frame `frame`.
    fn seed_pass(&self, frame: usize, pass: usize) {
        let n = self.options.mc_samples as u64;
        let seed = self
            .options
            .seed
            .wrapping_add((frame as u64).wrapping_mul(n))
            .wrapping_add(pass as u64);
        self.model.device.seed(seed);
    }

    /// PoseNet's estimate of the frame just pushed (the cache holds only it).
    fn posenet_estimate(&self, frame: usize) -> Result<Estimate, InferenceError> {
        let Network::PoseNet(net) = &self.model.network else {
            unreachable!("called for PoseNet runs only")
        };
        let cached = self.cache.back().expect("the frame just pushed");
        let dim = cached.values.len();
        let input = || {
            Tensor::<2>::from_data(
                TensorData::new(cached.values.clone(), [1, dim]),
                &self.model.device,
            )
        };
        let pose_of = |mode| {
            self.model
                .normalizer
                .pose(&to_vec(net.head.forward(input(), mode)))
        };
        let (pose, uncertainty) = if self.options.mc_samples == 0 {
            (pose_of(Stochastic::Off), Uncertainty::None)
        } else {
            let samples: Vec<CamToWorld> = (0..self.options.mc_samples)
                .map(|k| {
                    self.seed_pass(frame, k);
                    pose_of(Stochastic::On)
                })
                .collect();
            (average(&samples), Uncertainty::Samples(samples))
        };
        Ok(Estimate {
            frame,
            timestamp: cached.timestamp,
            pose,
            uncertainty,
        })
    }

    /// VidLoc's estimate of frame `due` from the window ending at the newest frame `≤ last` of
    /// `due`'s spacing.
    fn sequence_estimate(&self, due: usize, last: usize) -> Result<Estimate, InferenceError> {
        let Network::VidLoc(net) = &self.model.network else {
            unreachable!("called for VidLoc runs only")
        };
        let newest = due + (last - due) / self.skip * self.skip;
        let steps = (newest / self.skip + 1).min(self.window);
        let oldest = newest - (steps - 1) * self.skip;
        let position = (due - oldest) / self.skip;
        let first = self.cache.front().map_or(0, |c| c.frame);
        if oldest < first {
            unreachable!("the cache holds window · skip frames, enough for every due window");
        }
        let steps_in: Vec<&[f32]> = (oldest..=newest)
            .step_by(self.skip)
            .map(|f| self.cache[f - first].values.as_slice())
            .collect();
        let stepper = self.stepper.as_ref().expect("streaming VidLoc has a stepper");
        let row = stepper.output_at(&steps_in, position);
        let width = row.len();
        let device = &self.model.device;
        let step_output = |mode| {
            // Dropout draws its mask for the whole window, as the head's pass over the window
            // does, so that the emitted step gets the same mask; without dropout only the
            // emitted step goes through the output layer.
            let (values, rows, at) = match mode {
                Stochastic::On | Stochastic::Seeded(_) => {
                    let mut values = vec![0.0; steps * width];
                    values[position * width..(position + 1) * width].copy_from_slice(&row);
                    (values, steps, position)
                }
                Stochastic::Off => (row.clone(), 1, 0),
            };
            let input = TensorData::new(values, [1, rows, width]);
            let output = head_readout(net, Tensor::<3>::from_data(input, device), mode);
            let mut per_step: Vec<Vec<WindowOutput>> = vec![Vec::new(); rows];
            scatter_outputs(
                &output,
                &[(0..rows).collect()],
                &self.model.normalizer,
                &mut per_step,
            );
            per_step.swap_remove(at).pop().expect("one output per step")
        };
        let (pose, uncertainty) = if self.options.mc_samples == 0 {
            let output = step_output(Stochastic::Off);
            let pose = output.point();
            match output {
                WindowOutput::Pose(_) => (pose, Uncertainty::None),
                WindowOutput::Mixture(m) => (pose, Uncertainty::Mixture(m)),
            }
        } else {
            let samples: Vec<CamToWorld> = (0..self.options.mc_samples)
                .map(|k| {
                    self.seed_pass(due, k);
                    step_output(Stochastic::On).point()
                })
                .collect();
            (average(&samples), Uncertainty::Samples(samples))
        };
        Ok(Estimate {
            frame: due,
            timestamp: self.cache[due - first].timestamp,
            pose,
            uncertainty,
        })
    }

    /// Every cached frame's estimate by the offline protocol.
    fn offline_estimates(&self) -> Result<Vec<Estimate>, InferenceError> {
        let Network::VidLoc(net) = &self.model.network else {
            unreachable!("called for VidLoc runs only")
        };
        let n = self.cache.len();
        let values: Vec<f32> = self.cache.iter().flat_map(|c| c.values.iter().copied()).collect();
        let model = &self.model;
        let mut out: Vec<Estimate> = Vec::with_capacity(n);
        if self.options.mc_samples == 0 {
            let outputs = model.head_windows(net, &values, n, self.window, Stochastic::Off)?;
            let poses = model.average_poses(&outputs);
            for ((cached, pose), estimates) in self.cache.iter().zip(poses).zip(outputs) {
                let uncertainty = match estimates.into_iter().next() {
                    Some(WindowOutput::Mixture(m)) => Uncertainty::Mixture(m),
                    _ => Uncertainty::None,
                };
                out.push(Estimate {
                    frame: cached.frame,
                    timestamp: cached.timestamp,
                    pose,
                    uncertainty,
                });
            }
            return Ok(out);
        }
        let mut samples: Vec<Vec<CamToWorld>> = vec![Vec::new(); n];
        for pass in 0..self.options.mc_samples {
            model.device.seed(self.options.seed.wrapping_add(pass as u64));
            let outputs = model.head_windows(net, &values, n, self.window, Stochastic::On)?;
            for (frame, pose) in model.average_poses(&outputs).into_iter().enumerate() {
                samples[frame].push(pose);
            }
        }
        for (cached, s) in self.cache.iter().zip(samples) {
            out.push(Estimate {
                frame: cached.frame,
                timestamp: cached.timestamp,
                pose: average(&s),
                uncertainty: Uncertainty::Samples(s),
            });
        }
        Ok(out)
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn ms_since(t: Instant) -> f64 {
    ms(t.elapsed())
}
