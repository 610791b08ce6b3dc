//! The driver of `vamp calibrate`: the outer optimiser over the assumed
//! parameters, then the MODEL.md defaults, the slices through the best set
//! and the decay rate against the threshold there.

use super::calibrator::Calibrator;
use super::outer::{OuterEval, OuterRecord};
use super::result::{best, criteria_met, CalibrationReport, Slice};
use super::spec::CalibrationStudy;
use crate::study::optimise;
use crate::study::progress::Progress;
use crate::study::thresholds::{linspace, Timing};
use crate::study::Journal;
use crate::Model;
use anyhow::Result;
use rayon::prelude::*;
use std::time::Instant;

/// Streams of the calibration's evaluations besides the optimiser's (which
/// use the streams below [`DEFAULTS_STREAM`]): the MODEL.md defaults, the
/// slice along variable `i` (`SLICE_STREAM + i`) and the sweep of
/// mechanism `i` at the best set (`BEST_SWEEP_STREAM + i`).
pub const DEFAULTS_STREAM: usize = 999;
pub const SLICE_STREAM: usize = 1000;
pub const BEST_SWEEP_STREAM: usize = 2000;

/// The number of outer evaluations a calibration asks for (for a progress
/// bar).
pub fn planned_evaluations(spec: &CalibrationStudy) -> usize {
    spec.study.budget + 1 + spec.variables.len() * spec.region.points
}

/// Run a calibration on the current rayon pool: `controls` are the
/// mechanisms' control models as [`CalibrationStudy::validate`] returns
/// them, `journal` keeps the inner evaluations and `outer` the whole outer
/// points. The report's `timing` is this invocation alone.
pub fn run(
    spec: &CalibrationStudy,
    controls: Vec<Model>,
    journal: Option<&Journal>,
    outer: Option<&Journal<OuterEval>>,
    progress: &dyn Progress,
) -> Result<CalibrationReport> {
    let start = Instant::now();
    let d = spec.variables.len();
    let best_cost = std::sync::Mutex::new(f64::INFINITY);
    let defaults_values: Option<Vec<f64>> = spec
        .variables
        .iter()
        .map(|v| controls[0].number(&v.key))
        .collect();
    let calibrator =
        Calibrator::new(spec, controls, journal, outer)?.with_observer(|r: &OuterRecord| {
            progress.inc(1);
            let mut b = best_cost.lock().expect("best lock");
            if r.eval.cost < *b {
                *b = r.eval.cost;
                progress.set_message(format!("best mismatch {:.4}", r.eval.cost));
            }
        });
    let units = |values: &[f64]| -> Vec<f64> {
        spec.variables
            .iter()
            .zip(values)
            .map(|(v, x)| v.unit(*x))
            .collect()
    };
    let stopped = optimise::minimise(
        &calibrator,
        d,
        &spec.optimiser,
        spec.study.budget,
        spec.study.seed,
    );
    let records = calibrator.records();
    let mut best = best(&records).map(|r| r.eval.clone());
    let defaults = defaults_values
        .as_ref()
        .map(|v| calibrator.evaluate(DEFAULTS_STREAM, 0, &units(v)));
    let mut slices = Vec::new();
    let mut best_sweeps = Vec::new();
    let mut best_cases = Vec::new();
    if let Some(b) = &mut best {
        let bu = units(&b.values);
        let p = spec.region.points;
        let pairs: Vec<(usize, usize)> = (0..d).flat_map(|i| (0..p).map(move |k| (i, k))).collect();
        let evals: Vec<OuterEval> = pairs
            .par_iter()
            .map(|&(i, k)| {
                let mut u = bu.clone();
                u[i] = k as f64 / (p.max(2) - 1) as f64;
                calibrator.evaluate(SLICE_STREAM + i, k, &u)
            })
            .collect();
        // `region.points = 0`: no slices at all, not slices of no points
        if p > 0 {
            for (i, v) in spec.variables.iter().enumerate() {
                slices.push(Slice {
                    key: v.key.clone(),
                    evals: evals[i * p..(i + 1) * p].to_vec(),
                });
            }
        }
        if let Ok(claims) = calibrator.claims(&b.values) {
            b.claims = claims;
        }
        if let Ok(outcomes) = calibrator.outcomes(&b.values) {
            best_cases = outcomes
                .iter()
                .map(|o| (o.name.clone(), o.scores.decay_rate_energy))
                .collect();
        }
        if spec.region.sweep >= 2 {
            let grid = linspace(spec.tuning.min, spec.tuning.max, spec.region.sweep);
            for (i, m) in spec.mechanisms.iter().enumerate() {
                let mut g = grid.clone();
                g.push(m.paper);
                let pts = calibrator
                    .sweep(&b.values, i, &g, BEST_SWEEP_STREAM + i)
                    .map_err(anyhow::Error::msg)?;
                best_sweeps.push((m.name.clone(), pts));
            }
        }
    }
    let all = calibrator.records();
    let optimiser: Vec<OuterEval> = all
        .iter()
        .filter(|r| r.stream < DEFAULTS_STREAM)
        .map(|r| r.eval.clone())
        .collect();
    let refs: Vec<&OuterEval> = optimiser.iter().collect();
    let criteria = criteria_met(&refs, &spec.matching);
    let crate::study::memo::Tally {
        reused,
        simulations,
    } = crate::study::memo::Tally::of(&all);
    Ok(CalibrationReport {
        study: spec.clone(),
        evaluations: optimiser,
        stopped,
        best,
        defaults,
        best_sweeps,
        slices,
        best_cases,
        criteria,
        wall_time_s: start.elapsed().as_secs_f64(),
        timing: Timing::default(),
        threads: rayon::current_num_threads(),
        outer_evaluations: all.len(),
        reused,
        simulations,
    })
}
