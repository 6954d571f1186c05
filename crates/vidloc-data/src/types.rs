//! The dataset-independent description of a recording: frames grouped into sequences, each
//! sequence in one split. Every reader produces these, so everything downstream (clips, caches,
//! training, evaluation) is written once.

use std::fmt;
use std::path::PathBuf;

use vidloc_geometry::CamToWorld;

/// Which half of a dataset a sequence belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Split {
    /// Sequences the models may learn from (and the only source of pose statistics).
    Train,
    /// Held-out sequences for evaluation.
    Test,
}

impl Split {
    /// Both splits, training first.
    pub const ALL: [Split; 2] = [Split::Train, Split::Test];
}

impl fmt::Display for Split {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(match self {
            Split::Train => "train",
            Split::Test => "test",
        })
    }
}

impl std::str::FromStr for Split {
    type Err = crate::UnknownName;
    fn from_str(s: &str) -> Result<Split, crate::UnknownName> {
        match s.to_ascii_lowercase().as_str() {
            "train" => Ok(Split::Train),
            "test" => Ok(Split::Test),
            other => Err(crate::UnknownName::new("split", other, "'train' or 'test'")),
        }
    }
}

/// One recorded frame with its ground-truth pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Colour image (PNG or JPEG), or a raw Bayer PNG of a RobotCar camera (demosaiced on load,
    /// see [`crate::image::bayer`]).
    pub color: PathBuf,
    /// Depth image (16-bit PNG), where the dataset has one.
    pub depth: Option<PathBuf>,
    /// Ground-truth camera-to-world pose.
    pub pose: CamToWorld,
    /// Frame number within its sequence (as named by the dataset's files).
    pub index: usize,
    /// Seconds (TUM RGB-D and RobotCar: UNIX time). 7-Scenes, Cambridge and synthetic scenes
    /// carry no clock: `index / 30.0`.
    pub timestamp: f64,
    /// Name of the sequence, e.g. `seq-01`.
    pub sequence: String,
    /// Split of the sequence.
    pub split: Split,
}

/// A run of frames recorded in one go; frames are in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct Sequence {
    /// Name, e.g. `seq-01`, `seq3`, `rgbd_dataset_freiburg1_xyz`.
    pub name: String,
    /// The split it belongs to.
    pub split: Split,
    /// Frames in time order.
    pub frames: Vec<Frame>,
    /// The lens of the colour camera where it is not a pinhole (COLMAP / transforms.json
    /// distortion): every decoder of the sequence's frames undistorts them with it, as training
    /// did. Set by [`crate::Dataset::scan`] for every sequence of a distorted camera.
    pub lens: Option<crate::lens::CameraLens>,
}

impl Sequence {
    /// A sequence as a reader finds it: no lens yet ([`crate::Dataset::scan`] sets it for a
    /// distorted camera).
    pub fn new(name: impl Into<String>, split: Split, frames: Vec<Frame>) -> Sequence {
        Sequence {
            name: name.into(),
            split,
            frames,
            lens: None,
        }
    }
}

/// Pinhole intrinsics of a camera at a given image size, pixels.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Intrinsics {
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    pub width: u32,
    pub height: u32,
}

impl Intrinsics {
    /// The depth camera of 7-Scenes (Kinect v1) at 640×480.
    pub const SEVEN_SCENES_DEPTH: Intrinsics = Intrinsics {
        fx: 585.0,
        fy: 585.0,
        cx: 320.0,
        cy: 240.0,
        width: 640,
        height: 480,
    };

    /// The ROS default Kinect parameters the TUM RGB-D benchmark recommends for its depth images.
    pub const TUM_DEPTH: Intrinsics = Intrinsics {
        fx: 525.0,
        fy: 525.0,
        cx: 319.5,
        cy: 239.5,
        width: 640,
        height: 480,
    };

    /// The same camera at another image size (pixel-centre-preserving scaling of a resized image).
    pub fn scaled_to(&self, width: u32, height: u32) -> Intrinsics {
        let sx = width as f64 / self.width as f64;
        let sy = height as f64 / self.height as f64;
        Intrinsics {
            fx: self.fx * sx,
            fy: self.fy * sy,
            cx: (self.cx + 0.5) * sx - 0.5,
            cy: (self.cy + 0.5) * sy - 0.5,
            width,
            height,
        }
    }
}

/// The on-disk layout a dataset was read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Layout {
    /// Microsoft 7-Scenes (and vidloc's synthetic scenes, which copy it).
    SevenScenes,
    /// Cambridge Landmarks (PoseNet).
    Cambridge,
    /// TUM RGB-D benchmark.
    Tum,
    /// Oxford RobotCar (and vidloc's synthetic street, which copies it).
    RobotCar,
    /// A COLMAP text model (`sparse/0/images.txt`) with its image folder.
    Colmap,
    /// An instant-ngp / nerfstudio `transforms.json`.
    Transforms,
}

impl fmt::Display for Layout {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(match self {
            Layout::SevenScenes => "7-Scenes",
            Layout::Cambridge => "Cambridge Landmarks",
            Layout::Tum => "TUM RGB-D",
            Layout::RobotCar => "Oxford RobotCar",
            Layout::Colmap => "COLMAP text model",
            Layout::Transforms => "transforms.json",
        })
    }
}

/// The unit of a dataset's camera positions (and so of its translation errors).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    /// Metres: every layout with a metric ground truth, and own data given a `scale F` in
    /// `split.txt`.
    #[default]
    Metres,
    /// The arbitrary scale of a reconstruction (COLMAP, `transforms.json`) that nobody gave a
    /// metric scale.
    Unscaled,
}

impl LengthUnit {
    /// What follows a length: `m` or `units`.
    pub fn symbol(self) -> &'static str {
        match self {
            LengthUnit::Metres => "m",
            LengthUnit::Unscaled => "units",
        }
    }
}

impl fmt::Display for LengthUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(match self {
            LengthUnit::Metres => "metres",
            LengthUnit::Unscaled => "unscaled",
        })
    }
}
