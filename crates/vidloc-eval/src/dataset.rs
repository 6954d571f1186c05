//! From a [`Dataset`] and a method's per-frame estimates to the evaluation's inputs: the left
//! half of a Table-1 row ([`scene_info`]) and [`SequenceResult`]s pairing estimates with ground
//! truth frame by frame.

use vidloc_data::summary::SpatialExtent;
use vidloc_data::{Dataset, Sequence, Split};
use vidloc_geometry::CamToWorld;

use crate::{EvalError, FrameResult, MethodResult, SceneInfo, SequenceResult};

/// Scene name, split sizes and the spatial extent of all ground-truth camera positions, in the
/// dataset's unit.
pub fn scene_info(dataset: &Dataset) -> SceneInfo {
    let extent = SpatialExtent::of(
        Split::ALL
            .iter()
            .flat_map(|s| dataset.frames(*s))
            .map(|f| f.pose.position()),
    );
    SceneInfo {
        name: dataset.name.clone(),
        train_frames: dataset.frame_count(Split::Train),
        test_frames: dataset.frame_count(Split::Test),
        extent_m: extent.map(|e| e.size()).unwrap_or([0.0; 3]),
        units: dataset.units,
    }
}

/// Pair one estimate per frame (in frame order) with the ground truth of `seq`.
pub fn sequence_result(
    seq: &Sequence,
    estimates: &[Option<CamToWorld>],
) -> Result<SequenceResult, EvalError> {
    if estimates.len() != seq.frames.len() {
        return Err(EvalError::Invalid(format!(
            "sequence {}: {} frames but {} estimates",
            seq.name,
            seq.frames.len(),
            estimates.len()
        )));
    }
    Ok(SequenceResult {
        sequence: seq.name.clone(),
        frames: seq
            .frames
            .iter()
            .zip(estimates)
            .map(|(f, e)| FrameResult {
                index: f.index,
                timestamp: f.timestamp,
                truth: f.pose,
                estimate: *e,
            })
            .collect(),
    })
}

/// A method's results on every sequence of `split`, from a function giving one sequence's
/// estimates.
pub fn method_result<E>(
    name: &str,
    dataset: &Dataset,
    split: Split,
    mut estimate: impl FnMut(&Sequence) -> Result<Vec<Option<CamToWorld>>, E>,
) -> Result<MethodResult, E>
where
    E: From<EvalError>,
{
    let mut sequences = Vec::new();
    for seq in dataset.sequences(split) {
        let est = estimate(seq)?;
        sequences.push(sequence_result(seq, &est)?);
    }
    Ok(MethodResult {
        method: name.to_string(),
        sequences,
    })
}
