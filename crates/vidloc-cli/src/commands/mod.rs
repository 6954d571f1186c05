//! One module per subcommand.
pub mod bench;
pub mod dataset;
pub mod demo;
pub mod device;
pub mod eval;
pub mod experiment;
pub mod fit;
pub mod forest;
pub mod predict;
pub mod serve;
pub mod synth;
pub mod train;
