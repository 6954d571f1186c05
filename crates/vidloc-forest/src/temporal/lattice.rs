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
        }
    }

    /// Frames pushed so far.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether no frame was pushed.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Add the next frame's candidates.
    pub fn push(&mut self, candidates: Vec<Candidate>) {
        let t = self.frames.len();
        let skip = self.config.skip_cost;
        let gap = self.config.max_gap;
        // Restarting after frame t' costs the skipped frames t'+1..t; once t' is more than
        // `max_gap` frames back it may restart (and no longer link).
        if let Some(r) = &mut self.restart {
            r.0 -= skip;
        }
        if let Some(from) = t.checked_sub(gap + 2)
            && let Some((v, h)) = self.best[from]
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
                for (h, prev) in self.frames[from].iter().enumerate() {
                    let v =
                        self.score[from][h] - self.prior.cost(&prev.pose, &c.pose, g) - skip * (g - 1) as f64;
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

    /// The best trajectory over frames `0..=horizon`: each frame's chosen hypothesis, if any.
    fn path(&self, horizon: usize) -> Vec<Option<usize>> {
        let mut path = vec![None; horizon + 1];
        let mut node = self.end[horizon].1;
        while let Some((t, h)) = node {
            path[t] = Some(h);
            node = match self.back[t][h] {
                Back::Start => None,
                Back::From(f, g) => Some((f, g)),
            };
        }
        path
    }

    /// Every frame's estimate from the best trajectory over the whole sequence (Viterbi).
    pub fn offline(&self) -> Vec<TemporalEstimate> {
        let Some(last) = self.len().checked_sub(1) else {
            return Vec::new();
        };
        let path = self.path(last);
        (0..self.len())
            .map(|t| estimate(&self.frames, &path, t, self.config.bridge_frames))
            .collect()
    }

    /// Frame `t`'s estimate once `lag` more frames are in (fewer at the end of the pushed
    /// frames): from the best trajectory up to frame `t + lag`.
    ///
    /// # Panics
    /// If frame `t` was not pushed.
    pub fn decide(&self, t: usize, lag: usize) -> TemporalEstimate {
        assert!(t < self.len(), "frame {t} of {} decided", self.len());
        let horizon = t.saturating_add(lag).min(self.len() - 1);
        estimate(&self.frames, &self.path(horizon), t, self.config.bridge_frames)
    }
}
