//! The method names of the paper's Table 1 and their column order.
//!
//! A trained run that reports its input mode gets it in its columns, as in the paper's Table 1:
//! `VidLoc (RGB)`, `VidLoc (RGB-D)`, `VidLoc (Depth)`, `PoseNet (RGB)`, and the methods derived
//! from a run carry its input too (`Smoothing baseline (RGB)`). Columns sort by their base name
//! in the paper's order, then by input (RGB, RGB-D, Depth).

use vidloc_data::image::InputMode;

use crate::MethodResult;

/// SCoRe Forest column.
pub const SCORE_FOREST: &str = "SCoRe Forest";
/// The SCoRe Forest with the temporal model over its hypotheses (not in the paper).
pub const SCORE_FOREST_TEMPORAL: &str = "SCoRe Forest + temporal";
/// PoseNet column.
pub const POSENET: &str = "PoseNet";
/// Bayesian PoseNet column.
pub const BAYESIAN_POSENET: &str = "Bayesian PoseNet";
/// Smoothing baseline column.
pub const SMOOTHING: &str = "Smoothing baseline";
/// VidLoc column.
pub const VIDLOC: &str = "VidLoc";
/// VidLoc with the mixture-density head.
pub const VIDLOC_MIXTURE: &str = "VidLoc (mixture)";

/// Table 1's columns, in the paper's order; other names come after them.
pub const ORDER: [&str; 7] = [
    SCORE_FOREST,
    SCORE_FOREST_TEMPORAL,
    POSENET,
    BAYESIAN_POSENET,
    SMOOTHING,
    VIDLOC,
    VIDLOC_MIXTURE,
];

/// The input modes in column order, with their labels.
const INPUTS: [(InputMode, &str); 3] = [
    (InputMode::Rgb, "RGB"),
    (InputMode::Rgbd, "RGB-D"),
    (InputMode::Depth, "Depth"),
];

/// The column of method `base` on a run with input `input` (`None`: the base name alone).
pub fn with_input(base: &str, input: Option<InputMode>) -> String {
    match input.and_then(|m| INPUTS.iter().find(|(i, _)| *i == m)) {
        Some((_, label)) => format!("{base} ({label})"),
        None => base.to_string(),
    }
}

/// The base name of a column and the position of its input suffix (0 without one).
pub fn split_input(name: &str) -> (&str, usize) {
    for (k, (_, label)) in INPUTS.iter().enumerate() {
        if let Some(base) = name.strip_suffix(&format!(" ({label})")) {
            return (base, k + 1);
        }
    }
    (name, 0)
}

/// Whether column `name` is method `base` on any input.
pub fn is_method(name: &str, base: &str) -> bool {
    split_input(name).0 == base
}

/// The column position of `name`: its base name's place in [`ORDER`] (others share the last
/// place), then its input.
pub fn rank(name: &str) -> usize {
    let (base, input) = split_input(name);
    let place = ORDER.iter().position(|o| *o == base).unwrap_or(ORDER.len());
    place * (INPUTS.len() + 1) + input
}

/// Sort names into table order (stable: unknown names keep their order).
pub fn sort_columns(names: &mut [String]) {
    names.sort_by_key(|m| rank(m));
}

/// Make method names unique (two runs of one kind): `VidLoc`, `VidLoc #2`, ...
pub fn dedup_names(methods: &mut [MethodResult]) {
    for i in 1..methods.len() {
        let mut k = 1;
        let base = methods[i].method.clone();
        while methods[..i].iter().any(|m| m.method == methods[i].method) {
            k += 1;
            methods[i].method = format!("{base} #{k}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_order_then_others() {
        let mut names: Vec<String> = ["zeta", VIDLOC, POSENET, "alpha", SCORE_FOREST]
            .iter()
            .map(|s| s.to_string())
            .collect();
        sort_columns(&mut names);
        assert_eq!(names, [SCORE_FOREST, POSENET, VIDLOC, "zeta", "alpha"]);
    }

    #[test]
    fn input_modes_name_and_order_the_columns() {
        assert_eq!(with_input(VIDLOC, Some(InputMode::Rgbd)), "VidLoc (RGB-D)");
        assert_eq!(with_input(POSENET, Some(InputMode::Rgb)), "PoseNet (RGB)");
        assert_eq!(with_input(VIDLOC, Some(InputMode::Depth)), "VidLoc (Depth)");
        assert_eq!(with_input(VIDLOC, None), "VidLoc");
        assert_eq!(split_input("VidLoc (mixture) (RGB)"), (VIDLOC_MIXTURE, 1));
        assert!(is_method("VidLoc (Depth)", VIDLOC) && !is_method("VidLoc (mixture)", VIDLOC));
        let mut names: Vec<String> = [
            "VidLoc (Depth)",
            "VidLoc (RGB)",
            "Smoothing baseline (RGB)",
            "VidLoc (RGB-D)",
            "PoseNet (RGB)",
            SCORE_FOREST,
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        sort_columns(&mut names);
        assert_eq!(
            names,
            [
                SCORE_FOREST,
                "PoseNet (RGB)",
                "Smoothing baseline (RGB)",
                "VidLoc (RGB)",
                "VidLoc (RGB-D)",
                "VidLoc (Depth)"
            ]
        );
    }

    #[test]
    fn duplicate_names_are_numbered() {
        let m = |n: &str| MethodResult {
            method: n.into(),
            sequences: vec![],
        };
        let mut v = vec![m(VIDLOC), m(VIDLOC), m(VIDLOC)];
        dedup_names(&mut v);
        let names: Vec<&str> = v.iter().map(|m| m.method.as_str()).collect();
        assert_eq!(names, [VIDLOC, "VidLoc #2", "VidLoc #3"]);
    }
}
