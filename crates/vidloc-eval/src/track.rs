//! The per-frame results every method produces: for each test frame its ground truth and the
//! method's estimate, if it produced one (the SCoRe Forest may reject a frame; networks never do).

use vidloc_geometry::{CamToWorld, FrameError, frame_error};

/// One test frame: ground truth and (optionally) the method's estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameResult {
    /// Frame number within its sequence.
    pub index: usize,
    /// Seconds since the sequence start.
    pub timestamp: f64,
    /// Ground-truth camera-to-world pose.
    pub truth: CamToWorld,
    /// The method's estimate; `None` when it gave none for this frame.
    pub estimate: Option<CamToWorld>,
}

impl FrameResult {
    /// Error of the estimate, `None` without an estimate.
    pub fn error(&self) -> Option<FrameError> {
        self.estimate.as_ref().map(|e| frame_error(e, &self.truth))
    }
}

/// The frames of one sequence, in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct SequenceResult {
    /// Sequence name, e.g. `seq-03`.
    pub sequence: String,
    /// Frames in time order.
    pub frames: Vec<FrameResult>,
}

impl SequenceResult {
    /// Frame timestamps in order.
    pub fn timestamps(&self) -> Vec<f64> {
        self.frames.iter().map(|f| f.timestamp).collect()
    }
    /// Estimates in order.
    pub fn estimates(&self) -> Vec<Option<CamToWorld>> {
        self.frames.iter().map(|f| f.estimate).collect()
    }
    /// The same frames with other estimates (same length as `frames`).
    pub fn with_estimates(&self, estimates: &[Option<CamToWorld>]) -> SequenceResult {
        assert_eq!(estimates.len(), self.frames.len(), "one estimate per frame");
        SequenceResult {
            sequence: self.sequence.clone(),
            frames: self
                .frames
                .iter()
                .zip(estimates)
                .map(|(f, e)| FrameResult { estimate: *e, ..*f })
                .collect(),
        }
    }
}

/// Everything one method produced on one scene's test split.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodResult {
    /// Display name, e.g. `PoseNet`, `Smoothing baseline`.
    pub method: String,
    /// One entry per test sequence.
    pub sequences: Vec<SequenceResult>,
}

impl MethodResult {
    /// Errors of every frame with an estimate, over all sequences.
    pub fn errors(&self) -> Vec<FrameError> {
        self.frames().filter_map(|f| f.error()).collect()
    }
    /// All frames over all sequences.
    pub fn frames(&self) -> impl Iterator<Item = &FrameResult> {
        self.sequences.iter().flat_map(|s| s.frames.iter())
    }
    /// A file-system friendly form of the method name (`Bayesian PoseNet` → `bayesian-posenet`).
    pub fn slug(&self) -> String {
        slug(&self.method)
    }
}

/// Lower-case ASCII letters, digits and `-`, for file and directory names.
pub fn slug(name: &str) -> String {
    let mut out = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') && !out.is_empty() {
            out.push('-');
        }
    }
    while out.ends_with('-') {
        out.pop();
    }
    if out.is_empty() { "method".into() } else { out }
}
