//! The training configuration: defaults, overrides, errors that name the key and the file, and
//! the shipped example files.

use std::path::Path;

use vidloc_nn::config::{ModelKind, TrainConfig, ValidationRule};

fn parse(text: &str, overrides: &[&str]) -> Result<TrainConfig, String> {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    TrainConfig::parse(text, Path::new("run.toml"), &overrides).map_err(|e| e.to_string())
}

#[test]
fn empty_file_gives_the_defaults() {
    assert_eq!(parse("", &[]).unwrap(), TrainConfig::default());
}

#[test]
fn overrides_are_toml_values_and_bare_words_are_strings() {
    let c = parse(
        "[train]\nepochs = 5\n",
        &[
            "train.epochs=3",
            "model.kind=posenet",
            "train.learning_rate=2e-4",
            "data.crop=[32, 24]",
        ],
    )
    .unwrap();
    assert_eq!(c.train.epochs, 3);
    assert_eq!(c.model.kind, ModelKind::PoseNet);
    assert_eq!(c.train.learning_rate, 2e-4);
    assert_eq!(c.data.crop, [32, 24]);
    let c = parse("", &["data.validation=\"test\"", "model.kind=\"vidloc-mdn\""]).unwrap();
    assert_eq!(c.data.validation, ValidationRule::Test);
    assert_eq!(c.model.kind, ModelKind::VidLocMdn);
}

#[test]
fn resolved_config_round_trips() {
    let c = parse(
        "seed = 4\n[model]\nkind = \"vidloc-mdn\"\nmixture_components = 5\n",
        &[],
    )
    .unwrap();
    assert_eq!(parse(&c.to_toml(), &[]).unwrap(), c);
}

#[test]
fn unknown_keys_and_bad_values_name_the_problem() {
    let e = parse("[train]\nepochs = 2\nlearning_rat = 0.1\n", &[]).unwrap_err();
    assert!(
        e.contains("run.toml") && e.contains("learning_rat") && e.contains("line 3"),
        "{e}"
    );
    let e = parse("colour = 1\n", &[]).unwrap_err();
    assert!(e.contains("colour"), "{e}");
    let e = parse("", &["train.epoch=3"]).unwrap_err();
    assert!(e.contains("train.epoch=3") && e.contains("epoch"), "{e}");
    let e = parse("", &["model.kind=resnet"]).unwrap_err();
    assert!(e.contains("resnet"), "{e}");
    let e = parse("", &["train.epochs"]).unwrap_err();
    assert!(e.contains("key=value"), "{e}");
    let e = parse("[model]\ndropout = 1.5\n", &[]).unwrap_err();
    assert!(e.contains("run.toml") && e.contains("model.dropout"), "{e}");
    let e = parse("[train]\nbatch_size = 0\n", &[]).unwrap_err();
    assert!(e.contains("train.batch_size"), "{e}");
}

#[test]
fn shipped_configs_parse() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/configs");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        TrainConfig::load(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
        count += 1;
    }
    assert!(count >= 2);
}

#[test]
fn cosine_schedule_decays_from_the_rate_to_a_twentieth() {
    use vidloc_nn::config::LrSchedule;
    assert_eq!(LrSchedule::Constant.factor(0.7), 1.0);
    let f = |p: f64| LrSchedule::Cosine.factor(p);
    assert!((f(0.0) - 1.0).abs() < 1e-12);
    // Halfway: 0.05 + 0.95 · ½(1 + cos π/2) = 0.525.
    assert!((f(0.5) - 0.525).abs() < 1e-12);
    assert!((f(1.0) - 0.05).abs() < 1e-12);
    let c = parse("[train]\nlr_schedule = \"cosine\"\n", &[]).unwrap();
    assert_eq!(c.train.lr_schedule, LrSchedule::Cosine);
    assert!(parse("[train]\nlr_schedule = \"linear\"\n", &[]).is_err());
    let e = parse("[model]\nfeature_grid = [0, 2]\n", &[]).unwrap_err();
    assert!(e.contains("model.feature_grid columns"), "{e}");
}

#[test]
fn validation_rules_parse_and_bad_ones_name_the_file_and_line() {
    let rule = |text: &str| parse(&format!("[data]\nvalidation = \"{text}\"\n"), &[]);
    assert_eq!(parse("", &[]).unwrap().data.validation, ValidationRule::Auto);
    assert_eq!(rule("none").unwrap().data.validation, ValidationRule::None);
    assert_eq!(
        rule("tail:0.2").unwrap().data.validation,
        ValidationRule::Tail(0.2)
    );
    assert_eq!(
        rule("sequence:seq-03").unwrap().data.validation,
        ValidationRule::Sequences(vec!["seq-03".into()])
    );
    let c = rule("sequence:seq-03").unwrap();
    assert_eq!(parse(&c.to_toml(), &[]).unwrap(), c, "round trip");
    let e = rule("tail:1.5").unwrap_err();
    assert!(
        e.contains("run.toml") && e.contains("line 2") && e.contains("(0, 1)"),
        "{e}"
    );
    let e = rule("last").unwrap_err();
    assert!(e.contains("validation rule 'last' is not a rule"), "{e}");
}
