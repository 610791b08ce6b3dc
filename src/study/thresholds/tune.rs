//! Tuning one threshold: the objective seen through an evaluator, the
//! plateau of a staircase, and the coarse sweep followed by a bracketing
//! search.

use super::spec::{Tuning, INFEASIBLE_COST};
use crate::study::evaluate::Evaluator;
use crate::study::optimise;
use crate::study::problem::Problem;
use crate::study::spec::Optimiser;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Mutex;

/// Which value of an [`Evaluator`]'s evaluation is tuned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Pick {
    /// The nominal run's decay rate (feasible when it ends `ok`).
    Nominal,
    /// The mean over the ensemble (feasible when the nominal run and every
    /// member end `ok`).
    Robust,
}

/// An [`Evaluator`] over `controller.threshold` seen as the objective
/// [`tune`] maximises: the picked value at a threshold, `None` where
/// the threshold is infeasible.
pub struct Picked<'e, 'a> {
    pub ev: &'e Evaluator<'a>,
    pub pick: Pick,
}

impl Problem for Picked<'_, '_> {
    type Input = f64;
    type Output = Option<f64>;

    fn evaluate(&self, stream: usize, seq: usize, threshold: &f64) -> Option<f64> {
        let v = &self.ev.spec.variables[0];
        let e = self.ev.evaluate(stream, seq, &[v.unit(*threshold)]);
        match self.pick {
            Pick::Nominal => e.status.is_ok().then_some(e.nominal).flatten(),
            Pick::Robust => e.feasible.then_some(e.robust).flatten(),
        }
    }
}

/// One sample of a threshold objective.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// rad
    pub threshold: f64,
    /// `None`: infeasible.
    pub value: Option<f64>,
}

/// The plateau around the optimum of a staircase (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Plateau {
    /// The best sample's threshold, rad (ties to the smallest).
    pub at: f64,
    /// Its value.
    pub value: f64,
    /// The near-optimal level, `value - rel * |value|`.
    pub level: f64,
    /// Outermost samples of the plateau, rad.
    pub lo: f64,
    pub hi: f64,
    /// `hi - lo`, rad: a lower bound of the width.
    pub width: f64,
    /// First samples outside the plateau, when there are any, rad.
    pub outer_lo: Option<f64>,
    pub outer_hi: Option<f64>,
    /// Samples on the plateau.
    pub samples: usize,
}

impl Plateau {
    /// The middle of the plateau, rad: the threshold farthest from its known edges.
    pub fn centre(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }

    /// Whether the plateau reaches the lowest sample (it may go on below).
    pub fn open_below(&self) -> bool {
        self.outer_lo.is_none()
    }

    /// Whether the plateau reaches the highest sample (it may go on above).
    pub fn open_above(&self) -> bool {
        self.outer_hi.is_none()
    }

    /// Whether a threshold lies on the plateau's sampled interval.
    pub fn contains(&self, t: f64) -> bool {
        self.lo <= t && t <= self.hi
    }

    /// Distance from a threshold to the plateau's sampled interval, rad.
    pub fn distance(&self, t: f64) -> f64 {
        (self.lo - t).max(t - self.hi).max(0.0)
    }
}

/// Samples sorted by threshold, one per threshold (the first kept).
fn sorted(points: &[Point]) -> Vec<Point> {
    let mut p: Vec<Point> = points
        .iter()
        .copied()
        .filter(|p| p.threshold.is_finite())
        .collect();
    p.sort_by(|a, b| a.threshold.total_cmp(&b.threshold));
    p.dedup_by(|b, a| a.threshold == b.threshold);
    p
}

/// The best feasible sample: largest value, ties to the smallest threshold.
pub fn best(points: &[Point]) -> Option<Point> {
    sorted(points)
        .into_iter()
        .filter(|p| p.value.is_some_and(f64::is_finite))
        .fold(None, |acc: Option<Point>, p| match acc {
            Some(a) if a.value >= p.value => Some(a),
            _ => Some(p),
        })
}

/// The plateau around the best sample at relative tolerance `rel`; `None`
/// when no sample is feasible.
pub fn plateau(points: &[Point], rel: f64) -> Option<Plateau> {
    let p = sorted(points);
    let b = best(&p)?;
    let value = b.value?;
    let level = value - rel * value.abs();
    let i = p.iter().position(|q| q.threshold == b.threshold)?;
    let on = |q: &Point| q.value.is_some_and(|v| v >= level);
    let mut lo = i;
    while lo > 0 && on(&p[lo - 1]) {
        lo -= 1;
    }
    let mut hi = i;
    while hi + 1 < p.len() && on(&p[hi + 1]) {
        hi += 1;
    }
    Some(Plateau {
        at: b.threshold,
        value,
        level,
        lo: p[lo].threshold,
        hi: p[hi].threshold,
        width: p[hi].threshold - p[lo].threshold,
        outer_lo: (lo > 0).then(|| p[lo - 1].threshold),
        outer_hi: (hi + 1 < p.len()).then(|| p[hi + 1].threshold),
        samples: hi - lo + 1,
    })
}

/// Distance from `t` to the nearest near-optimal sample (any sample at or
/// above the plateau's level, on the optimum's plateau or on another one of
/// the same height), rad; 0 when `t` itself is one.
pub fn distance_to_optimal(points: &[Point], rel: f64, t: f64) -> Option<f64> {
    let pl = plateau(points, rel)?;
    points
        .iter()
        .filter(|p| p.value.is_some_and(|v| v >= pl.level))
        .map(|p| (p.threshold - t).abs())
        .min_by(f64::total_cmp)
}

/// The outcome of one inner tuning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tuned {
    /// The bracket the search ran in, rad.
    pub bracket: (f64, f64),
    /// Every sample: the coarse sweep and the extras first (in that order),
    /// then the bracketing search's, in request order.
    pub samples: Vec<Point>,
    /// The optimum and its plateau over all samples; `None` when none is feasible.
    pub plateau: Option<Plateau>,
    /// Why the bracketing search stopped.
    pub stopped: String,
}

impl Tuned {
    /// The tuned threshold, rad.
    pub fn optimum(&self) -> Option<f64> {
        self.plateau.map(|p| p.at)
    }

    /// The sample at a threshold, if one was evaluated there.
    pub fn value_at(&self, t: f64) -> Option<Option<f64>> {
        self.samples
            .iter()
            .find(|p| p.threshold == t)
            .map(|p| p.value)
    }
}

/// The bracketing search's view of the objective: unit coordinate `u` in
/// `[0, 1]` is threshold `lo + u (hi - lo)`.
struct Bracketed<'o> {
    obj: &'o dyn Problem<Input = f64, Output = Option<f64>>,
    lo: f64,
    hi: f64,
    stream: usize,
    log: Mutex<Vec<(usize, Point)>>,
}

impl Problem for Bracketed<'_> {
    type Input = [f64];
    type Output = f64;

    fn evaluate(&self, _stream: usize, seq: usize, unit: &[f64]) -> f64 {
        let t = self.lo + unit[0].clamp(0.0, 1.0) * (self.hi - self.lo);
        let value = self.obj.evaluate(self.stream, seq, &t);
        self.log.lock().expect("log lock").push((
            seq,
            Point {
                threshold: t,
                value,
            },
        ));
        match value {
            Some(v) if v.is_finite() => -v,
            _ => INFEASIBLE_COST,
        }
    }
}

/// Tune the threshold (see the module docs): the coarse sweep and `extra`
/// thresholds on stream `stream`, the bracketing search on `stream + 1`.
pub fn tune(
    obj: &dyn Problem<Input = f64, Output = Option<f64>>,
    s: &Tuning,
    extra: &[f64],
    seed: u64,
    stream: usize,
) -> Tuned {
    let mut xs = s.grid();
    xs.extend(extra.iter().copied().filter(|t| t.is_finite()));
    let values: Vec<Option<f64>> = xs
        .par_iter()
        .enumerate()
        .map(|(k, t)| obj.evaluate(stream, k, t))
        .collect();
    let mut samples: Vec<Point> = xs
        .iter()
        .zip(values)
        .map(|(&threshold, value)| Point { threshold, value })
        .collect();
    let ordered = sorted(&samples);
    let Some(b) = best(&ordered) else {
        return Tuned {
            bracket: (s.min, s.max),
            plateau: None,
            samples,
            stopped: "no feasible threshold in the coarse sweep".into(),
        };
    };
    let i = ordered
        .iter()
        .position(|p| p.threshold == b.threshold)
        .unwrap_or(0);
    let lo = ordered[i.saturating_sub(1)].threshold;
    let hi = ordered[(i + 1).min(ordered.len() - 1)].threshold;
    let stopped = if s.budget == 0 || hi <= lo {
        "no bracketing search (budget 0)".to_string()
    } else {
        let br = Bracketed {
            obj,
            lo,
            hi,
            stream: stream + 1,
            log: Mutex::new(Vec::new()),
        };
        let op = Optimiser {
            method: s.method,
            tolerance: s.tolerance,
            ..Optimiser::default()
        };
        let stops = optimise::minimise(&br, 1, &op, s.budget, seed);
        let mut log = br.log.into_inner().expect("log lock");
        log.sort_by_key(|(seq, _)| *seq);
        samples.extend(log.into_iter().map(|(_, p)| p));
        stops.join("; ")
    };
    Tuned {
        bracket: (lo, hi),
        plateau: plateau(&samples, s.plateau),
        samples,
        stopped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(v: &[(f64, Option<f64>)]) -> Vec<Point> {
        v.iter()
            .map(|&(threshold, value)| Point { threshold, value })
            .collect()
    }

    /// A staircase: the optimum at 0.3 on a plateau from 0.2 to 0.4 at a 5 %
    /// tolerance, an infeasible sample, and a second plateau of the same
    /// height at 0.7.
    fn staircase() -> Vec<Point> {
        pts(&[
            (0.5, Some(0.5)),
            (0.1, Some(0.6)),
            (0.3, Some(1.0)),
            (0.2, Some(0.97)),
            (0.4, Some(0.96)),
            (0.6, None),
            (0.7, Some(0.99)),
            (0.3, Some(0.0)),
        ])
    }

    #[test]
    fn the_plateau_spans_the_samples_within_the_tolerance_of_the_best() {
        let p = plateau(&staircase(), 0.05).unwrap();
        assert_eq!((p.at, p.value, p.level), (0.3, 1.0, 0.95));
        assert_eq!((p.lo, p.hi, p.samples), (0.2, 0.4, 3));
        assert!((p.width - 0.2).abs() < 1e-15);
        // the neighbours that fall off it bound where the edges can be
        assert_eq!((p.outer_lo, p.outer_hi), (Some(0.1), Some(0.5)));
        assert_eq!(p.distance(0.25), 0.0);
        assert!((p.distance(0.45) - 0.05).abs() < 1e-15);
    }

    #[test]
    fn the_best_sample_breaks_ties_to_the_smaller_threshold_and_skips_the_infeasible() {
        let b = best(&pts(&[(0.4, Some(1.0)), (0.2, Some(1.0)), (0.1, None)])).unwrap();
        assert_eq!(b.threshold, 0.2);
        assert!(best(&pts(&[(0.1, None)])).is_none());
        assert!(plateau(&pts(&[(0.1, None)]), 0.05).is_none());
    }

    #[test]
    fn the_distance_to_optimal_counts_every_plateau_of_the_same_height() {
        let s = staircase();
        assert_eq!(distance_to_optimal(&s, 0.05, 0.3), Some(0.0));
        // 0.65 is nearer the second plateau (0.7) than the optimum's (0.4)
        assert!((distance_to_optimal(&s, 0.05, 0.65).unwrap() - 0.05).abs() < 1e-12);
    }
}
