//! `[objective]` and `[[constraint]]`: the score or scores sought, their
//! senses and robust form, and the scores a study may name.

use crate::config::{bad, ConfigError};
use serde::{Deserialize, Serialize};

/// Which sense the objective is optimised in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sense {
    Maximise,
    Minimise,
}

impl Sense {
    /// A value of a score in this sense as a minimiser sees it (negated
    /// when maximised), and back again: the map is its own inverse.
    pub fn flip(self, v: f64) -> f64 {
        match self {
            Sense::Maximise => -v,
            Sense::Minimise => v,
        }
    }

    /// Whether score `a` is strictly better than `b` in this sense.
    pub fn better(self, a: f64, b: f64) -> bool {
        match self {
            Sense::Maximise => a > b,
            Sense::Minimise => a < b,
        }
    }
}

/// How the ensemble of perturbed runs is summarised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Robust {
    /// The nominal design alone.
    None,
    /// The mean over the ensemble.
    Mean,
    /// A low quantile over the ensemble (`objective.quantile`).
    Quantile,
}

/// `[objective]`: the score optimised and its robust form; or, with
/// `scores` and `senses`, two or three scores whose trade-off front is sought.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Objective {
    #[serde(default = "default_score")]
    pub score: String,
    #[serde(default = "default_sense")]
    pub sense: Sense,
    /// Two or three scores of a multi-objective study (a Pareto front).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scores: Option<Vec<String>>,
    /// The sense of each of `scores`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub senses: Option<Vec<Sense>>,
    /// Reference point of the hypervolume, one value per score (default:
    /// the worst feasible value of each score on the front, widened by 10 %).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<Vec<f64>>,
    /// Default: "mean" when a controller key is a variable, else "none".
    pub robust: Option<Robust>,
    /// Quantile of the ensemble for `robust = "quantile"`.
    #[serde(default = "default_quantile")]
    pub quantile: f64,
    /// Factors on `initial.w_attach`, one ensemble member each (cycled if
    /// `members` is larger).
    #[serde(default = "default_factors")]
    pub amplitude_factors: Vec<f64>,
    /// Relative jitter of every variable, uniform in [-jitter, +jitter],
    /// unless the variable gives its own (`[[variable]] jitter`).
    #[serde(default = "default_jitter")]
    pub jitter: f64,
    /// Ensemble size; default: the number of amplitude factors.
    pub members: Option<usize>,
    /// One more member, for feasibility alone: the largest amplitude factor
    /// with each jittered variable at the end of its jitter that brings the
    /// mechanism nearer the hard limit at the start. It must end `ok` (and
    /// meet the constraints checked over the ensemble) and leaves the
    /// robust mean or quantile to the drawn members.
    #[serde(default, skip_serializing_if = "is_false")]
    pub worst_corner: bool,
}

fn is_false(v: &bool) -> bool {
    !*v
}

fn default_score() -> String {
    "decay_rate_energy".into()
}
fn default_sense() -> Sense {
    Sense::Maximise
}
fn default_quantile() -> f64 {
    0.25
}
fn default_factors() -> Vec<f64> {
    vec![0.9, 1.0, 1.1]
}
fn default_jitter() -> f64 {
    0.01
}

impl Default for Objective {
    fn default() -> Self {
        Objective {
            score: default_score(),
            sense: default_sense(),
            scores: None,
            senses: None,
            reference: None,
            robust: None,
            quantile: default_quantile(),
            amplitude_factors: default_factors(),
            jitter: default_jitter(),
            members: None,
            worst_corner: false,
        }
    }
}

/// `[[constraint]]`: a bound on another score (a run must also end `ok`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Constraint {
    pub score: String,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// Which runs of a robust design the bound holds on.
    #[serde(default, skip_serializing_if = "Over::is_nominal")]
    pub over: Over,
}

impl Constraint {
    /// Where a run's score `v` breaks the constraint: the violation (the
    /// shortfall relative to the bound's size, or 1 for a score the run
    /// does not define) and why in words; None where it holds. A run
    /// without a reach limit (the gear) meets a margin bound trivially.
    pub fn breach(&self, v: Option<f64>) -> Option<(f64, String)> {
        match v {
            Some(v) => self.shortfall(v),
            None if self.score == "min_reach_margin" => None,
            None => Some((1.0, format!("{} is undefined", self.score))),
        }
    }

    /// Where `v` breaks the bound: the shortfall relative to the bound's
    /// size, and the broken bound in words (None where `v` meets it).
    fn shortfall(&self, v: f64) -> Option<(f64, String)> {
        match (self.min, self.max) {
            (Some(lo), _) if v < lo => Some((
                (lo - v) / lo.abs().max(1e-12),
                format!("{} = {v:.6} < {lo}", self.score),
            )),
            (_, Some(hi)) if v > hi => Some((
                (v - hi) / hi.abs().max(1e-12),
                format!("{} = {v:.6} > {hi}", self.score),
            )),
            _ => None,
        }
    }
}

/// `constraint.over`: the runs of a design a constraint is checked on.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Over {
    /// The nominal run alone (the ensemble's members need only end `ok`).
    #[default]
    Nominal,
    /// The nominal run and every member of the robust ensemble: a member
    /// that breaks the bound fails like one that hits the hard limit.
    Ensemble,
}

impl Over {
    fn is_nominal(&self) -> bool {
        *self == Over::Nominal
    }
}

/// Scores a study can optimise or constrain, with their units.
pub const SCORES: [(&str, &str); crate::study::score::TABLE.len()] =
    crate::study::score::NAMES_AND_UNITS;

/// The amplitude factors of a robust ensemble: a non-empty list of finite
/// positive factors (`key` names the list).
pub fn check_amplitude_factors(key: &str, factors: &[f64]) -> Result<(), ConfigError> {
    if factors.is_empty() || factors.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
        return Err(bad(
            key,
            format!("{factors:?}"),
            "must be a non-empty list of finite positive factors",
        ));
    }
    Ok(())
}

/// A relative jitter of a robust ensemble: in [0, 0.5).
pub fn check_jitter(key: &str, jitter: f64) -> Result<(), ConfigError> {
    if !(0.0..0.5).contains(&jitter) {
        return Err(bad(key, jitter, "must be in [0, 0.5)"));
    }
    Ok(())
}

pub(super) fn check_score(key: &str, name: &str) -> Result<(), ConfigError> {
    if SCORES.iter().any(|(s, _)| *s == name) {
        Ok(())
    } else {
        let names: Vec<&str> = SCORES.iter().map(|(s, _)| *s).collect();
        Err(bad(
            key,
            name,
            format!("must be one of {}", names.join(", ")),
        ))
    }
}
