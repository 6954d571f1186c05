//! The smoothing spline against hand-derived cases and against scipy's make_smoothing_spline.

use vidloc_eval::SmoothingSpline;

#[test]
fn three_points_match_the_hand_derived_reinsch_solution() {
    // x = 0,1,2; y = 0,1,0; λ = 1. Q = [1, −2, 1]ᵀ, R = 2/3, so γ = Qᵀy / (R + λ QᵀQ) = −2 / (2/3 + 6)
    // = −0.3 and g = y − λ Q γ = [0.3, 0.4, 0.3].
    let s = SmoothingSpline::fit(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0], 1.0).unwrap();
    for (g, want) in s.fitted().iter().zip([0.3, 0.4, 0.3]) {
        assert!((g - want).abs() < 1e-12, "{g} vs {want}");
    }
    // Between knots the natural cubic: at x = 0.5, (0.3+0.4)/2 − 0.25/6·(1.5·γ₁) with γ₁ = −0.3.
    let want = 0.35 - 0.25 / 6.0 * (1.5 * -0.3);
    assert!((s.eval(0.5) - want).abs() < 1e-12);
}

#[test]
fn zero_lambda_interpolates_and_a_line_is_left_unchanged() {
    let x = [0.0, 0.3, 0.5, 1.1, 1.2, 2.0];
    let y = [1.0, -1.0, 2.0, 0.5, 0.0, 3.0];
    let s = SmoothingSpline::fit(&x, &y, 0.0).unwrap();
    for (g, v) in s.fitted().iter().zip(y) {
        assert!((g - v).abs() < 1e-12);
    }
    let line: Vec<f64> = x.iter().map(|v| 2.0 * v - 1.0).collect();
    let s = SmoothingSpline::fit(&x, &line, 10.0).unwrap();
    for (t, want) in [(0.0, -1.0), (0.7, 0.4), (2.0, 3.0), (2.5, 4.0), (-1.0, -3.0)] {
        assert!((s.eval(t) - want).abs() < 1e-9, "f({t}) = {} ≠ {want}", s.eval(t));
    }
}

#[test]
fn huge_lambda_tends_to_the_least_squares_line() {
    // Least squares through (0,0),(1,1),(2,0),(3,1): slope 0.2, intercept 0.2.
    let s = SmoothingSpline::fit(&[0.0, 1.0, 2.0, 3.0], &[0.0, 1.0, 0.0, 1.0], 1e9).unwrap();
    for (g, want) in s.fitted().iter().zip([0.2, 0.4, 0.6, 0.8]) {
        assert!((g - want).abs() < 1e-6, "{g} vs {want}");
    }
}

#[test]
fn bad_input_is_refused_with_a_reason() {
    let e = SmoothingSpline::fit(&[0.0, 2.0, 1.0], &[0.0, 1.0, 2.0], 1.0).unwrap_err();
    assert!(e.to_string().contains("strictly increasing"), "{e}");
    assert!(SmoothingSpline::fit(&[0.0, 1.0], &[0.0], 1.0).is_err());
    assert!(SmoothingSpline::fit(&[0.0, 1.0, 2.0], &[0.0, 1.0, f64::NAN], 1.0).is_err());
    assert!(SmoothingSpline::fit(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0], -1.0).is_err());
}

#[derive(serde::Deserialize)]
struct Golden {
    cases: Vec<Case>,
}

#[derive(serde::Deserialize)]
struct Case {
    lam: f64,
    x: Vec<f64>,
    y: Vec<f64>,
    w: Option<Vec<f64>>,
    fitted: Vec<f64>,
    queries: Vec<f64>,
    values: Vec<f64>,
}

#[test]
fn matches_scipy_make_smoothing_spline() {
    let text = include_str!("golden/smoothing_spline.json");
    let golden: Golden = serde_json::from_str(text).unwrap();
    assert_eq!(golden.cases.len(), 7);
    for c in &golden.cases {
        let s = match &c.w {
            Some(w) => SmoothingSpline::fit_weighted(&c.x, &c.y, w, c.lam).unwrap(),
            None => SmoothingSpline::fit(&c.x, &c.y, c.lam).unwrap(),
        };
        for (g, want) in s.fitted().iter().zip(&c.fitted) {
            assert!((g - want).abs() < 1e-7, "λ={}: fitted {g} vs scipy {want}", c.lam);
        }
        for (q, want) in c.queries.iter().zip(&c.values) {
            let v = s.eval(*q);
            assert!(
                (v - want).abs() < 1e-7,
                "λ={}: f({q}) = {v} vs scipy {want}",
                c.lam
            );
        }
    }
}
