//! A multi-objective study as NSGA-II sees it: the designs in the relaxed
//! encoding of the mixed space, objectives negated where maximised.

use super::evaluate::{Evaluation, Evaluator};
use super::mixed::relaxed_point;
use super::pareto::VectorCost;
use super::spec::Sense;

/// The study's designs as NSGA-II sees them: the relaxed encoding of the
/// mixed space, objectives negated where maximised.
pub struct FrontCost<'a> {
    pub ev: &'a Evaluator<'a>,
    pub senses: Vec<Sense>,
}

impl VectorCost for FrontCost<'_> {
    fn evaluate(&self, seq: usize, unit: &[f64]) -> (Vec<f64>, f64) {
        let e = self
            .ev
            .evaluate_point(0, seq, &relaxed_point(&self.ev.space, unit));
        minimised(&e, &self.senses)
    }
}

/// The objectives of an evaluation in minimised form, and its violation.
pub fn minimised(e: &Evaluation, senses: &[Sense]) -> (Vec<f64>, f64) {
    let obj: Vec<f64> = e
        .objectives
        .iter()
        .zip(senses)
        .map(|(v, s)| match (v, s) {
            (Some(x), Sense::Maximise) => -x,
            (Some(x), Sense::Minimise) => *x,
            (None, _) => f64::INFINITY,
        })
        .collect();
    let violation = if e.feasible { 0.0 } else { e.cost.max(1e-9) };
    (obj, violation)
}
