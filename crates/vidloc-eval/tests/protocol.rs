//! The protocol over toy runs on an in-memory scene: the methods each run kind yields, in
//! Table 1's order; λ and the window chosen on the held-out training sequence only (never on
//! the test split); every artefact written; the claims computed from the numbers.

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use vidloc_data::holdout::SelectionFrames;
use vidloc_data::{Dataset, Frame, Layout, Sequence, Split};
use vidloc_eval::bayesian::{McEstimate, aggregate_samples};
use vidloc_eval::pipeline::{McSampler, MixtureModel, PoseRegressor};
use vidloc_eval::plots::PlotStyle;
use vidloc_eval::protocol::names::{BAYESIAN_POSENET, POSENET, SCORE_FOREST, SMOOTHING, VIDLOC};
use vidloc_eval::protocol::{
    EvalOptions, RunKind, TrainedRun, choose_window, claims, evaluate_scene, trajectory_claims, write_all,
};
use vidloc_eval::uncertainty::MixtureComponent;
use vidloc_eval::{EvalError, MethodMetrics, MethodResult, Report, WindowRow, method_result};
use vidloc_geometry::{CamToWorld, Pose, Quat};

fn sequence(name: &str, split: Split, frames: usize) -> Sequence {
    Sequence {
        lens: None,
        name: name.into(),
        split,
        frames: (0..frames)
            .map(|i| Frame {
                color: PathBuf::from(format!("{name}/{i}.png")),
                depth: None,
                pose: CamToWorld(Pose::new(Quat::IDENTITY, [0.1 * i as f64, 0.0, 0.0])),
                index: i,
                timestamp: i as f64 / 10.0,
                sequence: name.into(),
                split,
            })
            .collect(),
    }
}

fn scene() -> Dataset {
    Dataset {
        root: PathBuf::from("toy"),
        name: "toy".into(),
        layout: Layout::SevenScenes,
        sequences: vec![
            sequence("seq-01", Split::Train, 30),
            sequence("seq-02", Split::Train, 30),
            sequence("seq-03", Split::Train, 30),
            sequence("seq-04", Split::Test, 30),
        ],
        depth_intrinsics: None,
        color_intrinsics: None,
        color_distortion: None,
        units: vidloc_data::LengthUnit::Metres,
        metric_scale: None,
    }
}

/// Off by `offset(window)` metres along x (alternating sign per frame, so smoothing helps);
/// remembers which sequences it was asked about.
struct Toy {
    kind: RunKind,
    offset: fn(Option<usize>) -> f64,
    asked: RefCell<Vec<(String, Option<usize>)>>,
}

impl Toy {
    fn new(kind: RunKind, offset: fn(Option<usize>) -> f64) -> Toy {
        Toy {
            kind,
            offset,
            asked: RefCell::new(Vec::new()),
        }
    }
}

fn shifted(p: &CamToWorld, dx: f64) -> CamToWorld {
    let t = p.position();
    CamToWorld(Pose::new(p.orientation(), [t[0] + dx, t[1], t[2]]))
}

impl PoseRegressor for Toy {
    fn predict(&self, seq: &Sequence, window: Option<usize>) -> Result<Vec<CamToWorld>, EvalError> {
        self.asked.borrow_mut().push((seq.name.clone(), window));
        let dx = (self.offset)(window);
        Ok(seq
            .frames
            .iter()
            .map(|f| shifted(&f.pose, if f.index % 2 == 0 { dx } else { -dx }))
            .collect())
    }
}

impl McSampler for Toy {
    fn mc_dropout(&self, seq: &Sequence, n: usize, _: u64) -> Result<Vec<McEstimate>, EvalError> {
        let poses = self.predict(seq, None)?;
        Ok(poses
            .iter()
            .map(|p| aggregate_samples(&vec![*p; n]).unwrap())
            .collect())
    }
}

impl MixtureModel for Toy {
    fn mixtures(&self, _: &Sequence) -> Result<Vec<Vec<MixtureComponent>>, EvalError> {
        Err(EvalError::Invalid("no mixture head".into()))
    }
}

impl TrainedRun for Toy {
    fn dir(&self) -> &Path {
        Path::new("runs/toy")
    }
    fn kind(&self) -> RunKind {
        self.kind
    }
    fn selection(&self, dataset: &Dataset) -> Result<SelectionFrames, EvalError> {
        let held = dataset.sequences[2].clone();
        Ok(SelectionFrames {
            labels: vec![held.name.clone()],
            sequences: vec![held],
            held_out: true,
            description: "held out".into(),
        })
    }
}

fn forest(dataset: &Dataset) -> MethodResult {
    method_result(SCORE_FOREST, dataset, Split::Test, |seq| {
        Ok::<_, EvalError>(seq.frames.iter().map(|f| Some(f.pose)).collect())
    })
    .unwrap()
}

#[test]
fn methods_in_table_order_chosen_off_the_test_split_and_written() {
    let ds = scene();
    let posenet = Toy::new(RunKind::PoseNet, |_| 0.4);
    let vidloc = Toy::new(RunKind::VidLoc, |w| 1.0 / w.unwrap_or(1) as f64);

    let choice = choose_window(&vidloc, &ds, &[2, 10, 5]).unwrap();
    assert_eq!(choice.window, 10);
    assert_eq!(choice.sequences, ["seq-03"]);
    assert!(vidloc.asked.borrow().iter().all(|(s, _)| s == "seq-03"));
    vidloc.asked.borrow_mut().clear();
    // Within 5 % of the best the longest window wins; beyond it, the best.
    let near = Toy::new(RunKind::VidLoc, |w| match w {
        Some(5) => 1.0,
        Some(10) => 1.04,
        _ => 2.0,
    });
    assert_eq!(choose_window(&near, &ds, &[2, 5, 10]).unwrap().window, 10);
    let far = Toy::new(RunKind::VidLoc, |w| match w {
        Some(5) => 1.0,
        Some(10) => 1.06,
        _ => 2.0,
    });
    assert_eq!(choose_window(&far, &ds, &[2, 5, 10]).unwrap().window, 5);

    let options = EvalOptions {
        mc_samples: 3,
        window: Some(choice.window),
        seed: 0,
    };
    let runs = [vidloc, posenet];
    let eval = evaluate_scene(&ds, &runs, vec![forest(&ds)], &options).unwrap();
    let [vidloc, posenet] = &runs;
    let names: Vec<&str> = eval.methods.iter().map(|m| m.method.as_str()).collect();
    assert_eq!(
        names,
        [SCORE_FOREST, POSENET, BAYESIAN_POSENET, SMOOTHING, VIDLOC]
    );
    // VidLoc was evaluated with the chosen window, on the test split only.
    assert_eq!(*vidloc.asked.borrow(), [("seq-04".to_string(), Some(10))]);
    // The smoothing λ was chosen on the held-out training sequence; the test split was only
    // predicted (PoseNet's own column and Bayesian PoseNet).
    let smoothing = eval.smoothing.as_ref().unwrap();
    assert_eq!(smoothing.sequences, ["seq-03"]);
    assert!(smoothing.held_out);
    let asked = posenet.asked.borrow();
    assert!(
        asked
            .iter()
            .all(|(s, w)| w.is_none() && (s == "seq-03" || s == "seq-04"))
    );

    let out = tempfile::tempdir().unwrap();
    let mut report = Report::new("toy");
    let (_, table) = write_all(out.path(), &[eval], &mut report, &PlotStyle::detect()).unwrap();
    assert!(table.contains("| SCoRe Forest | PoseNet |"), "{table}");
    for f in [
        "metrics.json",
        "table.md",
        "toy/errors.csv",
        "toy/smoothing_lambda.json",
        "toy/bayesian_variance.csv",
        "toy/poses/vidloc/seq-04.txt",
    ] {
        assert!(out.path().join(f).is_file(), "{f}");
    }
}

#[test]
fn claims_state_the_numbers() {
    let ds = scene();
    let posenet = Toy::new(RunKind::PoseNet, |_| 0.4);
    let vidloc = Toy::new(RunKind::VidLoc, |_| 0.1);
    let options = EvalOptions {
        mc_samples: 0,
        window: None,
        seed: 0,
    };
    let runs = [posenet, vidloc];
    let eval = evaluate_scene(&ds, &runs, vec![], &options).unwrap();
    let c = claims(&eval, None);
    assert!(
        c[0].contains("0.25× PoseNet's") && c[0].contains("holds"),
        "{c:?}"
    );
}

#[test]
fn outdoor_claims_need_a_fall_at_every_step_and_every_t_below_posenet() {
    let ds = scene();
    let posenet = Toy::new(RunKind::PoseNet, |_| 0.4);
    let options = EvalOptions {
        mc_samples: 0,
        window: None,
        seed: 0,
    };
    let eval = evaluate_scene(&ds, &[posenet], vec![], &options).unwrap();
    let posenet_median = MethodMetrics::of(&eval.methods[0]).median_translation_m.unwrap();
    let rows = |medians: &[f64]| -> Vec<WindowRow> {
        medians
            .iter()
            .zip([10, 20, 50, 100])
            .map(|(&m, length)| WindowRow {
                length,
                metrics: MethodMetrics {
                    median_translation_m: Some(m),
                    ..MethodMetrics::of(&eval.methods[0])
                },
            })
            .collect()
    };
    let below = posenet_median * 0.9;
    let c = trajectory_claims(&eval, &rows(&[below, below * 0.8, below * 0.5, below * 0.4]));
    assert!(c[0].contains("(T=10) →") && c[0].ends_with(" holds."), "{c:?}");
    assert!(c[1].ends_with(" holds."), "{c:?}");
    // Flat from 50 to 100 is not a fall; one T above PoseNet fails the second claim.
    let c = trajectory_claims(
        &eval,
        &rows(&[posenet_median * 1.5, below, below * 0.5, below * 0.5]),
    );
    assert!(c[0].ends_with("does NOT hold."), "{c:?}");
    assert!(c[1].ends_with("does NOT hold."), "{c:?}");
}

#[test]
fn a_failing_run_is_named() {
    let ds = scene();
    let mixture = Toy::new(RunKind::VidLocMixture, |_| 0.1);
    let options = EvalOptions {
        mc_samples: 0,
        window: None,
        seed: 0,
    };
    let runs = [mixture];
    let Err(e) = evaluate_scene(&ds, &runs, vec![], &options) else {
        panic!("a mixture run without mixtures must fail");
    };
    assert_eq!(e.to_string(), "evaluating runs/toy on toy");
    let source = std::error::Error::source(&e).unwrap().to_string();
    assert!(source.contains("no mixture head"), "{source}");
}
