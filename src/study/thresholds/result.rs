//! What a threshold study found: the sweep rows, the explaining runs, each
//! mechanism's result, the assumption points, the paper's ordering and the
//! report that gathers them.

use super::spec::ThresholdStudy;
use super::tune::{Plateau, Tuned};
use crate::study::evaluate::EvalStatus;
use serde::{Deserialize, Serialize};

/// One threshold of the fine sweep, from its evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRow {
    /// rad
    pub threshold: f64,
    /// Of the nominal run: ok, limit, diverged, timeout or invalid.
    pub status: EvalStatus,
    /// Time the nominal run hit the hard limit, s.
    pub limit_time: Option<f64>,
    /// decay_rate_energy of the nominal run, 1/s (fitted over the span it ran).
    pub nominal: Option<f64>,
    /// Mean decay_rate_energy over the ensemble, 1/s; `None` when a member failed.
    pub robust: Option<f64>,
    /// Whether the nominal run and every member ended `ok`.
    pub feasible: bool,
    /// Least reach margin of the nominal run, m.
    pub min_reach_margin: Option<f64>,
    /// Arm-length ramps of the nominal run (its arm travel over the step).
    pub ramps: Option<f64>,
    /// Why it is infeasible, in words.
    pub reason: Option<String>,
}

impl SweepRow {
    /// The row of an evaluation at `threshold` with controller step `step`.
    pub fn from_evaluation(
        threshold: f64,
        e: &crate::study::evaluate::Evaluation,
        step: f64,
    ) -> SweepRow {
        let score = |n: &str| e.scores.get(n).copied().flatten();
        SweepRow {
            threshold,
            status: e.status,
            limit_time: e.limit_time,
            nominal: e.nominal,
            robust: e.robust,
            feasible: e.feasible,
            min_reach_margin: score("min_reach_margin"),
            ramps: score("l2_travel_m").map(|d| (d / step).round()),
            reason: e.reason.clone(),
        }
    }

    /// Whether the nominal run hit the hard limit.
    pub fn hit_limit(&self) -> bool {
        self.status == EvalStatus::Limit
    }
}

/// One run at a chosen threshold, with its energy audit: what explains a
/// decay rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExplainRun {
    /// Which threshold, e.g. "paper", "nominal optimum", "no control".
    pub label: String,
    /// rad; `None` for the run without control.
    pub threshold: Option<f64>,
    pub status: EvalStatus,
    /// 1/s
    pub decay_rate_energy: Option<f64>,
    pub ramps: usize,
    /// s
    pub first_ramp: Option<f64>,
    /// s
    pub last_ramp: Option<f64>,
    /// E(0), J
    pub initial_energy_j: f64,
    /// W_a, J
    pub actuator_work_j: f64,
    /// D_j, J
    pub joule_loss_j: f64,
    /// D_s, J
    pub structural_loss_j: f64,
    /// m
    pub min_reach_margin: f64,
    /// m
    pub final_l2: f64,
}

impl ExplainRun {
    pub fn from_summary(
        label: &str,
        threshold: Option<f64>,
        s: &crate::sim::Summary,
    ) -> ExplainRun {
        ExplainRun {
            label: label.into(),
            threshold,
            status: s.status.into(),
            decay_rate_energy: s.decay_rate_energy,
            ramps: s.ramp_starts.len(),
            first_ramp: s.ramp_starts.first().copied(),
            last_ramp: s.ramp_starts.last().copied(),
            initial_energy_j: s.initial_energy_j,
            actuator_work_j: s.actuator_work_j,
            joule_loss_j: s.joule_loss_j,
            structural_loss_j: s.structural_loss_j,
            min_reach_margin: s.min_reach_margin,
            final_l2: s.final_l2,
        }
    }
}

/// Everything found for one mechanism at the study's own assumptions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MechanismResult {
    pub name: String,
    pub case: String,
    /// The paper's threshold, rad.
    pub paper: f64,
    /// The nominal tuning (coarse sweep, then the bracketing search).
    pub nominal: Tuned,
    /// The robust tuning: the same on the ensemble mean.
    pub robust: Tuned,
    /// The fine sweep.
    pub sweep: Vec<SweepRow>,
    /// The nominal plateau over the sweep and the nominal tuning's samples.
    pub nominal_plateau: Option<Plateau>,
    /// The robust plateau over the sweep and the robust tuning's samples.
    pub robust_plateau: Option<Plateau>,
    /// Whether the tuning found the sweep's best level: its optimum is at or
    /// above the sweep's plateau level (nominal, robust).
    pub sweep_agrees: (bool, bool),
    /// The nominal and robust decay rates at the paper's threshold, 1/s.
    pub at_paper: (Option<f64>, Option<f64>),
    /// Runs at the paper's threshold, the optima and without control.
    pub explain: Vec<ExplainRun>,
}

impl MechanismResult {
    /// Sweep thresholds whose nominal run hit the hard limit, rad.
    pub fn limit_thresholds(&self) -> Vec<f64> {
        self.sweep
            .iter()
            .filter(|r| r.hit_limit())
            .map(|r| r.threshold)
            .collect()
    }

    /// Sweep thresholds with a nominal run that ended `ok` but an ensemble
    /// member that did not (most often: it hit the hard limit), rad.
    pub fn member_failures(&self) -> Vec<f64> {
        self.sweep
            .iter()
            .filter(|r| r.status.is_ok() && !r.feasible)
            .map(|r| r.threshold)
            .collect()
    }

    /// The decay rate without control, 1/s.
    pub fn uncontrolled(&self) -> Option<f64> {
        self.explain
            .iter()
            .find(|e| e.threshold.is_none())
            .and_then(|e| e.decay_rate_energy)
    }
}

/// The threshold tuned again at one value of one assumption.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AssumptionPoint {
    pub key: String,
    pub value: f64,
    pub mechanism: String,
    /// The nominal optimum and its plateau (over the tuning's samples).
    pub nominal: Option<Plateau>,
    /// The robust optimum and its plateau.
    pub robust: Option<Plateau>,
    /// The nominal decay rate at the paper's threshold, 1/s.
    pub at_paper: Option<f64>,
}

/// Whether one mechanism is tuned lower than another, three ways.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ordering {
    /// The mechanism the paper tuned lower, and the other.
    pub lower: String,
    pub higher: String,
    /// Nominal optima in that order.
    pub nominal: bool,
    /// Robust optima in that order.
    pub robust: bool,
    /// The lower one's whole nominal plateau below the other's.
    pub plateaus: bool,
}

/// The paper's ordering checked on two results: `a` is the mechanism the
/// paper tuned lower.
pub fn ordering(
    lower: &str,
    higher: &str,
    a: (Option<Plateau>, Option<Plateau>),
    b: (Option<Plateau>, Option<Plateau>),
) -> Ordering {
    let lt = |x: Option<Plateau>, y: Option<Plateau>| matches!((x, y), (Some(x), Some(y)) if x.at < y.at);
    Ordering {
        lower: lower.into(),
        higher: higher.into(),
        nominal: lt(a.0, b.0),
        robust: lt(a.1, b.1),
        plateaus: matches!((a.0, b.0), (Some(x), Some(y)) if x.hi < y.lo),
    }
}

/// The paper's ordering over a study's mechanisms: the pair with the
/// lowest and the highest paper threshold; `None` with fewer than two.
pub fn paper_ordering(
    entries: &[(String, f64, Option<Plateau>, Option<Plateau>)],
) -> Option<Ordering> {
    let lo = entries.iter().min_by(|a, b| a.1.total_cmp(&b.1))?;
    let hi = entries.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
    (lo.0 != hi.0).then(|| ordering(&lo.0, &hi.0, (lo.2, lo.3), (hi.2, hi.3)))
}

/// The whole result of `vamp thresholds`, as `thresholds.json` holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThresholdReport {
    pub study: ThresholdStudy,
    pub mechanisms: Vec<MechanismResult>,
    pub assumptions: Vec<AssumptionPoint>,
    /// The paper's ordering at the study's assumptions.
    pub ordering: Option<Ordering>,
    /// The paper's ordering at each assumption value: (key, value, ordering).
    pub ordering_by_assumption: Vec<(String, f64, Option<Ordering>)>,
    /// MODEL.md's value of each assumption (on the first mechanism's model).
    pub assumption_defaults: Vec<(String, Option<f64>)>,
    /// Simulated time of each run, s.
    pub duration_s: f64,
    /// Of this invocation, s.
    pub wall_time_s: f64,
    /// Over every invocation on the output folder.
    pub timing: Timing,
    pub threads: usize,
    pub evaluations: usize,
    /// Evaluations answered from the journal or an identical request.
    pub reused: usize,
    pub simulations: usize,
}

/// The cost of a study over every invocation that worked on its output
/// folder (a first run, then any `--resume`), as `timing.json` keeps it.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Timing {
    /// Wall time summed over the invocations, s.
    pub wall_time_s: f64,
    /// Simulations run, summed over the invocations.
    pub simulations: usize,
    pub invocations: usize,
}

impl Timing {
    /// This invocation added to the earlier ones.
    pub fn add(self, wall_time_s: f64, simulations: usize) -> Timing {
        Timing {
            wall_time_s: self.wall_time_s + wall_time_s,
            simulations: self.simulations + simulations,
            invocations: self.invocations + 1,
        }
    }

    /// "Wall time ... s on T threads ..." for a README.
    pub fn text(&self, this_wall: f64, threads: usize, what: &str) -> String {
        let mut s = format!(
            "Wall time {:.1} s on {threads} threads, {} {what}",
            self.wall_time_s, self.simulations
        );
        if self.invocations > 1 {
            s.push_str(&format!(
                ", over {} invocations (the last, {:.1} s, answered what it could from the journal)",
                self.invocations, this_wall
            ));
        }
        s
    }
}
