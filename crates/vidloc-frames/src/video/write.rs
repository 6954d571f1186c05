//! Writing frames as H.264 in an MP4 file (OpenH264's encoder, the `mp4` crate's writer): for
//! tests, and for turning frames into a video.

use std::io::{Seek, Write};
use std::path::Path;

use openh264::OpenH264API;
use openh264::encoder::{Encoder, EncoderConfig, FrameType, RateControlMode};
use openh264::formats::{RgbSliceU8, YUVBuffer, YUVSource};

use vidloc_data::DataError;
use vidloc_data::image::RgbImage;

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
    vidloc_data::atomic::write_atomic(path, |w| {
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
