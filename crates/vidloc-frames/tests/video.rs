//! H.264 in MP4: frames encoded by `write_mp4` come back from `frames::open` in order, at their
//! times, close to the originals (H.264 is lossy: the test bounds the mean error); a video in
//! another codec or a file that is no MP4 is refused naming the file and what to do.

use vidloc_data::image::RgbImage;
use vidloc_frames::{self as frames, SourceOptions, video};

/// A smooth pattern moving one pixel per frame (what a codec keeps well).
fn frame(i: usize, w: u32, h: u32) -> RgbImage {
    let mut data = Vec::with_capacity((w * h * 3) as usize);
    for y in 0..h {
        for x in 0..w {
            let u = (x as f64 + i as f64) / w as f64;
            let v = y as f64 / h as f64;
            data.push((128.0 + 100.0 * (6.0 * u).sin()) as u8);
            data.push((128.0 + 100.0 * (4.0 * v).cos()) as u8);
            data.push((60.0 + 120.0 * u * v) as u8);
        }
    }
    RgbImage {
        width: w,
        height: h,
        data,
    }
}

#[test]
fn an_encoded_video_decodes_to_its_frames_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("walk.mp4");
    let (w, h, n) = (64, 48, 20);
    let originals: Vec<RgbImage> = (0..n).map(|i| frame(i, w, h)).collect();
    video::write_mp4(&path, &originals, 10.0).unwrap();
    assert!(std::fs::metadata(&path).unwrap().len() > 100);
    let source = frames::open(&path, &SourceOptions::default()).unwrap();
    assert_eq!(source.len(), Some(n));
    let decoded: Vec<_> = source.map(|f| f.unwrap()).collect();
    assert_eq!(decoded.len(), n, "every frame comes back");
    for (i, (f, o)) in decoded.iter().zip(&originals).enumerate() {
        assert_eq!(f.index, i);
        assert!(
            (f.timestamp - i as f64 * 0.1).abs() < 1e-9,
            "frame {i} at {}",
            f.timestamp
        );
        let rgb = f.rgb.as_ref().unwrap();
        assert_eq!((rgb.width, rgb.height), (w, h));
        let mean_abs: f64 = rgb
            .data
            .iter()
            .zip(&o.data)
            .map(|(a, b)| (*a as f64 - *b as f64).abs())
            .sum::<f64>()
            / rgb.data.len() as f64;
        assert!(
            mean_abs < 6.0,
            "frame {i}: mean |error| {mean_abs:.2} grey levels"
        );
        // Not a copy of a neighbour: closer to its own original than to the next one's.
        if i + 1 < n {
            let next = &originals[i + 1];
            let to_next: f64 = rgb
                .data
                .iter()
                .zip(&next.data)
                .map(|(a, b)| (*a as f64 - *b as f64).abs())
                .sum::<f64>()
                / rgb.data.len() as f64;
            assert!(
                mean_abs < to_next,
                "frame {i} decodes as itself ({mean_abs:.2} vs {to_next:.2})"
            );
        }
    }
}

#[test]
fn a_file_that_is_no_mp4_is_refused_with_a_way_out() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.mp4");
    std::fs::write(&path, b"not a video at all").unwrap();
    let e = frames::open(&path, &SourceOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("broken.mp4") && e.contains("ffmpeg"), "{e}");
}

#[test]
fn another_codec_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("phone.mp4");
    let mut buf = std::io::Cursor::new(Vec::new());
    let config = mp4::Mp4Config {
        major_brand: "isom".parse().unwrap(),
        minor_version: 0,
        compatible_brands: vec!["isom".parse().unwrap()],
        timescale: 1000,
    };
    let mut writer = mp4::Mp4Writer::write_start(&mut buf, &config).unwrap();
    writer
        .add_track(&mp4::TrackConfig {
            track_type: mp4::TrackType::Video,
            timescale: 1000,
            language: "und".into(),
            media_conf: mp4::MediaConfig::HevcConfig(mp4::HevcConfig {
                width: 64,
                height: 48,
            }),
        })
        .unwrap();
    let sample = mp4::Mp4Sample {
        start_time: 0,
        duration: 100,
        rendering_offset: 0,
        is_sync: true,
        bytes: vec![0, 0, 0, 2, 0x40, 0x01].into(),
    };
    writer.write_sample(1, &sample).unwrap();
    writer.write_end().unwrap();
    std::fs::write(&path, buf.into_inner()).unwrap();
    let e = frames::open(&path, &SourceOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("phone.mp4") && e.contains("H.265") || e.contains("hev1"),
        "{e}"
    );
    assert!(e.contains("H.264 only") && e.contains("ffmpeg"), "{e}");
}

/// A valid small MP4 (`n` frames of 32×24), its bytes.
fn valid_mp4(dir: &std::path::Path, n: usize) -> Vec<u8> {
    let path = dir.join("valid.mp4");
    let originals: Vec<RgbImage> = (0..n).map(|i| frame(i, 32, 24)).collect();
    video::write_mp4(&path, &originals, 10.0).unwrap();
    std::fs::read(&path).unwrap()
}

/// Opens `bytes` as `name` and reads every frame: the first error, as text (None when all read).
fn open_and_read_all(dir: &std::path::Path, name: &str, bytes: &[u8]) -> Option<String> {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    let source = match video::open_mp4(&path) {
        Ok(s) => s,
        Err(e) => return Some(e.to_string()),
    };
    for f in source {
        if let Err(e) = f {
            return Some(e.to_string());
        }
    }
    None
}

#[test]
fn an_empty_or_overflowing_stts_box_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let valid = valid_mp4(dir.path(), 6);
    assert_eq!(open_and_read_all(dir.path(), "ok.mp4", &valid), None);
    let cases = [
        (
            "empty-stts.mp4",
            video::boxes::empty_stts(&valid).unwrap(),
            "stts has no entries",
        ),
        (
            "overflowing-stts.mp4",
            video::boxes::overflowing_stts(&valid).unwrap(),
            "stts gives times for 4294967296 samples, stsz has 6",
        ),
    ];
    for (name, bytes, what) in cases {
        let e = open_and_read_all(dir.path(), name, &bytes).expect("refused");
        assert!(e.contains(name) && e.contains(what), "{e}");
        assert!(!e.contains('\n'), "one line: {e}");
    }
}

#[test]
fn sample_tables_that_disagree_with_the_file_are_refused_before_decoding() {
    use video::boxes::{find, with_payload};
    let dir = tempfile::tempdir().unwrap();
    let valid = valid_mp4(dir.path(), 4);
    let payload = |kind: &[u8; 4]| {
        let span = find(&valid, kind).unwrap();
        (valid[span.range.start + 8..span.range.end].to_vec(), span)
    };
    // stts covering one sample too many.
    let stts = video::boxes::with_stts(&valid, &[(5, 9000)]).unwrap();
    // A chunk offset past the end of the file.
    let (mut stco, span) = payload(b"stco");
    let last = stco.len() - 4;
    stco[last..].copy_from_slice(&(valid.len() as u32 - 2).to_be_bytes());
    let stco = with_payload(&valid, &span, &stco).unwrap();
    // No chunk-to-sample entries.
    let (_, span) = payload(b"stsc");
    let stsc = with_payload(&valid, &span, &[0, 0, 0, 0, 0, 0, 0, 0]).unwrap();
    // A constant sample size far larger than the file.
    let (mut stsz, span) = payload(b"stsz");
    stsz[4..8].copy_from_slice(&1_000_000u32.to_be_bytes());
    let stsz = with_payload(&valid, &span, &stsz).unwrap();
    for (name, bytes, what) in [
        ("stts.mp4", stts, "stts gives times for 5 samples, stsz has 4"),
        ("stco.mp4", stco, "lies outside the file"),
        ("stsc.mp4", stsc, "stsc has no entries"),
        ("stsz.mp4", stsz, "more bytes than the file"),
    ] {
        let path = dir.path().join(name);
        std::fs::write(&path, &bytes).unwrap();
        let e = video::open_mp4(&path).err().expect(name).to_string();
        assert!(e.contains(name) && e.contains(what), "{e}");
    }
}

#[test]
fn every_truncation_of_a_video_is_an_error_or_fewer_frames_never_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let valid = valid_mp4(dir.path(), 3);
    for cut in (0..valid.len()).step_by(7) {
        // Whatever the answer, it must come back (a panic fails the test).
        let _ = open_and_read_all(dir.path(), "cut.mp4", &valid[..cut]);
    }
}

#[test]
fn a_box_of_size_zero_inside_a_container_is_an_error_not_an_endless_loop() {
    // The mp4 crate's container loop seeks to `box start + size`: with size 0 it re-reads the
    // same header forever (found by the mp4-container fuzz target).
    let dir = tempfile::tempdir().unwrap();
    let valid = valid_mp4(dir.path(), 3);
    for kind in [b"vmhd", b"dinf", b"stts"] {
        let span = video::boxes::find(&valid, kind).unwrap();
        let mut bytes = valid.clone();
        bytes[span.range.start..span.range.start + 4].copy_from_slice(&[0, 0, 0, 0]);
        let dir = dir.path().to_path_buf();
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(open_and_read_all(&dir, "zero.mp4", &bytes));
        });
        let answer = rx
            .recv_timeout(std::time::Duration::from_secs(20))
            .expect("the parse ends");
        let e = answer.expect("refused");
        assert!(e.contains("zero.mp4") && e.contains("not a readable MP4"), "{e}");
    }
}

#[test]
fn the_crafted_files_do_make_the_mp4_crates_own_sample_reader_panic() {
    // What the tests above guard against is real: mp4 0.14's read_sample unwraps the stts lookup
    // (track.rs:553). Should a later mp4 release stop panicking, this test says so.
    let dir = tempfile::tempdir().unwrap();
    let valid = valid_mp4(dir.path(), 3);
    for bytes in [
        video::boxes::empty_stts(&valid).unwrap(),
        video::boxes::overflowing_stts(&valid).unwrap(),
    ] {
        let size = bytes.len() as u64;
        let mut reader = mp4::Mp4Reader::read_header(std::io::Cursor::new(bytes), size).unwrap();
        let panicked = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            for sample in 1..=3 {
                let _ = reader.read_sample(1, sample);
            }
        }))
        .is_err();
        assert!(panicked, "mp4's own reader panics on this file");
    }
}

#[test]
fn a_quicktime_meta_box_without_version_and_flags_still_reads() {
    // iPhone .mov files: `udta/meta` starts directly with its `hdlr` box, which the mp4 crate
    // reads by seeking 8 bytes back — one of the few backward seeks the reader allows.
    fn bx(kind: &[u8; 4], payload: &[u8]) -> Vec<u8> {
        [&((8 + payload.len()) as u32).to_be_bytes()[..], kind, payload].concat()
    }
    let dir = tempfile::tempdir().unwrap();
    let valid = valid_mp4(dir.path(), 3);
    let hdlr = bx(b"hdlr", &[&[0u8; 8][..], b"mdir", &[0u8; 12], b"\0"].concat());
    let udta = bx(b"udta", &bx(b"meta", &hdlr));
    let moov = video::boxes::find(&valid, b"moov").unwrap();
    let payload = [&valid[moov.range.start + 8..moov.range.end], &udta[..]].concat();
    let bytes = video::boxes::with_payload(&valid, &moov, &payload).unwrap();
    assert_eq!(open_and_read_all(dir.path(), "iphone.mov", &bytes), None);
}
