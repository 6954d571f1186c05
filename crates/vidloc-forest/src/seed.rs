//! Deterministic seeds for every random decision of the forest: the workspace's one seeded-RNG
//! helper, [`vidloc_data::seed`].

pub use vidloc_data::seed::{derived_rng, derived_seed};
