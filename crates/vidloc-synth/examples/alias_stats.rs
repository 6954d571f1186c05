//! Aliasing statistics of the `aliased` preset's trajectories over several seeds:
//! `cargo run --release -p vidloc-synth --example alias_stats -- [frames] [sequences] [seeds]`.

use vidloc_synth::plan::plan_sequences;
use vidloc_synth::{Camera, Preset, Renderer, SynthOptions};

fn main() {
    let arg = |i: usize, d: usize| std::env::args().nth(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let (frames, sequences, seeds) = (arg(1, 300), arg(2, 4), arg(3, 8));
    let spec = Preset::Aliased.build();
    let r = Renderer::new(&spec.scene, Camera::seven_scenes(80, 60).expect("camera"));
    for seed in 0..seeds as u64 {
        let opts = SynthOptions {
            seed,
            sequences,
            frames,
            width: 80,
            height: 60,
            ..SynthOptions::default()
        };
        let plans = plan_sequences(&spec, &opts, &r).expect("plan");
        let mut per_room = vec![0usize; spec.scene.rooms.len()];
        for p in &plans {
            for (pose, &a) in p.poses.iter().zip(&p.aliased) {
                if a {
                    per_room[spec
                        .scene
                        .room_at(pose.position()[0], pose.position()[1])
                        .expect("room")] += 1;
                }
            }
        }
        let draws: Vec<usize> = plans.iter().map(|p| p.trajectory_draws).collect();
        let runs: Vec<usize> = plans.iter().map(|p| p.longest_aliased_run).collect();
        println!("seed {seed}: aliased per room {per_room:?}, draws {draws:?}, longest runs {runs:?}");
    }
}
