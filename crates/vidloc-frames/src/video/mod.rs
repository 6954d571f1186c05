//! H.264 video in MP4 files — what phones record — decoded in process, and written (for tests
//! and for turning frames into a video).
//!
//! Why these dependencies: the `mp4` crate (pure Rust) demuxes the container, and the
//! `openh264` crate decodes H.264 with Cisco's OpenH264, **compiled from the source bundled in
//! the crate** by the C++ compiler cargo already uses — no system library, no download at build
//! or run time, nothing for a user to install. FFmpeg bindings would need FFmpeg's development
//! libraries on every machine (and CI); a pure-Rust H.264 decoder of comparable maturity does
//! not exist on crates.io. Other codecs (H.265/HEVC, VP9, AV1, …) are refused with an error
//! naming the codec and the `ffmpeg` command that turns the file into a stream `vidloc predict
//! --input -` reads.
//!
//! Decoding: the container is parsed and its sample tables validated first ([`demux`]: no
//! panic on a hostile file, see there); samples (length-prefixed NAL units) are rewritten to
//! Annex B (start codes), with the track's SPS and PPS in front of every sync sample, and fed to
//! the decoder in decode order; pictures come out in presentation order (the decoder reorders
//! B-frames). Timestamps are each picture's presentation time in seconds from the track's time
//! scale.

pub mod boxes;
mod demux;
mod guard;
mod seek_budget;
mod write;

use std::collections::VecDeque;
use std::path::Path;

use openh264::OpenH264API;
use openh264::decoder::{Decoder, DecoderConfig};
use openh264::formats::YUVSource;

use super::{FrameSource, SourceFrame, SourceKind};
use vidloc_data::DataError;
use vidloc_data::image::RgbImage;

pub use demux::H264Track;
pub use guard::PANICKED;
pub use write::write_mp4;

/// What to run instead for a video vidloc cannot decode.
fn ffmpeg_hint(path: &Path) -> String {
    format!(
        "convert it with `ffmpeg -i {} -f image2pipe -vcodec png - | vidloc predict ... --input -`",
        path.display()
    )
}

/// The H.264 track of an MP4 file, decoded frame by frame. The container and its sample tables
/// are checked here, before the first frame; a sample that turns out unreadable or undecodable
/// later ends the frames with an error naming the file and the sample.
pub fn open_mp4(path: &Path) -> Result<FrameSource, DataError> {
    let mut track = H264Track::open(path)?;
    let samples = track.len();
    let times = track.presentation_times();
    let mut decoder = Decoder::with_api_config(OpenH264API::from_source(), DecoderConfig::new())
        .map_err(|e| DataError::file(path, format!("cannot start the H.264 decoder: {e}")))?;
    let path_buf = path.to_path_buf();
    let description = format!("video {} (H.264, {samples} samples)", path.display());
    let mut next_sample = 0;
    let mut flushed = false;
    let mut pending: VecDeque<RgbImage> = VecDeque::new();
    let mut index = 0usize;
    let mut failed = false;
    let iter = std::iter::from_fn(move || {
        if failed {
            return None;
        }
        let fail = |reason: String| DataError::file(&path_buf, reason);
        while pending.is_empty() && !flushed {
            let result: Result<(), DataError> = (|| {
                if next_sample == samples {
                    for yuv in decoder
                        .flush_remaining()
                        .map_err(|e| fail(format!("H.264 decoder: {e}")))?
                    {
                        pending.push_back(to_rgb(&yuv));
                    }
                    flushed = true;
                    return Ok(());
                }
                let annex_b = track.annex_b(next_sample)?;
                next_sample += 1;
                if let Some(yuv) = decoder
                    .decode(&annex_b)
                    .map_err(|e| fail(format!("sample {next_sample}: H.264 decoder: {e}")))?
                {
                    pending.push_back(to_rgb(&yuv));
                }
                Ok(())
            })();
            if let Err(e) = result {
                failed = true;
                return Some(Err(e));
            }
        }
        let rgb = pending.pop_front()?;
        // Pictures come out in presentation order: the k-th one is shown at the k-th time.
        let timestamp = times
            .get(index)
            .copied()
            .unwrap_or(index as f64 / super::DEFAULT_FPS);
        let frame = SourceFrame {
            index,
            timestamp,
            name: format!("{} frame {index}", path_buf.display()),
            rgb: Some(rgb),
            depth: None,
            truth: None,
        };
        index += 1;
        Some(Ok(frame))
    });
    Ok(FrameSource {
        kind: SourceKind::Video,
        description,
        sequence: None,
        frames: Box::new(iter),
        len: Some(samples),
    })
}

fn to_rgb(yuv: &openh264::decoder::DecodedYUV<'_>) -> RgbImage {
    let (width, height) = yuv.dimensions();
    let mut data = vec![0; width * height * 3];
    yuv.write_rgb8(&mut data);
    RgbImage {
        width: width as u32,
        height: height as u32,
        data,
    }
}
