//! Ours against PyTorch's, interleaved: per round and workload group, our workloads and then
//! bench.py's for the same group, so that the two sides of a ratio are timed seconds apart; with
//! several rounds, each workload's ratio is the median over the rounds.
//!
//! Why: on this project's VMs the speed drifts by tens of per cent within a minute. Timing all of
//! ours and then all of PyTorch's put minutes between the two sides of a ratio, and three such
//! runs of unchanged code gave one workload's ratio anywhere between 0.44 and 1.26.

use std::path::Path;

use vidloc_nn::Device;

use super::peer::{PeerBenchError, run_peer_bench, speed_ratio};
use vidloc_nn::bench::{BenchResult, BenchSettings, WorkloadGroup, median, run_group};

/// What the comparison reports while it runs, in order.
pub enum Event<'a> {
    /// One of our workloads finished.
    Ours(&'a BenchResult),
    /// bench.py is about to run `group` in round `round` (0-based).
    PeerStarting { group: WorkloadGroup, round: usize },
    /// One of bench.py's workloads, parsed.
    Peer(&'a BenchResult),
}

/// One workload over all rounds: medians of each side's times and of the per-round ratios.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    pub workload: String,
    pub pytorch_med_ms: f64,
    pub pytorch_min_ms: f64,
    pub ours_med_ms: f64,
    pub ours_min_ms: f64,
    /// Median over rounds of PyTorch median ÷ ours median (> 1: ours is faster).
    pub ratio_med: f64,
    /// Median over rounds of PyTorch min ÷ ours min.
    pub ratio_min: f64,
    /// PyTorch median ÷ ours median in each round.
    pub ratios_per_round: Vec<f64>,
}

/// Runs `groups` for `rounds` rounds on `device`, each group's bench.py right after ours when
/// `peer` (interpreter, peer-bench directory) is given; `on_event` sees every result as it comes
/// (an error from it stops the run). Returns one [`Comparison`] per workload that both sides ran,
/// in our order (empty without `peer`).
pub fn compare<E: From<PeerBenchError>>(
    groups: &[WorkloadGroup],
    settings: &BenchSettings,
    rounds: usize,
    device: &Device,
    peer: Option<(&Path, &Path)>,
    on_event: &mut dyn FnMut(Event<'_>) -> Result<(), E>,
) -> Result<Vec<Comparison>, E> {
    let mut ours: Vec<BenchResult> = Vec::new();
    let mut theirs: Vec<BenchResult> = Vec::new();
    let mut ratios: Vec<(String, f64, f64)> = Vec::new();
    for round in 0..rounds {
        for &group in groups {
            let first = ours.len();
            let mut failure = None;
            run_group(group, settings, device, &mut |r| {
                if failure.is_none() {
                    failure = on_event(Event::Ours(r)).err();
                }
                ours.push(r.clone());
            });
            if let Some(e) = failure {
                return Err(e);
            }
            let Some((python, dir)) = peer else {
                continue;
            };
            on_event(Event::PeerStarting { group, round })?;
            let results = run_peer_bench(python, dir, &[group], settings)?;
            for p in &results {
                on_event(Event::Peer(p))?;
            }
            for r in &ours[first..] {
                if let Some((med, min)) = speed_ratio(r, &results) {
                    ratios.push((r.wl.clone(), med, min));
                }
            }
            theirs.extend(results);
        }
    }
    let mut out: Vec<Comparison> = Vec::new();
    for r in &ours {
        if out.iter().any(|c| c.workload == r.wl) {
            continue;
        }
        let of = |results: &[BenchResult], field: fn(&BenchResult) -> f64| {
            median_of(results.iter().filter(|x| x.wl == r.wl).map(field).collect())
        };
        let mine: Vec<&(String, f64, f64)> = ratios.iter().filter(|x| x.0 == r.wl).collect();
        let ratios_per_round: Vec<f64> = mine.iter().map(|x| x.1).collect();
        let (Some(pytorch_med_ms), Some(pytorch_min_ms)) =
            (of(&theirs, |x| x.med_ms), of(&theirs, |x| x.min_ms))
        else {
            continue;
        };
        out.push(Comparison {
            workload: r.wl.clone(),
            pytorch_med_ms,
            pytorch_min_ms,
            ours_med_ms: of(&ours, |x| x.med_ms).unwrap_or(f64::NAN),
            ours_min_ms: of(&ours, |x| x.min_ms).unwrap_or(f64::NAN),
            ratio_med: median_of(ratios_per_round.clone()).unwrap_or(f64::NAN),
            ratio_min: median_of(mine.iter().map(|x| x.2).collect()).unwrap_or(f64::NAN),
            ratios_per_round,
        });
    }
    Ok(out)
}

/// The median of `values`, `None` when there are none.
fn median_of(mut values: Vec<f64>) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    Some(median(&values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_of_odd_even_and_empty_lists() {
        assert_eq!(median_of(vec![3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median_of(vec![4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median_of(Vec::new()), None);
    }

    /// Without a peer nothing is compared, but every one of our results is reported, once per
    /// round.
    #[test]
    fn without_a_peer_our_results_are_reported_each_round() {
        let settings = BenchSettings {
            reps: 1,
            large_train_reps: 1,
        };
        let mut seen = 0;
        let out = compare::<PeerBenchError>(
            &[WorkloadGroup::Lstm],
            &settings,
            2,
            &Device::flex(),
            None,
            &mut |e| {
                if let Event::Ours(_) = e {
                    seen += 1;
                }
                Ok(())
            },
        )
        .expect("no peer, no error");
        assert!(out.is_empty());
        assert_eq!(seen, 16, "8 BiLSTM workloads × 2 rounds");
    }
}
