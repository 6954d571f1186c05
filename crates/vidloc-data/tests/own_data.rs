//! Own-data layouts on hand-made fixtures: COLMAP text models and `transforms.json`, their pose
//! conventions (hand-derived cases), sequences and splits (`split.txt`), and one-line errors
//! naming the file and line.

mod common;

use std::path::Path;

use vidloc_data::ownsplit::{natural_cmp, sequence_of};
use vidloc_data::sevenscenes::write_color_png;
use vidloc_data::transforms::opengl_to_opencv;
use vidloc_data::{Dataset, Layout, Split};

fn image(path: &Path) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    write_color_png(path, common::W, common::H, &common::color(0)).unwrap();
}

fn close(a: [f64; 3], b: [f64; 3]) -> bool {
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-9)
}

const CAMERAS: &str = "# Camera list with one line of data per camera:\n\
                       #   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n\
                       1 PINHOLE 8 6 500 510 4 3\n\
                       2 SIMPLE_RADIAL 8 6 450 4.5 3.5 0.01\n";

/// A COLMAP root with images `names` (each with the pose line `pose`, camera 1).
fn colmap(root: &Path, names: &[&str], pose: &str) {
    let sparse = root.join("sparse/0");
    std::fs::create_dir_all(&sparse).unwrap();
    std::fs::write(sparse.join("cameras.txt"), CAMERAS).unwrap();
    let mut images = "# Image list with two lines of data per image:\n\
                      #   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n\
                      #   POINTS2D[] as (X, Y, POINT3D_ID)\n"
        .to_string();
    for (i, name) in names.iter().enumerate() {
        images += &format!("{} {pose} 1 {name}\n", i + 1);
        // COLMAP writes the 2-D points line, empty for an image without points.
        images += if i % 2 == 0 {
            "1.5 2.5 -1 3.0 4.0 7\n"
        } else {
            "\n"
        };
        image(&root.join("images").join(name));
    }
    std::fs::write(sparse.join("images.txt"), images).unwrap();
}

#[test]
fn colmap_world_to_camera_becomes_camera_to_world() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("garden");
    // R = 90° about z (x → y), t = (1, 2, 3): x_cam = R·x_world + t. The camera centre is
    // −Rᵀt = −(2, −1, 3) = (−2, 1, −3); the camera-to-world rotation is Rᵀ, −90° about z.
    let h = std::f64::consts::FRAC_1_SQRT_2;
    colmap(
        &root,
        &["a/0002.png", "a/0010.png", "a/0001.png"],
        &format!("{h} 0 0 {h} 1 2 3"),
    );
    let ds = Dataset::open(&root).unwrap();
    assert_eq!(ds.layout, Layout::Colmap);
    assert_eq!(ds.sequences.len(), 1);
    let seq = &ds.sequences[0];
    assert_eq!((seq.name.as_str(), seq.split), ("a", Split::Train));
    // Ordered by name, numbers compared as numbers.
    let names: Vec<_> = seq
        .frames
        .iter()
        .map(|f| f.color.file_name().unwrap().to_owned())
        .collect();
    assert_eq!(names, ["0001.png", "0002.png", "0010.png"]);
    assert_eq!(seq.frames.iter().map(|f| f.index).collect::<Vec<_>>(), [0, 1, 2]);
    let pose = seq.frames[0].pose;
    assert!(close(pose.position(), [-2.0, 1.0, -3.0]), "{:?}", pose.position());
    // Rᵀ maps the camera's x axis to world −y.
    assert!(close(
        pose.orientation().rotate([1.0, 0.0, 0.0]),
        [0.0, -1.0, 0.0]
    ));
    // The world origin seen from the camera is t.
    assert!(close(
        pose.to_world_to_cam().0.transform_point([0.0; 3]),
        [1.0, 2.0, 3.0]
    ));
    let k = ds.color_intrinsics.unwrap();
    assert_eq!(
        (k.fx, k.fy, k.cx, k.cy, k.width, k.height),
        (500.0, 510.0, 4.0, 3.0, 8, 6)
    );
    assert!(ds.depth_intrinsics.is_none());
}

#[test]
fn split_file_chunks_and_assigns_sequences() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("video");
    let names: Vec<String> = (1..=10).map(|i| format!("frame_{i:04}.jpg")).collect();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    colmap(&root, &refs, "1 0 0 0 0 0 0");
    std::fs::write(
        root.join("split.txt"),
        "# two-frame chunks, every 3rd a test chunk\nchunk 2\ntest_every 3\ntrain frame-c002\n",
    )
    .unwrap();
    let ds = Dataset::open(&root).unwrap();
    let split = |s: Split| ds.sequences(s).map(|s| s.name.clone()).collect::<Vec<_>>();
    // Chunks c000..c004; every 3rd (c002) would be test, but the train line wins.
    assert_eq!(
        split(Split::Train),
        [
            "frame-c000",
            "frame-c001",
            "frame-c002",
            "frame-c003",
            "frame-c004"
        ]
    );
    std::fs::write(root.join("split.txt"), "chunk 4\ntest_every 2\n").unwrap();
    let ds = Dataset::open(&root).unwrap();
    let split = |s: Split| {
        ds.sequences(s)
            .map(|s| (s.name.clone(), s.frames.len()))
            .collect::<Vec<_>>()
    };
    assert_eq!(
        split(Split::Train),
        [("frame-c000".to_string(), 4), ("frame-c002".to_string(), 2)]
    );
    assert_eq!(split(Split::Test), [("frame-c001".to_string(), 4)]);
    assert!(
        ds.frames(Split::Test)
            .all(|f| f.split == Split::Test && f.sequence == "frame-c001")
    );
    // Frame indices stay positions in the whole video.
    assert_eq!(ds.sequences(Split::Test).next().unwrap().frames[0].index, 4);

    std::fs::write(root.join("split.txt"), "chunk 4\ntest_every two\n").unwrap();
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!("{}:2: ", root.join("split.txt").display())),
        "{e}"
    );
    std::fs::write(root.join("split.txt"), "test nowhere\n").unwrap();
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert!(e.contains("split.txt:1: no sequence 'nowhere'"), "{e}");
}

#[test]
fn sequence_names_and_order() {
    assert_eq!(sequence_of("walk2/0001.jpg"), "walk2");
    assert_eq!(sequence_of("kitchen_0001.png"), "kitchen");
    assert_eq!(sequence_of("0001.png"), "seq");
    assert_eq!(sequence_of("a\\b\\c.png"), "a/b");
    use std::cmp::Ordering::*;
    assert_eq!(natural_cmp("frame2", "frame10"), Less);
    assert_eq!(natural_cmp("frame010", "frame10"), Greater);
    assert_eq!(natural_cmp("b1", "a2"), Greater);
}

#[test]
fn colmap_bad_lines_are_one_line_errors_naming_file_and_line() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("bad");
    colmap(&root, &["x/1.png", "x/2.png"], "1 0 0 0 0 0 0");
    let images = root.join("sparse/0/images.txt");
    let cameras = root.join("sparse/0/cameras.txt");
    let good = std::fs::read_to_string(&images).unwrap();

    // Line 6 is the second image's pose line; break it.
    let broken = good.replace("2 1 0 0 0 0 0 0 1 x/2.png", "2 1 0 0 zero 0 0 0 1 x/2.png");
    std::fs::write(&images, &broken).unwrap();
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert_eq!(
        e,
        format!("{}:6: pose value: 'zero' is not a number", images.display())
    );
    assert_eq!(e.lines().count(), 1);

    let broken = good.replace("2 1 0 0 0 0 0 0 1 x/2.png", "2 1 0 0 0 0 0 1 x/2.png");
    std::fs::write(&images, &broken).unwrap();
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!("{}:6: expected IMAGE_ID", images.display())),
        "{e}"
    );

    let broken = good.replace("2 1 0 0 0 0 0 0 1 x/2.png", "2 0 0 0 0 0 0 0 1 x/2.png");
    std::fs::write(&images, &broken).unwrap();
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!("{}:6: bad quaternion", images.display())),
        "{e}"
    );

    let broken = good.replace("2 1 0 0 0 0 0 0 1 x/2.png", "2 1 0 0 0 0 0 0 7 x/2.png");
    std::fs::write(&images, &broken).unwrap();
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!("{}:6: camera 7 is not in", images.display())),
        "{e}"
    );

    std::fs::write(&images, &good).unwrap();
    std::fs::remove_file(root.join("images/x/2.png")).unwrap();
    let scan = Dataset::scan(&root, &Default::default()).unwrap();
    assert_eq!(scan.problems.len(), 1);
    assert!(
        scan.problems[0]
            .to_string()
            .starts_with(&format!("{}:6: image ", images.display()))
    );
    assert_eq!(
        scan.dataset.frame_count(Split::Train),
        1,
        "the other frame is still read"
    );

    std::fs::write(&cameras, "1 PINHOLE 8 6 500 510 4\n").unwrap();
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}:1: camera model PINHOLE has 4 parameters, found 3",
            cameras.display()
        )
    );
    std::fs::write(&cameras, "1 KANNALA 8 6 500 510 4 3\n").unwrap();
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert_eq!(
        e,
        format!("{}:1: unknown camera model 'KANNALA'", cameras.display())
    );
}

/// A transforms.json root with two frames and `extra` top-level JSON fields.
fn transforms(root: &Path, matrices: [&str; 2], extra: &str) {
    image(&root.join("images/frame_00001.png"));
    image(&root.join("train/r_0.png"));
    let json = format!(
        "{{\n  {extra}\n  \"frames\": [\n    {{\n      \"file_path\": \"images/frame_00001.png\",\n      \
         \"transform_matrix\": {}\n    }},\n    {{\n      \"file_path\": \"./train/r_0\",\n      \
         \"transform_matrix\": {}\n    }}\n  ]\n}}\n",
        matrices[0], matrices[1]
    );
    std::fs::write(root.join("transforms.json"), json).unwrap();
}

const IDENTITY: &str = "[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]";
/// 90° about world y, camera at (1, 2, 3).
const YAW: &str = "[[0, 0, 1, 1], [0, 1, 0, 2], [-1, 0, 0, 3], [0, 0, 0, 1]]";

#[test]
fn transforms_json_opengl_camera_axes_become_opencv() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("nerf");
    transforms(
        &root,
        [IDENTITY, YAW],
        "\"camera_angle_x\": 1.0,\n  \"w\": 8, \"h\": 6,",
    );
    let ds = Dataset::open(&root).unwrap();
    assert_eq!(ds.layout, Layout::Transforms);
    let f: Vec<_> = ds.frames(Split::Train).collect();
    assert_eq!(f.len(), 2);
    let (gl_identity, yaw) = if f[0].color.ends_with("images/frame_00001.png") {
        (f[0], f[1])
    } else {
        (f[1], f[0])
    };
    assert!(yaw.color.ends_with("train/r_0.png"), "extension added");
    // Identity in OpenGL axes: the camera looks along world −z with its up along world +y. In
    // OpenCV axes forward is +z and up is −y, so the pose maps +z → −z and −y → +y.
    let r = gl_identity.pose.orientation();
    assert!(close(r.rotate([0.0, 0.0, 1.0]), [0.0, 0.0, -1.0]));
    assert!(close(r.rotate([0.0, -1.0, 0.0]), [0.0, 1.0, 0.0]));
    assert!(close(r.rotate([1.0, 0.0, 0.0]), [1.0, 0.0, 0.0]));
    // Rotated 90° about y: the OpenGL camera looks along R·(0, 0, −1) = (−1, 0, 0); so must
    // the OpenCV camera's +z. Position unchanged.
    let r = yaw.pose.orientation();
    assert!(close(r.rotate([0.0, 0.0, 1.0]), [-1.0, 0.0, 0.0]));
    assert!(close(r.rotate([0.0, -1.0, 0.0]), [0.0, 1.0, 0.0]));
    assert!(close(yaw.pose.position(), [1.0, 2.0, 3.0]));
    // The conversion itself: columns 1 and 2 negated, translation kept.
    let m = opengl_to_opencv(&[
        [1.0, 2.0, 3.0, 4.0],
        [5.0, 6.0, 7.0, 8.0],
        [9.0, 10.0, 11.0, 12.0],
        [0.0, 0.0, 0.0, 1.0],
    ]);
    assert_eq!(m[0], [1.0, -2.0, -3.0, 4.0]);
    assert_eq!(m[3], [0.0, 0.0, 0.0, 1.0]);
    // fl_x = w / (2 tan(angle / 2)), principal point at the centre.
    let k = ds.color_intrinsics.unwrap();
    assert!((k.fx - 8.0 / (2.0 * 0.5f64.tan())).abs() < 1e-12 && k.fy == k.fx);
    assert_eq!((k.cx, k.cy, k.width, k.height), (4.0, 3.0, 8, 6));
}

#[test]
fn transforms_json_errors_name_the_frame_line() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("nerf");
    let path = root.join("transforms.json");
    // A scaled matrix is not a rigid transform; frame 1's "file_path" is on line 9.
    transforms(
        &root,
        [
            IDENTITY,
            "[[2, 0, 0, 0], [0, 2, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]]",
        ],
        "\"fl_x\": 5,",
    );
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "{}:9: frames[1]: transform_matrix is not a rigid",
            path.display()
        )),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1);
    transforms(&root, [IDENTITY, "[[1, 0, 0], [0, 1, 0, 0]]"], "\"fl_x\": 5,");
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "{}:9: frames[1]: transform_matrix has 2 rows",
            path.display()
        )),
        "{e}"
    );
    std::fs::write(
        &path,
        "{\n  \"frames\": [\n    {\"file_path\": \"a.png\",\n  ]\n}\n",
    )
    .unwrap();
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!("{}:4: not valid JSON", path.display())),
        "{e}"
    );
    std::fs::write(&path, "{\"camera_angle_x\": 1}\n").unwrap();
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert_eq!(e, format!("{}: no \"frames\" array", path.display()));
}
