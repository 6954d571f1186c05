//! Networks and training on burn (being built).
