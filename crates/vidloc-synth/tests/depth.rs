//! Depth maps agree with the geometry they were rendered from: z-distance along the optical axis
//! (not ray length), in millimetres, and back-projecting with the recorded intrinsics lands on the
//! surface. Poses are designed by hand in the `room` preset (5 m × 4 m, floor at z = 0, the wall
//! x = 5 opposite the camera).

use vidloc_data::image::load_depth_m;
use vidloc_data::sevenscenes::write_depth_png_mm;
use vidloc_synth::camera::camera_pose;
use vidloc_synth::{Appearance, Camera, Preset, Renderer};

/// Renders the depth at `pose`, writes it as a 16-bit PNG and reads it back (metres).
fn depth_through_png(yaw: f64, pitch: f64, position: [f64; 3], w: u32, h: u32) -> Vec<f32> {
    let spec = Preset::Room.build();
    let cam = Camera::seven_scenes(w, h).unwrap();
    let r = Renderer::new(&spec.scene, cam);
    let (_, depth) = r.render_image(&camera_pose(position, yaw, pitch, 0.0), &Appearance::NEUTRAL, 0);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d.png");
    write_depth_png_mm(&path, w, h, &depth).unwrap();
    load_depth_m(&path).unwrap().data
}

#[test]
fn a_wall_straight_ahead_has_the_same_depth_at_every_pixel_that_sees_it() {
    // Camera 2.5 m from the wall x = 5, facing it squarely: every pixel on that wall is 2500 mm
    // deep, including the corners of the view, whose rays are ~10 % longer.
    let (w, h) = (160, 120);
    let depth = depth_through_png(0.0, 0.0, [2.5, 2.0, 1.3], w, h);
    let cam = Camera::seven_scenes(w, h).unwrap();
    let mut on_wall = 0;
    for v in 0..h as usize {
        for u in 0..w as usize {
            let d = depth[v * w as usize + u] as f64;
            // Back-project with the recorded intrinsics: camera (x right, y down, z forward).
            let x = (u as f64 - cam.cx) / cam.fx * d;
            let y = (v as f64 - cam.cy) / cam.fy * d;
            // World: forward = +x, right = −y, down = −z.
            let world = [2.5 + d, 2.0 - x, 1.3 - y];
            let on_wall_plane = (world[0] - 5.0).abs() < 0.0015;
            if on_wall_plane {
                on_wall += 1;
                assert!(
                    (0.0..=4.0).contains(&world[1]) && (0.0..=2.6).contains(&world[2]),
                    "{world:?}"
                );
            } else {
                // Whatever else is seen (the steps in the lower right) is in front of the wall.
                assert!(d > 0.0 && d < 2.5, "pixel ({u}, {v}) depth {d}");
            }
        }
    }
    assert!(on_wall > 15000, "only {on_wall} of 19200 pixels see the wall");
    // The centre pixel and a corner pixel, exactly.
    assert!((depth[60 * 160 + 80] - 2.5).abs() < 5e-4);
    assert!((depth[0] - 2.5).abs() < 5e-4, "top-left corner {}", depth[0]);
}

#[test]
fn looking_straight_down_sees_the_floor_at_camera_height() {
    let depth = depth_through_png(0.3, -std::f64::consts::FRAC_PI_2, [2.5, 2.0, 1.45], 64, 48);
    for (i, &d) in depth.iter().enumerate() {
        assert!((d - 1.45).abs() < 5e-4, "pixel {i}: {d}");
    }
}

#[test]
fn rays_that_leave_the_scene_are_written_as_no_reading() {
    // From outside the room looking away from it nothing is hit: 0 m, stored as 65535.
    let depth = depth_through_png(std::f64::consts::PI, 0.0, [-1.0, 2.0, 1.3], 32, 24);
    assert!(depth.iter().all(|&d| d == 0.0));
}
