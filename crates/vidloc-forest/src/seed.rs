//! Deterministic seeds for every random decision, derived from the user's seed.
//!
//! Training runs in parallel, so one shared generator would make the result depend on thread
//! scheduling. Instead every tree, frame and node gets its own `ChaCha8Rng` whose seed is a hash
//! of the user's seed and the item's identity.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A seed determined by `seed` and the path `parts` (e.g. `[TREE, t, NODE, id]`).
pub fn derived_seed(seed: u64, parts: &[u64]) -> u64 {
    let mut h = splitmix64(seed);
    for &p in parts {
        h = splitmix64(h ^ p);
    }
    h
}

/// A generator seeded with [`derived_seed`].
pub fn derived_rng(seed: u64, parts: &[u64]) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(derived_seed(seed, parts))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn different_paths_give_different_streams() {
        let a: u64 = derived_rng(1, &[0, 1]).random();
        let b: u64 = derived_rng(1, &[1, 0]).random();
        let c: u64 = derived_rng(2, &[0, 1]).random();
        let a2: u64 = derived_rng(1, &[0, 1]).random();
        assert_eq!(a, a2);
        assert!(a != b && a != c && b != c);
    }
}
