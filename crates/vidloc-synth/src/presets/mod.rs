//! The built-in scenes.
//!
//! A preset fixes the scene (geometry, textures, lights) independently of the run's seed, so that
//! results on, say, `aliased` are comparable across seeds; the seed drives trajectories,
//! per-sequence appearance and sensor noise. Poster designs come from a generator with a fixed
//! per-preset seed: varied, but the same every time.

mod aliased;
mod builder;
mod room;

use std::fmt;
use std::str::FromStr;

use rand::Rng;
use serde::Serialize;

use crate::color::Rgb;
use crate::floorplan::Floorplan;
use crate::scene::Scene;
use crate::texture::{PosterPattern, Texture};
use crate::trajectory::TrajectoryParams;

pub use builder::{Opening, SceneBuilder, Shell, Side};

/// A built-in scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// One distinctive room: posters and furniture on every wall make every view unique.
    Room,
    /// A chain of five rooms in which two are identical copies: single frames there are ambiguous
    /// between places 8.5 m apart; the distinctive rooms between them resolve it over time.
    Aliased,
}

impl Preset {
    /// Every preset.
    pub const ALL: [Preset; 2] = [Preset::Room, Preset::Aliased];

    /// The preset's name as written on the command line and in `scene.json`.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Room => "room",
            Preset::Aliased => "aliased",
        }
    }

    /// Builds the scene, its floorplan and its trajectory settings.
    pub fn build(self) -> SceneSpec {
        match self {
            Preset::Room => room::build(),
            Preset::Aliased => aliased::build(),
        }
    }
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Preset {
    type Err = vidloc_data::UnknownName;
    fn from_str(s: &str) -> Result<Preset, vidloc_data::UnknownName> {
        Preset::ALL.into_iter().find(|p| p.name() == s).ok_or_else(|| {
            let names: Vec<&str> = Preset::ALL.iter().map(|p| p.name()).collect();
            vidloc_data::UnknownName::among("scene preset", s, &names)
        })
    }
}

/// A scene ready to render: what it looks like, where one can walk, how one walks.
#[derive(Debug, Clone, Serialize)]
pub struct SceneSpec {
    pub preset: Preset,
    pub scene: Scene,
    pub floorplan: Floorplan,
    pub trajectory: TrajectoryParams,
    /// Longest stretch (seconds) a trajectory may spend seeing only one of two twin rooms; longer
    /// trajectories are re-drawn. `None` for scenes without twins.
    pub max_aliased_run_s: Option<f64>,
    /// Least time (seconds) a sequence that starts in a twin room must spend seeing only that
    /// room, so that the ambiguous places are really visited; enforced for sequences at least
    /// three times that long. `None` for scenes without twins.
    pub min_aliased_s: Option<f64>,
}

/// A random saturated colour (linear light) of moderate brightness.
fn vivid(rng: &mut impl Rng) -> Rgb {
    let hue = rng.random_range(0.0..6.0f32);
    let x = 1.0 - (hue % 2.0 - 1.0).abs();
    let (r, g, b) = match hue as u32 {
        0 => (1.0, x, 0.0),
        1 => (x, 1.0, 0.0),
        2 => (0.0, 1.0, x),
        3 => (0.0, x, 1.0),
        4 => (x, 0.0, 1.0),
        _ => (1.0, 0.0, x),
    };
    let v = rng.random_range(0.35..0.8f32);
    Rgb([0.04 + v * r, 0.04 + v * g, 0.04 + v * b])
}

/// A poster design `w × h` metres: random motif, ink and paper of clearly different brightness.
pub(crate) fn random_poster(rng: &mut impl Rng, w: f32, h: f32) -> Texture {
    let pattern = match rng.random_range(0..7) {
        0 => PosterPattern::Disc {
            cx: rng.random_range(0.3..0.7),
            cy: rng.random_range(0.3..0.7),
            radius: rng.random_range(0.15..0.3),
        },
        1 => PosterPattern::Rings {
            count: rng.random_range(2.0..5.0),
        },
        2 => PosterPattern::Diagonal {
            count: rng.random_range(3.0..7.0),
            angle_deg: rng.random_range(0.0..180.0),
        },
        3 => PosterPattern::Checker {
            n: rng.random_range(2..6) as f32,
        },
        4 => PosterPattern::Cross {
            arm: rng.random_range(0.15..0.35),
        },
        5 => PosterPattern::Triangle {
            size: rng.random_range(0.6..0.9),
        },
        _ => PosterPattern::Blobs {
            scale: rng.random_range(0.15..0.3),
            seed: rng.random(),
        },
    };
    let ink = vivid(rng);
    let light = rng.random_bool(0.5);
    let paper = if light {
        Rgb([0.75, 0.73, 0.68])
    } else {
        Rgb([0.03, 0.03, 0.04])
    };
    let border = if light {
        vivid(rng).scale(0.5)
    } else {
        Rgb([0.6, 0.6, 0.6])
    };
    Texture::Poster {
        width: w,
        height: h,
        border,
        paper,
        ink,
        pattern,
    }
}

/// Plain-ish wall paint: low-contrast noise around a base colour, so walls have texture.
fn paint(base: Rgb, seed: u32) -> Texture {
    Texture::Noise {
        a: base.scale(0.8),
        b: base.scale(1.15),
        scale: 0.35,
        octaves: 3,
        seed,
    }
}
