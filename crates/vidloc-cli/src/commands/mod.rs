//! One module per subcommand.
pub mod dataset;
pub mod synth;
pub mod demo;
pub mod eval;
pub mod experiment;
pub mod forest;
pub mod bench;
