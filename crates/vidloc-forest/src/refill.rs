//! Leaf refill (Shotton et al. 2013, §2.2: "the leaf distributions are computed using all
//! training pixels"): once a tree's splits are grown on a small random subset of pixels, many more
//! training pixels are pushed down the finished tree and each leaf's modes are found from all the
//! pixels that reach it.
//!
//! Growing is the expensive part and needs only a subset to pick good splits, but a leaf grown on
//! a few dozen pixels has seen its part of the scene from a few viewpoints only; refilled, it
//! holds the scene coordinates of every training view that lands there, so a test view from a
//! new angle still finds its true position among the leaf's modes.
//!
//! Each leaf keeps a uniform random sample (reservoir) of at most `max_points` of the scene
//! coordinates reaching it, so memory stays bounded whatever the number of pixels; frames are
//! labelled and pushed down in parallel, in chunks, and fed to the reservoirs in frame order, so
//! the result depends only on the seed.

use std::borrow::Cow;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::image::RgbdImage;
use crate::meanshift::{MeanShiftConfig, find_modes};
use crate::seed::derived_rng;
use crate::train::Sample;
use crate::tree::Tree;

/// Frames labelled and pushed down in parallel at once.
const CHUNK: usize = 32;
const RESERVOIR: u64 = 1;
const LEAF: u64 = 2;

/// A uniform random sample of at most `cap` points of a stream.
#[derive(Default)]
struct Reservoir {
    seen: u64,
    points: Vec<[f32; 3]>,
}

impl Reservoir {
    fn offer(&mut self, p: [f32; 3], cap: usize, rng: &mut ChaCha8Rng) {
        self.seen += 1;
        if self.points.len() < cap {
            self.points.push(p);
        } else {
            let j = rng.random_range(0..self.seen);
            if (j as usize) < cap {
                self.points[j as usize] = p;
            }
        }
    }
}

/// `tree` with every leaf's modes recomputed from the labelled pixels of `frames` frames:
/// `label(k)` gives the `k`-th frame's image (borrowed when already in memory, decoded
/// otherwise) and its labelled pixels (whose `image` field is ignored), and `focal` is the
/// camera's focal lengths. A leaf that no pixel reaches keeps its modes.
pub fn refill_leaves<'a, E: Send>(
    tree: Tree,
    frames: usize,
    focal: [f32; 2],
    label: impl Fn(usize) -> Result<(Cow<'a, RgbdImage>, Vec<Sample>), E> + Sync,
    mean_shift: &MeanShiftConfig,
    seed: u64,
) -> Result<Tree, E> {
    let cap = mean_shift.max_points.max(1);
    let mut reservoirs: Vec<Reservoir> = (0..tree.leaves().len()).map(|_| Reservoir::default()).collect();
    let mut rng = derived_rng(seed, &[RESERVOIR]);
    let indices: Vec<usize> = (0..frames).collect();
    for chunk in indices.chunks(CHUNK) {
        let routed: Vec<Vec<(u32, [f32; 3])>> = chunk
            .par_iter()
            .map(|&k| {
                let (image, samples) = label(k)?;
                Ok(samples
                    .into_iter()
                    .map(|s| (tree.leaf_index(&image, focal, s.u, s.v, s.depth), s.world))
                    .collect())
            })
            .collect::<Result<_, E>>()?;
        for (leaf, world) in routed.into_iter().flatten() {
            reservoirs[leaf as usize].offer(world, cap, &mut rng);
        }
    }
    let leaves = tree
        .leaves()
        .par_iter()
        .zip(reservoirs.par_iter())
        .enumerate()
        .map(|(l, (old, r))| {
            if r.points.is_empty() {
                old.clone()
            } else {
                find_modes(&r.points, mean_shift, &mut derived_rng(seed, &[LEAF, l as u64]))
            }
        })
        .collect();
    Ok(tree.with_leaves(leaves))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::meanshift::Mode;
    use crate::tree::Node;

    fn image() -> RgbdImage {
        RgbdImage::new(4, 1, vec![1.0; 4], vec![0; 12]).unwrap()
    }

    fn sample(u: u16, world: [f32; 3]) -> Sample {
        Sample {
            image: 0,
            u,
            v: 0,
            depth: 1.0,
            world,
        }
    }

    #[test]
    fn refilled_leaf_holds_the_modes_of_all_pixels_reaching_it() {
        // One leaf grown with a single mode at the origin; refilled with 30 pixels at x = 1 and
        // 10 at x = -1, it has exactly those two modes with shares 3/4 and 1/4.
        let grown = vec![Mode {
            position: [0.0; 3],
            weight: 1.0,
        }];
        let tree = Tree::from_parts(vec![Node::Leaf(0)], vec![grown]).unwrap();
        let img = image();
        let label = |_: usize| {
            let mut s: Vec<Sample> = (0..30).map(|k| sample(k % 4, [1.0, 0.0, 0.0])).collect();
            s.extend((0..10).map(|k| sample(k % 4, [-1.0, 0.0, 0.0])));
            Ok::<_, ()>((Cow::Borrowed(&img), s))
        };
        let config = MeanShiftConfig {
            max_seeds: 40,
            ..MeanShiftConfig::default()
        };
        let tree = refill_leaves(tree, 1, [1.0, 1.0], label, &config, 7).unwrap();
        let modes = &tree.leaves()[0];
        assert_eq!(modes.len(), 2, "{modes:?}");
        assert!((modes[0].position[0] - 1.0).abs() < 1e-4 && (modes[0].weight - 0.75).abs() < 1e-6);
        assert!((modes[1].position[0] + 1.0).abs() < 1e-4 && (modes[1].weight - 0.25).abs() < 1e-6);
    }

    #[test]
    fn a_leaf_no_pixel_reaches_keeps_its_modes_and_reservoirs_stay_bounded() {
        let kept = vec![Mode {
            position: [5.0, 5.0, 5.0],
            weight: 1.0,
        }];
        let tree = Tree::from_parts(vec![Node::Leaf(0)], vec![kept.clone()]).unwrap();
        let img = image();
        let tree = refill_leaves(
            tree,
            1,
            [1.0, 1.0],
            |_| Ok::<_, ()>((Cow::Borrowed(&img), Vec::new())),
            &MeanShiftConfig::default(),
            1,
        )
        .unwrap();
        assert_eq!(tree.leaves()[0], kept);
        let mut r = Reservoir::default();
        let mut rng = derived_rng(3, &[]);
        for k in 0..1000 {
            r.offer([k as f32, 0.0, 0.0], 50, &mut rng);
        }
        assert_eq!((r.seen, r.points.len()), (1000, 50));
        // A uniform sample: about half of the kept points come from the second half of the stream.
        let late = r.points.iter().filter(|p| p[0] >= 500.0).count();
        assert!((15..=35).contains(&late), "{late} of 50 from the second half");
    }
}
