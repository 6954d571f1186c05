//! The paper's claims checked on a scene's numbers, one sentence each, stating the numbers.

use std::collections::BTreeSet;

use super::names::{POSENET, SCORE_FOREST, SCORE_FOREST_TEMPORAL, SMOOTHING, VIDLOC, is_method};
use super::scene::SceneEvaluation;
use crate::{AmbiguitySplit, MethodMetrics, WindowRow};

/// How a claim's sentence ends.
fn verdict(holds: bool) -> &'static str {
    if holds { "holds" } else { "does NOT hold" }
}

/// The claims of the paper on `scene` (VidLoc at most half PoseNet's median error, VidLoc below
/// the smoothing baseline) and, given the window-length study's rows, that the error falls as
/// the window grows.
pub fn claims(scene: &SceneEvaluation, window: Option<&[WindowRow]>) -> Vec<String> {
    let mut out = Vec::new();
    let median = |name: &str| {
        scene
            .methods
            .iter()
            .find(|m| is_method(&m.method, name))
            .and_then(|m| MethodMetrics::of(m).median_translation_m)
    };
    if let (Some(v), Some(p)) = (median(VIDLOC), median(POSENET)) {
        let ratio = v / p;
        out.push(format!(
            "VidLoc's median translation error is {:.2}× PoseNet's ({v:.3} m vs {p:.3} m): claim (≤ 0.5×) {}.",
            ratio,
            verdict(ratio <= 0.5)
        ));
    }
    if let (Some(v), Some(s)) = (median(VIDLOC), median(SMOOTHING)) {
        out.push(format!(
            "VidLoc {v:.3} m vs smoothing baseline {s:.3} m: claim (VidLoc below) {}.",
            verdict(v < s)
        ));
    }
    if let Some(rows) = window {
        let e: Vec<f64> = rows
            .iter()
            .filter_map(|r| r.metrics.median_translation_m)
            .collect();
        if let (Some(first), Some(last), Some(r0), Some(rn)) =
            (e.first(), e.last(), rows.first(), rows.last())
        {
            let rises = e.windows(2).filter(|w| w[1] > w[0]).count();
            out.push(format!(
                "Window length: median error {first:.3} m at T={} → {last:.3} m at T={} ({rises} of {} steps rise): \
                 claim (falls as T grows) {}.",
                r0.length,
                rn.length,
                e.len().saturating_sub(1),
                verdict(last < first && rises * 3 <= e.len())
            ));
        }
    }
    out
}

/// The paper's outdoor (RobotCar) claims on the trajectory study's `rows` (VidLoc at each window
/// length T, over all test frames): the median translation error falls at **every** step as T
/// grows, and it is below PoseNet's (from `scene`, the same test frames) at every T.
pub fn trajectory_claims(scene: &SceneEvaluation, rows: &[WindowRow]) -> Vec<String> {
    let medians: Vec<(usize, f64)> = rows
        .iter()
        .map(|r| (r.length, r.metrics.median_translation_m.unwrap_or(f64::INFINITY)))
        .collect();
    let mut out = Vec::new();
    if medians.len() >= 2 {
        let path: Vec<String> = medians.iter().map(|(t, m)| format!("{m:.2} m (T={t})")).collect();
        let falls = medians.windows(2).all(|w| w[1].1 < w[0].1);
        out.push(format!(
            "VidLoc's median translation error {}: claim (falls at every step as T grows) {}.",
            path.join(" → "),
            verdict(falls)
        ));
    }
    let posenet = scene
        .methods
        .iter()
        .find(|m| is_method(&m.method, POSENET))
        .and_then(|m| MethodMetrics::of(m).median_translation_m);
    if let (Some(p), Some(worst)) = (posenet, medians.iter().map(|(_, m)| *m).reduce(f64::max)) {
        out.push(format!(
            "PoseNet {p:.2} m; VidLoc at most {worst:.2} m over these T: claim (VidLoc below PoseNet at every T) {}.",
            verdict(worst < p)
        ));
    }
    out
}

/// Each method's frames without an estimate and its all-frames median translation error on the
/// ambiguous test frames `views` (sequence, frame index) and on the others: where the methods
/// differ, and why. For the SCoRe Forest, which can refuse a frame, also whether it refused only
/// ambiguous frames; with the temporal forest beside it, whether the temporal context resolves
/// the twins (our step past the paper: its thesis applied to scene coordinates).
pub fn split_by_aliasing(scene: &SceneEvaluation, views: &BTreeSet<(String, usize)>) -> Vec<String> {
    let total = scene.methods.first().map(|m| m.frames().count()).unwrap_or(0);
    let mut out = vec![format!(
        "{} of {total} aliased-scene test frames show only a twin room (the same image exists in the other twin).",
        views.len()
    )];
    let median = |m: &MethodMetrics| {
        m.median_translation_m
            .map_or("∞".to_string(), |t| format!("{t:.3} m"))
    };
    for m in &scene.methods {
        let split = AmbiguitySplit::of(m, views);
        let (a, e) = (&split.ambiguous, &split.elsewhere);
        out.push(format!(
            "{}: median {} on twin-room frames ({} of {} without estimate), {} on the others ({} of {} without estimate).",
            m.method,
            median(a),
            a.frames_without_estimate,
            a.frames,
            median(e),
            e.frames_without_estimate,
            e.frames,
        ));
        if is_method(&m.method, SCORE_FOREST) {
            out.push(format!(
                "{}: only twin-room frames go without an estimate ({} of {} others without): check {}.",
                m.method,
                e.frames_without_estimate,
                e.frames,
                verdict(e.frames_without_estimate == 0)
            ));
        }
    }
    let split_of = |name: &str| {
        let m = scene.methods.iter().find(|m| is_method(&m.method, name))?;
        Some((AmbiguitySplit::of(m, views), MethodMetrics::of(m)))
    };
    if let (Some((plain, plain_all)), Some((temporal, temporal_all))) =
        (split_of(SCORE_FOREST), split_of(SCORE_FOREST_TEMPORAL))
    {
        let inf = f64::INFINITY;
        let (pa, ta) = (
            plain.ambiguous.median_translation_m.unwrap_or(inf),
            temporal.ambiguous.median_translation_m.unwrap_or(inf),
        );
        let (pe, te) = (
            plain.elsewhere.median_translation_m.unwrap_or(inf),
            temporal.elsewhere.median_translation_m.unwrap_or(inf),
        );
        out.push(format!(
            "{SCORE_FOREST_TEMPORAL}: {ta:.3} m on the twin-room frames against {SCORE_FOREST}'s {pa:.3} m, \
             {te:.3} against {pe:.3} m on the others, {:.1} % against {:.1} % of all frames within 5 cm / 5°: \
             claim (temporal context resolves the twins: below the plain forest on the twin-room frames, \
             not above it elsewhere) {}.",
            temporal_all.pct_5cm_5deg,
            plain_all.pct_5cm_5deg,
            verdict(ta < pa && te <= pe)
        ));
    }
    out
}
