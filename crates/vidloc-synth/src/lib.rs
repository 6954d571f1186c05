//! Synthetic indoor scenes for training and testing camera relocalization, written in the
//! Microsoft 7-Scenes layout so one reader serves real and synthetic data, and an outdoor
//! driving route ([`street`]) written in the Oxford RobotCar layout.
//!
//! Real datasets cannot be downloaded where vidloc is developed and tested, so this crate renders
//! stand-ins: ray-cast rooms of axis-aligned planes and boxes with procedural textures and
//! posters, Lambertian lighting, hand-held walking trajectories, several sequences per scene with
//! different lighting and sensor noise, and exact depth. The `aliased` preset contains two
//! identical rooms: single frames there are ambiguous, clips are not — the situation VidLoc's
//! temporal model addresses (the paper's *Stairs* scene).
//!
//! * [`render_scene`] writes a whole dataset (`seq-NN/frame-NNNNNN.{color,depth}.png`,
//!   `.pose.txt`, `TrainSplit.txt`, `TestSplit.txt`, `scene.json` with every parameter and the
//!   intrinsics), atomically.
//! * [`Preset::build`], [`Renderer`] and [`trajectory::generate`] are the pieces, for callers that
//!   render single views (tests, demos).
//!
//! World frame: metres, z up, floor at z = 0. Poses are camera-to-world with 7-Scenes camera axes
//! (x right, y down, z forward). Depth is the distance along the optical axis. Same seed, same
//! bytes: every random stream is seeded from `(seed, sequence, frame)`.
#![cfg_attr(not(test), deny(clippy::unwrap_used))]

pub mod aliasing;
pub mod camera;
mod choice;
pub mod color;
mod error;
pub mod floorplan;
pub mod lighting;
mod options;
mod output;
pub mod plan;
pub mod presets;
pub mod primitive;
pub mod render;
pub mod scene;
mod seeds;
pub mod street;
pub mod texture;
pub mod trajectory;

pub use camera::Camera;
pub use choice::SceneChoice;
pub use error::SynthError;
pub use lighting::Appearance;
pub use options::{SynthOptions, SynthReport};
pub use output::render_scene;
pub use presets::{Preset, SceneSpec};
pub use render::Renderer;
pub use street::render_street;
