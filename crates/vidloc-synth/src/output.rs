//! Writing a scene to disk in the 7-Scenes layout, atomically.
//!
//! Everything is rendered into a sibling directory `<out>.tmp-XXXXXX` that is renamed to `<out>`
//! only once every frame, both split files and `scene.json` are written: an interrupted run
//! leaves at most a `.tmp-` directory, never something that looks like a finished dataset. The
//! next run into the same `<out>` removes such leftovers (and a `<out>.old-XXXXXX` left by a kill
//! during publishing): while writing, a run holds an exclusive lock on `.<out>.lock` beside
//! `<out>` (removed when it ends), so a run that gets the lock knows every staging directory of
//! `<out>` is a leftover, and two runs never write one output at once.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;
use vidloc_data::atomic::{Commit, publish_dir};
use vidloc_data::sevenscenes::{
    SCENE_JSON, TEST_SPLIT, TRAIN_SPLIT, color_file_name, depth_file_name, pose_file_name, sequence_dir_name,
    write_color_png_committed, write_depth_png_mm_committed, write_pose_txt_committed, write_split_file,
};
use vidloc_data::{Intrinsics, Split};

use crate::camera::Camera;
use crate::plan::{SequencePlan, plan_sequences};
use crate::presets::{Preset, SceneSpec};
use crate::render::Renderer;
use crate::seeds::{Stream, derive};
use crate::{SynthError, SynthOptions, SynthReport};

/// Everything `scene.json` records: enough to regenerate the dataset and to know what is in it.
#[derive(Serialize)]
struct SceneJson<'a> {
    generator: &'static str,
    version: &'static str,
    preset: Preset,
    seed: u64,
    options: &'a SynthOptions,
    /// Colour and depth share this camera; the data reader takes the depth intrinsics from here.
    intrinsics: Intrinsics,
    frame_rate_hz: f64,
    world_frame: &'static str,
    sequences: &'a [SequencePlan],
    aliased_frames: usize,
    spec: &'a SceneSpec,
}

/// Renders `preset` with `opts` into the dataset directory `out`, calling `progress` once per
/// finished frame (from any thread).
pub fn render_scene(
    preset: Preset,
    opts: &SynthOptions,
    out: &Path,
    progress: &(dyn Fn() + Sync),
) -> Result<SynthReport, SynthError> {
    opts.validate()?;
    check_destination(out, opts.force)?;
    let mut spec = preset.build();
    spec.trajectory.fps = opts.frame_rate_hz;
    let camera = Camera::seven_scenes(opts.width, opts.height)?;
    let renderer = Renderer::new(&spec.scene, camera);
    let plans = plan_sequences(&spec, opts, &renderer)?;

    let tmp = staging_dir(out)?;
    let root = tmp.path();
    for p in &plans {
        let dir = root.join(sequence_dir_name(p.number));
        std::fs::create_dir(&dir).map_err(|e| SynthError::io(&dir, e))?;
    }

    let frame_counts: Vec<usize> = plans.iter().map(|p| p.poses.len()).collect();
    let (frames, render_seconds) =
        render_frames(&frame_counts, camera.pixels(), progress, |s, f, rgb, depth| {
            let plan = &plans[s];
            let noise_seed = derive(opts.seed, Stream::Noise, s as u64, f as u64);
            renderer.render(&plan.poses[f], &plan.appearance, noise_seed, rgb, depth);
            let dir = root.join(sequence_dir_name(plan.number));
            // Plain writes: the staging directory is synced once and published whole.
            let (w, h, staged) = (camera.width, camera.height, Commit::Staged);
            write_color_png_committed(&dir.join(color_file_name(f)), w, h, rgb, staged)?;
            write_depth_png_mm_committed(&dir.join(depth_file_name(f)), w, h, depth, staged)?;
            write_pose_txt_committed(&dir.join(pose_file_name(f)), &plan.poses[f], staged)?;
            Ok(())
        })?;

    let numbers = |split: Split| -> Vec<u32> {
        plans
            .iter()
            .filter(|p| p.split == split)
            .map(|p| p.number)
            .collect()
    };
    let (train, test) = (numbers(Split::Train), numbers(Split::Test));
    write_split_file(&root.join(TRAIN_SPLIT), &train)?;
    write_split_file(&root.join(TEST_SPLIT), &test)?;
    let aliased_frames = plans.iter().map(SequencePlan::aliased_frames).sum();
    let json = SceneJson {
        generator: "vidloc-synth",
        version: env!("CARGO_PKG_VERSION"),
        preset,
        seed: opts.seed,
        options: opts,
        intrinsics: camera.0,
        frame_rate_hz: spec.trajectory.fps,
        world_frame: "metres, z up, floor at z = 0; poses are camera-to-world, camera x right, y down, z forward",
        sequences: &plans,
        aliased_frames,
        spec: &spec,
    };
    let text = serde_json::to_string_pretty(&json)
        .map_err(|e| SynthError::output(&root.join(SCENE_JSON), format!("cannot encode: {e}")))?;
    let json_path = root.join(SCENE_JSON);
    std::fs::write(&json_path, text).map_err(|e| SynthError::io(&json_path, e))?;

    publish(tmp, out, opts.force)?;
    Ok(SynthReport {
        out: out.to_path_buf(),
        frames,
        train_sequences: train,
        test_sequences: test,
        aliased_frames,
        render_seconds,
        frames_per_second: frames as f64 / render_seconds.max(1e-9),
    })
}

/// Renders every frame `f < frame_counts[s]` of every sequence `s` in parallel: `frame` gets
/// per-thread colour (`3·pixels` bytes) and depth (`pixels` floats) buffers to render into and
/// write out; `progress` ticks once per frame. Returns the frames written and the seconds taken.
pub(crate) fn render_frames(
    frame_counts: &[usize],
    pixels: usize,
    progress: &(dyn Fn() + Sync),
    frame: impl Fn(usize, usize, &mut [u8], &mut [f32]) -> Result<(), SynthError> + Sync,
) -> Result<(usize, f64), SynthError> {
    let start = Instant::now();
    let jobs: Vec<(usize, usize)> = frame_counts
        .iter()
        .enumerate()
        .flat_map(|(s, &n)| (0..n).map(move |f| (s, f)))
        .collect();
    let written = AtomicUsize::new(0);
    jobs.par_iter().try_for_each_init(
        || (vec![0u8; 3 * pixels], vec![0f32; pixels]),
        |(rgb, depth), &(s, f)| -> Result<(), SynthError> {
            frame(s, f, rgb, depth)?;
            written.fetch_add(1, Ordering::Relaxed);
            progress();
            Ok(())
        },
    )?;
    Ok((written.into_inner(), start.elapsed().as_secs_f64()))
}

/// Refuses an output path that is a file, or a non-empty directory without `force`, or (even with
/// `force`) a non-empty directory that is not a previous vidloc synth output.
pub(crate) fn check_destination(out: &Path, force: bool) -> Result<(), SynthError> {
    if !out.exists() {
        return Ok(());
    }
    if !out.is_dir() {
        return Err(SynthError::output(out, "exists and is not a directory"));
    }
    let mut entries = std::fs::read_dir(out).map_err(|e| SynthError::io(out, e))?;
    if entries.next().is_none() {
        return Ok(());
    }
    if !force {
        return Err(SynthError::output(
            out,
            "directory is not empty (pass --force to replace it)",
        ));
    }
    if !out.join(SCENE_JSON).is_file() {
        return Err(SynthError::output(
            out,
            format!(
                "refusing to replace a non-empty directory without a {SCENE_JSON}: it does not look like a synthetic scene"
            ),
        ));
    }
    Ok(())
}

/// A staging directory of one output, and the lock that reserves the output while it is written.
pub(crate) struct Staging {
    dir: tempfile::TempDir,
    lock: OutputLock,
}

impl Staging {
    pub(crate) fn path(&self) -> &Path {
        self.dir.path()
    }
}

/// The held lock file `.<out>.lock`, removed when the run ends (published or failed).
struct OutputLock {
    path: PathBuf,
    _file: std::fs::File,
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        // Removed while still held; a run that opened it just before sees an unlinked file and
        // still excludes nobody but itself (at worst two runs racing for one output at the same
        // instant skip each other's leftovers).
        let _ = std::fs::remove_file(&self.path);
    }
}

/// A fresh staging directory `<out>.tmp-XXXXXX` beside `out`, after taking `out`'s lock and
/// removing the staging leftovers of killed runs (see the module docs).
pub(crate) fn staging_dir(out: &Path) -> Result<Staging, SynthError> {
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent).map_err(|e| SynthError::io(&parent, e))?;
    let name = out
        .file_name()
        .ok_or_else(|| SynthError::output(out, "output path has no directory name"))?
        .to_string_lossy()
        .into_owned();
    let lock_path = parent.join(format!(".{name}.lock"));
    let lock = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&lock_path)
        .map_err(|e| SynthError::io(&lock_path, e))?;
    match lock.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            return Err(SynthError::output(
                out,
                "another vidloc synth is writing this output now",
            ));
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(SynthError::io(&lock_path, e)),
    }
    remove_leftovers(&parent, &name)?;
    let dir = tempfile::Builder::new()
        .prefix(&format!("{name}.tmp-"))
        .rand_bytes(6)
        .tempdir_in(&parent)
        .map_err(|e| SynthError::io(&parent, e))?;
    Ok(Staging {
        dir,
        lock: OutputLock {
            path: lock_path,
            _file: lock,
        },
    })
}

/// Removes `<name>.tmp-XXXXXX` and `<name>.old-XXXXXX` directories in `parent` (the caller holds
/// the output's lock, so no run is using them).
fn remove_leftovers(parent: &Path, name: &str) -> Result<(), SynthError> {
    let entries = std::fs::read_dir(parent).map_err(|e| SynthError::io(parent, e))?;
    for entry in entries.flatten() {
        let file_name = entry.file_name().to_string_lossy().into_owned();
        let leftover = [".tmp-", ".old-"].iter().any(|tag| {
            file_name
                .strip_prefix(name)
                .and_then(|rest| rest.strip_prefix(tag))
                .is_some_and(|suffix| suffix.len() == 6 && suffix.bytes().all(|b| b.is_ascii_alphanumeric()))
        });
        if leftover && entry.file_type().is_ok_and(|t| t.is_dir()) {
            let path = entry.path();
            std::fs::remove_dir_all(&path).map_err(|e| SynthError::io(&path, e))?;
        }
    }
    Ok(())
}

/// Moves the finished staging directory to `out`, replacing an empty directory, or (with `force`,
/// already checked to be a synthetic scene) a previous output. A previous output is first renamed
/// aside (to a sibling `<out>.old-XXXXXX`) and deleted only after the new one is in place, so a
/// kill at any moment leaves under `out` either the old scene or the new one, never a half-deleted
/// one.
pub(crate) fn publish(staging: Staging, out: &Path, force: bool) -> Result<(), SynthError> {
    let Staging { dir: tmp, lock } = staging;
    let aside = if out.exists() {
        check_destination(out, force)?;
        let parent = out
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let name = out.file_name().map(|n| n.to_string_lossy()).unwrap_or_default();
        // A unique name for the previous output while it is replaced (a kill leaves it for the
        // next run's leftover cleaning).
        let reserved = tempfile::Builder::new()
            .prefix(&format!("{name}.old-"))
            .tempdir_in(parent)
            .map_err(|e| SynthError::io(parent, e))?;
        Some(reserved.keep())
    } else {
        None
    };
    let staged = tmp.keep();
    publish_dir(&staged, out, aside.as_deref()).map_err(|e| {
        let _ = std::fs::remove_dir_all(&staged);
        SynthError::io(out, e)
    })?;
    drop(lock);
    Ok(())
}
