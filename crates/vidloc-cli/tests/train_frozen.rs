//! `model.freeze_backbone`: VidLoc's head trains on cached features of a PoseNet run's backbone.
//! The loss goes down, the saved backbone is bit-identical to the PoseNet run's (weights and
//! batch-norm statistics), the run predicts like any VidLoc run, and the option without a
//! source is a one-line error. With `model.weights` PoseNet and VidLoc heads train on frozen
//! pretrained features, cached on disk: a second config reuses them, other weights recompute.

mod common;

use common::{error_line, s, text, tiny_room, vidloc};
use std::path::{Path, PathBuf};

use burn::module::{Module, ModuleVisitor, Param};
use burn::prelude::*;
use vidloc_nn::backbone::Backbone;
use vidloc_nn::inference::TrainedModel;
use vidloc_nn::model::Network;

fn config(dir: &Path, data: &Path, kind: &str, epochs: usize, extra: &str) -> PathBuf {
    let path = dir.join(format!("{kind}.toml"));
    let text = format!(
        "seed = 4\n[model]\nkind = \"{kind}\"\nhidden_size = 32\ndropout = 0.1\n{extra}\n\
         [data]\npath = \"{}\"\nresize = 30\ncrop = [36, 27]\n\
         [clip]\nlength = 12\nstride = 2\nskip = 2\n\
         [train]\nbatch_size = 8\nlearning_rate = 3e-3\nepochs = {epochs}\nfeature_views = 2\n",
        s(data)
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn train(cfg: &Path, run: &Path) {
    let out = vidloc(&["train", "--config", s(cfg), "--out", s(run), "--quiet"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
}

fn train_losses(run: &Path) -> Vec<f64> {
    std::fs::read_to_string(run.join("metrics.jsonl"))
        .unwrap()
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["train_loss"]
                .as_f64()
                .unwrap()
        })
        .collect()
}

/// Every float parameter's values, in visiting order.
#[derive(Default)]
struct Values(Vec<Vec<f32>>);

impl ModuleVisitor for Values {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        self.0.push(param.val().try_into_vec_as::<f32>().unwrap());
    }
}

fn backbone(run: &Path) -> Backbone {
    let model = TrainedModel::load(run, &Device::flex()).unwrap();
    match model.network().clone() {
        Network::PoseNet(net) => net.backbone,
        Network::VidLoc(net) => net.backbone,
    }
}

#[test]
fn frozen_backbone_vidloc_trains_its_head_only() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tiny_room(tmp.path(), 3);
    let posenet = tmp.path().join("posenet-run");
    train(&config(tmp.path(), &data, "posenet", 1, ""), &posenet);

    let frozen = format!("init_backbone_from = \"{}\"\nfreeze_backbone = true", s(&posenet));
    let run = tmp.path().join("vidloc-run");
    train(&config(tmp.path(), &data, "vidloc", 6, &frozen), &run);
    let log = std::fs::read_to_string(run.join("train.log")).unwrap();
    assert!(log.contains("backbone frozen: 2 views"), "{log}");
    let losses = train_losses(&run);
    assert_eq!(losses.len(), 6);
    assert!(losses[5] < 0.8 * losses[0], "loss {losses:?}");

    let (before, after) = (backbone(&posenet), backbone(&run));
    let (mut a, mut b) = (Values::default(), Values::default());
    before.visit(&mut a);
    after.visit(&mut b);
    assert!(!a.0.is_empty());
    assert!(a.0 == b.0, "backbone parameters changed");
    // Batch-norm running statistics are no parameters: compare the features of one input.
    let input = Tensor::<4>::random(
        [2, 3, 27, 36],
        burn::tensor::Distribution::Default,
        &Device::flex(),
    );
    let fa = before.forward(input.clone()).try_into_vec_as::<f32>().unwrap();
    let fb = after.forward(input).try_into_vec_as::<f32>().unwrap();
    assert!(fa == fb, "backbone features changed");

    // The run is a complete VidLoc model for prediction.
    let model = TrainedModel::load(&run, &Device::flex()).unwrap();
    let dataset = vidloc_data::Dataset::open(&data).unwrap();
    let seq = dataset.sequences(vidloc_data::Split::Test).next().unwrap();
    for window in [1, 7, 500] {
        let poses = model.predict_sequence_with_window(seq, window).unwrap();
        assert_eq!(poses.len(), seq.frames.len());
        assert!(poses.iter().all(|p| p.position().iter().all(|v| v.is_finite())));
    }
}

#[test]
fn a_head_trains_on_several_clip_lengths_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tiny_room(tmp.path(), 3);
    let posenet = tmp.path().join("posenet-run");
    train(&config(tmp.path(), &data, "posenet", 1, ""), &posenet);
    let frozen = format!("init_backbone_from = \"{}\"\nfreeze_backbone = true", s(&posenet));
    let cfg = config(tmp.path(), &data, "vidloc", 4, &frozen);
    let one = std::fs::read_to_string(&cfg).unwrap();
    let mixed = one.replace("skip = 2\n", "skip = 2\ntrain_lengths = [3, 12]\n");
    assert_ne!(one, mixed);
    std::fs::write(&cfg, &mixed).unwrap();
    let run = tmp.path().join("vidloc-run");
    train(&cfg, &run);
    let log = std::fs::read_to_string(run.join("train.log")).unwrap();
    assert!(log.contains("samples of 3/12 frames"), "{log}");
    let losses = train_losses(&run);
    assert!(losses[3] < losses[0], "loss {losses:?}");
    let resolved = std::fs::read_to_string(run.join("config.toml")).unwrap();
    assert!(resolved.contains("train_lengths = [3, 12]"), "{resolved}");
}

#[test]
fn freeze_backbone_without_a_source_run_is_one_error_line() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("absent");
    let cfg = config(tmp.path(), &data, "vidloc", 1, "freeze_backbone = true");
    let run = tmp.path().join("run");
    let out = vidloc(&["train", "--config", s(&cfg), "--out", s(&run), "--quiet"]);
    let line = error_line(&out);
    assert!(
        line.contains("model.freeze_backbone needs the backbone to keep"),
        "{line}"
    );
    assert!(line.contains("vidloc.toml"), "{line}");
}

/// A small-CNN state dict under peer-bench's names (`layers.N.conv.weight`, `layers.N.bn.*`)
/// with values drawn from `seed`: "pretrained" weights for the tests.
fn small_cnn_weights(path: &Path, seed: u64) {
    use safetensors::tensor::{Dtype, TensorView};
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 40) as f32 / (1u64 << 24) as f32) - 0.5
    };
    let mut tensors: Vec<(String, Vec<usize>, Vec<u8>)> = Vec::new();
    let mut c_in = 3;
    for (i, c_out) in [32usize, 64, 128, 128, 256].into_iter().enumerate() {
        let fan_in = (c_in * 9) as f32;
        let mut push = |name: String, shape: Vec<usize>, f: &mut dyn FnMut() -> f32| {
            let n: usize = shape.iter().product();
            let bytes = (0..n).flat_map(|_| f().to_le_bytes()).collect();
            tensors.push((name, shape, bytes));
        };
        push(
            format!("layers.{i}.conv.weight"),
            vec![c_out, c_in, 3, 3],
            &mut || next() * 2.0 / fan_in.sqrt(),
        );
        push(format!("layers.{i}.bn.weight"), vec![c_out], &mut || {
            1.0 + 0.2 * next()
        });
        push(format!("layers.{i}.bn.bias"), vec![c_out], &mut || 0.1 * next());
        push(format!("layers.{i}.bn.running_mean"), vec![c_out], &mut || {
            0.05 * next()
        });
        push(format!("layers.{i}.bn.running_var"), vec![c_out], &mut || {
            1.0 + 0.5 * next()
        });
        c_in = c_out;
    }
    let views: Vec<(String, TensorView)> = tensors
        .iter()
        .map(|(name, shape, bytes)| {
            (
                name.clone(),
                TensorView::new(Dtype::F32, shape.clone(), bytes).unwrap(),
            )
        })
        .collect();
    std::fs::write(path, safetensors::serialize(views, None).unwrap()).unwrap();
}

fn log_of(run: &Path) -> String {
    std::fs::read_to_string(run.join("train.log")).unwrap()
}

#[test]
fn pretrained_features_are_cached_reused_and_recomputed_for_other_weights() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tiny_room(tmp.path(), 3);
    let (weights_a, weights_b) = (tmp.path().join("a.safetensors"), tmp.path().join("b.safetensors"));
    small_cnn_weights(&weights_a, 1);
    small_cnn_weights(&weights_b, 2);
    let frozen = |w: &Path| format!("weights = \"{}\"\nfreeze_backbone = true", s(w));

    // PoseNet's regressor on frozen pretrained features: computed once, written to the cache.
    let posenet = tmp.path().join("posenet");
    train(
        &config(tmp.path(), &data, "posenet", 4, &frozen(&weights_a)),
        &posenet,
    );
    let log = log_of(&posenet);
    assert!(
        log.contains("backbone frozen: 2 views") && log.contains(" computed in "),
        "{log}"
    );
    let losses = train_losses(&posenet);
    assert!(losses[3] < losses[0], "loss {losses:?}");
    let cache = data.join(".vidloc-cache");
    let feature_files = || {
        let mut v: Vec<_> = std::fs::read_dir(&cache)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.starts_with("features-"))
            .collect();
        v.sort();
        v
    };
    assert_eq!(feature_files().len(), 2, "one .f32 and one .json");

    // A VidLoc head on the same weights, data, views and seed: no feature is computed.
    let vidloc_a = tmp.path().join("vidloc-a");
    train(
        &config(tmp.path(), &data, "vidloc", 2, &frozen(&weights_a)),
        &vidloc_a,
    );
    let log = log_of(&vidloc_a);
    assert!(log.contains("read from the feature cache"), "{log}");
    assert!(!log.contains(" computed in "), "{log}");
    assert_eq!(feature_files().len(), 2);

    // Other weights: recomputed, into a second cache entry.
    let vidloc_b = tmp.path().join("vidloc-b");
    train(
        &config(tmp.path(), &data, "vidloc", 1, &frozen(&weights_b)),
        &vidloc_b,
    );
    assert!(
        log_of(&vidloc_b).contains(" computed in "),
        "{}",
        log_of(&vidloc_b)
    );
    assert_eq!(feature_files().len(), 4);
    // The same run again, now from the cache it wrote: the same training.
    let vidloc_b2 = tmp.path().join("vidloc-b2");
    train(
        &config(tmp.path(), &data, "vidloc", 1, &frozen(&weights_b)),
        &vidloc_b2,
    );
    assert!(log_of(&vidloc_b2).contains("read from the feature cache"));
    assert_eq!(
        train_losses(&vidloc_b),
        train_losses(&vidloc_b2),
        "a head trained on features just computed and one trained on the same features read back"
    );

    // The frozen runs keep the pretrained backbone exactly.
    let pretrained = vidloc_nn::weights::load_pretrained(
        Backbone::new(
            &vidloc_nn::backbone::BackboneConfig {
                kind: vidloc_nn::backbone::BackboneKind::Small,
                in_channels: 3,
            },
            &Device::flex(),
        ),
        &weights_a,
    )
    .unwrap();
    let input = Tensor::<4>::random(
        [2, 3, 27, 36],
        burn::tensor::Distribution::Default,
        &Device::flex(),
    );
    let expected = pretrained
        .forward(input.clone())
        .try_into_vec_as::<f32>()
        .unwrap();
    for run in [&posenet, &vidloc_a] {
        let got = backbone(run)
            .forward(input.clone())
            .try_into_vec_as::<f32>()
            .unwrap();
        assert!(got == expected, "{}: backbone changed", run.display());
    }
}

/// A relative `model.weights` is found beside the config file (from any working directory) and
/// in `$VIDLOC_WEIGHTS`; the run records the absolute path found; a file found nowhere is one
/// error line that lists every place looked at.
#[test]
fn weights_are_found_beside_the_config_and_in_vidloc_weights() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tiny_room(tmp.path(), 3);
    let configs = tmp.path().join("configs");
    let elsewhere = tmp.path().join("elsewhere");
    let cache = tmp.path().join("cache");
    for d in [&configs, &elsewhere, &cache] {
        std::fs::create_dir_all(d).unwrap();
    }
    small_cnn_weights(&configs.join("beside.safetensors"), 1);
    small_cnn_weights(&cache.join("cached.safetensors"), 2);
    let run_from = |weights: &str, run: &Path, env: Option<&Path>| {
        let cfg = config(
            &configs,
            &data,
            "posenet",
            1,
            &format!("weights = \"{weights}\"\nfreeze_backbone = true"),
        );
        let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_vidloc"));
        cmd.args(["train", "--config", s(&cfg), "--out", s(run), "--quiet"])
            .current_dir(&elsewhere)
            .env_remove("VIDLOC_WEIGHTS")
            .env("XDG_CACHE_HOME", tmp.path().join("no-cache"));
        if let Some(dir) = env {
            cmd.env("VIDLOC_WEIGHTS", dir);
        }
        cmd.output().unwrap()
    };
    let recorded = |run: &Path| {
        let text = std::fs::read_to_string(run.join("config.toml")).unwrap();
        let value: toml::Table = toml::from_str(&text).unwrap();
        PathBuf::from(value["model"]["weights"].as_str().unwrap())
    };

    let beside = tmp.path().join("beside");
    let out = run_from("beside.safetensors", &beside, None);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(recorded(&beside), configs.join("beside.safetensors"));

    // Found by file name in $VIDLOC_WEIGHTS, though the config names another folder.
    let cached = tmp.path().join("cached");
    let out = run_from(".weights/cached.safetensors", &cached, Some(&cache));
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(recorded(&cached), cache.join("cached.safetensors"));

    let missing = tmp.path().join("missing");
    let out = run_from("absent.safetensors", &missing, Some(&cache));
    let line = error_line(&out);
    assert!(
        line.contains("model.weights absent.safetensors: no such file"),
        "{line}"
    );
    for place in [
        configs.join("absent.safetensors"),
        cache.join("absent.safetensors"),
        tmp.path().join("no-cache/vidloc/weights/absent.safetensors"),
    ] {
        assert!(line.contains(s(&place)), "{} not listed: {line}", place.display());
    }
    assert!(!missing.exists(), "a failed start leaves no run directory");
}
