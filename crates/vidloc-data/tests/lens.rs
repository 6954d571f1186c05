//! Lens distortion against OpenCV (golden numbers of `tests/golden/undistort_golden.py`), the
//! models of COLMAP's `cameras.txt` and of `transforms.json`, and frames of a distorted dataset
//! decoded undistorted, everywhere frames are decoded.

use std::path::{Path, PathBuf};

use serde_json::Value;
use vidloc_cache::{CacheKey, CacheStatus, FrameStore};
use vidloc_data::colmap::{colmap_distortion, read_camera_models};
use vidloc_data::image::{DepthImage, InputMode, RgbImage, StoreSpec, load_rgb};
use vidloc_data::lens::{CameraLens, Distortion, Undistorter};
use vidloc_data::sevenscenes::write_color_png;
use vidloc_data::summary::summarize;
use vidloc_data::{Dataset, Intrinsics, Split};
use vidloc_frames::{SourceOptions, open};

fn golden() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/undistort_golden.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn num(v: &Value, key: &str) -> f64 {
    v.get(key).and_then(Value::as_f64).unwrap_or(0.0)
}

fn points(v: &Value) -> Vec<[f64; 2]> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
        .collect()
}

/// The Rust model of a golden case (`params` as COLMAP / nerfstudio name them).
fn model(name: &str, p: &Value) -> Distortion {
    match name {
        "SIMPLE_RADIAL" => Distortion::SimpleRadial { k: num(p, "k") },
        "RADIAL" => Distortion::Radial {
            k1: num(p, "k1"),
            k2: num(p, "k2"),
        },
        "OPENCV" => Distortion::OpenCv {
            k1: num(p, "k1"),
            k2: num(p, "k2"),
            p1: num(p, "p1"),
            p2: num(p, "p2"),
            k3: num(p, "k3"),
        },
        "FULL_OPENCV" => Distortion::FullOpenCv {
            k1: num(p, "k1"),
            k2: num(p, "k2"),
            p1: num(p, "p1"),
            p2: num(p, "p2"),
            k3: num(p, "k3"),
            k4: num(p, "k4"),
            k5: num(p, "k5"),
            k6: num(p, "k6"),
        },
        "OPENCV_FISHEYE" => Distortion::Fisheye {
            k1: num(p, "k1"),
            k2: num(p, "k2"),
            k3: num(p, "k3"),
            k4: num(p, "k4"),
        },
        other => panic!("no model {other}"),
    }
}

fn assert_close(what: &str, got: [f64; 2], want: [f64; 2], tol: f64) {
    let err = (got[0] - want[0]).abs().max((got[1] - want[1]).abs());
    assert!(err <= tol, "{what}: got {got:?}, OpenCV {want:?} (error {err:e})");
}

#[test]
fn points_match_opencv_for_every_model() {
    let g = golden();
    let models = g["models"].as_object().unwrap();
    assert_eq!(models.len(), 5);
    for (name, case) in models {
        let d = model(name, &case["params"]);
        assert_eq!(d.model_name(), name);
        let input = points(&case["points"]);
        for (i, (p, want)) in input.iter().zip(points(&case["distorted"])).enumerate() {
            assert_close(&format!("{name} distort #{i}"), d.distort(*p), want, 1e-9);
        }
        for (i, (p, want)) in input.iter().zip(points(&case["undistorted"])).enumerate() {
            let got = d.undistort(*p).unwrap();
            assert_close(&format!("{name} undistort #{i}"), got, want, 1e-9);
            // And it is the inverse of the distortion.
            assert_close(&format!("{name} round trip #{i}"), d.distort(got), *p, 1e-9);
        }
        if let Some(five) = case.get("undistorted_5_iterations") {
            // cv2.undistortPoints' default: exactly five fixed-point iterations.
            for (i, (p, want)) in input.iter().zip(points(five)).enumerate() {
                let got = d.undistort_iterations(*p, 5);
                assert_close(&format!("{name} 5 iterations #{i}"), got, want, 1e-12);
            }
        }
        if let Some(default) = case.get("undistorted_default") {
            for (i, (p, want)) in input.iter().zip(points(default)).enumerate() {
                assert_close(
                    &format!("{name} fisheye default #{i}"),
                    d.undistort(*p).unwrap(),
                    want,
                    1e-6,
                );
            }
        }
    }
}

/// The golden image cases: (distortion, camera, source image, case).
fn image_cases() -> Vec<(Distortion, Intrinsics, RgbImage, Value)> {
    let g = golden();
    let img = &g["image"];
    let (w, h) = (
        img["width"].as_u64().unwrap() as u32,
        img["height"].as_u64().unwrap() as u32,
    );
    let k = &img["intrinsics"];
    let k = Intrinsics {
        fx: num(k, "fx"),
        fy: num(k, "fy"),
        cx: num(k, "cx"),
        cy: num(k, "cy"),
        width: w,
        height: h,
    };
    let source = RgbImage {
        width: w,
        height: h,
        data: bytes(&img["source_rgb"]),
    };
    img["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let d = model(c["model"].as_str().unwrap(), &c["params"]);
            (d, k, source.clone(), c.clone())
        })
        .collect()
}

fn bytes(v: &Value) -> Vec<u8> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as u8)
        .collect()
}

/// Largest difference in grey levels, and how many samples differ at all.
fn compare(a: &[u8], b: &[u8]) -> (u8, usize) {
    assert_eq!(a.len(), b.len());
    let diffs = a.iter().zip(b).map(|(x, y)| x.abs_diff(*y));
    (diffs.clone().max().unwrap_or(0), diffs.filter(|d| *d > 0).count())
}

#[test]
fn undistortion_map_matches_cv2_init_undistort_rectify_map() {
    for (d, k, _, case) in image_cases() {
        let table = Undistorter::new(&d, &k);
        assert_eq!(table.size(), (k.width, k.height));
        for s in case["map"].as_array().unwrap() {
            let (u, v) = (s[0].as_u64().unwrap() as u32, s[1].as_u64().unwrap() as u32);
            let got = table.source(u, v).unwrap();
            let want = [s[2].as_f64().unwrap(), s[3].as_f64().unwrap()];
            assert_close(
                &format!("{} map at ({u}, {v})", d.model_name()),
                [got[0] as f64, got[1] as f64],
                want,
                1e-4,
            );
        }
    }
}

#[test]
fn undistorted_image_matches_cv2_undistort_within_one_grey_level() {
    for (d, k, source, case) in image_cases() {
        let want = bytes(&case["undistorted_rgb"]);
        let got = Undistorter::new(&d, &k).rgb(&source).unwrap();
        let (max, differing) = compare(&got.data, &want);
        // Both sample at 1/32 pixel; OpenCV's weights are 15-bit fixed point, ours floats, so
        // a sample may round to the neighbouring level.
        assert!(
            max <= 1,
            "{}: max difference {max} ({differing} samples differ)",
            d.model_name()
        );
        // The pincushion case leaves its corners without a source: black, as OpenCV.
        if d.model_name() == "OPENCV" {
            assert_eq!(&got.data[..3], &[0, 0, 0]);
            assert_eq!(&want[..3], &[0, 0, 0]);
        }
        // And through a shared table of the camera.
        let lens = CameraLens {
            intrinsics: k,
            distortion: d,
        };
        assert_eq!(lens.undistort_rgb(&source), got);
        assert!(std::sync::Arc::ptr_eq(
            &lens.undistorter(k.width, k.height),
            &lens.undistorter(k.width, k.height)
        ));
    }
}

#[test]
fn undistorted_depth_matches_cv2_remap_nearest() {
    let g = golden();
    let depth: Vec<f32> = g["image"]["source_depth"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap() as f32)
        .collect();
    for (d, k, _, case) in image_cases() {
        let img = DepthImage {
            width: k.width,
            height: k.height,
            data: depth.clone(),
        };
        let got = Undistorter::new(&d, &k).depth(&img).unwrap();
        let want: Vec<f32> = case["undistorted_depth"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap() as f32)
            .collect();
        assert_eq!(got.data, want, "{}", d.model_name());
    }
}

#[test]
fn a_table_refuses_an_image_of_another_size() {
    let (d, k, _, _) = image_cases().remove(0);
    let e = Undistorter::new(&d, &k)
        .rgb(&RgbImage {
            width: 4,
            height: 3,
            data: vec![0; 36],
        })
        .unwrap_err();
    assert_eq!(e.to_string(), "image is 4x3, the undistortion table is for 32x24");
}

#[test]
fn every_colmap_model_line_is_parsed() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("cameras.txt");
    std::fs::write(
        &path,
        "# CAMERA_ID MODEL WIDTH HEIGHT PARAMS\n\
         1 SIMPLE_PINHOLE 64 48 50 32 24\n\
         2 PINHOLE 64 48 50 51 32 24\n\
         3 SIMPLE_RADIAL 64 48 50 32 24 -0.1\n\
         4 RADIAL 64 48 50 32 24 -0.1 0.02\n\
         5 OPENCV 64 48 50 51 32 24 -0.1 0.02 0.001 -0.002\n\
         6 FULL_OPENCV 64 48 50 51 32 24 -0.1 0.02 0.001 -0.002 0.003 0.1 0.01 0.001\n\
         7 OPENCV_FISHEYE 64 48 50 51 32 24 0.1 -0.02 0.003 -0.0004\n\
         8 SIMPLE_RADIAL_FISHEYE 64 48 50 32 24 0.1\n\
         9 RADIAL_FISHEYE 64 48 50 32 24 0.1 -0.02\n\
         10 OPENCV 64 48 50 51 32 24 0 0 0 0\n\
         11 FOV 64 48 50 51 32 24 0\n",
    )
    .unwrap();
    let cams = read_camera_models(&path).unwrap();
    let d = |id: u64| cams[&id].distortion;
    assert_eq!((d(1), d(2)), (None, None));
    let k = cams[&2].intrinsics;
    assert_eq!(
        (k.fx, k.fy, k.cx, k.cy, k.width, k.height),
        (50.0, 51.0, 32.0, 24.0, 64, 48)
    );
    assert_eq!(d(3), Some(Distortion::SimpleRadial { k: -0.1 }));
    assert_eq!(cams[&3].intrinsics.fy, 50.0);
    assert_eq!(d(4), Some(Distortion::Radial { k1: -0.1, k2: 0.02 }));
    assert_eq!(
        d(5),
        Some(Distortion::OpenCv {
            k1: -0.1,
            k2: 0.02,
            p1: 0.001,
            p2: -0.002,
            k3: 0.0
        })
    );
    assert_eq!(
        d(6),
        Some(Distortion::FullOpenCv {
            k1: -0.1,
            k2: 0.02,
            p1: 0.001,
            p2: -0.002,
            k3: 0.003,
            k4: 0.1,
            k5: 0.01,
            k6: 0.001
        })
    );
    assert_eq!(
        d(7),
        Some(Distortion::Fisheye {
            k1: 0.1,
            k2: -0.02,
            k3: 0.003,
            k4: -0.0004
        })
    );
    let fisheye = |k1, k2| {
        Some(Distortion::Fisheye {
            k1,
            k2,
            k3: 0.0,
            k4: 0.0,
        })
    };
    assert_eq!((d(8), d(9)), (fisheye(0.1, 0.0), fisheye(0.1, -0.02)));
    assert_eq!((d(10), d(11)), (None, None), "all-zero terms are pinhole");
    assert_eq!(cams[&6].line, 7);
    assert_eq!(cams[&6].model, "FULL_OPENCV");

    std::fs::write(
        &path,
        "# c\n1 PINHOLE 8 6 5 5 4 3\n2 THIN_PRISM_FISHEYE 8 6 5 5 4 3 0.1 0 0 0 0 0 0 0\n",
    )
    .unwrap();
    let e = read_camera_models(&path).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "{}:3: camera model THIN_PRISM_FISHEYE with nonzero distortion is not supported",
            path.display()
        )),
        "{e}"
    );
    assert!(e.contains("colmap image_undistorter"), "{e}");
    assert_eq!(colmap_distortion("FOV", &[0.3]).map_err(|_| ()), Err(()));
}

/// A COLMAP root of one 32×24 image `a/0001.png` per camera in `cameras` (camera id = 1, 2, …).
fn colmap_root(root: &Path, cameras: &[&str], image: &RgbImage) {
    let sparse = root.join("sparse/0");
    std::fs::create_dir_all(&sparse).unwrap();
    let lines: Vec<String> = cameras
        .iter()
        .enumerate()
        .map(|(i, c)| format!("{} {c}\n", i + 1))
        .collect();
    std::fs::write(
        sparse.join("cameras.txt"),
        format!("# cameras\n{}", lines.concat()),
    )
    .unwrap();
    let mut images = String::from("# images\n");
    for i in 0..cameras.len() {
        let name = format!("a/{:04}.png", i + 1);
        images += &format!("{} 1 0 0 0 {i} 0 0 {} {name}\n\n", i + 1, i + 1);
        let path = root.join("images").join(&name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        write_color_png(&path, image.width, image.height, &image.data).unwrap();
    }
    std::fs::write(sparse.join("images.txt"), images).unwrap();
}

#[test]
fn colmap_cameras_with_different_distortion_are_refused_naming_the_line() {
    let (_, _, source, _) = image_cases().remove(0);
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("two");
    colmap_root(
        &root,
        &[
            "OPENCV 32 24 30 29 15.3 11.6 0.2 0.05 0.002 -0.001",
            "PINHOLE 32 24 30 29 15.3 11.6",
        ],
        &source,
    );
    let cameras = root.join("sparse/0/cameras.txt");
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "{}:3: camera 2 (PINHOLE) differs from camera 1 (OPENCV, line 2)",
            cameras.display()
        )),
        "{e}"
    );
    // The same camera twice is one camera.
    colmap_root(
        &root,
        &[
            "OPENCV 32 24 30 29 15.3 11.6 0.2 0.05 0.002 -0.001",
            "OPENCV 32 24 30 29 15.3 11.6 0.2 0.05 0.002 -0.001",
        ],
        &source,
    );
    let ds = Dataset::open(&root).unwrap();
    assert_eq!(ds.frame_count(Split::Train), 2);
    assert_eq!(ds.color_distortion.unwrap().model_name(), "OPENCV");
    // Pinhole cameras that differ are read as before (the first image's intrinsics).
    colmap_root(
        &root,
        &["PINHOLE 32 24 30 29 15.3 11.6", "PINHOLE 32 24 31 29 15.3 11.6"],
        &source,
    );
    let ds = Dataset::open(&root).unwrap();
    assert_eq!(
        (ds.color_distortion, ds.color_intrinsics.unwrap().fx),
        (None, 30.0)
    );
}

/// A transforms.json root with one 32×24 frame `images/0001.png` and top-level `extra` keys.
fn transforms_root(root: &Path, extra: &str, image: &RgbImage) -> PathBuf {
    let path = root.join("images/0001.png");
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    write_color_png(&path, image.width, image.height, &image.data).unwrap();
    transforms_json(root, extra);
    path
}

/// Writes only `transforms.json` (the image untouched, so that its file stamp stays).
fn transforms_json(root: &Path, extra: &str) {
    let json = format!(
        "{{\n  \"fl_x\": 30, \"fl_y\": 29, \"cx\": 15.3, \"cy\": 11.6, \"w\": 32, \"h\": 24,\n  {extra}\n  \
         \"frames\": [\n    {{\n      \"file_path\": \"images/0001.png\",\n      \
         \"transform_matrix\": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n    }}\n  ]\n}}\n"
    );
    std::fs::write(root.join("transforms.json"), json).unwrap();
}

#[test]
fn transforms_json_distortion_keys() {
    let (_, _, source, _) = image_cases().remove(0);
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("nerf");
    let read = |extra: &str| {
        transforms_root(&root, extra, &source);
        Dataset::open(&root).map(|d| d.color_distortion)
    };
    let opencv = Distortion::OpenCv {
        k1: 0.2,
        k2: 0.05,
        p1: 0.002,
        p2: -0.001,
        k3: 0.0,
    };
    // nerfstudio's OPENCV, instant-ngp's keys without a model: the same.
    let keys = "\"k1\": 0.2, \"k2\": 0.05, \"p1\": 0.002, \"p2\": -0.001,";
    assert_eq!(
        read(&format!("\"camera_model\": \"OPENCV\", {keys}")).unwrap(),
        Some(opencv)
    );
    assert_eq!(read(keys).unwrap(), Some(opencv));
    assert_eq!(
        read("\"camera_model\": \"OPENCV\", \"k1\": 0.1, \"k3\": 0.01,").unwrap(),
        Some(Distortion::OpenCv {
            k1: 0.1,
            k2: 0.0,
            p1: 0.0,
            p2: 0.0,
            k3: 0.01
        })
    );
    let fisheye = Distortion::Fisheye {
        k1: 0.08,
        k2: -0.02,
        k3: 0.004,
        k4: -0.001,
    };
    let fkeys = "\"k1\": 0.08, \"k2\": -0.02, \"k3\": 0.004, \"k4\": -0.001,";
    assert_eq!(
        read(&format!("\"camera_model\": \"OPENCV_FISHEYE\", {fkeys}")).unwrap(),
        Some(fisheye)
    );
    assert_eq!(
        read(&format!("\"is_fisheye\": true, {fkeys}")).unwrap(),
        Some(fisheye)
    );
    assert_eq!(
        read("\"camera_model\": \"FULL_OPENCV\", \"k1\": 0.1, \"k4\": 0.2, \"k6\": 0.01,").unwrap(),
        Some(Distortion::FullOpenCv {
            k1: 0.1,
            k2: 0.0,
            p1: 0.0,
            p2: 0.0,
            k3: 0.0,
            k4: 0.2,
            k5: 0.0,
            k6: 0.01
        })
    );
    assert_eq!(read("\"camera_model\": \"PINHOLE\",").unwrap(), None);
    assert_eq!(read("\"k1\": 0, \"k2\": 0, \"p1\": 0, \"p2\": 0,").unwrap(), None);
    assert_eq!(read("").unwrap(), None);

    // Refusals name the file and the key's line (line 3 holds the extra keys).
    let path = root.join("transforms.json");
    for (extra, reason) in [
        (
            "\"camera_model\": \"OPENCV\", \"k4\": 0.1,",
            "\"k4\" is not 0: camera_model OPENCV",
        ),
        (
            "\"camera_model\": \"EQUIRECTANGULAR\",",
            "camera_model 'EQUIRECTANGULAR' is not supported",
        ),
        (
            "\"is_fisheye\": true, \"p1\": 0.01,",
            "\"p1\" is not 0: the fisheye model",
        ),
        (
            "\"camera_model\": \"PINHOLE\", \"k1\": 0.1,",
            "\"k1\" is not 0: camera_model PINHOLE",
        ),
        ("\"k1\": \"big\",", "\"k1\" is not a finite number"),
        ("\"is_fisheye\": 1,", "\"is_fisheye\" is not true or false"),
        (
            "\"is_fisheye\": true, \"camera_model\": \"OPENCV\",",
            "\"is_fisheye\" is true but",
        ),
    ] {
        let e = read(extra).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("{}:3: {reason}", path.display())),
            "{extra}: {e}"
        );
    }
    // Per-frame distortion that differs from the top level is not silently ignored.
    transforms_root(&root, keys, &source);
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("\"file_path\"", "\"k1\": 0.3, \"file_path\"");
    std::fs::write(&path, text).unwrap();
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert!(e.contains("frames[0]: \"k1\" differs from the top level"), "{e}");
}

/// The golden OPENCV image case's lens as transforms.json keys.
const OPENCV_KEYS: &str =
    "\"camera_model\": \"OPENCV\", \"k1\": 0.2, \"k2\": 0.05, \"p1\": 0.002, \"p2\": -0.001,";

/// The OpenCV image case as a transforms.json dataset: `(tempdir, root, expected pixels)`.
fn distorted_transforms_dataset() -> (tempfile::TempDir, PathBuf, Vec<u8>) {
    let (d, _, source, case) = image_cases().remove(0);
    assert_eq!(d.model_name(), "OPENCV");
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("nerf");
    transforms_root(&root, OPENCV_KEYS, &source);
    (tmp, root, bytes(&case["undistorted_rgb"]))
}

#[test]
fn a_distorted_transforms_dataset_decodes_undistorted_everywhere() {
    let (tmp, root, want) = distorted_transforms_dataset();
    let ds = Dataset::open(&root).unwrap();
    let lens = ds.color_lens().unwrap();
    assert_eq!(lens.intrinsics, ds.color_intrinsics.unwrap());
    let spec = StoreSpec {
        width: 32,
        height: 24,
        mode: InputMode::Rgb,
    };
    // The frame cache (training, validation, feature caches).
    let store = FrameStore::decode(&ds, Split::Train, &spec).unwrap();
    let cached = store.stored(0).unwrap().rgb.unwrap();
    let (max, _) = compare(&cached.data, &want);
    assert!(max <= 1, "frame store differs from cv2.undistort by {max}");
    // Prediction on the dataset's sequence (what vidloc-nn's predict calls).
    let frame = &ds.sequences[0].frames[0];
    let predicted = spec.decode_sequence_frame(&ds.sequences[0], 0, 1000.0).unwrap();
    assert_eq!(predicted.rgb.as_ref(), Some(&cached));
    assert_eq!(
        spec.decode_frame_undistorted(frame, 1000.0, Some(&lens)).unwrap(),
        predicted
    );
    // `vidloc predict` on the dataset root (one sequence).
    let mut source = open(&root, &SourceOptions::default()).unwrap();
    assert_eq!(source.kind, vidloc_frames::SourceKind::Sequence);
    let first = source.next().unwrap().unwrap();
    assert_eq!(first.rgb.as_ref(), Some(&cached));
    // The plain decode still gives the file's pixels.
    let raw = spec.decode_frame(frame, 1000.0).unwrap().rgb.unwrap();
    assert_eq!(raw, load_rgb(&frame.color).unwrap());
    assert_ne!(raw, cached);
    // `vidloc dataset info` says so.
    let info = summarize(&ds).render();
    assert!(
        info.contains(
            "colour lens       OPENCV k1 0.2 k2 0.05 p1 0.002 p2 -0.001 (frames are undistorted at decode"
        ),
        "{info}"
    );
    drop(tmp);
}

#[test]
fn the_cache_key_changes_with_the_distortion() {
    let (tmp, root, _) = distorted_transforms_dataset();
    let spec = StoreSpec {
        width: 32,
        height: 24,
        mode: InputMode::Rgb,
    };
    let cache_dir = tmp.path().join("cache");
    // First without the coefficients: a pinhole key has no lens at all (old caches stay valid).
    transforms_json(&root, "\"camera_model\": \"PINHOLE\",");
    let pinhole = Dataset::open(&root).unwrap();
    assert_eq!(pinhole.color_distortion, None);
    let key = CacheKey::new(&pinhole, Split::Train, &spec).unwrap();
    assert!(!serde_json::to_string(&key).unwrap().contains("color_lens"));
    let (plain, status) = FrameStore::open_or_build(&pinhole, Split::Train, &spec, &cache_dir).unwrap();
    assert_eq!(status, CacheStatus::Built);
    // The pinhole dataset decodes exactly as before.
    let frame = &pinhole.sequences[0].frames[0];
    assert_eq!(
        plain.stored(0).unwrap().rgb.unwrap(),
        load_rgb(&frame.color).unwrap()
    );
    assert_eq!(
        spec.decode_sequence_frame(&pinhole.sequences[0], 0, 1000.0)
            .unwrap(),
        spec.decode_frame(frame, 1000.0).unwrap()
    );

    transforms_json(&root, OPENCV_KEYS);
    let ds = Dataset::open(&root).unwrap();
    assert_ne!(CacheKey::new(&ds, Split::Train, &spec).unwrap(), key);
    let (undistorted, status) = FrameStore::open_or_build(&ds, Split::Train, &spec, &cache_dir).unwrap();
    assert_eq!(
        status,
        CacheStatus::Built,
        "a pinhole cache is not reused for a distorted lens"
    );
    assert_ne!(undistorted.stored(0).unwrap(), plain.stored(0).unwrap());
    let (_, status) = FrameStore::open_or_build(&ds, Split::Train, &spec, &cache_dir).unwrap();
    assert_eq!(status, CacheStatus::Loaded);
    // Reopened without the distortion, prediction decodes the files as they are again.
    transforms_json(&root, "");
    let again = Dataset::open(&root).unwrap();
    let frame = &again.sequences[0].frames[0];
    assert_eq!(
        spec.decode_sequence_frame(&again.sequences[0], 0, 1000.0)
            .unwrap(),
        spec.decode_frame(frame, 1000.0).unwrap()
    );
}
