//! Per-frame pose logs in the TUM RGB-D trajectory format, `timestamp tx ty tz qx qy qz qw`
//! (camera-to-world, quaternion scalar last), which `evo` and the TUM tools read. Frames without
//! an estimate are omitted, as those tools expect.

use std::path::Path;

use vidloc_geometry::{CamToWorld, Pose, Quat};

use crate::atomic::write_atomic;
use crate::{EvalError, SequenceResult};

/// Write `(timestamp, pose)` pairs as a TUM trajectory, atomically.
pub fn write_tum(path: &Path, poses: &[(f64, CamToWorld)]) -> Result<(), EvalError> {
    write_atomic(path, |w| {
        writeln!(w, "{TUM_HEADER}")?;
        for (t, pose) in poses {
            writeln!(w, "{}", tum_line(*t, pose))?;
        }
        Ok(())
    })
}

/// The TUM header line `# timestamp tx ty tz qx qy qz qw`.
pub const TUM_HEADER: &str = "# timestamp tx ty tz qx qy qz qw";

/// One line of a TUM trajectory (no newline): `timestamp tx ty tz qx qy qz qw`, canonical
/// quaternion.
pub fn tum_line(t: f64, pose: &CamToWorld) -> String {
    let p = pose.position();
    let q = pose.orientation().canonical().to_xyzw();
    format!(
        "{t:.6} {:.9} {:.9} {:.9} {:.9} {:.9} {:.9} {:.9}",
        p[0], p[1], p[2], q[0], q[1], q[2], q[3]
    )
}

/// Write the estimates of one sequence (frames without one are left out).
pub fn write_estimates_tum(path: &Path, seq: &SequenceResult) -> Result<(), EvalError> {
    let poses: Vec<_> = seq
        .frames
        .iter()
        .filter_map(|f| f.estimate.map(|e| (f.timestamp, e)))
        .collect();
    write_tum(path, &poses)
}

/// Write the ground truth of one sequence.
pub fn write_truth_tum(path: &Path, seq: &SequenceResult) -> Result<(), EvalError> {
    let poses: Vec<_> = seq.frames.iter().map(|f| (f.timestamp, f.truth)).collect();
    write_tum(path, &poses)
}

/// Seconds between the end of one sequence and the start of the next in a concatenated log.
pub const SEQUENCE_GAP_S: f64 = 100.0;

/// Per sequence, the offset added to its timestamps in a concatenated log: the first sequence
/// keeps its times, each next one starts [`SEQUENCE_GAP_S`] after the previous one's last frame,
/// so timestamps increase strictly over the whole scene.
pub fn concatenation_offsets(seqs: &[SequenceResult]) -> Vec<f64> {
    let mut offsets = Vec::with_capacity(seqs.len());
    let mut end: Option<f64> = None;
    for s in seqs {
        let first = s.frames.first().map_or(0.0, |f| f.timestamp);
        let last = s.frames.last().map_or(first, |f| f.timestamp);
        let offset = end.map_or(0.0, |e| e + SEQUENCE_GAP_S - first);
        offsets.push(offset);
        end = Some(last + offset);
    }
    offsets
}

/// The ground truth (`truth`) or the estimates of every sequence in one log, in order, with the
/// timestamps of [`concatenation_offsets`] (frames without an estimate are left out).
pub fn concatenated(seqs: &[SequenceResult], truth: bool) -> Vec<(f64, CamToWorld)> {
    seqs.iter()
        .zip(concatenation_offsets(seqs))
        .flat_map(|(s, offset)| {
            s.frames.iter().filter_map(move |f| {
                let pose = if truth { Some(f.truth) } else { f.estimate };
                pose.map(|p| (f.timestamp + offset, p))
            })
        })
        .collect()
}

/// Read a TUM trajectory. Blank lines and `#` comments are skipped.
pub fn read_tum(path: &Path) -> Result<Vec<(f64, CamToWorld)>, EvalError> {
    let text = std::fs::read_to_string(path).map_err(|e| EvalError::io(path, e))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |message: String| EvalError::Parse {
            path: path.to_path_buf(),
            line: i + 1,
            message,
        };
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|s| s.parse::<f64>().map_err(|_| bad(format!("not a number: {s:?}"))))
            .collect::<Result<_, _>>()?;
        if v.len() != 8 {
            return Err(bad(format!(
                "expected 8 values (timestamp tx ty tz qx qy qz qw), found {}",
                v.len()
            )));
        }
        let q = Quat::from_xyzw(v[4], v[5], v[6], v[7]).map_err(|e| bad(e.to_string()))?;
        out.push((v[0], CamToWorld(Pose::new(q, [v[1], v[2], v[3]]))));
    }
    Ok(out)
}

#[cfg(test)]
mod concatenation_tests {
    use super::*;
    use crate::FrameResult;

    fn seq(name: &str, times: &[f64], answered: &[bool]) -> SequenceResult {
        let pose = |x: f64| CamToWorld(Pose::new(Quat::IDENTITY, [x, 0.0, 0.0]));
        SequenceResult {
            sequence: name.into(),
            frames: times
                .iter()
                .zip(answered)
                .enumerate()
                .map(|(i, (&t, &a))| FrameResult {
                    index: i,
                    timestamp: t,
                    truth: pose(t),
                    estimate: a.then(|| pose(t + 1.0)),
                })
                .collect(),
        }
    }

    #[test]
    fn concatenated_logs_are_monotonic_with_a_gap_between_sequences() {
        let seqs = [
            seq("a", &[0.0, 0.2, 0.4], &[true, true, true]),
            seq("b", &[0.0, 0.2, 0.4, 0.6], &[true, false, true, true]),
            seq("c", &[5.0, 5.2], &[true, true]),
        ];
        assert_eq!(concatenation_offsets(&seqs), vec![0.0, 100.4, 201.0 - 5.0]);
        let gt = concatenated(&seqs, true);
        let est = concatenated(&seqs, false);
        assert_eq!(gt.len(), 9);
        assert_eq!(est.len(), 8, "the frame without an estimate is left out");
        assert!(gt.windows(2).all(|w| w[1].0 > w[0].0), "strictly increasing");
        // Across a boundary the step is the gap; within a sequence the original step.
        assert!((gt[3].0 - gt[2].0 - SEQUENCE_GAP_S).abs() < 1e-9);
        assert!((gt[8].0 - gt[7].0 - 0.2).abs() < 1e-9);
        // Each estimate keeps its ground-truth frame's timestamp (evo associates by time).
        for (t, p) in &est {
            let g = gt
                .iter()
                .find(|(tg, _)| (tg - t).abs() < 1e-9)
                .expect("same timestamp");
            assert!((p.position()[0] - g.1.position()[0] - 1.0).abs() < 1e-9);
        }
    }
}
