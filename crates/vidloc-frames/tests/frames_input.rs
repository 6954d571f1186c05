//! `frames::open` on a single image file: one frame, whether the file has an image extension or
//! only an image's first bytes; a list file is still a list.

use vidloc_frames::{self as frames, SourceKind, SourceOptions};

fn png(path: &std::path::Path, w: u32, h: u32) {
    image::RgbImage::from_fn(w, h, |x, y| image::Rgb([(x * 9) as u8, (y * 7) as u8, 50]))
        .save_with_format(path, image::ImageFormat::Png)
        .unwrap();
}

#[test]
fn a_single_image_is_a_one_frame_input() {
    let dir = tempfile::tempdir().unwrap();
    let named = dir.path().join("shot.png");
    png(&named, 12, 10);
    let bare = dir.path().join("shot-without-extension");
    std::fs::copy(&named, &bare).unwrap();
    for path in [&named, &bare] {
        let source = frames::open(path, &SourceOptions::default()).unwrap();
        assert_eq!(source.kind, SourceKind::Image);
        assert_eq!(source.len(), Some(1));
        let frames: Vec<_> = source.map(|f| f.unwrap()).collect();
        assert_eq!(frames.len(), 1);
        let rgb = frames[0].rgb.as_ref().unwrap();
        assert_eq!((rgb.width, rgb.height, frames[0].timestamp), (12, 10, 0.0));
        assert!(frames[0].name.contains("shot"), "{}", frames[0].name);
    }
    // A list naming the image is still a list.
    let list = dir.path().join("frames.txt");
    std::fs::write(&list, "shot.png\nshot.png\n").unwrap();
    let source = frames::open(&list, &SourceOptions::default()).unwrap();
    assert_eq!((source.kind, source.len()), (SourceKind::List, Some(2)));
}

#[test]
fn a_broken_single_image_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("half.png");
    png(&path, 12, 10);
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let mut source = frames::open(&path, &SourceOptions::default()).unwrap();
    let e = source.next().unwrap().unwrap_err().to_string();
    assert!(e.contains("half.png") && e.contains("truncated"), "{e}");
}
