//! The Markdown comparison table, laid out like Table 1 of the VidLoc paper: scene, train/test
//! frame counts, spatial extent, then one column per method with cells like `0.25m, 5.3°`
//! (median translation and rotation error over **all** test frames, a frame without an estimate
//! counting as infinite error: `∞` when half the frames or more have none).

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
    /// Side lengths of the axis-aligned bounding box of all ground-truth camera positions, metres.
    pub extent_m: Vec3,
}

/// `2.5x2x1.5m`: each side with at most one decimal, trailing zeros dropped.
pub fn format_extent(e: Vec3) -> String {
    let side = |v: f64| {
        let s = format!("{v:.1}");
        s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
    };
    format!("{}x{}x{}m", side(e[0]), side(e[1]), side(e[2]))
}

/// `0.25m, 5.3°` from a median translation (m) and rotation (°); `∞` for an infinite median;
/// `–` without a value.
pub fn format_cell(translation_m: Option<f64>, rotation_deg: Option<f64>) -> String {
    match (translation_m, rotation_deg) {
        (Some(t), Some(r)) if !(t.is_finite() && r.is_finite()) => "∞".to_string(),
        (Some(t), Some(r)) => format!("{t:.2}m, {r:.1}°"),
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
            format_extent(scene.extent_m)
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
                    let mut c = format_cell(median.map(|m| m.0), median.map(|m| m.1));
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
        s += "| Average | | | |";
        for (t, r, n) in &sums {
            let cell = if *n > 0 {
                format_cell(Some(t / *n as f64), Some(r / *n as f64))
            } else {
                "–".into()
            };
            s += &format!(" {cell} |");
        }
        s += "\n";
    }
    s
}
