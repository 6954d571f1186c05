//! Growing one tree on labelled pixels (Shotton et al. 2013, §2.2).
//!
//! Each node draws random candidate features, sorts a random subset of its samples by each
//! feature's response and takes the threshold that most reduces the spatial variance of their
//! scene coordinates, `Σ_side Σ ‖m − mean_side‖²`. The node's samples are then partitioned in
//! place and both children grow in parallel (rayon). Leaves keep the mean-shift modes of their
//! samples. Every random choice comes from a generator derived from the seed and the node's
//! position in the tree, so the tree does not depend on thread scheduling.

use indicatif::ProgressBar;
use rand::seq::index::sample;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::feature::{FeatureSet, SplitFeature};
use crate::image::RgbdImage;
use crate::meanshift::{MeanShiftConfig, Mode, find_modes};
use crate::seed::derived_rng;
use crate::tree::{Node, Tree};

/// One labelled training pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Index of its image in the training images.
    pub image: u32,
    /// Column.
    pub u: u16,
    /// Row.
    pub v: u16,
    /// Depth at the pixel, metres (> 0).
    pub depth: f32,
    /// Its scene coordinate (world position), metres.
    pub world: [f32; 3],
}

/// How a tree grows.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TreeConfig {
    /// Maximum depth (the root is depth 0).
    pub max_depth: usize,
    /// Candidate features tried at each node.
    pub features_per_node: usize,
    /// At most this many of a node's samples (drawn at random) rank the candidates.
    pub split_samples: usize,
    /// A split leaves at least this many samples on each side (of the ranking subset).
    pub min_samples_leaf: usize,
    /// Feature offsets are drawn uniformly in `±max_offset_m` (metres in the scene) per axis.
    pub max_offset_m: f32,
    /// Which feature kinds are drawn.
    pub feature_set: FeatureSet,
    /// Leaf mode search.
    pub mean_shift: MeanShiftConfig,
}

impl Default for TreeConfig {
    fn default() -> Self {
        TreeConfig {
            max_depth: 16,
            // The measured best accuracy/time point (docs/forest.md, "The split candidates"):
            // 16 candidates were as accurate as 32 and 128 on the side-by-side room and on the
            // harder walk, at a sixth of 128's training time.
            features_per_node: 16,
            split_samples: 8192,
            min_samples_leaf: 8,
            // Shotton's ±130 pixel·metres at the 7-Scenes focal length of 585 px.
            max_offset_m: 130.0 / 585.0,
            feature_set: FeatureSet::DepthAndRgb,
            mean_shift: MeanShiftConfig::default(),
        }
    }
}

/// Nodes with fewer samples grow both children on this thread (no rayon task).
const PARALLEL_NODE_SAMPLES: usize = 4096;
/// Candidate-feature search runs in parallel above this many response evaluations.
const PARALLEL_SEARCH_WORK: usize = 32 * 1024;

/// Labels for the derived generators.
const NODE: u64 = 1;
const FEATURE: u64 = 2;
const LEAF: u64 = 3;

/// What one training run needs to read.
struct Grower<'a> {
    images: &'a [RgbdImage],
    focal: [f32; 2],
    config: &'a TreeConfig,
    seed: u64,
    leaf_modes: bool,
    progress: &'a ProgressBar,
}

/// A tree while it grows (boxed), flattened at the end.
enum Built {
    Leaf(Vec<Mode>),
    Split {
        feature: SplitFeature,
        threshold: f32,
        left: Box<Built>,
        right: Box<Built>,
    },
}

/// Grow a tree on `samples` (reordered in place) over `images`, whose camera has focal lengths
/// `focal`. `progress` advances by one per sample as samples settle in leaves. Without
/// `leaf_modes` the leaves are left empty (for [`crate::refill::refill_leaves`] to fill).
pub fn grow_tree(
    images: &[RgbdImage],
    focal: [f32; 2],
    samples: &mut [Sample],
    config: &TreeConfig,
    seed: u64,
    leaf_modes: bool,
    progress: &ProgressBar,
) -> Tree {
    let g = Grower {
        images,
        focal,
        config,
        seed,
        leaf_modes,
        progress,
    };
    let built = g.grow(samples, 0, 1);
    let mut nodes = Vec::new();
    let mut leaves = Vec::new();
    flatten(built, &mut nodes, &mut leaves);
    Tree::from_parts(nodes, leaves).expect("a grown tree is well formed")
}

fn flatten(b: Built, nodes: &mut Vec<Node>, leaves: &mut Vec<Vec<Mode>>) -> u32 {
    let index = nodes.len() as u32;
    match b {
        Built::Leaf(modes) => {
            nodes.push(Node::Leaf(leaves.len() as u32));
            leaves.push(modes);
        }
        Built::Split {
            feature,
            threshold,
            left,
            right,
        } => {
            nodes.push(Node::Split {
                feature,
                threshold,
                left: 0,
                right: 0,
            });
            let l = flatten(*left, nodes, leaves);
            let r = flatten(*right, nodes, leaves);
            nodes[index as usize] = Node::Split {
                feature,
                threshold,
                left: l,
                right: r,
            };
        }
    }
    index
}

/// The best split found for a node: its score (summed squared deviation of both sides) and rule.
struct Candidate {
    score: f64,
    feature: SplitFeature,
    threshold: f32,
}

impl Grower<'_> {
    /// `id` numbers nodes heap-style (root 1, children 2·id and 2·id + 1): unique per node.
    fn grow(&self, samples: &mut [Sample], depth: usize, id: u64) -> Built {
        let min_leaf = self.config.min_samples_leaf.max(1);
        if depth >= self.config.max_depth || samples.len() < 2 * min_leaf {
            return self.leaf(samples, id);
        }
        let mut rng = derived_rng(self.seed, &[NODE, id]);
        let subset: Vec<usize> = if samples.len() > self.config.split_samples.max(2 * min_leaf) {
            sample(
                &mut rng,
                samples.len(),
                self.config.split_samples.max(2 * min_leaf),
            )
            .into_vec()
        } else {
            (0..samples.len()).collect()
        };
        let parent_sse = sse(subset.iter().map(|&i| samples[i].world));
        if parent_sse <= 1e-12 {
            return self.leaf(samples, id);
        }
        let Some(best) = self.best_split(samples, &subset, id, min_leaf) else {
            return self.leaf(samples, id);
        };
        if best.score >= parent_sse {
            return self.leaf(samples, id);
        }
        let n_left = partition(samples, |s| {
            best.feature
                .response(&self.images[s.image as usize], self.focal, s.u, s.v, s.depth)
                < best.threshold
        });
        if n_left == 0 || n_left == samples.len() {
            return self.leaf(samples, id);
        }
        let (left, right) = samples.split_at_mut(n_left);
        let (l, r) = if left.len() + right.len() >= PARALLEL_NODE_SAMPLES {
            rayon::join(
                || self.grow(left, depth + 1, 2 * id),
                || self.grow(right, depth + 1, 2 * id + 1),
            )
        } else {
            (
                self.grow(left, depth + 1, 2 * id),
                self.grow(right, depth + 1, 2 * id + 1),
            )
        };
        Built::Split {
            feature: best.feature,
            threshold: best.threshold,
            left: Box::new(l),
            right: Box::new(r),
        }
    }

    fn best_split(
        &self,
        samples: &[Sample],
        subset: &[usize],
        id: u64,
        min_leaf: usize,
    ) -> Option<Candidate> {
        let try_feature = |f: usize| -> Option<Candidate> {
            let mut rng: ChaCha8Rng = derived_rng(self.seed, &[FEATURE, id, f as u64]);
            let feature = SplitFeature::random(self.config.feature_set, self.config.max_offset_m, &mut rng);
            let mut ranked: Vec<(f32, [f32; 3])> = subset
                .iter()
                .map(|&i| {
                    let s = &samples[i];
                    (
                        feature.response(&self.images[s.image as usize], self.focal, s.u, s.v, s.depth),
                        s.world,
                    )
                })
                .collect();
            best_threshold(&mut ranked, min_leaf).map(|(score, threshold)| Candidate {
                score,
                feature,
                threshold,
            })
        };
        let n = self.config.features_per_node.max(1);
        let pick = |a: Option<Candidate>, b: Option<Candidate>| match (a, b) {
            (Some(a), Some(b)) => Some(if b.score < a.score { b } else { a }),
            (a, b) => a.or(b),
        };
        if n * subset.len() >= PARALLEL_SEARCH_WORK {
            // Indices keep their order in rayon's reduction, so ties resolve as sequentially.
            (0..n).into_par_iter().map(try_feature).reduce(|| None, pick)
        } else {
            (0..n).map(try_feature).fold(None, pick)
        }
    }

    fn leaf(&self, samples: &[Sample], id: u64) -> Built {
        let modes = if self.leaf_modes {
            let mut rng = derived_rng(self.seed, &[LEAF, id]);
            let points: Vec<[f32; 3]> = samples.iter().map(|s| s.world).collect();
            find_modes(&points, &self.config.mean_shift, &mut rng)
        } else {
            Vec::new()
        };
        self.progress.inc(samples.len() as u64);
        Built::Leaf(modes)
    }
}

/// Sort `(response, coordinate)` pairs by response and return the split `(score, threshold)`
/// minimising the summed squared deviation of both sides, each side holding at least `min_leaf`
/// pairs; `None` when no threshold separates the responses that way.
fn best_threshold(ranked: &mut [(f32, [f32; 3])], min_leaf: usize) -> Option<(f64, f32)> {
    let n = ranked.len();
    if n < 2 * min_leaf {
        return None;
    }
    ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut total = Moments::default();
    for (_, w) in ranked.iter() {
        total.add(w);
    }
    let mut left = Moments::default();
    let mut best: Option<(f64, f32)> = None;
    for k in 1..n {
        left.add(&ranked[k - 1].1);
        if k < min_leaf || n - k < min_leaf {
            continue;
        }
        let (lo, hi) = (ranked[k - 1].0, ranked[k].0);
        if lo >= hi {
            continue;
        }
        let score = left.sse() + total.minus(&left).sse();
        if best.is_none_or(|(s, _)| score < s) {
            let mid = lo + 0.5 * (hi - lo);
            best = Some((score, if mid > lo { mid } else { hi }));
        }
    }
    best
}

/// Count, sum and sum of squared norms of a set of points.
#[derive(Default, Clone, Copy)]
struct Moments {
    n: f64,
    sum: [f64; 3],
    sq: f64,
}

impl Moments {
    fn add(&mut self, w: &[f32; 3]) {
        self.n += 1.0;
        for (s, &x) in self.sum.iter_mut().zip(w) {
            let x = x as f64;
            *s += x;
            self.sq += x * x;
        }
    }
    fn minus(&self, o: &Moments) -> Moments {
        Moments {
            n: self.n - o.n,
            sum: std::array::from_fn(|k| self.sum[k] - o.sum[k]),
            sq: self.sq - o.sq,
        }
    }
    /// `Σ ‖m − mean‖² = Σ ‖m‖² − ‖Σ m‖² / n`.
    fn sse(&self) -> f64 {
        if self.n == 0.0 {
            return 0.0;
        }
        let s2 = self.sum[0] * self.sum[0] + self.sum[1] * self.sum[1] + self.sum[2] * self.sum[2];
        (self.sq - s2 / self.n).max(0.0)
    }
}

fn sse(points: impl Iterator<Item = [f32; 3]>) -> f64 {
    let mut m = Moments::default();
    for p in points {
        m.add(&p);
    }
    m.sse()
}

/// Move the elements satisfying `goes_left` to the front; returns how many there are.
fn partition(samples: &mut [Sample], goes_left: impl Fn(&Sample) -> bool) -> usize {
    let mut first_right = 0;
    for i in 0..samples.len() {
        if goes_left(&samples[i]) {
            samples.swap(i, first_right);
            first_right += 1;
        }
    }
    first_right
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn best_threshold_separates_two_groups_exactly() {
        // Responses 0..4 belong to a cluster at x = 0, 5..9 to one at x = 10.
        let mut ranked: Vec<(f32, [f32; 3])> = (0..10)
            .rev()
            .map(|i| (i as f32, [if i < 5 { 0.0 } else { 10.0 }, 0.0, 0.0]))
            .collect();
        let (score, t) = best_threshold(&mut ranked, 1).unwrap();
        assert!(score.abs() < 1e-9, "both sides are pure: {score}");
        assert_eq!(t, 4.5);
    }

    #[test]
    fn best_threshold_respects_min_leaf_and_ties() {
        let mut same: Vec<(f32, [f32; 3])> = (0..10).map(|i| (1.0, [i as f32, 0.0, 0.0])).collect();
        assert!(
            best_threshold(&mut same, 1).is_none(),
            "no threshold separates equal responses"
        );
        let mut ranked: Vec<(f32, [f32; 3])> = (0..10)
            .map(|i| (i as f32, [if i == 0 { 100.0 } else { 0.0 }, 0.0, 0.0]))
            .collect();
        let (_, t) = best_threshold(&mut ranked, 3).unwrap();
        assert!(t >= 2.5, "left side must keep 3 samples, threshold {t}");
    }

    #[test]
    fn moments_sse_matches_direct_sum() {
        let pts = [[1.0f32, 2.0, 3.0], [2.0, 0.0, -1.0], [0.5, 0.5, 0.5]];
        let mean: [f64; 3] = std::array::from_fn(|k| pts.iter().map(|p| p[k] as f64).sum::<f64>() / 3.0);
        let direct: f64 = pts
            .iter()
            .map(|p| (0..3).map(|k| (p[k] as f64 - mean[k]).powi(2)).sum::<f64>())
            .sum();
        assert!((sse(pts.iter().copied()) - direct).abs() < 1e-9);
    }
}
