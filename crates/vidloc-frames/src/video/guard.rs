//! The last line of defence around the `mp4` crate: a panic inside it becomes a [`DataError`]
//! naming the file, and its message is not printed.
//!
//! Why: the crate has `unwrap`s and unchecked arithmetic on values read from the file. vidloc
//! validates the sample tables itself and reads samples without the crate ([`super::demux`]),
//! so what remains inside the crate is its box parser; should a file still make it panic,
//! `vidloc predict` must answer with one error line and exit 2, not exit 101 with a backtrace
//! hint. The panic hook is process-wide, so it is replaced once, by one that stays silent only
//! on a thread inside [`no_panic`] and otherwise calls the hook it replaced.

use std::cell::Cell;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::Once;

use vidloc_data::DataError;

thread_local! {
    /// Whether this thread is inside [`no_panic`] (its panics are reported as errors).
    static QUIET: Cell<bool> = const { Cell::new(false) };
}

/// What the error of a caught panic says, for the fuzz harness to count such inputs apart.
pub const PANICKED: &str = "panicked: ";

fn install_quiet_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(Cell::get) {
                previous(info);
            }
        }));
    });
}

/// Runs `f` (which calls into the `mp4` crate for `path`); a panic in it is returned as an
/// error naming the file and `what` panicked, with the panic's message ([`PANICKED`] in it).
pub(super) fn no_panic<T>(path: &Path, what: &str, f: impl FnOnce() -> T) -> Result<T, DataError> {
    install_quiet_hook();
    let was_quiet = QUIET.with(|q| q.replace(true));
    let result = catch_unwind(AssertUnwindSafe(f));
    QUIET.with(|q| q.set(was_quiet));
    result.map_err(|payload| {
        let message = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("no message");
        DataError::file(
            path,
            format!(
                "not a readable MP4 file ({what} {PANICKED}{})",
                message.replace('\n', " ")
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_an_error_naming_the_file() {
        let e = no_panic(Path::new("clip.mp4"), "the parser", || -> u32 {
            panic!("index out of bounds")
        })
        .unwrap_err()
        .to_string();
        assert_eq!(
            e,
            "clip.mp4: not a readable MP4 file (the parser panicked: index out of bounds)"
        );
        assert_eq!(no_panic(Path::new("clip.mp4"), "the parser", || 7).unwrap(), 7);
        assert!(!QUIET.with(Cell::get), "the thread is loud again after the call");
    }
}
