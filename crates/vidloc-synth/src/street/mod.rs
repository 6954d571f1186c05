//! `street`: an outdoor driving route in the Oxford RobotCar layout, the stand-in for the
//! paper's RobotCar experiments.
//!
//! A car drives laps of a city block ([`scene`]: road, façades from a small palette of repeated
//! designs, shop signs, trees, lamp posts, sky) at 5–15 m/s, slowing for the corners
//! ([`route`]). Every traversal starts at another place on the loop, at another time of day and
//! in other weather ([`weather`]). The output is what [`vidloc_data::robotcar`] reads:
//!
//! ```text
//! <out>/TrainSplit.txt, TestSplit.txt      traversal names (the last third is the test split)
//! <out>/scene.json                         every parameter (generator provenance)
//! <out>/<YYYY-MM-DD-HH-MM-SS>/stereo.timestamps
//! <out>/<…>/stereo/centre/<timestamp>.png  raw Bayer GBRG mosaics of the rendered view
//! <out>/<…>/gps/ins.csv                    50 Hz vehicle poses: UTM-like northing/easting/down,
//!                                          roll/pitch/yaw, velocities, latitude/longitude
//! <out>/<…>/vo/vo.csv                      motion between consecutive images (exact: no drift)
//! ```
//!
//! **Frames.** The scene is built in the synthetic scenes' z-up world and written in
//! north-east-down: north = x, east = −y, down = −z, offset to northing 5 735 000 m, easting
//! 620 000 m (UTM zone 30U, Oxford). The vehicle frame (x forward, y right, z down) is the
//! camera's (identity extrinsics), so the reader's camera poses are the rendered ones expressed
//! in NED relative to its origin.

pub mod route;
pub mod scene;
pub mod weather;

use std::path::Path;
use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use vidloc_data::atomic::Commit;
use vidloc_data::image::bayer::BayerPattern;
use vidloc_data::robotcar::{
    InsRow, RobotCarCamera, VoRow, camera_axes, image_file_name, write_bayer_png_committed,
    write_image_timestamps, write_ins_csv, write_vo_csv,
};
use vidloc_data::sevenscenes::{SCENE_JSON, TEST_SPLIT, TRAIN_SPLIT};
use vidloc_data::{Intrinsics, Split};
use vidloc_geometry::{CamToWorld, Pose, Quat, Vec3};

use self::route::{Drive, Driving, Loop};
use self::weather::Weather;
use crate::camera::Camera;
use crate::lighting::Appearance;
use crate::output::{check_destination, publish, render_frames, staging_dir};
use crate::render::Renderer;
use crate::seeds::{Stream, derive};
use crate::{SynthError, SynthOptions, SynthReport};

/// UTM-like offset of the world origin: northing, easting, down (metres).
pub const UTM_ORIGIN: Vec3 = [5_735_000.0, 620_000.0, -70.0];
/// Rate of the INS samples, Hz.
pub const INS_RATE_HZ: f64 = 50.0;
/// INS samples start this long before the first image and end this long after the last.
const INS_MARGIN_S: f64 = 0.2;
/// Start of the first traversal: 2014-12-02 00:00:00 UTC, microseconds.
const FIRST_DAY_US: i64 = 1_417_478_400_000_000;
const DAY_US: i64 = 86_400_000_000;

/// One traversal, planned.
#[derive(Debug, Clone, Serialize)]
pub struct TraversalPlan {
    /// Directory name, `YYYY-MM-DD-HH-MM-SS` of its first image.
    pub name: String,
    pub split: Split,
    pub weather: Weather,
    pub appearance: Appearance,
    pub driving: Driving,
    /// Time of the first image, microseconds (UNIX).
    pub start_us: i64,
    /// Distance driven between the first and the last image, metres.
    pub distance_m: f64,
    pub min_speed_mps: f64,
    pub max_speed_mps: f64,
    #[serde(skip)]
    stamps_us: Vec<i64>,
    /// The motion (its millisecond samples stay out of `scene.json`).
    #[serde(skip)]
    drive: Arc<Drive>,
}

impl TraversalPlan {
    /// Seconds since the first image at time `t_us`.
    fn local_s(&self, t_us: i64) -> f64 {
        (t_us - self.start_us) as f64 * 1e-6
    }

    /// Image timestamps, microseconds.
    pub fn stamps_us(&self) -> &[i64] {
        &self.stamps_us
    }

    /// The rendered camera (z-up world, vidloc axes) at `t_us`.
    pub fn camera_at(&self, t_us: i64) -> CamToWorld {
        self.drive.camera(self.local_s(t_us))
    }
}

/// The vehicle pose in north-east-down (UTM offset included) of a camera pose in the z-up
/// world: `F · T_world_cam · A⁻¹` with `F` = diag(1, −1, −1) and `A` the camera-axes rotation of
/// the RobotCar reader.
pub fn vehicle_ned(camera: &CamToWorld) -> Pose {
    let f = Quat::from_wxyz(0.0, 1.0, 0.0, 0.0).expect("unit quaternion");
    let p = camera.position();
    let rot = f * camera.orientation() * camera_axes().inverse();
    Pose::new(
        rot.canonical(),
        [UTM_ORIGIN[0] + p[0], UTM_ORIGIN[1] - p[1], UTM_ORIGIN[2] - p[2]],
    )
}

/// `YYYY-MM-DD-HH-MM-SS` of a UNIX time in microseconds (UTC).
fn date_time_name(t_us: i64) -> String {
    let secs = t_us.div_euclid(1_000_000);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}-{:02}-{:02}-{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// Plans every traversal: weather, driving style, timestamps.
pub fn plan_traversals(opts: &SynthOptions) -> Vec<TraversalPlan> {
    let first_test = opts.sequences - opts.test_sequences();
    (0..opts.sequences)
        .map(|k| {
            let mut rng = ChaCha8Rng::seed_from_u64(derive(opts.seed, Stream::Sequence, k as u64, 0));
            let weather = Weather::of_traversal(k);
            let appearance = weather.appearance(&mut rng, opts.sensor_noise);
            let driving = Driving {
                cruise_mps: rng.random_range(10.0..13.5),
                corner_mps: rng.random_range(5.5..7.5),
                weave_m: rng.random_range(0.1..0.4),
                weave_wavelength_m: rng.random_range(60.0..120.0),
                weave_phase: rng.random_range(0.0..std::f64::consts::TAU),
                pitch_rad: rng.random_range(0.002..0.006),
                start_m: rng.random_range(0.0..scene::LANE.perimeter()),
            };
            let minutes = rng.random_range(0..60i64);
            let start_us = FIRST_DAY_US
                + k as i64 * DAY_US
                + (weather.hour() as i64 * 3600 + minutes * 60 + rng.random_range(0..60)) * 1_000_000
                + rng.random_range(0..1_000_000);
            let stamps_us: Vec<i64> = (0..opts.frames)
                .map(|f| start_us + (f as f64 * 1e6 / opts.frame_rate_hz).round() as i64)
                .collect();
            let duration = (stamps_us[stamps_us.len() - 1] - start_us) as f64 * 1e-6;
            let drive = Drive::new(
                scene::LANE,
                driving,
                -INS_MARGIN_S - 0.1,
                duration + INS_MARGIN_S + 0.1,
            );
            let speeds: Vec<f64> = (0..=((duration * 10.0).ceil() as usize))
                .map(|i| drive.speed(i as f64 * 0.1))
                .collect();
            TraversalPlan {
                name: date_time_name(start_us),
                split: if k >= first_test {
                    Split::Test
                } else {
                    Split::Train
                },
                weather,
                appearance,
                driving,
                start_us,
                distance_m: drive.arc_length(duration) - drive.arc_length(0.0),
                min_speed_mps: speeds.iter().copied().fold(f64::INFINITY, f64::min),
                max_speed_mps: speeds.iter().copied().fold(0.0, f64::max),
                stamps_us,
                drive: Arc::new(drive),
            }
        })
        .collect()
}

/// The 50 Hz INS lines of a traversal.
fn ins_rows(plan: &TraversalPlan) -> Vec<InsRow> {
    let step = (1e6 / INS_RATE_HZ).round() as i64;
    let margin = (INS_MARGIN_S * 1e6) as i64;
    let (first, last) = (
        plan.start_us - margin,
        plan.stamps_us[plan.stamps_us.len() - 1] + margin,
    );
    let lat0 = 51.7520f64;
    let mut rows = Vec::new();
    let mut t = first;
    while t < last + step {
        let pose = vehicle_ned(&plan.camera_at(t));
        let ahead = vehicle_ned(&plan.camera_at(t + 1000)).translation;
        let velocity = std::array::from_fn(|k| (ahead[k] - pose.translation[k]) / 1e-3);
        let (dn, de) = (
            pose.translation[0] - UTM_ORIGIN[0],
            pose.translation[1] - UTM_ORIGIN[1],
        );
        rows.push(InsRow {
            t_us: t,
            pose,
            velocity,
            lat_lon_alt: [
                lat0 + dn / 111_320.0,
                -1.2577 + de / (111_320.0 * lat0.to_radians().cos()),
                -pose.translation[2],
            ],
        });
        t += step;
    }
    rows
}

/// The VO lines of a traversal: each image's vehicle pose in the previous image's.
fn vo_rows(plan: &TraversalPlan) -> Vec<VoRow> {
    let poses: Vec<Pose> = plan
        .stamps_us
        .iter()
        .map(|&t| vehicle_ned(&plan.camera_at(t)))
        .collect();
    plan.stamps_us
        .windows(2)
        .zip(poses.windows(2))
        .map(|(t, p)| VoRow {
            source_us: t[1],
            destination_us: t[0],
            motion: p[0].inverse().compose(&p[1]),
        })
        .collect()
}

/// Samples an RGB image (`3·w·h`, interleaved) through a Bayer filter.
pub fn mosaic(rgb: &[u8], width: u32, height: u32, pattern: BayerPattern) -> Vec<u8> {
    let w = width as usize;
    (0..w * height as usize)
        .map(|i| rgb[3 * i + pattern.channel(i / w, i % w)])
        .collect()
}

/// Everything `scene.json` records.
#[derive(Serialize)]
struct StreetJson<'a> {
    generator: &'static str,
    version: &'static str,
    scene: &'static str,
    layout: &'static str,
    seed: u64,
    options: &'a SynthOptions,
    /// The rendering camera (the images are not undistorted: there is no distortion).
    intrinsics: Intrinsics,
    frame_rate_hz: f64,
    ins_rate_hz: f64,
    utm_origin_ned: Vec3,
    world_frame: &'static str,
    lane: Loop,
    traversals: &'a [TraversalPlan],
}

/// Renders the street into `out` in the RobotCar layout, calling `progress` once per image.
pub fn render_street(
    opts: &SynthOptions,
    out: &Path,
    progress: &(dyn Fn() + Sync),
) -> Result<SynthReport, SynthError> {
    opts.validate()?;
    if opts.width % 2 == 1 || opts.height % 2 == 1 {
        return Err(SynthError::Options(format!(
            "the street is written as Bayer mosaics: --width and --height must be even, got {}×{}",
            opts.width, opts.height
        )));
    }
    check_destination(out, opts.force)?;
    let scene = scene::build();
    let camera = Camera::seven_scenes(opts.width, opts.height)?;
    let renderer = Renderer::new(&scene, camera);
    let plans = plan_traversals(opts);

    let tmp = staging_dir(out)?;
    let root = tmp.path();
    let image_dir = RobotCarCamera::StereoCentre.image_dir();
    for p in &plans {
        let dir = root.join(&p.name);
        for sub in [image_dir, "gps", "vo"] {
            let d = dir.join(sub);
            std::fs::create_dir_all(&d).map_err(|e| SynthError::io(&d, e))?;
        }
        write_image_timestamps(
            &dir.join(RobotCarCamera::StereoCentre.timestamps_file()),
            &p.stamps_us,
            1,
        )?;
        write_ins_csv(&dir.join("gps/ins.csv"), &ins_rows(p), "30U")?;
        write_vo_csv(&dir.join("vo/vo.csv"), &vo_rows(p))?;
    }

    let frame_counts: Vec<usize> = plans.iter().map(|p| p.stamps_us.len()).collect();
    let (frames, render_seconds) =
        render_frames(&frame_counts, camera.pixels(), progress, |s, f, rgb, depth| {
            let plan = &plans[s];
            let t = plan.stamps_us[f];
            let noise_seed = derive(opts.seed, Stream::Noise, s as u64, f as u64);
            renderer.render(&plan.camera_at(t), &plan.appearance, noise_seed, rgb, depth);
            let raw = mosaic(rgb, camera.width, camera.height, BayerPattern::Gbrg);
            let path = root.join(&plan.name).join(image_dir).join(image_file_name(t));
            // A plain write: the staging directory is synced once and published whole.
            write_bayer_png_committed(&path, camera.width, camera.height, &raw, Commit::Staged)?;
            Ok(())
        })?;

    for (file, split) in [(TRAIN_SPLIT, Split::Train), (TEST_SPLIT, Split::Test)] {
        let names: String = plans
            .iter()
            .filter(|p| p.split == split)
            .map(|p| format!("{}\n", p.name))
            .collect();
        let path = root.join(file);
        std::fs::write(&path, names).map_err(|e| SynthError::io(&path, e))?;
    }
    let json = StreetJson {
        generator: "vidloc-synth",
        version: env!("CARGO_PKG_VERSION"),
        scene: "street",
        layout: "Oxford RobotCar",
        seed: opts.seed,
        options: opts,
        intrinsics: camera.0,
        frame_rate_hz: opts.frame_rate_hz,
        ins_rate_hz: INS_RATE_HZ,
        utm_origin_ned: UTM_ORIGIN,
        world_frame: "scene built z-up (x, y, z); written north-east-down: north = x, east = -y, \
                      down = -z, plus utm_origin_ned; vehicle axes x forward, y right, z down = camera",
        lane: scene::LANE,
        traversals: &plans,
    };
    let json_path = root.join(SCENE_JSON);
    let text = serde_json::to_string_pretty(&json)
        .map_err(|e| SynthError::output(&json_path, format!("cannot encode: {e}")))?;
    std::fs::write(&json_path, text).map_err(|e| SynthError::io(&json_path, e))?;

    publish(tmp, out, opts.force)?;
    let numbers = |split: Split| -> Vec<u32> {
        (0..plans.len())
            .filter(|&k| plans[k].split == split)
            .map(|k| k as u32 + 1)
            .collect()
    };
    Ok(SynthReport {
        out: out.to_path_buf(),
        frames,
        train_sequences: numbers(Split::Train),
        test_sequences: numbers(Split::Test),
        aliased_frames: 0,
        render_seconds,
        frames_per_second: frames as f64 / render_seconds.max(1e-9),
    })
}
