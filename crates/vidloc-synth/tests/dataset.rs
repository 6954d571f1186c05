//! Whole-dataset behaviour: the 7-Scenes layout as the data reader sees it, determinism,
//! intrinsics, and the refusal to overwrite.

use std::collections::BTreeMap;
use std::path::Path;

use vidloc_data::{Dataset, Layout, Split};
use vidloc_synth::{Camera, Preset, SynthError, SynthOptions, render_scene};

fn small(seed: u64) -> SynthOptions {
    SynthOptions {
        seed,
        sequences: 3,
        frames: 12,
        width: 64,
        height: 48,
        ..SynthOptions::default()
    }
}

/// Every file under `root`, relative path → bytes.
fn tree(root: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

#[test]
fn the_data_reader_opens_the_output_with_the_right_counts() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("aliased");
    let report = render_scene(Preset::Aliased, &small(3), &out, &|| {}).unwrap();
    assert_eq!(report.frames, 36);
    assert_eq!(
        (report.train_sequences.clone(), report.test_sequences.clone()),
        (vec![1, 2], vec![3])
    );

    let ds = Dataset::open(&out).unwrap();
    assert_eq!(ds.layout, Layout::SevenScenes);
    assert_eq!(ds.sequences(Split::Train).count(), 2);
    assert_eq!(ds.sequences(Split::Test).count(), 1);
    assert_eq!(ds.frames(Split::Train).count(), 24);
    assert_eq!(ds.frames(Split::Test).count(), 12);
    let names: Vec<&str> = ds.sequences.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["seq-01", "seq-02", "seq-03"]);
    for s in &ds.sequences {
        for (i, f) in s.frames.iter().enumerate() {
            assert_eq!(f.index, i);
            assert!(f.depth.is_some());
            let img = vidloc_data::image::load_rgb(&f.color).unwrap();
            assert_eq!((img.width, img.height), (64, 48));
        }
    }
    // Nothing but the dataset is left next to it.
    let siblings: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(siblings, ["aliased"]);
}

#[test]
fn intrinsics_are_recorded_and_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("room");
    render_scene(Preset::Room, &small(1), &out, &|| {}).unwrap();
    let ds = Dataset::open(&out).unwrap();
    let k = ds.depth_intrinsics.expect("scene.json intrinsics");
    // fx = fy = 585·64/640, principal point at the centre of a 64×48 image.
    assert_eq!(
        (k.fx, k.fy, k.cx, k.cy, k.width, k.height),
        (58.5, 58.5, 31.5, 23.5, 64, 48)
    );
    let c = Camera::seven_scenes(64, 48).unwrap();
    assert_eq!((c.fx, c.cx, c.cy), (k.fx, k.cx, k.cy));

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("scene.json")).unwrap()).unwrap();
    assert_eq!(json["preset"], "room");
    assert_eq!(json["seed"], 1);
    assert_eq!(json["options"]["frames"], 12);
    assert_eq!(json["sequences"].as_array().unwrap().len(), 3);
    assert!(json["sequences"][0]["appearance"]["exposure"].is_number());
    assert!(json["spec"]["scene"]["primitives"].as_array().unwrap().len() > 10);
}

/// Mean distance the camera moves between consecutive frames of a dataset.
fn mean_step_m(ds: &Dataset) -> f64 {
    let mut total = 0.0;
    let mut steps = 0;
    for s in &ds.sequences {
        for w in s.frames.windows(2) {
            total += vidloc_geometry::translation_error(w[0].pose.position(), w[1].pose.position());
            steps += 1;
        }
    }
    total / steps as f64
}

#[test]
fn a_lower_frame_rate_spaces_frames_out_in_time_and_in_space() {
    let dir = tempfile::tempdir().unwrap();
    let frames = |hz: f64, name: &str| {
        let out = dir.path().join(name);
        let opts = SynthOptions {
            frames: 60,
            frame_rate_hz: hz,
            ..small(4)
        };
        render_scene(Preset::Room, &opts, &out, &|| {}).unwrap();
        Dataset::open(&out).unwrap()
    };
    let (fast, slow) = (frames(30.0, "hz30"), frames(10.0, "hz10"));
    let times: Vec<f64> = slow.sequences[0]
        .frames
        .iter()
        .take(3)
        .map(|f| f.timestamp)
        .collect();
    assert_eq!(times, [0.0, 0.1, 0.2]);
    assert_eq!(fast.sequences[0].frames[3].timestamp, 0.1);
    // The walk is in metres per second: three times the distance per frame at a third of the rate.
    let ratio = mean_step_m(&slow) / mean_step_m(&fast);
    assert!((2.0..4.0).contains(&ratio), "step ratio {ratio}");
}

#[test]
fn same_seed_same_bytes_other_seed_other_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, c) = (dir.path().join("a"), dir.path().join("b"), dir.path().join("c"));
    render_scene(Preset::Aliased, &small(9), &a, &|| {}).unwrap();
    // The second run on a single thread: frame order and thread scheduling must not matter.
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    one.install(|| render_scene(Preset::Aliased, &small(9), &b, &|| {}))
        .unwrap();
    render_scene(Preset::Aliased, &small(10), &c, &|| {}).unwrap();
    let (ta, tb, tc) = (tree(&a), tree(&b), tree(&c));
    assert_eq!(
        ta.len(),
        3 + 3 * 12 * 3,
        "split files, scene.json and three files per frame"
    );
    assert!(
        ta == tb,
        "two runs with seed 9 (multi- and single-threaded) differ"
    );
    let differing = ta.iter().filter(|(k, v)| tc.get(*k) != Some(v)).count();
    assert!(
        differing > 100,
        "seed 10 should change nearly every file, changed {differing}"
    );
}

#[test]
fn progress_is_reported_once_per_frame() {
    let dir = tempfile::tempdir().unwrap();
    let n = std::sync::atomic::AtomicUsize::new(0);
    render_scene(Preset::Room, &small(2), &dir.path().join("x"), &|| {
        n.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!(n.into_inner(), 36);
}

#[test]
fn refuses_to_overwrite_without_force_and_foreign_directories_even_with_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scene");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let err = render_scene(Preset::Room, &small(1), &out, &|| {}).unwrap_err();
    assert!(matches!(err, SynthError::Output { .. }));
    assert!(
        err.to_string().contains("not empty") && err.to_string().contains("--force"),
        "{err}"
    );
    let forced = SynthOptions {
        force: true,
        ..small(1)
    };
    let err = render_scene(Preset::Room, &forced, &out, &|| {}).unwrap_err();
    assert!(err.to_string().contains("scene.json"), "{err}");
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");

    // A previous output is replaced with --force, and an empty directory is simply used.
    let prev = dir.path().join("prev");
    render_scene(Preset::Room, &small(1), &prev, &|| {}).unwrap();
    assert!(render_scene(Preset::Room, &small(2), &prev, &|| {}).is_err());
    render_scene(
        Preset::Aliased,
        &SynthOptions {
            force: true,
            ..small(2)
        },
        &prev,
        &|| {},
    )
    .unwrap();
    let json = std::fs::read_to_string(prev.join("scene.json")).unwrap();
    assert!(json.contains("\"preset\": \"aliased\""));
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    render_scene(Preset::Room, &small(1), &empty, &|| {}).unwrap();
    assert!(empty.join("TrainSplit.txt").is_file());
}

#[test]
fn bad_options_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let cases = [
        (
            SynthOptions {
                sequences: 1,
                ..small(1)
            },
            "--sequences",
        ),
        (
            SynthOptions {
                frames: 0,
                ..small(1)
            },
            "--frames",
        ),
        (SynthOptions { width: 2, ..small(1) }, "image size"),
        (
            SynthOptions {
                frame_rate_hz: 0.0,
                ..small(1)
            },
            "--fps",
        ),
    ];
    for (opts, needle) in cases {
        let err = render_scene(Preset::Room, &opts, &out, &|| {}).unwrap_err();
        assert!(err.to_string().contains(needle), "{err}");
    }
    let file = dir.path().join("file");
    std::fs::write(&file, "x").unwrap();
    let err = render_scene(Preset::Room, &small(1), &file, &|| {}).unwrap_err();
    assert!(err.to_string().contains("not a directory"), "{err}");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "only the file itself"
    );
}

#[test]
fn presets_parse_by_name() {
    assert_eq!("aliased".parse::<Preset>().unwrap(), Preset::Aliased);
    assert_eq!("room".parse::<Preset>().unwrap(), Preset::Room);
    let err = "stairs".parse::<Preset>().unwrap_err();
    assert!(err.to_string().contains("room, aliased"), "{err}");
}

#[test]
fn the_next_run_removes_the_staging_leftovers_of_killed_runs_and_nothing_else() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scene");
    // What a run killed while rendering, and one killed while publishing, leave behind.
    for leftover in ["scene.tmp-a1B2c3", "scene.old-Zz9y8x"] {
        std::fs::create_dir_all(dir.path().join(leftover).join("seq-01")).unwrap();
    }
    // Siblings that only look similar stay.
    for other in ["scene.tmp-keep", "scenery.tmp-a1B2c3", "other.tmp-a1B2c3"] {
        std::fs::create_dir_all(dir.path().join(other)).unwrap();
    }
    render_scene(Preset::Room, &small(1), &out, &|| {}).unwrap();
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "other.tmp-a1B2c3",
            "scene",
            "scene.tmp-keep",
            "scenery.tmp-a1B2c3"
        ]
    );
}
