//! Reading a RobotCar root into sequences (one per traversal); see the module docs.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use vidloc_geometry::{CamToWorld, Pose, Quat, Vec3};

use super::interpolate::{OutsideTrack, pose_at};
use super::tables::{ImageStamp, StampedPose, read_image_timestamps, read_ins, read_vo};
use crate::dir_splits::{assign_splits, sequence_subdirs};
use crate::scan::Scan;
use crate::{DataError, Frame, Sequence, Split};

/// Which camera's images a sequence holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotCarCamera {
    /// Bumblebee XB3 centre camera (`stereo/centre`), the one the VidLoc paper uses.
    StereoCentre,
    StereoLeft,
    StereoRight,
    MonoLeft,
    MonoRight,
    MonoRear,
}

impl RobotCarCamera {
    /// Every camera.
    pub const ALL: [RobotCarCamera; 6] = [
        RobotCarCamera::StereoCentre,
        RobotCarCamera::StereoLeft,
        RobotCarCamera::StereoRight,
        RobotCarCamera::MonoLeft,
        RobotCarCamera::MonoRight,
        RobotCarCamera::MonoRear,
    ];

    /// The image directory inside a traversal, e.g. `stereo/centre`.
    pub fn image_dir(self) -> &'static str {
        match self {
            RobotCarCamera::StereoCentre => "stereo/centre",
            RobotCarCamera::StereoLeft => "stereo/left",
            RobotCarCamera::StereoRight => "stereo/right",
            RobotCarCamera::MonoLeft => "mono_left",
            RobotCarCamera::MonoRight => "mono_right",
            RobotCarCamera::MonoRear => "mono_rear",
        }
    }

    /// The timestamps file inside a traversal (the three stereo cameras share one).
    pub fn timestamps_file(self) -> &'static str {
        match self {
            RobotCarCamera::StereoCentre | RobotCarCamera::StereoLeft | RobotCarCamera::StereoRight => {
                "stereo.timestamps"
            }
            RobotCarCamera::MonoLeft => "mono_left.timestamps",
            RobotCarCamera::MonoRight => "mono_right.timestamps",
            RobotCarCamera::MonoRear => "mono_rear.timestamps",
        }
    }
}

impl std::str::FromStr for RobotCarCamera {
    type Err = crate::UnknownName;
    fn from_str(s: &str) -> Result<RobotCarCamera, crate::UnknownName> {
        RobotCarCamera::ALL
            .into_iter()
            .find(|c| c.image_dir().replace('/', "_") == s || c.image_dir() == s)
            .ok_or_else(|| {
                crate::UnknownName::new(
                    "RobotCar camera",
                    s,
                    "stereo_centre, stereo_left, stereo_right, mono_left, mono_right or mono_rear",
                )
            })
    }
}

/// Where the poses come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PoseSource {
    /// `gps/ins.csv`: absolute, one frame for every traversal.
    Ins,
    /// `vo/vo.csv`: chained relative motions (drifts; anchored at the INS where there is one).
    Vo,
}

impl std::str::FromStr for PoseSource {
    type Err = crate::UnknownName;
    fn from_str(s: &str) -> Result<PoseSource, crate::UnknownName> {
        match s {
            "ins" => Ok(PoseSource::Ins),
            "vo" => Ok(PoseSource::Vo),
            other => Err(crate::UnknownName::new("pose source", other, "ins or vo")),
        }
    }
}

/// How a RobotCar root is read.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RobotCarOptions {
    pub camera: RobotCarCamera,
    pub poses: PoseSource,
    /// `northing, easting, down` (metres) of the local origin; `None`: the first INS line of the
    /// first traversal.
    pub origin: Option<Vec3>,
    /// The camera's pose in the vehicle (INS) frame, both in RobotCar axes (x forward, y right,
    /// z down); identity by default.
    pub camera_to_vehicle: Pose,
    /// Keep every n-th image of the timestamps file (1: all).
    pub every_nth: usize,
    /// Drop images whose camera is closer than this (metres) to the last kept one (0: none).
    pub min_distance_m: f64,
}

impl Default for RobotCarOptions {
    fn default() -> Self {
        RobotCarOptions {
            camera: RobotCarCamera::StereoCentre,
            poses: PoseSource::Ins,
            origin: None,
            camera_to_vehicle: Pose::IDENTITY,
            every_nth: 1,
            min_distance_m: 0.0,
        }
    }
}

/// The rotation `A` from vidloc camera axes (x right, y down, z forward) to RobotCar camera
/// axes (x forward, y right, z down): right ↦ y, down ↦ z, forward ↦ x.
pub fn camera_axes() -> Quat {
    Quat::from_rotation_matrix([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        .expect("a permutation with determinant 1 is a rotation")
}

/// Whether `dir` is one traversal: it has the timestamps file of some camera.
pub fn is_traversal_dir(dir: &Path) -> bool {
    RobotCarCamera::ALL
        .iter()
        .any(|c| dir.join(c.timestamps_file()).is_file())
}

/// The subdirectories of `root` that are traversals, sorted by name.
pub fn traversal_subdirs(root: &Path) -> Vec<PathBuf> {
    sequence_subdirs(root, is_traversal_dir)
}

/// What one traversal's files hold, before poses are put in the common frame.
struct Tables {
    stamps: Vec<ImageStamp>,
    /// Vehicle poses from the INS (northing, easting, down; not yet moved to the origin), where
    /// the traversal has `gps/ins.csv` (or needs it).
    ins: Option<Vec<StampedPose>>,
    /// Chained VO poses of the camera, when they are the pose source.
    vo: Option<Vec<StampedPose>>,
}

fn read_tables(dir: &Path, opts: &RobotCarOptions) -> Result<Tables, DataError> {
    let stamps = read_image_timestamps(&dir.join(opts.camera.timestamps_file()))?;
    let ins_path = dir.join("gps").join("ins.csv");
    let ins = match opts.poses {
        PoseSource::Ins => Some(read_ins(&ins_path)?),
        PoseSource::Vo if ins_path.is_file() => Some(read_ins(&ins_path)?),
        PoseSource::Vo => None,
    };
    let vo = match opts.poses {
        PoseSource::Vo => Some(read_vo(&dir.join("vo").join("vo.csv"))?),
        PoseSource::Ins => None,
    };
    Ok(Tables { stamps, ins, vo })
}

/// The INS track moved to the local origin.
fn localised(ins: &[StampedPose], origin: Vec3) -> Vec<StampedPose> {
    ins.iter()
        .map(|s| StampedPose {
            pose: Pose::new(
                s.pose.rotation,
                std::array::from_fn(|k| s.pose.translation[k] - origin[k]),
            ),
            ..*s
        })
        .collect()
}

/// The camera-to-world poses (vidloc axes) of every image that has one, with the problems of
/// those that have none.
fn build_sequence(
    dir: &Path,
    name: &str,
    split: Split,
    tables: &Tables,
    origin: Option<Vec3>,
    opts: &RobotCarOptions,
) -> Result<(Sequence, Vec<DataError>), DataError> {
    let ts_path = dir.join(opts.camera.timestamps_file());
    let ins = match (&tables.ins, origin) {
        (Some(ins), Some(o)) => Some(localised(ins, o)),
        _ => None,
    };
    let axes = Pose::new(camera_axes(), [0.0; 3]);
    let vehicle_to_cam = opts.camera_to_vehicle.compose(&axes);
    // The pose of the RobotCar camera frame at time t, then turned to vidloc axes.
    let camera_pose: Box<dyn Fn(i64) -> Result<Pose, OutsideTrack> + Sync> = match (&tables.vo, &ins) {
        (None, Some(ins)) => Box::new(move |t| Ok(pose_at(ins, t)?.compose(&vehicle_to_cam))),
        (Some(vo), ins) => {
            let anchor = match ins {
                Some(ins) => {
                    let t0 = vo[0].t_us;
                    pose_at(ins, t0)
                        .map_err(|e| {
                            DataError::file(
                                &dir.join("vo").join("vo.csv"),
                                format!("cannot anchor the VO at the INS: {e}"),
                            )
                        })?
                        .compose(&opts.camera_to_vehicle)
                }
                None => Pose::IDENTITY,
            };
            Box::new(move |t| Ok(anchor.compose(&pose_at(vo, t)?).compose(&axes)))
        }
        (None, None) => {
            return Err(DataError::file(
                &dir.join("gps").join("ins.csv"),
                "no pose source for this traversal",
            ));
        }
    };
    let image_dir = dir.join(opts.camera.image_dir());
    let every = opts.every_nth.max(1);
    let mut frames: Vec<Frame> = Vec::new();
    let mut problems = Vec::new();
    for (k, stamp) in tables.stamps.iter().enumerate() {
        if k % every != 0 {
            continue;
        }
        let color = image_dir.join(super::writer::image_file_name(stamp.t_us));
        if !color.is_file() {
            problems.push(DataError::line(
                &ts_path,
                stamp.line,
                format!("image {} does not exist", color.display()),
            ));
            continue;
        }
        let pose = match camera_pose(stamp.t_us) {
            Ok(p) => CamToWorld(p.canonical()),
            Err(reason) => {
                problems.push(DataError::line(&ts_path, stamp.line, reason.to_string()));
                continue;
            }
        };
        if let Some(last) = frames.last()
            && opts.min_distance_m > 0.0
            && distance(last.pose.position(), pose.position()) < opts.min_distance_m
        {
            continue;
        }
        frames.push(Frame {
            color,
            depth: None,
            pose,
            index: k,
            timestamp: stamp.t_us as f64 * 1e-6,
            sequence: name.to_string(),
            split,
        });
    }
    if frames.is_empty() && problems.is_empty() {
        problems.push(DataError::file(&ts_path, "traversal has no frames"));
    }
    Ok((Sequence::new(name, split, frames), problems))
}

fn distance(a: Vec3, b: Vec3) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn dir_name(dir: &Path) -> String {
    dir.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| dir.display().to_string())
}

/// Reads a RobotCar root (one traversal, or a directory of them). A traversal whose files cannot
/// be read is one problem; images without a pose or file are one problem each.
pub(crate) fn scan(root: &Path, opts: &RobotCarOptions) -> Result<Scan, DataError> {
    let mut problems = Vec::new();
    if opts.every_nth == 0 || !(opts.min_distance_m.is_finite() && opts.min_distance_m >= 0.0) {
        return Err(DataError::Layout {
            path: root.to_path_buf(),
            reason: format!(
                "RobotCar subsampling needs every_nth ≥ 1 and a non-negative distance (got {} and {})",
                opts.every_nth, opts.min_distance_m
            ),
        });
    }
    let assigned = if is_traversal_dir(root) {
        vec![(root.to_path_buf(), Split::Test)]
    } else {
        let dirs = traversal_subdirs(root);
        assign_splits(root, &dirs, "RobotCar traversal directory", &mut problems)
    };
    let tables: Vec<Result<Tables, DataError>> = assigned
        .par_iter()
        .map(|(dir, _)| read_tables(dir, opts))
        .collect();
    let origin = opts.origin.or_else(|| {
        tables
            .iter()
            .flatten()
            .find_map(|t| t.ins.as_ref().map(|ins| ins[0].pose.translation))
    });
    let mut sequences = Vec::new();
    for ((dir, split), t) in assigned.iter().zip(tables) {
        let built = t.and_then(|t| build_sequence(dir, &dir_name(dir), *split, &t, origin, opts));
        match built {
            Ok((seq, mut p)) => {
                problems.append(&mut p);
                if !seq.frames.is_empty() {
                    sequences.push(seq);
                }
            }
            Err(e) => problems.push(e),
        }
    }
    // The synthetic street records its camera in scene.json; the real dataset's camera models
    // (the SDK's models/ directory) are not read.
    let json = root.join(crate::sevenscenes::SCENE_JSON);
    let color_intrinsics = if json.is_file() {
        crate::sevenscenes::read_intrinsics_json(&json)
            .map_err(|e| problems.push(e))
            .ok()
    } else {
        None
    };
    Ok(Scan::color_only(sequences, color_intrinsics, problems))
}
