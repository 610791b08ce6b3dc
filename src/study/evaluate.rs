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

use super::journal::{hash, Journal, Missing, Mode};
use super::space::{Level, Point, Space};
use super::spec::{Robust, Sense, StudySpec};
use crate::config::Model;
use crate::sim::{simulate_with, RunOptions, Status, Summary};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

/// What became of an evaluation, as the journal and every report spell it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EvalStatus {
    /// The nominal run ended at its end time.
    Ok,
    /// The nominal run hit the hard limit.
    Limit,
    /// The nominal run broke down.
    Diverged,
    /// The model rejected the design.
    Invalid,
    /// The nominal run or an ensemble member ran out of the study's
    /// wall-clock limit: not a result, never journaled.
    Timeout,
    /// Left to another shard: not a result, never journaled.
    Skipped,
    /// A merge found it in no shard's journal: not a result, never journaled.
    Missing,
}

impl EvalStatus {
    /// The status as the outputs spell it.
    pub fn as_str(self) -> &'static str {
        match self {
            EvalStatus::Ok => "ok",
            EvalStatus::Limit => "limit",
            EvalStatus::Diverged => "diverged",
            EvalStatus::Invalid => "invalid",
            EvalStatus::Timeout => "timeout",
            EvalStatus::Skipped => "skipped",
            EvalStatus::Missing => "missing",
        }
    }

    /// Whether the nominal run ended `ok`.
    pub fn is_ok(self) -> bool {
        self == EvalStatus::Ok
    }
}

impl std::fmt::Display for EvalStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl From<Status> for EvalStatus {
    fn from(s: Status) -> EvalStatus {
        match s {
            Status::Ok => EvalStatus::Ok,
            Status::Limit => EvalStatus::Limit,
            Status::Diverged => EvalStatus::Diverged,
            Status::Timeout => EvalStatus::Timeout,
        }
    }
}

/// One finished evaluation of a design, as the journal stores it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Hash of everything that determines this record.
    pub key: String,
    /// Variable values, in study order (physical units; 0 where `levels`
    /// says the entry is a choice or inactive).
    pub values: Vec<f64>,
    /// How each entry of `values` is read (empty: all numbers).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub levels: Vec<Level>,
    /// The nominal run's status, or why there is none (see [`EvalStatus`]).
    pub status: EvalStatus,
    /// Why the design is infeasible, in words.
    pub reason: Option<String>,
    pub feasible: bool,
    /// The value optimised (robust or nominal), when feasible.
    pub objective: Option<f64>,
    /// The objective score of the nominal run.
    pub nominal: Option<f64>,
    /// The robust objective over the ensemble.
    pub robust: Option<f64>,
    /// A multi-objective study's scores (robust where the objective is),
    /// in the order of `objective.scores`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub objectives: Vec<Option<f64>>,
    /// Every score of the nominal run.
    pub scores: BTreeMap<String, Option<f64>>,
    /// Time of the hard limit of the nominal run, s.
    pub limit_time: Option<f64>,
    /// What the optimiser minimises.
    pub cost: f64,
    /// Simulations run for this record.
    pub simulations: usize,
    /// Wall time of this record's simulations, s.
    pub wall_time_s: f64,
}

/// One perturbed member of the robust ensemble (common random numbers:
/// the same perturbations for every design).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Member {
    /// Factor on `initial.w_attach`.
    pub amplitude: f64,
    /// Relative perturbation of each variable.
    pub jitter: Vec<f64>,
}

/// An evaluation as the study saw it: with its place in the optimiser's
/// request order and whether the journal answered it.
#[derive(Debug, Clone)]
pub struct Record {
    /// Which optimiser stream asked (a Nelder-Mead start; 0 otherwise).
    pub stream: usize,
    /// Request number within the stream.
    pub seq: usize,
    pub eval: Evaluation,
    /// Answered without simulating: from the journal, or an identical
    /// design requested earlier in this run.
    pub reused: bool,
}

/// Value of a named score of a run summary.
pub fn score_of(s: &Summary, name: &str) -> Option<f64> {
    super::score::value(s, name)
}

/// One evaluation that several requests of the same model wait for.
type Shared = Arc<OnceLock<Evaluation>>;

/// Called after every evaluation (progress display, live output).
type Observer<'a> = Box<dyn Fn(&Record) + Send + Sync + 'a>;

/// Evaluates designs of one study, with its journal and log.
pub struct Evaluator<'a> {
    pub spec: &'a StudySpec,
    pub base: Model,
    /// The study's variables as a (possibly mixed) design space.
    pub space: Space,
    pub members: Vec<Member>,
    journal: Option<&'a Journal>,
    prefix: String,
    log: Mutex<Vec<Record>>,
    /// This run's evaluations by key: a design requested twice is simulated once.
    done: Mutex<HashMap<String, Shared>>,
    observer: Option<Observer<'a>>,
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
        let j = spec.objective.jitter;
        let members: Vec<Member> = (0..n)
            .map(|m| Member {
                amplitude: factors[m % factors.len()],
                jitter: spec
                    .variables
                    .iter()
                    .map(|_| {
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
            log: Mutex::new(Vec::new()),
            done: Mutex::new(HashMap::new()),
            observer: None,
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
        self.observer = Some(Box::new(f));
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
        let rec = Record {
            stream,
            seq,
            eval: eval.clone(),
            reused,
        };
        if let Some(f) = &self.observer {
            f(&rec);
        }
        self.log.lock().expect("log lock").push(rec);
        eval
    }

    fn evaluate_values(
        &self,
        stream: usize,
        seq: usize,
        p: &Point,
        extra: &[String],
    ) -> (Evaluation, bool) {
        let model = match self.model_with(p, extra) {
            Ok(m) => m,
            Err(reason) => {
                let key = hash(&format!("{}invalid {:?}", self.prefix, self.space.sets(p)));
                return (self.unsimulated(key, p, EvalStatus::Invalid, reason), false);
            }
        };
        let key = hash(&format!("{}{}", self.prefix, model.to_toml_string()));
        let mode = self.journal.map_or(Mode::Whole, Journal::mode);
        if !matches!(mode, Mode::Merge(_)) {
            if let Some(e) = self.journal.and_then(|j| j.get(&key)) {
                return (self.as_requested(e, p), true);
            }
        }
        // what ownership is decided on: the evaluator's job, or the stream
        let unit = match mode.divided_by() {
            Some(super::journal::ShardBy::Job) => self.job,
            _ => stream,
        };
        if let Mode::Shard(shard) = mode {
            if !shard.owns(unit, &key) {
                let why = format!("left to another shard than {shard}");
                return (self.unsimulated(key, p, EvalStatus::Skipped, why), false);
            }
        }
        let cell = self
            .done
            .lock()
            .expect("cache lock")
            .entry(key.clone())
            .or_default()
            .clone();
        let mut computed = false;
        let e = cell.get_or_init(|| {
            computed = true;
            match (mode, self.journal) {
                // a merge answers from the shards' journals as a single
                // process would have from its simulations: once per design
                (Mode::Merge(_), Some(j)) => match j.get(&key) {
                    Some(e) => e.clone(),
                    None => {
                        j.note_missing(Missing {
                            unit,
                            stream,
                            seq,
                            key: key.clone(),
                            design: self.space.sets(p),
                        });
                        let why = "in no shard's journal".to_string();
                        self.unsimulated(key, p, EvalStatus::Missing, why)
                    }
                },
                _ => self.compute(key, p, extra, model),
            }
        });
        (self.as_requested(e, p), !computed)
    }

    /// A request that is not simulated: a design the model rejects
    /// (`invalid`, violation 3), one left to another shard (`skipped`) or
    /// absent from every shard journal of a merge (`missing`), both ranked
    /// as a divergence (violation 2) and neither journaled.
    fn unsimulated(
        &self,
        key: String,
        p: &Point,
        status: EvalStatus,
        reason: String,
    ) -> Evaluation {
        let violation = if status == EvalStatus::Invalid {
            3.0
        } else {
            2.0
        };
        Evaluation {
            key,
            values: p.values.clone(),
            levels: p.levels_for_record(),
            status,
            reason: Some(reason),
            feasible: false,
            objective: None,
            nominal: None,
            robust: None,
            objectives: Vec::new(),
            scores: BTreeMap::new(),
            limit_time: None,
            cost: self.spec.evaluation.penalty + violation,
            simulations: 0,
            wall_time_s: 0.0,
        }
    }

    /// A stored evaluation of the same model, carrying this request's
    /// design (they differ at most in inactive variables).
    fn as_requested(&self, e: &Evaluation, p: &Point) -> Evaluation {
        let mut e = e.clone();
        e.values = p.values.clone();
        e.levels = p.levels_for_record();
        e
    }

    /// Simulate a design and its ensemble, judge it and journal it.
    fn compute(&self, key: String, p: &Point, extra: &[String], model: Model) -> Evaluation {
        let spec = self.spec;
        let start = Instant::now();
        // the nominal design and its perturbed members, in parallel; only
        // real-valued numbers are jittered (not choices, not integers)
        let mut models = vec![Ok(model.clone())];
        for m in &self.members {
            let mut perturbed = p.clone();
            for (i, v) in spec.variables.iter().enumerate() {
                if p.levels[i] == Level::Number && !v.integer {
                    perturbed.values[i] = (p.values[i] * (1.0 + m.jitter[i])).clamp(v.min, v.max);
                }
            }
            models.push(self.model_with(&perturbed, extra).and_then(|mm| {
                let w = mm.initial.w_attach * m.amplitude;
                mm.with_overrides(&[format!("initial.w_attach={w:?}")])
                    .map_err(|e| e.to_string())
            }));
        }
        let opts = RunOptions {
            wall_limit_s: Some(spec.evaluation.wall_limit_s),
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

    /// Feasibility, objective and cost of a design from its runs.
    fn judge(
        &self,
        key: String,
        p: &Point,
        runs: &[Result<Summary, String>],
        wall: f64,
    ) -> Evaluation {
        let spec = self.spec;
        let obj = &spec.objective.score;
        let mut violation = 0.0;
        let mut reasons: Vec<String> = Vec::new();
        let (mut status, scores, limit_time, nominal) = match &runs[0] {
            Ok(s) => {
                let scores: BTreeMap<String, Option<f64>> = super::spec::SCORES
                    .iter()
                    .map(|(n, _)| (n.to_string(), score_of(s, n)))
                    .collect();
                match s.status {
                    Status::Ok => {}
                    Status::Limit => {
                        let t = s.limit_time.unwrap_or(0.0);
                        violation += 1.0 + (1.0 - t / s.end_time.max(t).max(1e-300));
                        reasons.push(
                            s.reason
                                .clone()
                                .unwrap_or_else(|| "hit the hard limit".into()),
                        );
                    }
                    Status::Diverged => {
                        violation += 2.0;
                        reasons.push(s.reason.clone().unwrap_or_else(|| "diverged".into()));
                    }
                    Status::Timeout => {
                        // unknown, not bad: the optimiser is told what a
                        // divergence costs, and the record is not kept
                        violation += 2.0;
                        reasons.push(s.reason.clone().unwrap_or_else(|| "timed out".into()));
                    }
                }
                (
                    EvalStatus::from(s.status),
                    scores,
                    s.limit_time,
                    score_of(s, obj),
                )
            }
            Err(e) => {
                violation += 3.0;
                reasons.push(e.clone());
                (EvalStatus::Invalid, BTreeMap::new(), None, None)
            }
        };
        let multi = spec.objective.scores.as_deref().unwrap_or(&[]);
        if status.is_ok() {
            if nominal.is_none() && multi.is_empty() {
                violation += 1.0;
                reasons.push(format!("{obj} could not be fitted"));
            }
            for c in &spec.constraints {
                let v = scores.get(&c.score).copied().flatten();
                match v {
                    // a run without a reach limit (the gear) meets a margin constraint trivially
                    None if c.score == "min_reach_margin" => {}
                    None => {
                        violation += 1.0;
                        reasons.push(format!("{} is undefined", c.score));
                    }
                    Some(v) => {
                        if let Some(lo) = c.min {
                            if v < lo {
                                violation += (lo - v) / lo.abs().max(1e-12);
                                reasons.push(format!("{} = {v:.6} < {lo}", c.score));
                            }
                        }
                        if let Some(hi) = c.max {
                            if v > hi {
                                violation += (v - hi) / hi.abs().max(1e-12);
                                reasons.push(format!("{} = {v:.6} > {hi}", c.score));
                            }
                        }
                    }
                }
            }
        }
        // the robust objective over the members
        let robust = if spec.robust() == Robust::None {
            None
        } else {
            let mut vals = Vec::with_capacity(runs.len() - 1);
            let mut failed = 0;
            for r in &runs[1..] {
                match r {
                    Ok(s) if s.status == Status::Timeout => {
                        failed += 1;
                        status = EvalStatus::Timeout;
                    }
                    Ok(s) if s.status == Status::Ok => match score_of(s, obj) {
                        Some(v) => vals.push(v),
                        None => failed += 1,
                    },
                    _ => failed += 1,
                }
            }
            if failed > 0 {
                violation += failed as f64 / (runs.len() - 1) as f64;
                reasons.push(format!(
                    "{failed} of {} ensemble members failed",
                    runs.len() - 1
                ));
                None
            } else {
                Some(summarise(
                    &mut vals,
                    spec.robust(),
                    spec.objective.quantile,
                    spec.objective.sense,
                ))
            }
        };
        // a front's scores, each summarised over the ensemble like the objective
        let senses = spec.objective.senses.as_deref().unwrap_or(&[]);
        let objectives: Vec<Option<f64>> = multi
            .iter()
            .zip(senses)
            .map(|(name, sense)| {
                if spec.robust() == Robust::None {
                    return scores.get(name).copied().flatten();
                }
                let mut vals: Vec<f64> = runs[1..]
                    .iter()
                    .filter_map(|r| match r {
                        Ok(s) if s.status == Status::Ok => score_of(s, name),
                        _ => None,
                    })
                    .collect();
                (vals.len() == runs.len() - 1 && !vals.is_empty())
                    .then(|| summarise(&mut vals, spec.robust(), spec.objective.quantile, *sense))
            })
            .collect();
        if status.is_ok() {
            for (name, v) in multi.iter().zip(&objectives) {
                if v.is_none() {
                    violation += 1.0;
                    reasons.push(format!("{name} is undefined"));
                }
            }
        }
        let feasible = violation == 0.0;
        let objective = if feasible {
            if spec.robust() == Robust::None {
                nominal
            } else {
                robust
            }
        } else {
            None
        };
        let cost = match objective {
            Some(v) => match spec.objective.sense {
                Sense::Maximise => -v,
                Sense::Minimise => v,
            },
            None => spec.evaluation.penalty + violation,
        };
        Evaluation {
            key,
            values: p.values.clone(),
            levels: p.levels_for_record(),
            status,
            reason: (!reasons.is_empty()).then(|| reasons.join("; ")),
            feasible,
            objective,
            nominal,
            robust,
            objectives,
            scores,
            limit_time,
            cost,
            simulations: runs.len(),
            wall_time_s: wall,
        }
    }

    /// Every evaluation so far, in the optimiser's request order.
    pub fn records(&self) -> Vec<Record> {
        let mut v = self.log.lock().expect("log lock").clone();
        v.sort_by_key(|r| (r.stream, r.seq));
        v
    }
}

/// The mean, or the low quantile (the bad side for the sense), of the values.
pub fn summarise(vals: &mut [f64], robust: Robust, q: f64, sense: Sense) -> f64 {
    match robust {
        Robust::Mean | Robust::None => vals.iter().sum::<f64>() / vals.len() as f64,
        Robust::Quantile => {
            vals.sort_by(|a, b| a.total_cmp(b));
            // the pessimistic quantile: low for a maximised score, high for a minimised one
            let p = match sense {
                Sense::Maximise => q,
                Sense::Minimise => 1.0 - q,
            };
            let pos = p * (vals.len() - 1) as f64;
            let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
            vals[lo] + (pos - lo as f64) * (vals[hi] - vals[lo])
        }
    }
}
