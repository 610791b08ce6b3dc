//! One outer point of the calibration: each mechanism's fit, the whole
//! set's evaluation as journaled, and the record of a request.

use super::claims::ClaimCheck;
use crate::study::evaluate::Evaluation;
use crate::study::thresholds::{MechanismEntry, Plateau};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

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
    /// Ok or invalid.
    pub status: crate::study::evaluate::EvalStatus,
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
            status: self.status,
            reason: self.reason.clone(),
            feasible: self.status.is_ok(),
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
            status: e.status,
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

/// An outer evaluation as the study saw it: its place in the request
/// order and whether the journal or an identical earlier request answered it.
pub type OuterRecord = crate::study::memo::Tagged<OuterEval>;

impl crate::study::memo::Simulated for OuterEval {
    fn simulations(&self) -> usize {
        self.simulations
    }
}
