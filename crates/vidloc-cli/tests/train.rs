//! `vidloc train` end to end on a tiny synthetic room: the loss goes down, runs are reproducible
//! from their seed, a killed run resumes to the same epochs (each exactly once) and the same
//! losses as an uninterrupted one, and bad configurations fail with one line naming the problem.

mod common;

use common::{error_line, s, text, tiny_room, vidloc};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use vidloc_nn::inference::TrainedModel;

/// A config for the tiny room; `extra` is appended (TOML).
fn config(dir: &Path, data: &Path, kind: &str, epochs: usize, extra: &str) -> PathBuf {
    let path = dir.join(format!("{kind}.toml"));
    let text = format!(
        "seed = 7\n[model]\nkind = \"{kind}\"\nhidden_size = 32\ndropout = 0.1\n\
         [data]\npath = \"{}\"\nresize = 30\ncrop = [36, 27]\n\
         [clip]\nlength = 6\nstride = 3\n\
         [train]\nbatch_size = 8\nlearning_rate = 2e-3\nepochs = {epochs}\nalpha_rotation = 3.0\n{extra}",
        s(data)
    );
    std::fs::write(&path, text).unwrap();
    path
}

#[derive(Debug, serde::Deserialize)]
struct Line {
    epoch: usize,
    train_loss: f64,
    val_median_rotation_deg: f64,
}

fn metrics(run: &Path) -> Vec<Line> {
    std::fs::read_to_string(run.join("metrics.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn train(cfg: &Path, run: &Path, more: &[&str]) -> Output {
    let mut args = vec!["train", "--config", s(cfg), "--out", s(run), "--quiet"];
    args.extend_from_slice(more);
    let out = vidloc(&args);
    assert!(out.status.success(), "vidloc train failed: {}", text(&out.stderr));
    out
}

#[test]
fn posenet_loss_goes_down_and_runs_are_reproducible() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tiny_room(tmp.path(), 5);
    let cfg = config(tmp.path(), &data, "posenet", 6, "");
    let run_a = tmp.path().join("a");
    train(&cfg, &run_a, &[]);
    let a = metrics(&run_a);
    assert_eq!(
        a.iter().map(|m| m.epoch).collect::<Vec<_>>(),
        vec![1, 2, 3, 4, 5, 6]
    );
    assert!(
        a[5].train_loss < 0.8 * a[0].train_loss,
        "loss went from {} to {}",
        a[0].train_loss,
        a[5].train_loss
    );
    // The validation frames are the last 10 % of each training walk (data.validation = "auto").
    // Positions there are learned poorly from two 60-frame walks, but the orientation is learned:
    // a network that learned nothing is off by tens of degrees (walls look alike only up to the
    // posters on them).
    let best = a
        .iter()
        .map(|m| m.val_median_rotation_deg)
        .fold(f64::INFINITY, f64::min);
    assert!(best < 20.0, "best validation median rotation {best}°");
    for file in [
        "config.toml",
        "pose_stats.json",
        "train.log",
        "checkpoints/last/model.bpk",
        "checkpoints/best/state.json",
    ] {
        assert!(run_a.join(file).is_file(), "{file} missing");
    }

    let run_b = tmp.path().join("b");
    train(&cfg, &run_b, &[]);
    let b = metrics(&run_b);
    let losses = |m: &[Line]| m.iter().map(|l| l.train_loss).collect::<Vec<_>>();
    assert_eq!(losses(&a), losses(&b), "same seed, same losses");
}

#[test]
fn vidloc_and_mixture_models_train_on_clips() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tiny_room(tmp.path(), 5);
    // VidLoc fine-tunes the backbone of a PoseNet run (model.init_backbone_from).
    let posenet = tmp.path().join("posenet-run");
    train(&config(tmp.path(), &data, "posenet", 1, ""), &posenet, &[]);
    let init = format!("model.init_backbone_from=\"{}\"", s(&posenet));
    for kind in ["vidloc", "vidloc-mdn"] {
        let cfg = config(tmp.path(), &data, kind, 3, "");
        let run = tmp.path().join(kind);
        train(&cfg, &run, &["--set", &init]);
        let log = std::fs::read_to_string(run.join("train.log")).unwrap();
        assert!(log.contains("backbone initialised from"), "{log}");
        let m = metrics(&run);
        assert_eq!(m.len(), 3);
        assert!(
            m[2].train_loss < m[0].train_loss,
            "{kind}: loss {} → {}",
            m[0].train_loss,
            m[2].train_loss
        );
        let resolved = std::fs::read_to_string(run.join("config.toml")).unwrap();
        assert!(resolved.contains(&format!("kind = \"{kind}\"")), "{resolved}");
        check_predictions(&run, &data, kind == "vidloc-mdn");
    }
}

/// The inference API on a trained run: one pose per frame for any window, MC dropout spread,
/// mixtures only from a mixture model.
fn check_predictions(run: &Path, data: &Path, mixture: bool) {
    let device = vidloc_nn::Device::flex();
    let model = TrainedModel::load(run, &device).unwrap();
    let dataset = vidloc_data::Dataset::open(data).unwrap();
    let seq = dataset.sequences(vidloc_data::Split::Test).next().unwrap();
    let n = seq.frames.len();
    let poses = model.predict_sequence(seq).unwrap();
    assert_eq!(poses.len(), n);
    assert!(poses.iter().all(|p| p.position().iter().all(|v| v.is_finite())));
    // Windows of 7 over 60 frames: the last window overlaps its predecessor; still one pose each.
    assert_eq!(model.predict_sequence_with_window(seq, 7).unwrap().len(), n);
    assert_eq!(model.predict_sequence_with_window(seq, 500).unwrap().len(), n);
    let mc = model.mc_dropout(seq, 4, 11).unwrap();
    assert_eq!(mc.len(), n);
    assert!(mc.iter().all(|samples| samples.len() == 4));
    assert!(
        mc.iter().any(|samples| samples.windows(2).any(|w| w[0] != w[1])),
        "dropout on: samples differ"
    );
    assert_eq!(
        mc,
        model.mc_dropout(seq, 4, 11).unwrap(),
        "MC dropout is reproducible from its seed"
    );
    match model.mixture_sequence(seq) {
        Ok(mixtures) => {
            assert!(mixture, "only a mixture model has mixtures");
            assert_eq!(mixtures.len(), n);
            for m in &mixtures {
                assert_eq!(m.components.len(), 3);
                let total: f64 = m.components.iter().map(|c| c.weight).sum();
                assert!((total - 1.0).abs() < 1e-5, "weights sum to {total}");
                assert!(
                    m.components
                        .iter()
                        .all(|c| c.sigma_translation_m.iter().all(|s| *s > 0.0))
                );
            }
        }
        Err(e) => assert!(!mixture, "mixture model failed: {e}"),
    }
}

#[test]
fn killed_run_resumes_to_the_same_epochs_and_losses() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tiny_room(tmp.path(), 5);
    let epochs = 10;
    let cfg = config(tmp.path(), &data, "posenet", epochs, "");
    let run = tmp.path().join("killed");
    let mut child = Command::new(env!("CARGO_BIN_EXE_vidloc"))
        .args(["train", "--config", s(&cfg), "--out", s(&run), "--quiet"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while !run.join("checkpoints/last/state.json").is_file() {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no checkpoint after 2 minutes"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "training ended before its first checkpoint"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = metrics(&run).len();
    assert!(
        before < epochs,
        "the run was killed before finishing ({before} epochs)"
    );

    train(&cfg, &run, &["--resume"]);
    let resumed = metrics(&run);
    assert_eq!(
        resumed.iter().map(|m| m.epoch).collect::<Vec<_>>(),
        (1..=epochs).collect::<Vec<_>>()
    );

    let straight = tmp.path().join("straight");
    train(&cfg, &straight, &[]);
    let reference = metrics(&straight);
    for (r, s) in resumed.iter().zip(&reference) {
        assert_eq!(
            r.train_loss, s.train_loss,
            "epoch {}: resumed loss differs from an uninterrupted run",
            r.epoch
        );
    }
}

/// A kill before the first checkpoint (config.toml and maybe a metrics line written, no
/// checkpoint) must not strand the run: `--resume` starts it again from epoch 1, to the same
/// epochs as an uninterrupted run (found by scripts/kill-campaign.sh: it used to fail with
/// "nothing to resume", and a plain rerun with "already holds a training run").
#[test]
fn resume_before_the_first_checkpoint_starts_the_run_again() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tiny_room(tmp.path(), 5);
    let cfg = config(tmp.path(), &data, "posenet", 2, "");
    let straight = tmp.path().join("straight");
    train(&cfg, &straight, &[]);
    let run = tmp.path().join("killed");
    train(&cfg, &run, &[]);
    std::fs::remove_dir_all(run.join("checkpoints")).unwrap();
    train(&cfg, &run, &["--resume"]);
    let (resumed, reference) = (metrics(&run), metrics(&straight));
    assert_eq!(resumed.len(), 2, "the killed attempt's epochs are dropped");
    for (r, s) in resumed.iter().zip(&reference) {
        assert_eq!((r.epoch, r.train_loss), (s.epoch, s.train_loss));
    }
    // A run directory that never got its config.toml resumes too (from --config).
    let empty = tmp.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    train(&cfg, &empty, &["--resume"]);
    assert_eq!(metrics(&empty).len(), 2);
}

#[test]
fn bad_configurations_fail_with_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("nowhere");
    let cfg = config(tmp.path(), &data, "posenet", 1, "[augment]\nbrightnes = 0.3\n");
    let out = vidloc(&["train", "--config", s(&cfg), "--out", s(&tmp.path().join("r1"))]);
    let line = error_line(&out);
    assert!(
        line.contains("posenet.toml") && line.contains("brightnes"),
        "{line}"
    );

    let cfg = config(tmp.path(), &data, "vidloc", 1, "");
    let out = vidloc(&[
        "train",
        "--config",
        s(&cfg),
        "--set",
        "train.epoch=3",
        "--out",
        s(&tmp.path().join("r2")),
    ]);
    let line = error_line(&out);
    assert!(line.contains("train.epoch=3") && line.contains("epoch"), "{line}");

    let out = vidloc(&[
        "train",
        "--config",
        s(&cfg),
        "--set",
        "model.kind=resnet",
        "--out",
        s(&tmp.path().join("r3")),
    ]);
    let line = error_line(&out);
    assert!(line.contains("resnet"), "{line}");

    let out = vidloc(&["train", "--config", s(&cfg), "--out", s(&tmp.path().join("r4"))]);
    let line = error_line(&out);
    assert!(line.contains("nowhere"), "missing dataset is named: {line}");

    let out = vidloc(&["train", "--config", s(&tmp.path().join("absent.toml"))]);
    let line = error_line(&out);
    assert!(line.contains("absent.toml"), "{line}");
}

#[test]
fn validation_rules_reach_the_log_and_none_keeps_the_last_epoch() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tiny_room(tmp.path(), 5);
    let cfg = config(tmp.path(), &data, "posenet", 2, "");
    let run = |rule: &str| {
        let dir = tmp.path().join(rule.replace(':', "-"));
        let set = format!("data.validation=\"{rule}\"");
        let out = train(&cfg, &dir, &["--set", &set]);
        (
            dir.clone(),
            std::fs::read_to_string(dir.join("train.log")).unwrap(),
            out,
        )
    };

    let (_, log, out) = run("auto");
    assert!(
        log.contains("validating on held-out last 10 % of every training sequence"),
        "{log}"
    );
    assert!(
        log.contains("seq-01 frames 54..60") && log.contains("seq-02 frames 54..60"),
        "{log}"
    );
    assert!(!text(&out.stderr).contains("warning"));

    let (dir, log, out) = run("none");
    assert!(
        log.contains("no validation, the last epoch is the model"),
        "{log}"
    );
    assert!(text(&out.stdout).contains("no validation"));
    assert!(
        !dir.join("checkpoints/best").exists(),
        "no best checkpoint without validation"
    );
    assert!(dir.join("checkpoints/last/state.json").is_file());
    let lines = std::fs::read_to_string(dir.join("metrics.jsonl")).unwrap();
    assert!(!lines.contains("val_median"), "{lines}");

    let (_, log, out) = run("test");
    assert!(log.contains("warning: data.validation = \"test\""), "{log}");
    assert!(text(&out.stderr).contains("warning: data.validation = \"test\""));

    let (_, log, _) = run("sequence:seq-02");
    assert!(
        log.contains("training on seq-01 ") && log.contains("held-out training sequence seq-02"),
        "{log}"
    );

    let out = vidloc(&[
        "train",
        "--config",
        s(&cfg),
        "--set",
        "data.validation=\"sequence:seq-09\"",
        "--out",
        s(&tmp.path().join("bad")),
        "--quiet",
    ]);
    let line = error_line(&out);
    assert!(line.contains("no training sequence 'seq-09'"), "{line}");

    // train.checkpoint = "last": validated every epoch, but the last epoch is the model.
    let dir = tmp.path().join("last");
    train(&cfg, &dir, &["--set", "train.checkpoint=\"last\""]);
    let log = std::fs::read_to_string(dir.join("train.log")).unwrap();
    assert!(log.contains("validation median"), "{log}");
    assert!(
        log.contains("the last epoch is the model (train.checkpoint"),
        "{log}"
    );
    assert!(!dir.join("checkpoints/best").exists());
    assert!(dir.join("checkpoints/last/state.json").is_file());
    let resolved = std::fs::read_to_string(dir.join("config.toml")).unwrap();
    assert!(resolved.contains("checkpoint = \"last\""), "{resolved}");
}
