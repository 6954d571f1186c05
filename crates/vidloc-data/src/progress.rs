//! The one progress-bar policy of vidloc: every long step draws an [indicatif] bar on stderr,
//! in one style, and no bar is drawn when stderr is not a terminal (indicatif's own rule) or
//! when the user asked for quiet output ([`set_quiet`], the commands' `--quiet`).
//!
//! Library code asks for a bar with [`bar`] and never styles one itself, so that output looks
//! the same everywhere and `--quiet` reaches every crate.

use std::sync::atomic::{AtomicBool, Ordering};

pub use indicatif::ProgressBar;
use indicatif::{ProgressDrawTarget, ProgressStyle};

static QUIET: AtomicBool = AtomicBool::new(false);

/// Hide every bar created from now on (`--quiet`).
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

/// Whether bars are hidden by [`set_quiet`].
pub fn is_quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// A bar over `len` steps labelled `message` (hidden when quiet or stderr is not a terminal).
pub fn bar(len: u64, message: &str) -> ProgressBar {
    let target = if is_quiet() {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    };
    let pb = ProgressBar::with_draw_target(Some(len), target);
    // The template is a constant that indicatif accepts; a rejected one would only lose the style.
    if let Ok(style) =
        ProgressStyle::with_template("{spinner} {msg:<28} [{bar:30}] {pos}/{len} {elapsed} eta {eta}")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(message.to_string());
    pb
}

/// A bar that is never drawn (a caller that reports progress some other way).
pub fn hidden() -> ProgressBar {
    ProgressBar::hidden()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quiet_hides_new_bars() {
        set_quiet(true);
        assert!(bar(3, "x").is_hidden());
        set_quiet(false);
    }
}
