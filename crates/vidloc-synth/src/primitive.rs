//! The two surface kinds a scene is made of, and their ray intersections.
//!
//! Indoor scenes here are axis-aligned: walls, floors and ceilings are [`Rect`]s, boxes and stair
//! steps are [`Cuboid`]s. Axis alignment keeps each test to a few multiplies (a plane hit plus
//! bounds, or a slab test) and every normal is `±` a coordinate axis. Posters are not surfaces of
//! their own but [`Decal`]s of the wall they hang on: looked up only once a ray has hit that wall,
//! they cost nothing for every other ray.

use serde::{Deserialize, Serialize};

/// Rays hit nothing closer than this (metres along the unnormalised ray); avoids self-hits.
pub(crate) const T_MIN: f32 = 1e-4;

/// A ray `origin + t·dir`. `dir` need not be unit length: cameras build it as `R·(x, y, 1)` so that
/// `t` is the depth along the optical axis.
#[derive(Debug, Clone, Copy)]
pub struct Ray {
    pub origin: [f32; 3],
    pub dir: [f32; 3],
    /// `1 / dir`, component-wise (±∞ for zero components), for slab tests.
    pub inv_dir: [f32; 3],
}

impl Ray {
    /// A ray from `origin` along `dir`.
    #[inline]
    pub fn new(origin: [f32; 3], dir: [f32; 3]) -> Ray {
        Ray {
            origin,
            dir,
            inv_dir: dir.map(|d| 1.0 / d),
        }
    }
}

/// Where a ray meets a surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Index of the primitive in its scene.
    pub prim: u32,
    /// The normal is `normal_sign` along axis `normal_axis` (0 = x, 1 = y, 2 = z).
    pub normal_axis: u8,
    pub normal_sign: f32,
}

/// A textured rectangle printed on a [`Rect`] (a poster): its bounds and texture origin are in the
/// same in-plane world coordinates as the rect's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Decal {
    pub u: [f32; 2],
    pub v: [f32; 2],
    pub tex_origin: [f32; 2],
    pub material: u16,
}

impl Decal {
    /// Whether the in-plane point `(pu, pv)` lies on the decal.
    #[inline]
    pub fn contains(&self, pu: f32, pv: f32) -> bool {
        pu >= self.u[0] && pu <= self.u[1] && pv >= self.v[0] && pv <= self.v[1]
    }

    /// The same decal moved by `(du, dv)` in its plane.
    pub fn translated(&self, du: f32, dv: f32) -> Decal {
        Decal {
            u: self.u.map(|x| x + du),
            v: self.v.map(|x| x + dv),
            tex_origin: [self.tex_origin[0] + du, self.tex_origin[1] + dv],
            material: self.material,
        }
    }
}

/// The two in-plane axes of a plane perpendicular to `axis`, in texture order `(u, v)`:
/// x-planes use `(y, z)`, y-planes `(x, z)`, z-planes `(x, y)`.
#[inline]
pub(crate) fn plane_axes(axis: u8) -> (usize, usize) {
    match axis {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    }
}

/// A one-sided axis-aligned rectangle: the plane `p[axis] = coord`, bounded in its two in-plane
/// axes, visible only from the side its normal (`facing` along `axis`) points to. One-sidedness lets
/// two rooms share a zero-thickness wall, each seeing its own face of it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rect {
    pub axis: u8,
    pub coord: f32,
    /// `+1` or `−1`: the normal's direction along `axis`.
    pub facing: f32,
    /// Bounds along the first in-plane axis (see [`plane_axes`]).
    pub u: [f32; 2],
    /// Bounds along the second in-plane axis.
    pub v: [f32; 2],
    /// World coordinates (in-plane) of the texture's `(0, 0)`, so that pieces of one wall line up.
    pub tex_origin: [f32; 2],
    /// Index into the scene's materials.
    pub material: u16,
    /// Index of the room the surface belongs to.
    pub room: u16,
    /// Range `start..end` of the scene's decals printed on this rect (empty until the scene is built).
    pub decals: [u32; 2],
}

/// An axis-aligned box seen from outside; all six faces share one material, each face's texture
/// origin is the box's minimum corner.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cuboid {
    pub min: [f32; 3],
    pub max: [f32; 3],
    pub material: u16,
    pub room: u16,
}

/// A surface of the scene.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Primitive {
    Rect(Rect),
    Cuboid(Cuboid),
}

impl Primitive {
    /// Room the surface belongs to.
    pub fn room(&self) -> u16 {
        match self {
            Primitive::Rect(r) => r.room,
            Primitive::Cuboid(c) => c.room,
        }
    }

    /// Material index.
    pub fn material(&self) -> u16 {
        match self {
            Primitive::Rect(r) => r.material,
            Primitive::Cuboid(c) => c.material,
        }
    }

    /// Axis-aligned bounds `(min, max)`.
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        match self {
            Primitive::Cuboid(c) => (c.min, c.max),
            Primitive::Rect(r) => {
                let (ua, va) = plane_axes(r.axis);
                let mut lo = [0.0; 3];
                let mut hi = [0.0; 3];
                lo[r.axis as usize] = r.coord;
                hi[r.axis as usize] = r.coord;
                (lo[ua], hi[ua]) = (r.u[0], r.u[1]);
                (lo[va], hi[va]) = (r.v[0], r.v[1]);
                (lo, hi)
            }
        }
    }

    /// The same surface moved by `offset`.
    pub fn translated(&self, offset: [f32; 3]) -> Primitive {
        match *self {
            Primitive::Cuboid(c) => Primitive::Cuboid(Cuboid {
                min: std::array::from_fn(|i| c.min[i] + offset[i]),
                max: std::array::from_fn(|i| c.max[i] + offset[i]),
                ..c
            }),
            Primitive::Rect(r) => {
                let (ua, va) = plane_axes(r.axis);
                Primitive::Rect(Rect {
                    coord: r.coord + offset[r.axis as usize],
                    u: r.u.map(|x| x + offset[ua]),
                    v: r.v.map(|x| x + offset[va]),
                    tex_origin: [r.tex_origin[0] + offset[ua], r.tex_origin[1] + offset[va]],
                    ..r
                })
            }
        }
    }

    /// The nearest hit of `ray` with `t ∈ (T_MIN, t_max)`, if any; `index` is recorded in it.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32, index: u32) -> Option<Hit> {
        match self {
            Primitive::Rect(r) => r.intersect(ray, t_max, index),
            Primitive::Cuboid(c) => c.intersect(ray, t_max, index),
        }
    }
}

impl Rect {
    #[inline]
    fn intersect(&self, ray: &Ray, t_max: f32, index: u32) -> Option<Hit> {
        let a = self.axis as usize;
        let d = ray.dir[a];
        // Only rays travelling against the normal see the front face.
        if d * self.facing >= 0.0 {
            return None;
        }
        let t = (self.coord - ray.origin[a]) * ray.inv_dir[a];
        if !(t > T_MIN && t < t_max) {
            return None;
        }
        let (ua, va) = plane_axes(self.axis);
        let pu = ray.origin[ua] + t * ray.dir[ua];
        let pv = ray.origin[va] + t * ray.dir[va];
        if pu < self.u[0] || pu > self.u[1] || pv < self.v[0] || pv > self.v[1] {
            return None;
        }
        Some(Hit {
            t,
            prim: index,
            normal_axis: self.axis,
            normal_sign: self.facing,
        })
    }
}

/// Slab test: the entry and exit parameters of `ray` through the box, and the axis of entry.
#[inline]
pub(crate) fn slab(ray: &Ray, min: &[f32; 3], max: &[f32; 3]) -> (f32, f32, usize) {
    let mut t_near = f32::NEG_INFINITY;
    let mut t_far = f32::INFINITY;
    let mut axis = 0;
    for i in 0..3 {
        let t0 = (min[i] - ray.origin[i]) * ray.inv_dir[i];
        let t1 = (max[i] - ray.origin[i]) * ray.inv_dir[i];
        let (lo, hi) = if t0 < t1 { (t0, t1) } else { (t1, t0) };
        // NaN (0·∞ for a ray in the slab's plane) must not shrink the interval: `>`/`<` skip it.
        if lo > t_near {
            t_near = lo;
            axis = i;
        }
        if hi < t_far {
            t_far = hi;
        }
    }
    (t_near, t_far, axis)
}

impl Cuboid {
    #[inline]
    fn intersect(&self, ray: &Ray, t_max: f32, index: u32) -> Option<Hit> {
        let (t_near, t_far, axis) = slab(ray, &self.min, &self.max);
        // From inside (t_near ≤ 0) a box is not visible: scenes never put the camera in one.
        if !(t_near > T_MIN && t_near <= t_far && t_near < t_max) {
            return None;
        }
        Some(Hit {
            t: t_near,
            prim: index,
            normal_axis: axis as u8,
            normal_sign: if ray.dir[axis] > 0.0 { -1.0 } else { 1.0 },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wall_x(coord: f32, facing: f32) -> Primitive {
        Primitive::Rect(Rect {
            axis: 0,
            coord,
            facing,
            u: [-1.0, 1.0],
            v: [0.0, 2.0],
            tex_origin: [-1.0, 0.0],
            material: 0,
            room: 0,
            decals: [0, 0],
        })
    }

    #[test]
    fn rect_is_one_sided() {
        let ray = Ray::new([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
        let hit = wall_x(2.0, -1.0).intersect(&ray, f32::INFINITY, 3).unwrap();
        assert_eq!(hit.t, 2.0);
        assert_eq!((hit.prim, hit.normal_axis, hit.normal_sign), (3, 0, -1.0));
        assert!(wall_x(2.0, 1.0).intersect(&ray, f32::INFINITY, 0).is_none());
        assert!(
            wall_x(2.0, -1.0).intersect(&ray, 1.5, 0).is_none(),
            "beyond t_max"
        );
    }

    #[test]
    fn rect_bounds_are_respected() {
        let ray = Ray::new([0.0, 1.5, 1.0], [1.0, 0.0, 0.0]);
        assert!(wall_x(2.0, -1.0).intersect(&ray, f32::INFINITY, 0).is_none());
    }

    #[test]
    fn cuboid_entry_face_and_normal() {
        let b = Primitive::Cuboid(Cuboid {
            min: [1.0, -0.5, 0.0],
            max: [2.0, 0.5, 1.0],
            material: 0,
            room: 0,
        });
        let hit = b
            .intersect(&Ray::new([0.0, 0.0, 0.5], [2.0, 0.0, 0.0]), f32::INFINITY, 0)
            .unwrap();
        assert_eq!(hit.t, 0.5);
        assert_eq!((hit.normal_axis, hit.normal_sign), (0, -1.0));
        // From above, straight down: enters through the top face.
        let hit = b
            .intersect(&Ray::new([1.5, 0.0, 3.0], [0.0, 0.0, -1.0]), f32::INFINITY, 0)
            .unwrap();
        assert_eq!((hit.t, hit.normal_axis, hit.normal_sign), (2.0, 2, 1.0));
        // A ray that misses.
        assert!(
            b.intersect(&Ray::new([0.0, 2.0, 0.5], [1.0, 0.0, 0.0]), f32::INFINITY, 0)
                .is_none()
        );
    }

    #[test]
    fn translation_moves_bounds_and_texture_origin() {
        let r = wall_x(2.0, -1.0).translated([5.0, 1.0, 0.5]);
        assert_eq!(r.bounds(), ([7.0, 0.0, 0.5], [7.0, 2.0, 2.5]));
        let Primitive::Rect(r) = r else { unreachable!() };
        assert_eq!(r.tex_origin, [0.0, 0.5]);
        let d = Decal {
            u: [0.0, 1.0],
            v: [1.0, 2.0],
            tex_origin: [0.0, 1.0],
            material: 2,
        }
        .translated(1.0, 0.5);
        assert!(d.contains(1.5, 2.0) && !d.contains(0.5, 2.0));
        assert_eq!(d.tex_origin, [1.0, 1.5]);
    }
}
