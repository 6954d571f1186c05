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
static VERBOSE: AtomicBool = AtomicBool::new(false);

thread_local! {
    /// Bars created on this thread are hidden ([`hide_on_this_thread`]).
    static HIDDEN_HERE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Hide every bar created from now on (`--quiet`).
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

/// Whether bars are hidden by [`set_quiet`].
pub fn is_quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// Print [`detail`] lines from now on (`-v/--verbose`).
pub fn set_verbose(verbose: bool) {
    VERBOSE.store(verbose, Ordering::Relaxed);
}

/// Whether [`detail`] lines are printed.
pub fn is_verbose() -> bool {
    VERBOSE.load(Ordering::Relaxed)
}

/// A line of detail for `-v/--verbose` (what was resolved, from where, and how long a step
/// took), on stderr as `detail: …`; nothing otherwise.
pub fn detail(message: impl std::fmt::Display) {
    if is_verbose() {
        eprintln!("detail: {message}");
    }
}

/// Hide every bar created on the calling thread from now on: work that runs in the background
/// beside a step that draws its own bar (two bars redrawing one terminal line would overwrite
/// each other).
pub fn hide_on_this_thread() {
    HIDDEN_HERE.with(|h| h.set(true));
}

/// Whether bars created now on this thread are hidden by this policy ([`set_quiet`] or
/// [`hide_on_this_thread`]); indicatif also hides them when stderr is not a terminal.
fn hidden_by_policy() -> bool {
    is_quiet() || HIDDEN_HERE.with(|h| h.get())
}

/// A bar over `len` steps labelled `message` (hidden when quiet or stderr is not a terminal).
pub fn bar(len: u64, message: &str) -> ProgressBar {
    let target = if hidden_by_policy() {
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
    fn a_thread_can_hide_its_own_bars_only() {
        let hidden = std::thread::spawn(|| {
            let before = HIDDEN_HERE.with(|h| h.get());
            hide_on_this_thread();
            (before, hidden_by_policy(), bar(3, "x").is_hidden())
        });
        assert_eq!(hidden.join().unwrap(), (false, true, true));
        let other = std::thread::spawn(|| HIDDEN_HERE.with(|h| h.get()));
        assert!(
            !other.join().unwrap(),
            "another thread's bars are not hidden by it"
        );
    }

    #[test]
    fn quiet_hides_new_bars() {
        set_quiet(true);
        assert!(bar(3, "x").is_hidden());
        set_quiet(false);
    }
}
