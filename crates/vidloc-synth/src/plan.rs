//! Planning a run before rendering anything: each sequence's appearance, start room, trajectory
//! and the aliased frames along it. Planning is sequential and cheap; rendering then happens in
//! parallel from the finished plan.

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use vidloc_data::Split;
use vidloc_geometry::CamToWorld;

use crate::aliasing::{longest_run, twin_view};
use crate::lighting::Appearance;
use crate::presets::SceneSpec;
use crate::render::Renderer;
use crate::seeds::{Stream, derive};
use crate::trajectory::generate;
use crate::{SynthError, SynthOptions};

/// Trajectories drawn per sequence before giving up on the aliasing bound.
const MAX_TRAJECTORY_DRAWS: usize = 200;

/// One sequence, ready to render.
#[derive(Debug, Clone, Serialize)]
pub struct SequencePlan {
    /// 1-based sequence number (`seq-NN`, `sequenceN`).
    pub number: u32,
    pub split: Split,
    pub appearance: Appearance,
    /// Name of the room the walk starts in.
    pub start_room: String,
    /// Trajectories drawn until one met the scene's aliasing bound.
    pub trajectory_draws: usize,
    /// Longest stretch of consecutive aliased frames.
    pub longest_aliased_run: usize,
    #[serde(skip)]
    pub poses: Vec<CamToWorld>,
    /// Per frame: whether the view is identical to one in a twin room.
    #[serde(skip)]
    pub aliased: Vec<bool>,
}

impl SequencePlan {
    /// Number of aliased frames.
    pub fn aliased_frames(&self) -> usize {
        self.aliased.iter().filter(|&&a| a).count()
    }
}

/// The start room of the `nth` sequence of a split: rooms with a twin first (so that every split
/// with two sequences or more walks in both twins), then the others, each group in a seeded
/// order, cycling.
fn start_rooms(spec: &SceneSpec, seed: u64, nth: usize) -> usize {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let rooms = &spec.scene.rooms;
    let mut twins: Vec<usize> = (0..rooms.len()).filter(|&r| rooms[r].twin.is_some()).collect();
    let mut others: Vec<usize> = (0..rooms.len()).filter(|&r| rooms[r].twin.is_none()).collect();
    twins.shuffle(&mut rng);
    others.shuffle(&mut rng);
    twins.extend(others);
    twins[nth % twins.len()]
}

/// Plans every sequence of a run.
pub fn plan_sequences(
    spec: &SceneSpec,
    opts: &SynthOptions,
    renderer: &Renderer,
) -> Result<Vec<SequencePlan>, SynthError> {
    let rooms = spec.scene.rooms.len();
    // Start rooms cycle through a seeded permutation of the rooms, so sequences spread out.
    let mut starts: Vec<usize> = (0..rooms).collect();
    starts.shuffle(&mut ChaCha8Rng::seed_from_u64(derive(
        opts.seed,
        Stream::Starts,
        0,
        0,
    )));
    let fps = spec.trajectory.fps;
    let max_run = spec.max_aliased_run_s.map(|s| (s * fps).floor() as usize);
    let min_aliased = spec
        .min_aliased_s
        .map(|s| (s * fps).ceil() as usize)
        .filter(|&m| opts.frames >= 3 * m);
    let first_test = opts.sequences - opts.test_sequences();
    (0..opts.sequences)
        .map(|k| {
            let mut rng = ChaCha8Rng::seed_from_u64(derive(opts.seed, Stream::Sequence, k as u64, 0));
            let appearance = Appearance::random(&mut rng);
            let appearance = if opts.sensor_noise { appearance } else { appearance.noiseless() };
            let (split, nth) = if k >= first_test { (1, k - first_test) } else { (0, k) };
            let start = start_rooms(spec, derive(opts.seed, Stream::Starts, split, 0), nth);
            for draw in 1..=MAX_TRAJECTORY_DRAWS {
                let poses = generate(&spec.floorplan, &spec.trajectory, opts.frames, start, &mut rng)?;
                let aliased: Vec<bool> = poses.iter().map(|p| twin_view(renderer, p).is_some()).collect();
                let run = longest_run(&aliased);
                let count = aliased.iter().filter(|&&a| a).count();
                let starts_in_twin = spec.scene.rooms[start].twin.is_some();
                let enough = !starts_in_twin || min_aliased.is_none_or(|m| count >= m);
                if max_run.is_none_or(|m| run <= m) && enough {
                    return Ok(SequencePlan {
                        number: k as u32 + 1,
                        split: if k >= first_test { Split::Test } else { Split::Train },
                        appearance,
                        start_room: spec.scene.rooms[start].name.clone(),
                        trajectory_draws: draw,
                        longest_aliased_run: run,
                        poses,
                        aliased,
                    });
                }
            }
            Err(SynthError::Trajectory(format!(
                "sequence {}: none of {MAX_TRAJECTORY_DRAWS} trajectories keeps aliased stretches under {:.1} s \
                 (and, starting in a twin room, has at least {:.1} s of them)",
                k + 1,
                spec.max_aliased_run_s.unwrap_or(0.0),
                spec.min_aliased_s.unwrap_or(0.0)
            )))
        })
        .collect()
}
