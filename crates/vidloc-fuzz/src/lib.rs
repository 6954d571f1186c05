//! A structured random-input harness for vidloc's parsers. `cargo fuzz` needs a nightly toolchain
//! and `afl` a download of its compiler wrapper, neither of which this machine has, so each target
//! here mutates valid seed inputs (bit flips, byte insertions and deletions, truncation, splices of
//! hostile tokens such as `NaN`, `inf`, huge numbers and odd whitespace) and feeds them to the
//! parser; an `Err` is the expected answer to bad input, a panic is a bug. Seeded: a run is
//! reproducible from its seed, and every panic is reported with the input that caused it.
//!
//! Targets: 7-Scenes `pose.txt` and split files, TUM `rgb.txt`/`groundtruth.txt` (a sequence
//! directory) and TUM pose logs, Cambridge `dataset_*.txt` lists, the TOML training config with
//! `--set` overrides, the forest model file and 16-bit depth PNGs; the COLMAP text model
//! (`cameras.txt`, `images.txt`), `transforms.json` (through the dataset scan), the RobotCar tables
//! (`<camera>.timestamps`, `gps/ins.csv`, `vo/vo.csv`), a checkpoint's `state.json` and
//! `model.bpk` (loaded into a tiny network), pretrained safetensors weights, and the frame bodies of
//! `vidloc serve` and `vidloc predict --input -` (one encoded image in memory; a stream of them),
//! and MP4 containers ([`mp4`]: H.264 video as `vidloc predict` reads it).
#![cfg_attr(not(test), deny(clippy::unwrap_used))]

mod mp4;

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
    ColmapCameras,
    ColmapImages,
    TransformsJson,
    RobotcarTimestamps,
    RobotcarIns,
    RobotcarVo,
    CheckpointState,
    CheckpointModel,
    SafetensorsWeights,
    FrameBody,
    FrameStream,
    Mp4Container,
}

impl Target {
    /// Every target.
    pub const ALL: [Target; 20] = [
        Target::PoseTxt,
        Target::SplitFile,
        Target::TumSequence,
        Target::TumLog,
        Target::CambridgeList,
        Target::TrainConfig,
        Target::ForestModel,
        Target::DepthPng,
        Target::ColmapCameras,
        Target::ColmapImages,
        Target::TransformsJson,
        Target::RobotcarTimestamps,
        Target::RobotcarIns,
        Target::RobotcarVo,
        Target::CheckpointState,
        Target::CheckpointModel,
        Target::SafetensorsWeights,
        Target::FrameBody,
        Target::FrameStream,
        Target::Mp4Container,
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
            Target::ColmapCameras => "colmap-cameras",
            Target::ColmapImages => "colmap-images",
            Target::TransformsJson => "transforms-json",
            Target::RobotcarTimestamps => "robotcar-timestamps",
            Target::RobotcarIns => "robotcar-ins",
            Target::RobotcarVo => "robotcar-vo",
            Target::CheckpointState => "checkpoint-state",
            Target::CheckpointModel => "checkpoint-model",
            Target::SafetensorsWeights => "safetensors-weights",
            Target::FrameBody => "frame-body",
            Target::FrameStream => "frame-stream",
            Target::Mp4Container => "mp4-container",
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
    /// Accepted inputs that differ from the seed they were mutated from. For the targets whose
    /// files carry a checksum (`checkpoint-model`, `forest-model`) every one is a damaged file
    /// that loaded silently, so there it must be 0.
    pub accepted_mutations: u64,
    /// Inputs that made the parser panic, with the first such input and its message.
    pub panics: u64,
    /// The first panicking input.
    pub first_panic: Option<(Vec<u8>, String)>,
    /// `mp4-container`: inputs on which the `mp4` crate panicked and vidloc's boundary turned the
    /// panic into an error (no panic for the user, but one the validation did not pre-empt).
    pub caught: u64,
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

/// The valid inputs each target starts from (`ctx` holds what some of them are built from).
fn seeds(target: Target, ctx: &Context) -> Vec<Vec<u8>> {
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
        Target::ColmapCameras => vec![text(
            "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n\
             1 PINHOLE 640 480 500.5 501 320 240\n2 SIMPLE_RADIAL 320 240 250 160 120 0.01\n\
             3 OPENCV 8 6 5 5 4 3 0.1 -0.01 0 0\n",
        )],
        Target::ColmapImages => vec![text(
            "# Image list with two lines of data per image:\n\
             1 0.9961947 0.0871557 0 0 0.5 -0.2 1.0 1 seq1/frame-000001.png\n100.5 200.25 -1 30 40 7\n\
             2 1 0 0 0 0.1 0 0 1 seq1/frame-000002.png\n\n\
             3 0.7071068 0 0.7071068 0 -1 2 3 2 seq2/frame-000001.png\n1 2 -1\n",
        )],
        Target::TransformsJson => vec![
            text(
                "{\n  \"fl_x\": 7.5, \"fl_y\": 7.5, \"cx\": 4, \"cy\": 3, \"w\": 8, \"h\": 6,\n  \"frames\": [\n                 {\"file_path\": \"images/a.png\", \"transform_matrix\": [[1, 0, 0, 0.5], [0, 1, 0, -0.25], [0, 0, 1, 1.5], [0, 0, 0, 1]]},\n                 {\"file_path\": \"./images/b\", \"transform_matrix\": [[0, -1, 0, 1], [1, 0, 0, 2], [0, 0, 1, 3]]}\n  ]\n}\n",
            ),
            text(
                "{\"camera_angle_x\": 0.69, \"frames\": [{\"file_path\": \"images/a.png\", \"transform_matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}",
            ),
        ],
        Target::RobotcarTimestamps => vec![text(
            "1418381798086398 1\n1418381798148898 1\n1418381798211398 2\n",
        )],
        Target::RobotcarIns => vec![text(&format!(
            "{}\n1418381798000000,INS_SOLUTION_GOOD,51.760,-1.261,110.5,5735000.5,620000.25,-110.5,30U,1.0,0.5,0.0,0.01,-0.02,1.57\n\
             1418381798100000,INS_SOLUTION_GOOD,51.761,-1.262,110.6,5735001.5,620000.75,-110.6,30U,1.1,0.4,0.0,0.011,-0.021,1.58\n",
            vidloc_data::robotcar::INS_HEADER
        ))],
        Target::RobotcarVo => vec![text(&format!(
            "{}\n1418381798148898,1418381798086398,0.61,0.01,-0.002,0.0001,-0.0002,0.003\n\
             1418381798211398,1418381798148898,0.6,0.0,0.001,0.0,0.0001,-0.001\n",
            vidloc_data::robotcar::VO_HEADER
        ))],
        Target::CheckpointState => vec![
            text(
                "{\n  \"epochs_done\": 2,\n  \"best\": [\n    0.5,\n    1\n  ],\n  \"depth_units_per_metre\": 1000.0\n}",
            ),
            text("{\"epochs_done\":0,\"best\":null,\"depth_units_per_metre\":5000.0}"),
        ],
        Target::CheckpointModel => ctx.model_bytes.iter().cloned().collect(),
        Target::SafetensorsWeights => vec![safetensors_bytes()],
        Target::FrameBody => vec![
            encoded_rgb(image::ImageFormat::Png),
            encoded_rgb(image::ImageFormat::Jpeg),
        ],
        Target::FrameStream => vec![
            [
                encoded_rgb(image::ImageFormat::Png),
                encoded_rgb(image::ImageFormat::Jpeg),
            ]
            .concat(),
            [
                encoded_rgb(image::ImageFormat::Jpeg),
                encoded_rgb(image::ImageFormat::Png),
            ]
            .concat(),
        ],
        Target::Mp4Container => mp4::seeds(ctx.dir.path()),
    }
}

/// What the targets that need more than a scratch directory share during a run.
pub struct Context {
    dir: tempfile::TempDir,
    /// The tiny network `checkpoint-model` inputs are loaded into, and its saved weights.
    network: Option<vidloc_nn::model::Network>,
    model_bytes: Option<Vec<u8>>,
    /// `mp4-container`'s counters.
    mp4: mp4::Mp4State,
}

impl Context {
    fn new(target: Target) -> std::io::Result<Context> {
        // Inputs are files for the readers that take paths: a memory file system where there is one.
        let shm = Path::new("/dev/shm");
        let dir = if shm.is_dir() {
            tempfile::tempdir_in(shm)?
        } else {
            tempfile::tempdir()?
        };
        let mut ctx = Context {
            dir,
            network: None,
            model_bytes: None,
            mp4: mp4::Mp4State::default(),
        };
        match target {
            Target::TransformsJson => {
                let images = ctx.dir.path().join("transforms").join("images");
                std::fs::create_dir_all(&images)?;
                std::fs::write(images.join("a.png"), encoded_rgb(image::ImageFormat::Png))?;
                std::fs::write(images.join("b.png"), encoded_rgb(image::ImageFormat::Png))?;
            }
            Target::CheckpointModel => {
                let config = vidloc_nn::config::TrainConfig::parse(
                    &String::from_utf8_lossy(&seeds(Target::TrainConfig, &ctx)[0]),
                    Path::new("fuzz.toml"),
                    &["model.kind=\"posenet\"".to_string()],
                )
                .map_err(std::io::Error::other)?;
                let device = vidloc_nn::Device::flex();
                let network =
                    vidloc_nn::model::Network::new(&config.model, config.data.input.channels(), &device);
                // Saved as a checkpoint's model with its manifest, as training writes it: each
                // input then replaces the model file under that manifest.
                let path = vidloc_nn::checkpoint::model_file(ctx.dir.path());
                vidloc_nn::checkpoint::save_network(&path, &network).map_err(std::io::Error::other)?;
                vidloc_data::integrity::Manifest::of(ctx.dir.path(), &["model.bpk"])
                    .and_then(|m| m.write(ctx.dir.path(), vidloc_data::atomic::Commit::Atomic))
                    .map_err(std::io::Error::other)?;
                ctx.model_bytes = Some(std::fs::read(&path)?);
                ctx.network = Some(network);
            }
            _ => {}
        }
        Ok(ctx)
    }
}

/// A small colour image, encoded.
fn encoded_rgb(format: image::ImageFormat) -> Vec<u8> {
    let img = image::RgbImage::from_fn(8, 6, |x, y| image::Rgb([(x * 30) as u8, (y * 40) as u8, 128]));
    let mut out = std::io::Cursor::new(Vec::new());
    // Encoding an in-memory 8×6 image into a Vec cannot fail.
    let _ = img.write_to(&mut out, format);
    out.into_inner()
}

/// A safetensors file of two small tensors (header length, JSON header, little-endian data).
fn safetensors_bytes() -> Vec<u8> {
    let header = r#"{"conv1.weight":{"dtype":"F32","shape":[2,1,1,1],"data_offsets":[0,8]},"fc.bias":{"dtype":"BF16","shape":[2],"data_offsets":[8,12]},"__metadata__":{"format":"pt"}}"#;
    let mut b = Vec::new();
    b.extend_from_slice(&(header.len() as u64).to_le_bytes());
    b.extend_from_slice(header.as_bytes());
    for x in [0.5f32, -1.25] {
        b.extend_from_slice(&x.to_le_bytes());
    }
    b.extend_from_slice(&[0x80, 0x3f, 0x00, 0x40]);
    b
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
    for x in [640u32, 480] {
        b.extend_from_slice(&x.to_le_bytes());
    }
    for x in [4u32, 10, 100, 16] {
        b.extend_from_slice(&x.to_le_bytes());
    }
    b.extend_from_slice(&7u64.to_le_bytes());
    b.extend_from_slice(&1.5f64.to_le_bytes());
    // The motion prior (format version 3): present, 6 cm and 10° per frame.
    b.push(1);
    for x in [0.06f64, 10.0] {
        b.extend_from_slice(&x.to_le_bytes());
    }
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
    vidloc_data::integrity::seal(&mut b);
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

/// Writes `input` to `dir/name` and runs the path-taking parser on it; `Ok(true)` when it
/// accepted the file.
fn via_file<T, E>(
    dir: &Path,
    name: &str,
    input: &[u8],
    parse: impl FnOnce(&Path) -> Result<T, E>,
) -> std::io::Result<bool> {
    let path = dir.join(name);
    std::fs::write(&path, input)?;
    Ok(parse(&path).is_ok())
}

/// Feed one input to the target's parser; `Ok(true)` when it was accepted.
fn feed(target: Target, input: &[u8], ctx: &Context) -> std::io::Result<bool> {
    let dir = ctx.dir.path();
    let text = String::from_utf8_lossy(input);
    Ok(match target {
        Target::PoseTxt => via_file(
            dir,
            "frame-000000.pose.txt",
            input,
            vidloc_data::sevenscenes::read_pose_txt,
        )?,
        Target::SplitFile => via_file(
            dir,
            "TrainSplit.txt",
            input,
            vidloc_data::sevenscenes::read_split_file,
        )?,
        Target::TumSequence => {
            let seq = dir.join("tum");
            std::fs::create_dir_all(&seq)?;
            std::fs::write(seq.join("rgb.txt"), input)?;
            std::fs::write(
                seq.join("groundtruth.txt"),
                seeds(Target::TumLog, ctx)[0].as_slice(),
            )?;
            vidloc_data::tum::read_sequence(&seq, "tum", vidloc_data::Split::Train, 0.02).is_ok()
        }
        Target::TumLog => via_file(dir, "log.txt", input, vidloc_eval::tum::read_tum)?,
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
        Target::DepthPng => via_file(dir, "depth.png", input, vidloc_data::image::load_depth_m)?,
        Target::ColmapCameras => via_file(dir, "cameras.txt", input, vidloc_data::colmap::read_cameras)?,
        Target::ColmapImages => via_file(dir, "images.txt", input, vidloc_data::colmap::read_images)?,
        Target::TransformsJson => {
            let root = dir.join("transforms");
            std::fs::write(root.join(vidloc_data::transforms::TRANSFORMS_JSON), input)?;
            vidloc_data::Dataset::scan(&root, &vidloc_data::OpenOptions::default()).is_ok()
        }
        Target::RobotcarTimestamps => via_file(
            dir,
            "stereo.timestamps",
            input,
            vidloc_data::robotcar::read_image_timestamps,
        )?,
        Target::RobotcarIns => via_file(dir, "ins.csv", input, vidloc_data::robotcar::read_ins)?,
        Target::RobotcarVo => via_file(dir, "vo.csv", input, vidloc_data::robotcar::read_vo)?,
        Target::CheckpointState => {
            std::fs::write(vidloc_nn::checkpoint::state_file(dir), input)?;
            vidloc_nn::checkpoint::read_state(dir).is_ok()
        }
        Target::CheckpointModel => {
            std::fs::write(vidloc_nn::checkpoint::model_file(dir), input)?;
            match &ctx.network {
                Some(network) => vidloc_nn::checkpoint::load_network(dir, network.clone()).is_ok(),
                None => false,
            }
        }
        Target::SafetensorsWeights => via_file(
            dir,
            "weights.safetensors",
            input,
            vidloc_nn::weights::StateDict::open,
        )?,
        Target::FrameBody => vidloc_data::image::rgb_from_bytes(input).is_ok(),
        Target::Mp4Container => mp4::feed(dir, input, &ctx.mp4)?,
        Target::FrameStream => {
            // `vidloc predict --input -`: split the stream into images, decode each.
            let mut reader = std::io::Cursor::new(input);
            let mut frames = 0;
            loop {
                match vidloc_frames::stream::next_image(&mut reader) {
                    Ok(Some(bytes)) => {
                        if vidloc_data::image::rgb_from_bytes(&bytes).is_err() {
                            break false;
                        }
                        frames += 1;
                    }
                    Ok(None) => break frames > 0,
                    Err(_) => break false,
                }
            }
        }
    })
}

/// Run `target` on `n` mutated inputs from `seed`, calling `progress` every 10 000 inputs.
pub fn run(target: Target, n: u64, seed: u64, progress: impl FnMut(&Stats)) -> std::io::Result<Stats> {
    run_until(target, n, seed, None, progress)
}

/// [`run`], stopping early (after fewer than `n` inputs) at `deadline`: for the slow targets,
/// which then report how many inputs fitted.
pub fn run_until(
    target: Target,
    n: u64,
    seed: u64,
    deadline: Option<std::time::Instant>,
    mut progress: impl FnMut(&Stats),
) -> std::io::Result<Stats> {
    let ctx = Context::new(target)?;
    let corpus = seeds(target, &ctx);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut stats = Stats::default();
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    for i in 0..n {
        if deadline.is_some_and(|d| std::time::Instant::now() >= d) {
            break;
        }
        let base = &corpus[rng.random_range(0..corpus.len())];
        let input = if i < corpus.len() as u64 {
            corpus[i as usize].clone()
        } else if target == Target::Mp4Container {
            mp4::mutate(&mut rng, base)
        } else {
            mutate(&mut rng, base)
        };
        stats.inputs += 1;
        match catch_unwind(AssertUnwindSafe(|| feed(target, &input, &ctx))) {
            Ok(Ok(true)) => {
                stats.accepted += 1;
                if input != *base {
                    stats.accepted_mutations += 1;
                }
            }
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
    stats.caught = ctx.mp4.caught.get();
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CI smoke run: a few hundred inputs per target (fewer for the 2 MB checkpoint model),
    /// no panic, and the seeds accepted.
    #[test]
    fn smoke_every_target() {
        for target in Target::ALL {
            let inputs = if target == Target::CheckpointModel {
                40
            } else {
                300
            };
            let stats = run(target, inputs, 1, |_| {}).unwrap();
            assert_eq!(stats.panics, 0, "{}: {:?}", target.name(), stats.first_panic);
            if matches!(target, Target::CheckpointModel | Target::ForestModel) {
                assert_eq!(
                    stats.accepted_mutations,
                    0,
                    "{}: a damaged file loaded",
                    target.name()
                );
            }
            assert!(
                stats.accepted >= 1,
                "{}: the seed inputs must parse",
                target.name()
            );
        }
    }

    /// The MP4 smoke run: a few thousand containers, the crafted seeds among them (refused),
    /// no panic, none caught at the boundary either.
    #[test]
    fn smoke_mp4_container() {
        let stats = run(Target::Mp4Container, 3000, 2, |_| {}).unwrap();
        assert_eq!(stats.inputs, 3000);
        assert_eq!(stats.panics, 0, "{:?}", stats.first_panic);
        assert_eq!(stats.caught, 0, "panics of the mp4 crate caught at the boundary");
        assert!(stats.accepted >= 1 && stats.accepted < stats.inputs, "{stats:?}");
    }
}
