//! One preemptive-RANSAC round's pixels, laid out so that scoring a hypothesis on them runs four
//! pixels at a time in AVX2 registers.
//!
//! Why: scoring every hypothesis on every round's batch is most of a frame's localization
//! (`perf` on the demo's aliased scene, 37.6 ms per frame: the scoring closure 56 % of the
//! samples, compiled as scalar SSE2 with a loop-carried `minsd`/`cmova` chain per pixel). The
//! batch is regrouped into groups of [`LANES`] pixels: their camera points by axis, and their
//! candidates row by row (row `k` holds the `k`-th candidate of each of the four pixels, `+∞`
//! where a pixel has fewer), so one hypothesis transforms four points and compares four
//! candidates per instruction. The compiler left the plain lane loops ([`portable_score`])
//! scalar even with AVX2 enabled, hence the intrinsics in [`avx2`]. Measured on the demo's room
//! (900 test frames, 3 trees, 500 pixels, 1024 hypotheses, one thread): 25.4 / 24.5 → 14.7 /
//! 15.8 ms per frame (two runs each, interleaved), `errors.csv` and every pose identical.
//!
//! The arithmetic is the scalar path's, operation for operation (`R·p + t` summed left to right,
//! squared distance `dx² + dy² + dz²` in that order, no fused multiply-add), and each lane keeps
//! the first candidate strictly below its running minimum, starting from the pixel's threshold:
//! the matches, and so the poses, are the same bits as [`Observations`]' scalar search.

use super::{Observations, Rigid};

/// Pixels per group: one AVX2 register of `f64`.
const LANES: usize = 4;

/// A candidate row of one group: the `k`-th candidate world point of each of its pixels.
#[derive(Clone, Copy)]
struct Row {
    /// `w[axis][lane]`; `+∞` on every axis where the lane's pixel has fewer than `k + 1`
    /// candidates (its squared distance is then `+∞`, never below a threshold).
    w: [[f64; LANES]; 3],
    /// Index in [`Observations`] of each lane's candidate (unused where `w` is `+∞`), as `f64`
    /// (exact below 2⁵³) so that [`avx2::score`] selects it with the same `f64` compare mask
    /// and blend as the distance.
    candidate: [f64; LANES],
}

/// A round's pixels in groups of [`LANES`] (see the module docs).
pub(super) struct Batch {
    /// The drawn pixels (indices into [`Observations`]), in draw order.
    pixels: Vec<u32>,
    /// Per group: the camera points, `cam[axis][lane]` (0 in lanes past the last pixel).
    cam: Vec<[[f64; LANES]; 3]>,
    /// Per group: each lane's squared inlier threshold (`−∞` past the last pixel: no match).
    threshold_sq: Vec<[f64; LANES]>,
    /// Group `g`'s rows are `rows[starts[g]..starts[g + 1]]`.
    starts: Vec<u32>,
    rows: Vec<Row>,
}

impl Batch {
    /// The pixels `pixels` of `obs` with their squared thresholds.
    pub(super) fn gather(obs: &Observations, pixels: &[usize], threshold_sq: &[f64]) -> Batch {
        let groups = pixels.len().div_ceil(LANES);
        let mut batch = Batch {
            pixels: pixels.iter().map(|&i| i as u32).collect(),
            cam: Vec::with_capacity(groups),
            threshold_sq: Vec::with_capacity(groups),
            starts: Vec::with_capacity(groups + 1),
            rows: Vec::new(),
        };
        batch.starts.push(0);
        for group in pixels.chunks(LANES) {
            let mut cam = [[0.0; LANES]; 3];
            let mut thr = [f64::NEG_INFINITY; LANES];
            let mut rows = 0;
            for (l, &i) in group.iter().enumerate() {
                for (axis, c) in cam.iter_mut().enumerate() {
                    c[l] = obs.cam[i][axis];
                }
                thr[l] = threshold_sq[i];
                rows = rows.max(obs.candidates(i).len());
            }
            let first = batch.rows.len();
            batch.rows.resize(
                first + rows,
                Row {
                    w: [[f64::INFINITY; LANES]; 3],
                    candidate: [0.0; LANES],
                },
            );
            for (l, &i) in group.iter().enumerate() {
                for (k, c) in obs.candidates(i).enumerate() {
                    let row = &mut batch.rows[first + k];
                    for (axis, w) in row.w.iter_mut().enumerate() {
                        w[l] = obs.world[c][axis];
                    }
                    row.candidate[l] = c as f64;
                }
            }
            batch.cam.push(cam);
            batch.threshold_sq.push(thr);
            batch.starts.push(batch.rows.len() as u32);
        }
        batch
    }

    /// Score `pose` on the batch: push `(pixel, candidate)` for every pixel with a candidate
    /// within its threshold of the transformed camera point (the nearest, the first of equals),
    /// in draw order, and return the number of pixels without one. Runs [`avx2::score`] when
    /// the CPU has AVX2, else [`portable_score`]; both give the same bits.
    pub(super) fn score(&self, pose: &Rigid, inliers: &mut Vec<(u32, u32)>) -> usize {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            #[allow(unsafe_code)]
            // SAFETY: `avx2::score` only requires the CPU to support AVX2, detected just above.
            return unsafe { avx2::score(self, pose, inliers) };
        }
        portable_score(self, pose, inliers)
    }

    /// Group `g`'s candidate rows.
    fn group_rows(&self, g: usize) -> &[Row] {
        &self.rows[self.starts[g] as usize..self.starts[g + 1] as usize]
    }
}

/// The lane loops in plain Rust (the compiler keeps them scalar even with AVX2 enabled, hence
/// [`avx2::score`]).
fn portable_score(batch: &Batch, pose: &Rigid, inliers: &mut Vec<(u32, u32)>) -> usize {
    let mut outliers = 0;
    for (g, pixels) in batch.pixels.chunks(LANES).enumerate() {
        let p = transform(pose, &batch.cam[g]);
        let mut best = batch.threshold_sq[g];
        let mut found = [-1.0; LANES];
        for row in batch.group_rows(g) {
            nearer(row, &p, &mut best, &mut found);
        }
        outliers += collect(pixels, &found, inliers);
    }
    outliers
}

/// Push the matched lanes' `(pixel, candidate)` (`found` < 0: no match) and return the number
/// of unmatched pixels.
#[inline(always)]
fn collect(pixels: &[u32], found: &[f64; LANES], inliers: &mut Vec<(u32, u32)>) -> usize {
    let mut outliers = 0;
    for (l, &i) in pixels.iter().enumerate() {
        if found[l] < 0.0 {
            outliers += 1;
        } else {
            inliers.push((i, found[l] as u32));
        }
    }
    outliers
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::*;

    use super::{Batch, LANES, Rigid, collect};

    #[inline]
    #[target_feature(enable = "avx2")]
    fn load(a: &[f64; LANES]) -> __m256d {
        _mm256_set_pd(a[3], a[2], a[1], a[0])
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn lanes(v: __m256d) -> [f64; LANES] {
        let lo = _mm256_castpd256_pd128(v);
        let hi = _mm256_extractf128_pd::<1>(v);
        [
            _mm_cvtsd_f64(lo),
            _mm_cvtsd_f64(_mm_unpackhi_pd(lo, lo)),
            _mm_cvtsd_f64(hi),
            _mm_cvtsd_f64(_mm_unpackhi_pd(hi, hi)),
        ]
    }

    /// [`super::portable_score`] four lanes per instruction: the same operations in the same
    /// order (multiplies and adds, no fused multiply-add; a strict `<` compare and a blend).
    #[target_feature(enable = "avx2")]
    pub(super) fn score(batch: &Batch, pose: &Rigid, inliers: &mut Vec<(u32, u32)>) -> usize {
        let r = &pose.r;
        let m = [
            [
                _mm256_set1_pd(r[0][0]),
                _mm256_set1_pd(r[0][1]),
                _mm256_set1_pd(r[0][2]),
            ],
            [
                _mm256_set1_pd(r[1][0]),
                _mm256_set1_pd(r[1][1]),
                _mm256_set1_pd(r[1][2]),
            ],
            [
                _mm256_set1_pd(r[2][0]),
                _mm256_set1_pd(r[2][1]),
                _mm256_set1_pd(r[2][2]),
            ],
        ];
        let t = [
            _mm256_set1_pd(pose.t[0]),
            _mm256_set1_pd(pose.t[1]),
            _mm256_set1_pd(pose.t[2]),
        ];
        let mut outliers = 0;
        for (g, pixels) in batch.pixels.chunks(LANES).enumerate() {
            let c = &batch.cam[g];
            let cam = [load(&c[0]), load(&c[1]), load(&c[2])];
            let mut p = [_mm256_setzero_pd(); 3];
            for a in 0..3 {
                let sum = _mm256_add_pd(
                    _mm256_add_pd(_mm256_mul_pd(m[a][0], cam[0]), _mm256_mul_pd(m[a][1], cam[1])),
                    _mm256_mul_pd(m[a][2], cam[2]),
                );
                p[a] = _mm256_add_pd(sum, t[a]);
            }
            let mut best = load(&batch.threshold_sq[g]);
            let mut found = _mm256_set1_pd(-1.0);
            for row in batch.group_rows(g) {
                let dx = _mm256_sub_pd(load(&row.w[0]), p[0]);
                let dy = _mm256_sub_pd(load(&row.w[1]), p[1]);
                let dz = _mm256_sub_pd(load(&row.w[2]), p[2]);
                let d = _mm256_add_pd(
                    _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                    _mm256_mul_pd(dz, dz),
                );
                let lt = _mm256_cmp_pd::<_CMP_LT_OQ>(d, best);
                best = _mm256_blendv_pd(best, d, lt);
                found = _mm256_blendv_pd(found, load(&row.candidate), lt);
            }
            outliers += collect(pixels, &lanes(found), inliers);
        }
        outliers
    }
}

/// `R·p + t` of four points, as [`Rigid::apply`] computes it.
#[inline(always)]
fn transform(pose: &Rigid, cam: &[[f64; LANES]; 3]) -> [[f64; LANES]; 3] {
    let m = &pose.r;
    let mut p = [[0.0; LANES]; 3];
    for (axis, out) in p.iter_mut().enumerate() {
        for l in 0..LANES {
            out[l] =
                (m[axis][0] * cam[0][l] + m[axis][1] * cam[1][l] + m[axis][2] * cam[2][l]) + pose.t[axis];
        }
    }
    p
}

/// Lane by lane: where `row`'s candidate is strictly nearer `p` than `best`, take it.
#[inline(always)]
fn nearer(row: &Row, p: &[[f64; LANES]; 3], best: &mut [f64; LANES], found: &mut [f64; LANES]) {
    for l in 0..LANES {
        let dx = row.w[0][l] - p[0][l];
        let dy = row.w[1][l] - p[1][l];
        let dz = row.w[2][l] - p[2][l];
        let d = dx * dx + dy * dy + dz * dz;
        let lt = d < best[l];
        best[l] = if lt { d } else { best[l] };
        found[l] = if lt { row.candidate[l] } else { found[l] };
    }
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use vidloc_geometry::{Pose, Quat, Vec3};

    use super::*;

    /// The candidate of each batch pixel nearest `p` within its threshold, by the scalar search
    /// (for the test below).
    fn scalar_matches(
        obs: &Observations,
        pixels: &[usize],
        threshold_sq: &[f64],
        pose: &Rigid,
    ) -> Vec<Option<usize>> {
        pixels
            .iter()
            .map(|&i| obs.best_match(i, pose.apply(obs.cam[i]), threshold_sq[i]))
            .collect()
    }

    /// Pixels with 0–9 candidates, some of them exact ties, scored by both paths: the same
    /// matches in the same order, and the same outlier count.
    #[test]
    fn the_grouped_scoring_matches_the_scalar_search() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let pose = Pose::new(
            Quat::from_axis_angle([0.3, -1.0, 0.2], 0.6).unwrap(),
            [0.4, 1.1, -0.7],
        );
        let rigid = Rigid::of(&pose);
        let mut obs = Observations::new();
        for i in 0..203 {
            let cam: Vec3 = [
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
                rng.random_range(0.5..4.0),
            ];
            let truth = pose.transform_point(cam);
            let n = rng.random_range(0..10);
            let mut cands: Vec<(Vec3, f32)> = (0..n)
                .map(|_| {
                    let w = truth.map(|x| x + rng.random_range(-0.15..0.15));
                    (w, 1.0)
                })
                .collect();
            if i % 7 == 0 && n >= 2 {
                cands[1] = cands[0];
            }
            obs.push_pixel(cam, 0.01 * cam[2], cands);
        }
        let threshold_sq: Vec<f64> = (0..obs.len())
            .map(|i| if i % 5 == 0 { 0.0 } else { 0.01 })
            .collect();
        let pixels: Vec<usize> = (0..150).map(|_| rng.random_range(0..obs.len())).collect();
        let batch = Batch::gather(&obs, &pixels, &threshold_sq);
        let mut inliers = Vec::new();
        let outliers = batch.score(&rigid, &mut inliers);
        let mut portable = Vec::new();
        assert_eq!(portable_score(&batch, &rigid, &mut portable), outliers);
        assert_eq!(portable, inliers, "the portable and the dispatched path agree");
        let scalar = scalar_matches(&obs, &pixels, &threshold_sq, &rigid);
        let expected: Vec<(u32, u32)> = pixels
            .iter()
            .zip(&scalar)
            .filter_map(|(&i, m)| m.map(|c| (i as u32, c as u32)))
            .collect();
        assert_eq!(inliers, expected);
        assert_eq!(outliers, scalar.iter().filter(|m| m.is_none()).count());
        assert!(outliers > 10 && inliers.len() > 50, "both outcomes are exercised");
    }
}
