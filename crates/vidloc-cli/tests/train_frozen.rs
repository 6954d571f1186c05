//! `model.freeze_backbone`: VidLoc's head trains on cached features of a PoseNet run's backbone.
//! The loss goes down, the saved backbone is bit-identical to the PoseNet run's (weights and
//! batch-norm statistics), the run predicts like any VidLoc run, and the option without a
//! source run is a one-line error.

mod common;

use common::{error_line, s, text, tiny_room, vidloc};
use std::path::{Path, PathBuf};

use burn::module::{Module, ModuleVisitor, Param};
use burn::prelude::*;
use vidloc_nn::backbone::Backbone;
use vidloc_nn::model::Network;
use vidloc_nn::predict::TrainedModel;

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
fn freeze_backbone_without_a_source_run_is_one_error_line() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("absent");
    let cfg = config(tmp.path(), &data, "vidloc", 1, "freeze_backbone = true");
    let run = tmp.path().join("run");
    let out = vidloc(&["train", "--config", s(&cfg), "--out", s(&run), "--quiet"]);
    let line = error_line(&out);
    assert!(
        line.contains("model.freeze_backbone needs model.init_backbone_from"),
        "{line}"
    );
    assert!(line.contains("vidloc.toml"), "{line}");
}
