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
//! Decoding: samples (length-prefixed NAL units) are rewritten to Annex B (start codes), with
//! the track's SPS and PPS in front of every sync sample, and fed to the decoder in
//! decode order; pictures come out in presentation order (the decoder reorders B-frames).
//! Timestamps are each picture's presentation time in seconds from the track's time scale.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::io::{BufReader, Seek, Write};
use std::path::Path;

use openh264::OpenH264API;
use openh264::decoder::{Decoder, DecoderConfig};
use openh264::encoder::{Encoder, EncoderConfig, FrameType, RateControlMode};
use openh264::formats::{RgbSliceU8, YUVBuffer, YUVSource};

use super::{FrameSource, SourceFrame, SourceKind};
use crate::DataError;
use crate::image::RgbImage;

/// What to run instead for a video vidloc cannot decode.
fn ffmpeg_hint(path: &Path) -> String {
    format!(
        "convert it with `ffmpeg -i {} -f image2pipe -vcodec png - | vidloc predict ... --input -`",
        path.display()
    )
}

/// The H.264 track of an MP4 file, decoded frame by frame.
pub fn open_mp4(path: &Path) -> Result<FrameSource, DataError> {
    let file = std::fs::File::open(path).map_err(|e| DataError::io(path, e))?;
    let size = file.metadata().map_err(|e| DataError::io(path, e))?.len();
    let mut reader = mp4::Mp4Reader::read_header(BufReader::new(file), size).map_err(|e| {
        DataError::file(
            path,
            format!("not a readable MP4 file ({e}); {}", ffmpeg_hint(path)),
        )
    })?;
    let mut video: Vec<(u32, String)> = Vec::new();
    let mut h264 = None;
    for (id, track) in reader.tracks() {
        if !matches!(track.track_type(), Ok(mp4::TrackType::Video)) {
            continue;
        }
        match track.media_type() {
            Ok(mp4::MediaType::H264) => h264 = Some(*id),
            Ok(mp4::MediaType::H265) => video.push((*id, "H.265/HEVC".into())),
            Ok(mp4::MediaType::VP9) => video.push((*id, "VP9".into())),
            Ok(other) => video.push((*id, other.to_string())),
            Err(_) => video.push((*id, track.box_type().map_or("unknown".into(), |b| b.to_string()))),
        }
    }
    let Some(track_id) = h264 else {
        let codecs: Vec<&str> = video.iter().map(|(_, c)| c.as_str()).collect();
        let what = if codecs.is_empty() {
            "no video track".to_string()
        } else {
            format!("video in {} (vidloc decodes H.264 only)", codecs.join(", "))
        };
        return Err(DataError::file(path, format!("{what}; {}", ffmpeg_hint(path))));
    };
    let track = &reader.tracks()[&track_id];
    let timescale = track.timescale().max(1) as f64;
    let samples = track.sample_count();
    let avcc = &track
        .trak
        .mdia
        .minf
        .stbl
        .stsd
        .avc1
        .as_ref()
        .expect("an H.264 track has an avc1 entry")
        .avcc;
    let length_size = avcc.length_size_minus_one as usize + 1;
    let mut parameter_sets = Vec::new();
    for nal in avcc
        .sequence_parameter_sets
        .iter()
        .chain(&avcc.picture_parameter_sets)
    {
        parameter_sets.extend_from_slice(&[0, 0, 0, 1]);
        parameter_sets.extend_from_slice(&nal.bytes);
    }
    let mut decoder = Decoder::with_api_config(OpenH264API::from_source(), DecoderConfig::new())
        .map_err(|e| DataError::file(path, format!("cannot start the H.264 decoder: {e}")))?;
    let path_buf = path.to_path_buf();
    let description = format!("video {} (H.264, {samples} samples)", path.display());
    // Pictures come out in presentation order, so the k-th picture's time is the k-th smallest
    // presentation time: every earlier one was read before it came out.
    let mut times: BinaryHeap<Reverse<i64>> = BinaryHeap::with_capacity(samples as usize);
    let mut next_sample = 1;
    let mut flushed = false;
    let mut pending: std::collections::VecDeque<RgbImage> = Default::default();
    let mut index = 0usize;
    let mut failed = false;
    let iter = std::iter::from_fn(move || {
        if failed {
            return None;
        }
        let fail = |reason: String| DataError::file(&path_buf, reason);
        while pending.is_empty() && !flushed {
            let result: Result<(), DataError> = (|| {
                if next_sample > samples {
                    for yuv in decoder
                        .flush_remaining()
                        .map_err(|e| fail(format!("H.264 decoder: {e}")))?
                    {
                        pending.push_back(to_rgb(&yuv));
                    }
                    flushed = true;
                    return Ok(());
                }
                let sample = reader
                    .read_sample(track_id, next_sample)
                    .map_err(|e| fail(format!("sample {next_sample}: {e}")))?;
                let n = next_sample;
                next_sample += 1;
                let Some(sample) = sample else { return Ok(()) };
                times.push(Reverse(sample.start_time as i64 + sample.rendering_offset as i64));
                let mut annex_b = if sample.is_sync {
                    parameter_sets.clone()
                } else {
                    Vec::new()
                };
                to_annex_b(&sample.bytes, length_size, &mut annex_b)
                    .map_err(|e| fail(format!("sample {n}: {e}")))?;
                if let Some(yuv) = decoder
                    .decode(&annex_b)
                    .map_err(|e| fail(format!("sample {n}: H.264 decoder: {e}")))?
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
        let timestamp = times
            .pop()
            .map_or(index as f64 / super::DEFAULT_FPS, |Reverse(t)| {
                t as f64 / timescale
            });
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
        len: Some(samples as usize),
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

/// Appends the NAL units of an MP4 sample (each prefixed by its `length_size`-byte length) to
/// `out` in Annex B form (each prefixed by a start code).
fn to_annex_b(mut sample: &[u8], length_size: usize, out: &mut Vec<u8>) -> Result<(), String> {
    while !sample.is_empty() {
        if sample.len() < length_size {
            return Err("truncated NAL unit length".into());
        }
        let len = sample[..length_size]
            .iter()
            .fold(0usize, |n, &b| n << 8 | b as usize);
        sample = &sample[length_size..];
        if len > sample.len() {
            return Err(format!("NAL unit of {len} bytes overruns the sample"));
        }
        out.extend_from_slice(&[0, 0, 0, 1]);
        out.extend_from_slice(&sample[..len]);
        sample = &sample[len..];
    }
    Ok(())
}

/// The NAL units of an Annex B stream (start codes removed).
fn nal_units(stream: &[u8]) -> Vec<&[u8]> {
    let mut starts = Vec::new();
    let mut i = 0;
    while i + 3 <= stream.len() {
        if stream[i..i + 3] == [0, 0, 1] {
            starts.push(i + 3);
            i += 3;
        } else {
            i += 1;
        }
    }
    let mut units = Vec::with_capacity(starts.len());
    for (k, &s) in starts.iter().enumerate() {
        let mut end = starts.get(k + 1).map_or(stream.len(), |&n| n - 3);
        while end > s && stream[end - 1] == 0 {
            end -= 1; // the leading zero of a four-byte start code
        }
        units.push(&stream[s..end]);
    }
    units
}

/// Encodes `frames` (all of one even size) as H.264 (OpenH264, constant quality, every frame
/// kept) in an MP4 file at `fps` frames per second.
pub fn write_mp4(path: &Path, frames: &[RgbImage], fps: f64) -> Result<(), DataError> {
    let first = frames
        .first()
        .ok_or_else(|| DataError::file(path, "no frames to encode"))?;
    let (width, height) = (first.width, first.height);
    if width % 2 != 0 || height % 2 != 0 || width > u16::MAX as u32 || height > u16::MAX as u32 {
        return Err(DataError::file(
            path,
            format!("H.264 needs an even frame size, got {width}x{height}"),
        ));
    }
    let fail = |e: &dyn std::fmt::Display| DataError::file(path, format!("encoding H.264: {e}"));
    let config = EncoderConfig::new()
        .skip_frames(false)
        .rate_control_mode(RateControlMode::Quality)
        .max_frame_rate(openh264::encoder::FrameRate::from_hz(fps as f32));
    let mut encoder = Encoder::with_api_config(OpenH264API::from_source(), config).map_err(|e| fail(&e))?;
    let timescale = 90_000u32;
    let duration = (timescale as f64 / fps).round() as u32;
    let mut samples = Vec::with_capacity(frames.len());
    let (mut sps, mut pps) = (None, None);
    for (i, frame) in frames.iter().enumerate() {
        if (frame.width, frame.height) != (width, height) {
            return Err(DataError::file(
                path,
                format!(
                    "frame {i} is {}x{}, frame 0 {width}x{height}",
                    frame.width, frame.height
                ),
            ));
        }
        let yuv =
            YUVBuffer::from_rgb8_source(RgbSliceU8::new(&frame.data, (width as usize, height as usize)));
        debug_assert_eq!(yuv.dimensions(), (width as usize, height as usize));
        let bitstream = encoder.encode(&yuv).map_err(|e| fail(&e))?;
        let sync = matches!(bitstream.frame_type(), FrameType::IDR | FrameType::I);
        let annex_b = bitstream.to_vec();
        let mut bytes = Vec::with_capacity(annex_b.len());
        for nal in nal_units(&annex_b) {
            match nal.first().map(|b| b & 0x1F) {
                Some(7) => sps = Some(nal.to_vec()),
                Some(8) => pps = Some(nal.to_vec()),
                Some(_) => {
                    bytes.extend_from_slice(&(nal.len() as u32).to_be_bytes());
                    bytes.extend_from_slice(nal);
                }
                None => {}
            }
        }
        if bytes.is_empty() {
            return Err(fail(&format!("the encoder gave no picture for frame {i}")));
        }
        samples.push(mp4::Mp4Sample {
            start_time: i as u64 * duration as u64,
            duration,
            rendering_offset: 0,
            is_sync: sync,
            bytes: bytes.into(),
        });
    }
    let (Some(sps), Some(pps)) = (sps, pps) else {
        return Err(fail(&"the encoder wrote no SPS/PPS"));
    };
    crate::atomic::write_atomic(path, |w| {
        let mut buffer = std::io::Cursor::new(Vec::new());
        write_container(&mut buffer, width, height, sps, pps, timescale, &samples)
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        w.write_all(&buffer.into_inner())
    })
}

fn write_container<W: Write + Seek>(
    writer: W,
    width: u32,
    height: u32,
    sps: Vec<u8>,
    pps: Vec<u8>,
    timescale: u32,
    samples: &[mp4::Mp4Sample],
) -> mp4::Result<()> {
    let config = mp4::Mp4Config {
        major_brand: str::parse("isom").expect("a four-character code"),
        minor_version: 512,
        compatible_brands: ["isom", "iso2", "avc1", "mp41"]
            .iter()
            .map(|b| str::parse(b).expect("a four-character code"))
            .collect(),
        timescale,
    };
    let mut mp4 = mp4::Mp4Writer::write_start(writer, &config)?;
    mp4.add_track(&mp4::TrackConfig {
        track_type: mp4::TrackType::Video,
        timescale,
        language: "und".into(),
        media_conf: mp4::MediaConfig::AvcConfig(mp4::AvcConfig {
            width: width as u16,
            height: height as u16,
            seq_param_set: sps,
            pic_param_set: pps,
        }),
    })?;
    for s in samples {
        mp4.write_sample(1, s)?;
    }
    mp4.write_end()
}
