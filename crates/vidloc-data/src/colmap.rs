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
//! the camera of the first image.
//!
//! **Distortion** ([`crate::lens`]): `SIMPLE_RADIAL`, `RADIAL`, `OPENCV`, `FULL_OPENCV`,
//! `OPENCV_FISHEYE`, `SIMPLE_RADIAL_FISHEYE` and `RADIAL_FISHEYE` are read (`SIMPLE_PINHOLE`,
//! `PINHOLE` and all-zero coefficients are pinhole); frames are undistorted to the pinhole part
//! when decoded. `THIN_PRISM_FISHEYE` and `FOV` with nonzero coefficients are refused
//! (`colmap image_undistorter` writes a `PINHOLE` model of undistorted images). One colour
//! camera per dataset: images of a camera whose intrinsics or distortion differ from the first
//! image's camera, when either is distorted, are a problem naming that camera's line.
//!
//! Sequences and splits: [`crate::ownsplit`] (images grouped by folder or name prefix, ordered
//! by name; `split.txt` in the root, including its `scale F`: COLMAP's units are not metres).
//! COLMAP has no depth and no clock.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use vidloc_geometry::{CamToWorld, Pose, Quat, WorldToCam};

use crate::lens::Distortion;
use crate::ownsplit::{self, OwnScan, Posed};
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

/// One camera of `cameras.txt`.
#[derive(Debug, Clone, PartialEq)]
pub struct ColmapCamera {
    /// 1-based line in `cameras.txt`.
    pub line: usize,
    /// The model as written (`OPENCV`, …).
    pub model: String,
    /// The pinhole part.
    pub intrinsics: Intrinsics,
    /// The distortion terms; `None` for a pinhole model or all-zero terms.
    pub distortion: Option<Distortion>,
}

/// The distortion of COLMAP camera model `model` from its parameters after the pinhole part
/// (`f cx cy` or `fx fy cx cy`); `Err` says why it cannot be used.
pub fn colmap_distortion(model: &str, extra: &[f64]) -> Result<Option<Distortion>, String> {
    let at = |i: usize| extra.get(i).copied().unwrap_or(0.0);
    let d = match model {
        "SIMPLE_PINHOLE" | "PINHOLE" => return Ok(None),
        "SIMPLE_RADIAL" => Distortion::SimpleRadial { k: at(0) },
        "RADIAL" => Distortion::Radial { k1: at(0), k2: at(1) },
        "OPENCV" => Distortion::OpenCv {
            k1: at(0),
            k2: at(1),
            p1: at(2),
            p2: at(3),
            k3: 0.0,
        },
        "FULL_OPENCV" => Distortion::full_opencv(std::array::from_fn(at)),
        "OPENCV_FISHEYE" => Distortion::Fisheye {
            k1: at(0),
            k2: at(1),
            k3: at(2),
            k4: at(3),
        },
        "SIMPLE_RADIAL_FISHEYE" => Distortion::Fisheye {
            k1: at(0),
            k2: 0.0,
            k3: 0.0,
            k4: 0.0,
        },
        "RADIAL_FISHEYE" => Distortion::Fisheye {
            k1: at(0),
            k2: at(1),
            k3: 0.0,
            k4: 0.0,
        },
        _ if extra.iter().all(|v| *v == 0.0) => return Ok(None),
        _ => {
            return Err(format!(
                "camera model {model} with nonzero distortion is not supported (read: SIMPLE_RADIAL, \
                 RADIAL, OPENCV, FULL_OPENCV, OPENCV_FISHEYE, SIMPLE_RADIAL_FISHEYE, RADIAL_FISHEYE); \
                 undistort the images with `colmap image_undistorter`, which writes a PINHOLE model"
            ));
        }
    };
    Ok(d.nonzero())
}

/// Parses `cameras.txt`: camera id → pinhole intrinsics.
pub fn read_cameras(path: &Path) -> Result<BTreeMap<u64, Intrinsics>, DataError> {
    Ok(read_camera_models(path)?
        .into_iter()
        .map(|(id, c)| (id, c.intrinsics))
        .collect())
}

/// Parses `cameras.txt`: camera id → its line, model, pinhole intrinsics and distortion.
pub fn read_camera_models(path: &Path) -> Result<BTreeMap<u64, ColmapCamera>, DataError> {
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
        let (fx, fy, cx, cy, extra) = if single_focal {
            (params[0], params[0], params[1], params[2], &params[3..])
        } else {
            (params[0], params[1], params[2], params[3], &params[4..])
        };
        let distortion = colmap_distortion(fields[1], extra).map_err(|e| DataError::line(path, line, e))?;
        let camera = ColmapCamera {
            line,
            model: fields[1].to_string(),
            intrinsics: Intrinsics {
                fx,
                fy,
                cx,
                cy,
                width,
                height,
            },
            distortion,
        };
        if cameras.insert(id, camera).is_some() {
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

/// Reads a COLMAP root. Unreadable model files are errors; images that are missing, name an
/// unknown camera or a second distinct camera where one is distorted are problems (those frames
/// left out).
pub(crate) fn scan(root: &Path) -> Result<OwnScan, DataError> {
    let dir = model_dir(root).ok_or_else(|| DataError::Layout {
        path: root.to_path_buf(),
        reason: "no sparse/0/cameras.txt and images.txt".into(),
    })?;
    let cameras_path = dir.join("cameras.txt");
    let images_path = dir.join("images.txt");
    let cameras = read_camera_models(&cameras_path)?;
    let images = read_images(&images_path)?;
    let image_dir = root.join(IMAGE_DIR);
    let mut problems = Vec::new();
    let mut posed = Vec::new();
    let mut first_camera: Option<(u64, &ColmapCamera)> = None;
    let mut refused = BTreeMap::new();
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
        let (first_id, first) = *first_camera.get_or_insert((entry.camera_id, camera));
        let same = (camera.intrinsics, camera.distortion) == (first.intrinsics, first.distortion);
        if !same && (camera.distortion.is_some() || first.distortion.is_some()) {
            refused.entry(entry.camera_id).or_insert_with(|| {
                DataError::line(
                    &cameras_path,
                    camera.line,
                    format!(
                        "camera {} ({}) differs from camera {first_id} ({}, line {}) of the first \
                         image, and one of them is distorted: vidloc undistorts with one colour camera \
                         per dataset (its images are left out; give each camera its own dataset, or \
                         undistort with `colmap image_undistorter`)",
                        entry.camera_id, camera.model, first.model, first.line
                    ),
                )
            });
            continue;
        }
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
    problems.extend(refused.into_values());
    let (sequences, metric_scale) = ownsplit::sequences(root, posed, &mut problems);
    Ok(OwnScan {
        scan: Scan::color_only(sequences, first_camera.map(|(_, c)| c.intrinsics), problems),
        color_distortion: first_camera.and_then(|(_, c)| c.distortion),
        metric_scale,
    })
}
