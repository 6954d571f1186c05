//! A frame's estimate from the chosen trajectory: its chosen hypothesis, or, in a gap of at
//! most `bridge_frames` frames between two choices, the pose interpolated between them (linear
//! in position, SLERP in rotation, by the frame's place in the gap; at the walking speeds the
//! prior describes, a few frames are close to a straight line). Frames in longer gaps, or
//! before the first or after the last choice, have no estimate: they count as failures.

use vidloc_geometry::CamToWorld;

use super::Candidate;

/// Where a frame's temporal estimate came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TemporalSource {
    /// The frame's hypothesis of this index (0: RANSAC's winner when it was accepted).
    Chosen(usize),
    /// Interpolated across a short gap.
    Bridged,
    /// No estimate.
    None,
}

/// A frame's pose from the temporal model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TemporalEstimate {
    /// Camera-to-world pose, if any.
    pub pose: Option<CamToWorld>,
    /// How it was found.
    pub source: TemporalSource,
}

/// Frame `t`'s estimate on `path` (each frame's chosen hypothesis of `frames`, or none).
pub(super) fn estimate(
    frames: &[Vec<Candidate>],
    path: &[Option<usize>],
    t: usize,
    bridge_frames: usize,
) -> TemporalEstimate {
    if let Some(h) = path[t] {
        return TemporalEstimate {
            pose: Some(frames[t][h].pose),
            source: TemporalSource::Chosen(h),
        };
    }
    let none = TemporalEstimate {
        pose: None,
        source: TemporalSource::None,
    };
    let before = (t.saturating_sub(bridge_frames)..t)
        .rev()
        .find_map(|a| path[a].map(|h| (a, h)));
    let Some((a, ha)) = before else {
        return none;
    };
    let last = (a + bridge_frames + 1).min(path.len() - 1);
    let after = (t + 1..=last).find_map(|b| path[b].map(|h| (b, h)));
    let Some((b, hb)) = after else {
        return none;
    };
    let s = (t - a) as f64 / (b - a) as f64;
    TemporalEstimate {
        pose: Some(CamToWorld(
            frames[a][ha].pose.0.interpolate(&frames[b][hb].pose.0, s),
        )),
        source: TemporalSource::Bridged,
    }
}
