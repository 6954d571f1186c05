//! The model file: a compact, versioned, little-endian binary format.
//!
//! ```text
//! magic          8 bytes   "VLSCOREF"
//! version        u32       3
//! camera         4 × f64   fx fy cx cy of the training depth camera
//! image size     2 × u32   width height of the training frames (from version 2)
//! info           u32 max_depth, u32 frames_per_tree, u32 pixels_per_frame,
//!                u32 features_per_node, u64 seed, f64 train_seconds
//! motion prior   u8 present (0 or 1), then if present 2 × f64 translation_m rotation_deg
//!                (from version 3)
//! trees          u32 count, then per tree:
//!   nodes        u32 count, then per node a tag u8:
//!                  0 leaf:   u32 leaf index
//!                  1 depth split / 2 rgb split:
//!                            u8 c1, u8 c2, 2 × f32 offset1, 2 × f32 offset2, f32 threshold,
//!                            u32 left, u32 right
//!   leaves       u32 count, then per leaf u8 mode count and per mode 3 × f32 position, f32 weight
//! checksum       16 bytes  XXH3-128 of every byte before it (from version 2;
//!                          [`vidloc_data::integrity::seal`])
//! ```
//!
//! Nothing follows the checksum. Loading checks the magic, the version, the checksum (a flipped
//! byte anywhere, a truncation or bytes appended are a "checksum mismatch" error naming the
//! file), that every read stays inside the file, that no bytes are left over, and that every tree
//! is well formed (children after parents, indices in range), so a damaged file is a clear error,
//! never a panic or a silently wrong model. Version 1 files (no image size, no checksum) still
//! load, with a warning; version 2 files load without a motion prior. Saving writes a temporary file beside the target and renames it.

use std::fs;
use std::path::Path;

use crate::ForestError;
use crate::feature::{FeatureKind, SplitFeature};
use crate::forest::{Forest, TrainingInfo};
use crate::image::DepthCamera;
use crate::meanshift::Mode;
use crate::temporal::MotionPrior;
use crate::tree::{Node, Tree};

/// First bytes of every model file.
pub const MAGIC: &[u8; 8] = b"VLSCOREF";
/// Format version written by this build (it also reads [`VERSION_NO_MOTION`] and
/// [`VERSION_UNSEALED`]).
pub const VERSION: u32 = 3;
/// The second version: sealed, with the image size, without the motion prior.
pub const VERSION_NO_MOTION: u32 = 2;
/// The first version: no image size, no checksum.
pub const VERSION_UNSEALED: u32 = 1;

const TAG_LEAF: u8 = 0;
const TAG_DEPTH: u8 = 1;
const TAG_RGB: u8 = 2;

/// Serialise `forest` to bytes (see the module docs).
pub fn to_bytes(forest: &Forest) -> Vec<u8> {
    let mut b = Vec::new();
    b.extend_from_slice(MAGIC);
    put_u32(&mut b, VERSION);
    let i = &forest.info;
    for x in [i.camera.fx, i.camera.fy, i.camera.cx, i.camera.cy] {
        b.extend_from_slice(&x.to_le_bytes());
    }
    let (width, height) = i.image_size.unwrap_or((0, 0));
    put_u32(&mut b, width);
    put_u32(&mut b, height);
    for x in [
        i.max_depth,
        i.frames_per_tree,
        i.pixels_per_frame,
        i.features_per_node,
    ] {
        put_u32(&mut b, x);
    }
    b.extend_from_slice(&i.seed.to_le_bytes());
    b.extend_from_slice(&i.train_seconds.to_le_bytes());
    match i.motion {
        None => b.push(0),
        Some(m) => {
            b.push(1);
            b.extend_from_slice(&m.translation_m.to_le_bytes());
            b.extend_from_slice(&m.rotation_deg.to_le_bytes());
        }
    }
    put_u32(&mut b, forest.trees.len() as u32);
    for tree in &forest.trees {
        put_u32(&mut b, tree.nodes().len() as u32);
        for node in tree.nodes() {
            match *node {
                Node::Leaf(l) => {
                    b.push(TAG_LEAF);
                    put_u32(&mut b, l);
                }
                Node::Split {
                    feature,
                    threshold,
                    left,
                    right,
                } => {
                    let (tag, c1, c2) = match feature.kind {
                        FeatureKind::Depth => (TAG_DEPTH, 0, 0),
                        FeatureKind::Rgb { c1, c2 } => (TAG_RGB, c1, c2),
                    };
                    b.extend_from_slice(&[tag, c1, c2]);
                    for x in [
                        feature.offset1[0],
                        feature.offset1[1],
                        feature.offset2[0],
                        feature.offset2[1],
                        threshold,
                    ] {
                        b.extend_from_slice(&x.to_le_bytes());
                    }
                    put_u32(&mut b, left);
                    put_u32(&mut b, right);
                }
            }
        }
        put_u32(&mut b, tree.leaves().len() as u32);
        for modes in tree.leaves() {
            b.push(modes.len() as u8);
            for m in modes {
                for x in [m.position[0], m.position[1], m.position[2], m.weight] {
                    b.extend_from_slice(&x.to_le_bytes());
                }
            }
        }
    }
    vidloc_data::integrity::seal(&mut b);
    b
}

fn put_u32(b: &mut Vec<u8>, x: u32) {
    b.extend_from_slice(&x.to_le_bytes());
}

/// Write `forest` to `path` atomically ([`vidloc_data::atomic`]).
pub fn save(forest: &Forest, path: &Path) -> Result<(), ForestError> {
    vidloc_data::atomic::write_bytes(path, &to_bytes(forest)).map_err(|error| ForestError::Io {
        action: "write",
        path: path.to_path_buf(),
        error,
    })
}

/// Read a model written by [`save`] (a version 1 model with a warning on stderr: it has no
/// checksum and no image size).
pub fn load(path: &Path) -> Result<Forest, ForestError> {
    let bytes = fs::read(path).map_err(|error| ForestError::Io {
        action: "read",
        path: path.to_path_buf(),
        error,
    })?;
    let forest = from_bytes(&bytes, path)?;
    if forest.info.image_size.is_none() {
        eprintln!(
            "warning: {}: a version {VERSION_UNSEALED} forest model (no checksum, no image size): loaded \
             without an integrity check; retrain it to get both",
            path.display()
        );
    }
    Ok(forest)
}

/// Parse model bytes; `path` only names the source in errors.
pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Forest, ForestError> {
    let mut r = Reader { bytes, pos: 0, path };
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(ForestError::BadMagic {
            path: path.to_path_buf(),
        });
    }
    r.pos = MAGIC.len();
    let version = r.u32()?;
    if ![VERSION, VERSION_NO_MOTION, VERSION_UNSEALED].contains(&version) {
        return Err(ForestError::UnsupportedVersion {
            path: path.to_path_buf(),
            found: version,
            supported: VERSION,
        });
    }
    if version != VERSION_UNSEALED {
        // Everything is read from the checked content, so nothing after it is accepted either.
        r.bytes = vidloc_data::integrity::unseal(bytes, path)?;
    }
    let camera = DepthCamera {
        fx: r.f64()?,
        fy: r.f64()?,
        cx: r.f64()?,
        cy: r.f64()?,
    };
    let image_size = if version != VERSION_UNSEALED {
        let size = (r.u32()?, r.u32()?);
        if size.0 == 0 || size.1 == 0 || size.0 > 65535 || size.1 > 65535 {
            return Err(r.corrupt(format!("training image size {}×{}", size.0, size.1)));
        }
        Some(size)
    } else {
        None
    };
    let mut info = TrainingInfo {
        camera,
        image_size,
        max_depth: r.u32()?,
        frames_per_tree: r.u32()?,
        pixels_per_frame: r.u32()?,
        features_per_node: r.u32()?,
        seed: r.u64()?,
        train_seconds: r.f64()?,
        motion: None,
    };
    if version >= VERSION {
        info.motion = match r.u8()? {
            0 => None,
            1 => {
                let (translation_m, rotation_deg) = (r.f64()?, r.f64()?);
                let usable = |x: f64| x.is_finite() && x > 0.0;
                if !(usable(translation_m) && usable(rotation_deg)) {
                    return Err(r.corrupt(format!(
                        "motion prior {translation_m} m / {rotation_deg}° per frame"
                    )));
                }
                Some(MotionPrior {
                    translation_m,
                    rotation_deg,
                })
            }
            flag => return Err(r.corrupt(format!("motion prior flag {flag}"))),
        };
    }
    let n_trees = r.u32()? as usize;
    if n_trees == 0 {
        return Err(r.corrupt("forest has no trees".into()));
    }
    let mut trees = Vec::new();
    for t in 0..n_trees {
        let n_nodes = r.count(1 + 4)?;
        let mut nodes = Vec::with_capacity(n_nodes);
        for _ in 0..n_nodes {
            nodes.push(match r.u8()? {
                TAG_LEAF => Node::Leaf(r.u32()?),
                tag @ (TAG_DEPTH | TAG_RGB) => {
                    let (c1, c2) = (r.u8()?, r.u8()?);
                    let kind = if tag == TAG_DEPTH {
                        FeatureKind::Depth
                    } else if c1 < 3 && c2 < 3 {
                        FeatureKind::Rgb { c1, c2 }
                    } else {
                        return Err(r.corrupt(format!("tree {t}: colour channel {c1}/{c2} out of range")));
                    };
                    let offset1 = [r.f32()?, r.f32()?];
                    let offset2 = [r.f32()?, r.f32()?];
                    let threshold = r.f32()?;
                    Node::Split {
                        feature: SplitFeature {
                            kind,
                            offset1,
                            offset2,
                        },
                        threshold,
                        left: r.u32()?,
                        right: r.u32()?,
                    }
                }
                tag => return Err(r.corrupt(format!("tree {t}: unknown node tag {tag}"))),
            });
        }
        let n_leaves = r.count(1)?;
        let mut leaves = Vec::with_capacity(n_leaves);
        for _ in 0..n_leaves {
            let n_modes = r.u8()? as usize;
            let mut modes = Vec::with_capacity(n_modes);
            for _ in 0..n_modes {
                modes.push(Mode {
                    position: [r.f32()?, r.f32()?, r.f32()?],
                    weight: r.f32()?,
                });
            }
            leaves.push(modes);
        }
        trees.push(Tree::from_parts(nodes, leaves).map_err(|e| r.corrupt(format!("tree {t}: {e}")))?);
    }
    if r.pos != r.bytes.len() {
        return Err(r.corrupt(format!(
            "{} unexpected bytes after the last tree",
            r.bytes.len() - r.pos
        )));
    }
    Ok(Forest { trees, info })
}

/// A bounds-checked little-endian cursor.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    path: &'a Path,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], ForestError> {
        let end = self.pos.checked_add(N).filter(|&e| e <= self.bytes.len());
        let Some(end) = end else {
            return Err(ForestError::Truncated {
                path: self.path.to_path_buf(),
                offset: self.pos,
                needed: N - (self.bytes.len() - self.pos),
            });
        };
        let out = self.bytes[self.pos..end].try_into().expect("N bytes");
        self.pos = end;
        Ok(out)
    }
    fn u8(&mut self) -> Result<u8, ForestError> {
        Ok(self.take::<1>()?[0])
    }
    fn u32(&mut self) -> Result<u32, ForestError> {
        Ok(u32::from_le_bytes(self.take()?))
    }
    fn u64(&mut self) -> Result<u64, ForestError> {
        Ok(u64::from_le_bytes(self.take()?))
    }
    fn f32(&mut self) -> Result<f32, ForestError> {
        Ok(f32::from_le_bytes(self.take()?))
    }
    fn f64(&mut self) -> Result<f64, ForestError> {
        Ok(f64::from_le_bytes(self.take()?))
    }
    /// A `u32` element count, refused when even `min_size` bytes per element cannot fit in the
    /// rest of the file (so a corrupt count never triggers a huge allocation).
    fn count(&mut self, min_size: usize) -> Result<usize, ForestError> {
        let n = self.u32()? as usize;
        let left = self.bytes.len() - self.pos;
        if n.saturating_mul(min_size) > left {
            return Err(ForestError::Truncated {
                path: self.path.to_path_buf(),
                offset: self.pos,
                needed: n * min_size - left,
            });
        }
        Ok(n)
    }
    fn corrupt(&self, reason: String) -> ForestError {
        ForestError::Corrupt {
            path: self.path.to_path_buf(),
            reason,
        }
    }
}
