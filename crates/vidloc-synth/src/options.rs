//! What a run is asked to produce, and what it reports back.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::SynthError;

/// Options of one generation run. Read from TOML (the demo's plan, `[synth]`), `seed` and
/// `force` may be left out (0 and false).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SynthOptions {
    /// Seed of every random choice (trajectories, appearance, sensor noise).
    #[serde(default)]
    pub seed: u64,
    /// Number of sequences (at least 2: the last third, at least one, is the test split).
    pub sequences: usize,
    /// Frames per sequence.
    pub frames: usize,
    /// Image size in pixels.
    pub width: u32,
    pub height: u32,
    /// Frames per second of the recording (the walker's speed is in metres per second, so a
    /// lower rate covers more of the scene in the same number of frames).
    pub frame_rate_hz: f64,
    /// Add per-frame sensor noise to the colour images.
    pub sensor_noise: bool,
    /// Replace an existing non-empty output directory (only one that holds a `scene.json`). Not
    /// written to scene.json: how a scene was written is not part of what it is (a forced rerun
    /// gives the same bytes as the first run).
    #[serde(default, skip_serializing)]
    pub force: bool,
}

impl Default for SynthOptions {
    fn default() -> Self {
        SynthOptions {
            seed: 0,
            sequences: 4,
            frames: 300,
            width: 160,
            height: 120,
            frame_rate_hz: 30.0,
            sensor_noise: true,
            force: false,
        }
    }
}

/// Largest number of frames per sequence (a million frames at 30 Hz is over nine hours).
const MAX_FRAMES: usize = 1_000_000;
/// Largest number of sequences (`seq-NN` names stay short and split files readable).
const MAX_SEQUENCES: usize = 999;

impl SynthOptions {
    /// Checks the ranges, with a message naming the option.
    pub fn validate(&self) -> Result<(), SynthError> {
        if !(2..=MAX_SEQUENCES).contains(&self.sequences) {
            return Err(SynthError::Options(format!(
                "--sequences must be between 2 and {MAX_SEQUENCES} (one or more train and test sequences), got {}",
                self.sequences
            )));
        }
        if !(1..=MAX_FRAMES).contains(&self.frames) {
            return Err(SynthError::Options(format!(
                "--frames must be between 1 and {MAX_FRAMES}, got {}",
                self.frames
            )));
        }
        if !(self.frame_rate_hz.is_finite() && (1.0..=1000.0).contains(&self.frame_rate_hz)) {
            return Err(SynthError::Options(format!(
                "--fps must be between 1 and 1000, got {}",
                self.frame_rate_hz
            )));
        }
        Ok(())
    }

    /// Number of test sequences: the last third, rounded, at least one.
    pub fn test_sequences(&self) -> usize {
        ((self.sequences as f64 / 3.0).round() as usize).clamp(1, self.sequences - 1)
    }
}

/// What a finished run produced.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SynthReport {
    /// The dataset directory.
    pub out: PathBuf,
    /// Frames rendered and written.
    pub frames: usize,
    /// Sequence numbers in each split.
    pub train_sequences: Vec<u32>,
    pub test_sequences: Vec<u32>,
    /// Frames whose view is pixel-identical to a view in a twin room.
    pub aliased_frames: usize,
    /// Wall-clock time of rendering and writing the frames, and the resulting rate.
    pub render_seconds: f64,
    pub frames_per_second: f64,
}
