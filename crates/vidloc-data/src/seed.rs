//! The one seeded-RNG helper of vidloc: deterministic seeds for every random decision, derived
//! from the user's seed and the decision's identity by hashing (SplitMix64).
//!
//! Work runs in parallel (trees, frames, rendered sequences), so one shared generator would make
//! results depend on thread scheduling and on the order streams are drawn. Instead every item
//! gets its own `ChaCha8Rng` whose seed is a hash of the run's seed and the item's path.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// SplitMix64 finaliser: a bijective, well-mixed 64-bit hash.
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

    #[test]
    fn splitmix64_reference_values() {
        // The first outputs of the reference SplitMix64 generator seeded with 0 (Vigna's
        // splitmix64.c: state += golden ratio, then this finaliser).
        assert_eq!(splitmix64(0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(splitmix64(0x9E37_79B9_7F4A_7C15), 0x6E78_9E6A_A1B9_65F4);
    }
}
