//! A dataset root opened in whichever layout it is in.

use std::path::{Path, PathBuf};

use crate::lens::{CameraLens, Distortion};
use crate::names::scene_name;
use crate::ownsplit::OwnScan;
use crate::scan::Scan;
use crate::{
    DataError, Frame, Intrinsics, Layout, LengthUnit, Sequence, Split, cambridge, colmap, robotcar,
    sevenscenes, transforms, tum,
};

/// All sequences of one scene, with their frames and ground truth.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// The directory it was opened from.
    pub root: PathBuf,
    /// Scene name: the root directory's name (e.g. `stairs`).
    pub name: String,
    pub layout: Layout,
    /// Training sequences first, then test sequences, each group in name order.
    pub sequences: Vec<Sequence>,
    /// Intrinsics of the depth camera at the depth images' size, where known.
    pub depth_intrinsics: Option<Intrinsics>,
    /// Pinhole intrinsics of the colour camera at the colour images' size, where known (TUM,
    /// COLMAP, transforms.json). With a [`Dataset::color_distortion`], the camera of the frames
    /// as decoded (undistorted), not of the image files.
    pub color_intrinsics: Option<Intrinsics>,
    /// Lens distortion of the colour camera (COLMAP, transforms.json); `None`: pinhole. Frames
    /// are undistorted to [`Dataset::color_intrinsics`] when decoded ([`crate::lens`]).
    pub color_distortion: Option<Distortion>,
    /// Unit of the camera positions: [`LengthUnit::Unscaled`] for a COLMAP model or a
    /// transforms.json without `scale F` in `split.txt`, metres otherwise.
    pub units: LengthUnit,
    /// `split.txt`'s `scale F` (own data only), already applied: every position was multiplied
    /// by it when read.
    pub metric_scale: Option<f64>,
}

/// Options of [`Dataset::open_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OpenOptions {
    /// TUM RGB-D association tolerance, seconds.
    pub tum_tolerance_s: f64,
    /// Camera, pose source, origin, extrinsics and subsampling of a RobotCar root.
    pub robotcar: robotcar::RobotCarOptions,
}

impl Default for OpenOptions {
    fn default() -> Self {
        OpenOptions {
            tum_tolerance_s: tum::DEFAULT_TOLERANCE_S,
            robotcar: robotcar::RobotCarOptions::default(),
        }
    }
}

/// A dataset read leniently, with everything found wrong on the way.
#[derive(Debug)]
pub struct DatasetScan {
    /// The sequences and frames that could be read.
    pub dataset: Dataset,
    /// Every problem met, each naming its file (and line); frames with problems are left out.
    pub problems: Vec<DataError>,
    /// Frames left out by design rather than error (TUM frames with no association).
    pub notes: Vec<DataError>,
}

/// Which layout `root` is in, from the files it holds.
pub fn detect_layout(root: &Path) -> Result<Layout, DataError> {
    if !root.is_dir() {
        return Err(DataError::Layout {
            path: root.to_path_buf(),
            reason: "not a directory".into(),
        });
    }
    let has = |name: &str| root.join(name).is_file();
    if has(cambridge::TRAIN_LIST) || has(cambridge::TEST_LIST) {
        return Ok(Layout::Cambridge);
    }
    // Before 7-Scenes: a RobotCar root may hold TrainSplit.txt / TestSplit.txt too.
    if robotcar::is_traversal_dir(root) || !robotcar::traversal_subdirs(root).is_empty() {
        return Ok(Layout::RobotCar);
    }
    if colmap::model_dir(root).is_some() {
        return Ok(Layout::Colmap);
    }
    if has(transforms::TRANSFORMS_JSON) {
        return Ok(Layout::Transforms);
    }
    if tum::is_sequence_dir(root) || !tum::sequence_subdirs(root).is_empty() {
        return Ok(Layout::Tum);
    }
    let has_seq_dirs = std::fs::read_dir(root)
        .map_err(|e| DataError::io(root, e))?
        .flatten()
        .any(|e| e.file_name().to_string_lossy().starts_with("seq-") && e.path().is_dir());
    if has(sevenscenes::TRAIN_SPLIT) || has(sevenscenes::TEST_SPLIT) || has_seq_dirs {
        return Ok(Layout::SevenScenes);
    }
    Err(DataError::Layout {
        path: root.to_path_buf(),
        reason: "no known dataset layout (expected 7-Scenes TrainSplit.txt/seq-NN, Cambridge \
                 dataset_train.txt, TUM rgb.txt + groundtruth.txt, RobotCar stereo.timestamps, COLMAP \
                 sparse/0/images.txt, or transforms.json)"
            .into(),
    })
}

impl Dataset {
    /// Opens a dataset root, detecting its layout; the first problem found is the error.
    pub fn open(root: &Path) -> Result<Dataset, DataError> {
        Dataset::open_with(root, &OpenOptions::default())
    }

    /// [`Dataset::open`] with options.
    pub fn open_with(root: &Path, options: &OpenOptions) -> Result<Dataset, DataError> {
        let scan = Dataset::scan(root, options)?;
        match scan.problems.into_iter().next() {
            Some(first) => Err(first),
            None => Ok(scan.dataset),
        }
    }

    /// Reads a dataset leniently: structural problems (unknown layout, missing split files) are
    /// errors, problems with single files are collected and those frames left out.
    pub fn scan(root: &Path, options: &OpenOptions) -> Result<DatasetScan, DataError> {
        let layout = detect_layout(root)?;
        let metric = |scan: Scan| (scan, None, LengthUnit::Metres, None);
        let own = |own: OwnScan| {
            let units = match own.metric_scale {
                Some(_) => LengthUnit::Metres,
                None => LengthUnit::Unscaled,
            };
            (own.scan, own.color_distortion, units, own.metric_scale)
        };
        let (scan, color_distortion, units, metric_scale) = match layout {
            Layout::SevenScenes => metric(sevenscenes::scan(root)?),
            Layout::Cambridge => metric(cambridge::scan(root)?),
            Layout::Tum => metric(tum::scan(root, options.tum_tolerance_s)?),
            Layout::RobotCar => metric(robotcar::scan(root, &options.robotcar)?),
            Layout::Colmap => own(colmap::scan(root)?),
            Layout::Transforms => own(transforms::scan(root)?),
        };
        let Scan {
            sequences,
            depth_intrinsics,
            color_intrinsics,
            mut problems,
            notes,
        } = scan;
        if sequences.is_empty() && problems.is_empty() {
            problems.push(DataError::Layout {
                path: root.to_path_buf(),
                reason: "dataset has no sequences".into(),
            });
        }
        let mut dataset = Dataset {
            root: root.to_path_buf(),
            name: scene_name(root),
            layout,
            sequences,
            depth_intrinsics,
            color_intrinsics,
            color_distortion,
            units,
            metric_scale,
        };
        let lens = dataset.color_lens();
        for seq in &mut dataset.sequences {
            seq.lens = lens;
        }
        Ok(DatasetScan {
            dataset,
            problems,
            notes,
        })
    }

    /// The sequences of one split.
    pub fn sequences(&self, split: Split) -> impl Iterator<Item = &Sequence> {
        self.sequences.iter().filter(move |s| s.split == split)
    }

    /// The frames of one split, sequence by sequence, each in time order.
    pub fn frames(&self, split: Split) -> impl Iterator<Item = &Frame> {
        self.sequences(split).flat_map(|s| s.frames.iter())
    }

    /// Number of frames in a split.
    pub fn frame_count(&self, split: Split) -> usize {
        self.sequences(split).map(|s| s.frames.len()).sum()
    }

    /// The colour camera with its distortion; `None` for a pinhole camera (or one without
    /// intrinsics).
    pub fn color_lens(&self) -> Option<CameraLens> {
        Some(CameraLens {
            intrinsics: self.color_intrinsics?,
            distortion: self.color_distortion?,
        })
    }

    /// Depth PNG units per metre: 1000 (millimetres) for 7-Scenes and synthetic scenes, 5000 for
    /// TUM RGB-D.
    pub fn depth_units_per_metre(&self) -> f64 {
        match self.layout {
            Layout::Tum => tum::DEPTH_UNITS_PER_METRE,
            Layout::SevenScenes
            | Layout::Cambridge
            | Layout::RobotCar
            | Layout::Colmap
            | Layout::Transforms => 1000.0,
        }
    }
}
