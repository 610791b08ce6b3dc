//! What a calibration found: the best set, the slices through it, the
//! criteria each evaluation met, and the report that gathers them.

use super::claims::CONTROL_GAIN;
use super::outer::{OuterEval, OuterRecord};
use super::spec::{CalibrationStudy, Matching};
use crate::study::thresholds::Point;
use serde::{Deserialize, Serialize};

/// The best record: least cost, ties to the earliest request.
pub fn best(records: &[OuterRecord]) -> Option<&OuterRecord> {
    records
        .iter()
        .filter(|r| r.eval.status.is_ok())
        .min_by(|a, b| a.eval.cost.total_cmp(&b.eval.cost))
}

/// One variable's slice through the best set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Slice {
    pub key: String,
    pub evals: Vec<OuterEval>,
}

impl Slice {
    /// The values of the variable where the set reproduces the paper.
    pub fn reproducing(&self, var: usize) -> Vec<f64> {
        self.evals
            .iter()
            .filter(|e| e.reproduces)
            .map(|e| e.values[var])
            .collect()
    }
}

/// How often each criterion is met over a set of outer evaluations: each
/// mechanism's threshold (within the tolerance), then each claim.
pub fn criteria_met(evals: &[&OuterEval], m: &Matching) -> Vec<(String, usize)> {
    let mut out: Vec<(String, usize)> = Vec::new();
    let ok: Vec<&&OuterEval> = evals.iter().filter(|e| e.status.is_ok()).collect();
    if let Some(first) = ok.first() {
        for (i, mf) in first.mechanisms.iter().enumerate() {
            let n = ok
                .iter()
                .filter(|e| {
                    e.mechanisms
                        .get(i)
                        .is_some_and(|x| x.distance <= m.tolerance)
                })
                .count();
            out.push((format!("threshold {} = {} rad", mf.name, mf.paper), n));
        }
        for (j, c) in first.claims.iter().enumerate() {
            let n = ok
                .iter()
                .filter(|e| e.claims.get(j).is_some_and(|x| x.holds))
                .count();
            out.push((format!("claim {}", c.id), n));
        }
        let both = ok
            .iter()
            .filter(|e| e.mechanisms.iter().all(|x| x.distance <= m.tolerance))
            .count();
        out.push(("both thresholds".into(), both));
        let letter = ok
            .iter()
            .filter(|e| {
                e.mechanisms.iter().all(|x| x.distance <= m.tolerance)
                    && e.claims
                        .iter()
                        .filter(|c| !c.id.starts_with(CONTROL_GAIN))
                        .all(|c| c.holds)
            })
            .count();
        out.push((
            "both thresholds and the five claims (no control-gain check)".into(),
            letter,
        ));
        out.push((
            "everything (reproduces the paper)".into(),
            ok.iter().filter(|e| e.reproduces).count(),
        ));
    }
    out
}

/// The whole result of `vamp calibrate`, as `calibration.json` holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationReport {
    pub study: CalibrationStudy,
    /// The outer evaluations of the optimiser, in request order.
    pub evaluations: Vec<OuterEval>,
    /// Why the optimiser stopped.
    pub stopped: Vec<String>,
    /// The best set, with the claims' evidence.
    pub best: Option<OuterEval>,
    /// MODEL.md's values of the variables and their evaluation.
    pub defaults: Option<OuterEval>,
    /// A fine sweep of each mechanism's threshold at the best set.
    pub best_sweeps: Vec<(String, Vec<Point>)>,
    /// One slice per variable through the best set.
    pub slices: Vec<Slice>,
    /// decay_rate_energy of each of the six cases at the best set, 1/s.
    pub best_cases: Vec<(String, Option<f64>)>,
    /// (criterion, evaluations meeting it) over the optimiser's evaluations.
    pub criteria: Vec<(String, usize)>,
    /// Of this invocation, s.
    pub wall_time_s: f64,
    /// Over every invocation on the output folder.
    pub timing: crate::study::thresholds::Timing,
    pub threads: usize,
    pub outer_evaluations: usize,
    pub reused: usize,
    pub simulations: usize,
}

/// What a slice says about one variable.
#[derive(Debug, Clone, PartialEq)]
pub enum SliceVerdict {
    /// Every slice point reproduces the paper: the variable does not matter.
    Free,
    /// Some do: the values between the least and the largest that do.
    Range(f64, f64, usize),
    /// Only the best set's own value (or none of the slice's points).
    Isolated,
}

/// The verdict of variable `i`'s slice.
pub fn slice_verdict(slice: &Slice, i: usize) -> SliceVerdict {
    let ok = slice.reproducing(i);
    if !slice.evals.is_empty() && ok.len() == slice.evals.len() {
        SliceVerdict::Free
    } else if ok.len() >= 2 {
        let lo = ok.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = ok.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        SliceVerdict::Range(lo, hi, ok.len())
    } else {
        SliceVerdict::Isolated
    }
}
