//! What an evaluation leaves: its status, the journal's record of it, the
//! ensemble's members and the study's view of a record.

use crate::sim::Status;
use crate::study::space::Level;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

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

impl crate::study::memo::Simulated for Evaluation {
    fn simulations(&self) -> usize {
        self.simulations
    }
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

impl Evaluation {
    /// Why it has no objective, in words: its reason, or else how it ended.
    pub fn why_not(&self) -> String {
        self.reason
            .clone()
            .unwrap_or_else(|| format!("its evaluation ended {}", self.status.as_str()))
    }
}

#[cfg(test)]
impl Evaluation {
    /// An evaluation that ended `ok`, with this objective (feasible when it
    /// has one) and reason, and nothing else: for tests of the words built
    /// from evaluations.
    pub(crate) fn stub(objective: Option<f64>, reason: Option<&str>) -> Evaluation {
        Evaluation {
            key: String::new(),
            values: vec![],
            levels: vec![],
            status: EvalStatus::Ok,
            reason: reason.map(str::to_string),
            feasible: objective.is_some(),
            objective,
            nominal: objective,
            robust: objective,
            objectives: vec![],
            scores: Default::default(),
            limit_time: None,
            cost: 0.0,
            simulations: 0,
            wall_time_s: 0.0,
        }
    }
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
/// request order (`stream`: a Nelder-Mead start, 0 otherwise) and whether
/// it was answered without simulating (from the journal, or an identical
/// design requested earlier in this run).
pub type Record = crate::study::memo::Tagged<Evaluation>;

/// What failed among a study's records: the infeasible designs, and the
/// evaluations that ran out of the wall-clock limit (not results: a resume
/// runs them again).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Failures {
    pub infeasible: usize,
    pub timeouts: usize,
}

impl Failures {
    /// The failures among `records`.
    pub fn of<'r>(records: impl IntoIterator<Item = &'r Record>) -> Failures {
        records
            .into_iter()
            .fold(Failures::default(), |f, r| Failures {
                infeasible: f.infeasible + usize::from(!r.eval.feasible),
                timeouts: f.timeouts + usize::from(r.eval.status == EvalStatus::Timeout),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(status: EvalStatus, feasible: bool) -> Record {
        let eval = Evaluation {
            key: String::new(),
            values: vec![],
            levels: vec![],
            status,
            reason: None,
            feasible,
            objective: None,
            nominal: None,
            robust: None,
            objectives: vec![],
            scores: BTreeMap::new(),
            limit_time: None,
            cost: 0.0,
            simulations: 1,
            wall_time_s: 0.0,
        };
        Record {
            stream: 0,
            seq: 0,
            eval,
            reused: false,
        }
    }

    #[test]
    fn failures_count_the_infeasible_designs_and_the_timeouts_apart() {
        let records = [
            record(EvalStatus::Ok, true),
            record(EvalStatus::Limit, false),
            record(EvalStatus::Timeout, false),
            record(EvalStatus::Ok, false),
            record(EvalStatus::Timeout, false),
        ];
        assert_eq!(
            Failures::of(&records),
            Failures {
                infeasible: 4,
                timeouts: 2
            }
        );
        assert_eq!(Failures::of(&[]), Failures::default());
    }
}
