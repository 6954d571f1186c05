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
