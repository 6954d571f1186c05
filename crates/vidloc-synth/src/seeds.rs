//! Seeds for every random stream, derived from the run's seed and the stream's coordinates
//! (what, sequence, frame) by hashing, so that no stream depends on the order in which others are
//! drawn (or on which thread renders which frame).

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

/// SplitMix64 finaliser: a bijective, well-mixed 64-bit hash.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of stream `what` at coordinates `(a, b)` of a run seeded with `seed`.
pub(crate) fn derive(seed: u64, what: Stream, a: u64, b: u64) -> u64 {
    mix(mix(mix(mix(seed) ^ what as u64) ^ a) ^ b)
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
