//! Seeds for every random stream, derived from the run's seed and the stream's coordinates
//! (what, sequence, frame) by hashing, so that no stream depends on the order in which others are
//! drawn (or on which thread renders which frame).
//!
//! `derive(seed, what, a, b)` is `vidloc_data::seed::derived_seed(seed, &[what, a, b])`, the same
//! hash chain this module computed itself before, so rendered scenes are unchanged.

/// What a derived seed is for.
#[derive(Debug, Clone, Copy)]
#[repr(u64)]
pub(crate) enum Stream {
    /// Trajectory and appearance of a sequence.
    Sequence = 1,
    /// Sensor noise of a frame.
    Noise = 2,
    /// Order of the sequences' start rooms.
    Starts = 3,
}

/// The seed of stream `what` at coordinates `(a, b)` of a run seeded with `seed`
/// ([`vidloc_data::seed`], the workspace's one seed hash).
pub(crate) fn derive(seed: u64, what: Stream, a: u64, b: u64) -> u64 {
    vidloc_data::seed::derived_seed(seed, &[what as u64, a, b])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coordinates_give_distinct_seeds() {
        let mut seen = std::collections::HashSet::new();
        for what in [Stream::Sequence, Stream::Noise, Stream::Starts] {
            for a in 0..20 {
                for b in 0..50 {
                    assert!(seen.insert(derive(7, what, a, b)));
                }
            }
        }
        assert_ne!(derive(7, Stream::Noise, 1, 2), derive(8, Stream::Noise, 1, 2));
    }
}
