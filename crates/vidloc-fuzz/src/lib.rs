//! A structured random-input harness for vidloc's parsers. `cargo fuzz` needs a nightly toolchain
//! and `afl` a download of its compiler wrapper, neither of which this machine has, so each target
//! here mutates valid seed inputs (bit flips, byte insertions and deletions, truncation, splices of
//! hostile tokens such as `NaN`, `inf`, huge numbers and odd whitespace) and feeds them to the
//! parser; an `Err` is the expected answer to bad input, a panic is a bug. Seeded: a run is
//! reproducible from its seed, and every panic is reported with the input that caused it.
//!
//! Targets: 7-Scenes `pose.txt` and split files, TUM `rgb.txt`/`groundtruth.txt` (a sequence
//! directory) and TUM pose logs, Cambridge `dataset_*.txt` lists, the TOML training config with
//! `--set` overrides, the forest model file and 16-bit depth PNGs.
#![cfg_attr(not(test), deny(clippy::unwrap_used))]

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A parser under test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    PoseTxt,
    SplitFile,
    TumSequence,
    TumLog,
    CambridgeList,
    TrainConfig,
    ForestModel,
    DepthPng,
}

impl Target {
    /// Every target.
    pub const ALL: [Target; 8] = [
        Target::PoseTxt,
        Target::SplitFile,
        Target::TumSequence,
        Target::TumLog,
        Target::CambridgeList,
        Target::TrainConfig,
        Target::ForestModel,
        Target::DepthPng,
    ];

    /// The target's command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Target::PoseTxt => "pose-txt",
            Target::SplitFile => "split-file",
            Target::TumSequence => "tum-sequence",
            Target::TumLog => "tum-log",
            Target::CambridgeList => "cambridge-list",
            Target::TrainConfig => "train-config",
            Target::ForestModel => "forest-model",
            Target::DepthPng => "depth-png",
        }
    }
}

/// What a run found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    /// Inputs tried.
    pub inputs: u64,
    /// Inputs the parser accepted.
    pub accepted: u64,
    /// Inputs that made the parser panic, with the first such input and its message.
    pub panics: u64,
    /// The first panicking input.
    pub first_panic: Option<(Vec<u8>, String)>,
}

const HOSTILE: &[&str] = &[
    "NaN",
    "nan",
    "inf",
    "-inf",
    "1e309",
    "-0",
    "1e-320",
    "99999999999999999999",
    "\t",
    " ",
    "\r\n",
    "\n",
    "#",
    ",",
    "=",
    "\"",
    "[",
    "]",
    "\u{feff}",
    "é",
    "\0",
    "-1",
    "0",
    "4294967296",
];

/// One mutation of `seed`.
pub fn mutate(rng: &mut ChaCha8Rng, seed: &[u8]) -> Vec<u8> {
    let mut v = seed.to_vec();
    for _ in 0..rng.random_range(1..=4) {
        let len = v.len();
        match rng.random_range(0..6) {
            0 if len > 0 => {
                let i = rng.random_range(0..len);
                v[i] ^= 1 << rng.random_range(0..8);
            }
            1 => {
                let i = rng.random_range(0..=len);
                v.insert(i, rng.random());
            }
            2 if len > 0 => {
                let i = rng.random_range(0..len);
                let n = rng.random_range(1..=(len - i).min(16));
                v.drain(i..i + n);
            }
            3 => v.truncate(rng.random_range(0..=len)),
            4 => {
                let i = rng.random_range(0..=len);
                let token = HOSTILE[rng.random_range(0..HOSTILE.len())].as_bytes();
                v.splice(i..i, token.iter().copied());
            }
            _ if len > 1 => {
                // Duplicate a slice (repeated lines, repeated chunks).
                let a = rng.random_range(0..len);
                let b = rng.random_range(a..len.min(a + 64));
                let chunk = v[a..=b].to_vec();
                let at = rng.random_range(0..=v.len());
                v.splice(at..at, chunk);
            }
            _ => v.push(rng.random()),
        }
    }
    v
}

/// The valid inputs each target starts from.
fn seeds(target: Target) -> Vec<Vec<u8>> {
    let text = |s: &str| s.as_bytes().to_vec();
    match target {
        Target::PoseTxt => vec![
            text("1 0 0 0.5\n0 1 0 -0.25\n0 0 1 1.5\n0 0 0 1\n"),
            text(
                "9.9e-01\t-1.2e-02 1.1e-01 1.0\n1.3e-02 9.9e-01 -4e-03 0.2\n-1.1e-01 5e-03 9.9e-01 0.3\n0 0 0 1\n",
            ),
        ],
        Target::SplitFile => vec![
            text("sequence1\nsequence2\n"),
            text("sequence3\r\nsequence10\r\n"),
        ],
        Target::TumSequence => vec![text("# color images\n1.020000 rgb/1.png\n1.050000 rgb/2.png\n")],
        Target::TumLog => vec![text(
            "# timestamp tx ty tz qx qy qz qw\n1.0 0.1 0.2 0.3 0 0 0 1\n1.1 0.2 0.2 0.3 0 0 0.0998 0.995\n",
        )],
        Target::CambridgeList => vec![text(
            "Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\nseq1/frame00001.png 1.0 2.0 3.0 0.7 0.1 0.7 0.1\nseq1/frame00002.png 1.5 2.0 3.0 0.7 0.1 0.7 0.1\n",
        )],
        Target::TrainConfig => vec![text(
            "seed = 3\n[model]\nkind = \"vidloc\"\nhidden_size = 32\n[data]\npath = \"d\"\nresize = 48\ncrop = [64, 48]\n[clip]\nlength = 5\nstride = 2\n[train]\nepochs = 2\nlearning_rate = 1e-3\n",
        )],
        Target::ForestModel => vec![forest_model_bytes()],
        Target::DepthPng => vec![depth_png_bytes()],
    }
}

/// A small valid forest model file, built by hand after the format in
/// `vidloc_forest::model_io`: one tree whose root splits on depth into two leaves of one mode.
fn forest_model_bytes() -> Vec<u8> {
    let mut b = Vec::new();
    b.extend_from_slice(vidloc_forest::model_io::MAGIC);
    b.extend_from_slice(&vidloc_forest::model_io::VERSION.to_le_bytes());
    for x in [585.0f64, 585.0, 320.0, 240.0] {
        b.extend_from_slice(&x.to_le_bytes());
    }
    for x in [4u32, 10, 100, 16] {
        b.extend_from_slice(&x.to_le_bytes());
    }
    b.extend_from_slice(&7u64.to_le_bytes());
    b.extend_from_slice(&1.5f64.to_le_bytes());
    let u32s = |b: &mut Vec<u8>, xs: &[u32]| xs.iter().for_each(|x| b.extend_from_slice(&x.to_le_bytes()));
    let f32s = |b: &mut Vec<u8>, xs: &[f32]| xs.iter().for_each(|x| b.extend_from_slice(&x.to_le_bytes()));
    u32s(&mut b, &[1, 3]); // one tree, three nodes
    b.extend_from_slice(&[1, 0, 0]); // depth split, c1, c2
    f32s(&mut b, &[0.1, -0.05, -0.2, 0.03, 0.25]);
    u32s(&mut b, &[1, 2]);
    b.push(0);
    u32s(&mut b, &[0]);
    b.push(0);
    u32s(&mut b, &[1]);
    u32s(&mut b, &[2]); // two leaves of one mode each
    for pos in [[1.0f32, 2.0, 0.5], [-1.0, 0.5, 1.5]] {
        b.push(1);
        f32s(&mut b, &pos);
        f32s(&mut b, &[1.0]);
    }
    b
}

fn depth_png_bytes() -> Vec<u8> {
    let img = image::ImageBuffer::<image::Luma<u16>, _>::from_fn(8, 6, |x, y| {
        image::Luma([1000 + (x * 7 + y) as u16])
    });
    let mut out = std::io::Cursor::new(Vec::new());
    // Encoding an in-memory 8×6 image into a Vec cannot fail.
    let _ = img.write_to(&mut out, image::ImageFormat::Png);
    out.into_inner()
}

/// Feed one input to the target's parser; `Ok(true)` when it was accepted.
fn feed(target: Target, input: &[u8], dir: &Path) -> std::io::Result<bool> {
    let text = String::from_utf8_lossy(input);
    Ok(match target {
        Target::PoseTxt => {
            let p = dir.join("frame-000000.pose.txt");
            std::fs::write(&p, input)?;
            vidloc_data::sevenscenes::read_pose_txt(&p).is_ok()
        }
        Target::SplitFile => {
            let p = dir.join("TrainSplit.txt");
            std::fs::write(&p, input)?;
            vidloc_data::sevenscenes::read_split_file(&p).is_ok()
        }
        Target::TumSequence => {
            let seq = dir.join("tum");
            std::fs::create_dir_all(&seq)?;
            std::fs::write(seq.join("rgb.txt"), input)?;
            std::fs::write(seq.join("groundtruth.txt"), seeds(Target::TumLog)[0].as_slice())?;
            vidloc_data::tum::read_sequence(&seq, "tum", vidloc_data::Split::Train, 0.02).is_ok()
        }
        Target::TumLog => {
            let p = dir.join("log.txt");
            std::fs::write(&p, input)?;
            vidloc_eval::tum::read_tum(&p).is_ok()
        }
        Target::CambridgeList => {
            let root = dir.join("cambridge");
            std::fs::create_dir_all(&root)?;
            std::fs::write(root.join("dataset_train.txt"), input)?;
            std::fs::write(root.join("dataset_test.txt"), input)?;
            vidloc_data::Dataset::scan(&root, &vidloc_data::OpenOptions::default()).is_ok()
        }
        Target::TrainConfig => {
            let (body, overrides) = match text.split_once("\n%%\n") {
                Some((b, o)) => (b.to_string(), o.lines().map(str::to_string).collect()),
                None => (text.to_string(), vec!["train.epochs=3".to_string()]),
            };
            vidloc_nn::config::TrainConfig::parse(&body, Path::new("fuzz.toml"), &overrides).is_ok()
        }
        Target::ForestModel => vidloc_forest::model_io::from_bytes(input, Path::new("fuzz.forest")).is_ok(),
        Target::DepthPng => {
            let p = dir.join("depth.png");
            std::fs::write(&p, input)?;
            vidloc_data::image::load_depth_m(&p).is_ok()
        }
    })
}

/// Run `target` on `n` mutated inputs from `seed`, calling `progress` every 10 000 inputs.
pub fn run(target: Target, n: u64, seed: u64, mut progress: impl FnMut(&Stats)) -> std::io::Result<Stats> {
    // Inputs are files for the readers that take paths: a memory file system where there is one.
    let shm = Path::new("/dev/shm");
    let dir = if shm.is_dir() {
        tempfile::tempdir_in(shm)?
    } else {
        tempfile::tempdir()?
    };
    let corpus = seeds(target);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut stats = Stats::default();
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    for i in 0..n {
        let base = &corpus[rng.random_range(0..corpus.len())];
        let input = if i < corpus.len() as u64 {
            base.clone()
        } else {
            mutate(&mut rng, base)
        };
        stats.inputs += 1;
        match catch_unwind(AssertUnwindSafe(|| feed(target, &input, dir.path()))) {
            Ok(Ok(true)) => stats.accepted += 1,
            Ok(Ok(false)) => {}
            Ok(Err(e)) => {
                std::panic::set_hook(hook);
                return Err(e);
            }
            Err(payload) => {
                stats.panics += 1;
                if stats.first_panic.is_none() {
                    let msg = payload
                        .downcast_ref::<String>()
                        .cloned()
                        .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                        .unwrap_or_default();
                    stats.first_panic = Some((input, msg));
                }
            }
        }
        if (i + 1) % 10_000 == 0 {
            progress(&stats);
        }
    }
    std::panic::set_hook(hook);
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CI smoke run: a few hundred inputs per target, no panic, and the seeds accepted.
    #[test]
    fn smoke_every_target() {
        for target in Target::ALL {
            let stats = run(target, 300, 1, |_| {}).unwrap();
            assert_eq!(stats.panics, 0, "{}: {:?}", target.name(), stats.first_panic);
            assert!(
                stats.accepted >= 1,
                "{}: the seed inputs must parse",
                target.name()
            );
        }
    }
}
