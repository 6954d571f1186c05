//! Calibration numbers of the mixture output against hand-derived values.

use vidloc_eval::uncertainty::{
    FrameMixture, MixtureComponent, calibration, log_density, write_mixtures_csv,
};

fn frame(index: usize, truth: [f64; 3], components: Vec<MixtureComponent>) -> FrameMixture {
    FrameMixture {
        sequence: "s".into(),
        index,
        timestamp: index as f64 / 30.0,
        truth,
        components,
    }
}

fn unit(mean: [f64; 3], weight: f64) -> MixtureComponent {
    MixtureComponent {
        weight,
        mean,
        sigma: [1.0; 3],
    }
}

#[test]
fn nll_of_a_standard_normal_at_its_mean() {
    let want = 1.5 * (2.0 * std::f64::consts::PI).ln();
    assert!((-log_density(&[unit([0.0; 3], 1.0)], [0.0; 3]) - want).abs() < 1e-12);
    // Two equal components far apart: the density at one mean halves.
    let two = [unit([0.0; 3], 0.5), unit([100.0, 0.0, 0.0], 0.5)];
    assert!((-log_density(&two, [0.0; 3]) - (want + 2f64.ln())).abs() < 1e-9);
}

#[test]
fn coverage_counts_frames_inside_one_and_two_sigma_of_the_top_component() {
    // x offsets 0.5, 1.5, 2.5 σ from the top component; the light component is ignored.
    let frames: Vec<FrameMixture> = [0.5, 1.5, 2.5]
        .iter()
        .enumerate()
        .map(|(i, dx)| {
            frame(
                i,
                [*dx, 0.0, 0.0],
                vec![unit([0.0; 3], 0.9), unit([*dx, 0.0, 0.0], 0.1)],
            )
        })
        .collect();
    let c = calibration(&frames).unwrap();
    assert_eq!(c.frames, 3);
    assert!((c.axis_within_1sigma_pct[0] - 100.0 / 3.0).abs() < 1e-9);
    assert!((c.axis_within_2sigma_pct[0] - 200.0 / 3.0).abs() < 1e-9);
    assert_eq!(c.axis_within_1sigma_pct[1], 100.0);
    // d² = 0.25, 2.25, 6.25 against 3.527 and 8.025.
    assert!((c.ball_within_1sigma_pct - 200.0 / 3.0).abs() < 1e-9);
    assert_eq!(c.ball_within_2sigma_pct, 100.0);
    assert_eq!(c.median_top_sigma_m, [1.0; 3]);
}

#[test]
fn invalid_sigma_is_refused_and_parameters_are_saved_one_row_per_component() {
    let bad = frame(
        0,
        [0.0; 3],
        vec![MixtureComponent {
            weight: 1.0,
            mean: [0.0; 3],
            sigma: [0.0, 1.0, 1.0],
        }],
    );
    assert!(
        calibration(&[bad])
            .unwrap_err()
            .to_string()
            .contains("non-positive")
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mixture.csv");
    write_mixtures_csv(
        &path,
        &[frame(
            3,
            [1.0, 2.0, 3.0],
            vec![unit([0.0; 3], 0.25), unit([1.0; 3], 0.75)],
        )],
    )
    .unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().count(), 3);
    assert!(
        text.lines()
            .nth(2)
            .unwrap()
            .starts_with("s,3,0.100000,1,0.750000,1.000000")
    );
}
