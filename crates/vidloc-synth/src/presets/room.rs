//! `room`: one 5 m × 4 m room with distinct paint on each wall, several posters per wall, a
//! table, a tall cabinet, a stack of crates and a short flight of steps, so that any view of it
//! is unique.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::builder::{SceneBuilder, Shell, Side};
use super::{Preset, SceneSpec, paint, random_poster};
use crate::color::Rgb;
use crate::lighting::Light;
use crate::texture::Texture;
use crate::trajectory::TrajectoryParams;

/// Fixed seed of the poster designs.
const DESIGN_SEED: u64 = 0x0070_0001;

pub(super) fn build() -> SceneSpec {
    let mut rng = ChaCha8Rng::seed_from_u64(DESIGN_SEED);
    let mut b = SceneBuilder::default();
    let floor = b.material(Texture::Planks {
        a: Rgb::from_srgb8(150, 105, 70),
        b: Rgb::from_srgb8(190, 150, 105),
        width: 0.18,
        seed: 11,
    });
    let ceiling = b.material(Texture::Tiles {
        tile: Rgb::from_srgb8(225, 225, 220),
        grout: Rgb::from_srgb8(150, 150, 150),
        size: 0.6,
        grout_width: 0.02,
        seed: 12,
    });
    let walls = [
        b.material(paint(Rgb::from_srgb8(170, 190, 215), 21)),
        b.material(paint(Rgb::from_srgb8(220, 205, 170), 22)),
        b.material(Texture::Stripes {
            a: Rgb::from_srgb8(170, 200, 165),
            b: Rgb::from_srgb8(140, 175, 135),
            period: 0.25,
            duty: 0.4,
            along_v: false,
        }),
        b.material(paint(Rgb::from_srgb8(215, 160, 140), 24)),
    ];
    let (sx, sy, h) = (5.0, 4.0, 2.6);
    let room = b.room(
        "room",
        [0.0, 0.0, 0.0],
        [sx, sy, h],
        Shell {
            floor,
            ceiling,
            walls,
        },
        &[],
    );

    // Posters: (side, centre along the wall, centre height, width, height).
    let posters: [(Side, f32, f32, f32, f32); 13] = [
        (Side::XMin, 0.9, 1.5, 0.6, 0.8),
        (Side::XMin, 2.0, 1.2, 0.5, 0.5),
        (Side::XMin, 3.1, 1.7, 0.7, 0.5),
        (Side::XMax, 1.9, 1.6, 0.8, 0.6),
        (Side::XMax, 3.2, 1.3, 0.5, 0.7),
        (Side::XMax, 0.6, 2.0, 0.4, 0.4),
        (Side::YMin, 0.8, 1.4, 0.5, 0.7),
        (Side::YMin, 2.0, 1.8, 0.9, 0.5),
        (Side::YMin, 4.3, 2.1, 0.5, 0.5),
        (Side::YMax, 1.0, 1.6, 0.6, 0.6),
        (Side::YMax, 2.4, 1.5, 0.8, 0.5),
        (Side::YMax, 3.8, 1.3, 0.5, 0.8),
        (Side::YMax, 4.6, 2.0, 0.4, 0.5),
    ];
    for (side, along, z, w, ph) in posters {
        let t = random_poster(&mut rng, w, ph);
        b.poster(room, side, along, z, w, ph, t);
    }

    let wood = b.material(Texture::Noise {
        a: Rgb::from_srgb8(90, 60, 40),
        b: Rgb::from_srgb8(130, 90, 55),
        scale: 0.12,
        octaves: 2,
        seed: 31,
    });
    let metal = b.material(Texture::Stripes {
        a: Rgb::from_srgb8(110, 120, 130),
        b: Rgb::from_srgb8(70, 75, 85),
        period: 0.3,
        duty: 0.1,
        along_v: true,
    });
    let crate_tex = b.material(Texture::Checker {
        a: Rgb::from_srgb8(200, 160, 60),
        b: Rgb::from_srgb8(160, 120, 40),
        size: 0.125,
    });
    let step = b.material(Texture::Stripes {
        a: Rgb::from_srgb8(120, 120, 125),
        b: Rgb::from_srgb8(200, 200, 205),
        period: 0.35,
        duty: 0.15,
        along_v: false,
    });
    b.cuboid(room, [1.9, 3.2, 0.0], [3.1, 3.85, 0.75], wood); // table against the far wall
    b.cuboid(room, [0.15, 0.15, 0.0], [0.75, 0.65, 1.9], metal); // cabinet in a corner
    b.cuboid(room, [0.2, 2.7, 0.0], [0.7, 3.2, 0.5], crate_tex); // crates
    b.cuboid(room, [0.25, 2.75, 0.5], [0.65, 3.15, 0.85], crate_tex);
    b.stairs(room, [3.1, 0.05, 0.0], 4, 0.35, 0.2, 0.9, step); // steps up to the right

    b.global_light(Light::Directional {
        toward: [0.3, 0.45, -0.84],
        color: Rgb([1.0, 0.97, 0.9]),
        intensity: 0.45,
    });
    b.lamp(room, [2.5, 2.0, 2.45], Rgb([1.0, 0.95, 0.85]), 1.4, 2.2);
    let (scene, floorplan) = b.finish(Rgb([0.28, 0.28, 0.3]));
    SceneSpec {
        preset: Preset::Room,
        scene,
        floorplan,
        trajectory: TrajectoryParams::default(),
        max_aliased_run_s: None,
        min_aliased_s: None,
    }
}
