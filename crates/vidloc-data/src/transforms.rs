//! `transforms.json` (instant-ngp / nerfstudio / NeRF-synthetic):
//!
//! ```text
//! { "fl_x": 500, "fl_y": 500, "cx": 320, "cy": 240, "w": 640, "h": 480,   (or "camera_angle_x")
//!   "frames": [ { "file_path": "images/frame_00001.png",
//!                 "transform_matrix": [[…4 numbers…], [...], [...], [0, 0, 0, 1]] }, … ] }
//! ```
//!
//! `file_path` is relative to the JSON file's folder; a path without an extension that does not
//! exist is tried with `.png` (NeRF-synthetic writes `./train/r_0`). `transform_matrix` is
//! camera-to-world with **OpenGL camera axes** (x right, y up, z backwards, the camera looks
//! along −z). vidloc's camera axes are OpenCV's (x right, y down, z forward), so the pose is
//! `M · diag(1, −1, −1, 1)`: the camera's y and z axes (second and third columns) are negated;
//! the world frame and the camera centre are unchanged. A 3×4 matrix is accepted.
//!
//! Intrinsics: `fl_x`/`fl_y`/`cx`/`cy`/`w`/`h` at the top level (`fl_x` from `camera_angle_x`
//! when only that is given: `fl_x = w / (2·tan(camera_angle_x / 2))`; `fl_y` defaults to
//! `fl_x`, `cx`, `cy` to the image centre, `w`, `h` to the first image's size). Per-frame
//! intrinsics, depth (`depth_file_path`) and masks are not read.
//!
//! Distortion ([`crate::lens`]), top level, absent coefficients 0: `camera_model` (nerfstudio)
//! `"OPENCV"` (`k1 k2 p1 p2`, and `k3`: OpenCV's five-coefficient model), `"FULL_OPENCV"`
//! (adds `k4 k5 k6`, OpenCV's rational terms), `"OPENCV_FISHEYE"` (`k1 k2 k3 k4`), `"PINHOLE"` /
//! `"SIMPLE_PINHOLE"` (none); without `camera_model`, instant-ngp's `is_fisheye` picks fisheye
//! or `OPENCV`. A nonzero `k4` under `OPENCV` is refused (nerfstudio reads it as an `r⁸` term,
//! OpenCV has none), as are tangential terms under fisheye, other models (`EQUIRECTANGULAR`), and
//! per-frame distortion keys that differ from the top level. Frames are undistorted to the
//! pinhole intrinsics when decoded.
//!
//! Errors name the file and, for a frame, the line of its `"file_path"` key and its index.
//! Sequences and splits: [`crate::ownsplit`] (`split.txt` next to the JSON file, including
//! `scale F`: a NeRF's units are not metres).

use std::path::{Path, PathBuf};

use serde_json::Value;
use vidloc_geometry::{CamToWorld, Mat4, Pose};

use crate::lens::Distortion;
use crate::ownsplit::{self, OwnScan, Posed};
use crate::scan::Scan;
use crate::text::read_to_string;
use crate::{DataError, Frame, Intrinsics, Split};

/// The file name.
pub const TRANSFORMS_JSON: &str = "transforms.json";

/// Tolerance on the rotation block's orthonormality: exporters write 6–8 significant digits.
const ORTHONORMAL_TOLERANCE: f64 = 1e-3;

/// OpenGL camera-to-world (`transform_matrix`) → OpenCV camera-to-world: the camera's y and z
/// axes flipped, `M · diag(1, −1, −1, 1)`.
pub fn opengl_to_opencv(m: &Mat4) -> Mat4 {
    let mut out = *m;
    for row in &mut out {
        row[1] = -row[1];
        row[2] = -row[2];
    }
    out
}

/// 1-based line of the `k`-th `"file_path"` key in `text` (the line of frame `k`).
fn frame_line(text: &str, k: usize) -> Option<usize> {
    let (offset, _) = text.match_indices("\"file_path\"").nth(k)?;
    Some(text[..offset].matches('\n').count() + 1)
}

/// Why a `transform_matrix` is not a 4×4 (or 3×4) matrix of finite numbers.
#[derive(Debug, thiserror::Error)]
enum BadMatrix {
    #[error("transform_matrix is not an array of rows")]
    NotRows,
    #[error("transform_matrix has {0} rows, expected 4 (or 3)")]
    RowCount(usize),
    #[error("transform_matrix row {0} is not 4 numbers")]
    Row(usize),
    #[error("transform_matrix[{0}][{1}] is not a finite number")]
    Entry(usize, usize),
}

fn matrix(value: &Value) -> Result<Mat4, BadMatrix> {
    let rows = value.as_array().ok_or(BadMatrix::NotRows)?;
    if rows.len() != 3 && rows.len() != 4 {
        return Err(BadMatrix::RowCount(rows.len()));
    }
    let mut m: Mat4 = [[0.0, 0.0, 0.0, 0.0], [0.0; 4], [0.0; 4], [0.0, 0.0, 0.0, 1.0]];
    for (i, row) in rows.iter().enumerate() {
        let row = row.as_array().filter(|r| r.len() == 4).ok_or(BadMatrix::Row(i))?;
        for (j, v) in row.iter().enumerate() {
            m[i][j] = v
                .as_f64()
                .filter(|v| v.is_finite())
                .ok_or(BadMatrix::Entry(i, j))?;
        }
    }
    Ok(m)
}

/// The image of `file_path` (relative to `dir`), `.png` appended when needed and it exists.
fn image_path(dir: &Path, file_path: &str) -> PathBuf {
    let path = dir.join(file_path);
    if path.extension().is_none() && !path.is_file() {
        let png = PathBuf::from(format!("{}.png", path.display()));
        if png.is_file() {
            return png;
        }
    }
    path
}

fn intrinsics(
    json: &Value,
    path: &Path,
    first_image: Option<&Path>,
) -> Result<Option<Intrinsics>, DataError> {
    let num = |key: &str| json.get(key).and_then(Value::as_f64);
    let (w, h) = match (num("w"), num("h")) {
        (Some(w), Some(h)) => (w as u32, h as u32),
        _ => match first_image {
            Some(p) => crate::image::image_size(p)?,
            None => return Ok(None),
        },
    };
    let fx = match (num("fl_x"), num("camera_angle_x")) {
        (Some(f), _) => f,
        (None, Some(angle)) => w as f64 / (2.0 * (angle / 2.0).tan()),
        (None, None) => return Ok(None),
    };
    let k = Intrinsics {
        fx,
        fy: num("fl_y").unwrap_or(fx),
        cx: num("cx").unwrap_or(w as f64 / 2.0),
        cy: num("cy").unwrap_or(h as f64 / 2.0),
        width: w,
        height: h,
    };
    if ![k.fx, k.fy, k.cx, k.cy].iter().all(|v| v.is_finite()) || k.fx <= 0.0 || k.fy <= 0.0 {
        return Err(DataError::file(
            path,
            "intrinsics (fl_x, fl_y, cx, cy) are not positive finite numbers",
        ));
    }
    Ok(Some(k))
}

/// The distortion keys: coefficients, then the model keys.
const DISTORTION_KEYS: [&str; 10] = [
    "k1",
    "k2",
    "k3",
    "k4",
    "k5",
    "k6",
    "p1",
    "p2",
    "camera_model",
    "is_fisheye",
];

/// 1-based line of the first `"key"` in `text`.
fn key_line(text: &str, key: &str) -> usize {
    text.find(&format!("\"{key}\""))
        .map_or(1, |offset| text[..offset].matches('\n').count() + 1)
}

/// The lens distortion of the top level of `json` (see the module documentation).
fn distortion(json: &Value, path: &Path, text: &str) -> Result<Option<Distortion>, DataError> {
    let bad = |key: &str, reason: String| DataError::line(path, key_line(text, key), reason);
    let mut c = [0.0; 8];
    for (slot, key) in c.iter_mut().zip(&DISTORTION_KEYS[..8]) {
        if let Some(v) = json.get(*key) {
            *slot = v
                .as_f64()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(key, format!("\"{key}\" is not a finite number")))?;
        }
    }
    let [k1, k2, k3, k4, k5, k6, p1, p2] = c;
    let fisheye = match json.get("is_fisheye") {
        None => false,
        Some(v) => v
            .as_bool()
            .ok_or_else(|| bad("is_fisheye", "\"is_fisheye\" is not true or false".into()))?,
    };
    let model = match json.get("camera_model") {
        None => None,
        Some(v) => Some(
            v.as_str()
                .ok_or_else(|| bad("camera_model", "\"camera_model\" is not a string".into()))?,
        ),
    };
    let nonzero = |keys: &[&str]| -> Option<&'static str> {
        DISTORTION_KEYS[..8]
            .iter()
            .zip(c)
            .find(|(k, v)| keys.contains(k) && *v != 0.0)
            .map(|(k, _)| *k)
    };
    let refuse = |key: &str, why: &str| Err(bad(key, format!("\"{key}\" is not 0: {why}")));
    let model_name = model.unwrap_or(if fisheye { "OPENCV_FISHEYE" } else { "OPENCV" });
    let d = match model_name {
        "OPENCV_FISHEYE" => {
            if let Some(k) = nonzero(&["k5", "k6", "p1", "p2"]) {
                return refuse(k, "the fisheye model has k1 k2 k3 k4 only");
            }
            Distortion::Fisheye { k1, k2, k3, k4 }
        }
        _ if fisheye => {
            return Err(bad(
                "is_fisheye",
                format!("\"is_fisheye\" is true but camera_model is {model_name}"),
            ));
        }
        "OPENCV" => {
            if let Some(k) = nonzero(&["k4", "k5", "k6"]) {
                return refuse(
                    k,
                    "camera_model OPENCV has k1 k2 k3 p1 p2 (nerfstudio reads k4 as an r⁸ term, OpenCV \
                     as a rational one: write camera_model FULL_OPENCV for OpenCV's)",
                );
            }
            Distortion::OpenCv { k1, k2, p1, p2, k3 }
        }
        "FULL_OPENCV" => Distortion::full_opencv([k1, k2, p1, p2, k3, k4, k5, k6]),
        "PINHOLE" | "SIMPLE_PINHOLE" => {
            if let Some(k) = nonzero(&DISTORTION_KEYS[..8]) {
                return refuse(k, &format!("camera_model {model_name} has no distortion"));
            }
            return Ok(None);
        }
        other => {
            return Err(bad(
                "camera_model",
                format!(
                    "camera_model '{other}' is not supported (read: OPENCV, FULL_OPENCV, OPENCV_FISHEYE, \
                     PINHOLE, SIMPLE_PINHOLE)"
                ),
            ));
        }
    };
    Ok(d.nonzero())
}

/// Reads a `transforms.json` root. A file that is not JSON or has no `frames` array is an
/// error; bad frames (matrix, missing image) are problems naming their line.
pub(crate) fn scan(root: &Path) -> Result<OwnScan, DataError> {
    let path = root.join(TRANSFORMS_JSON);
    let text = read_to_string(&path)?;
    let json: Value = serde_json::from_str(&text).map_err(|e| match e.line() {
        0 => DataError::file(&path, format!("not valid JSON: {e}")),
        line => DataError::line(&path, line, format!("not valid JSON: {e}")),
    })?;
    let frames = json
        .get("frames")
        .and_then(Value::as_array)
        .ok_or_else(|| DataError::file(&path, "no \"frames\" array"))?;
    let mut problems = Vec::new();
    let mut posed = Vec::new();
    for (k, frame) in frames.iter().enumerate() {
        let line = frame_line(&text, k).unwrap_or(1);
        let bad = |reason: String| DataError::line(&path, line, format!("frames[{k}]: {reason}"));
        let Some(file_path) = frame.get("file_path").and_then(Value::as_str) else {
            problems.push(bad("no \"file_path\" string".into()));
            continue;
        };
        if let Some(key) = DISTORTION_KEYS
            .iter()
            .find(|k| frame.get(**k).is_some_and(|v| json.get(**k) != Some(v)))
        {
            problems.push(bad(format!(
                "\"{key}\" differs from the top level: per-frame cameras are not read (one camera \
                 per dataset, given at the top level)"
            )));
            continue;
        }
        let pose = frame
            .get("transform_matrix")
            .ok_or_else(|| "no \"transform_matrix\"".to_string())
            .and_then(|v| matrix(v).map_err(|e| e.to_string()))
            .and_then(|m| {
                Pose::from_matrix4_tol(&opengl_to_opencv(&m), ORTHONORMAL_TOLERANCE)
                    .map_err(|e| format!("transform_matrix is not a rigid camera-to-world transform: {e}"))
            });
        let pose = match pose {
            Ok(p) => p,
            Err(reason) => {
                problems.push(bad(reason));
                continue;
            }
        };
        let color = image_path(root, file_path);
        if !color.is_file() {
            problems.push(bad(format!("image {} does not exist", color.display())));
            continue;
        }
        let name = file_path.trim_start_matches("./").to_string();
        posed.push(Posed {
            name,
            frame: Frame {
                color,
                depth: None,
                pose: CamToWorld(pose.canonical()),
                index: 0,
                timestamp: 0.0,
                sequence: String::new(),
                split: Split::Train,
            },
        });
    }
    let first = posed.first().map(|p| p.frame.color.clone());
    let color_intrinsics = match intrinsics(&json, &path, first.as_deref()) {
        Ok(k) => k,
        Err(e) => {
            problems.push(e);
            None
        }
    };
    let color_distortion = match distortion(&json, &path, &text) {
        Ok(d) => d,
        Err(e) => {
            problems.push(e);
            None
        }
    };
    if color_distortion.is_some() && color_intrinsics.is_none() {
        problems.push(DataError::file(
            &path,
            "distortion coefficients without intrinsics (fl_x or camera_angle_x)",
        ));
    }
    let (sequences, metric_scale) = ownsplit::sequences(root, posed, &mut problems);
    Ok(OwnScan {
        scan: Scan::color_only(sequences, color_intrinsics, problems),
        color_distortion,
        metric_scale,
    })
}
