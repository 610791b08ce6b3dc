//! The inverse question: which assumed parameters (those MODEL.md marks
//! "assumed": the generator constant, its inductance and internal
//! resistance, the controller's step, rate and margin) make the paper's
//! tuned thresholds and claims come out? A bilevel study: an outer
//! optimiser over the assumptions, and at each outer point the inner 1-D
//! threshold tuning of [`super::thresholds`] for every mechanism plus the
//! paper's six cases for the claims of MODEL.md section 8.
//!
//! **Mismatch.** At one set of assumptions, for each mechanism `i` with the
//! paper's threshold `p_i`:
//! - `d_i` is the distance from `p_i` to the nearest near-optimal sample of
//!   the inner tuning (a sample within `tuning.plateau` of the best decay
//!   rate; the paper's threshold is itself evaluated, so `d_i = 0` exactly
//!   when it is near-optimal). The tuning's resolution is its coarse grid
//!   plus the bracketing search's points.
//! - for each claim `j` of [`crate::paper::assess`] (run on the six cases,
//!   the control cases at the paper's thresholds), a shortfall `s_j >= 0`,
//!   0 when the claim holds: for a decay order open < resistor < control,
//!   the violated gaps relative to the resistor's rate; for an asymmetry
//!   claim, each run's distance from the side of
//!   [`crate::paper::ASYMMETRY_THRESHOLD`] the claim needs, over the
//!   threshold; 1 for a frequency claim that fails or a run that could not
//!   be measured; at least 0.001 for any claim that does not hold.
//!
//! - with `match.control_gain` > 0 ("the control damps *significantly*
//!   better", MODEL.md section 8), a check per mechanism that the control
//!   case's decay rate is at least `1 + control_gain` times the resistor
//!   case's, its shortfall the missing gain relative to the resistor's rate.
//!
//! The outer optimiser minimises `sum_i d_i / match.tolerance +
//! match.claim_weight * sum_j s_j`. A set *reproduces the paper* when every
//! `d_i <= match.tolerance` and every claim and check holds. A set the model rejects
//! costs [`INVALID_COST`], and the record says why.
//!
//! **Journal.** Inner evaluations go through the [`Evaluator`] and its
//! journal; each whole outer point is journaled too (as an [`Evaluation`]
//! whose scores are the numbers above), so a resumed study answers it at
//! once.

use super::evaluate::{Evaluation, Evaluator};
use super::journal::{hash, Journal};
use super::optimise::UnitCost;
use super::spec::{Base, EvaluationSettings, Optimiser, StudyInfo, StudySpec, Variable};
use super::thresholds::{
    bad, check_key, distance_to_optimal, inner_spec, mechanism_models, parse_toml, tune,
    MechanismEntry, Pick, Picked, Plateau, Point, Tuning, THRESHOLD_KEY,
};
use crate::cases::{case, Case, CASES};
use crate::config::{ConfigError, Model};
use crate::paper::{self, CaseOutcome, Claim, Mechanism, ASYMMETRY_THRESHOLD};
use crate::sim::{modal_analysis, simulate};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

/// The cost of a set of assumptions the model rejects.
pub const INVALID_COST: f64 = 1000.0;

/// Why a set of assumptions has no result: an inner simulation ran out of
/// the wall-clock limit (status "timeout", never journaled).
pub const TIMED_OUT: &str =
    "a threshold tuning ran out of the wall-clock limit (evaluation.wall_limit_s)";

/// `[match]`: what counts as reproducing the paper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Matching {
    /// A paper threshold within this of a near-optimal one is reproduced, rad.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Weight of the claims' shortfalls against the thresholds' distances.
    #[serde(default = "default_claim_weight")]
    pub claim_weight: f64,
    /// "The control damps significantly better": the least relative gain of
    /// the control case's decay rate over the resistor case's, for each
    /// mechanism (0: no such check beyond the claims' plain ordering).
    #[serde(default = "default_control_gain")]
    pub control_gain: f64,
}

fn default_tolerance() -> f64 {
    0.005
}
fn default_claim_weight() -> f64 {
    10.0
}
fn default_control_gain() -> f64 {
    0.1
}

impl Default for Matching {
    fn default() -> Self {
        Matching {
            tolerance: default_tolerance(),
            claim_weight: default_claim_weight(),
            control_gain: default_control_gain(),
        }
    }
}

/// `[region]`: is the match unique? One-variable slices through the best
/// set, each over the variable's whole bounds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Region {
    /// Points per slice (0: no slices).
    #[serde(default = "default_region_points")]
    pub points: usize,
    /// Points of the fine sweep of each mechanism's threshold at the best set.
    #[serde(default = "default_best_sweep")]
    pub sweep: usize,
}

fn default_region_points() -> usize {
    9
}
fn default_best_sweep() -> usize {
    96
}

impl Default for Region {
    fn default() -> Self {
        Region {
            points: default_region_points(),
            sweep: default_best_sweep(),
        }
    }
}

/// A whole `vamp calibrate` study file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationStudy {
    /// Name, seed and the outer budget (outer evaluations).
    pub study: StudyInfo,
    /// Overrides applied to every case (what the paper states is left as the cases have it).
    #[serde(default)]
    pub base: Base,
    #[serde(rename = "mechanism")]
    pub mechanisms: Vec<MechanismEntry>,
    /// The assumed parameters searched.
    #[serde(rename = "variable")]
    pub variables: Vec<Variable>,
    #[serde(default)]
    pub optimiser: Optimiser,
    /// The inner tuning.
    #[serde(default)]
    pub tuning: Tuning,
    #[serde(default, rename = "match")]
    pub matching: Matching,
    #[serde(default)]
    pub region: Region,
    #[serde(default)]
    pub evaluation: EvaluationSettings,
}

impl CalibrationStudy {
    pub fn from_toml_str(text: &str) -> Result<CalibrationStudy, ConfigError> {
        parse_toml(text)
    }

    /// Check every value; returns each mechanism's control model.
    pub fn validate(&self) -> Result<Vec<Model>, ConfigError> {
        if self.study.budget < 1 {
            return Err(bad("study.budget", self.study.budget, "must be at least 1"));
        }
        self.tuning.validate("tuning")?;
        let models = mechanism_models(&self.mechanisms, &self.base)?;
        for (i, m) in self.mechanisms.iter().enumerate() {
            if !CASES.iter().any(|c| c.name == m.case) {
                return Err(bad(
                    &format!("mechanism[{i}].case"),
                    &m.case,
                    "must be a built-in case",
                ));
            }
        }
        super::spec::validate_variables(&self.variables, "calibration")?;
        super::spec::require_numeric(&self.variables, "calibration")?;
        for (i, v) in self.variables.iter().enumerate() {
            let k = format!("variable[{i}] ({})", v.key);
            if v.key == THRESHOLD_KEY {
                return Err(bad(
                    &k,
                    &v.key,
                    "is tuned by the inner search, not the outer one",
                ));
            }
            for m in &models {
                for x in [v.min, v.max] {
                    check_key(m, &v.key, x, &format!("{k}.key"))?;
                }
            }
        }
        self.optimiser.validate(self.variables.len())?;
        let mt = &self.matching;
        if !(mt.tolerance > 0.0 && mt.tolerance.is_finite()) {
            return Err(bad("match.tolerance", mt.tolerance, "must be > 0 rad"));
        }
        if !(mt.claim_weight >= 0.0 && mt.claim_weight.is_finite()) {
            return Err(bad("match.claim_weight", mt.claim_weight, "must be >= 0"));
        }
        if !(mt.control_gain >= 0.0 && mt.control_gain < 10.0) {
            return Err(bad(
                "match.control_gain",
                mt.control_gain,
                "must be in [0, 10)",
            ));
        }
        if self.region.sweep == 1 {
            return Err(bad("region.sweep", 1, "must be 0 or at least 2"));
        }
        if self.region.points == 1 {
            return Err(bad("region.points", 1, "must be 0 or at least 2"));
        }
        if self.evaluation.wall_limit_s.is_nan() || self.evaluation.wall_limit_s <= 0.0 {
            return Err(bad(
                "evaluation.wall_limit_s",
                self.evaluation.wall_limit_s,
                "must be > 0 s",
            ));
        }
        Ok(models)
    }
}

/// Read and check a calibration study; returns it with each mechanism's control model.
pub fn load(path: &Path) -> anyhow::Result<(CalibrationStudy, Vec<Model>)> {
    use anyhow::Context;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read study file {}", path.display()))?;
    let spec = CalibrationStudy::from_toml_str(&text)
        .with_context(|| format!("in study file {}", path.display()))?;
    let models = spec
        .validate()
        .with_context(|| format!("in study file {}", path.display()))?;
    Ok((spec, models))
}

/// One claim at one set of assumptions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClaimCheck {
    pub id: String,
    pub holds: bool,
    /// How far it is from holding (0 when it holds; see the module docs).
    pub shortfall: f64,
    /// The numbers that decide it (empty when read back from the journal).
    #[serde(default)]
    pub evidence: String,
    #[serde(default)]
    pub reason: Option<String>,
}

fn relu(x: f64) -> f64 {
    x.max(0.0)
}

/// The shortfall of one claim from the six cases.
pub fn shortfall(id: &str, cases: &[CaseOutcome]) -> f64 {
    let a = ASYMMETRY_THRESHOLD;
    let off = |c: &CaseOutcome, beam: bool| {
        if beam {
            c.beam_asymmetry()
        } else {
            c.joint1_asymmetry()
        }
        .map(|x| x.offset.abs())
    };
    match id {
        "decay-order-inertia-free" | "decay-order-inertial" => {
            let mech = if id.ends_with("inertial") {
                Mechanism::Inertial
            } else {
                Mechanism::InertiaFree
            };
            let rate = |c| paper::find(cases, mech, c).and_then(|x| x.scores.decay_rate_energy);
            match (
                rate(paper::Circuit::Open),
                rate(paper::Circuit::Resistor),
                rate(paper::Circuit::Control),
            ) {
                (Some(o), Some(r), Some(c)) => {
                    let s = r.abs().max(1e-12);
                    relu((o - r) / s) + relu((r - c) / s)
                }
                _ => 1.0,
            }
        }
        "joint1-non-symmetric" => cases
            .iter()
            .map(|c| off(c, false).map_or(1.0, |o| relu(a - o) / a))
            .sum(),
        "inertial-beam-non-symmetric" => cases
            .iter()
            .map(|c| match (c.mechanism, off(c, true)) {
                (_, None) => 1.0,
                (Mechanism::Inertial, Some(o)) => relu(a - o) / a,
                (Mechanism::InertiaFree, Some(o)) => relu(o - a) / a,
            })
            .sum(),
        _ => 1.0,
    }
}

/// Every claim of [`paper::assess`] with its shortfall, then, with a
/// positive `gain`, the significance check of each mechanism's control
/// (`control-gain-inertia-free`, `control-gain-inertial`): its decay rate at
/// least `1 + gain` times the resistor case's, the shortfall
/// `max(0, (1 + gain) r - c) / r`.
pub fn claim_checks(cases: &[CaseOutcome], gain: f64) -> Vec<ClaimCheck> {
    let mut out: Vec<ClaimCheck> = paper::assess(cases)
        .into_iter()
        .map(|c: Claim| ClaimCheck {
            id: c.id.to_string(),
            holds: c.holds,
            shortfall: if c.holds {
                0.0
            } else {
                shortfall(c.id, cases).max(1e-3)
            },
            evidence: c.evidence,
            reason: c.reason,
        })
        .collect();
    if gain > 0.0 {
        for mech in [Mechanism::InertiaFree, Mechanism::Inertial] {
            let rate = |c| paper::find(cases, mech, c).and_then(|x| x.scores.decay_rate_energy);
            let (r, c) = (
                rate(paper::Circuit::Resistor),
                rate(paper::Circuit::Control),
            );
            let (holds, short, evidence) = match (r, c) {
                (Some(r), Some(c)) => {
                    let s = relu(((1.0 + gain) * r - c) / r.abs().max(1e-12));
                    (
                        s == 0.0,
                        s,
                        format!(
                            "control {c:.4} 1/s against resistor {r:.4} 1/s: a gain of {:+.1} % \
                             (at least {:.0} % asked)",
                            100.0 * (c / r - 1.0),
                            100.0 * gain
                        ),
                    )
                }
                _ => (false, 1.0, "a decay rate is missing".to_string()),
            };
            out.push(ClaimCheck {
                id: format!("control-gain-{}", mech.label()),
                holds,
                shortfall: if holds { 0.0 } else { short.max(1e-3) },
                evidence,
                reason: (!holds).then(|| {
                    format!(
                        "the {} control is not significantly better than the resistor",
                        mech.label()
                    )
                }),
            });
        }
    }
    out
}

/// The outer cost (see the module docs).
pub fn mismatch(distances: &[f64], claims: &[ClaimCheck], m: &Matching) -> f64 {
    distances.iter().sum::<f64>() / m.tolerance
        + m.claim_weight * claims.iter().map(|c| c.shortfall).sum::<f64>()
}

/// Whether a set reproduces the paper: every threshold within the tolerance
/// and every claim holding.
pub fn reproduces(distances: &[f64], claims: &[ClaimCheck], m: &Matching) -> bool {
    distances.iter().all(|d| *d <= m.tolerance) && claims.iter().all(|c| c.holds)
}

/// One mechanism at one outer point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MechanismFit {
    pub name: String,
    /// rad
    pub paper: f64,
    /// The tuned optimum and its plateau.
    pub optimum: Option<Plateau>,
    /// The nominal decay rate at the paper's threshold, 1/s.
    pub at_paper: Option<f64>,
    /// The decay rate of the same mechanism without control (its resistor case), 1/s.
    #[serde(default)]
    pub uncontrolled: Option<f64>,
    /// `d_i`, rad.
    pub distance: f64,
}

impl MechanismFit {
    /// The control's relative gain over the resistor at the paper's threshold.
    pub fn gain(&self) -> Option<f64> {
        match (self.at_paper, self.uncontrolled) {
            (Some(c), Some(r)) if r > 0.0 => Some(c / r - 1.0),
            _ => None,
        }
    }
}

/// One outer point: a set of assumptions and how well it reproduces the paper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OuterEval {
    pub key: String,
    /// Variable values, in study order.
    pub values: Vec<f64>,
    /// "ok" or "invalid".
    pub status: String,
    pub reason: Option<String>,
    pub cost: f64,
    pub reproduces: bool,
    pub mechanisms: Vec<MechanismFit>,
    pub claims: Vec<ClaimCheck>,
    pub simulations: usize,
    pub wall_time_s: f64,
}

impl OuterEval {
    /// As the journal stores it.
    pub fn to_evaluation(&self) -> Evaluation {
        let mut scores: BTreeMap<String, Option<f64>> = BTreeMap::new();
        for m in &self.mechanisms {
            let p = m.optimum;
            scores.insert(format!("optimum:{}", m.name), p.map(|p| p.at));
            scores.insert(format!("value:{}", m.name), p.map(|p| p.value));
            scores.insert(format!("level:{}", m.name), p.map(|p| p.level));
            scores.insert(format!("lo:{}", m.name), p.map(|p| p.lo));
            scores.insert(format!("hi:{}", m.name), p.map(|p| p.hi));
            scores.insert(format!("outer_lo:{}", m.name), p.and_then(|p| p.outer_lo));
            scores.insert(format!("outer_hi:{}", m.name), p.and_then(|p| p.outer_hi));
            scores.insert(format!("samples:{}", m.name), p.map(|p| p.samples as f64));
            scores.insert(format!("at_paper:{}", m.name), m.at_paper);
            scores.insert(format!("uncontrolled:{}", m.name), m.uncontrolled);
            scores.insert(format!("distance:{}", m.name), Some(m.distance));
        }
        for c in &self.claims {
            scores.insert(format!("claim:{}", c.id), Some(c.shortfall));
            scores.insert(
                format!("holds:{}", c.id),
                Some(if c.holds { 1.0 } else { 0.0 }),
            );
        }
        scores.insert(
            "reproduces".into(),
            Some(if self.reproduces { 1.0 } else { 0.0 }),
        );
        Evaluation {
            key: self.key.clone(),
            values: self.values.clone(),
            levels: Vec::new(),
            status: self.status.clone(),
            reason: self.reason.clone(),
            feasible: self.status == "ok",
            objective: Some(self.cost),
            nominal: None,
            robust: None,
            objectives: Vec::new(),
            scores,
            limit_time: None,
            cost: self.cost,
            simulations: self.simulations,
            wall_time_s: self.wall_time_s,
        }
    }

    /// Read back from the journal; `claim_ids` and `mechanisms` give the order.
    pub fn from_evaluation(
        e: &Evaluation,
        mechanisms: &[MechanismEntry],
        claim_ids: &[String],
    ) -> OuterEval {
        let g = |k: String| e.scores.get(&k).copied().flatten();
        let mechs = mechanisms
            .iter()
            .map(|m| {
                let n = &m.name;
                let optimum = match (g(format!("optimum:{n}")), g(format!("value:{n}"))) {
                    (Some(at), Some(value)) => {
                        let lo = g(format!("lo:{n}")).unwrap_or(at);
                        let hi = g(format!("hi:{n}")).unwrap_or(at);
                        Some(Plateau {
                            at,
                            value,
                            level: g(format!("level:{n}")).unwrap_or(value),
                            lo,
                            hi,
                            width: hi - lo,
                            outer_lo: g(format!("outer_lo:{n}")),
                            outer_hi: g(format!("outer_hi:{n}")),
                            samples: g(format!("samples:{n}")).unwrap_or(1.0) as usize,
                        })
                    }
                    _ => None,
                };
                MechanismFit {
                    name: n.clone(),
                    paper: m.paper,
                    optimum,
                    at_paper: g(format!("at_paper:{n}")),
                    uncontrolled: g(format!("uncontrolled:{n}")),
                    distance: g(format!("distance:{n}")).unwrap_or(f64::INFINITY),
                }
            })
            .collect();
        let claims = claim_ids
            .iter()
            .filter_map(|id| {
                let s = g(format!("claim:{id}"))?;
                Some(ClaimCheck {
                    id: id.clone(),
                    holds: g(format!("holds:{id}")) == Some(1.0),
                    shortfall: s,
                    evidence: String::new(),
                    reason: None,
                })
            })
            .collect();
        OuterEval {
            key: e.key.clone(),
            values: e.values.clone(),
            status: e.status.clone(),
            reason: e.reason.clone(),
            cost: e.cost,
            reproduces: g("reproduces".into()) == Some(1.0),
            mechanisms: mechs,
            claims,
            simulations: e.simulations,
            wall_time_s: e.wall_time_s,
        }
    }
}

/// An outer evaluation as the study saw it.
#[derive(Debug, Clone)]
pub struct OuterRecord {
    pub stream: usize,
    pub seq: usize,
    pub eval: OuterEval,
    /// Answered from the journal or an identical earlier request.
    pub reused: bool,
}

/// The ids of the checks of [`claim_checks`], in its order.
pub fn claim_ids() -> Vec<String> {
    [
        "decay-order-inertia-free",
        "decay-order-inertial",
        "inertial-lowers-frequency",
        "joint1-non-symmetric",
        "inertial-beam-non-symmetric",
        "control-gain-inertia-free",
        "control-gain-inertial",
    ]
    .map(String::from)
    .to_vec()
}

/// What is called after every outer evaluation.
type Observer<'a> = Box<dyn Fn(&OuterRecord) + Send + Sync + 'a>;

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
    outer: Option<&'a Journal>,
    prefix: String,
    log: Mutex<Vec<OuterRecord>>,
    done: Mutex<HashMap<String, Arc<OnceLock<OuterEval>>>>,
    observer: Option<Observer<'a>>,
}

impl<'a> Calibrator<'a> {
    /// A calibrator with an inner journal (the threshold evaluations) and an
    /// outer one (whole outer points).
    pub fn new(
        spec: &'a CalibrationStudy,
        controls: Vec<Model>,
        journal: Option<&'a Journal>,
        outer: Option<&'a Journal>,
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
                    .with_overrides(&[format!("{THRESHOLD_KEY}={:?}", e.paper)])?;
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
            log: Mutex::new(Vec::new()),
            done: Mutex::new(HashMap::new()),
            observer: None,
        })
    }

    /// Call `f` after every outer evaluation.
    pub fn with_observer(mut self, f: impl Fn(&OuterRecord) + Send + Sync + 'a) -> Self {
        self.observer = Some(Box::new(f));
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
            (
                OuterEval::from_evaluation(e, &self.spec.mechanisms, &claim_ids()),
                true,
            )
        } else {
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
                let e = self.compute(key, &values);
                // a set whose tunings ran out of the wall-clock limit is
                // not a result: a resume computes it again
                if e.status == "timeout" {
                    return e;
                }
                if let Some(j) = self.outer {
                    if let Err(err) = j.append(&e.to_evaluation()) {
                        eprintln!(
                            "warning: could not write the journal {}: {err}",
                            j.path().display()
                        );
                    }
                }
                e
            });
            (e.clone(), !computed)
        };
        let rec = OuterRecord {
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

    /// Each mechanism's inner tuning at a set of assumptions, and the number
    /// of simulations it ran; the error [`TIMED_OUT`] when a simulation ran
    /// out of the wall-clock limit.
    pub fn tunings(
        &self,
        values: &[f64],
    ) -> Result<(Vec<super::thresholds::Tuned>, usize), String> {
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
        let out: Vec<(super::thresholds::Tuned, usize, bool)> = models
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
                let sims = records
                    .iter()
                    .filter(|r| !r.reused)
                    .map(|r| r.eval.simulations)
                    .sum();
                let timed_out = records.iter().any(|r| r.eval.status == "timeout");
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
                Ok(crate::paper::outcome(c, &m, &run, &modes))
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
            status: "invalid".into(),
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
                    status: "timeout".into(),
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
                    crate::paper::classify(model).0,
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
            status: "ok".into(),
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
        let mut v = self.log.lock().expect("log lock").clone();
        v.sort_by_key(|r| (r.stream, r.seq));
        v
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
        use super::thresholds::ThresholdObjective;
        Ok(thresholds
            .par_iter()
            .enumerate()
            .map(|(k, &t)| Point {
                threshold: t,
                value: obj.value(stream, k, t),
            })
            .collect())
    }
}

impl UnitCost for Calibrator<'_> {
    fn cost(&self, stream: usize, seq: usize, unit: &[f64]) -> f64 {
        self.evaluate(stream, seq, unit).cost
    }
}

/// The best record: least cost, ties to the earliest request.
pub fn best(records: &[OuterRecord]) -> Option<&OuterRecord> {
    records
        .iter()
        .filter(|r| r.eval.status == "ok")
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
    let ok: Vec<&&OuterEval> = evals.iter().filter(|e| e.status == "ok").collect();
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
                        .filter(|c| !c.id.starts_with("control-gain-"))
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
    pub timing: super::thresholds::Timing,
    pub threads: usize,
    pub outer_evaluations: usize,
    pub reused: usize,
    pub simulations: usize,
}

fn f3(v: f64) -> String {
    format!("{v:.3}")
}

fn o4(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.4}")).unwrap_or_else(|| "n/a".into())
}

/// A value as the study file would write it.
fn num(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-2 || v.abs() >= 1e4) {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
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

/// The generated README of `vamp calibrate`.
pub fn readme(report: &CalibrationReport, convergence: &str, slices: &str, sweep: &str) -> String {
    use std::fmt::Write as _;
    let st = &report.study;
    let mt = &st.matching;
    let n = report.evaluations.len();
    let mut s = String::new();
    let _ = write!(
        s,
        "# The assumed parameters, calibrated to the paper ({name})\n\n\
         Generated by `vamp calibrate`; do not edit by hand. The paper does not give its \
         generator constants or its controller's step and rate. This study searches those \
         assumed parameters, within physically sensible bounds, for a set under which, with \
         everything the paper states held fixed (the six cases of MODEL.md section 8 as they \
         are built in: beam, dyad, R = 10 ohm where the circuit is closed, l2 = 0.224 m, the \
         initial state), the tuned thresholds come out at the paper's values and every claim \
         holds. A bilevel study: {method:?} over the assumptions outside ({budget} evaluations), \
         the 1-D threshold tuning of each mechanism inside. To regenerate it:\n\n\
         ```sh\ncargo run --release -- calibrate studies/{name}.toml --out results/{name}\n```\n\n\
         {timing}. This invocation: {outer} outer evaluations ({reused} answered from the \
         journal or an identical request), {sims} simulations.\n\n",
        name = st.study.name,
        method = st.optimiser.method,
        budget = st.study.budget,
        timing = report
            .timing
            .text(report.wall_time_s, report.threads, "simulations"),
        outer = report.outer_evaluations,
        reused = report.reused,
        sims = report.simulations,
    );
    s.push_str("## Answer\n\n");
    let reproducing: Vec<&OuterEval> = report.evaluations.iter().filter(|e| e.reproduces).collect();
    let Some(b) = &report.best else {
        s.push_str("No set of assumptions could be evaluated.\n");
        return s;
    };
    if b.reproduces {
        let _ = write!(
            s,
            "**A set of assumptions reproduces the paper**: both tuned thresholds within \
             {} rad of the paper's and every claim holding{}. {} of the {n} sets the optimiser \
             tried do.\n\n",
            mt.tolerance,
            if mt.control_gain > 0.0 {
                format!(
                    ", the control at least {:.0} % better than the resistor for both mechanisms",
                    100.0 * mt.control_gain
                )
            } else {
                String::new()
            },
            reproducing.len()
        );
    } else {
        let failing: Vec<String> = b
            .mechanisms
            .iter()
            .filter(|m| m.distance > mt.tolerance)
            .map(|m| {
                format!(
                    "the {} threshold ({} rad from a near-optimal one)",
                    m.name,
                    f3(m.distance)
                )
            })
            .chain(
                b.claims
                    .iter()
                    .filter(|c| !c.holds)
                    .map(|c| format!("`{}`", c.id)),
            )
            .collect();
        let _ = write!(
            s,
            "**No set of assumptions tried reproduces the paper.** The best set (mismatch {:.3}) \
             still misses: {}.\n\n",
            b.cost,
            failing.join(", ")
        );
    }
    s.push_str("| variable | best set | bounds searched | MODEL.md |\n|---|---:|---|---:|\n");
    for (i, v) in st.variables.iter().enumerate() {
        let d = report
            .defaults
            .as_ref()
            .and_then(|d| d.values.get(i).copied());
        let _ = writeln!(
            s,
            "| {} | {} | [{}, {}]{} | {} |",
            v.key,
            num(b.values[i]),
            num(v.min),
            num(v.max),
            if v.log { " (log)" } else { "" },
            d.map(num).unwrap_or_else(|| "n/a".into())
        );
    }
    let rate = |name: &str| {
        report
            .best_cases
            .iter()
            .find(|(n, _)| n == name)
            .and_then(|(_, v)| *v)
    };
    s.push_str(
        "\nAt the best set:\n\n| mechanism | paper (rad) | tuned optimum (rad) | plateau (rad) | \
         distance (rad) | decay rate at the paper's threshold (1/s) | without control (1/s) |\n\
         |---|---:|---:|---|---:|---:|---:|\n",
    );
    for m in &b.mechanisms {
        let case = st
            .mechanisms
            .iter()
            .find(|e| e.name == m.name)
            .map(|e| e.case.replace("-control", "-resistor"))
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            m.name,
            f3(m.paper),
            m.optimum.map_or("n/a".into(), |p| f3(p.at)),
            m.optimum
                .map_or("n/a".into(), |p| super::thresholds::plateau_text(&p)),
            f3(m.distance),
            o4(m.at_paper),
            o4(rate(&case))
        );
    }
    for m in &b.mechanisms {
        if let Some(p) = m.optimum.filter(|p| p.open_below() && p.contains(m.paper)) {
            let _ = write!(
                s,
                "\nThe {} plateau reaches the bottom of the range searched ({} rad): thresholds \
                 too small to start a ramp do as well as the best, so the controller makes \
                 almost no difference there, and the paper's value being near-optimal says \
                 little.\n",
                m.name,
                f3(p.lo)
            );
        }
    }
    s.push_str("\nThe claims at the best set (the control cases at the paper's thresholds):\n\n");
    for c in &b.claims {
        let _ = write!(
            s,
            "- **{}** `{}`. {}",
            if c.holds { "Holds." } else { "Does not hold." },
            c.id,
            c.evidence
        );
        if let Some(r) = &c.reason {
            let _ = write!(s, " *Why not:* {r}.");
        }
        s.push('\n');
    }
    let _ = write!(
        s,
        "\n![the decay rate against the threshold at the best set]({sweep}.png)\n\n\
         ([SVG]({sweep}.svg)) A fine sweep of each threshold at the best set ({} points), with the \
         plateau around its best sample.\n\n",
        st.region.sweep
    );
    // uniqueness
    s.push_str("## Unique, or a region?\n\n");
    if !report.slices.is_empty() {
        let _ = write!(
            s,
            "One-variable slices through the best set, each over the variable's whole bounds \
             ({} points, the others held at the best set):\n\n| variable | along its slice |\n|---|---|\n",
            st.region.points
        );
        let mut free = Vec::new();
        let mut ranged = 0;
        for (i, (v, sl)) in st.variables.iter().zip(&report.slices).enumerate() {
            let verdict = slice_verdict(sl, i);
            let text = match &verdict {
                SliceVerdict::Free => {
                    free.push(v.key.clone());
                    "every point reproduces the paper: this parameter does not decide it"
                        .to_string()
                }
                SliceVerdict::Range(lo, hi, k) => {
                    ranged += 1;
                    format!(
                        "{k} of {} points reproduce, from {} to {}",
                        sl.evals.len(),
                        num(*lo),
                        num(*hi)
                    )
                }
                SliceVerdict::Isolated => {
                    let k = sl.reproducing(i).len();
                    format!(
                        "{} of {} points reproduce{}",
                        k,
                        sl.evals.len(),
                        if k == 1 {
                            " (the slice passes through the match only once)"
                        } else {
                            ""
                        }
                    )
                }
            };
            let _ = writeln!(s, "| {} | {} |", v.key, text);
        }
        s.push('\n');
        let spread: Vec<String> = st
            .variables
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let lo = reproducing
                    .iter()
                    .map(|e| e.values[i])
                    .fold(f64::INFINITY, f64::min);
                let hi = reproducing
                    .iter()
                    .map(|e| e.values[i])
                    .fold(f64::NEG_INFINITY, f64::max);
                format!("{} {}..{}", v.key, num(lo), num(hi))
            })
            .collect();
        let _ = write!(
            s,
            "The slice points are evenly spaced in each variable's search coordinate and need not \
             include the best set's own value: \"0 of {}\" means the match is narrower than the \
             slice spacing along that variable.\n\n",
            st.region.points
        );
        let at_bound: Vec<String> = st
            .variables
            .iter()
            .enumerate()
            .filter_map(|(i, v)| {
                let u: Vec<f64> = reproducing.iter().map(|e| v.unit(e.values[i])).collect();
                if u.is_empty() {
                    None
                } else if u.iter().all(|x| *x <= 0.02) {
                    Some(format!("{} at its lower bound {}", v.key, num(v.min)))
                } else if u.iter().all(|x| *x >= 0.98) {
                    Some(format!("{} at its upper bound {}", v.key, num(v.max)))
                } else {
                    None
                }
            })
            .collect();
        if !at_bound.is_empty() {
            let _ = write!(
                s,
                "Every reproducing set has {}: the region may go on beyond the bounds searched.\n\n",
                at_bound.join(", ")
            );
        }
        if b.reproduces {
            let _ = write!(
                s,
                "**Verdict: {}.** {}{}\n\n",
                if !free.is_empty() || ranged > 0 || reproducing.len() > 1 {
                    "not unique, a region"
                } else {
                    "as far as these slices resolve, an isolated set"
                },
                if free.is_empty() {
                    String::new()
                } else {
                    format!(
                        "The match does not depend on {} at all within its bounds. ",
                        free.join(", ")
                    )
                },
                if reproducing.len() > 1 {
                    format!(
                        "The {} reproducing sets the optimiser found span: {}.",
                        reproducing.len(),
                        spread.join("; ")
                    )
                } else {
                    String::new()
                }
            );
        }
        let _ = write!(
            s,
            "![slices through the best set]({slices}.png)\n\n([SVG]({slices}.svg)) The tuned \
             threshold of each mechanism along each slice, its plateau as a vertical bar, the \
             paper's values dashed; black dots mark the slice points that reproduce the paper.\n\n"
        );
    }
    // criteria
    let _ = write!(
        s,
        "## Which criteria are hard to meet\n\nOver the {n} sets the optimiser tried:\n\n\
         | criterion | sets meeting it |\n|---|---:|\n"
    );
    for (c, k) in &report.criteria {
        let _ = writeln!(
            s,
            "| {c} | {k} ({:.0} %) |",
            100.0 * *k as f64 / n.max(1) as f64
        );
    }
    let hardest = report
        .criteria
        .iter()
        .filter(|(c, _)| c.starts_with("claim ") || c.starts_with("threshold "))
        .min_by_key(|(_, k)| *k);
    if let Some((c, k)) = hardest {
        let _ = write!(
            s,
            "\nThe single criterion met least often is {c} ({k} of {n}).\n"
        );
    }
    if mt.control_gain > 0.0 {
        s.push('\n');
        let ok: Vec<&OuterEval> = report
            .evaluations
            .iter()
            .filter(|e| e.status == "ok")
            .collect();
        for (j, m) in st.mechanisms.iter().enumerate() {
            let fit = |e: &OuterEval| e.mechanisms.get(j).cloned();
            let on: Vec<MechanismFit> = ok
                .iter()
                .filter_map(|e| fit(e))
                .filter(|f| f.distance <= mt.tolerance)
                .collect();
            let best_gain = on
                .iter()
                .filter_map(|f| f.gain())
                .fold(f64::NEG_INFINITY, f64::max);
            let strong_fits: Vec<MechanismFit> = ok
                .iter()
                .filter_map(|e| fit(e))
                .filter(|f| f.gain().is_some_and(|g| g >= mt.control_gain))
                .collect();
            let strong: Vec<f64> = strong_fits
                .iter()
                .filter_map(|f| f.optimum.map(|p| p.at))
                .collect();
            let _ = write!(
                s,
                "- {}: of the {} sets whose tuned threshold reproduces {} rad, ",
                m.name,
                on.len(),
                f3(m.paper)
            );
            if best_gain.is_finite() {
                let _ = write!(
                    s,
                    "the control at {} rad beats the resistor by at most {:+.1} %",
                    f3(m.paper),
                    100.0 * best_gain
                );
            } else {
                s.push_str("none has a measured gain");
            }
            if strong.is_empty() {
                let _ = writeln!(
                    s,
                    "; no set has the control at least {:.0} % better.",
                    100.0 * mt.control_gain
                );
            } else {
                let lo = strong.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = strong.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let within = strong_fits
                    .iter()
                    .filter(|f| f.distance <= mt.tolerance)
                    .count();
                let _ = writeln!(
                    s,
                    "; of the {} sets where the control is at least {:.0} % better, the tuned \
                     threshold lies between {} and {} rad, and the paper's is near-optimal in {}.",
                    strong_fits.len(),
                    100.0 * mt.control_gain,
                    f3(lo),
                    f3(hi),
                    within,
                );
            }
        }
    }
    if let Some(d) = &report.defaults {
        let _ = write!(
            s,
            "\nAt MODEL.md's values of the assumptions the mismatch is {:.3}: the tuned thresholds are {}, \
             and {}.\n",
            d.cost,
            d.mechanisms
                .iter()
                .map(|m| format!(
                    "{} {} rad (the paper {})",
                    m.name,
                    m.optimum.map_or("n/a".into(), |p| f3(p.at)),
                    f3(m.paper)
                ))
                .collect::<Vec<_>>()
                .join(" and "),
            {
                let f: Vec<&str> = d.claims.iter().filter(|c| !c.holds).map(|c| c.id.as_str()).collect();
                if f.is_empty() {
                    "every claim holds".to_string()
                } else {
                    format!("these do not hold: {}", f.join(", "))
                }
            }
        );
    }
    let _ = write!(
        s,
        "\n![convergence]({convergence}.png)\n\n([SVG]({convergence}.svg))\n\n\
         ## Definitions\n\n\
         - **Inner tuning** (per mechanism, at each set): {c} evenly spaced thresholds over \
         [{min}, {max}] rad plus the paper's value, then {meth:?} with {tb} evaluations inside \
         the best sample's bracket; nominal runs (no ensemble, for speed); a run that hits the \
         hard limit is infeasible.\n\
         - **Near-optimal**: a sample within {rel} % of the best decay rate. `d_i` is the \
         distance from the paper's threshold to the nearest near-optimal sample (0 when the \
         paper's threshold is one); the resolution is the coarse grid's spacing \
         ({sp:.3} rad) where the bracketing search did not look.\n\
         - **Claims**: the five of MODEL.md section 8 as `vamp paper` checks them, on the six \
         cases run at the set (the control cases at the paper's thresholds){gain}.\n\
         - **Mismatch**: `sum_i d_i / {tol} + {w} * sum_j s_j`, with `s_j` each claim's \
         shortfall (0 when it holds; see `src/study/calibrate.rs`).\n\
         - **Reproduces the paper**: every `d_i <= {tol}` rad and every claim and check holds.\n\
         - Files: `calibration.json` (everything), `evaluations.csv` (one row per set the \
         optimiser tried), `journal.jsonl` (every threshold evaluation) and `outer/journal.jsonl` \
         (every set); `--resume` answers from them.\n",
        c = st.tuning.coarse,
        min = st.tuning.min,
        max = st.tuning.max,
        meth = st.tuning.method,
        tb = st.tuning.budget,
        rel = 100.0 * st.tuning.plateau,
        sp = (st.tuning.max - st.tuning.min) / (st.tuning.coarse - 1) as f64,
        tol = mt.tolerance,
        w = mt.claim_weight,
        gain = if mt.control_gain > 0.0 {
            format!(
                ", plus, for \"the control damps significantly better\", a check per mechanism \
                 that the control case decays at least {:.0} % faster than the resistor case",
                100.0 * mt.control_gain
            )
        } else {
            String::new()
        },
    );
    s
}
