//! A pose at any time inside a track of timestamped poses: linear in position, SLERP in rotation
//! between the two samples around it (the SDK's `interpolate_poses`, without its integer-division
//! slip that rounds every fraction down to 0).

use vidloc_geometry::Pose;

use super::tables::StampedPose;

/// Why a track has no pose at a time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum OutsideTrack {
    #[error("the pose track is empty")]
    EmptyTrack,
    #[error("no pose at t = {t_us} µs: the poses cover {first_us} to {last_us} µs")]
    Outside { t_us: i64, first_us: i64, last_us: i64 },
}

/// The pose at `t_us`, or why there is none (the time is outside the track).
pub fn pose_at(track: &[StampedPose], t_us: i64) -> Result<Pose, OutsideTrack> {
    let (Some(first), Some(last)) = (track.first(), track.last()) else {
        return Err(OutsideTrack::EmptyTrack);
    };
    if t_us < first.t_us || t_us > last.t_us {
        return Err(OutsideTrack::Outside {
            t_us,
            first_us: first.t_us,
            last_us: last.t_us,
        });
    }
    let i = track.partition_point(|s| s.t_us < t_us);
    let hi = &track[i];
    if hi.t_us == t_us {
        return Ok(hi.pose);
    }
    let lo = &track[i - 1];
    let s = (t_us - lo.t_us) as f64 / (hi.t_us - lo.t_us) as f64;
    Ok(lo.pose.interpolate(&hi.pose, s))
}
