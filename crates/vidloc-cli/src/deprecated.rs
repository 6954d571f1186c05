//! Old spellings of flags that still work for one release, each with one warning naming the new
//! spelling. clap accepts them (as aliases of the new flags); this table only says so.

use std::ffi::OsString;

/// (subcommand path, old flag, new flag). A path matches when its words are the first
/// non-flag arguments.
const RENAMED: &[(&[&str], &str, &str)] = &[
    (&["predict"], "--forest", "--model"),
    (&["forest", "train"], "--out", "--output"),
    (&["dataset", "pose-stats"], "--out", "--output"),
    (&["dataset", "pose-stats"], "-o", "--output"),
    (&["dataset", "bench-load"], "--cache-dir", "--cache"),
];

/// The warnings for `args` (the program name first), in the order of [`RENAMED`].
pub fn warnings(args: impl IntoIterator<Item = OsString>) -> Vec<String> {
    let args: Vec<String> = args
        .into_iter()
        .skip(1)
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    let words: Vec<&str> = args
        .iter()
        .map(String::as_str)
        .filter(|a| !a.starts_with('-'))
        .take(2)
        .collect();
    RENAMED
        .iter()
        .filter(|(path, old, _)| {
            words.starts_with(path) && args.iter().any(|a| a == old || a.starts_with(&format!("{old}=")))
        })
        .map(|(path, old, new)| {
            format!(
                "warning: `vidloc {} {old}` is deprecated and will be removed; use {new}",
                path.join(" ")
            )
        })
        .collect()
}

/// Prints [`warnings`] on stderr.
pub fn warn(args: impl IntoIterator<Item = OsString>) {
    for w in warnings(args) {
        eprintln!("{w}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(line: &str) -> Vec<OsString> {
        line.split(' ').map(OsString::from).collect()
    }

    #[test]
    fn old_spellings_warn_once_and_new_ones_do_not() {
        assert_eq!(
            warnings(args("vidloc predict --forest f.bin --input x")),
            ["warning: `vidloc predict --forest` is deprecated and will be removed; use --model"]
        );
        assert!(warnings(args("vidloc predict --model f.bin --input x")).is_empty());
        assert_eq!(
            warnings(args("vidloc forest train --data d --out=m.bin")).len(),
            1
        );
        // `--out` is current for `forest eval` (a directory).
        assert!(warnings(args("vidloc forest eval --model m --data d --out o")).is_empty());
        assert_eq!(
            warnings(args("vidloc -q dataset pose-stats d -o s.json")).len(),
            1
        );
    }
}
