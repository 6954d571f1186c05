//! `--device cpu|gpu|auto`, shared by the commands that run networks (train, bench, eval, demo),
//! so they choose and report the compute device the same way (`vidloc_app::device`).

use clap::Args;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use vidloc_app::device::{DeviceChoice, SelectedDevice};

#[derive(Args, Clone, Debug)]
pub struct DeviceArgs {
    /// Compute device: `cpu` (burn's Flex backend), `gpu` or `auto` (GPU if present, else cpu).
    ///
    /// `cpu`: burn's pure-Rust Flex backend (the default). `gpu`: a physical GPU through wgpu
    /// (Vulkan/OpenGL); an error when there is none or vidloc was built without `--features gpu`.
    /// `auto`: a physical GPU when there is one, otherwise `cpu`, with a note saying why.
    /// Software adapters (llvmpipe, lavapipe, SwiftShader) never count as a GPU.
    #[arg(
        long = "device",
        default_value_t = DeviceChoice::Cpu,
        value_parser = PossibleValuesParser::new(DeviceChoice::NAMES)
            .map(|name| name.parse::<DeviceChoice>().expect("clap checked the name")),
    )]
    pub choice: DeviceChoice,
}

impl DeviceArgs {
    /// Selects the device. Notes (why `auto` fell back to the CPU) go to stderr, and so does the
    /// device itself when it was not simply the default `cpu`.
    pub fn select(&self) -> anyhow::Result<SelectedDevice> {
        Ok(vidloc_app::device::select(self.choice)?)
    }
}
