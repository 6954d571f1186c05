//! Frames without ground truth, for applying a trained model: what `vidloc predict` reads. A crate
//! of its own above the dataset readers (it opens dataset sequences too) and below the networks
//! that consume it, so that the MP4 demuxer and the H.264 decoder build only where video is read.
//!
//! [`open`] turns an input into a [`FrameSource`], an iterator of decoded [`SourceFrame`]s in
//! time order. Inputs:
//!
//! * **`-`**: a live stream on standard input ([`stream`]): concatenated PNG or JPEG files (what
//!   `ffmpeg -f image2pipe` writes), or raw 8-bit RGB frames of [`SourceOptions::raw`] pixels.
//! * **A dataset sequence directory** (7-Scenes `seq-NN` inside its scene, a TUM RGB-D
//!   sequence, a Cambridge `seqN` inside its scene), or a dataset root holding exactly one
//!   sequence: the frames of that sequence as [`vidloc_data::Dataset::open`] reads them, with their
//!   ground truth ([`FrameSource::sequence`]) and timestamps.
//! * **A folder of images**: every `.png`/`.jpg`/`.jpeg` file, sorted by file name. **Colour +
//!   depth naming rule**: a file whose stem ends in `.depth`, `_depth` or `-depth` is a depth
//!   image (16-bit PNG); it pairs with the colour image whose stem is the same with `.color`,
//!   `_color`, `-color`, `.rgb`, `_rgb`, `-rgb` or nothing in place of the depth suffix
//!   (`frame-000001.color.png` + `frame-000001.depth.png`, `0001_rgb.png` + `0001_depth.png`,
//!   `0001.jpg` + `0001_depth.png`). A depth image without its colour image is an error.
//! * **An image file** (PNG or JPEG, by extension or by its first bytes): one frame.
//! * **A video file** (`.mp4`, `.m4v`, `.mov`): its H.264 track, decoded in process
//!   ([`video`], cargo feature `video`), timestamps from the container.
//! * **A list file** (any other file): one frame per line, `path` or `timestamp path` (TUM
//!   `rgb.txt`), optionally `timestamp path depth_path`; relative paths are relative to the
//!   list's directory; blank lines and `#` comments are skipped.
//!
//! Timestamps: from the list or the dataset when they have them; otherwise from a timestamps
//! file ([`SourceOptions::timestamps`]: one number of seconds per line, one line per frame),
//! else `index / fps` ([`SourceOptions::fps`], default 30).
//!
//! Errors name the file (and line) and the problem; a stream's errors name the frame.

#![cfg_attr(not(test), deny(clippy::unwrap_used))]

mod files;
pub mod stream;
#[cfg(feature = "video")]
pub mod video;

use std::path::{Path, PathBuf};

use vidloc_geometry::CamToWorld;

use vidloc_data::image::{DepthImage, RgbImage};
use vidloc_data::{DataError, Sequence};

pub use files::{FileFrame, is_image_file, pair_folder};

/// Frames per second assumed when nothing says otherwise.
pub const DEFAULT_FPS: f64 = 30.0;

/// One decoded frame of a source.
#[derive(Debug, Clone, PartialEq)]
pub struct SourceFrame {
    /// Position in the source, from 0.
    pub index: usize,
    /// Seconds.
    pub timestamp: f64,
    /// Where it came from: the colour file, or `stdin frame N`.
    pub name: String,
    pub rgb: Option<RgbImage>,
    /// Depth in metres, where the source has depth.
    pub depth: Option<DepthImage>,
    /// Ground truth, for frames of a dataset sequence.
    pub truth: Option<CamToWorld>,
}

/// How an input is read.
#[derive(Debug, Clone, PartialEq)]
pub struct SourceOptions {
    /// Frame rate for sources without timestamps.
    pub fps: Option<f64>,
    /// A file of timestamps (seconds, one per line and frame) for sources without them.
    pub timestamps: Option<PathBuf>,
    /// Raw RGB frames of `width × height` on standard input instead of PNG/JPEG.
    pub raw: Option<(u32, u32)>,
    /// Depth PNG units per metre for folders and lists (default 1000: millimetres; TUM: 5000).
    pub depth_units_per_metre: f64,
    /// Whether depth images are decoded (skip them for colour-only models).
    pub load_depth: bool,
    /// Whether colour images are decoded (skip them for depth-only models).
    pub load_color: bool,
    /// The camera the frames were taken with, where it is not a pinhole: a trained run's
    /// `lens.json` (the lens of the data it was trained on). Frames of a folder, list, video or
    /// standard input whose aspect ratio is the camera's are undistorted with it, as training
    /// undistorted its frames; frames of another aspect ratio come from another camera (or
    /// orientation) and are used as they are. A dataset sequence uses its own lens.
    pub lens: Option<vidloc_data::lens::CameraLens>,
}

impl Default for SourceOptions {
    fn default() -> Self {
        SourceOptions {
            fps: None,
            timestamps: None,
            raw: None,
            depth_units_per_metre: 1000.0,
            load_depth: true,
            load_color: true,
            lens: None,
        }
    }
}

/// What kind of input a source reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SourceKind {
    Stdin,
    Sequence,
    Folder,
    /// One PNG or JPEG file: a single frame.
    Image,
    List,
    Video,
}

/// Decoded frames in time order.
pub struct FrameSource {
    pub kind: SourceKind,
    /// A one-line description for logs (`folder frames/ (120 images)`).
    pub description: String,
    /// The dataset sequence read, with its ground truth (sequence sources only).
    pub sequence: Option<Sequence>,
    frames: Box<dyn Iterator<Item = Result<SourceFrame, DataError>> + Send>,
    len: Option<usize>,
}

impl FrameSource {
    /// The number of frames, when known in advance (files; not a stream).
    pub fn len(&self) -> Option<usize> {
        self.len
    }

    /// Whether the source is known to have no frames.
    pub fn is_empty(&self) -> bool {
        self.len == Some(0)
    }
}

impl Iterator for FrameSource {
    type Item = Result<SourceFrame, DataError>;
    fn next(&mut self) -> Option<Self::Item> {
        self.frames.next()
    }
}

/// Opens `input` (`-` for standard input) as described in the module documentation, its frames
/// undistorted with [`SourceOptions::lens`] where that applies.
pub fn open(input: &Path, options: &SourceOptions) -> Result<FrameSource, DataError> {
    let source = open_as_is(input, options)?;
    Ok(match options.lens {
        Some(lens) if source.kind != SourceKind::Sequence => source.undistorted(lens),
        _ => source,
    })
}

impl FrameSource {
    /// The same frames, undistorted with `lens` where their aspect ratio is the lens camera's.
    fn undistorted(mut self, lens: vidloc_data::lens::CameraLens) -> FrameSource {
        let frames = std::mem::replace(&mut self.frames, Box::new(std::iter::empty()));
        self.frames = Box::new(frames.map(move |frame| {
            frame.map(|mut f| {
                f.rgb = f.rgb.take().map(|img| lens.undistort_rgb_if_fits(img));
                f.depth = f.depth.take().map(|img| lens.undistort_depth_if_fits(img));
                f
            })
        }));
        self.description = format!(
            "{}, undistorted with the run's {} lens",
            self.description,
            lens.distortion.model_name()
        );
        self
    }
}

fn open_as_is(input: &Path, options: &SourceOptions) -> Result<FrameSource, DataError> {
    if input == Path::new("-") {
        let reader = std::io::BufReader::new(std::io::stdin());
        return stream::from_reader(reader, options);
    }
    if input.is_dir() {
        if let Some(seq) = files::dataset_sequence(input)? {
            return files::sequence_source(seq.0, seq.1, options);
        }
        let frames = files::folder_frames(input, options)?;
        let description = format!("folder {} ({} images)", input.display(), frames.len());
        return Ok(files::file_source(
            SourceKind::Folder,
            description,
            frames,
            options,
            None,
        ));
    }
    if !input.exists() {
        return Err(DataError::file(input, "no such file or directory"));
    }
    if is_video(input) {
        #[cfg(feature = "video")]
        return video::open_mp4(input);
        #[cfg(not(feature = "video"))]
        return Err(DataError::file(
            input,
            "vidloc was built without video support (cargo feature `video` of vidloc-data)",
        ));
    }
    if files::is_single_image(input) {
        let frames = files::single_image_frames(input, options)?;
        let description = format!("image {}", input.display());
        return Ok(files::file_source(
            SourceKind::Image,
            description,
            frames,
            options,
            None,
        ));
    }
    let frames = files::list_frames(input, options)?;
    let description = format!("list {} ({} frames)", input.display(), frames.len());
    Ok(files::file_source(
        SourceKind::List,
        description,
        frames,
        options,
        None,
    ))
}

/// Whether `path` names an MP4-family video (`.mp4`, `.m4v`, `.mov`).
pub fn is_video(path: &Path) -> bool {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    matches!(ext.as_deref(), Some("mp4" | "m4v" | "mov"))
}

/// The timestamps of `n` frames without their own: from `options.timestamps`, else
/// `index / fps`.
pub fn timestamps_for(n: usize, options: &SourceOptions) -> Result<Vec<f64>, DataError> {
    let Some(path) = &options.timestamps else {
        let fps = fps(options)?;
        return Ok((0..n).map(|i| i as f64 / fps).collect());
    };
    let text = vidloc_data::text::read_to_string(path)?;
    let stamps: Vec<f64> = vidloc_data::text::content_lines(&text, true)
        .map(|(line, field)| vidloc_data::text::parse_finite(path, line, field, "timestamp"))
        .collect::<Result<_, _>>()?;
    if stamps.len() != n {
        return Err(DataError::file(
            path,
            format!("{} timestamps for {n} frames", stamps.len()),
        ));
    }
    if let Some(i) = stamps.windows(2).position(|w| w[1] <= w[0]) {
        return Err(DataError::file(
            path,
            format!(
                "timestamps must increase: entry {} ({}) follows {}",
                i + 2,
                stamps[i + 1],
                stamps[i]
            ),
        ));
    }
    Ok(stamps)
}

/// The frame rate of `options`, validated.
pub(crate) fn fps(options: &SourceOptions) -> Result<f64, DataError> {
    match options.fps {
        None => Ok(DEFAULT_FPS),
        Some(f) if f.is_finite() && f > 0.0 => Ok(f),
        Some(f) => Err(DataError::Clip {
            what: "--fps".into(),
            reason: format!("must be a positive frame rate, got {f}"),
        }),
    }
}
