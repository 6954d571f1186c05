//! The `aliased` preset's ambiguity is real for single frames and bounded in time.
//!
//! Threshold: images count as the same when their mean absolute difference is below 3 grey levels
//! (of 255), rendered without sensor noise. Distances: the twin rooms are 8.5 m apart.

use vidloc_geometry::translation_error;
use vidloc_synth::aliasing::{mean_abs_diff, twin_view};
use vidloc_synth::camera::camera_pose;
use vidloc_synth::plan::plan_sequences;
use vidloc_synth::{Appearance, Camera, Preset, Renderer, SynthOptions};

const SAME_IMAGE_MAD: f64 = 3.0;

#[test]
fn two_places_metres_apart_give_the_same_image() {
    let spec = Preset::Aliased.build();
    let r = Renderer::new(&spec.scene, Camera::seven_scenes(160, 120).unwrap());
    let app =
        Appearance::random(&mut <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(4)).noiseless();
    // In room A (x 4–8.5), looking at the poster wall y = 0, slightly turned and tilted.
    let a = camera_pose([5.3, 1.5, 1.45], -1.75, -0.1, 0.03);
    let twin = twin_view(&r, &a).expect("this view shows only room A");
    let (img_a, _) = r.render_image(&a, &app, 0);
    let (img_b, _) = r.render_image(&twin, &app, 0);
    let mad = mean_abs_diff(&img_a, &img_b);
    let apart = translation_error(a.position(), twin.position());
    println!("twin views: MAD {mad:.4} grey levels, {apart:.2} m apart");
    assert!(mad < SAME_IMAGE_MAD, "MAD {mad}");
    assert!(apart > 1.0, "{apart}");
    // The image has content (not a blank wall), so the match is not trivial…
    let mean = img_a.iter().map(|&v| v as f64).sum::<f64>() / img_a.len() as f64;
    let spread = img_a.iter().map(|&v| (v as f64 - mean).abs()).sum::<f64>() / img_a.len() as f64;
    assert!(spread > 10.0, "image too flat: mean deviation {spread}");
    // …and the same view from the distinctive room between the twins differs clearly.
    let d2 = camera_pose([5.3 + 3.5, 1.5, 1.45], -1.75, -0.1, 0.03);
    let (img_d2, _) = r.render_image(&d2, &app, 0);
    assert!(mean_abs_diff(&img_a, &img_d2) > 10.0 * SAME_IMAGE_MAD);
    // Looking along the corridor through a doorway is not aliased.
    assert!(twin_view(&r, &camera_pose([5.5, 1.6, 1.45], 0.0, 0.0, 0.0)).is_none());
}

#[test]
fn trajectories_visit_both_twins_and_never_stay_ambiguous_for_long() {
    let spec = Preset::Aliased.build();
    let (w, h) = (80, 60);
    let r = Renderer::new(&spec.scene, Camera::seven_scenes(w, h).unwrap());
    let opts = SynthOptions {
        seed: 5,
        sequences: 4,
        frames: 300,
        width: w,
        height: h,
        ..SynthOptions::default()
    };
    let plans = plan_sequences(&spec, &opts, &r).unwrap();
    let max_run = (spec.max_aliased_run_s.unwrap() * 30.0) as usize;
    let (mut aliased, mut total, mut in_room) = (0, 0, [0usize; 2]);
    let mut worst_mad: f64 = 0.0;
    for p in &plans {
        assert!(
            p.longest_aliased_run <= max_run,
            "seq {} run {}",
            p.number,
            p.longest_aliased_run
        );
        for (pose, &flag) in p.poses.iter().zip(&p.aliased) {
            total += 1;
            if !flag {
                continue;
            }
            aliased += 1;
            let room = spec
                .scene
                .room_at(pose.position()[0], pose.position()[1])
                .unwrap();
            in_room[usize::from(spec.scene.rooms[room].name != "A")] += 1;
            // Every flagged frame really has an identical twin image 8.5 m away.
            let twin = twin_view(&r, pose).unwrap();
            let app = p.appearance.noiseless();
            let mad = mean_abs_diff(
                &r.render_image(pose, &app, 0).0,
                &r.render_image(&twin, &app, 0).0,
            );
            worst_mad = worst_mad.max(mad);
            assert!(translation_error(pose.position(), twin.position()) > 1.0);
        }
    }
    println!(
        "{aliased} of {total} frames aliased (A: {}, A': {}), worst twin MAD {worst_mad:.4}",
        in_room[0], in_room[1]
    );
    assert!(worst_mad < SAME_IMAGE_MAD, "{worst_mad}");
    assert!(
        aliased * 20 > total,
        "fewer than 5 % of frames are ambiguous: {aliased}/{total}"
    );
    assert!(
        in_room[0] > 10 && in_room[1] > 10,
        "both twin rooms must be visited: {in_room:?}"
    );
}
