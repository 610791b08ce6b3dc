//! The study file of `vamp calibrate`: the assumed variables, how a set is
//! matched against the paper, the region around the best set, and the
//! costs of a set without a result.

use crate::cases::CASES;
use crate::config::{bad, ConfigError, Model};
use crate::study::spec::{
    in_file, read_file, Base, EvaluationSettings, Optimiser, StudyInfo, Variable,
};
use crate::study::thresholds::{
    check_key, mechanism_models, parse_toml, MechanismEntry, Tuning, THRESHOLD_KEY,
};
use serde::{Deserialize, Serialize};
use std::path::Path;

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
        crate::config::check_count("study.budget", self.study.budget, 1)?;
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
        crate::study::spec::validate_variables(&self.variables, "calibration")?;
        crate::study::spec::require_numeric(&self.variables, "calibration")?;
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
        crate::config::check_cap("region.points", self.region.points)?;
        crate::config::check_cap("region.sweep", self.region.sweep)?;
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
    let spec = read_file(path, "study", CalibrationStudy::from_toml_str)?;
    let models = spec.validate().with_context(|| in_file("study", path))?;
    Ok((spec, models))
}
