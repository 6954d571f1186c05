//! The lighting of one traversal: time of day and weather as sun strength, colour cast,
//! exposure and fog. Traversals cycle through five conditions, each drawn with some jitter.

use rand::Rng;
use serde::Serialize;

use crate::color::Rgb;
use crate::lighting::Appearance;

/// The conditions traversals cycle through, in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Weather {
    /// Clear midday sun.
    Noon,
    /// Flat grey light, blue cast, a longer exposure.
    Overcast,
    /// Low warm sun, orange cast.
    Evening,
    /// Grey fog swallowing distant façades.
    Fog,
    /// Little light, a long and noisy exposure.
    Dusk,
}

impl Weather {
    const CYCLE: [Weather; 5] = [
        Weather::Noon,
        Weather::Overcast,
        Weather::Evening,
        Weather::Fog,
        Weather::Dusk,
    ];

    /// The weather of traversal `k` (0-based).
    pub fn of_traversal(k: usize) -> Weather {
        Weather::CYCLE[k % Weather::CYCLE.len()]
    }

    /// Local hour the traversal starts at (for its timestamps and directory name).
    pub fn hour(self) -> u32 {
        match self {
            Weather::Noon => 12,
            Weather::Overcast => 10,
            Weather::Evening => 18,
            Weather::Fog => 8,
            Weather::Dusk => 20,
        }
    }

    /// The appearance, jittered by `rng` (±8 % on each factor); `noise` adds sensor noise.
    pub fn appearance(self, rng: &mut impl Rng, noise: bool) -> Appearance {
        let mut j = |v: f32| v * rng.random_range(0.92..1.08f32);
        let (light, tint, ambient, exposure, sigma, fog) = match self {
            Weather::Noon => (1.0, [1.0, 1.0, 1.0], 1.0, 1.0, 1.5, 0.0),
            Weather::Overcast => (0.25, [0.9, 0.95, 1.1], 1.6, 1.25, 2.0, 0.0),
            Weather::Evening => (0.8, [1.2, 0.9, 0.65], 0.75, 0.9, 2.0, 0.0),
            Weather::Fog => (0.2, [0.95, 0.97, 1.0], 1.5, 1.1, 2.0, 0.035),
            Weather::Dusk => (0.15, [1.0, 0.85, 0.95], 0.55, 1.3, 4.0, 0.0),
        };
        Appearance {
            light_scale: j(light),
            light_tint: Rgb([j(tint[0]), j(tint[1]), j(tint[2])]),
            ambient_scale: j(ambient),
            exposure: j(exposure),
            noise_sigma: if noise { j(sigma) } else { 0.0 },
            fog_density: j(fog),
            fog_color: Rgb([0.55, 0.56, 0.58]),
        }
    }
}
