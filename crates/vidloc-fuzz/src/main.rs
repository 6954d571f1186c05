//! `vidloc-fuzz [TARGET|all] [INPUTS] [SEED] [MAX_SECONDS]`: run the structured random-input
//! harness (see the library) and print, per target, the inputs run, how many were accepted and
//! the panics found. With MAX_SECONDS a target stops early when its time is up (the line then
//! says how many inputs fitted).
//! Exit 1 when any target panicked (the first panicking input is written to
//! `fuzz-crash-<target>.bin`).

use std::process::ExitCode;

use vidloc_fuzz::{Target, run_until};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let which = args.first().map(String::as_str).unwrap_or("all");
    let n: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1_000_000);
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0);
    let max_seconds: Option<u64> = args.get(3).and_then(|s| s.parse().ok());
    let targets: Vec<Target> = Target::ALL
        .into_iter()
        .filter(|t| which == "all" || which == t.name())
        .collect();
    if targets.is_empty() {
        let names: Vec<&str> = Target::ALL.iter().map(|t| t.name()).collect();
        eprintln!(
            "error: unknown target {which:?} (expected all or one of {})",
            names.join(", ")
        );
        return ExitCode::from(2);
    }
    let mut crashed = false;
    for t in targets {
        let start = std::time::Instant::now();
        let deadline = max_seconds.map(|s| start + std::time::Duration::from_secs(s));
        match run_until(t, n, seed, deadline, |s| {
            eprint!("\r{} {} inputs", t.name(), s.inputs)
        }) {
            Ok(s) => {
                eprint!("\r");
                let caught = if t == Target::Mp4Container {
                    format!(", {} caught at the mp4 boundary", s.caught)
                } else {
                    String::new()
                };
                println!(
                    "{}: {} inputs, {} accepted ({} of them mutated), {} panics{caught} ({:.1} s)",
                    t.name(),
                    s.inputs,
                    s.accepted,
                    s.accepted_mutations,
                    s.panics,
                    start.elapsed().as_secs_f64()
                );
                if let Some((input, msg)) = s.first_panic {
                    crashed = true;
                    let file = format!("fuzz-crash-{}.bin", t.name());
                    let _ = std::fs::write(&file, &input);
                    println!("  first panic: {msg} (input in {file})");
                }
            }
            Err(e) => {
                eprintln!("error: {}: {e}", t.name());
                return ExitCode::from(2);
            }
        }
    }
    if crashed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
