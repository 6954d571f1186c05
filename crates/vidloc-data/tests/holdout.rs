//! The validation rules of `vidloc_data::holdout`: which training frames are trained on, which
//! validate, and that none of the rules but "test" looks at the test split.

use std::path::PathBuf;

use vidloc_data::holdout::{HoldOut, SequencePart, Validation, ValidationRule};
use vidloc_data::{Dataset, Frame, Layout, Sequence, Split};
use vidloc_geometry::{CamToWorld, Pose};

/// A dataset in memory: training sequences `train` and test sequences `test` as (name, frames).
fn dataset(train: &[(&str, usize)], test: &[(&str, usize)]) -> Dataset {
    let sequence = |name: &str, n: usize, split: Split| Sequence {
        lens: None,
        name: name.to_string(),
        split,
        frames: (0..n)
            .map(|i| Frame {
                color: PathBuf::from(format!("{name}/{i}.png")),
                depth: None,
                pose: CamToWorld(Pose::IDENTITY),
                index: i,
                timestamp: i as f64 / 30.0,
                sequence: name.to_string(),
                split,
            })
            .collect(),
    };
    let mut sequences: Vec<Sequence> = train.iter().map(|(n, k)| sequence(n, *k, Split::Train)).collect();
    sequences.extend(test.iter().map(|(n, k)| sequence(n, *k, Split::Test)));
    Dataset {
        root: PathBuf::from("/data/scene"),
        name: "scene".into(),
        layout: Layout::SevenScenes,
        sequences,
        depth_intrinsics: None,
        color_intrinsics: None,
        color_distortion: None,
        units: vidloc_data::LengthUnit::Metres,
        metric_scale: None,
    }
}

fn part(name: &str, frames: std::ops::Range<usize>) -> SequencePart {
    SequencePart {
        name: name.into(),
        frames,
    }
}

#[test]
fn auto_holds_out_the_last_tenth_of_every_training_sequence() {
    let d = dataset(&[("seq-01", 100), ("seq-02", 35)], &[("seq-03", 50)]);
    let h = HoldOut::new(&d, &ValidationRule::Auto).unwrap();
    assert_eq!(h.train, vec![part("seq-01", 0..90), part("seq-02", 0..31)]);
    assert_eq!(
        h.validation,
        Validation::HeldOut(vec![part("seq-01", 90..100), part("seq-02", 31..35)])
    );
    assert!(h.warning.is_none());
    let sel = h.selection(&d);
    assert!(sel.held_out);
    assert_eq!(sel.sequences.len(), 2);
    assert_eq!(sel.sequences[0].frames.len(), 10);
    assert_eq!(sel.sequences[0].frames[0].index, 90);
    assert_eq!(sel.sequences[1].frames[0].index, 31);
    assert!(sel.sequences.iter().all(|s| s.split == Split::Train));
    assert_eq!(sel.labels, vec!["seq-01 frames 90..100", "seq-02 frames 31..35"]);
}

#[test]
fn one_training_sequence_validates_on_its_tail_not_on_the_test_split() {
    // 7-Scenes heads has one training sequence: the old rule selected on the test split.
    let d = dataset(&[("seq-02", 1000)], &[("seq-01", 1000)]);
    let h = HoldOut::new(&d, &ValidationRule::Auto).unwrap();
    assert_eq!(h.train, vec![part("seq-02", 0..900)]);
    assert_eq!(h.validation, Validation::HeldOut(vec![part("seq-02", 900..1000)]));
    let sel = h.selection(&d);
    assert!(
        sel.sequences
            .iter()
            .all(|s| s.name == "seq-02" && s.split == Split::Train)
    );
}

#[test]
fn tail_counts_round_and_keep_one_frame_on_each_side() {
    let d = dataset(&[("a", 3), ("b", 1), ("c", 2)], &[]);
    let h = HoldOut::new(&d, &ValidationRule::Auto).unwrap();
    // 3 frames: round(0.3) = 0 → at least 1; 1 frame: trained on whole; 2 frames: 1 held out.
    assert_eq!(h.train, vec![part("a", 0..2), part("b", 0..1), part("c", 0..1)]);
    assert_eq!(
        h.validation,
        Validation::HeldOut(vec![part("a", 2..3), part("c", 1..2)])
    );
    let h = HoldOut::new(&dataset(&[("a", 10)], &[]), &ValidationRule::Tail(0.95)).unwrap();
    assert_eq!(h.train, vec![part("a", 0..1)]);
    let only_single_frames = dataset(&[("a", 1)], &[("t", 5)]);
    let e = HoldOut::new(&only_single_frames, &ValidationRule::Auto).unwrap_err();
    assert!(e.to_string().contains("no tail can be held out"), "{e}");
}

#[test]
fn tail_fraction_is_configurable() {
    let d = dataset(&[("a", 100)], &[]);
    let h = HoldOut::new(&d, &ValidationRule::Tail(0.25)).unwrap();
    assert_eq!(h.train, vec![part("a", 0..75)]);
    assert!(h.description.contains("25 %"), "{}", h.description);
}

#[test]
fn sequence_rule_holds_out_that_sequence_whole() {
    let d = dataset(
        &[("seq-01", 10), ("seq-02", 10), ("seq-03", 10)],
        &[("seq-04", 10)],
    );
    let h = HoldOut::new(&d, &ValidationRule::Sequences(vec!["seq-02".into()])).unwrap();
    assert_eq!(h.train, vec![part("seq-01", 0..10), part("seq-03", 0..10)]);
    assert_eq!(h.validation, Validation::HeldOut(vec![part("seq-02", 0..10)]));
    assert_eq!(h.selection(&d).labels, vec!["seq-02"]);

    let e = HoldOut::new(&d, &ValidationRule::Sequences(vec!["seq-04".into()])).unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("/data/scene: "), "{msg}");
    assert!(msg.contains("no training sequence 'seq-04'") && msg.contains("seq-01, seq-02, seq-03"));
    let single = dataset(&[("seq-01", 10)], &[("seq-04", 10)]);
    let e = HoldOut::new(&single, &ValidationRule::Sequences(vec!["seq-01".into()])).unwrap_err();
    assert!(e.to_string().contains("leaves no training sequence"), "{e}");
}

#[test]
fn sequences_rule_holds_out_every_named_sequence_whole() {
    let d = dataset(
        &[("seq-01", 10), ("seq-02", 10), ("seq-03", 10)],
        &[("seq-04", 10)],
    );
    let rule: ValidationRule = "sequence:seq-03,seq-01".parse().unwrap();
    let h = HoldOut::new(&d, &rule).unwrap();
    assert_eq!(h.train, vec![part("seq-02", 0..10)]);
    assert_eq!(
        h.validation,
        Validation::HeldOut(vec![part("seq-01", 0..10), part("seq-03", 0..10)])
    );
    assert!(
        h.description.contains("sequences seq-03, seq-01"),
        "{}",
        h.description
    );
    let all: ValidationRule = "sequence:seq-01,seq-02,seq-03".parse().unwrap();
    let e = HoldOut::new(&d, &all).unwrap_err();
    assert!(e.to_string().contains("leaves no training sequence"), "{e}");
    let e = HoldOut::new(&d, &ValidationRule::Sequences(Vec::new())).unwrap_err();
    assert!(e.to_string().contains("names no sequence"), "{e}");
    let missing: ValidationRule = "sequence:seq-01,seq-09".parse().unwrap();
    let e = HoldOut::new(&d, &missing).unwrap_err();
    assert!(e.to_string().contains("no training sequence 'seq-09'"), "{e}");
}

#[test]
fn none_trains_on_everything_and_selects_on_the_training_frames() {
    let d = dataset(&[("a", 10), ("b", 5)], &[("t", 10)]);
    let h = HoldOut::new(&d, &ValidationRule::None).unwrap();
    assert_eq!(h.train, vec![part("a", 0..10), part("b", 0..5)]);
    assert_eq!(h.validation, Validation::None);
    let sel = h.selection(&d);
    assert!(!sel.held_out);
    assert!(sel.sequences.iter().all(|s| s.split == Split::Train));
    assert_eq!(sel.sequences.iter().map(|s| s.frames.len()).sum::<usize>(), 15);
}

#[test]
fn test_rule_is_the_only_one_that_reaches_the_test_split_and_it_warns() {
    let d = dataset(&[("a", 10)], &[("t", 7)]);
    let h = HoldOut::new(&d, &ValidationRule::Test).unwrap();
    assert_eq!(h.validation, Validation::TestSplit);
    assert_eq!(h.train, vec![part("a", 0..10)]);
    assert!(h.warning.as_deref().unwrap().contains("test split"));
    let sel = h.selection(&d);
    assert_eq!(sel.sequences.len(), 1);
    assert_eq!(sel.sequences[0].split, Split::Test);
    for rule in [
        ValidationRule::Auto,
        ValidationRule::Tail(0.5),
        ValidationRule::None,
        ValidationRule::Sequences(vec!["a".into()]),
    ] {
        let d = dataset(&[("a", 10), ("b", 10)], &[("t", 7)]);
        let h = HoldOut::new(&d, &rule).unwrap();
        assert!(h.warning.is_none());
        let sel = h.selection(&d);
        assert!(sel.sequences.iter().all(|s| s.split == Split::Train), "{rule}");
    }
}

#[test]
fn rules_parse_from_and_print_to_their_config_strings() {
    for text in [
        "auto",
        "tail:0.2",
        "sequence:seq-03",
        "sequence:seq-02,seq-03",
        "none",
        "test",
    ] {
        let rule: ValidationRule = text.parse().unwrap();
        assert_eq!(rule.to_string(), text);
    }
    assert_eq!(
        "tail:0.2".parse::<ValidationRule>().unwrap(),
        ValidationRule::Tail(0.2)
    );
    for bad in [
        "tail:0",
        "tail:1",
        "tail:x",
        "sequence:",
        "sequence:a,",
        "sequence:a,a",
        "last",
    ] {
        assert!(bad.parse::<ValidationRule>().is_err(), "{bad}");
    }
    assert_eq!(ValidationRule::default(), ValidationRule::Auto);
}

#[test]
fn long_name_lists_are_elided_in_the_middle() {
    use vidloc_data::holdout::name_list;
    let names: Vec<String> = (1..=500).map(|i| format!("seq-{i:02}")).collect();
    assert_eq!(
        name_list(&names),
        "seq-01, seq-02, seq-03, seq-04, seq-05, seq-06, …, seq-500 (500 in all)"
    );
    assert_eq!(name_list(&names[..8]), names[..8].join(", "));
    assert_eq!(name_list::<&str>(&[]), "");
}
