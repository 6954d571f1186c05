//! Helpers shared by the CLI integration tests: running the built binary and reading its
//! output. Each test file uses a subset, hence `dead_code` is allowed here.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The real 7-Scenes sample in `../shared/fixtures` (read in place, never copied).
pub fn fixture() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/fixtures/7scenes-stairs-sample"
    ))
}

/// Runs the `vidloc` binary built for these tests.
pub fn vidloc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vidloc"))
        .args(args)
        .output()
        .expect("run vidloc")
}

/// Lossy UTF-8 of captured output.
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A path as `&str` for an argument list.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The only non-empty line of stderr, which must be an error; the exit code must be 2.
pub fn error_line(out: &Output) -> String {
    assert_eq!(out.status.code(), Some(2), "stdout: {}", text(&out.stdout));
    let err = text(&out.stderr);
    let lines: Vec<_> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "one error line: {err}");
    assert!(lines[0].starts_with("error: "), "{err}");
    lines[0].to_string()
}

/// A tiny synthetic room in `dir/room`: three sequences (two train, one test) of 60 frames at
/// 40×30, rendered from `seed`.
pub fn tiny_room(dir: &Path, seed: u64) -> PathBuf {
    let data = dir.join("room");
    let opts = vidloc_synth::SynthOptions {
        seed,
        sequences: 3,
        frames: 60,
        width: 40,
        height: 30,
        ..vidloc_synth::SynthOptions::default()
    };
    vidloc_synth::render_scene(vidloc_synth::Preset::Room, &opts, &data, &|| {}).unwrap();
    data
}

/// A VidLoc run of one epoch (clips of 8, hidden size 16) on the tiny room of seed 7, in
/// `dir/vidloc`, and the room.
pub fn tiny_vidloc(dir: &Path) -> (PathBuf, PathBuf) {
    let data = tiny_room(dir, 7);
    let cfg = dir.join("vidloc.toml");
    std::fs::write(
        &cfg,
        format!(
            "seed = 3\n[model]\nkind = \"vidloc\"\nhidden_size = 16\ndropout = 0.2\n[data]\npath = \"{}\"\n\
             resize = 30\ncrop = [40, 30]\n[clip]\nlength = 8\nstride = 8\n[train]\nbatch_size = 4\nepochs = 1\n",
            s(&data)
        ),
    )
    .unwrap();
    let run = dir.join("vidloc");
    let out = vidloc(&["train", "--config", s(&cfg), "--out", s(&run), "--quiet"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    (run, data)
}

/// A small forest (2 trees of depth 10, 60 frames per tree) on the dataset at `data`, written to
/// `dir/room.forest`: weak on 40×30 frames, so some frames pass the inlier test and some do not.
pub fn tiny_forest(dir: &Path, data: &Path) -> PathBuf {
    let model = dir.join("room.forest");
    let out = vidloc(&[
        "forest",
        "train",
        "--data",
        s(data),
        "--output",
        s(&model),
        "--trees",
        "2",
        "--depth",
        "10",
        "--frames-per-tree",
        "60",
        "--pixels-per-frame",
        "300",
        "--features-per-node",
        "16",
        "--min-samples-leaf",
        "2",
        "--seed",
        "1",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    model
}

/// The address a `vidloc serve` child listens on, from the first line of its standard error
/// ("serving … on http://ADDR", printed once it listens with the model loaded).
pub fn serving_addr(stderr: &mut impl std::io::BufRead) -> std::net::SocketAddr {
    let mut line = String::new();
    stderr.read_line(&mut line).unwrap();
    assert!(line.starts_with("serving "), "{line}");
    line.trim()
        .rsplit_once("http://")
        .and_then(|(_, a)| a.parse().ok())
        .unwrap_or_else(|| panic!("first line: {line:?}"))
}
