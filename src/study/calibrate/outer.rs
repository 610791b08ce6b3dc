//! One outer point of the calibration: each mechanism's fit, the whole
//! set's evaluation (as its own journal keeps it), and the record of a request.

use super::claims::ClaimCheck;
use crate::study::thresholds::Plateau;
use serde::{Deserialize, Serialize};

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

impl crate::study::journal::Entry for OuterEval {
    fn key(&self) -> &str {
        &self.key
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
