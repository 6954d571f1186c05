//! Which frames choose the model: the validation rule, in one place.
//!
//! Training picks its best checkpoint on validation frames, and evaluation picks the smoothing
//! baseline's λ, VidLoc's window length and the mixture σ scale on them. All of these must come
//! from the same frames, and none of them from the test split unless the user asks for it.
//! [`HoldOut::new`] applies a [`ValidationRule`] to a dataset and says which training frames are
//! trained on and which validate; the trainer (`vidloc-nn`) and the evaluation both call it.
//!
//! Rules (`data.validation` in a training config):
//!
//! * `"auto"` (default) — the last [`DEFAULT_TAIL_FRACTION`] of **every** training sequence, a
//!   contiguous tail, is held out (not trained on) and validates; `"tail:F"` does the same with
//!   fraction `F` in (0, 1). The held-out count of a sequence of `n ≥ 2` frames is
//!   `max(1, round(F·n))`, at most `n − 1`; a sequence of one frame is trained on whole. Works
//!   with a single training sequence, and never touches the test split. (The frames just before
//!   a tail are close to its first frames in pose and appearance, so a tail is an optimistic
//!   validation set for its first few frames; it is still never the test split.)
//! * `"sequence:NAME[,NAME…]"` — the named training sequences are held out whole.
//! * `"none"` — nothing is held out; training keeps the last epoch, and evaluation's selections
//!   are made on the training frames themselves.
//! * `"test"` — the test split validates (every training frame is trained on). This selects on
//!   the data the results are reported on, so [`HoldOut::warning`] says so and callers print it.

use std::fmt;
use std::ops::Range;

use crate::{DataError, Dataset, Sequence, Split};

/// Fraction of every training sequence `"auto"` holds out.
pub const DEFAULT_TAIL_FRACTION: f64 = 0.1;

/// How the validation frames are chosen (see the module documentation). In TOML a string:
/// `"auto"`, `"tail:0.2"`, `"sequence:seq-03"`, `"none"` or `"test"`.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum ValidationRule {
    /// The last [`DEFAULT_TAIL_FRACTION`] of every training sequence.
    #[default]
    Auto,
    /// The last fraction (in (0, 1)) of every training sequence.
    Tail(f64),
    /// Training sequences held out whole (one or more: a model choice made on one walk is as
    /// noisy as that walk).
    Sequences(Vec<String>),
    /// No validation: the last epoch is kept.
    None,
    /// The test split (selection on the reported data; warned about).
    Test,
}

impl fmt::Display for ValidationRule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ValidationRule::Auto => f.write_str("auto"),
            ValidationRule::Tail(fraction) => write!(f, "tail:{fraction}"),
            ValidationRule::Sequences(names) => write!(f, "sequence:{}", names.join(",")),
            ValidationRule::None => f.write_str("none"),
            ValidationRule::Test => f.write_str("test"),
        }
    }
}

/// A `data.validation` value that is not a rule: the text given and what is wrong with it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("validation rule '{given}' {problem}")]
pub struct BadValidationRule {
    pub given: String,
    pub problem: String,
}

impl std::str::FromStr for ValidationRule {
    type Err = BadValidationRule;
    fn from_str(s: &str) -> Result<ValidationRule, BadValidationRule> {
        let expected =
            "expected \"auto\", \"tail:F\" (0 < F < 1), \"sequence:NAME[,NAME…]\", \"none\" or \"test\"";
        let bad = |problem: String| BadValidationRule {
            given: s.to_string(),
            problem,
        };
        match s.trim() {
            "auto" => Ok(ValidationRule::Auto),
            "none" => Ok(ValidationRule::None),
            "test" => Ok(ValidationRule::Test),
            other => {
                if let Some(names) = other.strip_prefix("sequence:") {
                    let names: Vec<String> = names.split(',').map(|n| n.trim().to_string()).collect();
                    if names.iter().any(String::is_empty) {
                        return Err(bad(format!("has an empty sequence name; {expected}")));
                    }
                    if let Some(dup) = names
                        .iter()
                        .enumerate()
                        .find_map(|(i, n)| names[..i].contains(n).then_some(n))
                    {
                        return Err(bad(format!("names '{dup}' twice")));
                    }
                    return Ok(ValidationRule::Sequences(names));
                }
                if let Some(fraction) = other.strip_prefix("tail:") {
                    return match fraction.trim().parse::<f64>() {
                        Ok(f) if f > 0.0 && f < 1.0 => Ok(ValidationRule::Tail(f)),
                        _ => Err(bad("has a tail fraction that is not a number in (0, 1)".into())),
                    };
                }
                Err(bad(format!("is not a rule; {expected}")))
            }
        }
    }
}

impl TryFrom<String> for ValidationRule {
    type Error = BadValidationRule;
    fn try_from(s: String) -> Result<ValidationRule, BadValidationRule> {
        s.parse()
    }
}

impl From<ValidationRule> for String {
    fn from(rule: ValidationRule) -> String {
        rule.to_string()
    }
}

/// A contiguous run of frames of one sequence: `frames` indexes `Sequence::frames`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SequencePart {
    /// The sequence's name.
    pub name: String,
    /// Which of its frames.
    pub frames: Range<usize>,
}

/// Where the validation frames are.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Validation {
    /// Parts of training sequences that are not trained on.
    HeldOut(Vec<SequencePart>),
    /// The whole test split (rule `"test"`).
    TestSplit,
    /// None (rule `"none"`).
    None,
}

/// The rule applied to one dataset.
#[derive(Debug, Clone, PartialEq)]
pub struct HoldOut {
    /// The rule it came from.
    pub rule: ValidationRule,
    /// The training frames trained on, per training sequence in name order (sequences held out
    /// whole are absent).
    pub train: Vec<SequencePart>,
    /// The validation frames.
    pub validation: Validation,
    /// One line for logs and reports, e.g. `"last 10 % of every training sequence (seq-01
    /// frames 900..1000, …)"`.
    pub description: String,
    /// Set when the rule selects on the test split; callers print it.
    pub warning: Option<String>,
}

/// The sequences model selection is made on, with what they are.
#[derive(Debug, Clone, PartialEq)]
pub struct SelectionFrames {
    /// Held-out parts as sequences of their own (same name, a contiguous subset of the frames),
    /// the test sequences under `"test"`, or the trained-on parts under `"none"`.
    pub sequences: Vec<Sequence>,
    /// One label per sequence for reports: the name, with the frame range when it is a part
    /// (`"seq-01 frames 900..1000"`).
    pub labels: Vec<String>,
    /// Whether these frames were not trained on (false under `"none"`).
    pub held_out: bool,
    /// What they are, for reports: `"held out from training: …"`.
    pub description: String,
}

fn training_sequences(dataset: &Dataset) -> Vec<&Sequence> {
    let mut train: Vec<&Sequence> = dataset.sequences(Split::Train).collect();
    train.sort_by(|a, b| a.name.cmp(&b.name));
    train
}

fn part_label(part: &SequencePart, dataset: &Dataset) -> String {
    let len = dataset
        .sequences(Split::Train)
        .find(|s| s.name == part.name)
        .map_or(0, |s| s.frames.len());
    if part.frames == (0..len) {
        part.name.clone()
    } else {
        format!("{} frames {}..{}", part.name, part.frames.start, part.frames.end)
    }
}

fn describe_parts(parts: &[SequencePart], dataset: &Dataset) -> String {
    let labels: Vec<String> = parts.iter().map(|p| part_label(p, dataset)).collect();
    name_list(&labels)
}

/// Names joined by ", ", the middle elided beyond eight (a scene of 500 walks is named by its
/// first six, its last and the count, so that a log line stays a line).
pub fn name_list<S: AsRef<str>>(names: &[S]) -> String {
    const LISTED: usize = 8;
    let n = names.len();
    let join = |names: &[S]| names.iter().map(AsRef::as_ref).collect::<Vec<_>>().join(", ");
    if n <= LISTED {
        return join(names);
    }
    format!(
        "{}, …, {} ({n} in all)",
        join(&names[..LISTED - 2]),
        names[n - 1].as_ref()
    )
}

/// Frames of a sequence of `n` frames held out by a tail of `fraction`.
fn tail_count(n: usize, fraction: f64) -> usize {
    if n < 2 {
        return 0;
    }
    ((fraction * n as f64).round() as usize).clamp(1, n - 1)
}

impl HoldOut {
    /// Applies `rule` to the training split of `dataset`. Errors (naming the dataset root) when
    /// the rule names a sequence the training split lacks, or leaves nothing to train on or
    /// nothing to validate on.
    pub fn new(dataset: &Dataset, rule: &ValidationRule) -> Result<HoldOut, DataError> {
        let train = training_sequences(dataset);
        let error = |reason: String| DataError::File {
            path: dataset.root.clone(),
            reason: format!("data.validation = \"{rule}\": {reason}"),
        };
        if train.is_empty() {
            return Err(error("the dataset has no training sequences".into()));
        }
        let whole = |s: &Sequence| SequencePart {
            name: s.name.clone(),
            frames: 0..s.frames.len(),
        };
        let (parts, validation, description) = match rule {
            ValidationRule::Auto | ValidationRule::Tail(_) => {
                let fraction = match rule {
                    ValidationRule::Tail(f) => *f,
                    _ => DEFAULT_TAIL_FRACTION,
                };
                if !(fraction > 0.0 && fraction < 1.0) {
                    return Err(error(format!("tail fraction {fraction} is not in (0, 1)")));
                }
                let mut parts = Vec::new();
                let mut held = Vec::new();
                for s in &train {
                    let n = s.frames.len();
                    let cut = n - tail_count(n, fraction);
                    parts.push(SequencePart {
                        name: s.name.clone(),
                        frames: 0..cut,
                    });
                    if cut < n {
                        held.push(SequencePart {
                            name: s.name.clone(),
                            frames: cut..n,
                        });
                    }
                }
                if held.is_empty() {
                    return Err(error(
                        "no training sequence has two frames, so no tail can be held out".into(),
                    ));
                }
                let description = format!(
                    "held-out last {:.0} % of every training sequence ({})",
                    fraction * 100.0,
                    describe_parts(&held, dataset)
                );
                (parts, Validation::HeldOut(held), description)
            }
            ValidationRule::Sequences(names) => {
                if names.is_empty() {
                    return Err(error("the validation rule names no sequence to hold out".into()));
                }
                if let Some(name) = names.iter().find(|n| !train.iter().any(|s| s.name == **n)) {
                    let names: Vec<&str> = train.iter().map(|s| s.name.as_str()).collect();
                    return Err(error(format!(
                        "no training sequence '{name}' (training sequences: {})",
                        names.join(", ")
                    )));
                }
                if names.len() >= train.len() {
                    return Err(error(format!(
                        "holding out {} leaves no training sequence to train on (use \"auto\" to \
                         hold out a tail of each)",
                        names.join(", ")
                    )));
                }
                let (held, parts): (Vec<&&Sequence>, Vec<&&Sequence>) =
                    train.iter().partition(|s| names.contains(&s.name));
                let description = format!(
                    "held-out training sequence{} {}",
                    if names.len() > 1 { "s" } else { "" },
                    names.join(", ")
                );
                (
                    parts.into_iter().map(|s| whole(s)).collect(),
                    Validation::HeldOut(held.into_iter().map(|s| whole(s)).collect()),
                    description,
                )
            }
            ValidationRule::None => (
                train.iter().map(|s| whole(s)).collect(),
                Validation::None,
                "nothing (data.validation = \"none\": the last epoch is kept)".to_string(),
            ),
            ValidationRule::Test => {
                if dataset.frame_count(Split::Test) == 0 {
                    return Err(error("the dataset has no test frames".into()));
                }
                (
                    train.iter().map(|s| whole(s)).collect(),
                    Validation::TestSplit,
                    "test split".to_string(),
                )
            }
        };
        let parts: Vec<SequencePart> = parts;
        if parts.iter().all(|p| p.frames.is_empty()) {
            return Err(error("no training frames are left to train on".into()));
        }
        let warning = (*rule == ValidationRule::Test).then(|| {
            "warning: data.validation = \"test\": checkpoints and the smoothing λ / window / σ \
             are selected on the test split, so the reported test errors are optimistic"
                .to_string()
        });
        Ok(HoldOut {
            rule: rule.clone(),
            train: parts,
            validation,
            description,
            warning,
        })
    }

    /// The frames model selection (checkpoint, smoothing λ, window, σ scale) is made on, as
    /// sequences: the held-out parts, the test split under `"test"`, or — under `"none"`, where
    /// nothing is held out — the training frames.
    pub fn selection(&self, dataset: &Dataset) -> SelectionFrames {
        let cut = |parts: &[SequencePart]| -> (Vec<Sequence>, Vec<String>) {
            parts
                .iter()
                .filter_map(|p| {
                    let s = dataset.sequences(Split::Train).find(|s| s.name == p.name)?;
                    let part = Sequence {
                        name: s.name.clone(),
                        split: s.split,
                        frames: s.frames.get(p.frames.clone())?.to_vec(),
                        lens: s.lens,
                    };
                    (!part.frames.is_empty()).then(|| (part, part_label(p, dataset)))
                })
                .unzip()
        };
        match &self.validation {
            Validation::HeldOut(parts) => {
                let (sequences, labels) = cut(parts);
                SelectionFrames {
                    sequences,
                    labels,
                    held_out: true,
                    description: format!("held out from training: {}", describe_parts(parts, dataset)),
                }
            }
            Validation::TestSplit => {
                let sequences: Vec<Sequence> = dataset.sequences(Split::Test).cloned().collect();
                SelectionFrames {
                    labels: sequences.iter().map(|s| s.name.clone()).collect(),
                    sequences,
                    held_out: true,
                    description: "the test split (data.validation = \"test\")".into(),
                }
            }
            Validation::None => {
                let (sequences, labels) = cut(&self.train);
                SelectionFrames {
                    sequences,
                    labels,
                    held_out: false,
                    description: "the training frames (data.validation = \"none\": nothing held out)".into(),
                }
            }
        }
    }

    /// The trained-on part of training sequence `name`, if any.
    pub fn train_part(&self, name: &str) -> Option<&SequencePart> {
        self.train.iter().find(|p| p.name == name)
    }
}
