//! The 7-Scenes `pose.txt` format: a 4×4 camera-to-world matrix, four rows of four numbers.

use std::path::Path;

use vidloc_geometry::{CamToWorld, Mat4, Pose};

use crate::DataError;
use crate::text::{content_lines, parse_finite, read_to_string};

/// Tolerance on `max |RᵀR − I|` for `pose.txt` rotation blocks. KinectFusion's 7-Scenes poses
/// drift from orthonormal by about 1e-4 already in the first frames of a sequence (up to 1.5e-4 in
/// the stairs sample), so the geometry crate's default of 1e-4 would refuse real data; 1e-2
/// accepts that drift and still rejects scaled, sheared or arbitrary matrices. The quaternion
/// stored is the nearest unit quaternion.
pub const POSE_TXT_TOLERANCE: f64 = 1e-2;

/// Reads a `pose.txt`: 16 finite numbers (whitespace separated, CRLF tolerated), validated as a
/// rigid camera-to-world transform (within [`POSE_TXT_TOLERANCE`]).
pub fn read_pose_txt(path: &Path) -> Result<CamToWorld, DataError> {
    let text = read_to_string(path)?;
    let mut values = Vec::with_capacity(16);
    let mut last_line = 1;
    let mut first_bad_row = None;
    for (line, content) in content_lines(&text, false) {
        last_line = line;
        let fields: Vec<&str> = content.split_whitespace().collect();
        if fields.len() != 4 && first_bad_row.is_none() {
            first_bad_row = Some(line);
        }
        for f in fields {
            values.push(parse_finite(path, line, f, "pose value")?);
        }
    }
    if values.len() != 16 {
        let line = first_bad_row.unwrap_or(last_line);
        return Err(DataError::line(
            path,
            line,
            format!("pose has {} values, expected 16", values.len()),
        ));
    }
    let m: Mat4 = std::array::from_fn(|r| std::array::from_fn(|c| values[4 * r + c]));
    let pose = Pose::from_matrix4_tol(&m, POSE_TXT_TOLERANCE)
        .map_err(|e| DataError::file(path, format!("pose is not a rigid transform: {e}")))?;
    Ok(CamToWorld(pose))
}
