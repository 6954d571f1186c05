//! H.264 in MP4: frames encoded by `write_mp4` come back from `frames::open` in order, at their
//! times, close to the originals (H.264 is lossy: the test bounds the mean error); a video in
//! another codec or a file that is no MP4 is refused naming the file and what to do.

use vidloc_data::frames::{self, SourceOptions, video};
use vidloc_data::image::RgbImage;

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
