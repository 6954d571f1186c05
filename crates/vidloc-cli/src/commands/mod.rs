//! One module per subcommand.
pub mod dataset;
pub mod forest;
pub mod demo;
pub mod eval;
pub mod experiment;
pub mod synth;
pub mod bench;
pub mod train;
