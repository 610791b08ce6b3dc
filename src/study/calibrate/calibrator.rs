//! The calibrator: evaluates a set of assumptions by tuning every
//! mechanism's threshold and running the paper's cases, with a journal of
//! whole outer points.

use super::claims::{claim_checks, mismatch, reproduces, ClaimCheck};
use super::outer::{MechanismFit, OuterEval, OuterRecord};
use super::spec::{CalibrationStudy, INVALID_COST, TIMED_OUT};
use crate::cases::{case, Case, CASES};
use crate::config::Model;
use crate::sim::{modal_analysis, simulate};
use crate::study::evaluate::Evaluator;
use crate::study::journal::{hash, Journal};
use crate::study::memo::Memo;
use crate::study::paper::{self, CaseOutcome};
use crate::study::problem::Problem;
use crate::study::spec::StudySpec;
use crate::study::thresholds::{
    distance_to_optimal, inner_spec, tune, Pick, Picked, Point, THRESHOLD_KEY,
};
use rayon::prelude::*;
use std::time::Instant;

/// Evaluates sets of assumptions of one calibration study.
pub struct Calibrator<'a> {
    pub spec: &'a CalibrationStudy,
    /// The inner study (nominal decay rate of one threshold).
    pub inner: StudySpec,
    /// Each mechanism's control model (the study's overrides applied).
    pub controls: Vec<Model>,
    /// The six cases of the claims, with the study's overrides and the
    /// paper's thresholds.
    pub cases: Vec<(Case, Model)>,
    journal: Option<&'a Journal>,
    outer: Option<&'a Journal<OuterEval>>,
    prefix: String,
    /// This run's outer evaluations by key and the log of its requests.
    memo: Memo<'a, OuterEval>,
}

impl<'a> Calibrator<'a> {
    /// A calibrator with an inner journal (the threshold evaluations) and an
    /// outer one (whole outer points).
    pub fn new(
        spec: &'a CalibrationStudy,
        controls: Vec<Model>,
        journal: Option<&'a Journal>,
        outer: Option<&'a Journal<OuterEval>>,
    ) -> anyhow::Result<Calibrator<'a>> {
        let bounds = (spec.tuning.min, spec.tuning.max);
        let inner = inner_spec(
            &spec.study.name,
            spec.study.seed,
            bounds,
            None,
            &spec.evaluation,
        )?;
        let mut cases = Vec::new();
        for c in CASES {
            let mut m = case(c.name)?.with_overrides(&spec.base.set)?;
            if let Some(e) = spec.mechanisms.iter().find(|e| e.case == c.name) {
                m = m
                    .with_overrides(&e.set)?
                    .with_number(THRESHOLD_KEY, e.paper)?;
            }
            m.validate()?;
            cases.push((c, m));
        }
        let prefix = format!(
            "vamp {} calibrate\nvariables {}\nmechanisms {}\ntuning {}\nmatch {}\nbase {}\nevaluation {}\n",
            crate::provenance::FINGERPRINT,
            serde_json::to_string(&spec.variables)?,
            serde_json::to_string(&spec.mechanisms)?,
            serde_json::to_string(&spec.tuning)?,
            serde_json::to_string(&spec.matching)?,
            serde_json::to_string(&spec.base)?,
            serde_json::to_string(&spec.evaluation)?,
        );
        Ok(Calibrator {
            spec,
            inner,
            controls,
            cases,
            journal,
            outer,
            prefix,
            memo: Memo::default(),
        })
    }

    /// Call `f` after every outer evaluation.
    pub fn with_observer(mut self, f: impl Fn(&OuterRecord) + Send + Sync + 'a) -> Self {
        self.memo.observe(f);
        self
    }

    /// The overrides of a set of assumptions.
    pub fn sets(&self, values: &[f64]) -> Vec<String> {
        self.spec
            .variables
            .iter()
            .zip(values)
            .map(|(v, x)| format!("{}={x:?}", v.key))
            .collect()
    }

    /// Physical values of unit coordinates.
    pub fn values(&self, unit: &[f64]) -> Vec<f64> {
        self.spec
            .variables
            .iter()
            .zip(unit)
            .map(|(v, u)| v.value(*u))
            .collect()
    }

    /// Evaluate the set at unit coordinates `unit`, tagged (stream, seq).
    pub fn evaluate(&self, stream: usize, seq: usize, unit: &[f64]) -> OuterEval {
        let values = self.values(unit);
        let key = hash(&format!("{}{:?}", self.prefix, values));
        let (eval, reused) = if let Some(e) = self.outer.and_then(|j| j.get(&key)) {
            (e.clone(), true)
        } else {
            let (e, computed) = self.memo.once(&key.clone(), || {
                let e = self.compute(key, &values);
                // a set whose tunings ran out of the wall-clock limit is
                // not a result: a resume computes it again
                if e.status == crate::study::evaluate::EvalStatus::Timeout {
                    return e;
                }
                if let Some(j) = self.outer {
                    // the study goes on; the journal keeps the failure for its owner to report
                    if let Err(err) = j.append(&e) {
                        j.note_write_failure(format!("{err:#}"));
                    }
                }
                e
            });
            (e, !computed)
        };
        self.memo.record(stream, seq, eval.clone(), reused);
        eval
    }

    /// Each mechanism's inner tuning at a set of assumptions, and the number
    /// of simulations it ran; the error [`TIMED_OUT`] when a simulation ran
    /// out of the wall-clock limit.
    pub fn tunings(
        &self,
        values: &[f64],
    ) -> Result<(Vec<crate::study::thresholds::Tuned>, usize), String> {
        let sets = self.sets(values);
        let models: Vec<Model> = self
            .controls
            .iter()
            .map(|m| {
                let m = m.with_overrides(&sets).map_err(|e| e.to_string())?;
                m.validate().map_err(|e| e.to_string())?;
                Ok(m)
            })
            .collect::<Result<_, String>>()?;
        let out: Vec<(crate::study::thresholds::Tuned, usize, bool)> = models
            .into_par_iter()
            .zip(self.spec.mechanisms.par_iter())
            .map(|(m, entry)| {
                let ev = Evaluator::new(&self.inner, m, self.journal);
                let t = tune(
                    &Picked {
                        ev: &ev,
                        pick: Pick::Nominal,
                    },
                    &self.spec.tuning,
                    &[entry.paper],
                    self.spec.study.seed,
                    1,
                );
                let records = ev.records();
                let sims = crate::study::evaluate::Tally::of(&records).simulations;
                let timed_out = crate::study::evaluate::Failures::of(&records).timeouts > 0;
                (t, sims, timed_out)
            })
            .collect();
        if out.iter().any(|(_, _, timed_out)| *timed_out) {
            return Err(TIMED_OUT.into());
        }
        let sims = out.iter().map(|(_, s, _)| s).sum();
        Ok((out.into_iter().map(|(t, _, _)| t).collect(), sims))
    }

    /// The six cases run at a set of assumptions, as the claims need them.
    pub fn outcomes(&self, values: &[f64]) -> Result<Vec<CaseOutcome>, String> {
        let sets = self.sets(values);
        self.cases
            .par_iter()
            .map(|(c, m)| {
                let m = m.with_overrides(&sets).map_err(|e| e.to_string())?;
                m.validate().map_err(|e| e.to_string())?;
                let run = simulate(&m).map_err(|e| format!("{}: {e}", c.name))?;
                let modes = modal_analysis(&m).map_err(|e| format!("{}: {e}", c.name))?;
                Ok(crate::study::paper::outcome(c, &m, &run, &modes))
            })
            .collect()
    }

    /// The paper's claims, with their evidence, at a set of assumptions.
    pub fn claims(&self, values: &[f64]) -> Result<Vec<ClaimCheck>, String> {
        Ok(claim_checks(
            &self.outcomes(values)?,
            self.spec.matching.control_gain,
        ))
    }

    fn compute(&self, key: String, values: &[f64]) -> OuterEval {
        let start = Instant::now();
        let invalid = |reason: String| OuterEval {
            key: key.clone(),
            values: values.to_vec(),
            status: crate::study::evaluate::EvalStatus::Invalid,
            reason: Some(reason),
            cost: INVALID_COST,
            reproduces: false,
            mechanisms: Vec::new(),
            claims: Vec::new(),
            simulations: 0,
            wall_time_s: start.elapsed().as_secs_f64(),
        };
        let (tunings, outcomes) = rayon::join(|| self.tunings(values), || self.outcomes(values));
        let (tunings, sims) = match tunings {
            Ok(t) => t,
            Err(e) if e == TIMED_OUT => {
                return OuterEval {
                    status: crate::study::evaluate::EvalStatus::Timeout,
                    ..invalid(e)
                }
            }
            Err(e) => return invalid(e),
        };
        let outcomes = match outcomes {
            Ok(c) => c,
            Err(e) => return invalid(e),
        };
        let claims = claim_checks(&outcomes, self.spec.matching.control_gain);
        let span = self.spec.tuning.max - self.spec.tuning.min;
        let mechanisms: Vec<MechanismFit> = self
            .spec
            .mechanisms
            .iter()
            .zip(&tunings)
            .zip(&self.controls)
            .map(|((m, t), model)| MechanismFit {
                name: m.name.clone(),
                paper: m.paper,
                optimum: t.plateau,
                at_paper: t.value_at(m.paper).flatten(),
                uncontrolled: paper::find(
                    &outcomes,
                    crate::study::paper::classify(model).0,
                    paper::Circuit::Resistor,
                )
                .and_then(|c| c.scores.decay_rate_energy),
                distance: distance_to_optimal(&t.samples, self.spec.tuning.plateau, m.paper)
                    .unwrap_or(span),
            })
            .collect();
        let d: Vec<f64> = mechanisms.iter().map(|m| m.distance).collect();
        let mut claims = claims;
        for c in &mut claims {
            c.evidence.clear();
            c.reason = None;
        }
        OuterEval {
            key,
            values: values.to_vec(),
            status: crate::study::evaluate::EvalStatus::Ok,
            reason: None,
            cost: mismatch(&d, &claims, &self.spec.matching),
            reproduces: reproduces(&d, &claims, &self.spec.matching),
            mechanisms,
            claims,
            simulations: sims + self.cases.len(),
            wall_time_s: start.elapsed().as_secs_f64(),
        }
    }

    /// Every outer evaluation so far, in request order.
    pub fn records(&self) -> Vec<OuterRecord> {
        self.memo.records()
    }

    /// The nominal decay rate of one mechanism at `thresholds`, at a set of
    /// assumptions (a fine sweep), journaled like the tuning.
    pub fn sweep(
        &self,
        values: &[f64],
        mechanism: usize,
        thresholds: &[f64],
        stream: usize,
    ) -> Result<Vec<Point>, String> {
        let m = self.controls[mechanism]
            .with_overrides(&self.sets(values))
            .map_err(|e| e.to_string())?;
        let ev = Evaluator::new(&self.inner, m, self.journal);
        let obj = Picked {
            ev: &ev,
            pick: Pick::Nominal,
        };
        Ok(thresholds
            .par_iter()
            .enumerate()
            .map(|(k, &t)| Point {
                threshold: t,
                value: obj.evaluate(stream, k, &t),
            })
            .collect())
    }
}

/// The calibration as its outer optimiser minimises it: the mismatch of a
/// set of assumptions at unit coordinates.
impl Problem for Calibrator<'_> {
    type Input = [f64];
    type Output = f64;

    fn evaluate(&self, stream: usize, seq: usize, unit: &[f64]) -> f64 {
        // the calibrator's own evaluation (inherent), journaled and logged
        Calibrator::evaluate(self, stream, seq, unit).cost
    }
}
