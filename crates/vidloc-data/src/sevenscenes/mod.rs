//! Microsoft 7-Scenes layout, which vidloc's synthetic scenes copy:
//!
//! ```text
//! <scene>/TrainSplit.txt, TestSplit.txt   lines "sequenceN" (CRLF and blank lines tolerated)
//! <scene>/seq-NN/frame-NNNNNN.color.png   (or .color.jpg)
//! <scene>/seq-NN/frame-NNNNNN.depth.png   16-bit, millimetres, 65535 (or 0) = no reading
//! <scene>/seq-NN/frame-NNNNNN.pose.txt    4×4 camera-to-world matrix, whitespace separated
//! <scene>/scene.json                      optional (synthetic scenes): {"intrinsics": {...}}
//! ```
//!
//! Reading ([`read_pose_txt`], [`read_split_file`], [`read_intrinsics_json`], and the scene
//! reader behind [`crate::Dataset::open`]) and writing (the `write_*` functions, used by the
//! synthetic generator) share the file naming of [`sequence_dir_name`] and friends.

mod names;
mod pose_txt;
mod reader;
mod writer;

pub use names::{color_file_name, depth_file_name, pose_file_name, sequence_dir_name};
pub use pose_txt::{POSE_TXT_TOLERANCE, read_pose_txt};
pub(crate) use reader::scan;
pub use reader::{SCENE_JSON, TEST_SPLIT, TRAIN_SPLIT, read_intrinsics_json, read_split_file};
pub(crate) use writer::write_png;
pub use writer::{
    write_color_png, write_color_png_committed, write_depth_png, write_depth_png_mm,
    write_depth_png_mm_committed, write_pose_txt, write_pose_txt_committed, write_split_file,
};
