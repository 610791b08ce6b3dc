//! A multi-objective study: the designs as NSGA-II sees them (the relaxed
//! encoding of the mixed space, objectives negated where maximised), and
//! the driver that returns the front, its hypervolume and knee.

use super::baselines::Baseline;
use super::evaluate::{Evaluation, Evaluator, Record};
use super::mixed::{relaxed_point, relaxed_unit};
use super::pareto::{self, Member, Nsga2};
use super::problem::Problem;
use super::progress::Progress;
use super::space::Point;
use super::spec::{Sense, StudySpec};
use super::Journal;
use crate::config::Model;
use std::time::Instant;

/// The study's designs as NSGA-II sees them: the relaxed encoding of the
/// mixed space, objectives negated where maximised.
pub struct FrontCost<'a> {
    pub ev: &'a Evaluator<'a>,
    pub senses: Vec<Sense>,
    /// Seeds: unit coordinates that stand for an exact design (a baseline,
    /// whose coordinates decode to it only up to rounding).
    pub pinned: Vec<(Vec<f64>, Point)>,
}

impl Problem for FrontCost<'_> {
    type Input = [f64];
    type Output = (Vec<f64>, f64);

    fn evaluate(&self, stream: usize, seq: usize, unit: &[f64]) -> (Vec<f64>, f64) {
        let e = match self.pinned.iter().find(|(u, _)| u.as_slice() == unit) {
            Some((_, p)) => self.ev.evaluate_point(stream, seq, p),
            None => self
                .ev
                .evaluate_point(stream, seq, &relaxed_point(&self.ev.space, unit)),
        };
        minimised(&e, &self.senses)
    }
}

/// The first population's seeds: every feasible baseline that lies in the
/// box and that the relaxed encoding holds, once each, so that the front
/// matches or dominates each of them however the random part of the search
/// goes (a simple alternative is never left beating the answer).
pub fn seeds(ev: &Evaluator<'_>, baselines: &[Baseline]) -> Vec<(Vec<f64>, Point)> {
    let mut out: Vec<(Vec<f64>, Point)> = Vec::new();
    for b in baselines {
        if !(b.in_box && b.extra.is_empty() && b.evaluation.feasible) {
            continue;
        }
        let Some(seed) = relaxed_unit(&ev.space, &ev.base, &b.point) else {
            continue;
        };
        if !out.iter().any(|(u, _)| *u == seed.0) {
            out.push(seed);
        }
    }
    out
}

/// The objectives of an evaluation in minimised form, and its violation.
pub fn minimised(e: &Evaluation, senses: &[Sense]) -> (Vec<f64>, f64) {
    let obj: Vec<f64> = e
        .objectives
        .iter()
        .zip(senses)
        .map(|(v, s)| v.map_or(f64::INFINITY, |x| s.flip(x)))
        .collect();
    let violation = if e.feasible { 0.0 } else { e.cost.max(1e-9) };
    (obj, violation)
}

/// What a multi-objective study found: the front over every feasible
/// evaluation, its hypervolume and knee, beside the baselines.
pub struct FrontReport<'a> {
    pub ev: Evaluator<'a>,
    pub records: Vec<Record>,
    /// Every evaluation as NSGA-II saw it, in request order.
    pub all: Vec<Member>,
    /// Indices into `all` of the non-dominated designs, by the first objective.
    pub front: Vec<usize>,
    /// The front's objectives in minimised form.
    pub points: Vec<Vec<f64>>,
    /// The hypervolume's reference point in minimised form.
    pub reference: Vec<f64>,
    pub hypervolume: f64,
    /// Index into `all` of the knee design.
    pub knee: Option<usize>,
    pub baselines: Vec<Baseline>,
    /// How many of the first population's members were baselines.
    pub seeded: usize,
    pub settings: Nsga2,
    pub wall_s: f64,
    pub threads: usize,
}

impl FrontReport<'_> {
    /// The evaluation behind a member of the front.
    pub fn record_of(&self, i: usize) -> Option<&Record> {
        let seq = self.all[i].seq;
        self.records.iter().find(|r| r.stream == 0 && r.seq == seq)
    }

    /// A point in minimised form back in each score's own sense.
    pub fn unminimised(&self, v: &[f64]) -> Vec<f64> {
        let senses = self.ev.spec.objective.senses.as_deref().unwrap_or_default();
        v.iter().zip(senses).map(|(v, s)| s.flip(*v)).collect()
    }
}

/// Run a multi-objective study by NSGA-II to its budget, then its baselines.
pub fn run<'a>(
    spec: &'a StudySpec,
    base: &Model,
    journal: Option<&'a Journal>,
    progress: &'a dyn Progress,
) -> FrontReport<'a> {
    let scores = spec.objective.scores.clone().unwrap_or_default();
    let senses = spec.objective.senses.clone().unwrap_or_default();
    let start = Instant::now();
    let ev = Evaluator::new(spec, base.clone(), journal).with_observer(move |_: &Record| {
        progress.inc(1);
    });
    // the baselines first: the feasible ones in the box seed the search
    let bev = Evaluator::new(spec, base.clone(), journal);
    let baselines = super::baselines::evaluate(&bev);
    let cost = FrontCost {
        ev: &ev,
        senses: senses.clone(),
        pinned: seeds(&ev, &baselines),
    };
    let settings = Nsga2 {
        population: spec.optimiser.population,
        budget: spec.study.budget,
        seed: spec.study.seed,
    };
    let units: Vec<Vec<f64>> = cost.pinned.iter().map(|(u, _)| u.clone()).collect();
    let all: Vec<Member> = pareto::run(&cost, spec.variables.len(), &settings, &units);
    let seeded = units
        .iter()
        .filter(|u| all.iter().any(|m| m.unit == **u))
        .count();
    let records = ev.records();
    let wall_s = start.elapsed().as_secs_f64();
    let mut front = pareto::non_dominated(&all);
    front.sort_by(|&a, &b| all[a].objectives[0].total_cmp(&all[b].objectives[0]));
    let points: Vec<Vec<f64>> = front.iter().map(|&i| all[i].objectives.clone()).collect();
    let reference: Vec<f64> = match &spec.objective.reference {
        Some(r) => r.iter().zip(&senses).map(|(v, s)| s.flip(*v)).collect(),
        // no feasible design, no front: no default reference to widen
        None if points.is_empty() => Vec::new(),
        None => (0..scores.len())
            .map(|k| {
                let lo = points.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
                let hi = points
                    .iter()
                    .map(|p| p[k])
                    .fold(f64::NEG_INFINITY, f64::max);
                hi + 0.1 * (hi - lo).max(hi.abs() * 1e-3).max(1e-12)
            })
            .collect(),
    };
    let hypervolume = pareto::hypervolume(&points, &reference);
    let knee = pareto::knee(&points).map(|k| front[k]);
    FrontReport {
        ev,
        records,
        all,
        front,
        points,
        reference,
        hypervolume,
        knee,
        baselines,
        seeded,
        settings,
        wall_s,
        threads: rayon::current_num_threads(),
    }
}
