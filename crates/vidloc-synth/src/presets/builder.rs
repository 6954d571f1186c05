//! Building scenes room by room: walls with doorways, floors, ceilings, posters, boxes, stairs and
//! lamps, with the floorplan derived from the same declarations so geometry and walkable space
//! never disagree. [`SceneBuilder::copy_room`] makes an exact translated copy of a room, the
//! building block of perceptual aliasing.

use crate::color::Rgb;
use crate::floorplan::{Door, Floorplan, Footprint, WallSegment, Zone};
use crate::lighting::Light;
use crate::primitive::{Cuboid, Decal, Primitive, Rect, plane_axes};
use crate::scene::{Room, Scene};
use crate::texture::Texture;

/// A wall of a room, named by the coordinate it sits at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    XMin,
    XMax,
    YMin,
    YMax,
}

impl Side {
    pub const ALL: [Side; 4] = [Side::XMin, Side::XMax, Side::YMin, Side::YMax];

    /// The axis the wall is perpendicular to.
    fn axis(self) -> usize {
        match self {
            Side::XMin | Side::XMax => 0,
            Side::YMin | Side::YMax => 1,
        }
    }

    /// The other axis (the one the wall runs along).
    fn along(self) -> usize {
        1 - self.axis()
    }

    /// Direction of the wall's normal, pointing into the room.
    fn facing(self) -> f32 {
        match self {
            Side::XMin | Side::YMin => 1.0,
            Side::XMax | Side::YMax => -1.0,
        }
    }

    fn opposite(self) -> Side {
        match self {
            Side::XMin => Side::XMax,
            Side::XMax => Side::XMin,
            Side::YMin => Side::YMax,
            Side::YMax => Side::YMin,
        }
    }
}

/// A doorway in a wall: centre (metres from the wall's start along it), width and height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Opening {
    pub side: Side,
    pub offset: f32,
    pub width: f32,
    pub height: f32,
}

/// Materials of a room's shell.
#[derive(Debug, Clone, Copy)]
pub struct Shell {
    pub floor: u16,
    pub ceiling: u16,
    /// Wall materials in the order of [`Side::ALL`].
    pub walls: [u16; 4],
}

/// Accumulates rooms and their contents, then produces the [`Scene`] and its [`Floorplan`].
#[derive(Default)]
pub struct SceneBuilder {
    rooms: Vec<Room>,
    materials: Vec<Texture>,
    primitives: Vec<Primitive>,
    lights: Vec<Light>,
    /// Posters by room and wall, attached to the wall pieces they overlap in `finish`.
    posters: Vec<(u16, Side, Decal)>,
    openings: Vec<(u16, Opening)>,
    obstacles: Vec<(u16, Footprint)>,
    /// Per-room stay probabilities of walkers (see [`Zone::stay_probability`]).
    lingering: Vec<(u16, f64)>,
}

impl SceneBuilder {
    /// Registers a material, returning its index.
    pub fn material(&mut self, t: Texture) -> u16 {
        self.materials.push(t);
        (self.materials.len() - 1) as u16
    }

    /// A room with interior `min`..`min + size` (z from the floor at `min[2]`), its shell and
    /// doorways. Returns its index.
    pub fn room(
        &mut self,
        name: &str,
        min: [f32; 3],
        size: [f32; 3],
        shell: Shell,
        openings: &[Opening],
    ) -> u16 {
        let id = self.rooms.len() as u16;
        let max = [min[0] + size[0], min[1] + size[1], min[2] + size[2]];
        self.rooms.push(Room {
            name: name.to_string(),
            min,
            max,
            twin: None,
        });
        let floor = |z: f32, facing: f32, material: u16| Rect {
            axis: 2,
            coord: z,
            facing,
            u: [min[0], max[0]],
            v: [min[1], max[1]],
            tex_origin: [min[0], min[1]],
            material,
            room: id,
            decals: [0, 0],
        };
        self.primitives
            .push(Primitive::Rect(floor(min[2], 1.0, shell.floor)));
        self.primitives
            .push(Primitive::Rect(floor(max[2], -1.0, shell.ceiling)));
        for (k, side) in Side::ALL.into_iter().enumerate() {
            let mut holes: Vec<Opening> = openings.iter().copied().filter(|o| o.side == side).collect();
            holes.sort_by(|a, b| a.offset.total_cmp(&b.offset));
            self.wall(id, side, shell.walls[k], &holes);
            self.openings.extend(holes.into_iter().map(|o| (id, o)));
        }
        id
    }

    /// The pieces of one wall around its holes.
    fn wall(&mut self, room: u16, side: Side, material: u16, holes: &[Opening]) {
        let r = &self.rooms[room as usize];
        let (a, u) = (side.axis(), side.along());
        let coord = if side.facing() > 0.0 { r.min[a] } else { r.max[a] };
        let (u0, u1, z0, z1) = (r.min[u], r.max[u], r.min[2], r.max[2]);
        let mut piece = |ur: [f32; 2], vr: [f32; 2]| {
            if ur[1] - ur[0] > 1e-6 && vr[1] - vr[0] > 1e-6 {
                self.primitives.push(Primitive::Rect(Rect {
                    axis: a as u8,
                    coord,
                    facing: side.facing(),
                    u: ur,
                    v: vr,
                    tex_origin: [u0, z0],
                    material,
                    room,
                    decals: [0, 0],
                }));
            }
        };
        let mut start = u0;
        for h in holes {
            let (h0, h1) = (u0 + h.offset - h.width / 2.0, u0 + h.offset + h.width / 2.0);
            piece([start, h0], [z0, z1]);
            piece([h0, h1], [z0 + h.height, z1]);
            start = h1;
        }
        piece([start, u1], [z0, z1]);
    }

    /// A poster on `side` of `room`: centred `along` metres from the wall's start and `z` above the
    /// floor, `w × h` metres. Posters on one wall must not overlap.
    #[allow(clippy::too_many_arguments)]
    pub fn poster(&mut self, room: u16, side: Side, along: f32, z: f32, w: f32, h: f32, texture: Texture) {
        let material = self.material(texture);
        let r = &self.rooms[room as usize];
        let (pu, pv) = (r.min[side.along()] + along - w / 2.0, r.min[2] + z - h / 2.0);
        let decal = Decal {
            u: [pu, pu + w],
            v: [pv, pv + h],
            tex_origin: [pu, pv],
            material,
        };
        self.posters.push((room, side, decal));
    }

    /// A box in `room` from `min` to `max` (world coordinates) that the camera walks around.
    pub fn cuboid(&mut self, room: u16, min: [f32; 3], max: [f32; 3], material: u16) {
        self.primitives.push(Primitive::Cuboid(Cuboid {
            min,
            max,
            material,
            room,
        }));
        self.obstacles.push((
            room,
            Footprint {
                min: [min[0] as f64, min[1] as f64],
                max: [max[0] as f64, max[1] as f64],
            },
        ));
    }

    /// A flight of `n` steps rising along +x from `start` (world coordinates of the first step's
    /// lower corner), each `run` deep, `rise` high and `width` wide (along +y).
    #[allow(clippy::too_many_arguments)]
    pub fn stairs(
        &mut self,
        room: u16,
        start: [f32; 3],
        n: usize,
        run: f32,
        rise: f32,
        width: f32,
        material: u16,
    ) {
        for i in 0..n {
            let x0 = start[0] + i as f32 * run;
            self.cuboid(
                room,
                [x0, start[1], start[2]],
                [x0 + run, start[1] + width, start[2] + (i + 1) as f32 * rise],
                material,
            );
        }
    }

    /// Makes walkers stay in `room` (walk to another spot in it) with probability `p` at each
    /// waypoint instead of the trajectory's default; copies of the room inherit it.
    pub fn linger(&mut self, room: u16, p: f64) {
        self.lingering.push((room, p));
    }

    /// A point light confined to `room`.
    pub fn lamp(&mut self, room: u16, position: [f32; 3], color: Rgb, intensity: f32, falloff: f32) {
        self.lights.push(Light::Point {
            position,
            color,
            intensity,
            falloff,
            room: Some(room),
        });
    }

    /// A light that reaches every room (directional lights are translation invariant, so they do
    /// not break the identity of twin rooms).
    pub fn global_light(&mut self, light: Light) {
        self.lights.push(light);
    }

    /// An exact copy of room `src` (shell, doorways, contents, lamps) moved so that its interior
    /// starts at `min`; the two rooms are recorded as each other's twin.
    pub fn copy_room(&mut self, src: u16, name: &str, min: [f32; 3]) -> u16 {
        let id = self.rooms.len() as u16;
        let s = self.rooms[src as usize].clone();
        let off: [f32; 3] = std::array::from_fn(|i| min[i] - s.min[i]);
        let max = std::array::from_fn(|i| s.max[i] + off[i]);
        self.rooms.push(Room {
            name: name.to_string(),
            min,
            max,
            twin: Some(src),
        });
        self.rooms[src as usize].twin = Some(id);
        let copies: Vec<Primitive> = self
            .primitives
            .iter()
            .filter(|p| p.room() == src)
            .map(|p| {
                let mut q = p.translated(off);
                match &mut q {
                    Primitive::Rect(r) => r.room = id,
                    Primitive::Cuboid(c) => c.room = id,
                }
                q
            })
            .collect();
        self.primitives.extend(copies);
        let lamps: Vec<Light> = self
            .lights
            .iter()
            .filter_map(|l| match *l {
                Light::Point {
                    position,
                    color,
                    intensity,
                    falloff,
                    room: Some(r),
                } if r == src => Some(Light::Point {
                    position: std::array::from_fn(|i| position[i] + off[i]),
                    color,
                    intensity,
                    falloff,
                    room: Some(id),
                }),
                _ => None,
            })
            .collect();
        self.lights.extend(lamps);
        let posters: Vec<_> = self
            .posters
            .iter()
            .filter(|(r, _, _)| *r == src)
            .map(|&(_, side, d)| {
                let (ua, va) = plane_axes(side.axis() as u8);
                (id, side, d.translated(off[ua], off[va]))
            })
            .collect();
        self.posters.extend(posters);
        let openings: Vec<_> = self
            .openings
            .iter()
            .filter(|(r, _)| *r == src)
            .map(|&(_, o)| (id, o))
            .collect();
        self.openings.extend(openings);
        let (dx, dy) = (off[0] as f64, off[1] as f64);
        let obstacles: Vec<_> = self
            .obstacles
            .iter()
            .filter(|(r, _)| *r == src)
            .map(|&(_, f)| {
                (
                    id,
                    Footprint {
                        min: [f.min[0] + dx, f.min[1] + dy],
                        max: [f.max[0] + dx, f.max[1] + dy],
                    },
                )
            })
            .collect();
        self.obstacles.extend(obstacles);
        id
    }

    /// The scene and its floorplan.
    ///
    /// # Panics
    /// If a doorway has no matching doorway in an adjacent room (a preset bug, caught by tests).
    pub fn finish(mut self, ambient: Rgb) -> (Scene, Floorplan) {
        let mut decals = Vec::new();
        for prim in &mut self.primitives {
            let Primitive::Rect(r) = prim else { continue };
            let start = decals.len() as u32;
            for (room, side, d) in &self.posters {
                let on_this_wall =
                    *room == r.room && side.axis() == r.axis as usize && side.facing() == r.facing;
                let overlaps = d.u[0] < r.u[1] && d.u[1] > r.u[0] && d.v[0] < r.v[1] && d.v[1] > r.v[0];
                if on_this_wall && overlaps {
                    decals.push(*d);
                }
            }
            r.decals = [start, decals.len() as u32];
        }
        let world = |room: u16, o: &Opening| {
            let r = &self.rooms[room as usize];
            let (a, u) = (o.side.axis(), o.side.along());
            let mut c = [0.0f64; 2];
            c[a] = if o.side.facing() > 0.0 { r.min[a] } else { r.max[a] } as f64;
            c[u] = (r.min[u] + o.offset) as f64;
            c
        };
        let mut doors = Vec::new();
        for (i, (ra, oa)) in self.openings.iter().enumerate() {
            let ca = world(*ra, oa);
            let partner = self.openings.iter().enumerate().find(|(_, (rb, ob))| {
                let cb = world(*rb, ob);
                rb != ra
                    && ob.side == oa.side.opposite()
                    && (ca[0] - cb[0]).abs() + (ca[1] - cb[1]).abs() < 1e-3
            });
            let Some((j, (rb, _))) = partner else {
                panic!(
                    "doorway of room {} has no matching doorway next door",
                    self.rooms[*ra as usize].name
                )
            };
            if i < j {
                doors.push(Door {
                    rooms: [*ra as usize, *rb as usize],
                    center: ca,
                    axis: oa.side.axis(),
                    width: oa.width as f64,
                });
            }
        }
        let mut walls = Vec::new();
        for (id, r) in self.rooms.iter().enumerate() {
            for side in Side::ALL {
                let (a, u) = (side.axis(), side.along());
                let coord = if side.facing() > 0.0 { r.min[a] } else { r.max[a] } as f64;
                let mut holes: Vec<&Opening> = self
                    .openings
                    .iter()
                    .filter(|(ro, o)| *ro as usize == id && o.side == side)
                    .map(|(_, o)| o)
                    .collect();
                holes.sort_by(|x, y| x.offset.total_cmp(&y.offset));
                let mut start = r.min[u] as f64;
                let mut seg = |s0: f64, s1: f64| {
                    if s1 > s0 {
                        let (mut a0, mut b0) = ([0.0; 2], [0.0; 2]);
                        (a0[a], b0[a]) = (coord, coord);
                        (a0[u], b0[u]) = (s0, s1);
                        walls.push(WallSegment { a: a0, b: b0 });
                    }
                };
                for h in holes {
                    let c = (r.min[u] + h.offset) as f64;
                    seg(start, c - h.width as f64 / 2.0);
                    start = c + h.width as f64 / 2.0;
                }
                seg(start, r.max[u] as f64);
            }
        }
        let zones = self
            .rooms
            .iter()
            .enumerate()
            .map(|(id, r)| Zone {
                min: [r.min[0] as f64, r.min[1] as f64],
                max: [r.max[0] as f64, r.max[1] as f64],
                stay_probability: self
                    .lingering
                    .iter()
                    .rev()
                    .find(|(room, _)| *room as usize == id)
                    .map(|&(_, p)| p),
            })
            .collect();
        let plan = Floorplan {
            walls,
            obstacles: self.obstacles.into_iter().map(|(_, f)| f).collect(),
            zones,
            doors,
        };
        (
            Scene::new(
                self.rooms,
                self.materials,
                self.primitives,
                decals,
                self.lights,
                ambient,
            ),
            plan,
        )
    }
}
