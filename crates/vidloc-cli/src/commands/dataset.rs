//! `vidloc dataset`: detect a dataset's layout, summarise it, validate every file, measure the
//! loader, write the training pose statistics, and export it as TUM RGB-D folders.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};
use vidloc_data::image::InputMode;
use vidloc_data::loadbench::{LoadBenchRequest, bench_dataset};
use vidloc_data::robotcar::euler::se3_from_xyzrpy;
use vidloc_data::robotcar::{PoseSource, RobotCarCamera, RobotCarOptions};
use vidloc_data::summary::{check, summarize};
use vidloc_data::tum_export::export_tum;
use vidloc_data::{Dataset, OpenOptions, PoseStats, Split};
use vidloc_geometry::Pose;

/// Inspect and validate datasets (7-Scenes, Cambridge Landmarks, TUM RGB-D, Oxford RobotCar,
/// synthetic scenes, COLMAP text models, transforms.json).
#[derive(Args)]
pub struct DatasetArgs {
    #[command(subcommand)]
    command: DatasetCommand,
}

#[derive(Subcommand)]
enum DatasetCommand {
    /// Validate every file (poses, list lines, image headers, depth bit depth); list every
    /// problem with file, line and reason; exit 1 if there is any.
    Check(DirArgs),
    /// Print layout, frames per split and sequence, image sizes and spatial extent (no deep
    /// validation).
    Info(DirArgs),
    /// Measure loader throughput in frames/s: a first pass that decodes every frame and writes
    /// the cache, a pass reading the cache file, and an epoch from the loaded store.
    BenchLoad(BenchLoadArgs),
    /// Compute translation mean/std over the training split and write them as JSON.
    PoseStats(PoseStatsArgs),
    /// Write the dataset in another layout: `--format tum` gives one TUM RGB-D folder per split
    /// (depth 5000 units per metre, 0 = no reading) plus scene.json and split files.
    Export(ExportArgs),
}

/// Layouts `vidloc dataset export` writes.
#[derive(Clone, Copy, clap::ValueEnum)]
enum ExportFormat {
    /// TUM RGB-D folders (rgb.txt, depth.txt, groundtruth.txt, rgb/, depth/).
    Tum,
}

#[derive(Args)]
struct ExportArgs {
    #[command(flatten)]
    dataset: DirArgs,
    /// Output layout.
    #[arg(long, value_enum)]
    format: ExportFormat,
    /// Output directory (must not exist; written as OUT.partial and renamed when complete).
    #[arg(long, short)]
    out: PathBuf,
}

#[derive(Args)]
struct DirArgs {
    /// Dataset root: a 7-Scenes/synthetic scene directory, a Cambridge scene directory, a TUM
    /// sequence directory (or a directory of TUM sequences), a RobotCar traversal (or a
    /// directory of traversals, e.g. `vidloc synth --scene street`), a COLMAP project
    /// (sparse/0/*.txt + images/), or a directory with transforms.json; own data takes its
    /// splits from split.txt.
    dir: PathBuf,
    /// TUM RGB-D only: largest time difference, seconds, for associating colour with depth and
    /// ground truth.
    #[arg(long, default_value_t = vidloc_data::tum::DEFAULT_TOLERANCE_S)]
    tum_tolerance: f64,
    /// RobotCar only: camera (stereo_centre, stereo_left, stereo_right, mono_left, mono_right,
    /// mono_rear).
    #[arg(long, default_value = "stereo_centre")]
    robotcar_camera: RobotCarCamera,
    /// RobotCar only: pose source, `ins` (gps/ins.csv) or `vo` (vo/vo.csv chained).
    #[arg(long, default_value = "ins")]
    robotcar_poses: PoseSource,
    /// RobotCar only: camera pose in the vehicle frame as the SDK's `x,y,z,roll,pitch,yaw`
    /// (metres, radians; default identity).
    #[arg(long, value_delimiter = ',', num_args = 6)]
    robotcar_extrinsics: Option<Vec<f64>>,
    /// RobotCar only: local origin `northing,easting,down` (default: the first INS line).
    #[arg(long, value_delimiter = ',', num_args = 3)]
    robotcar_origin: Option<Vec<f64>>,
    /// RobotCar only: keep every n-th image.
    #[arg(long, default_value_t = 1)]
    robotcar_every_nth: usize,
    /// RobotCar only: drop images closer than this many metres to the last kept one.
    #[arg(long, default_value_t = 0.0)]
    robotcar_min_distance: f64,
}

impl DirArgs {
    fn options(&self) -> anyhow::Result<OpenOptions> {
        if !(self.tum_tolerance.is_finite() && self.tum_tolerance >= 0.0) {
            anyhow::bail!("--tum-tolerance must be a non-negative number of seconds");
        }
        let robotcar = RobotCarOptions {
            camera: self.robotcar_camera,
            poses: self.robotcar_poses,
            origin: self.robotcar_origin.as_ref().map(|v| [v[0], v[1], v[2]]),
            camera_to_vehicle: self.robotcar_extrinsics.as_ref().map_or(Pose::IDENTITY, |v| {
                se3_from_xyzrpy([v[0], v[1], v[2], v[3], v[4], v[5]])
            }),
            every_nth: self.robotcar_every_nth,
            min_distance_m: self.robotcar_min_distance,
        };
        Ok(OpenOptions {
            tum_tolerance_s: self.tum_tolerance,
            robotcar,
        })
    }
}

#[derive(Args)]
struct BenchLoadArgs {
    #[command(flatten)]
    dataset: DirArgs,
    /// Split to load.
    #[arg(long, default_value = "train")]
    split: Split,
    /// Input channels: rgb, rgbd or depth.
    #[arg(long, default_value = "rgb")]
    mode: InputMode,
    /// Stored (cached) resolution: frames are resized so that their shorter side is this many
    /// pixels.
    #[arg(long, default_value_t = 256)]
    shorter_side: u32,
    /// Network input: square random crop of this many pixels, with colour jitter (training
    /// view).
    #[arg(long, default_value_t = 224)]
    crop: u32,
    /// Cache directory; default: a temporary directory removed afterwards, so that the first
    /// pass always decodes.
    #[arg(long)]
    cache_dir: Option<PathBuf>,
    /// Seed of the augmentation streams.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

#[derive(Args)]
struct PoseStatsArgs {
    #[command(flatten)]
    dataset: DirArgs,
    /// Output JSON file ({"mean": [x, y, z], "std": [x, y, z]}, metres).
    #[arg(long, short)]
    out: PathBuf,
}

/// Runs a `vidloc dataset` subcommand.
pub fn run(args: DatasetArgs) -> anyhow::Result<ExitCode> {
    match args.command {
        DatasetCommand::Check(a) => run_check(&a),
        DatasetCommand::Info(a) => {
            let ds = Dataset::open_with(&a.dir, &a.options()?)?;
            out!("{}", summarize(&ds).render());
            Ok(ExitCode::SUCCESS)
        }
        DatasetCommand::BenchLoad(a) => run_bench(&a),
        DatasetCommand::Export(a) => {
            let ds = Dataset::open_with(&a.dataset.dir, &a.dataset.options()?)?;
            let ExportFormat::Tum = a.format;
            out!("{}", export_tum(&ds, &a.out)?.render());
            Ok(ExitCode::SUCCESS)
        }
        DatasetCommand::PoseStats(a) => {
            let ds = Dataset::open_with(&a.dataset.dir, &a.dataset.options()?)?;
            let stats = PoseStats::from_dataset(&ds)?;
            stats.save(&a.out)?;
            outln!("{}", stats.describe(ds.frame_count(Split::Train), &a.out));
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn run_check(a: &DirArgs) -> anyhow::Result<ExitCode> {
    // A dataset that cannot even be scanned is what `check` is there to find: a problem (exit 1),
    // not a failure of the command (exit 2).
    let report = match check(&a.dir, &a.options()?) {
        Ok(report) => report,
        Err(e) => {
            let e = anyhow::Error::from(e);
            outln!("problem: {e:#}");
            eprintln!("error: {e:#}");
            return Ok(ExitCode::FAILURE);
        }
    };
    out!("{}", report.render());
    if report.problems.is_empty() {
        return Ok(ExitCode::SUCCESS);
    }
    eprintln!(
        "error: {} problem(s) in {}",
        report.problems.len(),
        a.dir.display()
    );
    Ok(ExitCode::FAILURE)
}

fn run_bench(a: &BenchLoadArgs) -> anyhow::Result<ExitCode> {
    let ds = Dataset::open_with(&a.dataset.dir, &a.dataset.options()?)?;
    let request = LoadBenchRequest {
        split: a.split,
        mode: a.mode,
        shorter_side: a.shorter_side,
        crop: a.crop,
        cache_dir: a.cache_dir.clone(),
        seed: a.seed,
    };
    out!("{}", bench_dataset(&ds, &request)?.render());
    Ok(ExitCode::SUCCESS)
}
