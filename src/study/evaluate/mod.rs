//! Evaluating one design: the nominal run, the robust ensemble of perturbed
//! runs (in parallel), the constraints, and the cost the optimiser sees.
//!
//! Feasibility and the penalty rule, explicitly:
//! - a design is feasible when its nominal run ends with status `ok`, every
//!   constraint holds, the objective score exists, and (robust objective)
//!   every ensemble member also ends `ok` with an objective score;
//! - the optimiser minimises `cost`: `-objective` for a maximised score,
//!   `+objective` for a minimised one;
//! - an infeasible design costs `evaluation.penalty + violation`, with the
//!   violation 3 for a design the model rejects, 2 for a diverged run or
//!   one stopped by the wall-clock limit (status "timeout", never journaled),
//!   `1 + (1 - t_limit / T)` for a run that hit the hard limit at `t_limit`
//!   (earlier is worse), 1 for a missing score, plus, per violated
//!   constraint, its shortfall relative to the bound. With the default
//!   penalty 0 an infeasible design ranks below every design whose
//!   maximised score is positive, and the violation still points the search
//!   towards feasibility.
//!
//! The record keeps the status and the reason; the cost is only what the
//! optimiser is told.

mod cache;
mod judge;
mod record;

pub use crate::study::memo::Tally;
pub use judge::{score_of, summarise};
pub use record::{EvalStatus, Evaluation, Failures, Member, Record};

use super::journal::Journal;
use super::memo::Memo;
use super::space::{Level, Point, Space};
use super::spec::StudySpec;
use crate::config::Model;
use crate::sim::{simulate_with, RunOptions, Summary};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use std::time::Instant;

/// Evaluates designs of one study, with its journal and log.
pub struct Evaluator<'a> {
    pub spec: &'a StudySpec,
    pub base: Model,
    /// The study's variables as a (possibly mixed) design space.
    pub space: Space,
    pub members: Vec<Member>,
    journal: Option<&'a Journal>,
    prefix: String,
    /// This run's evaluations by key (a design requested twice is
    /// simulated once) and the log of its requests.
    memo: Memo<'a, Evaluation>,
    /// Which of a study's independent searches this evaluator serves (see
    /// [`super::journal::ShardBy::Job`]).
    job: usize,
}

impl<'a> Evaluator<'a> {
    /// An evaluator for `spec` over `base`, journaling to `journal`; its
    /// journal keys name this build's physics fingerprint.
    pub fn new(spec: &'a StudySpec, base: Model, journal: Option<&'a Journal>) -> Evaluator<'a> {
        Evaluator::for_code(spec, base, journal, crate::provenance::FINGERPRINT)
    }

    /// As [`Evaluator::new`], with the journal keys naming `code` instead of
    /// this build's fingerprint: every key changes with it, so a journal
    /// written by other code answers nothing.
    pub fn for_code(
        spec: &'a StudySpec,
        base: Model,
        journal: Option<&'a Journal>,
        code: &str,
    ) -> Evaluator<'a> {
        let n = spec.members();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(spec.study.seed ^ 0x9e37_79b9_7f4a_7c15);
        let factors = &spec.objective.amplitude_factors;
        let members: Vec<Member> = (0..n)
            .map(|m| Member {
                amplitude: factors[m % factors.len()],
                jitter: (0..spec.variables.len())
                    .map(|i| {
                        let j = spec.jitter_of(i);
                        if j > 0.0 {
                            rng.random_range(-j..=j)
                        } else {
                            0.0
                        }
                    })
                    .collect(),
            })
            .collect();
        let prefix = format!(
            "vamp {code}\nobjective {}\nrobust {:?}\nmembers {}\nconstraints {}\npenalty {}\nwall {}\n",
            serde_json::to_string(&spec.objective).unwrap_or_default(),
            spec.robust(),
            serde_json::to_string(&members).unwrap_or_default(),
            serde_json::to_string(&spec.constraints).unwrap_or_default(),
            spec.evaluation.penalty,
            spec.evaluation.wall_limit_s,
        );
        Evaluator {
            spec,
            space: Space::unchecked(&spec.variables),
            base,
            members,
            journal,
            prefix,
            memo: Memo::default(),
            job: 0,
        }
    }

    /// This evaluator serves job `job` of its study: with shards divided by
    /// job, all of its evaluations belong to one shard.
    pub fn for_job(mut self, job: usize) -> Self {
        self.job = job;
        self
    }

    /// Call `f` after every evaluation (progress display, live output).
    pub fn with_observer(mut self, f: impl Fn(&Record) + Send + Sync + 'a) -> Self {
        self.memo.observe(f);
        self
    }

    /// The model of a design given by physical values (every variable a number).
    pub fn model_at(&self, values: &[f64]) -> Result<Model, String> {
        self.model_at_point(&Point::numbers(values))
    }

    /// The model of a design: its active variables applied to the base.
    pub fn model_at_point(&self, p: &Point) -> Result<Model, String> {
        self.model_with(p, &[])
    }

    /// The model of a design with further `KEY=VALUE` overrides on top
    /// (a baseline outside the design space, such as the controller off).
    pub fn model_with(&self, p: &Point, extra: &[String]) -> Result<Model, String> {
        let mut sets = self.space.sets(p);
        sets.extend_from_slice(extra);
        let m = self.base.with_overrides(&sets).map_err(|e| e.to_string())?;
        m.validate().map_err(|e| e.to_string())?;
        Ok(m)
    }

    /// The design an evaluation record describes.
    pub fn point_of(e: &Evaluation) -> Point {
        if e.levels.is_empty() {
            Point::numbers(&e.values)
        } else {
            Point {
                values: e.values.clone(),
                levels: e.levels.clone(),
            }
        }
    }

    /// Evaluate the design at unit coordinates `unit` (every variable
    /// numeric), tagged (stream, seq).
    pub fn evaluate(&self, stream: usize, seq: usize, unit: &[f64]) -> Evaluation {
        let values: Vec<f64> = self
            .spec
            .variables
            .iter()
            .zip(unit)
            .map(|(v, u)| v.value(*u))
            .collect();
        self.evaluate_point(stream, seq, &Point::numbers(&values))
    }

    /// Evaluate a design of the mixed space, tagged (stream, seq).
    pub fn evaluate_point(&self, stream: usize, seq: usize, p: &Point) -> Evaluation {
        self.evaluate_with(stream, seq, p, &[])
    }

    /// Evaluate a design with further overrides on top, tagged (stream, seq).
    pub fn evaluate_with(
        &self,
        stream: usize,
        seq: usize,
        p: &Point,
        extra: &[String],
    ) -> Evaluation {
        let (eval, reused) = self.evaluate_values(stream, seq, p, extra);
        self.memo.record(stream, seq, eval.clone(), reused);
        eval
    }

    /// Simulate a design and its ensemble, judge it and journal it.
    fn compute(&self, key: String, p: &Point, extra: &[String], model: Model) -> Evaluation {
        let spec = self.spec;
        let start = Instant::now();
        // the nominal design and its perturbed members, in parallel; only
        // real-valued numbers are jittered (not choices, not integers), the
        // ones a baseline leaves at the base as well as the ones it sets
        let mut models = vec![Ok(model.clone())];
        let q = self.space.explicit_numbers(&self.base, p);
        for m in &self.members {
            let mut perturbed = q.clone();
            for (i, v) in spec.variables.iter().enumerate() {
                if q.levels[i] == Level::Number && !v.integer {
                    let at_base = p.levels[i] != Level::Number;
                    perturbed.values[i] = jittered(v, q.values[i], m.jitter[i], at_base);
                }
            }
            models.push(self.member_model(&perturbed, extra, m.amplitude));
        }
        if self.corner() {
            models.push(self.worst_corner(p, &q, extra));
        }
        let opts = RunOptions {
            wall_limit_s: Some(spec.evaluation.wall_limit_s),
            // a study keeps the summary alone
            scores_only: true,
        };
        let runs: Vec<Result<Summary, String>> = models
            .par_iter()
            .map(|m| {
                let m = m.as_ref().map_err(|e| e.clone())?;
                simulate_with(m, opts)
                    .map(|r| r.summary)
                    .map_err(|e| e.to_string())
            })
            .collect();
        let e = self.judge(key, p, &runs, start.elapsed().as_secs_f64());
        // a run stopped by the wall-clock limit says nothing about the
        // design: keep it out of the journal, so that a resume runs it again
        if e.status == EvalStatus::Timeout {
            return e;
        }
        if let Some(j) = self.journal {
            // the study goes on; the journal keeps the failure for its owner to report
            if let Err(err) = j.append(&e) {
                j.note_write_failure(format!("{err:#}"));
            }
        }
        e
    }

    /// Whether the ensemble ends with the worst corner (see
    /// [`crate::study::spec::Objective::worst_corner`]).
    pub(crate) fn corner(&self) -> bool {
        self.spec.objective.worst_corner && self.spec.robust() != crate::study::spec::Robust::None
    }

    /// The largest amplitude factor of the ensemble.
    pub(crate) fn corner_amplitude(&self) -> f64 {
        self.spec
            .objective
            .amplitude_factors
            .iter()
            .fold(f64::NEG_INFINITY, |a, &b| a.max(b))
    }

    /// A member's model: the perturbed design at `amplitude` times the
    /// initial displacement.
    fn member_model(&self, p: &Point, extra: &[String], amplitude: f64) -> Result<Model, String> {
        self.model_with(p, extra).and_then(|mm| {
            let w = mm.initial.w_attach * amplitude;
            mm.with_number("initial.w_attach", w)
                .map_err(|e| e.to_string())
        })
    }

    /// The worst corner of a design's perturbations (`p`, the design with
    /// its numbers made explicit, see [`Space::explicit_numbers`]): the
    /// largest amplitude factor, and each jittered variable at whichever end
    /// of its jitter leaves the smaller initial reach margin (the other
    /// variables at the design; a tie keeps the lower end).
    fn worst_corner(&self, design: &Point, p: &Point, extra: &[String]) -> Result<Model, String> {
        let amplitude = self.corner_amplitude();
        let mut corner = p.clone();
        for (i, v) in self.spec.variables.iter().enumerate() {
            let j = self.spec.jitter_of(i);
            if p.levels[i] != Level::Number || v.integer || j == 0.0 {
                continue;
            }
            let at_base = design.levels[i] != Level::Number;
            let at = |s: f64| jittered(v, p.values[i], s * j, at_base);
            let margin = |s: f64| {
                let mut q = p.clone();
                q.values[i] = at(s);
                self.member_model(&q, extra, amplitude)
                    .map_or(f64::NEG_INFINITY, |m| crate::sim::initial_reach_margin(&m))
            };
            let s = if margin(-1.0) <= margin(1.0) {
                -1.0
            } else {
                1.0
            };
            corner.values[i] = at(s);
        }
        self.member_model(&corner, extra, amplitude)
    }

    /// Every evaluation so far, in the optimiser's request order.
    pub fn records(&self) -> Vec<Record> {
        self.memo.records()
    }
}

/// `x` jittered by the relative `j`, kept inside the variable's bounds; a
/// base value (`at_base`) outside them, which no bound describes, is
/// jittered freely.
fn jittered(v: &crate::study::spec::Variable, x: f64, j: f64, at_base: bool) -> f64 {
    if at_base && !(v.min..=v.max).contains(&x) {
        x * (1.0 + j)
    } else {
        (x * (1.0 + j)).clamp(v.min, v.max)
    }
}
