//! One-at-a-time sweeps: each variable across its bounds, the others held
//! at the base design.
//!
//! Each sweep has `points` evenly spaced unit coordinates from 0 to 1 (so
//! log-spaced values for a log-scaled variable), with the base value added
//! (or put in place of a grid point it coincides with). Sweep `i` is stream
//! `i + 1`, its points numbered from the lower bound.
//!
//! The index of a variable for a score is its swing: the largest minus the
//! least value of the score over the sweep, and that swing relative to the
//! base design's score. Failed points (a run that did not end `ok`, an
//! undefined score) are left out of the swing and counted, with the values
//! of the variable where they happened.

use super::{bad, evaluate, Job, Response};
use crate::config::ConfigError;
use crate::study::spec::Variable;
use serde::{Deserialize, Serialize};

/// `[sensitivity.oat]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OatSettings {
    /// Points across each variable's bounds, both bounds included; the base
    /// value is added.
    #[serde(default = "default_points")]
    pub points: usize,
}

fn default_points() -> usize {
    21
}

impl Default for OatSettings {
    fn default() -> Self {
        OatSettings {
            points: default_points(),
        }
    }
}

impl OatSettings {
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.points < 2 {
            return Err(bad(
                "sensitivity.oat.points",
                self.points,
                "must be at least 2 (both bounds)",
            ));
        }
        crate::config::check_cap("sensitivity.oat.points", self.points)
    }
}

/// The sweep grid in unit coordinates with the base `u0` in it, and the
/// index of the base.
pub fn grid(points: usize, u0: f64) -> (Vec<f64>, usize) {
    let mut g: Vec<f64> = (0..points)
        .map(|k| k as f64 / (points - 1) as f64)
        .collect();
    match g.iter().position(|&u| (u - u0).abs() < 1e-12) {
        Some(k) => {
            g[k] = u0;
            (g, k)
        }
        None => {
            let k = g.partition_point(|&u| u < u0);
            g.insert(k, u0);
            (g, k)
        }
    }
}

/// One variable's sweep and the outputs along it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    /// Unit coordinates of the points, ascending.
    pub unit: Vec<f64>,
    /// The variable's physical values there.
    pub values: Vec<f64>,
    /// Index of the base design in the sweep.
    pub base: usize,
    /// Outputs, `[point][output]`.
    pub outputs: Vec<Vec<Option<f64>>>,
}

/// The swing of one score along one variable's sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OatIndex {
    /// The score at the base design.
    pub base: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// The variable's value at the least and the largest score.
    pub at_min: Option<f64>,
    pub at_max: Option<f64>,
    /// `max - min` over the points that did not fail.
    pub swing: Option<f64>,
    /// `swing / |base|`.
    pub relative_swing: Option<f64>,
    pub points: usize,
    pub failed: usize,
    /// The variable's values at the failed points.
    pub failed_at: Vec<f64>,
}

/// Every sweep and its indices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OatResult {
    pub sweeps: Vec<Sweep>,
    /// `[variable][output]`.
    pub indices: Vec<Vec<OatIndex>>,
}

/// The swing of output `o` along a sweep.
pub fn analyse(s: &Sweep, o: usize) -> OatIndex {
    let mut lo: Option<(f64, f64)> = None;
    let mut hi: Option<(f64, f64)> = None;
    let mut failed_at = Vec::new();
    for (x, out) in s.values.iter().zip(&s.outputs) {
        match out[o] {
            Some(y) => {
                if lo.is_none_or(|(v, _)| y < v) {
                    lo = Some((y, *x));
                }
                if hi.is_none_or(|(v, _)| y > v) {
                    hi = Some((y, *x));
                }
            }
            None => failed_at.push(*x),
        }
    }
    let base = s.outputs[s.base][o];
    let swing = lo.zip(hi).map(|((a, _), (b, _))| b - a);
    OatIndex {
        base,
        min: lo.map(|p| p.0),
        max: hi.map(|p| p.0),
        at_min: lo.map(|p| p.1),
        at_max: hi.map(|p| p.1),
        swing,
        relative_swing: swing
            .zip(base)
            .and_then(|(w, b)| (b != 0.0).then(|| w / b.abs())),
        points: s.values.len(),
        failed: failed_at.len(),
        failed_at,
    }
}

/// The stream of the evaluations of variable `i`'s sweep (stream 0 is
/// left to the base design).
pub fn sweep_stream(i: usize) -> usize {
    i + 1
}

/// Sweep every variable of `vars` around `base` (unit coordinates).
pub fn run(r: &dyn Response, vars: &[Variable], base: &[f64], s: &OatSettings) -> OatResult {
    let grids: Vec<(Vec<f64>, usize)> = base.iter().map(|&u0| grid(s.points, u0)).collect();
    let mut jobs = Vec::new();
    for (i, (g, _)) in grids.iter().enumerate() {
        for (k, &u) in g.iter().enumerate() {
            let mut unit = base.to_vec();
            unit[i] = u;
            jobs.push(Job {
                stream: sweep_stream(i),
                seq: k,
                unit,
            });
        }
    }
    let mut outputs = evaluate(r, &jobs).into_iter();
    let sweeps: Vec<Sweep> = grids
        .into_iter()
        .enumerate()
        .map(|(i, (g, b))| Sweep {
            values: g.iter().map(|&u| vars[i].value(u)).collect(),
            outputs: outputs.by_ref().take(g.len()).collect(),
            unit: g,
            base: b,
        })
        .collect();
    let indices = sweeps
        .iter()
        .map(|sw| (0..r.outputs()).map(|o| analyse(sw, o)).collect())
        .collect();
    OatResult { sweeps, indices }
}
