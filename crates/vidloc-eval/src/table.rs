//! The Markdown comparison table, laid out like Table 1 of the VidLoc paper: scene, train/test
//! frame counts, spatial extent, then one column per method with cells like `0.25m, 5.3°`
//! (median translation and rotation error over **all** test frames, a frame without an estimate
//! counting as infinite error: `∞` when half the frames or more have none). Lengths of an
//! unscaled dataset (a COLMAP or transforms.json capture without a metric scale) are labelled
//! `units` instead of `m`; the numbers are the same.

use vidloc_data::LengthUnit;
use vidloc_geometry::Vec3;

use crate::MetricsFile;

/// What the left half of a table row describes.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SceneInfo {
    /// Scene name, e.g. `stairs`.
    pub name: String,
    /// Frames in the training split.
    pub train_frames: usize,
    /// Frames in the test split.
    pub test_frames: usize,
    /// Side lengths of the axis-aligned bounding box of all ground-truth camera positions, metres
    /// (in the dataset's own units where [`SceneInfo::units`] is unscaled).
    pub extent_m: Vec3,
    /// Unit of the positions, so of the extent and the translation errors.
    #[serde(default)]
    pub units: LengthUnit,
}

/// `2.5x2x1.5m`: each side with at most one decimal, trailing zeros dropped.
pub fn format_extent(e: Vec3) -> String {
    format_extent_in(e, LengthUnit::Metres)
}

/// [`format_extent`] in `unit`: `2.5x2x1.5m`, or `2.5x2x1.5 units` unscaled.
pub fn format_extent_in(e: Vec3, unit: LengthUnit) -> String {
    let side = |v: f64| {
        let s = format!("{v:.1}");
        s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
    };
    format!("{}x{}x{}{}", side(e[0]), side(e[1]), side(e[2]), suffix(unit))
}

/// What follows a number: `m` directly, ` units` after a space.
fn suffix(unit: LengthUnit) -> &'static str {
    match unit {
        LengthUnit::Metres => "m",
        LengthUnit::Unscaled => " units",
    }
}

/// `0.25m, 5.3°` from a median translation (m) and rotation (°); `∞` for an infinite median;
/// `–` without a value.
pub fn format_cell(translation_m: Option<f64>, rotation_deg: Option<f64>) -> String {
    format_cell_in(translation_m, rotation_deg, LengthUnit::Metres)
}

/// [`format_cell`] in `unit`: `0.25m, 5.3°`, or `0.25 units, 5.3°` unscaled.
pub fn format_cell_in(translation: Option<f64>, rotation_deg: Option<f64>, unit: LengthUnit) -> String {
    match (translation, rotation_deg) {
        (Some(t), Some(r)) if !(t.is_finite() && r.is_finite()) => "∞".to_string(),
        (Some(t), Some(r)) => format!("{t:.2}{}, {r:.1}°", suffix(unit)),
        _ => "–".to_string(),
    }
}

/// The table for `scenes` (rows, in this order) and `methods` (columns, in this order), from
/// the metrics. A method missing for a scene shows `–`; a method that left frames without an
/// estimate says how many (`0.32m, 5.3° (12/500 none)`); its median counts them as infinite
/// errors. With more than one scene an `Average` row gives the mean of the medians over the
/// scenes that have that method (`∞` when one of them is).
pub fn markdown_table(scenes: &[SceneInfo], methods: &[String], metrics: &MetricsFile) -> String {
    let mut s = String::from("| Scene | Train | Test | Spatial extent |");
    for m in methods {
        s += &format!(" {m} |");
    }
    s += "\n|---|---:|---:|---|";
    for _ in methods {
        s += "---|";
    }
    s += "\n";
    let mut sums = vec![(0.0, 0.0, 0usize); methods.len()];
    for scene in scenes {
        s += &format!(
            "| {} | {} | {} | {} |",
            scene.name,
            scene.train_frames,
            scene.test_frames,
            format_extent_in(scene.extent_m, scene.units)
        );
        for (k, m) in methods.iter().enumerate() {
            let cell = match metrics.scenes.get(&scene.name).and_then(|ms| ms.get(m)) {
                Some(mm) => {
                    let median = match (mm.median_translation_m, mm.median_rotation_deg) {
                        (Some(t), Some(r)) => Some((t, r)),
                        // Half the frames or more without an estimate: an infinite median.
                        _ if mm.frames > 0 => Some((f64::INFINITY, f64::INFINITY)),
                        _ => None,
                    };
                    if let Some((t, r)) = median {
                        sums[k].0 += t;
                        sums[k].1 += r;
                        sums[k].2 += 1;
                    }
                    let mut c = format_cell_in(median.map(|m| m.0), median.map(|m| m.1), scene.units);
                    if mm.frames_without_estimate > 0 {
                        c += &format!(" ({}/{} none)", mm.frames_without_estimate, mm.frames);
                    }
                    c
                }
                None => "–".to_string(),
            };
            s += &format!(" {cell} |");
        }
        s += "\n";
    }
    if scenes.len() > 1 {
        // Metres only when every scene is.
        let unit = match scenes.iter().all(|s| s.units == LengthUnit::Metres) {
            true => LengthUnit::Metres,
            false => LengthUnit::Unscaled,
        };
        s += "| Average | | | |";
        for (t, r, n) in &sums {
            let cell = if *n > 0 {
                format_cell_in(Some(t / *n as f64), Some(r / *n as f64), unit)
            } else {
                "–".into()
            };
            s += &format!(" {cell} |");
        }
        s += "\n";
    }
    s
}
