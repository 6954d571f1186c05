//! Series prepared for drawing. A line joins two estimates only where the quantity really moved
//! between them: angles are wrapped to (−180°, 180°] (an unwrapped yaw drifts by multiples of 360°
//! and reads as an error), and a series is cut into runs wherever consecutive values jump further
//! than a threshold (an angle crossing ±180°, a relocalization outlier, a frame without an
//! estimate), so an outlier is drawn as a point instead of a spike joined to its neighbours.

/// `a` degrees wrapped to (−180, 180].
pub fn wrap_deg(a: f64) -> f64 {
    let w = a.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

/// The runs of `points` to draw as lines: a run ends at a missing point (`None`) and where
/// `jumps(previous, next)` says the step between two consecutive points is too large to be joined.
/// Runs of one point are kept (drawn as points).
pub fn runs<P: Copy>(points: &[Option<P>], jumps: impl Fn(&P, &P) -> bool) -> Vec<Vec<P>> {
    let mut out: Vec<Vec<P>> = Vec::new();
    let mut current: Vec<P> = Vec::new();
    for p in points {
        match p {
            None => {
                if !current.is_empty() {
                    out.push(std::mem::take(&mut current));
                }
            }
            Some(p) => {
                if let Some(last) = current.last()
                    && jumps(last, p)
                {
                    out.push(std::mem::take(&mut current));
                }
                current.push(*p);
            }
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

/// Timestamped values `(t, v)` cut into runs where `|Δv| > max_jump`.
pub fn value_runs(points: &[Option<(f64, f64)>], max_jump: f64) -> Vec<Vec<(f64, f64)>> {
    runs(points, |a, b| (b.1 - a.1).abs() > max_jump)
}

/// Timestamped angles (degrees) wrapped to (−180°, 180°] and cut into runs at every wrap and
/// wherever the wrapped angle jumps by more than `max_jump` degrees (at most 180°: a larger step
/// between wrapped angles is always a wrap).
pub fn angle_runs(points: &[Option<(f64, f64)>], max_jump: f64) -> Vec<Vec<(f64, f64)>> {
    let wrapped: Vec<Option<(f64, f64)>> = points.iter().map(|p| p.map(|(t, a)| (t, wrap_deg(a)))).collect();
    value_runs(&wrapped, max_jump.min(180.0))
}

/// Planar points cut into runs where consecutive points are more than `max_jump` apart.
pub fn path_runs(points: &[Option<(f64, f64)>], max_jump: f64) -> Vec<Vec<(f64, f64)>> {
    runs(points, |a, b| (b.0 - a.0).hypot(b.1 - a.1) > max_jump)
}

/// The jump threshold for positions along a ground-truth path `gt`: four times its largest step
/// between consecutive frames, and at least a tenth of its largest extent along an axis — a true
/// motion is never cut, an estimate that leaves the path for a frame is.
pub fn position_jump(gt: &[[f64; 3]]) -> f64 {
    let step = gt
        .windows(2)
        .map(|w| {
            let d: f64 = (0..3).map(|a| (w[1][a] - w[0][a]).powi(2)).sum();
            d.sqrt()
        })
        .fold(0.0, f64::max);
    let extent = (0..3)
        .map(|a| {
            let (lo, hi) = gt.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[a]), hi.max(p[a]))
            });
            if hi >= lo { hi - lo } else { 0.0 }
        })
        .fold(0.0, f64::max);
    (4.0 * step).max(0.1 * extent).max(1e-6)
}

/// Angles jumping further than this between consecutive frames (degrees) are not joined.
pub const ANGLE_JUMP_DEG: f64 = 90.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapping_lands_in_the_half_open_interval() {
        for (a, w) in [
            (0.0, 0.0),
            (180.0, 180.0),
            (-180.0, 180.0),
            (190.0, -170.0),
            (-190.0, 170.0),
            (540.0, 180.0),
            (-450.0, -90.0),
            (900.0, 180.0),
            (359.0, -1.0),
        ] {
            assert!((wrap_deg(a) - w).abs() < 1e-9, "{a} → {} (want {w})", wrap_deg(a));
        }
    }

    #[test]
    fn an_angle_crossing_180_plots_without_a_360_degree_jump() {
        // A yaw turning steadily from 150° to 210° (= −150°) and on, unwrapped as estimators and
        // integrators produce it, then back across −180° the other way.
        let yaw: Vec<Option<(f64, f64)>> = (0..=120)
            .map(|i| {
                let t = i as f64 * 0.1;
                let a = if i <= 60 {
                    150.0 + i as f64
                } else {
                    270.0 - i as f64 * 2.0 + 60.0
                };
                Some((t, a))
            })
            .collect();
        let runs = angle_runs(&yaw, ANGLE_JUMP_DEG);
        assert!(runs.len() >= 2, "the wraps cut the series: {} runs", runs.len());
        assert_eq!(
            runs.iter().map(Vec::len).sum::<usize>(),
            yaw.len(),
            "no point is lost"
        );
        for run in &runs {
            for (t, a) in run {
                assert!(
                    *a > -180.0 && *a <= 180.0,
                    "angle {a} at t = {t} outside (−180, 180]"
                );
            }
            for w in run.windows(2) {
                assert!(
                    (w[1].1 - w[0].1).abs() <= ANGLE_JUMP_DEG,
                    "a line joins {:?} and {:?}",
                    w[0],
                    w[1]
                );
            }
        }
        // Every step of the input is at most 2°, so each run is a continuous stretch and the only
        // cuts are at the wraps: as many runs as crossings of ±180° plus one.
        let crossings = yaw
            .windows(2)
            .filter(|w| {
                let (a, b) = (w[0].unwrap().1, w[1].unwrap().1);
                (wrap_deg(b) - wrap_deg(a)).abs() > 180.0
            })
            .count();
        assert_eq!(runs.len(), crossings + 1);
    }

    #[test]
    fn an_outlier_and_a_missing_frame_end_runs() {
        let p = |t: f64, v: f64| Some((t, v));
        let series = [
            p(0.0, 1.0),
            p(1.0, 1.1),
            p(2.0, 9.0),
            p(3.0, 1.2),
            None,
            p(5.0, 1.3),
            p(6.0, 1.4),
        ];
        let r = value_runs(&series, 2.0);
        assert_eq!(
            r,
            vec![
                vec![(0.0, 1.0), (1.0, 1.1)],
                vec![(2.0, 9.0)],
                vec![(3.0, 1.2)],
                vec![(5.0, 1.3), (6.0, 1.4)]
            ]
        );
        let path = [
            Some((0.0, 0.0)),
            Some((0.1, 0.0)),
            Some((5.0, 5.0)),
            Some((0.2, 0.0)),
        ];
        assert_eq!(path_runs(&path, 1.0).len(), 3);
    }

    #[test]
    fn the_position_threshold_keeps_true_motion_joined() {
        let gt: Vec<[f64; 3]> = (0..100).map(|i| [i as f64 * 0.2, 1.0, 0.0]).collect();
        let j = position_jump(&gt);
        // Largest step 0.2 m → 0.8 m; extent 19.8 m → 1.98 m.
        assert!((j - 1.98).abs() < 1e-9, "{j}");
        let pts: Vec<Option<(f64, f64)>> = gt.iter().map(|p| Some((p[0], p[1]))).collect();
        assert_eq!(path_runs(&pts, j).len(), 1);
    }
}
