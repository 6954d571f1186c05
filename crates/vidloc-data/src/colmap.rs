//! COLMAP text model (what `colmap model_converter --output_type TXT` writes):
//!
//! ```text
//! <root>/sparse/0/cameras.txt    CAMERA_ID MODEL WIDTH HEIGHT PARAMS…
//! <root>/sparse/0/images.txt     IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME
//!                                POINTS2D (X Y POINT3D_ID)…   ← second line per image, may be empty
//! <root>/images/NAME             the images (NAME as in images.txt, may contain folders)
//! ```
//!
//! (`sparse/cameras.txt` without the `0/` level is read too; `points3D.txt` is not needed and
//! not read.) Each image takes two lines of `images.txt` after the leading `#` comments: the
//! pose line and its 2-D points line, which is skipped. `QW QX QY QZ TX TY TZ` is COLMAP's
//! world-to-camera transform (`x_cam = R·x_world + t`); the frame pose is its inverse,
//! camera-to-world, with camera centre `−Rᵀt`. COLMAP's camera axes are OpenCV's (x right, y
//! down, z forward), like ours. The colour intrinsics are the pinhole part (`fx fy cx cy`) of
//! the camera of the first image; distortion parameters are not applied.
//!
//! Sequences and splits: [`crate::ownsplit`] (images grouped by folder or name prefix, ordered
//! by name; `split.txt` in the root). COLMAP has no depth and no clock.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use vidloc_geometry::{CamToWorld, Pose, Quat, WorldToCam};

use crate::ownsplit::{self, Posed};
use crate::scan::Scan;
use crate::text::{parse_all_finite, read_to_string};
use crate::{DataError, Frame, Intrinsics, Split};

/// Where the model files are looked for, in order.
const MODEL_DIRS: [&str; 2] = ["sparse/0", "sparse"];
/// The image folder next to `sparse/`.
pub const IMAGE_DIR: &str = "images";

/// The directory holding `cameras.txt` and `images.txt`, if `root` is a COLMAP text model.
pub fn model_dir(root: &Path) -> Option<PathBuf> {
    MODEL_DIRS
        .iter()
        .map(|d| root.join(d))
        .find(|d| d.join("cameras.txt").is_file() && d.join("images.txt").is_file())
}

/// Parameters before the distortion terms: `(uses one focal length, parameter count)`.
fn camera_model(model: &str) -> Option<(bool, usize)> {
    Some(match model {
        "SIMPLE_PINHOLE" => (true, 3),
        "PINHOLE" => (false, 4),
        "SIMPLE_RADIAL" | "SIMPLE_RADIAL_FISHEYE" => (true, 4),
        "RADIAL" | "RADIAL_FISHEYE" => (true, 5),
        "OPENCV" | "OPENCV_FISHEYE" => (false, 8),
        "FULL_OPENCV" | "THIN_PRISM_FISHEYE" => (false, 12),
        "FOV" => (false, 5),
        _ => return None,
    })
}

/// Parses `cameras.txt`: camera id → pinhole intrinsics.
pub fn read_cameras(path: &Path) -> Result<BTreeMap<u64, Intrinsics>, DataError> {
    let text = read_to_string(path)?;
    let mut cameras = BTreeMap::new();
    for (line, content) in crate::text::content_lines(&text, true) {
        let fields: Vec<&str> = content.split_whitespace().collect();
        if fields.len() < 4 {
            return Err(DataError::line(
                path,
                line,
                format!(
                    "expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS…, found {} field(s)",
                    fields.len()
                ),
            ));
        }
        let id: u64 = fields[0]
            .parse()
            .map_err(|_| DataError::line(path, line, format!("camera id '{}' is not a number", fields[0])))?;
        let (single_focal, count) = camera_model(fields[1])
            .ok_or_else(|| DataError::line(path, line, format!("unknown camera model '{}'", fields[1])))?;
        let size = |s: &str, what: &str| {
            s.parse::<u32>().ok().filter(|v| *v > 0).ok_or_else(|| {
                DataError::line(path, line, format!("{what} '{s}' is not a positive whole number"))
            })
        };
        let (width, height) = (size(fields[2], "width")?, size(fields[3], "height")?);
        let params = parse_all_finite(path, line, &fields[4..], "camera parameter")?;
        if params.len() != count {
            return Err(DataError::line(
                path,
                line,
                format!(
                    "camera model {} has {count} parameters, found {}",
                    fields[1],
                    params.len()
                ),
            ));
        }
        let (fx, fy, cx, cy) = if single_focal {
            (params[0], params[0], params[1], params[2])
        } else {
            (params[0], params[1], params[2], params[3])
        };
        if cameras
            .insert(
                id,
                Intrinsics {
                    fx,
                    fy,
                    cx,
                    cy,
                    width,
                    height,
                },
            )
            .is_some()
        {
            return Err(DataError::line(
                path,
                line,
                format!("camera id {id} appears twice"),
            ));
        }
    }
    Ok(cameras)
}

/// One image of `images.txt`.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageEntry {
    /// 1-based line of its pose line.
    pub line: usize,
    pub camera_id: u64,
    /// As written, relative to the image folder.
    pub name: String,
    /// COLMAP's world-to-camera transform.
    pub world_to_cam: WorldToCam,
}

/// Parses `images.txt` (pose lines, each followed by a points line that is skipped).
pub fn read_images(path: &Path) -> Result<Vec<ImageEntry>, DataError> {
    let text = read_to_string(path)?;
    let lines: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .skip_while(|(_, l)| l.starts_with('#') || l.is_empty())
        .collect();
    let mut out = Vec::new();
    let mut k = 0;
    while k < lines.len() {
        let (line, content) = lines[k];
        k += 2;
        if content.is_empty() && k >= lines.len() {
            break; // trailing blank line
        }
        let fields: Vec<&str> = content.split_whitespace().collect();
        if fields.len() != 10 {
            return Err(DataError::line(
                path,
                line,
                format!(
                    "expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, found {} field(s) (every \
                     image takes two lines: its pose, then its 2-D points, possibly empty)",
                    fields.len()
                ),
            ));
        }
        let v = parse_all_finite(path, line, &fields[1..8], "pose value")?;
        let q = Quat::from_wxyz(v[0], v[1], v[2], v[3])
            .map_err(|e| DataError::line(path, line, format!("bad quaternion: {e}")))?;
        let camera_id = fields[8]
            .parse()
            .map_err(|_| DataError::line(path, line, format!("camera id '{}' is not a number", fields[8])))?;
        out.push(ImageEntry {
            line,
            camera_id,
            name: fields[9].replace('\\', "/"),
            world_to_cam: WorldToCam(Pose::new(q, [v[4], v[5], v[6]])),
        });
    }
    if out.is_empty() {
        return Err(DataError::file(path, "no images"));
    }
    Ok(out)
}

/// Reads a COLMAP root. Unreadable model files are errors; images that are missing or name an
/// unknown camera are problems (those frames left out).
pub(crate) fn scan(root: &Path) -> Result<Scan, DataError> {
    let dir = model_dir(root).ok_or_else(|| DataError::Layout {
        path: root.to_path_buf(),
        reason: "no sparse/0/cameras.txt and images.txt".into(),
    })?;
    let cameras_path = dir.join("cameras.txt");
    let images_path = dir.join("images.txt");
    let cameras = read_cameras(&cameras_path)?;
    let images = read_images(&images_path)?;
    let image_dir = root.join(IMAGE_DIR);
    let mut problems = Vec::new();
    let mut posed = Vec::new();
    let mut first_camera = None;
    for entry in images {
        let Some(camera) = cameras.get(&entry.camera_id) else {
            problems.push(DataError::line(
                &images_path,
                entry.line,
                format!("camera {} is not in {}", entry.camera_id, cameras_path.display()),
            ));
            continue;
        };
        let color = image_dir.join(&entry.name);
        if !color.is_file() {
            problems.push(DataError::line(
                &images_path,
                entry.line,
                format!("image {} does not exist", color.display()),
            ));
            continue;
        }
        first_camera.get_or_insert(*camera);
        posed.push(Posed {
            name: entry.name.clone(),
            frame: Frame {
                color,
                depth: None,
                pose: CamToWorld(entry.world_to_cam.to_cam_to_world().0.canonical()),
                index: 0,
                timestamp: 0.0,
                sequence: String::new(),
                split: Split::Train,
            },
        });
    }
    let sequences = ownsplit::sequences(root, posed, &mut problems);
    Ok(Scan::color_only(sequences, first_camera, problems))
}
