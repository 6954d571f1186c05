//! What a layout reader hands back: the sequences it could read, the intrinsics it found, and
//! every per-file problem it met on the way. `Dataset::open` turns the first problem into an
//! error; `vidloc dataset check` lists them all.

use crate::{DataError, Intrinsics, Sequence};

/// The result of reading one dataset root leniently.
#[derive(Debug)]
pub(crate) struct Scan {
    pub sequences: Vec<Sequence>,
    pub depth_intrinsics: Option<Intrinsics>,
    /// Pinhole intrinsics of the colour camera, where the layout records them.
    pub color_intrinsics: Option<Intrinsics>,
    pub problems: Vec<DataError>,
    /// Frames left out for a documented reason that is not an error (TUM frames without an
    /// association).
    pub notes: Vec<DataError>,
}

impl Scan {
    /// The scan of a colour-only layout (RobotCar, COLMAP, Cambridge, transforms.json): no depth
    /// intrinsics, no notes.
    pub(crate) fn color_only(
        sequences: Vec<Sequence>,
        color_intrinsics: Option<Intrinsics>,
        problems: Vec<DataError>,
    ) -> Scan {
        Scan {
            sequences,
            depth_intrinsics: None,
            color_intrinsics,
            problems,
            notes: Vec::new(),
        }
    }
}

/// The depth intrinsics of a root: `scene.json` if present, otherwise `default` scaled to the
/// size of the first depth image, `None` without depth images.
pub(crate) fn depth_intrinsics(
    root: &std::path::Path,
    sequences: &[Sequence],
    default: Intrinsics,
) -> Result<Option<Intrinsics>, DataError> {
    let json = root.join(crate::sevenscenes::SCENE_JSON);
    if json.is_file() {
        return crate::sevenscenes::read_intrinsics_json(&json).map(Some);
    }
    let Some(depth) = sequences
        .iter()
        .flat_map(|s| &s.frames)
        .find_map(|f| f.depth.as_ref())
    else {
        return Ok(None);
    };
    let (w, h) = crate::image::image_size(depth)?;
    Ok(Some(default.scaled_to(w, h)))
}
