//! A renderable scene: surfaces, materials, lights and the rooms they belong to, plus the ray
//! query everything else uses.
//!
//! Surfaces are grouped by room and each group carries its bounding box, so a ray tests the
//! surfaces of a room only when it reaches that room's box before its current nearest hit: with
//! the camera in one room of a chain, most rays touch one or two groups.

use serde::{Deserialize, Serialize};

use crate::color::Rgb;
use crate::lighting::Light;
use crate::primitive::{Decal, Hit, Primitive, Ray, T_MIN, plane_axes, slab};
use crate::texture::Texture;

/// A room: an axis-aligned interior that surfaces, lights and camera positions refer to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Room {
    /// Human-readable name (`"A1"`, `"lobby"`…).
    pub name: String,
    /// Interior bounds, metres (z from floor to ceiling).
    pub min: [f32; 3],
    pub max: [f32; 3],
    /// The room that is an exact translated copy of this one (same geometry, textures and
    /// lighting), if any: the source of perceptual aliasing.
    pub twin: Option<u16>,
}

impl Room {
    /// Whether the horizontal position `(x, y)` is inside the room.
    pub fn contains_xy(&self, x: f64, y: f64) -> bool {
        (self.min[0] as f64..=self.max[0] as f64).contains(&x)
            && (self.min[1] as f64..=self.max[1] as f64).contains(&y)
    }
}

/// Everything needed to render: surfaces, their materials, lights and rooms.
#[derive(Debug, Clone, Serialize)]
pub struct Scene {
    pub rooms: Vec<Room>,
    pub materials: Vec<Texture>,
    /// Surfaces, ordered by room.
    pub primitives: Vec<Primitive>,
    /// Posters, referenced by the rects they are printed on.
    pub decals: Vec<Decal>,
    pub lights: Vec<Light>,
    /// Ambient irradiance (before the per-sequence appearance).
    pub ambient: Rgb,
    /// Radiance seen where a ray hits nothing (black indoors, where it never happens; the sky
    /// outdoors), tinted and exposed like the lights.
    pub sky: Rgb,
    #[serde(skip)]
    groups: Vec<Group>,
}

/// The surfaces of one room and their bounding box.
#[derive(Debug, Clone)]
struct Group {
    min: [f32; 3],
    max: [f32; 3],
    start: usize,
    end: usize,
}

/// Margin added around group boxes so that flat rectangles have a non-degenerate box.
const GROUP_PAD: f32 = 1e-3;

impl Scene {
    /// Builds the scene and its per-room acceleration groups. Surfaces are reordered by room
    /// (stably, so the order within a room is kept); rects refer to `decals` by index range.
    pub fn new(
        rooms: Vec<Room>,
        materials: Vec<Texture>,
        mut primitives: Vec<Primitive>,
        decals: Vec<Decal>,
        lights: Vec<Light>,
        ambient: Rgb,
    ) -> Scene {
        primitives.sort_by_key(|p| p.room());
        let mut groups: Vec<Group> = Vec::new();
        for (i, p) in primitives.iter().enumerate() {
            let (lo, hi) = p.bounds();
            match groups.last_mut() {
                Some(g) if primitives[g.start].room() == p.room() => {
                    g.end = i + 1;
                    for k in 0..3 {
                        g.min[k] = g.min[k].min(lo[k] - GROUP_PAD);
                        g.max[k] = g.max[k].max(hi[k] + GROUP_PAD);
                    }
                }
                _ => groups.push(Group {
                    min: lo.map(|x| x - GROUP_PAD),
                    max: hi.map(|x| x + GROUP_PAD),
                    start: i,
                    end: i + 1,
                }),
            }
        }
        Scene {
            rooms,
            materials,
            primitives,
            decals,
            lights,
            ambient,
            sky: Rgb::BLACK,
            groups,
        }
    }

    /// The same scene with `sky` as the radiance of rays that hit nothing.
    pub fn with_sky(mut self, sky: Rgb) -> Scene {
        self.sky = sky;
        self
    }

    /// The nearest surface along `ray`, if any.
    #[inline]
    pub fn cast(&self, ray: &Ray) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let mut t_max = f32::INFINITY;
        for g in &self.groups {
            let (t_near, t_far, _) = slab(ray, &g.min, &g.max);
            if t_far < T_MIN || t_near > t_far || t_near >= t_max {
                continue;
            }
            for (i, p) in self.primitives[g.start..g.end].iter().enumerate() {
                if let Some(h) = p.intersect(ray, t_max, (g.start + i) as u32) {
                    t_max = h.t;
                    best = Some(h);
                }
            }
        }
        best
    }

    /// The material and texture coordinates at point `p` of the surface `hit`: a decal's where the
    /// point lies on one, else the surface's own.
    #[inline]
    pub fn surface(&self, hit: &Hit, p: [f32; 3]) -> (u16, f32, f32) {
        let (ua, va) = plane_axes(hit.normal_axis);
        let (pu, pv) = (p[ua], p[va]);
        match &self.primitives[hit.prim as usize] {
            Primitive::Rect(r) => {
                let decals = &self.decals[r.decals[0] as usize..r.decals[1] as usize];
                match decals.iter().find(|d| d.contains(pu, pv)) {
                    Some(d) => (d.material, pu - d.tex_origin[0], pv - d.tex_origin[1]),
                    None => (r.material, pu - r.tex_origin[0], pv - r.tex_origin[1]),
                }
            }
            Primitive::Cuboid(c) => (c.material, pu - c.min[ua], pv - c.min[va]),
        }
    }

    /// Index of the room containing the horizontal position `(x, y)` (the first, on a shared wall).
    pub fn room_at(&self, x: f64, y: f64) -> Option<usize> {
        self.rooms.iter().position(|r| r.contains_xy(x, y))
    }

    /// The translation taking room `from` onto its twin, if it has one.
    pub fn twin_offset(&self, from: usize) -> Option<(usize, [f64; 3])> {
        let r = &self.rooms[from];
        let t = r.twin? as usize;
        let o = &self.rooms[t];
        Some((t, std::array::from_fn(|i| o.min[i] as f64 - r.min[i] as f64)))
    }

    /// Number of rooms that have a twin.
    pub fn aliased_rooms(&self) -> usize {
        self.rooms.iter().filter(|r| r.twin.is_some()).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitive::{Cuboid, Rect};

    fn rect(coord: f32, room: u16) -> Primitive {
        Primitive::Rect(Rect {
            axis: 0,
            coord,
            facing: -1.0,
            u: [-1.0, 1.0],
            v: [-1.0, 1.0],
            tex_origin: [0.0, 0.0],
            material: 0,
            room,
            decals: [0, 0],
        })
    }

    #[test]
    fn nearest_hit_across_groups_wins() {
        let scene = Scene::new(
            vec![],
            vec![Texture::Solid { color: Rgb::WHITE }],
            vec![
                rect(5.0, 1),
                rect(3.0, 0),
                Primitive::Cuboid(Cuboid {
                    min: [2.0, -0.1, -0.1],
                    max: [2.5, 0.1, 0.1],
                    material: 0,
                    room: 2,
                }),
            ],
            vec![],
            vec![],
            Rgb::BLACK,
        );
        let ray = |y: f32| Ray::new([0.0, y, 0.0], [1.0, 0.0, 0.0]);
        assert_eq!(scene.cast(&ray(0.0)).unwrap().t, 2.0);
        assert_eq!(scene.cast(&ray(0.5)).unwrap().t, 3.0);
        assert!(scene.cast(&ray(1.5)).is_none());
        let back = Ray::new([0.0, 0.0, 0.0], [-1.0, 0.0, 0.0]);
        assert!(scene.cast(&back).is_none());
    }
}
