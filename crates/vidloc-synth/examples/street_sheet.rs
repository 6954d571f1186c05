//! A contact sheet of the street: for each of the first five traversals (one per weather), six
//! views spread over the lap, demosaiced back from the Bayer mosaic the dataset stores.
//! `cargo run --release -p vidloc-synth --example street_sheet -- <out.png>`

use vidloc_data::image::bayer::{BayerPattern, demosaic_bilinear};
use vidloc_data::sevenscenes::write_color_png;
use vidloc_synth::street::{mosaic, plan_traversals, scene};
use vidloc_synth::{Camera, Renderer, SynthOptions};

fn main() {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "street_sheet.png".into());
    let (w, h) = (160u32, 120u32);
    let opts = SynthOptions {
        sequences: 5,
        frames: 340,
        frame_rate_hz: 10.0,
        width: w,
        height: h,
        ..SynthOptions::default()
    };
    let scene = scene::build();
    let renderer = Renderer::new(&scene, Camera::seven_scenes(w, h).expect("camera"));
    let plans = plan_traversals(&opts);
    let cols = 6usize;
    let (sw, sh) = (w as usize * cols, h as usize * plans.len());
    let mut sheet = vec![0u8; 3 * sw * sh];
    for (r, plan) in plans.iter().enumerate() {
        for c in 0..cols {
            let t = plan.stamps_us()[c * (plan.stamps_us().len() - 1) / (cols - 1)];
            let (rgb, _) = renderer.render_image(&plan.camera_at(t), &plan.appearance, 7);
            let raw = mosaic(&rgb, w, h, BayerPattern::Gbrg);
            let img = demosaic_bilinear(&raw, w, h, BayerPattern::Gbrg);
            for y in 0..h as usize {
                let dst = 3 * ((r * h as usize + y) * sw + c * w as usize);
                let src = 3 * y * w as usize;
                sheet[dst..dst + 3 * w as usize].copy_from_slice(&img.data[src..src + 3 * w as usize]);
            }
        }
    }
    write_color_png(std::path::Path::new(&out), sw as u32, sh as u32, &sheet).expect("write");
    println!("wrote {out}");
}
