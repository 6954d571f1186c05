//! Calibration numbers of the mixture output against hand-derived values.

use vidloc_eval::uncertainty::{
    CHI2_3_ONE_SIGMA, FrameMixture, MixtureComponent, calibration, fit_sigma_scale, log_density,
    scale_sigmas, write_mixtures_csv,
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

#[test]
fn a_fitted_sigma_scale_puts_the_one_sigma_share_inside_the_ball() {
    // 1000 frames with unit σ whose truth lies i/100 m along x from the mean: squared
    // distances d²_i = (i / 100)², i = 1..1000. The 68.27 % quantile is frame 683 (d² = 6.83²),
    // so s = 6.83 / √3.527; after scaling, frames 1..682 are inside the ball and frame 683 lies on
    // its surface (in or out by rounding).
    let frames: Vec<FrameMixture> = (1..=1000)
        .map(|i| frame(i, [i as f64 / 100.0, 0.0, 0.0], vec![unit([0.0; 3], 1.0)]))
        .collect();
    let s = fit_sigma_scale(&frames).unwrap();
    assert!((s - 6.83 / CHI2_3_ONE_SIGMA.sqrt()).abs() < 1e-12, "{s}");
    let c = calibration(&scale_sigmas(&frames, s)).unwrap();
    let inside = c.ball_within_1sigma_pct;
    assert!(inside == 68.2 || inside == 68.3, "{inside}");
    // Over-confident by a factor 2 (every σ half what it should be): the fit doubles them back.
    let truth_sigma: Vec<FrameMixture> = frames
        .iter()
        .map(|f| FrameMixture {
            components: vec![MixtureComponent {
                sigma: [0.5; 3],
                ..f.components[0]
            }],
            ..f.clone()
        })
        .collect();
    assert!((fit_sigma_scale(&truth_sigma).unwrap() - 2.0 * s).abs() < 1e-12);
    // Means and weights are untouched.
    let scaled = scale_sigmas(&frames, 3.0);
    assert_eq!(scaled[5].components[0].mean, frames[5].components[0].mean);
    assert_eq!(scaled[5].components[0].sigma, [3.0; 3]);
    // Nothing to fit on.
    assert!(fit_sigma_scale(&[]).is_err());
    assert!(fit_sigma_scale(&[frame(0, [0.0; 3], vec![unit([0.0; 3], 1.0)])]).is_err());
}
