//! The compute device of the commands that run networks: the choice (`cpu`, `gpu`, `auto`), its
//! selection and the one report of it, so every command chooses and reports it the same way.
//! The policy itself lives in `vidloc_nn::device`.

pub use vidloc_nn::Device;
pub use vidloc_nn::device::{DeviceChoice, SelectedDevice};

use crate::AppError;

/// Selects the device for `choice`. Notes (why `auto` fell back to the CPU) go to stderr, and so
/// does the device itself when it was not simply the default `cpu`.
pub fn select(choice: DeviceChoice) -> Result<SelectedDevice, AppError> {
    let selected = vidloc_nn::device::select_device(choice)?;
    for note in &selected.notes {
        eprintln!("note: {note}");
    }
    if choice != DeviceChoice::Cpu {
        eprintln!("device: {}", selected.description);
    } else {
        crate::progress::detail(format_args!("device: {}", selected.description));
    }
    Ok(selected)
}
