//! Perceptual aliasing, measured: which views are indistinguishable from a view elsewhere.
//!
//! A view is *aliased* when the camera stands in a room that has a twin (an exact translated copy,
//! see [`crate::scene::Room::twin`]) and everything it sees belongs to that room: the same view from
//! the same spot in the twin is then the same image. Trajectory planning uses this to bound how
//! long a trajectory stays ambiguous; tests use it to render both views and compare pixels.

use vidloc_geometry::{CamToWorld, Pose};

use crate::render::Renderer;

/// Resolution of the ray grid used to decide what a view sees.
const GRID: (u32, u32) = (32, 24);

/// The pose at the same spot of the twin room, if the view from `pose` shows only a room that has
/// a twin.
pub fn twin_view(renderer: &Renderer, pose: &CamToWorld) -> Option<CamToWorld> {
    let scene = renderer.scene();
    let p = pose.position();
    let room = scene.room_at(p[0], p[1])?;
    let (_, offset) = scene.twin_offset(room)?;
    if !renderer.sees_only_room(pose, room, GRID.0, GRID.1) {
        return None;
    }
    let t = std::array::from_fn(|i| p[i] + offset[i]);
    Some(CamToWorld(Pose::new(pose.orientation(), t)))
}

/// Mean absolute difference of two equally sized 8-bit images, in grey levels (0–255).
///
/// # Panics
/// If the lengths differ or are zero.
pub fn mean_abs_diff(a: &[u8], b: &[u8]) -> f64 {
    assert!(
        a.len() == b.len() && !a.is_empty(),
        "images of different or zero size"
    );
    a.iter()
        .zip(b)
        .map(|(&x, &y)| (x as i32 - y as i32).unsigned_abs() as u64)
        .sum::<u64>() as f64
        / a.len() as f64
}

/// Length of the longest run of `true` in `flags`.
pub fn longest_run(flags: &[bool]) -> usize {
    let (mut best, mut run) = (0, 0);
    for &f in flags {
        run = if f { run + 1 } else { 0 };
        best = best.max(run);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mad() {
        assert_eq!(
            mean_abs_diff(&[0, 10, 255], &[3, 7, 0]),
            (3.0 + 3.0 + 255.0) / 3.0
        );
    }

    #[test]
    fn runs() {
        assert_eq!(longest_run(&[]), 0);
        assert_eq!(longest_run(&[false, true, true, false, true]), 2);
        assert_eq!(longest_run(&[true, true, true]), 3);
    }
}
