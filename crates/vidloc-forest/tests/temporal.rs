//! The temporal model on hand-built sequences of hypotheses: twins that fool the single-frame
//! winner, streaming against offline, and gaps of frames without hypotheses.

use vidloc_forest::temporal::{Candidate, Lattice, choose_sequence};
use vidloc_forest::{MotionPrior, TemporalConfig, TemporalEstimate, TemporalSource};
use vidloc_geometry::{CamToWorld, Pose, Quat, frame_error};

/// The twin room's offset (as in the aliased scene).
const TWIN: f64 = 8.5;

/// The camera of frame `t` of a walk along x at 5 cm per frame, turning 1° per frame.
fn truth(t: usize) -> CamToWorld {
    let yaw = (t as f64).to_radians();
    CamToWorld(Pose::new(
        Quat::from_axis_angle([0.0, 0.0, 1.0], yaw).unwrap(),
        [0.05 * t as f64, 1.0, 1.5],
    ))
}

fn shifted(p: CamToWorld, dx: f64) -> CamToWorld {
    let mut q = p;
    q.0.translation[0] += dx;
    q
}

fn cand(pose: CamToWorld, score: f64) -> Candidate {
    Candidate { pose, score }
}

fn prior() -> MotionPrior {
    let walk: Vec<CamToWorld> = (0..50).map(truth).collect();
    MotionPrior::learn([walk.as_slice()]).unwrap()
}

fn err_m(e: &TemporalEstimate, t: usize) -> f64 {
    frame_error(&e.pose.expect("an estimate"), &truth(t)).translation_m
}

/// Frames 0–9 and 31–39 show a distinctive corridor (one hypothesis, the right one); frames
/// 10–30 a twin room, where the twin scores a little higher than the truth on every other frame
/// and on every frame from 20 on, and a wrong local pose 0.5 m off turns up too.
fn twin_walk() -> Vec<Vec<Candidate>> {
    (0..40)
        .map(|t| {
            let right = cand(truth(t), 0.5);
            if !(10..=30).contains(&t) {
                return vec![right];
            }
            let twin_score = if t % 2 == 1 || t >= 20 { 0.55 } else { 0.45 };
            let mut c = vec![
                cand(shifted(truth(t), TWIN), twin_score),
                right,
                cand(shifted(truth(t), 0.5), 0.2),
            ];
            // RANSAC lists its winner first.
            c.sort_by(|a, b| b.score.total_cmp(&a.score));
            c
        })
        .collect()
}

#[test]
fn the_temporal_choice_keeps_the_room_the_single_frame_winner_flips_out_of() {
    let frames = twin_walk();
    let winner_errors: Vec<f64> = (0..frames.len())
        .map(|t| frame_error(&frames[t][0].pose, &truth(t)).translation_m)
        .collect();
    let flips = winner_errors
        .windows(2)
        .filter(|w| (w[0] > 1.0) != (w[1] > 1.0))
        .count();
    assert!(
        flips >= 10,
        "the single-frame winner flips between the twins ({flips} flips)"
    );
    let config = TemporalConfig::default();
    let chosen = choose_sequence(&frames, &prior(), &config);
    for (t, e) in chosen.iter().enumerate() {
        assert!(matches!(e.source, TemporalSource::Chosen(_)), "frame {t}: {e:?}");
        assert!(err_m(e, t) < 1e-9, "frame {t} chose {:?}", e.pose);
    }
    // Filtering only (lag 0) cannot know more than the past, which here is enough too.
    let filtered = choose_sequence(
        &frames,
        &prior(),
        &TemporalConfig {
            lag: Some(0),
            ..config
        },
    );
    assert!(filtered.iter().enumerate().all(|(t, e)| err_m(e, t) < 1e-9));
}

/// A sequence where the future matters: the walk enters the twin room from nowhere (no corridor
/// before it), so the first frames are ambiguous until the corridor shows up at frame 25.
fn ambiguous_start() -> Vec<Vec<Candidate>> {
    (0..40)
        .map(|t| {
            let right = cand(truth(t), 0.5);
            if t >= 25 {
                vec![right]
            } else {
                vec![cand(shifted(truth(t), TWIN), 0.52), right]
            }
        })
        .collect()
}

#[test]
fn streaming_with_a_lag_covering_the_sequence_is_the_offline_choice() {
    for frames in [twin_walk(), ambiguous_start()] {
        let prior = prior();
        let mut lattice = Lattice::new(prior, TemporalConfig::default());
        for f in &frames {
            lattice.push(f.clone());
        }
        let offline = lattice.offline();
        let lag = frames.len() - 1;
        let streamed: Vec<TemporalEstimate> = (0..frames.len()).map(|t| lattice.decide(t, lag)).collect();
        assert_eq!(streamed, offline);
        let via_config = choose_sequence(
            &frames,
            &prior,
            &TemporalConfig {
                lag: Some(lag),
                ..TemporalConfig::default()
            },
        );
        assert_eq!(via_config, offline);
    }
    // Offline and with a long lag the ambiguous start is resolved by the corridor at frame 25;
    // the forward filter alone follows the (higher-scoring) twin until then.
    let frames = ambiguous_start();
    let offline = choose_sequence(&frames, &prior(), &TemporalConfig::default());
    assert!(offline.iter().enumerate().all(|(t, e)| err_m(e, t) < 1e-9));
    let filtered = choose_sequence(
        &frames,
        &prior(),
        &TemporalConfig {
            lag: Some(0),
            ..TemporalConfig::default()
        },
    );
    assert!(err_m(&filtered[0], 0) > 8.0, "{:?}", filtered[0]);
    assert!(filtered[30..].iter().zip(30..).all(|(e, t)| err_m(e, t) < 1e-9));
}

#[test]
fn a_decision_with_lag_zero_depends_only_on_the_frames_so_far() {
    let frames = ambiguous_start();
    let mut lattice = Lattice::new(prior(), TemporalConfig::default());
    let mut early = Vec::new();
    for (t, f) in frames.iter().enumerate() {
        lattice.push(f.clone());
        early.push(lattice.decide(t, 0));
    }
    let late: Vec<TemporalEstimate> = (0..frames.len()).map(|t| lattice.decide(t, 0)).collect();
    assert_eq!(early, late);
}

#[test]
fn short_gaps_are_bridged_and_long_ones_have_no_estimate() {
    let config = TemporalConfig {
        bridge_frames: 4,
        max_gap: 10,
        ..TemporalConfig::default()
    };
    let short = 10..13; // 3 frames without hypotheses
    let long = 20..32; // 12 frames
    let frames: Vec<Vec<Candidate>> = (0..45)
        .map(|t| {
            if short.contains(&t) || long.contains(&t) {
                Vec::new()
            } else if t == 16 {
                // A lone wrong hypothesis among right ones: skipped, then bridged.
                vec![cand(shifted(truth(t), TWIN), 0.6)]
            } else {
                vec![cand(truth(t), 0.5)]
            }
        })
        .collect();
    let chosen = choose_sequence(&frames, &prior(), &config);
    for (t, e) in chosen.iter().enumerate() {
        if long.contains(&t) {
            assert_eq!(e.source, TemporalSource::None, "frame {t}");
            assert!(e.pose.is_none());
        } else if short.contains(&t) || t == 16 {
            assert_eq!(e.source, TemporalSource::Bridged, "frame {t}");
            // Interpolated between neighbours on a gently turning walk: within a few millimetres.
            assert!(err_m(e, t) < 5e-3, "frame {t}: {} m", err_m(e, t));
        } else {
            assert_eq!(e.source, TemporalSource::Chosen(0), "frame {t}");
            assert!(err_m(e, t) < 1e-9);
        }
    }
    // The trajectory restarts after the long gap, in the right room.
    assert!((32..45).all(|t| err_m(&chosen[t], t) < 1e-9));
}

#[test]
fn a_long_stream_forgetting_what_no_choice_reads_again_decides_as_one_keeping_everything() {
    // Ten twin walks one after the other with gaps between them: 600 frames, longer than the
    // motion prior's maximum gap (each gap restarts the trajectory) many times over.
    let config = TemporalConfig {
        max_gap: 12,
        bridge_frames: 6,
        ..TemporalConfig::default()
    };
    let mut frames = Vec::new();
    for _ in 0..10 {
        frames.extend(twin_walk());
        frames.extend(std::iter::repeat_n(Vec::new(), 20));
    }
    for lag in [0, 3, 10] {
        let mut whole = Lattice::new(prior(), config.clone());
        let mut bounded = Lattice::new(prior(), config.clone());
        let (mut expected, mut got) = (Vec::new(), Vec::new());
        let mut next = 0;
        for f in &frames {
            whole.push(f.clone());
            bounded.push(f.clone());
            while next + lag < whole.len() {
                expected.push(whole.decide(next, lag));
                got.push(bounded.decide(next, lag));
                next += 1;
                bounded.forget_before((next).saturating_sub(config.bridge_frames));
            }
        }
        assert_eq!(got, expected, "lag {lag}");
        assert_eq!(got.len(), frames.len() - lag);
        // What is held stays within the lag, the bridged gap and the maximum gap.
        assert!(bounded.len() - bounded.first_held() <= lag + config.bridge_frames + config.max_gap + 2);
        assert!(bounded.first_held() > 400, "{}", bounded.first_held());
    }
}
