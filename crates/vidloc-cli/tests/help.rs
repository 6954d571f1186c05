//! Every command's help: at most 100 columns, and one vocabulary. The test walks the command
//! tree from `vidloc --help` (so a new subcommand is checked without being listed here), and
//! every flag must be in [`KNOWN_FLAGS`] — a new flag is a decision about the vocabulary, not an
//! accident — with the shared names taking the shared value names.

mod common;
use common::{text, vidloc};

/// Every long flag any command takes, as `--help` prints it.
const KNOWN_FLAGS: &[&str] = &[
    // Shared vocabulary.
    "--data",
    "--run",
    "--model",
    "--out",
    "--output",
    "--quiet",
    "--verbose",
    "--help",
    "--version",
    "--device",
    "--seed",
    "--set",
    "--config",
    "--cache",
    "--input",
    "--split",
    // demo, synth
    "--quick",
    "--plan",
    "--scenes",
    "--scene",
    "--sequences",
    "--frames",
    "--width",
    "--height",
    "--fps",
    "--no-noise",
    "--force",
    // train, eval, experiment
    "--resume",
    "--mc-samples",
    "--window",
    "--poses",
    "--mean-pose",
    "--lengths",
    "--distribution-at",
    // dataset
    "--tum-tolerance",
    "--robotcar-camera",
    "--robotcar-poses",
    "--robotcar-extrinsics",
    "--robotcar-origin",
    "--robotcar-every-nth",
    "--robotcar-min-distance",
    "--mode",
    "--shorter-side",
    "--crop",
    "--format",
    "--clean",
    "--all",
    // forest
    "--trees",
    "--depth",
    "--frames-per-tree",
    "--pixels-per-frame",
    "--refill-pixels-per-frame",
    "--refill-frames",
    "--features-per-node",
    "--split-samples",
    "--min-samples-leaf",
    "--max-offset-m",
    "--features",
    "--modes-per-leaf",
    "--bandwidth-m",
    "--lag",
    "--pixels",
    "--hypotheses",
    "--batch-size",
    "--inlier-threshold-m",
    "--inlier-threshold-px",
    "--min-inliers",
    "--min-inlier-fraction",
    "--temporal",
    "--temporal-hypotheses",
    "--distinct-m",
    "--distinct-deg",
    "--no-tracking",
    "--refine-pixels",
    "--observation-weight",
    "--skip-cost",
    "--max-gap",
    "--bridge-frames",
    // predict, serve
    "--offline",
    "--timestamps",
    "--raw",
    "--max-pixels",
    "--depth-scale",
    "--score",
    "--motion-from",
    "--listen",
    "--token-file",
    "--session-ttl",
    "--max-body",
    "--memory-budget",
    "--decode-threads",
    "--header-timeout",
    "--body-timeout",
    "--idle-timeout",
    "--shutdown-timeout",
    "--queue",
    "--max-sessions",
    // bench
    "--workload",
    "--reps",
    "--python",
    "--peer-bench",
    "--no-peer",
    "--rounds",
];

/// The value name each shared flag must print.
const VALUE_NAMES: &[(&str, &str)] = &[
    ("--data", "<DIR>"),
    ("--run", "<DIR>"),
    ("--model", "<FILE>"),
    ("--out", "<DIR>"),
    ("--output", "<FILE>"),
    ("--cache", "<DIR>"),
    ("--config", "<FILE>"),
];

/// The subcommands listed in a help text's `Commands:` section (`help` left out).
fn subcommands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter(|l| l.starts_with("  ") && !l.starts_with("   "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(str::to_string)
        .collect()
}

/// Every command path (`[]` is the top level) with its `--help` text.
fn all_helps() -> Vec<(Vec<String>, String)> {
    let mut todo = vec![Vec::<String>::new()];
    let mut done = Vec::new();
    while let Some(path) = todo.pop() {
        let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
        args.push("--help");
        let out = vidloc(&args);
        assert!(out.status.success(), "vidloc {args:?}: {}", text(&out.stderr));
        let help = text(&out.stdout);
        for sub in subcommands(&help) {
            let mut p = path.clone();
            p.push(sub);
            todo.push(p);
        }
        done.push((path, help));
    }
    done
}

#[test]
fn every_help_fits_100_columns_and_uses_the_one_vocabulary() {
    let helps = all_helps();
    assert!(helps.len() >= 20, "walked only {} commands", helps.len());
    for (path, help) in &helps {
        let name = format!("vidloc {}", path.join(" "));
        for line in help.lines() {
            assert!(
                line.chars().count() <= 100,
                "{name}: line over 100 columns: {line:?}"
            );
        }
        // Option lines are indented by at most 6 columns (`  -o, --out` or `      --data`);
        // wrapped description lines by more.
        let flag_lines = help
            .lines()
            .filter(|l| l.len() - l.trim_start().len() <= 6)
            .map(str::trim_start)
            .filter(|l| l.starts_with('-'));
        for line in flag_lines {
            let Some(flag) = line.split([' ', ',']).find(|w| w.starts_with("--")) else {
                continue;
            };
            let flag = flag.split('=').next().unwrap_or(flag);
            assert!(
                KNOWN_FLAGS.contains(&flag),
                "{name}: {flag} is not in the vocabulary list"
            );
            if let Some((_, value)) = VALUE_NAMES.iter().find(|(f, _)| *f == flag) {
                assert!(
                    line.contains(&format!("{flag} {value}")),
                    "{name}: {flag} takes {value}: {line}"
                );
            }
            if flag == "--out" {
                assert!(line.starts_with("-o, --out"), "{name}: --out has -o: {line}");
            }
            if flag == "--input" {
                assert_eq!(path, &["predict"], "--input is predict's frames only");
            }
        }
        assert!(
            help.contains("-q, --quiet") && help.contains("-v, --verbose"),
            "{name}: global flags"
        );
    }
}

#[test]
fn global_flags_work_before_and_after_the_subcommand() {
    for args in [
        &["-q", "dataset", "info", "--help"][..],
        &["dataset", "info", "--help", "-q"],
    ] {
        assert!(vidloc(args).status.success(), "{args:?}");
    }
    let out = vidloc(&["-q", "-v", "dataset", "info", "--data", "/no/such/dir"]);
    assert_eq!(out.status.code(), Some(2), "--quiet and --verbose conflict");
    assert!(
        text(&out.stderr).contains("cannot be used with"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn completions_are_printed_for_bash() {
    let out = vidloc(&["completions", "bash"]);
    assert!(out.status.success());
    let script = text(&out.stdout);
    assert!(
        script.contains("_vidloc()") && script.contains("--motion-from"),
        "{}",
        &script[..200]
    );
}

#[test]
fn old_spellings_still_work_with_a_warning() {
    let out = vidloc(&["forest", "train", "--data", "/no/such/dir", "--out", "/tmp/x.bin"]);
    let err = text(&out.stderr);
    assert!(
        err.contains("`vidloc forest train --out` is deprecated") && err.contains("use --output"),
        "{err}"
    );
    assert_eq!(
        out.status.code(),
        Some(2),
        "the run itself fails on the missing data: {err}"
    );
}
