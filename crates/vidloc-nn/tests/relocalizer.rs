//! The frame-at-a-time `Relocalizer`: lag semantics (frame t never reads frames after t + L),
//! agreement with the offline sequence predictor, uncertainty outputs and input checks. The
//! networks are freshly initialised (seeded): the semantics do not depend on training.

use std::path::Path;
use std::sync::Arc;

use burn::prelude::Device;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vidloc_data::image::RgbImage;
use vidloc_data::{Frame, PoseStats, Sequence, Split};
use vidloc_geometry::CamToWorld;
use vidloc_nn::config::{ModelKind, TrainConfig};
use vidloc_nn::inference::{Estimate, InputFrame, Relocalizer, StreamOptions, TrainedModel, Uncertainty};
use vidloc_nn::model::{Network, PoseNormalizer};

const W: u32 = 40;
const H: u32 = 30;

/// burn's device generator (`Device::seed`, used for initialisation and MC-dropout masks) is
/// process-wide, and the test harness runs tests on parallel threads: each test holds this lock
/// so that no other test draws from the generator between its seeding and its passes.
static DEVICE_RNG: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn device_rng() -> std::sync::MutexGuard<'static, ()> {
    DEVICE_RNG.lock().unwrap_or_else(|e| e.into_inner())
}

fn model(kind: ModelKind, window: usize, skip: usize) -> Arc<TrainedModel> {
    let mut config = TrainConfig::default();
    config.model.kind = kind;
    config.model.hidden_size = 16;
    config.model.dropout = 0.3;
    config.data.resize = 24;
    config.data.crop = [32, 24];
    config.clip.length = window;
    config.clip.skip = skip;
    let device = Device::flex();
    device.seed(3);
    let network = Network::new(&config.model, config.data.input.channels(), &device);
    let stats = PoseStats {
        mean: [1.0, -2.0, 0.5],
        std: [2.0, 1.0, 0.5],
    };
    Arc::new(TrainedModel::from_parts(
        network,
        PoseNormalizer { stats },
        config,
        1000.0,
        &device,
    ))
}

fn random_frame(rng: &mut ChaCha8Rng, i: usize) -> InputFrame {
    let data = (0..W * H * 3).map(|_| rng.random::<u8>()).collect();
    InputFrame {
        rgb: Some(RgbImage {
            width: W,
            height: H,
            data,
        }),
        depth: None,
        timestamp: i as f64 * 0.1,
    }
}

fn frames(seed: u64, n: usize) -> Vec<InputFrame> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|i| random_frame(&mut rng, i)).collect()
}

/// Every estimate of a stream, in emission order, with the number of frames pushed when each
/// came out (`usize::MAX` for those from `finish`).
fn stream(
    model: &Arc<TrainedModel>,
    options: StreamOptions,
    frames: &[InputFrame],
) -> Vec<(usize, Estimate)> {
    let mut r = Relocalizer::streaming(model.clone(), options).unwrap();
    let mut out = Vec::new();
    for (i, f) in frames.iter().enumerate() {
        if let Some(e) = r.push(f).unwrap() {
            out.push((i + 1, e));
        }
    }
    out.extend(r.finish().unwrap().into_iter().map(|e| (usize::MAX, e)));
    out
}

fn bits(p: &CamToWorld) -> Vec<u64> {
    let (t, q) = (p.position(), p.orientation().to_wxyz());
    t.iter().chain(q.iter()).map(|v| v.to_bits()).collect()
}

#[test]
fn frames_after_t_plus_lag_never_change_the_estimate_of_t() {
    let _rng = device_rng();
    for (lag, window, skip) in [(0, 6, 1), (3, 6, 1), (5, 4, 2), (2, 3, 3)] {
        let m = model(ModelKind::VidLoc, window, skip);
        let options = StreamOptions {
            lag,
            ..StreamOptions::default()
        };
        let base = frames(1, 20);
        let reference = stream(&m, options, &base);
        assert_eq!(reference.len(), 20, "one estimate per frame");
        for (k, (pushed, e)) in reference.iter().enumerate() {
            assert_eq!(e.frame, k, "estimates come in frame order");
            if *pushed != usize::MAX {
                assert_eq!(
                    *pushed,
                    k + lag + 1,
                    "frame {k} comes out after frame {}",
                    k + lag
                );
            }
        }
        // Replace every frame from `change` on.
        for change in [4, 11] {
            let mut altered = base.clone();
            let mut rng = ChaCha8Rng::seed_from_u64(99 + change as u64);
            for (i, f) in altered.iter_mut().enumerate().skip(change) {
                *f = random_frame(&mut rng, i);
            }
            let other = stream(&m, options, &altered);
            for ((_, a), (_, b)) in reference.iter().zip(&other) {
                if a.frame + lag < change {
                    assert_eq!(
                        bits(&a.pose),
                        bits(&b.pose),
                        "L={lag} T={window} skip={skip}: frame {} changed when frames from {change} on did",
                        a.frame
                    );
                }
            }
            // The first frame allowed to see the change does see it (the test can fail).
            let first = change.saturating_sub(lag);
            let same_spacing = (change - first) % skip == 0;
            if same_spacing {
                assert_ne!(
                    bits(&reference[first].1.pose),
                    bits(&other[first].1.pose),
                    "L={lag}: frame {first} should see frame {change}"
                );
            }
        }
    }
}

#[test]
fn lag_zero_gives_the_estimate_of_the_newest_frame_from_its_past() {
    let _rng = device_rng();
    // With L = 0 and T = 4, frame t's estimate is the last step of the window t-3..=t: it
    // equals the estimate of a fresh stream started at frame t-3.
    let m = model(ModelKind::VidLoc, 4, 1);
    let base = frames(2, 10);
    let all = stream(&m, StreamOptions::default(), &base);
    let tail = stream(&m, StreamOptions::default(), &base[5..]);
    assert_eq!(bits(&all[8].1.pose), bits(&tail[3].1.pose));
}

fn write_sequence(dir: &Path, frames: &[InputFrame]) -> Sequence {
    let frames = frames
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let rgb = f.rgb.as_ref().unwrap();
            let path = dir.join(format!("frame-{i:06}.color.png"));
            image::RgbImage::from_raw(rgb.width, rgb.height, rgb.data.clone())
                .unwrap()
                .save(&path)
                .unwrap();
            Frame {
                color: path,
                depth: None,
                pose: CamToWorld(vidloc_geometry::Pose::IDENTITY),
                index: i,
                timestamp: f.timestamp,
                sequence: "seq".into(),
                split: Split::Test,
            }
        })
        .collect();
    Sequence {
        lens: None,
        name: "seq".into(),
        split: Split::Test,
        frames,
    }
}

fn close(a: &CamToWorld, b: &CamToWorld) -> bool {
    let (ta, tb) = (a.position(), b.position());
    let d = (0..3).map(|k| (ta[k] - tb[k]).abs()).fold(0.0, f64::max);
    d < 1e-5 && vidloc_geometry::rotation_error_deg(a.orientation(), b.orientation()) < 1e-3
}

#[test]
fn offline_mode_and_posenet_agree_with_the_sequence_predictor() {
    let _rng = device_rng();
    let dir = tempfile::tempdir().unwrap();
    let input = frames(3, 17);
    let seq = write_sequence(dir.path(), &input);
    for (kind, skip) in [
        (ModelKind::VidLoc, 1),
        (ModelKind::VidLoc, 2),
        (ModelKind::PoseNet, 1),
    ] {
        let m = model(kind, 5, skip);
        let expected = m.predict_sequence(&seq).unwrap();
        let mut r = Relocalizer::offline(m.clone(), StreamOptions::default()).unwrap();
        let mut got: Vec<Estimate> = Vec::new();
        for f in &input {
            got.extend(r.push(f).unwrap());
        }
        got.extend(r.finish().unwrap());
        assert_eq!(got.len(), expected.len());
        for (e, p) in got.iter().zip(&expected) {
            assert!(
                close(&e.pose, p),
                "{kind:?} skip {skip} frame {}: {:?} vs {p:?}",
                e.frame,
                e.pose
            );
        }
        if kind == ModelKind::PoseNet {
            // PoseNet streams exactly as it runs offline.
            let streamed = stream(
                &m,
                StreamOptions {
                    lag: 7,
                    ..Default::default()
                },
                &input,
            );
            for ((_, s), o) in streamed.iter().zip(&got) {
                assert_eq!(bits(&s.pose), bits(&o.pose));
            }
        }
    }
}

#[test]
fn uncertainty_is_the_mixture_or_the_dropout_samples() {
    let _rng = device_rng();
    let input = frames(4, 6);
    let mdn = model(ModelKind::VidLocMdn, 4, 1);
    for (_, e) in stream(&mdn, StreamOptions::default(), &input) {
        let Uncertainty::Mixture(m) = &e.uncertainty else {
            panic!("mixture run gives a mixture")
        };
        assert_eq!(m.components.len(), 3);
        let total: f64 = m.components.iter().map(|c| c.weight).sum();
        assert!((total - 1.0).abs() < 1e-5);
        let heaviest = m
            .components
            .iter()
            .max_by(|a, b| a.weight.total_cmp(&b.weight))
            .unwrap();
        assert_eq!(heaviest.mean, e.pose, "the pose is the heaviest component's mean");
    }
    for kind in [ModelKind::PoseNet, ModelKind::VidLoc] {
        let m = model(kind, 4, 1);
        let options = StreamOptions {
            mc_samples: 5,
            seed: 11,
            ..StreamOptions::default()
        };
        let a = stream(&m, options, &input);
        let b = stream(&m, options, &input);
        for ((_, x), (_, y)) in a.iter().zip(&b) {
            let Uncertainty::Samples(s) = &x.uncertainty else {
                panic!("MC dropout gives samples")
            };
            assert_eq!(s.len(), 5);
            assert!(
                s.windows(2).any(|p| p[0] != p[1]),
                "{kind:?}: dropout varies the samples"
            );
            assert_eq!(x, y, "{kind:?}: seeded passes repeat");
        }
        let plain = stream(&m, StreamOptions::default(), &input);
        assert!(matches!(plain[0].1.uncertainty, Uncertainty::None));
    }
}

#[test]
fn bad_streams_are_errors_naming_the_problem() {
    let _rng = device_rng();
    let m = model(ModelKind::VidLoc, 4, 2);
    let too_long = Relocalizer::streaming(
        m.clone(),
        StreamOptions {
            lag: 8,
            ..Default::default()
        },
    );
    let e = too_long.unwrap_err().to_string();
    assert!(e.contains("lag 8"), "{e}");
    let mut r = Relocalizer::streaming(m.clone(), StreamOptions::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    r.push(&random_frame(&mut rng, 0)).unwrap();
    let small = InputFrame {
        rgb: Some(RgbImage {
            width: 20,
            height: 10,
            data: vec![0; 600],
        }),
        depth: None,
        timestamp: 0.1,
    };
    let e = r.push(&small).unwrap_err().to_string();
    assert!(e.contains("frame 1 is 20x10") && e.contains("40x30"), "{e}");
    let no_image = InputFrame {
        rgb: None,
        depth: None,
        timestamp: 0.2,
    };
    let e = r.push(&no_image).unwrap_err().to_string();
    assert!(e.contains("no colour image"), "{e}");
    // A new stream may start at another size, of any aspect ratio: a frame whose shorter side
    // at data.resize would not hold the crop is stored larger, to cover it (10x40: shorter side
    // 10 → 24 would be 24x96, narrower than the 32-pixel crop, so it is stored at 32x128).
    let mut r = Relocalizer::streaming(m.clone(), StreamOptions::default()).unwrap();
    assert!(
        r.push(&small).unwrap().is_some(),
        "20x10 frames are stored at 48x24, crop fits"
    );
    let mut r = Relocalizer::streaming(m, StreamOptions::default()).unwrap();
    let narrow = InputFrame {
        rgb: Some(RgbImage {
            width: 10,
            height: 40,
            data: vec![0; 1200],
        }),
        depth: None,
        timestamp: 0.0,
    };
    assert!(
        r.push(&narrow).unwrap().is_some(),
        "a narrow frame is stored to cover the crop"
    );
}

#[test]
fn streaming_estimates_are_the_head_pass_over_their_window() {
    let _rng = device_rng();
    // The stream computes its estimates incrementally (cached input projections, only the
    // recurrence steps the emitted step depends on); the reference runs the whole network over
    // the window's frames as `vidloc eval` does on a sequence of exactly one window.
    let dir = tempfile::tempdir().unwrap();
    let input = frames(6, 12);
    for (kind, lag) in [
        (ModelKind::VidLoc, 0),
        (ModelKind::VidLoc, 2),
        (ModelKind::VidLocMdn, 1),
    ] {
        let m = model(kind, 4, 1);
        let options = StreamOptions {
            lag,
            ..StreamOptions::default()
        };
        let streamed = stream(&m, options, &input);
        for newest in [1usize, 3, 7, 11] {
            let oldest = newest.saturating_sub(3);
            let due = newest.saturating_sub(lag).max(oldest);
            if due + lag != newest {
                continue;
            }
            // A directory per window: the model caches features by image path.
            let window_dir = dir.path().join(format!("{kind:?}-{lag}-{newest}"));
            std::fs::create_dir_all(&window_dir).unwrap();
            let seq = write_sequence(&window_dir, &input[oldest..=newest]);
            let expected = m.predict_sequence(&seq).unwrap()[due - oldest];
            let got = &streamed[due].1.pose;
            assert!(
                close(got, &expected),
                "{kind:?} L={lag} frame {due}: {got:?} vs {expected:?}"
            );
        }
    }
}
