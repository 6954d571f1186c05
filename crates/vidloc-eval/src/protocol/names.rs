//! The method names of the paper's Table 1 and their column order.

use crate::MethodResult;

/// SCoRe Forest column.
pub const SCORE_FOREST: &str = "SCoRe Forest";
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
pub const ORDER: [&str; 6] = [
    SCORE_FOREST,
    POSENET,
    BAYESIAN_POSENET,
    SMOOTHING,
    VIDLOC,
    VIDLOC_MIXTURE,
];

/// The column position of `name` (names outside [`ORDER`] share the last place).
pub fn rank(name: &str) -> usize {
    ORDER.iter().position(|o| *o == name).unwrap_or(ORDER.len())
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
