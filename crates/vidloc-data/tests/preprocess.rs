//! Image preprocessing: sizes, crops, normalisation order and values, jitter.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use vidloc_data::image::{
    ColorJitter, CropMode, DepthImage, InputMode, JitterDraw, Normalization, RgbImage, StoreSpec,
    StoredFrame, View, cover_size, crop_origin, resize_depth_nearest, resize_shorter_side, to_chw,
};

#[test]
fn shorter_side_and_cover_sizes() {
    assert_eq!(resize_shorter_side(640, 480, 256), (341, 256));
    assert_eq!(resize_shorter_side(480, 640, 256), (256, 341));
    assert_eq!(resize_shorter_side(1920, 1080, 256), (455, 256));
    assert_eq!(cover_size(640, 480, 224, 224), (299, 224));
    assert_eq!(cover_size(640, 480, 320, 120), (320, 240));
    assert_eq!(StoreSpec::shorter_side(640, 480, 256, InputMode::Rgb).width, 341);
}

#[test]
fn centre_and_random_crops_stay_inside() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    assert_eq!(
        crop_origin(341, 256, 224, 224, CropMode::Centre, &mut rng),
        (58, 16)
    );
    for _ in 0..100 {
        let (x, y) = crop_origin(341, 256, 224, 224, CropMode::Random, &mut rng);
        assert!(x <= 117 && y <= 32);
    }
}

#[test]
fn chw_tensor_is_channel_major_and_normalised() {
    // 2×1 image: pixel 0 = (255, 0, 51), pixel 1 = (0, 255, 102); depth 1.5 m and invalid.
    let rgb = RgbImage {
        width: 2,
        height: 1,
        data: vec![255, 0, 51, 0, 255, 102],
    };
    let depth = DepthImage {
        width: 2,
        height: 1,
        data: vec![1.5, 0.0],
    };
    let norm = Normalization {
        mean: [0.5, 0.5, 0.0],
        std: [0.5, 0.25, 0.2],
        depth_mean: 1.0,
        depth_std: 0.5,
    };
    let t = to_chw(Some(&rgb), Some(&depth), InputMode::Rgbd, &norm, None);
    // r: (1−.5)/.5, (0−.5)/.5; g: (0−.5)/.25, (1−.5)/.25; b: .2/.2, .4/.2; d: (1.5−1)/.5, (0−1)/.5
    let expected = [1.0, -1.0, -2.0, 2.0, 1.0, 2.0, 1.0, -2.0];
    assert_eq!(t.len(), 8);
    for (a, e) in t.iter().zip(expected) {
        assert!((a - e).abs() < 1e-6, "{t:?}");
    }
    assert_eq!(
        to_chw(None, Some(&depth), InputMode::Depth, &norm, None),
        vec![1.0, -2.0]
    );
    // ImageNet: a mid-grey 128 pixel gives (128/255 − mean)/std per channel.
    let grey = RgbImage {
        width: 1,
        height: 1,
        data: vec![128; 3],
    };
    let t = to_chw(Some(&grey), None, InputMode::Rgb, &Normalization::IMAGENET, None);
    let m = Normalization::IMAGENET;
    for (c, v) in t.iter().enumerate() {
        assert!((v - (128.0 / 255.0 - m.mean[c]) / m.std[c]).abs() < 1e-6);
    }
}

#[test]
fn jitter_factors_act_as_defined_and_are_seeded() {
    let mut px = vec![0.8, 0.4, 0.2];
    JitterDraw {
        brightness: 0.5,
        contrast: 1.0,
        saturation: 1.0,
    }
    .apply(&mut px);
    assert!(
        px.iter().zip([0.4, 0.2, 0.1]).all(|(a, e)| (a - e).abs() < 1e-6),
        "{px:?}"
    );
    // Saturation 0 turns a pixel into its luma.
    let mut px = vec![1.0, 0.0, 0.0];
    JitterDraw {
        brightness: 1.0,
        contrast: 1.0,
        saturation: 0.0,
    }
    .apply(&mut px);
    assert!(px.iter().all(|&v| (v - 0.299).abs() < 1e-6));
    let j = ColorJitter::default();
    let a = j.sample(&mut ChaCha8Rng::seed_from_u64(7));
    let b = j.sample(&mut ChaCha8Rng::seed_from_u64(7));
    assert_eq!(a, b);
    assert!((0.8..=1.2).contains(&a.brightness) && (0.8..=1.2).contains(&a.saturation));
}

#[test]
fn depth_resize_never_blends_invalid_pixels() {
    let d = DepthImage {
        width: 2,
        height: 2,
        data: vec![0.0, 2.0, 3.0, 4.0],
    };
    let r = resize_depth_nearest(&d, 4, 4);
    assert!(r.data.iter().all(|v| [0.0, 2.0, 3.0, 4.0].contains(v)));
    assert_eq!(&r.data[..4], &[0.0, 0.0, 2.0, 2.0]);
}

#[test]
fn view_crops_colour_and_depth_together() {
    let w = 4;
    let rgb = RgbImage {
        width: w,
        height: 2,
        data: (0..w * 2).flat_map(|p| [p as u8; 3]).collect(),
    };
    let depth = DepthImage {
        width: w,
        height: 2,
        data: (0..w * 2).map(|p| p as f32).collect(),
    };
    let stored = StoredFrame {
        rgb: Some(rgb),
        depth: Some(depth),
    };
    let norm = Normalization {
        mean: [0.0; 3],
        std: [1.0 / 255.0; 3],
        depth_mean: 0.0,
        depth_std: 1.0,
    };
    let view = View {
        width: 2,
        height: 1,
        crop: CropMode::Random,
        jitter: None,
        norm,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..20 {
        let t = view.tensor(&stored, InputMode::Rgbd, &mut rng);
        assert_eq!(t.len(), 4 * 2);
        // The red plane (value = pixel number) and the depth plane pick the same pixels.
        assert!((t[0] - t[6]).abs() < 1e-3 && (t[1] - t[7]).abs() < 1e-3, "{t:?}");
    }
}

#[test]
fn rgb_resize_matches_the_image_crate_triangle_filter() {
    use ::image::imageops::{FilterType, resize};
    use vidloc_data::image::resize_rgb;
    // A real 7-Scenes frame and a synthetic high-frequency pattern, shrunk and enlarged.
    let photo = vidloc_data::image::load_rgb(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/fixtures/7scenes-stairs-sample/seq-01/frame-000000.color.jpg"
    )))
    .unwrap();
    let checker = RgbImage {
        width: 37,
        height: 23,
        data: (0..37 * 23)
            .flat_map(|p| {
                if (p % 37 + p / 37) % 2 == 0 {
                    [250, 10, 128]
                } else {
                    [5, 240, 30]
                }
            })
            .collect(),
    };
    for (img, sizes) in [
        (&photo, vec![(341, 256), (160, 120), (700, 500)]),
        (&checker, vec![(10, 7), (80, 50), (37, 11)]),
    ] {
        let reference: ::image::RgbImage =
            ::image::ImageBuffer::from_raw(img.width, img.height, img.data.clone()).unwrap();
        for (w, h) in sizes {
            let ours = resize_rgb(img, w, h);
            let theirs = resize(&reference, w, h, FilterType::Triangle).into_raw();
            let max = ours
                .data
                .iter()
                .zip(&theirs)
                .map(|(a, b)| a.abs_diff(*b))
                .max()
                .unwrap();
            assert!(
                max <= 1,
                "{}x{} -> {w}x{h}: max difference {max}",
                img.width,
                img.height
            );
        }
    }
}
