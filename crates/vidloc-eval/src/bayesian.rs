//! Bayesian PoseNet (Kendall & Cipolla 2016): the pose of a frame is the mean of N Monte-Carlo
//! dropout samples — the arithmetic mean of the positions and the eigenvector mean of the
//! quaternions (sign-blind, unlike averaging components) — and the spread of the samples is the
//! model-uncertainty estimate.

use vidloc_geometry::{CamToWorld, Pose, mean_quaternion, mean_translation, rotation_error_deg};

/// The aggregate of one frame's MC-dropout samples.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct McEstimate {
    /// Mean pose.
    pub pose: CamToWorld,
    /// Per-axis sample variance of the position about the mean (m², divided by N).
    pub translation_var: [f64; 3],
    /// Root-mean-square angle between the samples and the mean orientation, degrees (`None`
    /// when the sampler reports only the translation spread).
    pub rotation_std_deg: Option<f64>,
    /// Number of samples.
    pub samples: usize,
}

/// Aggregate MC-dropout samples of one frame; `None` when there are none.
pub fn aggregate_samples(samples: &[CamToWorld]) -> Option<McEstimate> {
    let ts: Vec<_> = samples.iter().map(|p| p.position()).collect();
    let qs: Vec<_> = samples.iter().map(|p| p.orientation()).collect();
    let t = mean_translation(&ts)?;
    let q = mean_quaternion(&qs)?;
    let n = samples.len() as f64;
    let translation_var = std::array::from_fn(|a| ts.iter().map(|p| (p[a] - t[a]).powi(2)).sum::<f64>() / n);
    let rotation_std_deg = (qs
        .iter()
        .map(|qi| rotation_error_deg(*qi, q).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    Some(McEstimate {
        pose: CamToWorld(Pose::new(q, t)),
        translation_var,
        rotation_std_deg: Some(rotation_std_deg),
        samples: samples.len(),
    })
}
