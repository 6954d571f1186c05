//! The `mp4-container` target: MP4 files built from a valid small H.264 video and the two hostile
//! files of issue #23 (empty and overflowing `stts`), mutated with the generic byte mutations and
//! with box-aware ones — a box's size set to a boundary value, a box duplicated or dropped (its
//! parents resized, or not), a 32-bit field of the sample tables overwritten with a boundary
//! value. Each input is opened by `vidloc_frames::video::H264Track` (the container and its
//! sample tables) and every sample read; every 32nd input that opens is also decoded to the end
//! through `open_mp4`, as `vidloc predict` reads it.
//!
//! A panic of the `mp4` crate caught at vidloc's boundary is no panic for the user (it becomes an
//! error), but it is one the validation did not pre-empt: such inputs are counted apart
//! ([`crate::Stats::caught`]).

use std::cell::Cell;
use std::path::Path;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use vidloc_frames::video::{self, H264Track, boxes};

/// The valid seed and the two crafted files (a seed that cannot be built is left out; the
/// harness then fails on "the seeds must parse").
pub(crate) fn seeds(dir: &Path) -> Vec<Vec<u8>> {
    let path = dir.join("seed.mp4");
    let frames: Vec<_> = (0..4)
        .map(|i| vidloc_data::image::RgbImage {
            width: 16,
            height: 16,
            data: (0..16 * 16 * 3).map(|k| ((k * 7 + i * 40) % 251) as u8).collect(),
        })
        .collect();
    let Ok(valid) = video::write_mp4(&path, &frames, 10.0)
        .and_then(|()| std::fs::read(&path).map_err(|e| vidloc_data::DataError::io(&path, e)))
    else {
        return Vec::new();
    };
    let mut seeds = vec![valid.clone()];
    seeds.extend(boxes::empty_stts(&valid));
    seeds.extend(boxes::overflowing_stts(&valid));
    seeds
}

const BOUNDARY: [u32; 9] = [0, 1, 2, 7, 8, 0x7FFF_FFFF, 0x8000_0000, 0xFFFF_FFFE, 0xFFFF_FFFF];

fn boundary(rng: &mut ChaCha8Rng, len: usize) -> u32 {
    match rng.random_range(0..4) {
        0 => len as u32,
        1 => rng.random(),
        _ => BOUNDARY[rng.random_range(0..BOUNDARY.len())],
    }
}

/// One mutation of `seed`: the generic mutations half of the time, else a box-aware one.
pub(crate) fn mutate(rng: &mut ChaCha8Rng, seed: &[u8]) -> Vec<u8> {
    if rng.random_bool(0.5) {
        return crate::mutate(rng, seed);
    }
    let mut v = seed.to_vec();
    for _ in 0..rng.random_range(1..=3) {
        let all = boxes::boxes(&v);
        if all.is_empty() {
            return crate::mutate(rng, &v);
        }
        let b = all[rng.random_range(0..all.len())].clone();
        match rng.random_range(0..5) {
            0 => {
                // The box's size field.
                let size = boundary(rng, b.range.len());
                v[b.range.start..b.range.start + 4].copy_from_slice(&size.to_be_bytes());
            }
            1 => {
                // A 32-bit field inside the box (sample tables: counts, sizes, offsets).
                if b.range.len() >= 16 {
                    let at = b.range.start + 8 + 4 * rng.random_range(0..(b.range.len() - 12) / 4);
                    let value = boundary(rng, v.len());
                    v[at..at + 4].copy_from_slice(&value.to_be_bytes());
                }
            }
            2 => {
                // The box twice, its parents resized.
                let body = v[b.range.clone()].to_vec();
                if let Some(parent) = b
                    .parents
                    .last()
                    .and_then(|&p| all.iter().find(|x| x.range.start == p))
                {
                    let mut payload = v[parent.range.start + 8..parent.range.end].to_vec();
                    let at = b.range.end - parent.range.start - 8;
                    payload.splice(at..at, body);
                    if let Some(out) = boxes::with_payload(&v, parent, &payload) {
                        v = out;
                    }
                } else {
                    v.splice(b.range.end..b.range.end, body);
                }
            }
            3 => {
                // The box emptied, its parents resized (a table box without entries).
                let keep = if b.range.len() >= 16 { 8 } else { 0 };
                let payload = vec![0u8; keep];
                if let Some(out) = boxes::with_payload(&v, &b, &payload) {
                    v = out;
                }
            }
            _ => {
                // The box dropped, the parents' sizes left as they were.
                v.drain(b.range.clone());
            }
        }
    }
    v
}

/// What the target keeps between inputs.
#[derive(Default)]
pub(crate) struct Mp4State {
    /// Inputs that opened so far (every 32nd is decoded).
    opened: Cell<u64>,
    /// Inputs whose error was a panic of the `mp4` crate caught at vidloc's boundary.
    pub(crate) caught: Cell<u64>,
}

/// Opens `input` as an MP4 file and reads all its samples (and every 32nd one that opens: decodes
/// all its frames); `Ok(true)` when everything read.
pub(crate) fn feed(dir: &Path, input: &[u8], state: &Mp4State) -> std::io::Result<bool> {
    let path = dir.join("fuzz.mp4");
    std::fs::write(&path, input)?;
    let note = |e: &vidloc_data::DataError| {
        if e.to_string().contains(video::PANICKED) {
            state.caught.set(state.caught.get() + 1);
        }
    };
    let mut track = match H264Track::open(&path) {
        Ok(t) => t,
        Err(e) => {
            note(&e);
            return Ok(false);
        }
    };
    let _ = track.presentation_times();
    for i in 0..track.len() {
        if track.annex_b(i).is_err() {
            return Ok(false);
        }
    }
    let opened = state.opened.get() + 1;
    state.opened.set(opened);
    if opened % 32 == 1 {
        match video::open_mp4(&path) {
            Ok(source) => {
                for frame in source {
                    if frame.is_err() {
                        return Ok(false);
                    }
                }
            }
            Err(e) => {
                note(&e);
                return Ok(false);
            }
        }
    }
    Ok(true)
}
