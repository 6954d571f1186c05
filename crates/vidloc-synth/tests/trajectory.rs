//! Trajectories look hand-held: walking speeds of 0.1–0.5 m/s, turning rates of tens of degrees
//! per second, and the camera always inside the rooms, at least 0.3 m from walls and objects.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use vidloc_geometry::{rotation_error_deg, translation_error};
use vidloc_synth::Preset;
use vidloc_synth::trajectory::generate;

#[test]
fn speeds_turn_rates_and_clearance_are_those_of_a_walking_person() {
    for preset in Preset::ALL {
        let spec = preset.build();
        let fps = spec.trajectory.fps;
        for seed in 0..4u64 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let start = seed as usize % spec.scene.rooms.len();
            let poses = generate(&spec.floorplan, &spec.trajectory, 600, start, &mut rng).unwrap();
            assert_eq!(poses.len(), 600);
            let (mut speeds, mut rates) = (Vec::new(), Vec::new());
            for w in poses.windows(2) {
                let p = w[1].position();
                speeds.push(translation_error(w[0].position(), p) * fps);
                rates.push(rotation_error_deg(w[0].orientation(), w[1].orientation()) * fps);
                // Hand tremor moves the camera by millimetres around the checked path.
                let clearance = spec.floorplan.clearance([p[0], p[1]]);
                assert!(
                    clearance >= 0.295,
                    "{preset} seed {seed}: {clearance:.3} m from a wall at {p:?}"
                );
                assert!(
                    spec.scene.room_at(p[0], p[1]).is_some(),
                    "outside every room at {p:?}"
                );
                assert!((1.2..=1.75).contains(&p[2]), "camera height {}", p[2]);
            }
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            let max = |v: &[f64]| v.iter().cloned().fold(0.0, f64::max);
            let (v, r) = (mean(&speeds), mean(&rates));
            println!(
                "{preset} seed {seed}: speed mean {v:.2} max {:.2} m/s, turn mean {r:.1} max {:.1} deg/s",
                max(&speeds),
                max(&rates)
            );
            assert!((0.1..=0.5).contains(&v), "mean speed {v}");
            assert!(max(&speeds) < 0.65, "max speed {}", max(&speeds));
            assert!((10.0..=60.0).contains(&r), "mean turn rate {r}");
            assert!(max(&rates) < 150.0, "max turn rate {}", max(&rates));
        }
    }
}

#[test]
fn the_same_generator_state_gives_the_same_trajectory() {
    let spec = Preset::Aliased.build();
    let run = |seed| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        generate(&spec.floorplan, &spec.trajectory, 200, 1, &mut rng).unwrap()
    };
    assert_eq!(run(3), run(3));
    assert_ne!(run(3), run(4));
}
