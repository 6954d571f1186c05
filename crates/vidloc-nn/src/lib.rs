//! Networks and training on burn (being built).
pub mod config;
pub mod heads;
pub mod loss;
pub mod lstm;
pub mod model;
pub mod predict;
pub mod train;
pub mod backbone;
pub mod weights;
pub mod bench;
pub mod device;
