//! What `vidloc dataset info` and `vidloc dataset check` report: frame counts per split and
//! sequence, image sizes, intrinsics, the colour lens, and the spatial extent of the camera
//! positions (the "Spatial Extent" column of the VidLoc paper's Table 1) in the dataset's unit
//! (metres, or the unscaled units of a reconstruction), plus deep validation of every file.

use std::collections::BTreeMap;
use std::fmt::{self, Write as _};
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use vidloc_geometry::Vec3;

use crate::image::bayer::{BayerPattern, raw_header_problem};
use crate::image::{image_header, verify_image};
use crate::lens::Distortion;
use crate::{DataError, Dataset, Frame, Intrinsics, Layout, LengthUnit, OpenOptions, Split};

/// Axis-aligned bounding box of camera positions, in the dataset's unit (metres unless
/// [`LengthUnit::Unscaled`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialExtent {
    pub min: Vec3,
    pub max: Vec3,
}

impl SpatialExtent {
    /// The box around `positions`; `None` if there are none.
    pub fn of(positions: impl IntoIterator<Item = Vec3>) -> Option<SpatialExtent> {
        positions.into_iter().fold(None, |acc, p| {
            Some(match acc {
                None => SpatialExtent { min: p, max: p },
                Some(SpatialExtent { min, max }) => SpatialExtent {
                    min: std::array::from_fn(|k| min[k].min(p[k])),
                    max: std::array::from_fn(|k| max[k].max(p[k])),
                },
            })
        })
    }

    /// Edge lengths along x, y, z.
    pub fn size(&self) -> Vec3 {
        std::array::from_fn(|k| self.max[k] - self.min[k])
    }

    /// The edge lengths in `unit`: `2.5m x 2m x 1.5m` in metres (as [`fmt::Display`]),
    /// `1.98 x 4.57 x 2.70 units` unscaled.
    pub fn in_unit(&self, unit: LengthUnit) -> String {
        match unit {
            LengthUnit::Metres => self.to_string(),
            LengthUnit::Unscaled => {
                let s = self.size();
                format!("{:.2} x {:.2} x {:.2} units", s[0], s[1], s[2])
            }
        }
    }
}

/// Metres with at most two decimals and no trailing zeros: `2.5m`, `2m`, `0.25m`.
fn metres(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    format!("{s}m")
}

impl fmt::Display for SpatialExtent {
    /// `2.5m x 2m x 1.5m` (x, y, z edge lengths).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = self.size();
        write!(f, "{} x {} x {}", metres(s[0]), metres(s[1]), metres(s[2]))
    }
}

/// One sequence's line of the summary.
#[derive(Debug, Clone, PartialEq)]
pub struct SequenceSummary {
    pub name: String,
    pub split: Split,
    pub frames: usize,
    /// Size of the first colour image (header only).
    pub color_size: Option<(u32, u32)>,
    /// Size of the first depth image (header only).
    pub depth_size: Option<(u32, u32)>,
}

/// The summary of a dataset.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub name: String,
    pub root: PathBuf,
    pub layout: Layout,
    pub sequences: Vec<SequenceSummary>,
    pub depth_intrinsics: Option<Intrinsics>,
    pub color_intrinsics: Option<Intrinsics>,
    /// The colour lens (`None`: pinhole); frames are undistorted when decoded.
    pub color_distortion: Option<Distortion>,
    /// Unit of the positions and of the extent.
    pub units: LengthUnit,
    /// `split.txt`'s `scale F`, already applied to the positions.
    pub metric_scale: Option<f64>,
    /// Over all frames of both splits.
    pub extent: Option<SpatialExtent>,
}

fn size_of(path: Option<&PathBuf>) -> Option<(u32, u32)> {
    path.and_then(|p| image_header(p).ok())
        .map(|h| (h.width, h.height))
}

/// Summarises a dataset, reading only the headers of each sequence's first images.
pub fn summarize(dataset: &Dataset) -> Summary {
    let sequences = dataset
        .sequences
        .iter()
        .map(|s| SequenceSummary {
            name: s.name.clone(),
            split: s.split,
            frames: s.frames.len(),
            color_size: size_of(s.frames.first().map(|f| &f.color)),
            depth_size: size_of(s.frames.first().and_then(|f| f.depth.as_ref())),
        })
        .collect();
    let extent = SpatialExtent::of(
        dataset
            .sequences
            .iter()
            .flat_map(|s| &s.frames)
            .map(|f| f.pose.position()),
    );
    Summary {
        name: dataset.name.clone(),
        root: dataset.root.clone(),
        layout: dataset.layout,
        sequences,
        depth_intrinsics: dataset.depth_intrinsics,
        color_intrinsics: dataset.color_intrinsics,
        color_distortion: dataset.color_distortion,
        units: dataset.units,
        metric_scale: dataset.metric_scale,
        extent,
    }
}

fn size_text(s: Option<(u32, u32)>) -> String {
    s.map_or_else(|| "-".to_string(), |(w, h)| format!("{w}x{h}"))
}

impl Summary {
    /// Frames in a split.
    pub fn frames(&self, split: Split) -> usize {
        self.sequences
            .iter()
            .filter(|s| s.split == split)
            .map(|s| s.frames)
            .sum()
    }

    /// The multi-line report printed by `vidloc dataset info`.
    pub fn render(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "dataset   {} ({}) at {}",
            self.name,
            self.layout,
            self.root.display()
        );
        for split in Split::ALL {
            let n = self.sequences.iter().filter(|s| s.split == split).count();
            let _ = writeln!(out, "{split:<9} {n} sequence(s), {} frame(s)", self.frames(split));
        }
        let row = |a: &str, b: &str, c: &str, d: &str, e: &str| {
            format!("{a:<28} {b:<6} {c:>7}  {d:<10} {e}")
                .trim_end()
                .to_string()
                + "\n"
        };
        out.push_str(&row("sequence", "split", "frames", "colour", "depth"));
        for s in &self.sequences {
            out.push_str(&row(
                &s.name,
                &s.split.to_string(),
                &s.frames.to_string(),
                &size_text(s.color_size),
                &size_text(s.depth_size),
            ));
        }
        for (label, k) in [
            ("colour", &self.color_intrinsics),
            ("depth", &self.depth_intrinsics),
        ] {
            let label = format!("{label} intrinsics");
            match k {
                Some(k) => {
                    let _ = writeln!(
                        out,
                        "{label:<17} fx {} fy {} cx {} cy {} at {}x{}",
                        k.fx, k.fy, k.cx, k.cy, k.width, k.height
                    );
                }
                None => {
                    let _ = writeln!(out, "{label:<17} none");
                }
            }
        }
        let own = matches!(self.layout, Layout::Colmap | Layout::Transforms);
        match &self.color_distortion {
            Some(d) => {
                let _ = writeln!(
                    out,
                    "colour lens       {d} (frames are undistorted at decode to the colour intrinsics)"
                );
            }
            None if own => out.push_str("colour lens       pinhole (no distortion)\n"),
            None => {}
        }
        let unit = self.units;
        match &self.extent {
            Some(e) => {
                let note = match unit {
                    LengthUnit::Unscaled => " (unscaled: no metric scale; add `scale F` to split.txt)",
                    LengthUnit::Metres => "",
                };
                let _ = writeln!(
                    out,
                    "spatial extent    {}{note}  (camera positions, all frames: x [{:.2}, {:.2}] y [{:.2}, {:.2}] z [{:.2}, {:.2}] {})",
                    e.in_unit(unit),
                    e.min[0],
                    e.max[0],
                    e.min[1],
                    e.max[1],
                    e.min[2],
                    e.max[2],
                    unit.symbol()
                );
            }
            None => out.push_str("spatial extent    none (no frames)\n"),
        }
        if let Some(f) = self.metric_scale {
            let _ = writeln!(
                out,
                "metric scale      {f} m per model unit (split.txt `scale {f}`, applied to every position)"
            );
        }
        out
    }
}

/// The result of deep validation.
#[derive(Debug)]
pub struct CheckReport {
    /// Summary of what could be read.
    pub summary: Summary,
    /// Every problem, each naming its file (and line).
    pub problems: Vec<DataError>,
    /// Frames left out by design (TUM frames without an association).
    pub notes: Vec<DataError>,
    /// How many colour images have each size.
    pub color_sizes: BTreeMap<(u32, u32), usize>,
    /// How many depth images have each size.
    pub depth_sizes: BTreeMap<(u32, u32), usize>,
}

impl CheckReport {
    /// What `vidloc dataset check` prints: the summary, the image sizes, the notes, every
    /// problem, and `ok: no problems` when there is none.
    pub fn render(&self) -> String {
        let sizes = |m: &BTreeMap<ImageSize, usize>| {
            if m.is_empty() {
                return "-".to_string();
            }
            m.iter()
                .map(|((w, h), n)| format!("{w}x{h} ({n})"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut out = self.summary.render();
        out.push_str(&format!("colour sizes      {}\n", sizes(&self.color_sizes)));
        out.push_str(&format!("depth sizes       {}\n", sizes(&self.depth_sizes)));
        for note in &self.notes {
            out.push_str(&format!("note: {note}\n"));
        }
        if !self.notes.is_empty() {
            out.push_str(&format!(
                "{} frame(s) left out without an association\n",
                self.notes.len()
            ));
        }
        for p in &self.problems {
            out.push_str(&format!("problem: {p}\n"));
        }
        if self.problems.is_empty() {
            out.push_str("ok: no problems\n");
        }
        out
    }
}

/// Width and height, pixels.
type ImageSize = (u32, u32);

/// Header checks of one frame: the colour image must decode as 8-bit (a raw RobotCar image as
/// 8-bit single channel of even size), the depth image as 16-bit single channel.
fn check_frame(f: &Frame) -> (Option<ImageSize>, Option<ImageSize>, Vec<DataError>) {
    let mut problems = Vec::new();
    let raw = BayerPattern::of_robotcar_path(&f.color).is_some();
    let color = match verify_image(&f.color) {
        Ok(h) if raw && raw_header_problem(&h).is_some() => {
            problems.push(DataError::image(
                &f.color,
                raw_header_problem(&h).unwrap_or_default(),
            ));
            None
        }
        Ok(h) if h.bits_per_channel != 8 => {
            problems.push(DataError::image(
                &f.color,
                format!("colour image is {}-bit, expected 8-bit", h.bits_per_channel),
            ));
            None
        }
        Ok(h) => Some((h.width, h.height)),
        Err(e) => {
            problems.push(e.into());
            None
        }
    };
    let depth = f.depth.as_ref().and_then(|d| match verify_image(d) {
        Ok(h) if h.bits_per_channel != 16 || h.channels != 1 => {
            problems.push(DataError::image(
                d,
                format!(
                    "depth image is {}-bit with {} channel(s), expected 16-bit single-channel depth",
                    h.bits_per_channel, h.channels
                ),
            ));
            None
        }
        Ok(h) => Some((h.width, h.height)),
        Err(e) => {
            problems.push(e.into());
            None
        }
    });
    (color, depth, problems)
}

/// Reads a dataset leniently and validates every file: parses every pose and list line, reads
/// every image header, checks that every PNG/JPEG file is complete (a truncated one is a problem
/// naming it) and checks the depth bit depth. Structural errors (no known layout, a
/// missing split file) are the `Err`.
pub fn check(root: &Path, options: &OpenOptions) -> Result<CheckReport, DataError> {
    let scan = Dataset::scan(root, options)?;
    let mut problems = scan.problems;
    let frames: Vec<&Frame> = scan.dataset.sequences.iter().flat_map(|s| &s.frames).collect();
    let results: Vec<_> = frames.par_iter().map(|f| check_frame(f)).collect();
    let mut color_sizes = BTreeMap::new();
    let mut depth_sizes = BTreeMap::new();
    for (c, d, mut p) in results {
        if let Some(c) = c {
            *color_sizes.entry(c).or_insert(0) += 1;
        }
        if let Some(d) = d {
            *depth_sizes.entry(d).or_insert(0) += 1;
        }
        problems.append(&mut p);
    }
    Ok(CheckReport {
        summary: summarize(&scan.dataset),
        problems,
        notes: scan.notes,
        color_sizes,
        depth_sizes,
    })
}
