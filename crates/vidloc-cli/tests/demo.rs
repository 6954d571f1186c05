//! `vidloc demo --quick`: the README's main command end to end (render, train, evaluate,
//! report), checked through the files it promises.

mod common;
use common::{s, text, vidloc};

#[test]
fn quick_demo_writes_the_table_the_figures_and_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let result = vidloc(&["demo", "--quick", "--out", s(&out)]);
    let stdout = text(&result.stdout);
    assert!(
        result.status.success(),
        "demo failed: {}\n{stdout}",
        text(&result.stderr)
    );

    let table = std::fs::read_to_string(out.join("table.md")).unwrap();
    for column in [
        "SCoRe Forest",
        "PoseNet (RGB)",
        "Bayesian PoseNet (RGB)",
        "Smoothing baseline (RGB)",
        "VidLoc (RGB)",
        "VidLoc (mixture) (RGB)",
    ] {
        assert!(
            table.lines().next().unwrap().contains(&format!(" {column} |")),
            "{column} missing: {table}"
        );
    }
    assert!(
        table.contains("| room |") && table.contains("| aliased |"),
        "{table}"
    );
    assert!(
        stdout.contains(table.lines().next().unwrap()),
        "the table is printed"
    );

    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    // The mixture-density model is trained on the aliased scene only (the uncertainty experiment).
    for (scene, methods) in [("room", 5), ("aliased", 6)] {
        let m = &metrics["scenes"][scene];
        assert_eq!(m.as_object().unwrap().len(), methods, "{scene}: {m}");
        // Columns carry the runs' input mode, as in the paper's Table 1.
        let frames = m["VidLoc (RGB)"]["frames"].as_u64().unwrap();
        assert!(frames > 0 && m["VidLoc (RGB)"]["frames_without_estimate"] == 0);
        assert!(
            m["PoseNet (RGB)"]["median_translation_m"]
                .as_f64()
                .unwrap()
                .is_finite()
        );
    }

    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for section in [
        "## Results",
        "## The paper's claims",
        "## Window length",
        "## Timings",
    ] {
        assert!(report.contains(section), "{section} missing from report.md");
    }
    // Every figure the report links exists and is a PNG.
    let figures = linked_pngs(&report, &out);
    assert!(figures >= 8, "only {figures} figures in report.md");
    assert!(out.join("aliased/window_length.csv").is_file());
    assert!(out.join("aliased/uncertainty/calibration.json").is_file());
    let scaled: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("aliased/uncertainty/calibration_scaled.json")).unwrap(),
    )
    .unwrap();
    assert!(scaled["sigma_scale"].as_f64().unwrap() > 0.0, "{scaled}");
    assert_eq!(
        scaled["fitted_on"].as_array().unwrap().len(),
        1,
        "the held-out training sequence"
    );
    assert!(out.join("aliased/uncertainty/mixtures.csv").is_file());
    assert!(out.join("room/poses/posenet-rgb").is_dir() && out.join("room/errors.csv").is_file());
}

#[test]
fn quick_demo_runs_the_street_through_the_robotcar_reader() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let result = vidloc(&["demo", "--quick", "--scenes", "street", "--out", s(&out)]);
    let stdout = text(&result.stdout);
    assert!(
        result.status.success(),
        "demo failed: {}\n{stdout}",
        text(&result.stderr)
    );
    // Rendered in the RobotCar layout (split files list traversal directories).
    let data = out.join("data/street");
    let tests: Vec<String> = std::fs::read_to_string(data.join("TestSplit.txt"))
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect();
    assert!(!tests.is_empty());
    for t in &tests {
        assert!(data.join(t).join("stereo.timestamps").is_file(), "{t}");
        assert!(data.join(t).join("gps/ins.csv").is_file(), "{t}");
    }

    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let m = metrics["scenes"]["street"].as_object().unwrap();
    let mut methods: Vec<&str> = m.keys().map(String::as_str).collect();
    methods.sort_unstable();
    // No depth: no SCoRe Forest; no mixture model unless the plan asks for it.
    assert_eq!(
        methods,
        [
            "Bayesian PoseNet (RGB)",
            "PoseNet (RGB)",
            "Smoothing baseline (RGB)",
            "VidLoc (RGB)"
        ]
    );
    let frames = m["VidLoc (RGB)"]["frames"].as_u64().unwrap();
    assert_eq!(frames as usize, tests.len() * 60, "every test frame is evaluated");

    // The outdoor figures: one trajectory plot per test traversal, the distribution at the
    // longest window (50 in the quick plan), and the numbers behind them.
    let fig = out.join("street/trajectories");
    for t in &tests {
        assert!(fig.join(format!("trajectory_{t}.png")).is_file(), "{t}");
        assert!(fig.join(format!("trajectory_{t}.csv")).is_file(), "{t}");
    }
    for f in ["error_cdf_T50.png", "error_histogram_T50.png", "trajectories.csv"] {
        assert!(fig.join(f).is_file(), "{f}");
    }
    let rows = std::fs::read_to_string(fig.join("trajectories.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1 + 3, "T = 10, 20, 50: {rows}");

    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("## Outdoor trajectories (street scene"),
        "{report}"
    );
    let figures = linked_pngs(&report, &out);
    assert!(figures >= tests.len() + 2, "only {figures} figures in report.md");
    // The outdoor claims are checked and printed, with their numbers.
    assert!(stdout.contains("Trajectories (street scene"), "{stdout}");
    assert!(
        stdout.contains("claim (falls at every step as T grows)")
            && stdout.contains("claim (VidLoc below PoseNet at every T)"),
        "{stdout}"
    );
}

/// Every figure `report` (report.md of `out`) links exists and is a PNG; returns how many.
fn linked_pngs(report: &str, out: &std::path::Path) -> usize {
    let mut figures = 0;
    for line in report.lines().filter(|l| l.starts_with("![")) {
        let path = &line[line.find("](").unwrap() + 2..line.len() - 1];
        let bytes = std::fs::read(out.join(path)).unwrap_or_else(|e| panic!("{path}: {e}"));
        assert!(bytes.starts_with(b"\x89PNG"), "{path} is not a PNG");
        figures += 1;
    }
    figures
}
