//! `aliased`: perceptual aliasing that temporal context can resolve.
//!
//! Five rooms in a row along x, joined by centred doorways:
//!
//! ```text
//!   y=3.2 ┌──────┬───────┬──────┬───────┬──────┐
//!         │  D1  │   A   │  D2  │   A'  │  D3  │
//!         │      ║       ║      ║       ║      │   ║ = doorway (1.0 m wide, 2.1 m high)
//!   y=0   └──────┴───────┴──────┴───────┴──────┘
//!         x=0    4       8.5    12.5    17     21
//! ```
//!
//! `A'` is an exact copy of `A` moved 8.5 m along x: same shell, textures, stairs, posters and
//! lamp (its lamp lights only its own room, as does every room's). From inside `A` or `A'`, any
//! view that does not look through a doorway is pixel-identical between the two, so a single-frame
//! regressor cannot tell them apart. The three `D` rooms are all different; walkers linger in the
//! twin rooms and glance at their walls, and trajectories are re-drawn if they ever see only one
//! twin room for more than [`MAX_ALIASED_RUN_S`] seconds: every ambiguous frame lies within a few
//! seconds of a distinctive one (a view through a doorway), which a clip-based model can use.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::builder::{Opening, SceneBuilder, Shell, Side};
use super::{Preset, SceneSpec, paint, random_poster};
use crate::color::Rgb;
use crate::lighting::Light;
use crate::texture::{PosterPattern, Texture};
use crate::trajectory::TrajectoryParams;

/// Fixed seed of the poster designs.
const DESIGN_SEED: u64 = 0x0070_0002;
/// Longest time a trajectory may see nothing but one twin room.
pub const MAX_ALIASED_RUN_S: f64 = 3.0;

/// Least time a sequence starting in a twin room spends with ambiguous views.
pub const MIN_ALIASED_S: f64 = 1.0;
/// Chance that a walker in a twin room walks to another spot in it rather than leaving.
const TWIN_STAY_PROBABILITY: f64 = 0.7;

const WIDTH: f32 = 3.2;
const HEIGHT: f32 = 2.5;
/// Lengths (along x) of the distinctive and the twin rooms, and where each room starts.
const D_LEN: f32 = 4.0;
const TWIN_LEN: f32 = 4.5;
const D1_X: f32 = 0.0;
const A_X: f32 = D1_X + D_LEN;
const D2_X: f32 = A_X + TWIN_LEN;
const A2_X: f32 = D2_X + D_LEN;
const D3_X: f32 = A2_X + TWIN_LEN;
const DOOR: Opening = Opening {
    side: Side::XMin,
    offset: WIDTH / 2.0,
    width: 1.0,
    height: 2.1,
};

fn door(side: Side) -> Opening {
    Opening { side, ..DOOR }
}

pub(super) fn build() -> SceneSpec {
    let mut rng = ChaCha8Rng::seed_from_u64(DESIGN_SEED);
    let mut b = SceneBuilder::default();
    let both = [door(Side::XMin), door(Side::XMax)];

    // D1: a blue study with a desk and a bookcase.
    let d1 = distinct_room(
        &mut b,
        "D1",
        D1_X,
        [(60, 90, 150), (140, 165, 200), (110, 140, 190), (90, 120, 170)],
        &[door(Side::XMax)],
    );
    let desk = b.material(Texture::Noise {
        a: Rgb::from_srgb8(95, 60, 35),
        b: Rgb::from_srgb8(140, 95, 55),
        scale: 0.1,
        octaves: 2,
        seed: 41,
    });
    let books = b.material(Texture::Stripes {
        a: Rgb::from_srgb8(170, 40, 40),
        b: Rgb::from_srgb8(40, 120, 60),
        period: 0.09,
        duty: 0.45,
        along_v: false,
    });
    b.cuboid(d1, [D1_X + 0.6, 2.5, 0.0], [D1_X + 2.0, 3.2, 0.75], desk);
    b.cuboid(d1, [D1_X + 2.6, 0.0, 0.0], [D1_X + 3.7, 0.4, 1.9], books);
    posters(
        &mut b,
        &mut rng,
        d1,
        &[
            (Side::XMin, 0.9),
            (Side::XMin, 2.3),
            (Side::YMin, 1.2),
            (Side::YMax, 3.0),
        ],
    );
    b.lamp(d1, [D1_X + 2.0, 1.6, 2.4], Rgb([0.85, 0.9, 1.0]), 1.3, 2.0);

    // A: the room that exists twice. Grey stairs along the far wall, repetitive banding, two
    // posters: distinctive within the chain except for its copy.
    let a_shell = shell_of(&mut b, [(150, 150, 145); 4]);
    let a = b.room("A", [A_X, 0.0, 0.0], [TWIN_LEN, WIDTH, HEIGHT], a_shell, &both);
    // A dado strip along the near wall and a banded frieze above the stairs.
    b.poster(
        a,
        Side::YMin,
        TWIN_LEN / 2.0,
        0.9,
        TWIN_LEN,
        0.3,
        Texture::Solid {
            color: Rgb::from_srgb8(95, 95, 90),
        },
    );
    let frieze = Texture::Stripes {
        a: Rgb::from_srgb8(150, 150, 145),
        b: Rgb::from_srgb8(115, 115, 110),
        period: 0.3,
        duty: 0.5,
        along_v: false,
    };
    b.poster(a, Side::YMax, TWIN_LEN / 2.0, 2.05, TWIN_LEN, 0.8, frieze);
    let step = b.material(Texture::Stripes {
        a: Rgb::from_srgb8(125, 125, 130),
        b: Rgb::from_srgb8(190, 190, 195),
        period: 0.45,
        duty: 0.12,
        along_v: false,
    });
    b.stairs(a, [A_X + 0.5, 2.35, 0.0], 6, 0.5, 0.14, 0.85, step);
    let twin_posters = [
        Texture::Poster {
            width: 0.7,
            height: 0.5,
            border: Rgb::from_srgb8(40, 40, 40),
            paper: Rgb::from_srgb8(230, 225, 210),
            ink: Rgb::from_srgb8(200, 90, 30),
            pattern: PosterPattern::Rings { count: 3.0 },
        },
        Texture::Poster {
            width: 0.5,
            height: 0.7,
            border: Rgb::from_srgb8(200, 200, 200),
            paper: Rgb::from_srgb8(20, 25, 30),
            ink: Rgb::from_srgb8(60, 170, 200),
            pattern: PosterPattern::Diagonal {
                count: 5.0,
                angle_deg: 35.0,
            },
        },
    ];
    let [p0, p1] = twin_posters;
    b.poster(a, Side::YMin, 1.0, 1.6, 0.7, 0.5, p0);
    b.poster(a, Side::YMin, 3.2, 1.7, 0.5, 0.7, p1);
    // Small signs beside the doorways, different at the two ends so the room's own halves differ.
    let sign = |ink: (u8, u8, u8), pattern| Texture::Poster {
        width: 0.45,
        height: 0.45,
        border: Rgb::from_srgb8(30, 30, 30),
        paper: Rgb::from_srgb8(235, 235, 230),
        ink: Rgb::from_srgb8(ink.0, ink.1, ink.2),
        pattern,
    };
    b.poster(
        a,
        Side::XMin,
        0.6,
        1.5,
        0.45,
        0.45,
        sign((40, 60, 160), PosterPattern::Checker { n: 3.0 }),
    );
    b.poster(
        a,
        Side::XMax,
        2.6,
        1.5,
        0.45,
        0.45,
        sign((170, 40, 120), PosterPattern::Triangle { size: 0.8 }),
    );
    b.lamp(a, [A_X + 2.6, 1.2, 2.35], Rgb([1.0, 0.93, 0.8]), 1.2, 2.0);
    // Walkers look around in the twin rooms before moving on (as on a staircase).
    b.linger(a, TWIN_STAY_PROBABILITY);

    // D2: a green workshop with crates and a workbench.
    let d2 = distinct_room(
        &mut b,
        "D2",
        D2_X,
        [(70, 130, 80), (180, 200, 150), (130, 170, 110), (200, 210, 170)],
        &both,
    );
    let crates = b.material(Texture::Checker {
        a: Rgb::from_srgb8(210, 170, 60),
        b: Rgb::from_srgb8(150, 110, 30),
        size: 0.1,
    });
    let bench = b.material(Texture::Stripes {
        a: Rgb::from_srgb8(90, 90, 100),
        b: Rgb::from_srgb8(160, 60, 50),
        period: 0.4,
        duty: 0.2,
        along_v: false,
    });
    b.cuboid(d2, [D2_X + 0.8, 2.6, 0.0], [D2_X + 1.6, 3.2, 0.6], crates);
    b.cuboid(d2, [D2_X + 0.9, 2.7, 0.6], [D2_X + 1.5, 3.1, 1.1], crates);
    b.cuboid(d2, [D2_X + 2.2, 0.0, 0.0], [D2_X + 3.6, 0.6, 0.9], bench);
    posters(
        &mut b,
        &mut rng,
        d2,
        &[
            (Side::YMin, 0.9),
            (Side::YMax, 2.4),
            (Side::YMax, 3.5),
            (Side::XMin, 0.5),
        ],
    );
    b.lamp(d2, [D2_X + 2.0, 1.6, 2.4], Rgb([0.9, 1.0, 0.85]), 1.3, 2.0);

    // A': the copy.
    b.copy_room(a, "A'", [A2_X, 0.0, 0.0]);

    // D3: a red lounge with a sofa and a tall plant-like column.
    let d3 = distinct_room(
        &mut b,
        "D3",
        D3_X,
        [(170, 80, 70), (230, 190, 170), (200, 130, 110), (150, 60, 60)],
        &[door(Side::XMin)],
    );
    let sofa = b.material(Texture::Noise {
        a: Rgb::from_srgb8(60, 40, 90),
        b: Rgb::from_srgb8(110, 70, 150),
        scale: 0.15,
        octaves: 2,
        seed: 43,
    });
    let column = b.material(Texture::Checker {
        a: Rgb::from_srgb8(30, 110, 40),
        b: Rgb::from_srgb8(200, 220, 90),
        size: 0.15,
    });
    b.cuboid(d3, [D3_X + 1.0, 2.4, 0.0], [D3_X + 3.0, 3.2, 0.8], sofa);
    b.cuboid(d3, [D3_X + 3.2, 0.2, 0.0], [D3_X + 3.7, 0.7, 2.0], column);
    posters(
        &mut b,
        &mut rng,
        d3,
        &[
            (Side::XMax, 1.6),
            (Side::YMin, 1.5),
            (Side::YMin, 2.8),
            (Side::YMax, 0.5),
        ],
    );
    b.lamp(d3, [D3_X + 2.0, 1.6, 2.4], Rgb([1.0, 0.85, 0.75]), 1.3, 2.0);

    b.global_light(Light::Directional {
        toward: [0.35, 0.4, -0.85],
        color: Rgb([1.0, 0.97, 0.92]),
        intensity: 0.45,
    });
    let (scene, floorplan) = b.finish(Rgb([0.28, 0.28, 0.3]));
    SceneSpec {
        preset: Preset::Aliased,
        scene,
        floorplan,
        // In the twin rooms mostly views towards the side walls avoid the doorways; the walker's
        // glances at the walls provide them.
        trajectory: TrajectoryParams {
            stay_probability: 0.3,
            ..TrajectoryParams::default()
        },
        max_aliased_run_s: Some(MAX_ALIASED_RUN_S),
        min_aliased_s: Some(MIN_ALIASED_S),
    }
}

/// Room shell with wall paint from the four sRGB base colours (one per side), planks on the floor
/// (their pattern seeded by the colours, so different rooms get different boards) and tiles on
/// the ceiling.
fn shell_of(b: &mut SceneBuilder, bases: [(u8, u8, u8); 4]) -> Shell {
    let floor = b.material(Texture::Planks {
        a: Rgb::from_srgb8(120, 95, 75),
        b: Rgb::from_srgb8(165, 135, 100),
        width: 0.2,
        seed: u32::from(bases[0].0) * 3 + u32::from(bases[0].2),
    });
    let ceiling = b.material(Texture::Tiles {
        tile: Rgb::from_srgb8(220, 220, 215),
        grout: Rgb::from_srgb8(140, 140, 140),
        size: 0.6,
        grout_width: 0.02,
        seed: 6,
    });
    let walls =
        bases.map(|(r, g, bl)| b.material(paint(Rgb::from_srgb8(r, g, bl), u32::from(r) * 7 + u32::from(g))));
    Shell {
        floor,
        ceiling,
        walls,
    }
}

/// A distinctive room starting at `x0`.
fn distinct_room(
    b: &mut SceneBuilder,
    name: &str,
    x0: f32,
    bases: [(u8, u8, u8); 4],
    doors: &[Opening],
) -> u16 {
    let shell = shell_of(b, bases);
    b.room(name, [x0, 0.0, 0.0], [D_LEN, WIDTH, HEIGHT], shell, doors)
}

/// Random posters at the given (side, centre along the wall) spots; sizes (≤ 0.8 m) and heights
/// vary.
fn posters(b: &mut SceneBuilder, rng: &mut ChaCha8Rng, room: u16, spots: &[(Side, f32)]) {
    use rand::Rng;
    for &(side, along) in spots {
        let (w, h) = (rng.random_range(0.45..0.8), rng.random_range(0.45..0.8));
        let z = rng.random_range(1.2..1.8);
        let t = random_poster(rng, w, h);
        b.poster(room, side, along, z, w, h, t);
    }
}
