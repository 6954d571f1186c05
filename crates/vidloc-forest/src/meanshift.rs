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
    /// At most this many of them start a mean-shift climb.
    pub max_seeds: usize,
}

impl Default for MeanShiftConfig {
    fn default() -> Self {
        MeanShiftConfig {
            bandwidth_m: 0.05,
            max_modes: 3,
            max_points: 400,
            max_seeds: 64,
        }
    }
}

const MAX_ITERATIONS: usize = 50;

/// The modes of `points`, heaviest first; empty when `points` is empty.
pub fn find_modes(points: &[[f32; 3]], config: &MeanShiftConfig, rng: &mut ChaCha8Rng) -> Vec<Mode> {
    if points.is_empty() {
        return Vec::new();
    }
    let subset = |pts: &[[f32; 3]], k: usize, rng: &mut ChaCha8Rng| -> Vec<[f64; 3]> {
        let to64 = |p: &[f32; 3]| [p[0] as f64, p[1] as f64, p[2] as f64];
        if pts.len() <= k {
            pts.iter().map(to64).collect()
        } else {
            sample(rng, pts.len(), k).iter().map(|i| to64(&pts[i])).collect()
        }
    };
    let data = subset(points, config.max_points.max(1), rng);
    let seeds = if data.len() <= config.max_seeds {
        data.clone()
    } else {
        sample(rng, data.len(), config.max_seeds.max(1))
            .iter()
            .map(|i| data[i])
            .collect()
    };
    let h = config.bandwidth_m.max(1e-6) as f64;
    let inv_two_h2 = 1.0 / (2.0 * h * h);
    let tol_sq = (1e-3 * h).powi(2);
    // (position, seeds converged there)
    let mut modes: Vec<([f64; 3], usize)> = Vec::new();
    for seed in seeds.iter() {
        let mut x = *seed;
        for _ in 0..MAX_ITERATIONS {
            let mut acc = [0.0; 3];
            let mut wsum = 0.0;
            for p in &data {
                let d2 = dist_sq(&x, p);
                let w = (-d2 * inv_two_h2).exp();
                acc = [acc[0] + w * p[0], acc[1] + w * p[1], acc[2] + w * p[2]];
                wsum += w;
            }
            let next = [acc[0] / wsum, acc[1] / wsum, acc[2] / wsum];
            let moved = dist_sq(&next, &x);
            x = next;
            if moved < tol_sq {
                break;
            }
        }
        match modes.iter_mut().find(|(m, _)| dist_sq(m, &x) < 0.25 * h * h) {
            Some((_, count)) => *count += 1,
            None => modes.push((x, 1)),
        }
    }
    // Heaviest first; equal weights keep discovery order (deterministic for a seed).
    modes.sort_by_key(|m| std::cmp::Reverse(m.1));
    modes.truncate(config.max_modes.max(1));
    let total = seeds.len() as f32;
    modes
        .into_iter()
        .map(|(p, c)| Mode {
            position: [p[0] as f32, p[1] as f32, p[2] as f32],
            weight: c as f32 / total,
        })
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
