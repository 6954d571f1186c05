//! The walkable space of a scene seen from above: walls (with their doorways left open), the
//! footprints of furniture and stairs, each room's floor area and the doors between rooms.
//! Trajectories are planned on it and checked against it, so the camera never comes closer to a
//! wall or an object than the configured clearance.

use serde::{Deserialize, Serialize};

/// A wall at floor level, as an axis-aligned segment from `a` to `b` (metres).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallSegment {
    pub a: [f64; 2],
    pub b: [f64; 2],
}

/// The floor area an object covers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Footprint {
    pub min: [f64; 2],
    pub max: [f64; 2],
}

/// A doorway joining two rooms.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Door {
    pub rooms: [usize; 2],
    /// Centre of the opening at floor level.
    pub center: [f64; 2],
    /// The axis one walks along to pass through (0 = x, 1 = y).
    pub axis: usize,
    /// Width of the opening.
    pub width: f64,
}

/// A room's floor rectangle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Zone {
    pub min: [f64; 2],
    pub max: [f64; 2],
    /// Chance of walking to another spot in this room rather than leaving it, where it differs
    /// from the trajectory's default (rooms where walkers linger).
    pub stay_probability: Option<f64>,
}

/// Walls, obstacles, rooms and doors seen from above.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Floorplan {
    pub walls: Vec<WallSegment>,
    pub obstacles: Vec<Footprint>,
    /// One zone per room, indexed like the scene's rooms.
    pub zones: Vec<Zone>,
    pub doors: Vec<Door>,
}

impl Floorplan {
    /// Distance from `p` to the nearest wall or obstacle (0 inside an obstacle).
    pub fn clearance(&self, p: [f64; 2]) -> f64 {
        let walls = self.walls.iter().map(|w| dist_to_box(p, w.a, w.b));
        let obstacles = self.obstacles.iter().map(|o| dist_to_box(p, o.min, o.max));
        walls.chain(obstacles).fold(f64::INFINITY, f64::min)
    }

    /// Index of the room whose zone contains `p`.
    pub fn zone_at(&self, p: [f64; 2]) -> Option<usize> {
        self.zones
            .iter()
            .position(|z| (z.min[0]..=z.max[0]).contains(&p[0]) && (z.min[1]..=z.max[1]).contains(&p[1]))
    }

    /// The doors of room `room`.
    pub fn doors_of(&self, room: usize) -> impl Iterator<Item = &Door> {
        self.doors.iter().filter(move |d| d.rooms.contains(&room))
    }
}

/// Distance from `p` to the axis-aligned box with corners `a`, `b` (any order); 0 inside.
fn dist_to_box(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = |i: usize| {
        let (lo, hi) = (a[i].min(b[i]), a[i].max(b[i]));
        (lo - p[i]).max(0.0).max(p[i] - hi)
    };
    d(0).hypot(d(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clearance_to_segments_and_boxes() {
        let plan = Floorplan {
            walls: vec![WallSegment {
                a: [0.0, 0.0],
                b: [0.0, 4.0],
            }],
            obstacles: vec![Footprint {
                min: [2.0, 2.0],
                max: [3.0, 3.0],
            }],
            zones: vec![Zone {
                min: [0.0, 0.0],
                max: [4.0, 4.0],
                stay_probability: None,
            }],
            doors: vec![],
        };
        assert!((plan.clearance([0.5, 1.0]) - 0.5).abs() < 1e-12);
        assert!((plan.clearance([1.5, 2.5]) - 0.5).abs() < 1e-12);
        // Beyond the segment's end the distance is to its end point.
        assert!((plan.clearance([0.3, 4.4]) - 0.5).abs() < 1e-12);
        assert_eq!(plan.clearance([2.5, 2.5]), 0.0);
        assert_eq!(plan.zone_at([1.0, 1.0]), Some(0));
        assert_eq!(plan.zone_at([5.0, 1.0]), None);
    }
}
