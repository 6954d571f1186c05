//! Every scene this crate renders, by name: the indoor presets (7-Scenes layout) and the street
//! route (RobotCar layout). One type, so that `vidloc synth --scene` and `vidloc demo --scenes`
//! accept the same names and render them the same way.

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use crate::{Preset, SynthError, SynthOptions, SynthReport, render_scene, render_street};

/// A renderable scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SceneChoice {
    /// An indoor preset, written in the 7-Scenes layout (colour, depth, poses).
    Indoor(Preset),
    /// The driving route, written in the Oxford RobotCar layout (Bayer images, INS, VO; no depth).
    Street,
}

impl SceneChoice {
    /// Every scene, indoor presets first.
    pub const ALL: [SceneChoice; 3] = [
        SceneChoice::Indoor(Preset::Room),
        SceneChoice::Indoor(Preset::Aliased),
        SceneChoice::Street,
    ];

    /// The name on the command line (and of the scene's directories).
    pub fn name(self) -> &'static str {
        match self {
            SceneChoice::Indoor(p) => p.name(),
            SceneChoice::Street => "street",
        }
    }

    /// Whether the rendered dataset has depth images (the SCoRe Forest needs them).
    pub fn has_depth(self) -> bool {
        matches!(self, SceneChoice::Indoor(_))
    }

    /// Renders the scene into `out`, calling `progress` once per frame.
    pub fn render(
        self,
        opts: &SynthOptions,
        out: &Path,
        progress: &(dyn Fn() + Sync),
    ) -> Result<SynthReport, SynthError> {
        match self {
            SceneChoice::Indoor(preset) => render_scene(preset, opts, out, progress),
            SceneChoice::Street => render_street(opts, out, progress),
        }
    }
}

impl fmt::Display for SceneChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SceneChoice {
    type Err = vidloc_data::UnknownName;
    fn from_str(s: &str) -> Result<SceneChoice, vidloc_data::UnknownName> {
        SceneChoice::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = SceneChoice::ALL.iter().map(|c| c.name()).collect();
                vidloc_data::UnknownName::among("scene", s, &names)
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_list_the_choices() {
        for c in SceneChoice::ALL {
            assert_eq!(c.name().parse::<SceneChoice>().unwrap(), c);
        }
        assert_eq!("street".parse::<SceneChoice>().unwrap(), SceneChoice::Street);
        let e = "forest".parse::<SceneChoice>().unwrap_err();
        assert!(e.to_string().contains("room, aliased, street"), "{e}");
    }
}
