//! The relocalisation networks: a backbone and a head.
//!
//! * [`PoseNet`]: backbone + [`PoseNetHead`], one pose per image.
//! * [`VidLoc`]: the backbone applied to every frame of a clip, then a sequence head — the
//!   BiLSTM pose regressor ([`VidLocHead`]) or the mixture density variant ([`MixtureHead`]).
//! * [`Network`]: either, behind one interface the trainer and the predictor use. Both take clips
//!   `[batch, time, C, H, W]`; PoseNet treats every frame independently (training uses `T = 1`).
//!
//! Network translations are in normalised units: [`PoseNormalizer`] maps metres to
//! `(x − mean) / scale` with the training split's statistics for targets and back for predictions.

use burn::module::Module;
use burn::prelude::*;
use vidloc_data::PoseStats;
use vidloc_geometry::{CamToWorld, Pose, Quat};

use crate::backbone::{Backbone, BackboneConfig};
use crate::config::{ModelConfig, ModelKind};
use crate::heads::{MixtureHead, MixtureParams, POSE_DIM, PoseNetHead, Stochastic, VidLocHead};
use crate::lstm::FusedBiLstm;

/// PoseNet: a CNN regressing one pose per image.
#[derive(Module, Debug)]
pub struct PoseNet {
    pub backbone: Backbone,
    pub head: PoseNetHead,
}

impl PoseNet {
    /// - `images`: `[batch, channels, height, width]`
    /// - returns `[batch, 7]`: normalised translation, unit quaternion (`w, x, y, z`).
    pub fn forward(&self, images: Tensor<4>, mode: Stochastic) -> Tensor<2> {
        self.head.forward(self.backbone.forward(images), mode)
    }
}

/// The two sequence heads of VidLoc.
// One value per model, so the size difference of the variants costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Module, Debug)]
pub enum SequenceHead {
    /// One pose per time step.
    Pose(VidLocHead),
    /// A Gaussian mixture per time step.
    Mixture(MixtureHead),
}

/// What a sequence model outputs per time step.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum SequenceOutput {
    /// `[batch, time, 7]`.
    Pose(Tensor<3>),
    /// Mixture parameters (shapes in [`MixtureParams`]).
    Mixture(MixtureParams),
}

impl SequenceOutput {
    /// A single pose per step `[batch, time, 7]`: the regressed pose, or the dominant
    /// component's mean for a mixture.
    pub fn point_estimate(&self) -> Tensor<3> {
        match self {
            SequenceOutput::Pose(p) => p.clone(),
            SequenceOutput::Mixture(m) => m.dominant_mean(),
        }
    }
}

/// VidLoc: per-frame CNN features, bidirectional LSTM over the clip, per-step output.
#[derive(Module, Debug)]
pub struct VidLoc {
    pub backbone: Backbone,
    pub head: SequenceHead,
}

impl VidLoc {
    /// Frame features of a clip.
    ///
    /// - `clips`: `[batch, time, channels, height, width]`, reshaped to
    ///   `[batch·time, channels, height, width]` for the backbone
    /// - returns `[batch, time, features]`
    pub fn features(&self, clips: Tensor<5>) -> Tensor<3> {
        let [batch, time, channels, height, width] = clips.dims();
        let features = self
            .backbone
            .forward(clips.reshape([batch * time, channels, height, width]));
        let [_, dim] = features.dims();
        features.reshape([batch, time, dim])
    }

    /// - `clips`: `[batch, time, channels, height, width]`
    /// - returns per-step poses `[batch, time, 7]` or mixture parameters
    pub fn forward(&self, clips: Tensor<5>, mode: Stochastic) -> SequenceOutput {
        let features = self.features(clips);
        match &self.head {
            SequenceHead::Pose(head) => SequenceOutput::Pose(head.forward(features, mode)),
            SequenceHead::Mixture(head) => SequenceOutput::Mixture(head.forward(features, mode)),
        }
    }
}

/// Any of the trainable networks.
#[allow(clippy::large_enum_variant)]
#[derive(Module, Debug)]
pub enum Network {
    PoseNet(PoseNet),
    VidLoc(VidLoc),
}

impl Network {
    /// A freshly initialised network (seed the device first for reproducible weights).
    pub fn new(config: &ModelConfig, in_channels: usize, device: &Device) -> Network {
        let backbone = Backbone::new(
            &BackboneConfig {
                kind: config.backbone_kind(),
                in_channels,
            },
            device,
        );
        Network::from_backbone(config, backbone, device)
    }

    /// A network with the given (possibly pretrained) backbone and a fresh head.
    pub fn from_backbone(config: &ModelConfig, backbone: Backbone, device: &Device) -> Network {
        let backbone = backbone.with_grid(config.feature_grid);
        let features = backbone.out_dim();
        let (hidden, dropout) = (config.hidden_size, config.dropout);
        match config.kind {
            ModelKind::PoseNet => Network::PoseNet(PoseNet {
                backbone,
                head: PoseNetHead::new(features, dropout, device),
            }),
            ModelKind::VidLoc => Network::VidLoc(VidLoc {
                backbone,
                head: SequenceHead::Pose(VidLocHead::new(features, hidden, dropout, device)),
            }),
            ModelKind::VidLocMdn => Network::VidLoc(VidLoc {
                backbone,
                head: SequenceHead::Mixture(MixtureHead::new(
                    features,
                    hidden,
                    config.mixture_components,
                    dropout,
                    device,
                )),
            }),
        }
    }

    /// The per-frame CNN.
    pub fn backbone(&self) -> &Backbone {
        match self {
            Network::PoseNet(net) => &net.backbone,
            Network::VidLoc(net) => &net.backbone,
        }
    }

    /// - `clips`: `[batch, time, channels, height, width]` (PoseNet: every frame on its own)
    /// - returns per-step output, poses `[batch, time, 7]` or a mixture
    pub fn forward(&self, clips: Tensor<5>, mode: Stochastic) -> SequenceOutput {
        match self {
            Network::PoseNet(net) => {
                let [batch, time, channels, height, width] = clips.dims();
                let poses = net.forward(clips.reshape([batch * time, channels, height, width]), mode);
                SequenceOutput::Pose(poses.reshape([batch, time, POSE_DIM]))
            }
            Network::VidLoc(net) => net.forward(clips, mode),
        }
    }
}

/// Maps poses between metres/quaternions and the network's normalised 7-vectors.
///
/// Translations are centred on the training mean and divided by **one isotropic scale**, the
/// root mean square of the per-axis standard deviations of `pose_stats.json`. Dividing each axis
/// by its own deviation would inflate an axis with little spread — the camera height of a
/// hand-held walk varies by centimetres — until its unpredictable jitter dominated the
/// Euclidean translation loss; one scale keeps the loss proportional to the error in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseNormalizer {
    pub stats: PoseStats,
}

impl PoseNormalizer {
    /// Metres per normalised translation unit (1 if the positions have no spread).
    pub fn scale(&self) -> f64 {
        let s = (self.stats.std.iter().map(|v| v * v).sum::<f64>() / 3.0).sqrt();
        if s > 0.0 && s.is_finite() { s } else { 1.0 }
    }

    /// The network target of a ground-truth pose: `(t − mean)/scale` and the canonical (`w ≥ 0`)
    /// unit quaternion `w, x, y, z`.
    pub fn target(&self, pose: &CamToWorld) -> [f32; POSE_DIM] {
        let (p, m, s) = (pose.position(), self.stats.mean, self.scale());
        let q = pose.orientation().canonical().to_wxyz();
        let t = |k: usize| ((p[k] - m[k]) / s) as f32;
        [
            t(0),
            t(1),
            t(2),
            q[0] as f32,
            q[1] as f32,
            q[2] as f32,
            q[3] as f32,
        ]
    }

    /// The camera-to-world pose of a network output (translation de-normalised to metres,
    /// quaternion re-normalised; a degenerate quaternion becomes the identity rotation).
    pub fn pose(&self, output: &[f32]) -> CamToWorld {
        let (m, s) = (self.stats.mean, self.scale());
        let t = std::array::from_fn(|k| output[k] as f64 * s + m[k]);
        CamToWorld(Pose::new(self.quaternion(&output[3..7]), t))
    }

    /// The unit quaternion of four network outputs `w, x, y, z`.
    pub fn quaternion(&self, wxyz: &[f32]) -> Quat {
        Quat::from_wxyz(wxyz[0] as f64, wxyz[1] as f64, wxyz[2] as f64, wxyz[3] as f64)
            .unwrap_or(Quat::IDENTITY)
    }

    /// Metres per normalised unit on each axis, for de-normalising σ.
    pub fn translation_scale(&self) -> [f64; 3] {
        [self.scale(); 3]
    }
}

/// VidLoc's sequence head on precomputed frame features.
///
/// - `features`: `[batch, time, features]`
/// - returns per-step poses `[batch, time, 7]` or mixture parameters
pub fn head_forward(net: &VidLoc, features: Tensor<3>, mode: Stochastic) -> SequenceOutput {
    match &net.head {
        SequenceHead::Pose(head) => SequenceOutput::Pose(head.forward(features, mode)),
        SequenceHead::Mixture(head) => SequenceOutput::Mixture(head.forward(features, mode)),
    }
}

/// VidLoc's head after the BiLSTM (dropout and the per-step output layer).
///
/// - `lstm_output`: `[batch, time, 2H]`
/// - returns poses `[batch, time, 7]` or mixture parameters
pub fn head_readout(net: &VidLoc, lstm_output: Tensor<3>, mode: Stochastic) -> SequenceOutput {
    match &net.head {
        SequenceHead::Pose(head) => SequenceOutput::Pose(head.readout(lstm_output, mode)),
        SequenceHead::Mixture(head) => SequenceOutput::Mixture(head.readout(lstm_output, mode)),
    }
}

impl SequenceHead {
    /// The BiLSTM both heads start with.
    pub fn lstm(&self) -> &FusedBiLstm {
        match self {
            SequenceHead::Pose(head) => &head.lstm,
            SequenceHead::Mixture(head) => &head.lstm,
        }
    }
}
