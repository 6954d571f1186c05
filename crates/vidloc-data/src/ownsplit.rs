//! Sequences and splits of the own-data layouts ([`crate::colmap`], [`crate::transforms`]),
//! whose files carry single images with poses but no notion of a recording or a split.
//!
//! **Sequences.** An image's sequence is the directory part of its name (`walk2/0001.jpg` →
//! `walk2`); an image without a directory belongs to the sequence named by its file stem with
//! the last run of digits removed and trailing `_`, `-`, `.` trimmed (`kitchen_0001.png` →
//! `kitchen`, `0001.png` → `seq`). Within a sequence frames are ordered by name, comparing runs
//! of digits as numbers (`frame2` before `frame10`).
//!
//! **Splits**, from an optional `split.txt` in the dataset root, one directive per line, `#`
//! comments:
//!
//! ```text
//! chunk 60          cut every sequence into consecutive chunks of 60 frames, named
//!                   <sequence>-c000, -c001, … (a last chunk shorter than 60 is kept)
//! test_every 4      every 4th sequence in name order (the 4th, 8th, …) is a test sequence
//! test NAME         sequence NAME is a test sequence   (repeatable)
//! train NAME        sequence NAME is a training sequence (repeatable)
//! scale 0.37        metres per model unit: every camera position is multiplied by 0.37
//! ```
//!
//! `train`/`test` lines win over `test_every`; without any of them every sequence is in the
//! training split. Without `split.txt` every sequence is in the training split (so a model can
//! be trained, but there is nothing to evaluate on: `vidloc dataset info` shows the split).
//!
//! **Units.** A reconstruction has no metric scale of its own (COLMAP's and a NeRF's units are
//! whatever the solver chose), so its positions are [`crate::LengthUnit::Unscaled`] unless
//! `split.txt` says `scale F` (F > 0, finite, e.g. a measured distance divided by the same
//! distance in the model): positions are multiplied by F when read, and the dataset is in metres.

use std::cmp::Ordering;
use std::collections::BTreeMap;
use std::path::Path;

use crate::lens::Distortion;
use crate::scan::Scan;
use crate::text::{content_lines, read_to_string};
use crate::{DataError, Frame, Sequence, Split};

/// The split file of an own-data root.
pub const SPLIT_FILE: &str = "split.txt";

/// The sequence of an image named `name` (relative path, `/`-separated).
pub fn sequence_of(name: &str) -> String {
    let name = name.replace('\\', "/");
    if let Some((dir, _)) = name.rsplit_once('/') {
        return dir.to_string();
    }
    let stem = name.rsplit_once('.').map_or(name.as_str(), |(s, _)| s);
    let end = stem.trim_end_matches(|c: char| c.is_ascii_digit());
    let prefix = end.trim_end_matches(['_', '-', '.']);
    if prefix.is_empty() {
        "seq".to_string()
    } else {
        prefix.to_string()
    }
}

/// Orders names comparing runs of ASCII digits by value.
pub fn natural_cmp(a: &str, b: &str) -> Ordering {
    let (mut a, mut b) = (a.as_bytes(), b.as_bytes());
    loop {
        match (a.first(), b.first()) {
            (None, None) => return Ordering::Equal,
            (None, _) => return Ordering::Less,
            (_, None) => return Ordering::Greater,
            (Some(x), Some(y)) if x.is_ascii_digit() && y.is_ascii_digit() => {
                let da = a.iter().take_while(|c| c.is_ascii_digit()).count();
                let db = b.iter().take_while(|c| c.is_ascii_digit()).count();
                let (na, nb) = (&a[..da], &b[..db]);
                let strip = |s: &[u8]| {
                    let z = s.iter().take_while(|c| **c == b'0').count();
                    s[z..].to_vec()
                };
                let (sa, sb) = (strip(na), strip(nb));
                let ord = sa
                    .len()
                    .cmp(&sb.len())
                    .then_with(|| sa.cmp(&sb))
                    .then(da.cmp(&db));
                if ord != Ordering::Equal {
                    return ord;
                }
                a = &a[da..];
                b = &b[db..];
            }
            (Some(x), Some(y)) => {
                if x != y {
                    return x.cmp(y);
                }
                a = &a[1..];
                b = &b[1..];
            }
        }
    }
}

/// One posed image before it is placed in a sequence.
pub(crate) struct Posed {
    /// Name as the model file gives it (relative to the image folder), for ordering.
    pub name: String,
    pub frame: Frame,
}

/// What an own-data layout reads beyond the common [`Scan`]: the colour camera's lens and the
/// metric scale of `split.txt`.
#[derive(Debug)]
pub(crate) struct OwnScan {
    pub scan: Scan,
    /// `None`: pinhole.
    pub color_distortion: Option<Distortion>,
    /// `split.txt`'s `scale F`, already applied to the positions.
    pub metric_scale: Option<f64>,
}

#[derive(Default)]
struct SplitRules {
    chunk: Option<usize>,
    test_every: Option<usize>,
    explicit: BTreeMap<String, (Split, usize)>,
    scale: Option<(f64, usize)>,
}

fn read_rules(root: &Path, problems: &mut Vec<DataError>) -> SplitRules {
    let path = root.join(SPLIT_FILE);
    let mut rules = SplitRules::default();
    if !path.is_file() {
        return rules;
    }
    let text = match read_to_string(&path) {
        Ok(t) => t,
        Err(e) => {
            problems.push(e);
            return rules;
        }
    };
    for (line, content) in content_lines(&text, true) {
        let mut fields = content.split_whitespace();
        let (key, value, rest) = (fields.next(), fields.next(), fields.next());
        let bad = |reason: String| DataError::line(&path, line, reason);
        let number = |v: Option<&str>| -> Result<usize, DataError> {
            v.and_then(|v| v.parse::<usize>().ok())
                .filter(|n| *n >= 1)
                .ok_or_else(|| bad(format!("'{content}': expected a whole number of at least 1")))
        };
        if rest.is_some() {
            problems.push(bad(format!("'{content}': expected two fields (directive value)")));
            continue;
        }
        let result = match key {
            Some("chunk") => number(value).map(|n| rules.chunk = Some(n)),
            Some("test_every") => number(value).map(|n| rules.test_every = Some(n)),
            Some("scale") => match value.and_then(|v| v.parse::<f64>().ok()) {
                Some(f) if f.is_finite() && f > 0.0 => match rules.scale {
                    Some((_, first)) => {
                        Err(bad(format!("a second 'scale' line (the first is line {first})")))
                    }
                    None => {
                        rules.scale = Some((f, line));
                        Ok(())
                    }
                },
                _ => Err(bad(format!(
                    "'{content}': expected a positive finite number (metres per model unit)"
                ))),
            },
            Some(k @ ("train" | "test")) => match value {
                None => Err(bad(format!("'{k}' needs a sequence name"))),
                Some(name) => {
                    let split = if k == "train" { Split::Train } else { Split::Test };
                    if rules.explicit.insert(name.to_string(), (split, line)).is_some() {
                        Err(bad(format!("sequence '{name}' is listed twice")))
                    } else {
                        Ok(())
                    }
                }
            },
            _ => Err(bad(format!(
                "unknown directive '{content}' (expected chunk N, test_every N, train NAME, test NAME or scale F)"
            ))),
        };
        if let Err(e) = result {
            problems.push(e);
        }
    }
    rules
}

/// Groups `images` into sequences and splits them as the module documentation says; training
/// sequences first, then test, each in name order. Frame indices are positions in the
/// (unchunked) sequence; timestamps `index / 30` s (the files carry no clock). With a `scale F`
/// line every position is multiplied by F; the factor is returned beside the sequences.
pub(crate) fn sequences(
    root: &Path,
    images: Vec<Posed>,
    problems: &mut Vec<DataError>,
) -> (Vec<Sequence>, Option<f64>) {
    let rules = read_rules(root, problems);
    let scale = rules.scale.map(|(f, _)| f);
    let mut groups: BTreeMap<String, Vec<Posed>> = BTreeMap::new();
    for mut p in images {
        if let Some(f) = scale {
            let t = &mut p.frame.pose.0.translation;
            *t = [t[0] * f, t[1] * f, t[2] * f];
        }
        groups.entry(sequence_of(&p.name)).or_default().push(p);
    }
    let mut runs: Vec<(String, Vec<Frame>)> = Vec::new();
    for (name, mut posed) in groups {
        posed.sort_by(|a, b| natural_cmp(&a.name, &b.name));
        let frames: Vec<Frame> = posed
            .into_iter()
            .enumerate()
            .map(|(i, p)| Frame {
                index: i,
                timestamp: i as f64 / 30.0,
                ..p.frame
            })
            .collect();
        match rules.chunk {
            None => runs.push((name, frames)),
            Some(n) => {
                for (c, chunk) in frames.chunks(n).enumerate() {
                    runs.push((format!("{name}-c{c:03}"), chunk.to_vec()));
                }
            }
        }
    }
    runs.sort_by(|a, b| natural_cmp(&a.0, &b.0));
    for (name, (_, line)) in &rules.explicit {
        if !runs.iter().any(|(n, _)| n == name) {
            problems.push(DataError::line(
                &root.join(SPLIT_FILE),
                *line,
                format!("no sequence '{name}' (sequences are named after image folders or name prefixes)"),
            ));
        }
    }
    let mut out: Vec<Sequence> = runs
        .into_iter()
        .enumerate()
        .map(|(k, (name, mut frames))| {
            let split = match (rules.explicit.get(&name), rules.test_every) {
                (Some((split, _)), _) => *split,
                (None, Some(n)) if (k + 1) % n == 0 => Split::Test,
                _ => Split::Train,
            };
            for f in &mut frames {
                f.sequence = name.clone();
                f.split = split;
            }
            Sequence::new(name, split, frames)
        })
        .collect();
    out.sort_by(|a, b| a.split.cmp(&b.split).then_with(|| natural_cmp(&a.name, &b.name)));
    (out, scale)
}
