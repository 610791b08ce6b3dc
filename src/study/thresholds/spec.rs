//! The study file of `vamp thresholds`: the mechanisms, the tuning, the
//! robust ensemble, the fine sweep and the assumptions, their validation,
//! and the one-variable inner study an evaluator tunes through.

use crate::cases;
use crate::config::{bad, ConfigError, ControllerKind, Model};
use crate::study::spec::{
    check_amplitude_factors, check_jitter, in_file, read_file, Base, EvaluationSettings, Method,
    Objective, Optimiser, Robust, Sense, StudyInfo, StudySpec, Variable,
};

use serde::{Deserialize, Serialize};
use std::path::Path;

/// The model key that is tuned.
pub const THRESHOLD_KEY: &str = "controller.threshold";

/// What the bracketing search is told for an infeasible threshold: worse
/// than any run whose maximised decay rate is positive, or zero.
pub const INFEASIBLE_COST: f64 = 1.0;

/// `[study]` of a threshold study: its name and seed (of the robust ensemble
/// and the bracketing search).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThresholdInfo {
    pub name: String,
    #[serde(default = "default_seed")]
    pub seed: u64,
}

fn default_seed() -> u64 {
    1
}

/// `[[mechanism]]`: one controlled case whose threshold is tuned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MechanismEntry {
    /// A short label, e.g. "inertia-free".
    pub name: String,
    /// A built-in case with `controller.kind = "range-threshold"`.
    pub case: String,
    /// The threshold the paper reports, rad.
    pub paper: f64,
    /// Extra overrides for this mechanism only, applied after `base.set`.
    #[serde(default)]
    pub set: Vec<String>,
}

/// `[tuning]`: the inner 1-D tuning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tuning {
    /// Least threshold searched, rad.
    #[serde(default = "default_min")]
    pub min: f64,
    /// Largest threshold searched, rad.
    #[serde(default = "default_max")]
    pub max: f64,
    /// Points of the coarse sweep (the ends included).
    #[serde(default = "default_coarse")]
    pub coarse: usize,
    /// Evaluations of the bracketing search inside the best bracket.
    #[serde(default = "default_tune_budget")]
    pub budget: usize,
    /// "brent" or "golden-section".
    #[serde(default = "default_tune_method")]
    pub method: Method,
    /// Tolerance of the bracketing search, as a fraction of the bracket.
    #[serde(default = "default_tune_tolerance")]
    pub tolerance: f64,
    /// Relative tolerance that defines the plateau (see the module docs).
    #[serde(default = "default_plateau")]
    pub plateau: f64,
}

fn default_min() -> f64 {
    0.01
}
fn default_max() -> f64 {
    0.5
}
fn default_coarse() -> usize {
    25
}
fn default_tune_budget() -> usize {
    16
}
fn default_tune_method() -> Method {
    Method::Brent
}
fn default_tune_tolerance() -> f64 {
    1e-3
}
fn default_plateau() -> f64 {
    0.01
}

impl Default for Tuning {
    fn default() -> Self {
        Tuning {
            min: default_min(),
            max: default_max(),
            coarse: default_coarse(),
            budget: default_tune_budget(),
            method: default_tune_method(),
            tolerance: default_tune_tolerance(),
            plateau: default_plateau(),
        }
    }
}

/// `[robust]`: the ensemble of the robust optimum (the [`Evaluator`](crate::study::evaluate::Evaluator)'s:
/// `initial.w_attach` scaled by each factor, the threshold jittered).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobustSettings {
    #[serde(default = "default_factors")]
    pub amplitude_factors: Vec<f64>,
    /// Relative jitter of the threshold, uniform in [-jitter, +jitter].
    #[serde(default = "default_jitter")]
    pub jitter: f64,
    /// Ensemble size; default: the number of amplitude factors.
    pub members: Option<usize>,
}

fn default_factors() -> Vec<f64> {
    vec![0.9, 0.95, 1.0, 1.05, 1.1]
}
fn default_jitter() -> f64 {
    0.01
}

impl Default for RobustSettings {
    fn default() -> Self {
        RobustSettings {
            amplitude_factors: default_factors(),
            jitter: default_jitter(),
            members: None,
        }
    }
}

/// `[sweep]`: the fine sweep that checks the tuning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// Evenly spaced thresholds, the ends included.
    #[serde(default = "default_sweep_points")]
    pub points: usize,
    /// Default: `tuning.min`.
    pub min: Option<f64>,
    /// Default: `tuning.max`.
    pub max: Option<f64>,
}

fn default_sweep_points() -> usize {
    197
}

impl Default for Sweep {
    fn default() -> Self {
        Sweep {
            points: default_sweep_points(),
            min: None,
            max: None,
        }
    }
}

/// `[[assumption]]`: an assumed parameter of MODEL.md, and the values at
/// which the threshold is tuned again.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Assumption {
    pub key: String,
    pub values: Vec<f64>,
    /// Axis label with the unit, e.g. "k_phi (V s/rad)"; default: the key.
    pub label: Option<String>,
}

/// A whole `vamp thresholds` study file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThresholdStudy {
    pub study: ThresholdInfo,
    /// Overrides common to every mechanism (`base.case` and `base.model` are
    /// not used: each mechanism names its case).
    #[serde(default)]
    pub base: Base,
    #[serde(rename = "mechanism")]
    pub mechanisms: Vec<MechanismEntry>,
    #[serde(default)]
    pub tuning: Tuning,
    #[serde(default)]
    pub robust: RobustSettings,
    #[serde(default)]
    pub sweep: Sweep,
    #[serde(default, rename = "assumption")]
    pub assumptions: Vec<Assumption>,
    #[serde(default)]
    pub evaluation: EvaluationSettings,
}

/// Parse TOML text into a study type, naming the key of any error.
pub(crate) fn parse_toml<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, ConfigError> {
    crate::config::from_toml_str(text)
}

impl Tuning {
    /// Check the settings; `key` is the section's name.
    pub fn validate(&self, key: &str) -> Result<(), ConfigError> {
        if !(self.min.is_finite() && self.max.is_finite() && 0.0 < self.min && self.min < self.max)
        {
            return Err(bad(
                &format!("{key}.min/max"),
                format!("[{}, {}]", self.min, self.max),
                "must be finite with 0 < min < max (rad)",
            ));
        }
        crate::config::check_count(&format!("{key}.coarse"), self.coarse, 3)?;
        if !matches!(self.method, Method::Brent | Method::GoldenSection) {
            return Err(bad(
                &format!("{key}.method"),
                format!("{:?}", self.method),
                "must be \"brent\" or \"golden-section\"",
            ));
        }
        if !(self.tolerance > 0.0 && self.tolerance < 0.5) {
            return Err(bad(
                &format!("{key}.tolerance"),
                self.tolerance,
                "must be in (0, 0.5)",
            ));
        }
        if !(self.plateau >= 0.0 && self.plateau < 0.5) {
            return Err(bad(
                &format!("{key}.plateau"),
                self.plateau,
                "must be in [0, 0.5)",
            ));
        }
        Ok(())
    }

    /// The coarse grid.
    pub fn grid(&self) -> Vec<f64> {
        linspace(self.min, self.max, self.coarse)
    }
}

impl RobustSettings {
    /// Ensemble size in force.
    pub fn members(&self) -> usize {
        self.members.unwrap_or(self.amplitude_factors.len())
    }

    pub fn validate(&self) -> Result<(), ConfigError> {
        check_amplitude_factors("robust.amplitude_factors", &self.amplitude_factors)?;
        check_jitter("robust.jitter", self.jitter)?;
        crate::config::check_count("robust.members", self.members(), 1)?;
        Ok(())
    }
}

/// Check the `[[mechanism]]` entries and build each one's base model:
/// the case, then `base.set`, then the entry's own `set`.
pub(crate) fn mechanism_models(
    mechanisms: &[MechanismEntry],
    base: &Base,
) -> Result<Vec<Model>, ConfigError> {
    if mechanisms.is_empty() {
        return Err(bad(
            "mechanism",
            "none",
            "a study needs at least one [[mechanism]]",
        ));
    }
    if base.case.is_some() || base.model.is_some() {
        return Err(bad(
            "base.case/base.model",
            "set",
            "are not used here: each [[mechanism]] names its case; use base.set",
        ));
    }
    let mut models = Vec::new();
    for (i, m) in mechanisms.iter().enumerate() {
        let k = format!("mechanism[{i}]");
        if mechanisms[..i].iter().any(|o| o.name == m.name) {
            return Err(bad(&format!("{k}.name"), &m.name, "appears twice"));
        }
        if !(m.paper.is_finite() && m.paper > 0.0) {
            return Err(bad(&format!("{k}.paper"), m.paper, "must be > 0 rad"));
        }
        let model = cases::case(&m.case)
            .map_err(|e| bad(&format!("{k}.case"), &m.case, e.to_string()))?
            .with_overrides(&base.set)
            .and_then(|b| b.with_overrides(&m.set))
            .map_err(|e| ConfigError::Parse(format!("{k} ({}): {e}", m.name)))?;
        model
            .validate()
            .map_err(|e| ConfigError::Parse(format!("{k} ({}): {e}", m.name)))?;
        if model.controller.kind != ControllerKind::RangeThreshold {
            return Err(bad(
                &format!("{k}.case"),
                &m.case,
                "must have controller.kind = \"range-threshold\" (the threshold does nothing otherwise)",
            ));
        }
        models.push(model);
    }
    Ok(models)
}

/// Check that a key takes a value on a model.
pub(crate) fn check_key(model: &Model, key: &str, value: f64, at: &str) -> Result<(), ConfigError> {
    model
        .with_number(key, value)
        .and_then(|m| m.validate())
        .map_err(|e| {
            bad(
                at,
                key,
                format!("is not a usable model key at {value}: {e}"),
            )
        })
}

impl ThresholdStudy {
    pub fn from_toml_str(text: &str) -> Result<ThresholdStudy, ConfigError> {
        parse_toml(text)
    }

    /// The fine sweep's range.
    pub fn sweep_range(&self) -> (f64, f64) {
        (
            self.sweep.min.unwrap_or(self.tuning.min),
            self.sweep.max.unwrap_or(self.tuning.max),
        )
    }

    /// The fine sweep's thresholds.
    pub fn sweep_grid(&self) -> Vec<f64> {
        let (a, b) = self.sweep_range();
        linspace(a, b, self.sweep.points)
    }

    /// Check every value; returns each mechanism's base model.
    pub fn validate(&self) -> Result<Vec<Model>, ConfigError> {
        self.tuning.validate("tuning")?;
        self.robust.validate()?;
        let (a, b) = self.sweep_range();
        if !(a.is_finite() && b.is_finite() && 0.0 < a && a < b) {
            return Err(bad(
                "sweep.min/max",
                format!("[{a}, {b}]"),
                "must be finite with 0 < min < max (rad)",
            ));
        }
        crate::config::check_count("sweep.points", self.sweep.points, 2)?;
        if self.evaluation.wall_limit_s.is_nan() || self.evaluation.wall_limit_s <= 0.0 {
            return Err(bad(
                "evaluation.wall_limit_s",
                self.evaluation.wall_limit_s,
                "must be > 0 s",
            ));
        }
        let models = mechanism_models(&self.mechanisms, &self.base)?;
        for (i, a) in self.assumptions.iter().enumerate() {
            let k = format!("assumption[{i}]");
            if a.key == THRESHOLD_KEY {
                return Err(bad(&format!("{k}.key"), &a.key, "is the tuned key itself"));
            }
            if a.values.is_empty() {
                return Err(bad(
                    &format!("{k}.values"),
                    "[]",
                    "needs at least one value",
                ));
            }
            for &v in &a.values {
                for m in &models {
                    check_key(m, &a.key, v, &format!("{k}.key"))?;
                }
            }
        }
        Ok(models)
    }

    /// Both thresholds' range: the variable bounds of the inner evaluations.
    pub fn bounds(&self) -> (f64, f64) {
        let (a, b) = self.sweep_range();
        (a.min(self.tuning.min), b.max(self.tuning.max))
    }
}

/// Read and check a threshold study; returns it with each mechanism's model.
pub fn load(path: &Path) -> anyhow::Result<(ThresholdStudy, Vec<Model>)> {
    use anyhow::Context;
    let spec = read_file(path, "study", ThresholdStudy::from_toml_str)?;
    let models = spec.validate().with_context(|| in_file("study", path))?;
    Ok((spec, models))
}

/// `n` evenly spaced values from `a` to `b`, the ends exact.
pub fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![a],
        _ => (0..n)
            .map(|k| {
                if k == n - 1 {
                    b
                } else {
                    a + (b - a) * k as f64 / (n - 1) as f64
                }
            })
            .collect(),
    }
}

/// The one-variable study an [`Evaluator`](crate::study::evaluate::Evaluator)
/// needs to evaluate thresholds in `[lo, hi]`: the decay rate maximised,
/// robust (the ensemble mean) when `robust` is given, no constraint beyond a
/// run that ends `ok`; every section this does not name takes its
/// documented default.
pub fn inner_spec(
    name: &str,
    seed: u64,
    (lo, hi): (f64, f64),
    robust: Option<&RobustSettings>,
    evaluation: &EvaluationSettings,
) -> Result<StudySpec, ConfigError> {
    let defaults = RobustSettings::default();
    let r = robust.unwrap_or(&defaults);
    let objective = Objective {
        score: "decay_rate_energy".into(),
        sense: Sense::Maximise,
        robust: Some(if robust.is_some() {
            Robust::Mean
        } else {
            Robust::None
        }),
        quantile: 0.25,
        amplitude_factors: r.amplitude_factors.clone(),
        jitter: r.jitter,
        members: robust.map(|r| r.members()),
        ..Objective::default()
    };
    let info = StudyInfo {
        name: name.to_string(),
        seed,
        budget: 1,
    };
    let spec = StudySpec::new(info, Base::default())
        .with_variables(vec![Variable::numeric(THRESHOLD_KEY, lo, hi, false)])
        .with_objective(objective)
        .with_optimiser(Optimiser {
            method: Method::Brent,
            ..Optimiser::default()
        })
        .with_evaluation(evaluation.clone());
    spec.validate()?;
    Ok(spec)
}
