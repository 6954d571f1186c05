//! Which burn [`Device`] vidloc computes on, chosen by the user as `cpu`, `gpu` or `auto`.
//!
//! `cpu` is burn's pure-Rust Flex backend: always compiled, what CI and the tests use. `gpu` and
//! `auto` look for a *physical* GPU through burn's wgpu backend, which only exists in builds with
//! the non-default `gpu` cargo feature (burn's `cuda`/`rocm` backends are never used: they do not
//! build offline). wgpu happily offers software rasterisers (Mesa's llvmpipe on OpenGL, lavapipe
//! on Vulkan, SwiftShader); running a network there is far slower than Flex while looking like
//! "the GPU", so such adapters are never taken: `gpu` is then an error, `auto` falls back to Flex
//! and says why in [`SelectedDevice::notes`].
//!
//! The software-adapter test, [`software_reason`], takes plain values so it is testable in
//! default builds.

use std::fmt;
use std::str::FromStr;

use burn::tensor::Device;
use serde::{Deserialize, Serialize};

/// What the user asked for (`--device`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DeviceChoice {
    /// burn's Flex CPU backend.
    #[default]
    Cpu,
    /// A physical GPU through wgpu; an error when there is none (or no `gpu` feature).
    Gpu,
    /// A physical GPU when there is one, otherwise Flex (with a note saying why).
    Auto,
}

impl DeviceChoice {
    /// Every choice, in the order the command line lists them.
    pub const ALL: [DeviceChoice; 3] = [DeviceChoice::Cpu, DeviceChoice::Gpu, DeviceChoice::Auto];
    /// The command-line words, index-aligned with [`DeviceChoice::ALL`].
    pub const NAMES: [&'static str; 3] = ["cpu", "gpu", "auto"];

    pub fn as_str(self) -> &'static str {
        match self {
            DeviceChoice::Cpu => "cpu",
            DeviceChoice::Gpu => "gpu",
            DeviceChoice::Auto => "auto",
        }
    }
}

impl fmt::Display for DeviceChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for DeviceChoice {
    type Err = DeviceError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        DeviceChoice::ALL
            .into_iter()
            .find(|c| c.as_str().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| DeviceError::UnknownChoice(s.to_string()))
    }
}

/// Why no device could be selected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DeviceError {
    #[error("unknown device '{0}' (expected cpu, gpu or auto)")]
    UnknownChoice(String),
    #[error("vidloc was built without the `gpu` feature; rebuild with `--features vidloc-nn/gpu`")]
    GpuFeatureMissing,
    /// `gpu` was asked for and no wgpu adapter is a physical GPU; the text says what was found.
    #[error("no physical GPU: {0}")]
    NoPhysicalGpu(String),
}

/// The device to build models on, and what it is in words.
#[derive(Clone, Debug)]
pub struct SelectedDevice {
    pub device: Device,
    /// One line, e.g. `wgpu Vulkan: NVIDIA GeForce RTX 4090 (discrete GPU, vendor 0x10de, device
    /// 0x2684)` or `flex (pure-Rust CPU backend)`.
    pub description: String,
    /// The adapter, when the device is a wgpu GPU.
    pub adapter: Option<AdapterFacts>,
    /// Things the user must be told, e.g. why `auto` fell back to Flex. Callers show them.
    pub notes: Vec<String>,
}

impl SelectedDevice {
    fn flex(notes: Vec<String>) -> SelectedDevice {
        SelectedDevice {
            device: Device::flex(),
            description: "flex (pure-Rust CPU backend)".to_string(),
            adapter: None,
            notes,
        }
    }

    /// Whether models run on a GPU (false for Flex).
    pub fn is_gpu(&self) -> bool {
        self.adapter.is_some()
    }
}

/// wgpu's device types, mirrored so the classifier needs no wgpu in default builds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdapterType {
    DiscreteGpu,
    IntegratedGpu,
    VirtualGpu,
    Cpu,
    Other,
}

impl AdapterType {
    fn words(self) -> &'static str {
        match self {
            AdapterType::DiscreteGpu => "discrete GPU",
            AdapterType::IntegratedGpu => "integrated GPU",
            AdapterType::VirtualGpu => "virtual GPU",
            AdapterType::Cpu => "CPU",
            AdapterType::Other => "unknown type",
        }
    }
}

/// Why an adapter is not a physical GPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SoftwareReason {
    /// The driver itself reports the adapter as a CPU device.
    CpuDeviceType,
    /// The name is a known software renderer's (the lower-case marker it contains).
    SoftwareName(&'static str),
    /// Vendor id 0 and device id 0: no PCI identity, so nothing physical to run on.
    NoPhysicalIdentity,
}

impl fmt::Display for SoftwareReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SoftwareReason::CpuDeviceType | SoftwareReason::SoftwareName(_) => {
                f.write_str("is a software rasteriser, not a GPU")
            }
            SoftwareReason::NoPhysicalIdentity => {
                f.write_str("reports no physical identity (vendor 0, device 0), not a GPU")
            }
        }
    }
}

/// Lower-case name fragments of software renderers: Mesa's llvmpipe/softpipe/lavapipe (and its
/// offscreen GL), Google's SwiftShader, Microsoft's WARP ("Basic Render Driver").
const SOFTWARE_NAMES: [&str; 6] = [
    "llvmpipe",
    "lavapipe",
    "softpipe",
    "swiftshader",
    "mesa offscreen",
    "basic render driver",
];

/// `None` when an adapter with these properties is a physical GPU, otherwise why it is not.
pub fn software_reason(
    name: &str,
    device_type: AdapterType,
    vendor: u32,
    device: u32,
) -> Option<SoftwareReason> {
    if device_type == AdapterType::Cpu {
        return Some(SoftwareReason::CpuDeviceType);
    }
    let lower = name.to_lowercase();
    if let Some(marker) = SOFTWARE_NAMES.into_iter().find(|m| lower.contains(m)) {
        return Some(SoftwareReason::SoftwareName(marker));
    }
    if vendor == 0 && device == 0 {
        return Some(SoftwareReason::NoPhysicalIdentity);
    }
    None
}

/// What wgpu says about one adapter.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AdapterFacts {
    pub name: String,
    /// Graphics API, e.g. `Vulkan`, `Gl`.
    pub backend: String,
    pub device_type: AdapterType,
    pub vendor: u32,
    pub device: u32,
    /// Driver name and version as reported ("" when the API has none).
    pub driver: String,
}

impl AdapterFacts {
    pub fn software_reason(&self) -> Option<SoftwareReason> {
        software_reason(&self.name, self.device_type, self.vendor, self.device)
    }

    /// `wgpu Vulkan: NAME (discrete GPU, vendor 0x10de, device 0x2684, driver …)`.
    pub fn describe(&self) -> String {
        let driver = if self.driver.is_empty() {
            String::new()
        } else {
            format!(", driver {}", self.driver)
        };
        format!(
            "wgpu {}: {} ({}, vendor {:#06x}, device {:#06x}{driver})",
            self.backend,
            self.name,
            self.device_type.words(),
            self.vendor,
            self.device
        )
    }

    /// `wgpu adapter 'NAME' is a software rasteriser, not a GPU` (for software adapters).
    pub fn rejection(&self, reason: SoftwareReason) -> String {
        format!("wgpu adapter '{}' {reason}", self.name)
    }
}

/// The device for `choice`: Flex for `cpu`; for `gpu`/`auto` the best physical wgpu adapter
/// (discrete before integrated before virtual, Vulkan before other APIs). Software adapters are
/// never used: `gpu` is then [`DeviceError::NoPhysicalGpu`], `auto` returns Flex with a note.
/// Show [`SelectedDevice::notes`] to the user. The wgpu runtime is brought up once per process;
/// later calls reuse it.
pub fn select_device(choice: DeviceChoice) -> Result<SelectedDevice, DeviceError> {
    match choice {
        DeviceChoice::Cpu => Ok(SelectedDevice::flex(Vec::new())),
        DeviceChoice::Gpu | DeviceChoice::Auto => select_gpu(choice),
    }
}

#[cfg(not(feature = "gpu"))]
fn select_gpu(choice: DeviceChoice) -> Result<SelectedDevice, DeviceError> {
    match choice {
        DeviceChoice::Auto => Ok(SelectedDevice::flex(vec![
            "vidloc was built without the `gpu` feature; using the Flex CPU backend".to_string(),
        ])),
        _ => Err(DeviceError::GpuFeatureMissing),
    }
}

#[cfg(feature = "gpu")]
fn select_gpu(choice: DeviceChoice) -> Result<SelectedDevice, DeviceError> {
    match gpu::physical_gpu() {
        Ok((device, adapter)) => Ok(SelectedDevice {
            device: device.clone(),
            description: adapter.describe(),
            adapter: Some(adapter.clone()),
            notes: Vec::new(),
        }),
        Err(why) if choice == DeviceChoice::Auto => Ok(SelectedDevice::flex(vec![format!(
            "{why}; using the Flex CPU backend"
        )])),
        Err(why) => Err(DeviceError::NoPhysicalGpu(why.to_string())),
    }
}

/// Adapter enumeration and device bring-up through burn's wgpu runtime (feature `gpu`).
#[cfg(feature = "gpu")]
mod gpu {
    use std::sync::OnceLock;

    use burn::tensor::wgpu::{WgpuBackend, wgpu};
    use burn::tensor::{Device, DeviceKind};

    use super::{AdapterFacts, AdapterType};

    /// Why no physical GPU came up: every adapter's rejection or bring-up failure, `; `-joined.
    #[derive(Debug, Clone, PartialEq, thiserror::Error)]
    #[error("{0}")]
    pub(super) struct NoGpu(String);

    /// The graphics APIs to look on, best first (burn's own order: Vulkan, then the platform's).
    const APIS: [wgpu::Backend; 4] = [
        wgpu::Backend::Vulkan,
        wgpu::Backend::Metal,
        wgpu::Backend::Dx12,
        wgpu::Backend::Gl,
    ];

    /// The process's GPU, or why there is none; computed on first use, since burn registers a
    /// wgpu runtime only once per selector.
    pub(super) fn physical_gpu() -> &'static Result<(Device, AdapterFacts), NoGpu> {
        static GPU: OnceLock<Result<(Device, AdapterFacts), NoGpu>> = OnceLock::new();
        GPU.get_or_init(bring_up)
    }

    /// One adapter as enumerated: its API, its facts, and how burn addresses it there.
    struct Candidate {
        api: wgpu::Backend,
        facts: AdapterFacts,
        kind: DeviceKind,
    }

    fn bring_up() -> Result<(Device, AdapterFacts), NoGpu> {
        let all = enumerate();
        if all.is_empty() {
            return Err(NoGpu(
                "wgpu found no adapter (no Vulkan or OpenGL driver could be loaded)".to_string(),
            ));
        }
        let mut rejected: Vec<String> = Vec::new();
        let mut physical: Vec<&Candidate> = Vec::new();
        for c in &all {
            match c.facts.software_reason() {
                Some(reason) => {
                    let line = c.facts.rejection(reason);
                    if !rejected.contains(&line) {
                        rejected.push(line);
                    }
                }
                None => physical.push(c),
            }
        }
        physical.sort_by_key(|c| type_rank(c.facts.device_type));
        let mut failures = rejected;
        for c in physical {
            match init(c) {
                Ok(ok) => return Ok(ok),
                Err(NoGpu(e)) => failures.push(e),
            }
        }
        Err(NoGpu(failures.join("; ")))
    }

    /// Discrete first; a stable sort keeps the API order within a type.
    fn type_rank(t: AdapterType) -> u8 {
        match t {
            AdapterType::DiscreteGpu => 0,
            AdapterType::IntegratedGpu => 1,
            AdapterType::VirtualGpu => 2,
            AdapterType::Other => 3,
            AdapterType::Cpu => 4,
        }
    }

    /// Brings `c` up as burn's wgpu runtime and checks the adapter it actually came up on.
    fn init(c: &Candidate) -> Result<(Device, AdapterFacts), NoGpu> {
        let api = burn_api(c.api)
            .ok_or_else(|| NoGpu(format!("{}: unsupported graphics API", c.facts.describe())))?;
        let (device, setup) = Device::wgpu_options()
            .device_kind(c.kind.clone())
            .graphics_api(api)
            .init_with_setup()
            .map_err(|e| NoGpu(format!("{}: {e}", c.facts.describe())))?;
        let actual = facts(&setup.adapter.get_info());
        if let Some(reason) = actual.software_reason() {
            return Err(NoGpu(actual.rejection(reason)));
        }
        Ok((device, actual))
    }

    fn burn_api(api: wgpu::Backend) -> Option<WgpuBackend> {
        match api {
            wgpu::Backend::Vulkan => Some(WgpuBackend::Vulkan),
            wgpu::Backend::Metal => Some(WgpuBackend::Metal),
            wgpu::Backend::Dx12 => Some(WgpuBackend::Dx12),
            wgpu::Backend::Gl => Some(WgpuBackend::Gl),
            _ => None,
        }
    }

    /// Every adapter on every compiled-in API, each API through its own instance (as burn
    /// probes them), with the per-type index burn's `DeviceKind` uses on that API.
    fn enumerate() -> Vec<Candidate> {
        let mut out = Vec::new();
        for api in APIS {
            if !wgpu::Instance::enabled_backend_features().contains(api.into()) {
                continue;
            }
            let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
                backends: api.into(),
                ..wgpu::InstanceDescriptor::new_without_display_handle()
            });
            let adapters = block_on(instance.enumerate_adapters(api.into()));
            let mut seen = [0usize; 3];
            for adapter in adapters {
                let facts = facts(&adapter.get_info());
                let mut next = |slot: usize| {
                    seen[slot] += 1;
                    seen[slot] - 1
                };
                let kind = match facts.device_type {
                    AdapterType::DiscreteGpu => DeviceKind::DiscreteGpu(next(0)),
                    AdapterType::IntegratedGpu => DeviceKind::IntegratedGpu(next(1)),
                    AdapterType::VirtualGpu => DeviceKind::VirtualGpu(next(2)),
                    AdapterType::Cpu => DeviceKind::Cpu,
                    // burn has no selector for "other"; the API's default adapter is checked
                    // after bring-up like every other.
                    AdapterType::Other => DeviceKind::DefaultDevice,
                };
                out.push(Candidate { api, facts, kind });
            }
        }
        out
    }

    fn facts(info: &wgpu::AdapterInfo) -> AdapterFacts {
        let device_type = match info.device_type {
            wgpu::DeviceType::DiscreteGpu => AdapterType::DiscreteGpu,
            wgpu::DeviceType::IntegratedGpu => AdapterType::IntegratedGpu,
            wgpu::DeviceType::VirtualGpu => AdapterType::VirtualGpu,
            wgpu::DeviceType::Cpu => AdapterType::Cpu,
            wgpu::DeviceType::Other => AdapterType::Other,
        };
        let driver = [info.driver.as_str(), info.driver_info.as_str()]
            .into_iter()
            .filter(|s| !s.is_empty())
            .collect::<Vec<_>>()
            .join(" ");
        AdapterFacts {
            name: info.name.clone(),
            backend: format!("{:?}", info.backend),
            device_type,
            vendor: info.vendor,
            device: info.device,
            driver,
        }
    }

    /// Native wgpu answers adapter queries synchronously; this just drives the future.
    fn block_on<F: std::future::Future>(future: F) -> F::Output {
        let mut future = std::pin::pin!(future);
        let mut cx = std::task::Context::from_waker(std::task::Waker::noop());
        loop {
            if let std::task::Poll::Ready(value) = future.as_mut().poll(&mut cx) {
                return value;
            }
            std::thread::yield_now();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_is_flex_without_notes() {
        let selected = select_device(DeviceChoice::Cpu).unwrap();
        assert_eq!(selected.device, Device::flex());
        assert!(!selected.is_gpu());
        assert!(selected.notes.is_empty());
        assert!(
            selected.description.starts_with("flex"),
            "{}",
            selected.description
        );
    }

    #[cfg(not(feature = "gpu"))]
    #[test]
    fn gpu_without_the_feature_is_a_clear_error_and_auto_falls_back_saying_why() {
        let err = select_device(DeviceChoice::Gpu).unwrap_err();
        assert_eq!(err, DeviceError::GpuFeatureMissing);
        assert_eq!(
            err.to_string(),
            "vidloc was built without the `gpu` feature; rebuild with `--features vidloc-nn/gpu`"
        );
        let auto = select_device(DeviceChoice::Auto).unwrap();
        assert_eq!(auto.device, Device::flex());
        assert_eq!(auto.notes.len(), 1);
        assert!(
            auto.notes[0].contains("without the `gpu` feature"),
            "{:?}",
            auto.notes
        );
    }

    /// Whatever this machine has: `auto` never hands back a software adapter, and a fallback to
    /// Flex always says why; `gpu` is a physical adapter or the error listing what was refused.
    #[cfg(feature = "gpu")]
    #[test]
    fn with_the_feature_no_software_adapter_is_ever_selected() {
        let auto = select_device(DeviceChoice::Auto).unwrap();
        match &auto.adapter {
            Some(adapter) => assert_eq!(adapter.software_reason(), None, "{}", auto.description),
            None => {
                assert_eq!(auto.device, Device::flex());
                assert_eq!(auto.notes.len(), 1, "{:?}", auto.notes);
                assert!(
                    auto.notes[0].ends_with("; using the Flex CPU backend"),
                    "{:?}",
                    auto.notes
                );
            }
        }
        match select_device(DeviceChoice::Gpu) {
            Ok(gpu) => assert!(gpu.adapter.is_some_and(|a| a.software_reason().is_none())),
            Err(e) => assert!(matches!(e, DeviceError::NoPhysicalGpu(_)), "{e}"),
        }
    }

    #[test]
    fn choices_round_trip_through_text_and_serde() {
        for (choice, name) in DeviceChoice::ALL.into_iter().zip(DeviceChoice::NAMES) {
            assert_eq!(choice.to_string(), name);
            assert_eq!(name.parse::<DeviceChoice>().unwrap(), choice);
            assert_eq!(serde_json::to_string(&choice).unwrap(), format!("\"{name}\""));
        }
        assert_eq!("GPU".parse::<DeviceChoice>().unwrap(), DeviceChoice::Gpu);
        let err = "cuda".parse::<DeviceChoice>().unwrap_err();
        assert_eq!(
            err.to_string(),
            "unknown device 'cuda' (expected cpu, gpu or auto)"
        );
    }

    #[test]
    fn software_adapters_are_rejected() {
        // What wgpu reports for Mesa's llvmpipe through OpenGL (type inferred from the name) and
        // for lavapipe through Vulkan (Mesa's Khronos vendor id 0x10005, type CPU).
        let llvmpipe_gl = software_reason("llvmpipe (LLVM 15.0.7, 256 bits)", AdapterType::Cpu, 0x10005, 0);
        assert_eq!(llvmpipe_gl, Some(SoftwareReason::CpuDeviceType));
        let named_only = software_reason("llvmpipe (LLVM 15.0.7, 256 bits)", AdapterType::Other, 0x10005, 0);
        assert_eq!(named_only, Some(SoftwareReason::SoftwareName("llvmpipe")));
        let swiftshader = software_reason("SwiftShader Device (Subzero)", AdapterType::Other, 0x1ae0, 0xc0de);
        assert_eq!(swiftshader, Some(SoftwareReason::SoftwareName("swiftshader")));
        let warp = software_reason(
            "Microsoft Basic Render Driver",
            AdapterType::IntegratedGpu,
            0x1414,
            0x8c,
        );
        assert_eq!(warp, Some(SoftwareReason::SoftwareName("basic render driver")));
        let anonymous = software_reason("Some Adapter", AdapterType::Other, 0, 0);
        assert_eq!(anonymous, Some(SoftwareReason::NoPhysicalIdentity));
    }

    #[test]
    fn physical_gpus_are_accepted() {
        assert_eq!(
            software_reason(
                "NVIDIA GeForce RTX 4090",
                AdapterType::DiscreteGpu,
                0x10de,
                0x2684
            ),
            None
        );
        // OpenGL reports no device id and an inferred type; the vendor id identifies the GPU.
        assert_eq!(
            software_reason("NVIDIA GeForce RTX 4090/PCIe/SSE2", AdapterType::Other, 0x10de, 0),
            None
        );
        assert_eq!(
            software_reason(
                "Intel(R) Iris(R) Xe Graphics",
                AdapterType::IntegratedGpu,
                0x8086,
                0x9a49
            ),
            None
        );
    }

    #[test]
    fn the_rejection_and_description_say_what_the_adapter_is() {
        let facts = AdapterFacts {
            name: "llvmpipe (LLVM 15.0.7, 256 bits)".to_string(),
            backend: "Gl".to_string(),
            device_type: AdapterType::Cpu,
            vendor: 0x10005,
            device: 0,
            driver: String::new(),
        };
        let reason = facts.software_reason().unwrap();
        assert_eq!(
            facts.rejection(reason),
            "wgpu adapter 'llvmpipe (LLVM 15.0.7, 256 bits)' is a software rasteriser, not a GPU"
        );
        let gpu = AdapterFacts {
            name: "NVIDIA GeForce RTX 4090".to_string(),
            backend: "Vulkan".to_string(),
            device_type: AdapterType::DiscreteGpu,
            vendor: 0x10de,
            device: 0x2684,
            driver: "NVIDIA 550.54.14".to_string(),
        };
        assert_eq!(
            gpu.describe(),
            "wgpu Vulkan: NVIDIA GeForce RTX 4090 (discrete GPU, vendor 0x10de, device 0x2684, driver NVIDIA 550.54.14)"
        );
    }
}
