//! Networks and training on burn (being built).
pub mod backbone;
pub mod bench;
pub mod config;
pub mod device;
pub mod heads;
pub mod loss;
pub mod lstm;
pub mod model;
pub mod predict;
pub mod train;
pub mod weights;
