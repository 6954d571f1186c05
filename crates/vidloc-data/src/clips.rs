//! Video clips: windows of frame indices inside one sequence.
//!
//! A clip never crosses a sequence boundary: every function here works on the length of one
//! sequence and returns indices into it. Training windows start every `stride` frames and take
//! every `skip`-th frame; evaluation windows ([`covering_windows`]) are contiguous and together
//! cover every frame exactly once, except that the last window is aligned to the end of the
//! sequence and so may overlap the one before it.

use crate::{DataError, Frame, Sequence};

/// How training clips are cut from a sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ClipSpec {
    /// Frames per clip (`T`).
    pub length: usize,
    /// Frames between the starts of consecutive clips.
    pub stride: usize,
    /// Step between consecutive frames of a clip (1 = consecutive frames).
    pub skip: usize,
}

impl ClipSpec {
    /// Frames of the sequence one clip spans: `(length − 1)·skip + 1`.
    pub fn span(&self) -> usize {
        (self.length.saturating_sub(1)) * self.skip + 1
    }
}

/// The clips a sequence of `seq_len` frames can give under `spec`, when the clip does not fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fit {
    /// `spec` fits: its windows as [`training_windows`] cuts them.
    Whole(ClipSpec),
    /// `spec` spans more frames than the sequence has: the longest clip with the same step that
    /// fits (fewer frames per clip; the step lowered to 1 where even two frames would not fit
    /// with it). A bidirectional head is trained on clips of several lengths as easily as on one
    /// (a batch holds one length), so a short chunk of a video is used, not dropped.
    Shortened(ClipSpec),
    /// Not even `min_length` frames: the sequence cannot give a clip.
    TooShort,
}

/// How a sequence of `seq_len` frames is cut under `spec` (see [`Fit`]); a clip has at least
/// `min_length` frames (≥ 1).
pub fn fit_clips(seq_len: usize, spec: &ClipSpec, min_length: usize) -> Fit {
    let min_length = min_length.max(1);
    if spec.span() <= seq_len {
        return Fit::Whole(*spec);
    }
    if seq_len < min_length || seq_len == 0 {
        return Fit::TooShort;
    }
    let skip = spec.skip.max(1);
    let length = (seq_len - 1) / skip + 1;
    let shortened = if length >= min_length.max(2) {
        ClipSpec { length, ..*spec }
    } else {
        ClipSpec {
            length: seq_len.min(spec.length),
            skip: 1,
            ..*spec
        }
    };
    Fit::Shortened(shortened)
}

fn clip_error(reason: String) -> DataError {
    DataError::Clip {
        what: "clip".to_string(),
        reason,
    }
}

/// The training windows of a sequence of `seq_len` frames: starts `0, stride, 2·stride, …` while
/// the window fits, frames `start, start + skip, …`.
pub fn training_windows(seq_len: usize, spec: &ClipSpec) -> Result<Vec<Vec<usize>>, DataError> {
    if spec.length == 0 || spec.stride == 0 || spec.skip == 0 {
        return Err(clip_error(format!(
            "clip length, stride and skip must be at least 1 (got length {}, stride {}, skip {})",
            spec.length, spec.stride, spec.skip
        )));
    }
    let span = spec.span();
    if span > seq_len {
        return Err(clip_error(format!(
            "clip of {} frames with skip {} spans {span} frames, longer than the sequence ({seq_len} frames)",
            spec.length, spec.skip
        )));
    }
    Ok((0..=seq_len - span)
        .step_by(spec.stride)
        .map(|start| (0..spec.length).map(|k| start + k * spec.skip).collect())
        .collect())
}

/// Contiguous windows of `length` frames covering all `seq_len` frames: starts
/// `0, length, 2·length, …`, the last one moved back to end at the last frame.
pub fn covering_windows(seq_len: usize, length: usize) -> Result<Vec<Vec<usize>>, DataError> {
    if length == 0 {
        return Err(clip_error("clip length must be at least 1".to_string()));
    }
    if length > seq_len {
        return Err(clip_error(format!(
            "clip length {length} is longer than the sequence ({seq_len} frames)"
        )));
    }
    let mut starts: Vec<usize> = (0..seq_len).step_by(length).collect();
    if let Some(last) = starts.last_mut() {
        *last = (*last).min(seq_len - length);
    }
    starts.dedup();
    Ok(starts.into_iter().map(|s| (s..s + length).collect()).collect())
}

/// Evaluation windows of `length` frames starting every `hop` frames (the last one moved back to
/// end at the last frame), and for every frame the one window whose estimate it takes: the window
/// in which it is most central, i.e. with the most context on its shorter side,
/// `min(k, length − 1 − k)` at position `k` (ties: the earlier window). A bidirectional head
/// sees `k` frames before and `length − 1 − k` after the frame, so the frames near a window's
/// ends are its least informed; with `hop < length` every frame away from the sequence ends is
/// read from a window that extends at least `(length − hop) / 2` frames to either side. The
/// paper's VidLoc runs such a sliding window over the video. `hop == length` gives
/// [`covering_windows`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SlidingWindows {
    /// Frame indices of each window.
    pub windows: Vec<Vec<usize>>,
    /// Per frame, `(window, position in window)` of the window it is read from.
    pub owner: Vec<(usize, usize)>,
}

/// See [`SlidingWindows`]; `hop` is clamped to `1..=length`.
pub fn sliding_windows(seq_len: usize, length: usize, hop: usize) -> Result<SlidingWindows, DataError> {
    if length == 0 {
        return Err(clip_error("clip length must be at least 1".to_string()));
    }
    if length > seq_len {
        return Err(clip_error(format!(
            "clip length {length} is longer than the sequence ({seq_len} frames)"
        )));
    }
    let hop = hop.clamp(1, length);
    let mut starts: Vec<usize> = (0..=seq_len - length).step_by(hop).collect();
    if starts.last() != Some(&(seq_len - length)) {
        starts.push(seq_len - length);
    }
    let mut owner = vec![(0, 0); seq_len];
    let mut best = vec![None; seq_len];
    for (w, &start) in starts.iter().enumerate() {
        for k in 0..length {
            let context = k.min(length - 1 - k);
            let frame = start + k;
            if best[frame].is_none_or(|b| context > b) {
                best[frame] = Some(context);
                owner[frame] = (w, k);
            }
        }
    }
    let windows = starts.into_iter().map(|s| (s..s + length).collect()).collect();
    Ok(SlidingWindows { windows, owner })
}

/// For evaluation windows from [`covering_windows`], which window provides the prediction of each
/// frame: `(window, position in window)` per frame, the earliest window owning a frame winning,
/// so each frame is reported exactly once.
pub fn covering_owners(windows: &[Vec<usize>], seq_len: usize) -> Vec<Option<(usize, usize)>> {
    let mut owner = vec![None; seq_len];
    for (w, win) in windows.iter().enumerate() {
        for (k, &i) in win.iter().enumerate() {
            if i < seq_len && owner[i].is_none() {
                owner[i] = Some((w, k));
            }
        }
    }
    owner
}

/// Training clips of a sequence as frame references; errors name the sequence.
pub fn sequence_clips<'a>(seq: &'a Sequence, spec: &ClipSpec) -> Result<Vec<Vec<&'a Frame>>, DataError> {
    let windows = training_windows(seq.frames.len(), spec).map_err(|e| name_sequence(e, seq))?;
    Ok(windows
        .into_iter()
        .map(|w| w.into_iter().map(|i| &seq.frames[i]).collect())
        .collect())
}

fn name_sequence(e: DataError, seq: &Sequence) -> DataError {
    match e {
        DataError::Clip { reason, .. } => DataError::Clip {
            what: format!("sequence {} ({})", seq.name, seq.split),
            reason,
        },
        other => other,
    }
}

/// Evaluation windows of a sequence (see [`covering_windows`]); errors name the sequence.
pub fn sequence_covering_windows(seq: &Sequence, length: usize) -> Result<Vec<Vec<usize>>, DataError> {
    covering_windows(seq.frames.len(), length).map_err(|e| name_sequence(e, seq))
}
