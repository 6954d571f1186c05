//! The street block: a road around a city block with façades on both sides, pavements with
//! kerbs, trees and lamp posts, shop signs, a dashed centre line, sun and sky.
//!
//! Façades come from a palette of four designs (window grids whose texture starts at each
//! building's corner), so buildings of the same design look identical and stretches of the route
//! look alike, as streets do; the shop signs, trees and the irregular building widths are what
//! tells places apart. The layout is fixed (its own seed), independent of the run's seed.
//!
//! World frame as the other scenes: metres, z up, ground at z = 0.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::route::Loop;
use crate::color::Rgb;
use crate::lighting::Light;
use crate::presets::random_poster;
use crate::primitive::{Cuboid, Primitive, Rect};
use crate::scene::{Room, Scene};
use crate::texture::Texture;

/// Fixed seed of the layout (building widths, heights, designs, signs, trees).
const LAYOUT_SEED: u64 = 0x5742_0001;
/// The lane the car keeps: counter-clockwise around the block, on the left of the road.
pub const LANE: Loop = Loop {
    x0: 0.0,
    y0: 0.0,
    width: 100.0,
    height: 60.0,
    radius: 12.0,
};
/// Lane centre to road centre (the road's centre line is this far outside the lane), metres.
const LANE_TO_CENTRE: f32 = 2.0;
const ROAD_HALF_WIDTH: f32 = 4.5;
const PAVEMENT: f32 = 3.0;
const KERB: f32 = 0.12;
const BUILDING_DEPTH: f32 = 10.0;
/// Side of the grid cells primitives are grouped by for the ray query, metres.
const CELL: f32 = 30.0;

/// An axis-aligned rectangle `[x0, x1] × [y0, y1]`.
#[derive(Clone, Copy)]
struct Area {
    x0: f32,
    y0: f32,
    x1: f32,
    y1: f32,
}

impl Area {
    fn inset(self, d: f32) -> Area {
        Area {
            x0: self.x0 + d,
            y0: self.y0 + d,
            x1: self.x1 - d,
            y1: self.y1 - d,
        }
    }
}

/// Collects primitives and materials; rooms are grid cells.
struct Street {
    materials: Vec<Texture>,
    prims: Vec<Primitive>,
}

impl Street {
    fn material(&mut self, t: Texture) -> u16 {
        self.materials.push(t);
        (self.materials.len() - 1) as u16
    }

    fn cuboid(&mut self, min: [f32; 3], max: [f32; 3], material: u16) {
        self.prims.push(Primitive::Cuboid(Cuboid {
            min,
            max,
            material,
            room: 0,
        }));
    }

    /// A vertical sign on the plane `axis = coord` facing `facing`, spanning `u` along the other
    /// horizontal axis and `v` in height, its texture starting at its corner.
    fn sign(&mut self, axis: u8, coord: f32, facing: f32, u: [f32; 2], v: [f32; 2], material: u16) {
        self.prims.push(Primitive::Rect(Rect {
            axis,
            coord,
            facing,
            u,
            v,
            tex_origin: [u[0], v[0]],
            material,
            room: 0,
            decals: [0, 0],
        }));
    }
}

/// One side of the road, as the line of façades along it: buildings stand on the far side of
/// the line from the road.
struct Frontage {
    /// 0: the line is `y = coord` (buildings along x); 1: `x = coord`.
    axis: u8,
    coord: f32,
    /// Which way the buildings extend from the line (+1 or −1 along the line's normal axis).
    away: f32,
    from: f32,
    to: f32,
}

/// Builds the street scene.
pub fn build() -> Scene {
    let mut rng = ChaCha8Rng::seed_from_u64(LAYOUT_SEED);
    let mut st = Street {
        materials: Vec::new(),
        prims: Vec::new(),
    };
    let asphalt = st.material(Texture::Noise {
        a: Rgb::from_srgb8(55, 55, 58),
        b: Rgb::from_srgb8(85, 84, 82),
        scale: 0.6,
        octaves: 3,
        seed: 101,
    });
    let paving = st.material(Texture::Tiles {
        tile: Rgb::from_srgb8(150, 145, 135),
        grout: Rgb::from_srgb8(100, 98, 92),
        size: 0.6,
        grout_width: 0.04,
        seed: 102,
    });
    let paint = st.material(Texture::Solid {
        color: Rgb::from_srgb8(230, 230, 220),
    });
    let bark = st.material(Texture::Noise {
        a: Rgb::from_srgb8(70, 50, 35),
        b: Rgb::from_srgb8(105, 80, 55),
        scale: 0.1,
        octaves: 2,
        seed: 103,
    });
    let leaves = st.material(Texture::Noise {
        a: Rgb::from_srgb8(40, 85, 35),
        b: Rgb::from_srgb8(95, 140, 60),
        scale: 0.4,
        octaves: 3,
        seed: 104,
    });
    let metal = st.material(Texture::Solid {
        color: Rgb::from_srgb8(90, 95, 100),
    });
    // The façade palette: window grids on four wall colours.
    let facades: Vec<u16> = [
        ((165, 95, 70), (45, 55, 70), 3.0, 1.3),
        ((200, 190, 165), (60, 70, 85), 3.4, 1.6),
        ((120, 120, 125), (35, 45, 60), 2.6, 0.9),
        ((215, 205, 190), (70, 60, 55), 3.2, 1.8),
    ]
    .into_iter()
    .enumerate()
    .map(|(k, (wall, glass, size, wall_width))| {
        st.material(Texture::Tiles {
            tile: Rgb::from_srgb8(glass.0, glass.1, glass.2),
            grout: Rgb::from_srgb8(wall.0, wall.1, wall.2),
            size,
            grout_width: wall_width,
            seed: 110 + k as u32,
        })
    })
    .collect();

    let lane = Area {
        x0: LANE.x0 as f32,
        y0: LANE.y0 as f32,
        x1: (LANE.x0 + LANE.width) as f32,
        y1: (LANE.y0 + LANE.height) as f32,
    };
    let centre = lane.inset(-LANE_TO_CENTRE);
    let road_in = centre.inset(ROAD_HALF_WIDTH);
    let road_out = centre.inset(-ROAD_HALF_WIDTH);
    let front_in = road_in.inset(PAVEMENT);
    let front_out = road_out.inset(-PAVEMENT);

    // Ground, pavements (raised by the kerb) and the dashed centre line on the straights.
    let ground = road_out.inset(-60.0);
    st.prims.push(Primitive::Rect(Rect {
        axis: 2,
        coord: 0.0,
        facing: 1.0,
        u: [ground.x0, ground.x1],
        v: [ground.y0, ground.y1],
        tex_origin: [0.0, 0.0],
        material: asphalt,
        room: 0,
        decals: [0, 0],
    }));
    for (outer, inner) in [(road_in, front_in), (front_out, road_out)] {
        st.cuboid([outer.x0, outer.y0, 0.0], [outer.x1, inner.y0, KERB], paving);
        st.cuboid([outer.x0, inner.y1, 0.0], [outer.x1, outer.y1, KERB], paving);
        st.cuboid([outer.x0, inner.y0, 0.0], [inner.x0, inner.y1, KERB], paving);
        st.cuboid([inner.x1, inner.y0, 0.0], [outer.x1, inner.y1, KERB], paving);
    }
    let r = LANE.radius as f32;
    for (a, b, fixed, along_x) in [
        (centre.x0 + r, centre.x1 - r, centre.y0, true),
        (centre.x0 + r, centre.x1 - r, centre.y1, true),
        (centre.y0 + r, centre.y1 - r, centre.x0, false),
        (centre.y0 + r, centre.y1 - r, centre.x1, false),
    ] {
        let mut p = a;
        while p + 3.0 <= b {
            let (lo, hi) = ([p, fixed - 0.08], [p + 3.0, fixed + 0.08]);
            if along_x {
                st.cuboid([lo[0], lo[1], 0.0], [hi[0], hi[1], 0.006], paint);
            } else {
                st.cuboid([lo[1], lo[0], 0.0], [hi[1], hi[0], 0.006], paint);
            }
            p += 9.0;
        }
    }

    // Buildings along the eight frontages: inside the block (facing out) and outside (facing in).
    let corner_gap = 3.0;
    let frontages = [
        Frontage {
            axis: 0,
            coord: front_in.y0,
            away: 1.0,
            from: front_in.x0 + corner_gap,
            to: front_in.x1 - corner_gap,
        },
        Frontage {
            axis: 0,
            coord: front_in.y1,
            away: -1.0,
            from: front_in.x0 + corner_gap,
            to: front_in.x1 - corner_gap,
        },
        Frontage {
            axis: 1,
            coord: front_in.x0,
            away: 1.0,
            from: front_in.y0 + BUILDING_DEPTH,
            to: front_in.y1 - BUILDING_DEPTH,
        },
        Frontage {
            axis: 1,
            coord: front_in.x1,
            away: -1.0,
            from: front_in.y0 + BUILDING_DEPTH,
            to: front_in.y1 - BUILDING_DEPTH,
        },
        Frontage {
            axis: 0,
            coord: front_out.y0,
            away: -1.0,
            from: front_out.x0 - BUILDING_DEPTH,
            to: front_out.x1 + BUILDING_DEPTH,
        },
        Frontage {
            axis: 0,
            coord: front_out.y1,
            away: 1.0,
            from: front_out.x0 - BUILDING_DEPTH,
            to: front_out.x1 + BUILDING_DEPTH,
        },
        Frontage {
            axis: 1,
            coord: front_out.x0,
            away: -1.0,
            from: front_out.y0,
            to: front_out.y1,
        },
        Frontage {
            axis: 1,
            coord: front_out.x1,
            away: 1.0,
            from: front_out.y0,
            to: front_out.y1,
        },
    ];
    for f in &frontages {
        let mut p = f.from;
        while f.to - p > 4.0 {
            let width = rng.random_range(8.0..22.0f32).min(f.to - p);
            let height = rng.random_range(7.0..18.0f32);
            let design = facades[rng.random_range(0..facades.len())];
            let (n0, n1) = if f.away > 0.0 {
                (f.coord, f.coord + BUILDING_DEPTH)
            } else {
                (f.coord - BUILDING_DEPTH, f.coord)
            };
            let (min, max) = if f.axis == 0 {
                ([p, n0, 0.0], [p + width, n1, height])
            } else {
                ([n0, p, 0.0], [n1, p + width, height])
            };
            st.cuboid(min, max, design);
            // A shop sign on some buildings: the landmarks that make places distinct.
            if rng.random_bool(0.45) && width > 6.0 {
                let sw = rng.random_range(3.0..(width - 2.0).min(7.0));
                let sh = rng.random_range(0.8..1.6f32);
                let u0 = p + rng.random_range(0.5..(width - sw - 0.5));
                let z0 = rng.random_range(2.8..3.6f32);
                let tex = random_poster(&mut rng, sw, sh);
                let m = st.material(tex);
                // Just in front of the façade, facing the road.
                let coord = f.coord - 0.05 * f.away;
                st.sign(
                    if f.axis == 0 { 1 } else { 0 },
                    coord,
                    -f.away,
                    [u0, u0 + sw],
                    [z0, z0 + sh],
                    m,
                );
            }
            p += width
                + if rng.random_bool(0.3) {
                    rng.random_range(1.0..4.0)
                } else {
                    0.0
                };
        }
    }

    // Trees on both pavements at irregular spacing; lamp posts on the outer one, regularly.
    for (area, off) in [(road_in, PAVEMENT * 0.5), (road_out, -PAVEMENT * 0.5)] {
        let line = area.inset(off);
        let sides = [
            (line.x0, line.x1, line.y0, true),
            (line.x0, line.x1, line.y1, true),
            (line.y0, line.y1, line.x0, false),
            (line.y0, line.y1, line.x1, false),
        ];
        for (a, b, fixed, along_x) in sides {
            let mut p = a + rng.random_range(4.0..12.0);
            while p < b - 4.0 {
                let at = |u: f32, d: f32| if along_x { [u, fixed + d] } else { [fixed + d, u] };
                let [x, y] = at(p, 0.0);
                let crown = rng.random_range(1.0..1.6f32);
                let top = rng.random_range(4.5..6.5f32);
                st.cuboid([x - 0.18, y - 0.18, KERB], [x + 0.18, y + 0.18, top - 1.5], bark);
                st.cuboid(
                    [x - crown, y - crown, top - 2.6],
                    [x + crown, y + crown, top],
                    leaves,
                );
                p += rng.random_range(12.0..30.0);
            }
            if off < 0.0 {
                let mut p = a + 6.0;
                while p < b - 2.0 {
                    let [x, y] = if along_x {
                        [p, fixed + 1.0]
                    } else {
                        [fixed + 1.0, p]
                    };
                    st.cuboid([x - 0.08, y - 0.08, KERB], [x + 0.08, y + 0.08, 6.5], metal);
                    p += 35.0;
                }
            }
        }
    }

    // Group by grid cell (the ground is its own group): the rays of one view touch few cells.
    let (gx0, gy0) = (ground.x0, ground.y0);
    let cols = ((ground.x1 - gx0) / CELL).ceil() as u16;
    let rows = ((ground.y1 - gy0) / CELL).ceil() as u16;
    let mut rooms = vec![Room {
        name: "ground".into(),
        min: [ground.x0, ground.y0, 0.0],
        max: [ground.x1, ground.y1, 0.0],
        twin: None,
    }];
    for j in 0..rows {
        for i in 0..cols {
            let (x, y) = (gx0 + i as f32 * CELL, gy0 + j as f32 * CELL);
            rooms.push(Room {
                name: format!("cell {i},{j}"),
                min: [x, y, 0.0],
                max: [x + CELL, y + CELL, 30.0],
                twin: None,
            });
        }
    }
    for p in st.prims.iter_mut().skip(1) {
        let (lo, hi) = p.bounds();
        let i = (((lo[0] + hi[0]) / 2.0 - gx0) / CELL)
            .floor()
            .clamp(0.0, (cols - 1) as f32) as u16;
        let j = (((lo[1] + hi[1]) / 2.0 - gy0) / CELL)
            .floor()
            .clamp(0.0, (rows - 1) as f32) as u16;
        let room = 1 + j * cols + i;
        match p {
            Primitive::Rect(r) => r.room = room,
            Primitive::Cuboid(c) => c.room = room,
        }
    }
    let sun = Light::Directional {
        toward: [0.45, 0.3, -0.84],
        color: Rgb([1.0, 0.96, 0.88]),
        intensity: 0.75,
    };
    Scene::new(
        rooms,
        st.materials,
        st.prims,
        Vec::new(),
        vec![sun],
        Rgb([0.32, 0.34, 0.38]),
    )
    .with_sky(Rgb([0.42, 0.58, 0.85]))
}
