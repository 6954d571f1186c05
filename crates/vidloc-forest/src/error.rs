//! Why training, loading a model or localizing a frame failed.

use std::path::PathBuf;

/// Errors of the forest crate. Every variant about a file names it.
#[derive(Debug, thiserror::Error)]
pub enum ForestError {
    /// Reading or writing a file failed.
    #[error("cannot {action} {}: {error}", path.display())]
    Io {
        action: &'static str,
        path: PathBuf,
        error: std::io::Error,
    },
    /// The file does not start with the model magic bytes.
    #[error("{}: not a vidloc SCoRe forest model (wrong magic bytes)", path.display())]
    BadMagic { path: PathBuf },
    /// The model was written by an incompatible version of the format.
    #[error("{}: model format version {found} is not supported (this build reads version {supported})", path.display())]
    UnsupportedVersion {
        path: PathBuf,
        found: u32,
        supported: u32,
    },
    /// The file ends before the model does.
    #[error("{}: model file is truncated (needed {needed} more bytes at byte offset {offset})", path.display())]
    Truncated {
        path: PathBuf,
        offset: usize,
        needed: usize,
    },
    /// The bytes parse but do not describe a valid forest.
    #[error("{}: corrupt model: {reason}", path.display())]
    Corrupt { path: PathBuf, reason: String },
    /// An image of unusable size.
    #[error("image size {width}×{height} is not supported (1..=65535 per side)")]
    ImageSize { width: usize, height: usize },
    /// Buffers that do not match the stated image size.
    #[error("image {width}×{height} needs {} depth values and {} colour bytes, got {depth} and {rgb}", width * height, 3 * width * height)]
    ImageBuffers {
        width: usize,
        height: usize,
        depth: usize,
        rgb: usize,
    },
    /// A training parameter that cannot work.
    #[error("invalid forest configuration: {0}")]
    InvalidConfig(String),
    /// No frame to train on.
    #[error("no training frames")]
    NoTrainingFrames,
    /// Reading the dataset failed (the data crate's error names the file).
    #[error(transparent)]
    Data(#[from] vidloc_data::DataError),
    /// A frame of an RGB-D method has no depth image.
    #[error("{}: frame has no depth image; the SCoRe forest needs RGB-D data", color.display())]
    MissingDepth { color: PathBuf },
    /// The dataset does not say how its depth camera projects.
    #[error("{}: dataset has no depth intrinsics (7-Scenes, TUM and synthetic scenes have them)", root.display())]
    NoDepthIntrinsics { root: PathBuf },
    /// A frame of another size than the model was trained on.
    #[error(
        "frame is {width}×{height}, but the forest was trained on {expected_width}×{expected_height} frames \
         (its camera intrinsics are for that size)"
    )]
    FrameSize {
        width: usize,
        height: usize,
        expected_width: u32,
        expected_height: u32,
    },
    /// A depth image whose size differs from the depth intrinsics.
    #[error("{}: depth image is {width}×{height}, but the depth intrinsics are for {expected_width}×{expected_height}", path.display())]
    DepthSize {
        path: PathBuf,
        width: u32,
        height: u32,
        expected_width: u32,
        expected_height: u32,
    },
}
