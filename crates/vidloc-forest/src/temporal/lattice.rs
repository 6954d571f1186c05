//! The hidden Markov model over a sequence's hypotheses, solved by Viterbi.
//!
//! A trajectory chooses, for each frame, one of its hypotheses or none. Its score is the sum of
//! `observation_weight × inlier share` of the chosen hypotheses, minus the motion prior's cost
//! between consecutive choices (over the frames between them), minus `skip_cost` per frame
//! without a choice. Choices more than `max_gap` frames apart are not linked: the trajectory
//! may start afresh after a long gap (no motion cost, only the skipped frames'). Viterbi keeps,
//! per hypothesis, the best trajectory ending there; everything a frame's entry depends on came
//! before it, so frames are [`Lattice::push`]ed as they arrive and a streaming choice
//! ([`Lattice::decide`]) backtracks from the best trajectory `lag` frames later: with a lag
//! reaching the last frame it is the offline choice ([`Lattice::offline`]). Ties keep the
//! earliest candidate, so the choice is deterministic.
//!
//! A stream of any length runs in bounded memory and time per frame: a streaming choice walks
//! back only over the frames it needs (its lag and the bridged gap before it), and frames no
//! choice will read again are dropped with [`Lattice::forget_before`].

use super::bridge::{TemporalEstimate, estimate};
use super::{Candidate, MotionPrior, TemporalConfig};

/// Where the best trajectory into a hypothesis comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Back {
    /// It starts here (every earlier frame without a choice).
    Start,
    /// From hypothesis `.1` of frame `.0`.
    From(usize, usize),
}

/// A score and the hypothesis `(frame, index)` it belongs to (`None`: the empty trajectory).
type Best = (f64, Option<(usize, usize)>);

/// The Viterbi lattice of one sequence (see the module docs).
#[derive(Debug, Clone)]
pub struct Lattice {
    prior: MotionPrior,
    config: TemporalConfig,
    frames: Vec<Vec<Candidate>>,
    /// `score[t][h]`: the best trajectory over frames `0..=t` choosing hypothesis `h` at `t`.
    score: Vec<Vec<f64>>,
    back: Vec<Vec<Back>>,
    /// Per frame, its best hypothesis and score (`None`: no hypotheses).
    best: Vec<Option<(f64, usize)>>,
    /// The best trajectory restarting after a gap longer than `max_gap` into the next frame.
    restart: Option<(f64, (usize, usize))>,
    /// `end[h]`: the best trajectory over frames `0..=h` (its last choice, if any).
    end: Vec<Best>,
    /// Frames before this one were forgotten: index `i` of the vectors above is frame
    /// `base + i`.
    base: usize,
}

impl Lattice {
    /// An empty lattice.
    pub fn new(prior: MotionPrior, config: TemporalConfig) -> Lattice {
        Lattice {
            prior,
            config,
            frames: Vec::new(),
            score: Vec::new(),
            back: Vec::new(),
            best: Vec::new(),
            restart: None,
            end: Vec::new(),
            base: 0,
        }
    }

    /// Frames pushed so far (forgotten ones included).
    pub fn len(&self) -> usize {
        self.base + self.frames.len()
    }

    /// Whether no frame was pushed.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The first frame still held (0 unless [`Lattice::forget_before`] dropped some).
    pub fn first_held(&self) -> usize {
        self.base
    }

    /// Drops the frames before `frame` that no later push reads (those within `max_gap + 2`
    /// of the newest are kept whatever `frame` says). Frames dropped can no longer be decided
    /// or bridged from: call it with the first frame still to be decided minus
    /// `bridge_frames`. The choices of the frames kept are unchanged.
    pub fn forget_before(&mut self, frame: usize) {
        let keep_from = frame.min(self.len().saturating_sub(self.config.max_gap + 2));
        if keep_from <= self.base {
            return;
        }
        let n = keep_from - self.base;
        self.frames.drain(..n);
        self.score.drain(..n);
        self.back.drain(..n);
        self.best.drain(..n);
        self.end.drain(..n);
        self.base = keep_from;
    }

    /// Add the next frame's candidates.
    pub fn push(&mut self, candidates: Vec<Candidate>) {
        let t = self.len();
        let base = self.base;
        let skip = self.config.skip_cost;
        let gap = self.config.max_gap;
        // Restarting after frame t' costs the skipped frames t'+1..t; once t' is more than
        // `max_gap` frames back it may restart (and no longer link).
        if let Some(r) = &mut self.restart {
            r.0 -= skip;
        }
        if let Some(from) = t.checked_sub(gap + 2)
            && let Some((v, h)) = self.best[from - base]
        {
            let v = v - skip * (gap + 1) as f64;
            if self.restart.is_none_or(|(r, _)| v > r) {
                self.restart = Some((v, (from, h)));
            }
        }
        let mut scores = Vec::with_capacity(candidates.len());
        let mut backs = Vec::with_capacity(candidates.len());
        for c in &candidates {
            let mut best = (-skip * t as f64, Back::Start);
            if let Some((v, (f, h))) = self.restart
                && v > best.0
            {
                best = (v, Back::From(f, h));
            }
            for g in 1..=(gap + 1).min(t) {
                let from = t - g;
                for (h, prev) in self.frames[from - base].iter().enumerate() {
                    let v = self.score[from - base][h]
                        - self.prior.cost(&prev.pose, &c.pose, g)
                        - skip * (g - 1) as f64;
                    if v > best.0 {
                        best = (v, Back::From(from, h));
                    }
                }
            }
            scores.push(self.config.observation_weight * c.score + best.0);
            backs.push(best.1);
        }
        let best = scores
            .iter()
            .enumerate()
            .fold(None, |b: Option<(f64, usize)>, (h, &v)| match b {
                Some((bv, _)) if bv >= v => b,
                _ => Some((v, h)),
            });
        let previous = self.end.last().copied().unwrap_or((0.0, None));
        let mut end = (previous.0 - skip, previous.1);
        if let Some((v, h)) = best
            && v > end.0
        {
            end = (v, Some((t, h)));
        }
        self.frames.push(candidates);
        self.score.push(scores);
        self.back.push(backs);
        self.best.push(best);
        self.end.push(end);
    }

    /// The best trajectory over frames `0..=horizon`, on frames `from..=horizon` (`from` not
    /// before the first held frame): each one's chosen hypothesis, if any (index 0: `from`).
    fn path(&self, from: usize, horizon: usize) -> Vec<Option<usize>> {
        let mut path = vec![None; horizon + 1 - from];
        let mut node = self.end[horizon - self.base].1;
        while let Some((t, h)) = node
            && t >= from
        {
            path[t - from] = Some(h);
            node = match self.back[t - self.base][h] {
                Back::Start => None,
                Back::From(f, g) => Some((f, g)),
            };
        }
        path
    }

    /// Every held frame's estimate (from the first held one on: every frame unless some were
    /// forgotten) from the best trajectory over the whole sequence (Viterbi).
    pub fn offline(&self) -> Vec<TemporalEstimate> {
        let Some(last) = self.len().checked_sub(1) else {
            return Vec::new();
        };
        let path = self.path(self.base, last);
        (0..self.frames.len())
            .map(|t| estimate(&self.frames, &path, t, self.config.bridge_frames))
            .collect()
    }

    /// Frame `t`'s estimate once `lag` more frames are in (fewer at the end of the pushed
    /// frames): from the best trajectory up to frame `t + lag`.
    ///
    /// # Panics
    /// If frame `t` was not pushed, or frames it may be bridged from were forgotten.
    pub fn decide(&self, t: usize, lag: usize) -> TemporalEstimate {
        assert!(t < self.len(), "frame {t} of {} decided", self.len());
        let bridge = self.config.bridge_frames;
        let from = t.saturating_sub(bridge);
        assert!(
            from >= self.base,
            "frame {t} decided after frames before {} were forgotten",
            self.base
        );
        let horizon = t.saturating_add(lag).min(self.len() - 1);
        let path = self.path(from, horizon);
        estimate(&self.frames[from - self.base..], &path, t - from, bridge)
    }
}
