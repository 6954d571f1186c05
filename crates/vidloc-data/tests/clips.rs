//! Clip windows: inside one sequence, with stride and skip; evaluation windows cover every frame.

use vidloc_data::clips::{ClipSpec, covering_owners, covering_windows, sliding_windows, training_windows};

#[test]
fn training_windows_follow_stride_and_skip() {
    let w = training_windows(
        10,
        &ClipSpec {
            length: 3,
            stride: 2,
            skip: 2,
        },
    )
    .unwrap();
    // span (3-1)*2+1 = 5 → starts 0, 2, 4 (4 + 5 = 9 ≤ 10), 6 would need frame 10.
    assert_eq!(w, vec![vec![0, 2, 4], vec![2, 4, 6], vec![4, 6, 8]]);
}

#[test]
fn training_windows_never_leave_the_sequence() {
    for len in 1..40 {
        for length in 1..6 {
            for stride in 1..4 {
                for skip in 1..4 {
                    let spec = ClipSpec { length, stride, skip };
                    match training_windows(len, &spec) {
                        Ok(ws) => {
                            assert!(!ws.is_empty());
                            for w in ws {
                                assert_eq!(w.len(), length);
                                assert!(w.iter().all(|&i| i < len));
                                assert!(w.windows(2).all(|p| p[1] - p[0] == skip));
                            }
                        }
                        Err(e) => {
                            assert!(spec.span() > len, "{spec:?} on {len}: {e}");
                            assert!(e.to_string().contains("longer than the sequence"));
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn covering_windows_cover_every_frame_and_end_aligned() {
    let w = covering_windows(10, 4).unwrap();
    assert_eq!(w, vec![vec![0, 1, 2, 3], vec![4, 5, 6, 7], vec![6, 7, 8, 9]]);
    for len in 1..30 {
        for length in 1..=len {
            let ws = covering_windows(len, length).unwrap();
            let owners = covering_owners(&ws, len);
            assert!(owners.iter().all(|o| o.is_some()), "len {len} length {length}");
            assert_eq!(*ws.last().unwrap().last().unwrap(), len - 1);
            assert!(
                ws.iter()
                    .all(|w| w.len() == length && w.windows(2).all(|p| p[1] == p[0] + 1))
            );
        }
    }
}

#[test]
fn sliding_windows_read_each_frame_where_it_is_most_central() {
    // 10 frames, windows of 4 every 2: starts 0, 2, 4, 6. Context of position k is min(k, 3 - k):
    // 0, 1, 1, 0. Frame 0: only window 0 (k = 0). Frame 1: window 0 k = 1 (context 1). Frame 2:
    // window 0 k = 2 (context 1) ties window 1 k = 0 (0) → window 0. Frame 3: window 0 k = 3 (0),
    // window 1 k = 1 (1) → window 1. Frame 4: window 1 k = 2 (1) ties window 2 k = 0 (0) →
    // window 1; frame 5: window 2 k = 1; 6: window 2 k = 2; 7: window 3 k = 1; 8: window 3 k = 2;
    // 9: window 3 k = 3.
    let s = sliding_windows(10, 4, 2).unwrap();
    assert_eq!(
        s.windows,
        vec![
            vec![0, 1, 2, 3],
            vec![2, 3, 4, 5],
            vec![4, 5, 6, 7],
            vec![6, 7, 8, 9]
        ]
    );
    assert_eq!(
        s.owner,
        vec![
            (0, 0),
            (0, 1),
            (0, 2),
            (1, 1),
            (1, 2),
            (2, 1),
            (2, 2),
            (3, 1),
            (3, 2),
            (3, 3)
        ]
    );
    // hop = length: the covering windows, each frame from its own window.
    for len in 1..25 {
        for length in 1..=len {
            let s = sliding_windows(len, length, length).unwrap();
            assert_eq!(
                s.windows,
                covering_windows(len, length).unwrap(),
                "len {len} length {length}"
            );
            for (frame, &(w, k)) in s.owner.iter().enumerate() {
                assert_eq!(s.windows[w][k], frame);
            }
            // Any hop: every frame is owned by a window that contains it, the last ends at the end.
            for hop in 1..=length + 1 {
                let s = sliding_windows(len, length, hop).unwrap();
                assert_eq!(*s.windows.last().unwrap().last().unwrap(), len - 1);
                for (frame, &(w, k)) in s.owner.iter().enumerate() {
                    assert_eq!(s.windows[w][k], frame, "len {len} length {length} hop {hop}");
                }
            }
        }
    }
    assert!(sliding_windows(5, 6, 2).is_err());
    assert!(sliding_windows(5, 0, 2).is_err());
}

#[test]
fn clip_longer_than_sequence_is_an_error() {
    let e = covering_windows(5, 6).unwrap_err();
    assert_eq!(
        e.to_string(),
        "clip: clip length 6 is longer than the sequence (5 frames)"
    );
    let e = training_windows(
        5,
        &ClipSpec {
            length: 6,
            stride: 1,
            skip: 1,
        },
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("longer than the sequence (5 frames)"),
        "{e}"
    );
    assert!(
        training_windows(
            5,
            &ClipSpec {
                length: 2,
                stride: 0,
                skip: 1
            }
        )
        .is_err()
    );
}
