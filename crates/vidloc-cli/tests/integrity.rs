//! Every file of a trained run that a later command loads is checked against its checksum: a
//! flipped byte anywhere in a checkpoint or the run's configuration, or bytes appended, is a
//! one-line "checksum mismatch" error naming the file (exit 2), never a model that loads and
//! answers wrong; a run written before checksums existed still loads, with a warning.

mod common;

use common::{error_line, s, text, tiny_room, vidloc};
use std::path::{Path, PathBuf};

use vidloc_nn::Device;
use vidloc_nn::inference::TrainedModel;

fn trained_run(dir: &Path) -> (PathBuf, PathBuf) {
    let data = tiny_room(dir, 3);
    let cfg = dir.join("posenet.toml");
    std::fs::write(
        &cfg,
        format!(
            "seed = 1\n[model]\nkind = \"posenet\"\nhidden_size = 16\n\
             [data]\npath = \"{}\"\nresize = 30\ncrop = [36, 27]\n\
             [train]\nbatch_size = 8\nepochs = 2\n",
            s(&data)
        ),
    )
    .unwrap();
    let run = dir.join("run");
    let out = vidloc(&["train", "--config", s(&cfg), "--out", s(&run), "--quiet"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    (run, data)
}

/// Loads the run in-process: the error text, or `None` when it loaded.
fn load_error(run: &Path) -> Option<String> {
    TrainedModel::load(run, &Device::flex())
        .err()
        .map(|e| e.to_string())
}

/// Flips every 1024th byte of `file` (one at a time, restoring it after each) and checks each
/// load fails with the checksum error naming the file. Returns the flips made.
fn every_flip_is_caught(run: &Path, file: &Path) -> usize {
    let original = std::fs::read(file).unwrap();
    let name = file.file_name().unwrap().to_string_lossy().to_string();
    let mut flips = 0;
    for at in (0..original.len()).step_by(1024).chain([original.len() - 1]) {
        let mut damaged = original.clone();
        damaged[at] ^= 0x20;
        std::fs::write(file, &damaged).unwrap();
        let err = load_error(run).unwrap_or_else(|| panic!("{name}: byte {at} flipped, loaded anyway"));
        assert!(
            err.contains("checksum mismatch") && err.contains(&name),
            "byte {at}: {err}"
        );
        flips += 1;
    }
    std::fs::write(file, &original).unwrap();
    assert_eq!(load_error(run), None, "restored");
    flips
}

#[test]
fn a_flipped_or_appended_byte_in_a_run_is_a_checksum_error_and_old_runs_load_with_a_warning() {
    let tmp = tempfile::tempdir().unwrap();
    let (run, data) = trained_run(tmp.path());
    let checkpoint = run.join("checkpoints/best");
    for file in [
        "checksums.json",
        "checkpoints/best/checksums.json",
        "checkpoints/last/checksums.json",
    ] {
        assert!(run.join(file).is_file(), "{file} missing");
    }
    assert_eq!(load_error(&run), None);

    let mut flips = 0;
    for file in [
        checkpoint.join("model.bpk"),
        checkpoint.join("state.json"),
        checkpoint.join("checksums.json"),
        run.join("config.toml"),
        run.join("pose_stats.json"),
        run.join("checksums.json"),
    ] {
        flips += every_flip_is_caught(&run, &file);
    }
    assert!(flips > 20, "{flips} flips");

    // 100 bytes appended to the weights: refused by the command too, with one line.
    let model = checkpoint.join("model.bpk");
    let original = std::fs::read(&model).unwrap();
    std::fs::write(&model, [original.as_slice(), &[0u8; 100]].concat()).unwrap();
    let dataset = vidloc_data::Dataset::open(&data).unwrap();
    let frames = data.join(&dataset.sequences(vidloc_data::Split::Test).next().unwrap().name);
    let out_dir = tmp.path().join("poses");
    let out = vidloc(&[
        "predict",
        "--run",
        s(&run),
        "--input",
        s(&frames),
        "--out",
        s(&out_dir),
    ]);
    let line = error_line(&out);
    assert!(
        line.contains("checksum mismatch") && line.contains("model.bpk"),
        "{line}"
    );
    std::fs::write(&model, &original).unwrap();

    // The optimizer state is checked when a run resumes.
    let optimizer = run.join("checkpoints/last/optimizer.bpk");
    let original = std::fs::read(&optimizer).unwrap();
    let mut damaged = original.clone();
    damaged[original.len() / 2] ^= 0x01;
    std::fs::write(&optimizer, &damaged).unwrap();
    let out = vidloc(&["train", "--out", s(&run), "--resume", "--quiet"]);
    let line = error_line(&out);
    assert!(
        line.contains("checksum mismatch") && line.contains("optimizer.bpk"),
        "{line}"
    );
    std::fs::write(&optimizer, &original).unwrap();

    // A run from before checksums: loads, with a warning.
    for dir in [
        run.clone(),
        run.join("checkpoints/best"),
        run.join("checkpoints/last"),
    ] {
        std::fs::remove_file(dir.join("checksums.json")).unwrap();
    }
    let out = vidloc(&[
        "predict",
        "--run",
        s(&run),
        "--input",
        s(&frames),
        "--out",
        s(&out_dir),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("no checksums.json"),
        "{}",
        text(&out.stderr)
    );
}
