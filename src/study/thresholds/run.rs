//! The driver of `vamp thresholds`: for each mechanism a fine sweep and the
//! nominal and robust tunings, the explaining runs, then the tunings again
//! under each assumed value, and the paper's ordering over all of them.

use super::result::{
    paper_ordering, AssumptionPoint, ExplainRun, MechanismResult, SweepRow, ThresholdReport, Timing,
};
use super::spec::{inner_spec, MechanismEntry, ThresholdStudy, THRESHOLD_KEY};
use super::tune::{plateau, tune, Pick, Picked, Plateau, Point, Tuned};
use crate::sim::simulate;
use crate::study::evaluate::{Evaluator, Record};
use crate::study::progress::Progress;
use crate::study::Journal;
use crate::Model;
use anyhow::{Context, Result};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering as AtomicOrdering};
use std::time::Instant;

/// Evaluations seen, answered without simulating, and simulations run.
#[derive(Default)]
struct Counters {
    evaluations: AtomicUsize,
    reused: AtomicUsize,
    simulations: AtomicUsize,
}

impl Counters {
    fn count(&self, r: &Record) {
        self.evaluations.fetch_add(1, AtomicOrdering::Relaxed);
        if r.reused {
            self.reused.fetch_add(1, AtomicOrdering::Relaxed);
        } else {
            self.simulations
                .fetch_add(r.eval.simulations, AtomicOrdering::Relaxed);
        }
    }

    fn get(&self) -> (usize, usize, usize) {
        (
            self.evaluations.load(AtomicOrdering::Relaxed),
            self.reused.load(AtomicOrdering::Relaxed),
            self.simulations.load(AtomicOrdering::Relaxed),
        )
    }
}

/// The streams of the evaluations of one mechanism (see `Record`): the
/// fine sweep, the nominal tuning and the robust tuning.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stream {
    Sweep,
    Nominal,
    Robust,
}

impl Stream {
    /// The stream number journaled with each evaluation.
    fn number(self) -> usize {
        match self {
            Stream::Sweep => 0,
            Stream::Nominal => 1,
            Stream::Robust => 3,
        }
    }
}

/// The number of evaluations a threshold study of `mechanisms` mechanisms
/// asks for (for a progress bar).
pub fn planned_evaluations(spec: &ThresholdStudy, mechanisms: usize) -> usize {
    let per_tuning = spec.tuning.coarse + 1 + spec.tuning.budget;
    let combos: usize = spec
        .assumptions
        .iter()
        .map(|a| a.values.len())
        .sum::<usize>()
        * mechanisms;
    mechanisms * (spec.sweep.points + 2 * per_tuning) + combos * 2 * per_tuning
}

/// The threshold of an evaluation request in the fine sweep.
fn sweep_rows(ev: &Evaluator<'_>, grid: &[f64], step: f64) -> Vec<SweepRow> {
    let v = &ev.spec.variables[0];
    grid.par_iter()
        .enumerate()
        .map(|(k, &t)| {
            let e = ev.evaluate(Stream::Sweep.number(), k, &[v.unit(t)]);
            SweepRow::from_evaluation(t, &e, step)
        })
        .collect()
}

/// The nominal and robust tunings over one evaluator.
fn tune_both(ev: &Evaluator<'_>, spec: &ThresholdStudy, paper: f64) -> (Tuned, Tuned) {
    let nominal = tune(
        &Picked {
            ev,
            pick: Pick::Nominal,
        },
        &spec.tuning,
        &[paper],
        spec.study.seed,
        Stream::Nominal.number(),
    );
    let robust = tune(
        &Picked {
            ev,
            pick: Pick::Robust,
        },
        &spec.tuning,
        &[paper],
        spec.study.seed,
        Stream::Robust.number(),
    );
    (nominal, robust)
}

/// The nominal and robust plateaus of a mechanism, by name.
type PlateausOf<'a> = dyn Fn(&str) -> (Option<Plateau>, Option<Plateau>) + 'a;

/// Run a threshold study on the current rayon pool: `models` are the
/// mechanisms' models as [`ThresholdStudy::validate`] returns them. The
/// report's `timing` is this invocation alone; a caller that resumes adds
/// the earlier ones.
pub fn run(
    spec: &ThresholdStudy,
    models: &[Model],
    journal: Option<&Journal>,
    progress: &dyn Progress,
) -> Result<ThresholdReport> {
    let start = Instant::now();
    let combos: Vec<(usize, usize, usize)> = spec
        .assumptions
        .iter()
        .enumerate()
        .flat_map(|(a, asm)| {
            let n = models.len();
            (0..asm.values.len()).flat_map(move |v| (0..n).map(move |m| (a, v, m)))
        })
        .collect();
    let counters = Counters::default();
    let inner = inner_spec(
        &spec.study.name,
        spec.study.seed,
        spec.bounds(),
        Some(&spec.robust),
        &spec.evaluation,
    )?;
    let observe = |r: &Record| {
        progress.inc(1);
        counters.count(r);
    };
    let mut mechanisms = Vec::new();
    // job numbers (for shards divided by job): mechanism i is job i, the
    // assumption combination c is job (mechanisms + c)
    for (i, (entry, model)) in spec.mechanisms.iter().zip(models).enumerate() {
        progress.set_message(format!("{}: sweep and tuning", entry.name));
        let ev = Evaluator::new(&inner, model.clone(), journal)
            .with_observer(observe)
            .for_job(i);
        let sweep = sweep_rows(&ev, &spec.sweep_grid(), model.controller.step);
        let (nominal, robust) = tune_both(&ev, spec, entry.paper);
        mechanisms.push(mechanism_result(
            spec, entry, model, sweep, nominal, robust,
        )?);
    }
    progress.set_message("assumption sweeps".into());
    let assumptions: Vec<AssumptionPoint> = combos
        .par_iter()
        .enumerate()
        .map(|(c, &(a, v, m))| -> Result<AssumptionPoint> {
            let asm = &spec.assumptions[a];
            let value = asm.values[v];
            let entry = &spec.mechanisms[m];
            let base = models[m].with_number(&asm.key, value)?;
            let ev = Evaluator::new(&inner, base, journal)
                .with_observer(observe)
                .for_job(models.len() + c);
            let (nominal, robust) = tune_both(&ev, spec, entry.paper);
            Ok(AssumptionPoint {
                key: asm.key.clone(),
                value,
                mechanism: entry.name.clone(),
                nominal: nominal.plateau,
                robust: robust.plateau,
                at_paper: nominal.value_at(entry.paper).flatten(),
            })
        })
        .collect::<Result<_>>()?;
    let wall = start.elapsed().as_secs_f64();
    let entries = |pick: &PlateausOf| {
        spec.mechanisms
            .iter()
            .map(|m| {
                let (a, b) = pick(&m.name);
                (m.name.clone(), m.paper, a, b)
            })
            .collect::<Vec<_>>()
    };
    let ordering = paper_ordering(&entries(&|name| {
        let r = mechanisms.iter().find(|r| r.name == name);
        (
            r.and_then(|r| r.nominal_plateau),
            r.and_then(|r| r.robust_plateau),
        )
    }));
    let mut ordering_by_assumption = Vec::new();
    for asm in &spec.assumptions {
        for &value in &asm.values {
            let o = paper_ordering(&entries(&|name| {
                let p = assumptions
                    .iter()
                    .find(|p| p.key == asm.key && p.value == value && p.mechanism == name);
                (p.and_then(|p| p.nominal), p.and_then(|p| p.robust))
            }));
            ordering_by_assumption.push((asm.key.clone(), value, o));
        }
    }
    let (evaluations, reused, simulations) = counters.get();
    Ok(ThresholdReport {
        assumption_defaults: spec
            .assumptions
            .iter()
            .map(|a| (a.key.clone(), models[0].number(&a.key)))
            .collect(),
        study: spec.clone(),
        mechanisms,
        assumptions,
        ordering,
        ordering_by_assumption,
        duration_s: models[0].simulation.duration,
        timing: Timing::default().add(wall, simulations),
        wall_time_s: wall,
        threads: rayon::current_num_threads(),
        evaluations,
        reused,
        simulations,
    })
}

/// Gather one mechanism's result: plateaus over the sweep and the tuning,
/// and the explaining runs.
fn mechanism_result(
    spec: &ThresholdStudy,
    entry: &MechanismEntry,
    model: &Model,
    sweep: Vec<SweepRow>,
    nominal: Tuned,
    robust: Tuned,
) -> Result<MechanismResult> {
    let rel = spec.tuning.plateau;
    let pts = |pick: fn(&SweepRow) -> Option<f64>, t: &Tuned| {
        let mut p: Vec<Point> = sweep
            .iter()
            .map(|r| Point {
                threshold: r.threshold,
                value: pick(r),
            })
            .collect();
        p.extend(t.samples.iter().copied());
        p
    };
    let nom_pts = pts(
        |r| r.status.is_ok().then_some(r.nominal).flatten(),
        &nominal,
    );
    let rob_pts = pts(|r| r.feasible.then_some(r.robust).flatten(), &robust);
    let nominal_plateau = plateau(&nom_pts, rel);
    let robust_plateau = plateau(&rob_pts, rel);
    let agrees = |t: &Tuned, all: &Option<Plateau>| match (t.plateau, all) {
        (Some(a), Some(b)) => a.value >= b.level,
        _ => false,
    };
    let sweep_agrees = (
        agrees(&nominal, &nominal_plateau),
        agrees(&robust, &robust_plateau),
    );
    let at_paper = (
        nominal.value_at(entry.paper).flatten(),
        robust.value_at(entry.paper).flatten(),
    );
    let mut wanted: Vec<(String, Option<f64>)> = vec![
        ("paper".into(), Some(entry.paper)),
        ("nominal optimum".into(), nominal_plateau.map(|p| p.at)),
        ("robust optimum".into(), robust_plateau.map(|p| p.at)),
        ("top of the range".into(), Some(spec.tuning.max)),
        ("no control".into(), None),
    ];
    wanted.retain(|(l, t)| l == "no control" || t.is_some());
    let explain: Vec<ExplainRun> = wanted
        .par_iter()
        .map(|(label, t)| -> Result<ExplainRun> {
            let set = match t {
                Some(t) => format!("{}={t:?}", THRESHOLD_KEY),
                None => "controller.kind=none".to_string(),
            };
            let m = model.with_overrides(&[set])?;
            let run = simulate(&m).with_context(|| format!("{}: {label}", entry.name))?;
            Ok(ExplainRun::from_summary(label, *t, &run.summary))
        })
        .collect::<Result<_>>()?;
    Ok(MechanismResult {
        name: entry.name.clone(),
        case: entry.case.clone(),
        paper: entry.paper,
        nominal,
        robust,
        sweep,
        nominal_plateau,
        robust_plateau,
        sweep_agrees,
        at_paper,
        explain,
    })
}
