//! Oxford RobotCar layout (the on-disk format of the RobotCar SDK). A dataset root is one
//! traversal directory, or a directory of them:
//!
//! ```text
//! <root>/TrainSplit.txt, TestSplit.txt     traversal directory names, one per line (optional:
//!                                          without them every traversal is a test sequence)
//! <root>/<date-time>/stereo.timestamps     "timestamp chunk" per line, microseconds
//! <root>/<date-time>/stereo/centre/<timestamp>.png   raw Bayer GBRG, 8-bit (also left/right)
//! <root>/<date-time>/mono_left.timestamps, mono_left/<timestamp>.png   raw Bayer RGGB
//!                                          (also mono_right, mono_rear)
//! <root>/<date-time>/gps/ins.csv           timestamp, ins_status, latitude, longitude, altitude,
//!                                          northing, easting, down, utm_zone, velocity_north,
//!                                          velocity_east, velocity_down, roll, pitch, yaw
//! <root>/<date-time>/vo/vo.csv             source_timestamp, destination_timestamp, x, y, z,
//!                                          roll, pitch, yaw (relative motions)
//! ```
//!
//! **Images** are demosaiced on load ([`crate::image::bayer`]); undistortion is out of scope.
//!
//! **Poses.** Every frame's pose is interpolated at its image timestamp (linear in position,
//! SLERP in rotation) from the chosen [`PoseSource`]: the INS (default; ground truth in one frame
//! for all traversals) or the chained visual odometry. Rotations follow the SDK's
//! `euler_to_so3`, `R = Rz(yaw)·Ry(pitch)·Rx(roll)` ([`euler`]).
//!
//! **World frame:** north, east, down in metres, moved to a local origin: the
//! `northing, easting, down` of [`RobotCarOptions::origin`], or by default of the first INS line
//! of the first traversal (training split first, then by name), so that all traversals share
//! one frame. VO poses start at the INS pose of their first timestamp when the traversal has an
//! INS file, else at the identity (each traversal in its own frame).
//!
//! **Camera.** The pose source gives the vehicle (INS) frame, x forward, y right, z down.
//! [`RobotCarOptions::camera_to_vehicle`] places the camera in it (identity by default: the
//! camera at the INS, looking forward; the SDK's `extrinsics/*.txt` give the real offsets). The
//! camera-to-world pose a frame carries then turns to vidloc's camera axes (x right, y down,
//! z forward): `T_world_cam = T_world_vehicle · T_vehicle_camera · A`, where `A` maps
//! (right, down, forward) onto the RobotCar camera's (y, z, x).
//!
//! **Subsampling** ([`RobotCarOptions::every_nth`], [`RobotCarOptions::min_distance_m`]) keeps
//! every n-th image of the timestamps file, then drops images closer than the distance to the
//! last kept one (MapNet keeps every n-th; distance thinning removes the stationary stretches at
//! traffic lights). [`crate::Frame::index`] stays the image's position in the timestamps file.
//!
//! Bad input is an error naming file and line: a missing column, a malformed or non-increasing
//! timestamp, a broken VO chain, an image outside the pose track or missing, a raw image of odd
//! size (at load time and in `vidloc dataset check`).

pub mod euler;
mod interpolate;
mod reader;
mod tables;
mod writer;

pub use interpolate::{OutsideTrack, pose_at};
pub(crate) use reader::scan;
pub use reader::{
    PoseSource, RobotCarCamera, RobotCarOptions, camera_axes, is_traversal_dir, traversal_subdirs,
};
pub use tables::{
    INS_COLUMNS, ImageStamp, StampedPose, VO_COLUMNS, read_image_timestamps, read_ins, read_vo,
};
pub use writer::{
    INS_HEADER, InsRow, VO_HEADER, VoRow, image_file_name, write_bayer_png, write_bayer_png_committed,
    write_image_timestamps, write_ins_csv, write_vo_csv,
};
