//! Mean shift on the scene coordinates that reach a leaf.
//!
//! A leaf of a scene-coordinate forest often sees pixels from several places in the scene (a
//! repeated texture, a depth edge). Its average would lie between them, on no surface; the modes
//! of the distribution, each with the share of samples it attracts, keep every place. RANSAC then
//! tries them all.

use rand::seq::index::sample;
use rand_chacha::ChaCha8Rng;

/// One mode of a leaf's scene-coordinate distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// World position, metres.
    pub position: [f32; 3],
    /// Share of the leaf's samples that converge to this mode, in `(0, 1]`.
    pub weight: f32,
}

/// Parameters of the leaf mode search.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeanShiftConfig {
    /// Gaussian kernel standard deviation, metres.
    pub bandwidth_m: f32,
    /// At most this many modes are kept, the heaviest first.
    pub max_modes: usize,
    /// At most this many samples (drawn at random) enter the density estimate.
    pub max_points: usize,
    /// At most this many mean-shift climbs, from the densest bandwidth-sized cells.
    pub max_seeds: usize,
}

impl Default for MeanShiftConfig {
    fn default() -> Self {
        MeanShiftConfig {
            bandwidth_m: 0.05,
            max_modes: 3,
            max_points: 400,
            max_seeds: 8,
        }
    }
}

const MAX_ITERATIONS: usize = 50;

/// The modes of `points`, heaviest first; empty when `points` is empty.
///
/// The climbs start from the densest cells of a grid of bandwidth-sized cells (at most
/// `max_seeds` of them, each from the mean of its points) rather than from random points: a
/// refilled leaf holds hundreds of points, and a few climbs from where the mass is find the
/// modes that a random seed would mostly re-find. A mode's weight is the share of the points
/// nearest to it (within three bandwidths).
pub fn find_modes(points: &[[f32; 3]], config: &MeanShiftConfig, rng: &mut ChaCha8Rng) -> Vec<Mode> {
    if points.is_empty() {
        return Vec::new();
    }
    let to64 = |p: &[f32; 3]| [p[0] as f64, p[1] as f64, p[2] as f64];
    let k = config.max_points.max(1);
    let data: Vec<[f64; 3]> = if points.len() <= k {
        points.iter().map(to64).collect()
    } else {
        sample(rng, points.len(), k)
            .iter()
            .map(|i| to64(&points[i]))
            .collect()
    };
    let h = config.bandwidth_m.max(1e-6) as f64;
    let seeds = densest_cells(&data, h, config.max_seeds.max(1));
    let inv_two_h2 = 1.0 / (2.0 * h * h);
    let tol_sq = (1e-3 * h).powi(2);
    let mut modes: Vec<[f64; 3]> = Vec::new();
    for seed in seeds {
        let mut x = seed;
        for _ in 0..MAX_ITERATIONS {
            let mut acc = [0.0; 3];
            let mut wsum = 0.0;
            for p in &data {
                let w = (-dist_sq(&x, p) * inv_two_h2).exp();
                acc = [acc[0] + w * p[0], acc[1] + w * p[1], acc[2] + w * p[2]];
                wsum += w;
            }
            if wsum <= 0.0 {
                break;
            }
            let next = [acc[0] / wsum, acc[1] / wsum, acc[2] / wsum];
            let moved = dist_sq(&next, &x);
            x = next;
            if moved < tol_sq {
                break;
            }
        }
        if !modes.iter().any(|m| dist_sq(m, &x) < 0.25 * h * h) {
            modes.push(x);
        }
    }
    // Each point votes for its nearest mode within three bandwidths.
    let mut votes = vec![0usize; modes.len()];
    let reach = 9.0 * h * h;
    for p in &data {
        let nearest = modes
            .iter()
            .enumerate()
            .map(|(i, m)| (i, dist_sq(m, p)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((i, _)) = nearest.filter(|&(_, d)| d <= reach) {
            votes[i] += 1;
        }
    }
    let mut weighted: Vec<([f64; 3], usize)> = modes.into_iter().zip(votes).filter(|m| m.1 > 0).collect();
    // Heaviest first; equal weights keep discovery order (deterministic for a seed).
    weighted.sort_by_key(|m| std::cmp::Reverse(m.1));
    weighted.truncate(config.max_modes.max(1));
    let total = data.len() as f32;
    weighted
        .into_iter()
        .map(|(p, c)| Mode {
            position: [p[0] as f32, p[1] as f32, p[2] as f32],
            weight: c as f32 / total,
        })
        .collect()
}

/// The means of the (at most `n`) grid cells of side `h` holding the most points, densest first
/// (ties in order of first appearance).
fn densest_cells(data: &[[f64; 3]], h: f64, n: usize) -> Vec<[f64; 3]> {
    let cell = |p: &[f64; 3]| p.map(|x| (x / h).floor() as i64);
    let mut keyed: Vec<([i64; 3], usize)> = data.iter().enumerate().map(|(i, p)| (cell(p), i)).collect();
    keyed.sort_unstable();
    // (count, first index, sum)
    let mut cells: Vec<(usize, usize, [f64; 3])> = Vec::new();
    let mut start = 0;
    while start < keyed.len() {
        let mut end = start;
        let mut sum = [0.0; 3];
        let mut first = usize::MAX;
        while end < keyed.len() && keyed[end].0 == keyed[start].0 {
            let p = data[keyed[end].1];
            sum = [sum[0] + p[0], sum[1] + p[1], sum[2] + p[2]];
            first = first.min(keyed[end].1);
            end += 1;
        }
        cells.push((end - start, first, sum));
        start = end;
    }
    cells.sort_by_key(|c| (std::cmp::Reverse(c.0), c.1));
    cells
        .into_iter()
        .take(n)
        .map(|(count, _, sum)| sum.map(|s| s / count as f64))
        .collect()
}

fn dist_sq(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn blob(c: [f32; 3], n: usize, rng: &mut ChaCha8Rng) -> Vec<[f32; 3]> {
        (0..n)
            .map(|_| std::array::from_fn(|k| c[k] + rng.random_range(-0.02..0.02)))
            .collect()
    }

    #[test]
    fn finds_two_clusters_with_their_shares_not_their_mean() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut pts = blob([1.0, 2.0, 3.0], 300, &mut rng);
        pts.extend(blob([-1.0, 0.0, 0.5], 100, &mut rng));
        let modes = find_modes(
            &pts,
            &MeanShiftConfig {
                max_seeds: 400,
                ..Default::default()
            },
            &mut rng,
        );
        assert_eq!(modes.len(), 2, "{modes:?}");
        let near = |m: &Mode, c: [f32; 3]| (0..3).all(|k| (m.position[k] - c[k]).abs() < 0.01);
        assert!(near(&modes[0], [1.0, 2.0, 3.0]), "{:?}", modes[0]);
        assert!(near(&modes[1], [-1.0, 0.0, 0.5]), "{:?}", modes[1]);
        assert!((modes[0].weight - 0.75).abs() < 0.01 && (modes[1].weight - 0.25).abs() < 0.01);
    }

    #[test]
    fn keeps_at_most_max_modes_and_handles_tiny_leaves() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let pts: Vec<[f32; 3]> = (0..10).map(|i| [i as f32, 0.0, 0.0]).collect();
        let modes = find_modes(
            &pts,
            &MeanShiftConfig {
                max_modes: 3,
                ..Default::default()
            },
            &mut rng,
        );
        assert_eq!(modes.len(), 3);
        let one = find_modes(&[[0.5, 0.5, 0.5]], &MeanShiftConfig::default(), &mut rng);
        assert_eq!(
            one,
            vec![Mode {
                position: [0.5, 0.5, 0.5],
                weight: 1.0
            }]
        );
        assert!(find_modes(&[], &MeanShiftConfig::default(), &mut rng).is_empty());
    }
}
