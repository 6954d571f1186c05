//! The Oxford RobotCar reader on hand-written traversals: poses against values computed by hand
//! (INS interpolation, VO chaining, the SDK's Euler convention, extrinsics, origin), the
//! demosaic against a hand-made mosaic, splits and subsampling, and one test per malformed case.

use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};

use vidloc_data::image::bayer::{BayerPattern, demosaic_bilinear};
use vidloc_data::image::load_rgb;
use vidloc_data::robotcar::euler::{euler_to_quat, quat_to_euler, se3_from_xyzrpy};
use vidloc_data::robotcar::{PoseSource, RobotCarOptions, write_bayer_png};
use vidloc_data::summary::check;
use vidloc_data::{Dataset, Layout, OpenOptions, Split};
use vidloc_geometry::{CamToWorld, Pose, Vec3};

const INS_HEADER: &str = "timestamp,ins_status,latitude,longitude,altitude,northing,easting,down,utm_zone,\
velocity_north,velocity_east,velocity_down,roll,pitch,yaw";

fn close(a: Vec3, b: Vec3, tol: f64) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() < tol)
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

/// An INS line at `t` with `northing, easting, down` and `roll, pitch, yaw`.
fn ins_line(t: i64, ned: Vec3, rpy: Vec3) -> String {
    format!(
        "{t},INS_SOLUTION_GOOD,51.76,-1.26,110.0,{},{},{},30U,0,0,0,{},{},{}",
        ned[0], ned[1], ned[2], rpy[0], rpy[1], rpy[2]
    )
}

/// A traversal `dir` with stereo images at `stamps` (4×4 grey mosaics), and the given INS lines.
fn traversal(dir: &Path, stamps: &[i64], ins: &[String]) {
    let ts: String = stamps.iter().map(|t| format!("{t} 1\n")).collect();
    write(&dir.join("stereo.timestamps"), &ts);
    for t in stamps {
        let png = dir.join("stereo/centre").join(format!("{t}.png"));
        std::fs::create_dir_all(png.parent().unwrap()).unwrap();
        write_bayer_png(&png, 4, 4, &[128; 16]).unwrap();
    }
    let mut csv = format!("{INS_HEADER}\n");
    for l in ins {
        csv += l;
        csv += "\n";
    }
    write(&dir.join("gps/ins.csv"), &csv);
}

/// Three INS samples 0.1 s apart: north 0 → 1 → 3 m, east 0 → 2 → 2 m, down 0 → 0 → −0.5 m
/// (relative to the first), yaw 0 → 0.2 → 0.4 rad.
fn standard_ins() -> Vec<String> {
    let o = [5_735_000.0, 620_000.0, -100.0];
    vec![
        ins_line(1_000_000, o, [0.0, 0.0, 0.0]),
        ins_line(1_100_000, [o[0] + 1.0, o[1] + 2.0, o[2]], [0.0, 0.0, 0.2]),
        ins_line(1_200_000, [o[0] + 3.0, o[1] + 2.0, o[2] - 0.5], [0.0, 0.0, 0.4]),
    ]
}

/// Camera axes of a level vehicle with heading `yaw` (NED): forward `(cos, sin, 0)`, right
/// `(−sin, cos, 0)`, down `(0, 0, 1)`.
fn assert_level_camera(p: &CamToWorld, yaw: f64) {
    let q = p.orientation();
    let (s, c) = yaw.sin_cos();
    assert!(close(q.rotate([0.0, 0.0, 1.0]), [c, s, 0.0], 1e-9), "forward");
    assert!(close(q.rotate([1.0, 0.0, 0.0]), [-s, c, 0.0], 1e-9), "right");
    assert!(close(q.rotate([0.0, 1.0, 0.0]), [0.0, 0.0, 1.0], 1e-9), "down");
}

#[test]
fn euler_convention_is_the_sdks_zyx() {
    // R = Rz(90°)·Rx(90°): x ↦ y, y ↦ z, z ↦ x (Rx first: y ↦ z, z ↦ −y; then Rz: x ↦ y, y ↦ −x).
    let q = euler_to_quat(FRAC_PI_2, 0.0, FRAC_PI_2);
    assert!(close(q.rotate([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], 1e-12));
    assert!(close(q.rotate([0.0, 1.0, 0.0]), [0.0, 0.0, 1.0], 1e-12));
    assert!(close(q.rotate([0.0, 0.0, 1.0]), [1.0, 0.0, 0.0], 1e-12));
    // Pitch alone: Ry(90°) takes x to −z (nose up in NED, where z points down).
    assert!(close(
        euler_to_quat(0.0, FRAC_PI_2, 0.0).rotate([1.0, 0.0, 0.0]),
        [0.0, 0.0, -1.0],
        1e-12
    ));
    let rpy = [0.1, -0.2, 2.5];
    let back = quat_to_euler(euler_to_quat(rpy[0], rpy[1], rpy[2]));
    assert!(close(back, rpy, 1e-12), "{back:?}");
    // build_se3_transform: translation first three values.
    let p = se3_from_xyzrpy([1.0, 2.0, 3.0, 0.0, 0.0, FRAC_PI_2]);
    assert_eq!(p.translation, [1.0, 2.0, 3.0]);
    assert!(close(p.transform_point([1.0, 0.0, 0.0]), [1.0, 3.0, 3.0], 1e-12));
}

#[test]
fn ins_poses_are_interpolated_at_the_image_times() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("2014-12-09-13-21-02");
    traversal(
        &dir,
        &[1_000_000, 1_050_000, 1_150_000, 1_200_000],
        &standard_ins(),
    );
    let ds = Dataset::open(&dir).unwrap();
    assert_eq!(ds.layout, Layout::RobotCar);
    assert_eq!(ds.sequences.len(), 1);
    let seq = &ds.sequences[0];
    assert_eq!(
        (seq.name.as_str(), seq.split),
        ("2014-12-09-13-21-02", Split::Test)
    );
    let f = &seq.frames;
    assert_eq!(f.len(), 4);
    // Halfway between the samples: positions and yaw are the means of their neighbours.
    let expected = [
        ([0.0, 0.0, 0.0], 0.0),
        ([0.5, 1.0, 0.0], 0.1),
        ([2.0, 2.0, -0.25], 0.3),
        ([3.0, 2.0, -0.5], 0.4),
    ];
    for (frame, (pos, yaw)) in f.iter().zip(expected) {
        assert!(
            close(frame.pose.position(), pos, 1e-9),
            "{:?}",
            frame.pose.position()
        );
        assert_level_camera(&frame.pose, yaw);
    }
    assert_eq!(f[1].index, 1);
    assert!((f[1].timestamp - 1.05).abs() < 1e-12);
    assert_eq!(f[2].color, dir.join("stereo/centre/1150000.png"));
    assert!(f[0].depth.is_none());
}

#[test]
fn a_given_origin_and_extrinsics_move_the_camera() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    traversal(&dir, &[1_100_000], &standard_ins());
    let opts = OpenOptions {
        robotcar: RobotCarOptions {
            origin: Some([5_735_000.0, 619_990.0, -100.0]),
            // Camera 1.5 m ahead of and 0.5 m above (z down) the INS, yawed left by 90°.
            camera_to_vehicle: se3_from_xyzrpy([1.5, 0.0, -0.5, 0.0, 0.0, -FRAC_PI_2]),
            ..RobotCarOptions::default()
        },
        ..OpenOptions::default()
    };
    let ds = Dataset::open_with(&dir, &opts).unwrap();
    let p = ds.sequences[0].frames[0].pose;
    // Vehicle at (1, 12, 0) heading 0.2 rad; the offset turns with it.
    let (s, c) = 0.2f64.sin_cos();
    let expected = [1.0 + 1.5 * c, 12.0 + 1.5 * s, -0.5];
    assert!(close(p.position(), expected, 1e-9), "{:?}", p.position());
    assert_level_camera(&p, 0.2 - FRAC_PI_2);
}

#[test]
fn vo_motions_are_chained() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    traversal(&dir, &[100, 200, 250, 300], &standard_ins());
    std::fs::remove_file(dir.join("gps/ins.csv")).unwrap();
    // 100 → 200: 1 m forward and a yaw of +90°; 200 → 300: 1 m forward in the turned frame.
    write(
        &dir.join("vo/vo.csv"),
        &format!(
            "source_timestamp,destination_timestamp,x,y,z,roll,pitch,yaw\n\
             200,100,1,0,0,0,0,{FRAC_PI_2}\n300,200,1,0,0,0,0,0\n"
        ),
    );
    let opts = OpenOptions {
        robotcar: RobotCarOptions {
            poses: PoseSource::Vo,
            ..RobotCarOptions::default()
        },
        ..OpenOptions::default()
    };
    let ds = Dataset::open_with(&dir, &opts).unwrap();
    let f = &ds.sequences[0].frames;
    // t=200: (1, 0, 0), heading 90°; t=300: (1, 0, 0) + Rz(90°)·(1, 0, 0) = (1, 1, 0); t=250 halfway.
    let expected = [
        ([0.0, 0.0, 0.0], 0.0),
        ([1.0, 0.0, 0.0], FRAC_PI_2),
        ([1.0, 0.5, 0.0], FRAC_PI_2),
        ([1.0, 1.0, 0.0], FRAC_PI_2),
    ];
    for (frame, (pos, yaw)) in f.iter().zip(expected) {
        assert!(
            close(frame.pose.position(), pos, 1e-9),
            "{:?}",
            frame.pose.position()
        );
        assert_level_camera(&frame.pose, yaw);
    }
}

#[test]
fn vo_starts_at_the_ins_pose_when_there_is_one() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    traversal(&dir, &[1_100_000, 1_200_000], &standard_ins());
    write(
        &dir.join("vo/vo.csv"),
        "source_timestamp,destination_timestamp,x,y,z,roll,pitch,yaw\n1200000,1100000,2,0,0,0,0,0\n",
    );
    let opts = OpenOptions {
        robotcar: RobotCarOptions {
            poses: PoseSource::Vo,
            ..RobotCarOptions::default()
        },
        ..OpenOptions::default()
    };
    let f = &Dataset::open_with(&dir, &opts).unwrap().sequences[0].frames;
    // Anchor: the INS at 1.1 s, (1, 2, 0) heading 0.2; then 2 m along that heading.
    let (s, c) = 0.2f64.sin_cos();
    assert!(close(f[0].pose.position(), [1.0, 2.0, 0.0], 1e-9));
    assert!(close(
        f[1].pose.position(),
        [1.0 + 2.0 * c, 2.0 + 2.0 * s, 0.0],
        1e-9
    ));
    assert_level_camera(&f[1].pose, 0.2);
}

#[test]
fn demosaic_of_a_hand_made_gbrg_mosaic() {
    // Values 10·(4·row + col + 1): a linear ramp, which bilinear interpolation reproduces exactly
    // in the interior. GBRG: row 0 is G B G B, row 1 is R G R G.
    let raw: Vec<u8> = (0..16).map(|i| 10 * (i + 1) as u8).collect();
    let img = demosaic_bilinear(&raw, 4, 4, BayerPattern::Gbrg);
    let px = |r: usize, c: usize| -> [u8; 3] {
        let i = 3 * (r * 4 + c);
        [img.data[i], img.data[i + 1], img.data[i + 2]]
    };
    // (1,1) green 60: red from left/right (50, 70), blue from above/below (20, 100).
    assert_eq!(px(1, 1), [60, 60, 60]);
    // (2,1) blue 100: red from the four diagonals (50, 70, 130, 150), green from the four axials.
    assert_eq!(px(2, 1), [100, 100, 100]);
    // Corner (0,0) green 10: the only red neighbour is below (50), the only blue one right (20).
    assert_eq!(px(0, 0), [50, 10, 20]);
    // (0,1) blue 20: red diagonals below (50, 70) → 60, green from 10, 30, 60 → 33.3 → 33.
    assert_eq!(px(0, 1), [60, 33, 20]);
    // Corner (0,3) blue 40: red diagonal (1,2) = 70, green (0,2) = 30 and (1,3) = 80 → 55.
    assert_eq!(px(0, 3), [70, 55, 40]);
    // (1,0) red 50: green from 10, 90, 60 → 53.3 → 53; blue from the diagonals (0,1), (2,1) → 60.
    assert_eq!(px(1, 0), [50, 53, 60]);

    // A uniform colour seen through the filters comes back uniform, everywhere.
    let (r, g, b) = (200u8, 120u8, 40u8);
    let mosaic: Vec<u8> = (0..6 * 4)
        .map(|i| [r, g, b][BayerPattern::Rggb.channel(i / 6, i % 6)])
        .collect();
    let flat = demosaic_bilinear(&mosaic, 6, 4, BayerPattern::Rggb);
    assert!(flat.data.chunks(3).all(|p| p == [r, g, b]));
}

#[test]
fn camera_directories_choose_the_pattern() {
    let tmp = tempfile::tempdir().unwrap();
    let raw: Vec<u8> = (0..16).map(|i| 10 * (i + 1) as u8).collect();
    let stereo = tmp.path().join("run/stereo/centre/5.png");
    let mono = tmp.path().join("run/mono_left/5.png");
    let plain = tmp.path().join("run/other/5.png");
    for p in [&stereo, &mono, &plain] {
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        write_bayer_png(p, 4, 4, &raw).unwrap();
    }
    assert_eq!(
        load_rgb(&stereo).unwrap(),
        demosaic_bilinear(&raw, 4, 4, BayerPattern::Gbrg)
    );
    assert_eq!(
        load_rgb(&mono).unwrap(),
        demosaic_bilinear(&raw, 4, 4, BayerPattern::Rggb)
    );
    // Anywhere else a grey PNG is a grey image.
    assert_eq!(&load_rgb(&plain).unwrap().data[..3], &[10, 10, 10]);
}

/// Two traversals with split files: one origin for both, splits from the files.
#[test]
fn traversals_share_one_origin_and_follow_the_split_files() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("street");
    traversal(&root.join("b-test"), &[1_000_000], &standard_ins());
    let shifted: Vec<String> = (0..3)
        .map(|k| {
            ins_line(
                2_000_000 + k * 100_000,
                [5_735_010.0, 620_000.0 + k as f64, -100.0],
                [0.0; 3],
            )
        })
        .collect();
    traversal(
        &root.join("a-train"),
        &[2_000_000, 2_100_000, 2_200_000],
        &shifted,
    );
    write(&root.join("TrainSplit.txt"), "a-train\n");
    write(&root.join("TestSplit.txt"), "b-test\n");
    let ds = Dataset::open(&root).unwrap();
    assert_eq!(ds.layout, Layout::RobotCar);
    let names: Vec<(&str, Split)> = ds.sequences.iter().map(|s| (s.name.as_str(), s.split)).collect();
    assert_eq!(names, [("a-train", Split::Train), ("b-test", Split::Test)]);
    // Origin: the first INS line of the first training traversal.
    assert!(close(
        ds.sequences[0].frames[2].pose.position(),
        [0.0, 2.0, 0.0],
        1e-9
    ));
    assert!(close(
        ds.sequences[1].frames[0].pose.position(),
        [-10.0, 0.0, 0.0],
        1e-9
    ));

    // A split naming a directory that is not a traversal.
    write(&root.join("TestSplit.txt"), "b-test\nnowhere\n");
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "{}:2: split names 'nowhere'",
            root.join("TestSplit.txt").display()
        )),
        "{e}"
    );
}

#[test]
fn subsampling_every_nth_and_by_distance() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    // Images every 10 ms from 1.0 s to 1.2 s: north advances 10 m/s for 0.1 s, then 20 m/s.
    let stamps: Vec<i64> = (0..=20).map(|k| 1_000_000 + k * 10_000).collect();
    traversal(&dir, &stamps, &standard_ins());
    let open = |every_nth, min_distance_m| {
        let opts = OpenOptions {
            robotcar: RobotCarOptions {
                every_nth,
                min_distance_m,
                ..RobotCarOptions::default()
            },
            ..OpenOptions::default()
        };
        Dataset::open_with(&dir, &opts).unwrap().sequences[0]
            .frames
            .clone()
    };
    let idx = |f: &[vidloc_data::Frame]| f.iter().map(|f| f.index).collect::<Vec<_>>();
    assert_eq!(idx(&open(5, 0.0)), [0, 5, 10, 15, 20]);
    // Along the track the camera moves √(1² + 2²)/10 ≈ 0.224 m per image in the first half and
    // √(2² + 0² + 0.5²)/10 ≈ 0.206 m in the second: at least 0.5 m apart keeps every third.
    assert_eq!(idx(&open(1, 0.5)), [0, 3, 6, 9, 12, 15, 18]);
    assert_eq!(idx(&open(2, 0.5)), [0, 4, 8, 12, 16, 20]);
}

// ---- malformed input: one error naming file and line --------------------------------------

fn open_err(root: &Path) -> String {
    Dataset::open(root).unwrap_err().to_string()
}

fn standard(dir: &Path) -> PathBuf {
    traversal(dir, &[1_000_000, 1_100_000], &standard_ins());
    dir.to_path_buf()
}

#[test]
fn missing_ins_column() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = standard(&tmp.path().join("run"));
    let ins = dir.join("gps/ins.csv");
    let text = std::fs::read_to_string(&ins)
        .unwrap()
        .replace(",pitch,yaw", ",pitch,heading");
    write(&ins, &text);
    assert_eq!(
        open_err(&dir),
        format!("{}:1: header lacks column(s) yaw", ins.display())
    );
}

#[test]
fn short_ins_line() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = standard(&tmp.path().join("run"));
    let ins = dir.join("gps/ins.csv");
    let mut text = std::fs::read_to_string(&ins).unwrap();
    text += "1300000,INS_SOLUTION_GOOD,51.7,-1.2\n";
    write(&ins, &text);
    assert_eq!(
        open_err(&dir),
        format!(
            "{}:5: expected 15 fields as in the header, found 4",
            ins.display()
        )
    );
}

#[test]
fn non_numeric_ins_value() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = standard(&tmp.path().join("run"));
    let ins = dir.join("gps/ins.csv");
    let text = std::fs::read_to_string(&ins)
        .unwrap()
        .replacen("620002", "62o002", 1);
    write(&ins, &text);
    assert_eq!(
        open_err(&dir),
        format!("{}:3: value: '62o002' is not a number", ins.display())
    );
}

#[test]
fn non_monotonic_ins_timestamps() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = standard(&tmp.path().join("run"));
    let ins = dir.join("gps/ins.csv");
    let text = std::fs::read_to_string(&ins)
        .unwrap()
        .replace("1200000,", "1050000,");
    write(&ins, &text);
    assert_eq!(
        open_err(&dir),
        format!(
            "{}:4: timestamp 1050000 is not after the previous one (1100000): timestamps must increase",
            ins.display()
        )
    );
}

#[test]
fn non_monotonic_image_timestamps() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = standard(&tmp.path().join("run"));
    let ts = dir.join("stereo.timestamps");
    write(&ts, "1000000 1\n1100000 1\n1100000 1\n");
    assert_eq!(
        open_err(&dir),
        format!(
            "{}:3: timestamp 1100000 is not after the previous one (1100000): timestamps must increase",
            ts.display()
        )
    );
    write(&ts, "1000000\n");
    assert_eq!(
        open_err(&dir),
        format!("{}:1: expected 2 fields (timestamp chunk), found 1", ts.display())
    );
}

#[test]
fn image_without_a_pose_in_range() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    traversal(&dir, &[1_000_000, 1_250_000], &standard_ins());
    assert_eq!(
        open_err(&dir),
        format!(
            "{}:2: no pose at t = 1250000 µs: the poses cover 1000000 to 1200000 µs",
            dir.join("stereo.timestamps").display()
        )
    );
}

#[test]
fn missing_image_file() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = standard(&tmp.path().join("run"));
    let png = dir.join("stereo/centre/1100000.png");
    std::fs::remove_file(&png).unwrap();
    assert_eq!(
        open_err(&dir),
        format!(
            "{}:2: image {} does not exist",
            dir.join("stereo.timestamps").display(),
            png.display()
        )
    );
}

#[test]
fn broken_vo_chain() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = standard(&tmp.path().join("run"));
    let vo = dir.join("vo/vo.csv");
    write(
        &vo,
        "source_timestamp,destination_timestamp,x,y,z,roll,pitch,yaw\n\
         1050000,1000000,1,0,0,0,0,0\n1100000,1060000,1,0,0,0,0,0\n",
    );
    let opts = OpenOptions {
        robotcar: RobotCarOptions {
            poses: PoseSource::Vo,
            ..RobotCarOptions::default()
        },
        ..OpenOptions::default()
    };
    assert_eq!(
        Dataset::open_with(&dir, &opts).unwrap_err().to_string(),
        format!(
            "{}:3: destination timestamp 1060000 does not continue the chain (the previous line's source is 1050000)",
            vo.display()
        )
    );
    write(
        &vo,
        "source_timestamp,destination_timestamp,x,y,z,roll,pitch\n1050000,1000000,1,0,0,0,0\n",
    );
    assert_eq!(
        Dataset::open_with(&dir, &opts).unwrap_err().to_string(),
        format!("{}:1: header lacks column(s) yaw", vo.display())
    );
}

#[test]
fn wrong_bayer_image_size_and_format() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = standard(&tmp.path().join("run"));
    let png = dir.join("stereo/centre/1100000.png");
    write_bayer_png(&png, 5, 4, &[7; 20]).unwrap();
    let e = load_rgb(&png).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: raw Bayer image is 5×4; a Bayer mosaic needs an even width and height of at least 2",
            png.display()
        )
    );
    // `vidloc dataset check` finds it from the header alone.
    let report = check(&dir, &OpenOptions::default()).unwrap();
    let problems: Vec<String> = report.problems.iter().map(|p| p.to_string()).collect();
    assert_eq!(problems, [e]);

    // An RGB image where the raw mosaic belongs.
    vidloc_data::sevenscenes::write_color_png(&png, 4, 4, &[9; 48]).unwrap();
    assert_eq!(
        load_rgb(&png).unwrap_err().to_string(),
        format!(
            "{}: expected a raw 8-bit single-channel Bayer image (RobotCar camera), found 8-bit with 3 channel(s)",
            png.display()
        )
    );
}

#[test]
fn writers_and_reader_agree() {
    use vidloc_data::robotcar::{InsRow, VoRow, write_image_timestamps, write_ins_csv, write_vo_csv};
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let poses: Vec<Pose> = (0..5)
        .map(|k| {
            let k = k as f64;
            se3_from_xyzrpy([
                5_700_000.0 + 3.0 * k,
                600_000.0 - k,
                -90.0 + 0.1 * k,
                0.01 * k,
                -0.02,
                0.3 * k,
            ])
        })
        .collect();
    let stamps: Vec<i64> = (0..5).map(|k| 1_500_000 + k * 50_000).collect();
    let rows: Vec<InsRow> = stamps
        .iter()
        .zip(&poses)
        .map(|(&t_us, &pose)| InsRow {
            t_us,
            pose,
            velocity: [0.0; 3],
            lat_lon_alt: [51.7, -1.2, 100.0],
        })
        .collect();
    std::fs::create_dir_all(dir.join("gps")).unwrap();
    std::fs::create_dir_all(dir.join("vo")).unwrap();
    std::fs::create_dir_all(dir.join("stereo/centre")).unwrap();
    write_ins_csv(&dir.join("gps/ins.csv"), &rows, "30U").unwrap();
    let vo: Vec<VoRow> = (1..5)
        .map(|k| VoRow {
            source_us: stamps[k],
            destination_us: stamps[k - 1],
            motion: poses[k - 1].inverse().compose(&poses[k]),
        })
        .collect();
    write_vo_csv(&dir.join("vo/vo.csv"), &vo).unwrap();
    write_image_timestamps(&dir.join("stereo.timestamps"), &stamps, 1).unwrap();
    for t in &stamps {
        write_bayer_png(&dir.join(format!("stereo/centre/{t}.png")), 4, 4, &[1; 16]).unwrap();
    }
    let ins = Dataset::open(&dir).unwrap();
    let vo_opts = OpenOptions {
        robotcar: RobotCarOptions {
            poses: PoseSource::Vo,
            ..RobotCarOptions::default()
        },
        ..OpenOptions::default()
    };
    let vo = Dataset::open_with(&dir, &vo_opts).unwrap();
    let origin = poses[0].translation;
    for (k, p) in poses.iter().enumerate() {
        let t: Vec3 = std::array::from_fn(|i| p.translation[i] - origin[i]);
        for ds in [&ins, &vo] {
            let got = ds.sequences[0].frames[k].pose;
            assert!(
                close(got.position(), t, 1e-5),
                "{k}: {:?} vs {t:?}",
                got.position()
            );
            let forward = got.orientation().rotate([0.0, 0.0, 1.0]);
            assert!(close(forward, p.rotation.rotate([1.0, 0.0, 0.0]), 1e-7));
        }
    }
}
