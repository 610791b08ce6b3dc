//! Study files: the base design, the variables with their bounds, the
//! objective (nominal or robust), constraints, the optimiser and the budget.
//!
//! A study is a TOML file (see `studies/`); unknown keys are rejected with
//! their full path, and every value is checked with the key named.

use crate::cases;
use crate::config::{ConfigError, Model};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `[study]`: name, seed and evaluation budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyInfo {
    pub name: String,
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Number of design evaluations (each may run several simulations).
    #[serde(default = "default_budget")]
    pub budget: usize,
}

fn default_seed() -> u64 {
    1
}
fn default_budget() -> usize {
    200
}

/// `[base]`: the design the variables are applied to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Base {
    /// A built-in case name.
    pub case: Option<String>,
    /// A model file, relative to the study file.
    pub model: Option<PathBuf>,
    /// Overrides `KEY=VALUE` applied last.
    #[serde(default)]
    pub set: Vec<String>,
}

/// `[[variable]]`: one MODEL.md key searched between bounds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variable {
    pub key: String,
    pub min: f64,
    pub max: f64,
    /// Search in log space (for scale parameters such as a resistance).
    #[serde(default)]
    pub log: bool,
}

impl Variable {
    /// The physical value at unit coordinate `u` in [0, 1].
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        if self.log {
            (self.min.ln() + u * (self.max.ln() - self.min.ln())).exp()
        } else {
            self.min + u * (self.max - self.min)
        }
    }

    /// The unit coordinate of a physical value.
    pub fn unit(&self, v: f64) -> f64 {
        let u = if self.log {
            (v.ln() - self.min.ln()) / (self.max.ln() - self.min.ln())
        } else {
            (v - self.min) / (self.max - self.min)
        };
        u.clamp(0.0, 1.0)
    }
}

/// Which sense the objective is optimised in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sense {
    Maximise,
    Minimise,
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

/// `[objective]`: the score optimised and its robust form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Objective {
    #[serde(default = "default_score")]
    pub score: String,
    #[serde(default = "default_sense")]
    pub sense: Sense,
    /// Default: "mean" when a controller key is a variable, else "none".
    pub robust: Option<Robust>,
    /// Quantile of the ensemble for `robust = "quantile"`.
    #[serde(default = "default_quantile")]
    pub quantile: f64,
    /// Factors on `initial.w_attach`, one ensemble member each (cycled if
    /// `members` is larger).
    #[serde(default = "default_factors")]
    pub amplitude_factors: Vec<f64>,
    /// Relative jitter of every variable, uniform in [-jitter, +jitter].
    #[serde(default = "default_jitter")]
    pub jitter: f64,
    /// Ensemble size; default: the number of amplitude factors.
    pub members: Option<usize>,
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
            robust: None,
            quantile: default_quantile(),
            amplitude_factors: default_factors(),
            jitter: default_jitter(),
            members: None,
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
}

/// Which optimiser drives the study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Particle swarm, each swarm's evaluations in parallel.
    ParticleSwarm,
    /// Nelder-Mead from several starts, the starts in parallel.
    NelderMead,
    /// Brent's bracketing method (one variable).
    Brent,
    /// Golden-section search (one variable).
    GoldenSection,
}

/// `[optimiser]`: the method and its settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Optimiser {
    #[serde(default = "default_method")]
    pub method: Method,
    /// Particles of the swarm.
    #[serde(default = "default_particles")]
    pub particles: usize,
    /// Nelder-Mead starts.
    #[serde(default = "default_starts")]
    pub starts: usize,
    /// Convergence tolerance in unit coordinates (Nelder-Mead, Brent, golden section).
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
}

fn default_method() -> Method {
    Method::ParticleSwarm
}
fn default_particles() -> usize {
    16
}
fn default_starts() -> usize {
    4
}
fn default_tolerance() -> f64 {
    1e-4
}

impl Default for Optimiser {
    fn default() -> Self {
        Optimiser {
            method: default_method(),
            particles: default_particles(),
            starts: default_starts(),
            tolerance: default_tolerance(),
        }
    }
}

impl Optimiser {
    /// Check the settings for a search over `dims` variables.
    pub fn validate(&self, dims: usize) -> Result<(), ConfigError> {
        if matches!(self.method, Method::Brent | Method::GoldenSection) && dims != 1 {
            return Err(bad(
                "optimiser.method",
                format!("{:?}", self.method),
                format!("is for one variable; this study has {dims}"),
            ));
        }
        if self.particles < 2 {
            return Err(bad(
                "optimiser.particles",
                self.particles,
                "must be at least 2",
            ));
        }
        if self.starts < 1 {
            return Err(bad("optimiser.starts", self.starts, "must be at least 1"));
        }
        if !(self.tolerance > 0.0 && self.tolerance < 0.5) {
            return Err(bad(
                "optimiser.tolerance",
                self.tolerance,
                "must be in (0, 0.5)",
            ));
        }
        Ok(())
    }
}

/// `[evaluation]`: limits and the infeasibility rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvaluationSettings {
    /// Wall-clock limit of one simulation, s; a run past it is a failure.
    #[serde(default = "default_wall")]
    pub wall_limit_s: f64,
    /// Cost of an infeasible design before its violation is added (see `study::evaluate`).
    #[serde(default)]
    pub penalty: f64,
}

fn default_wall() -> f64 {
    60.0
}

impl Default for EvaluationSettings {
    fn default() -> Self {
        EvaluationSettings {
            wall_limit_s: default_wall(),
            penalty: 0.0,
        }
    }
}

/// A whole study file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    pub study: StudyInfo,
    #[serde(default)]
    pub base: Base,
    #[serde(rename = "variable")]
    pub variables: Vec<Variable>,
    #[serde(default)]
    pub objective: Objective,
    #[serde(default, rename = "constraint")]
    pub constraints: Vec<Constraint>,
    #[serde(default)]
    pub optimiser: Optimiser,
    #[serde(default)]
    pub evaluation: EvaluationSettings,
    /// `[sensitivity]`: the settings of `vamp sensitivity`.
    #[serde(default)]
    pub sensitivity: Option<super::sensitivity::SensitivitySettings>,
}

/// Scores a study can optimise or constrain, with their units.
pub const SCORES: [(&str, &str); 16] = [
    ("decay_rate_energy", "1/s"),
    ("decay_rate_envelope", "1/s"),
    ("settling_time", "s"),
    ("min_reach_margin", "m"),
    ("final_l2", "m"),
    ("peak_current_a", "A"),
    ("rms_current_a", "A"),
    ("peak_generator_power_w", "W"),
    ("peak_joint_speed_rad_s", "rad/s"),
    ("actuator_work_j", "J"),
    ("peak_actuator_power_w", "W"),
    ("friction_loss_j", "J"),
    ("excitation_work_j", "J"),
    ("steady_amplitude_m", "m"),
    ("l2_travel_m", "m"),
    ("energy_audit_residual", "1"),
];

fn bad(key: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> ConfigError {
    ConfigError::OutOfRange {
        key: key.to_string(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

fn check_score(key: &str, name: &str) -> Result<(), ConfigError> {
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

impl StudySpec {
    /// Parse a study from TOML text.
    pub fn from_toml_str(text: &str) -> Result<StudySpec, ConfigError> {
        crate::config::from_toml_str(text)
    }

    /// Whether any variable is a controller setting (robust objective by default).
    pub fn has_controller_variable(&self) -> bool {
        self.variables
            .iter()
            .any(|v| v.key.starts_with("controller."))
    }

    /// The robust mode in force.
    pub fn robust(&self) -> Robust {
        self.objective
            .robust
            .unwrap_or(if self.has_controller_variable() {
                Robust::Mean
            } else {
                Robust::None
            })
    }

    /// Ensemble size in force (0 without a robust objective).
    pub fn members(&self) -> usize {
        match self.robust() {
            Robust::None => 0,
            _ => self
                .objective
                .members
                .unwrap_or(self.objective.amplitude_factors.len()),
        }
    }

    /// Check the study's own values; the base model is checked when resolved.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.study.budget < 1 {
            return Err(bad("study.budget", self.study.budget, "must be at least 1"));
        }
        validate_variables(&self.variables, "study")?;
        check_score("objective.score", &self.objective.score)?;
        let o = &self.objective;
        if !(o.quantile > 0.0 && o.quantile < 1.0) {
            return Err(bad("objective.quantile", o.quantile, "must be in (0, 1)"));
        }
        if o.amplitude_factors.is_empty() || o.amplitude_factors.iter().any(|f| !(*f > 0.0)) {
            return Err(bad(
                "objective.amplitude_factors",
                format!("{:?}", o.amplitude_factors),
                "must be a non-empty list of positive factors",
            ));
        }
        if !(o.jitter >= 0.0 && o.jitter < 0.5) {
            return Err(bad("objective.jitter", o.jitter, "must be in [0, 0.5)"));
        }
        if self.robust() != Robust::None && self.members() < 1 {
            return Err(bad("objective.members", 0, "must be at least 1"));
        }
        for (i, c) in self.constraints.iter().enumerate() {
            check_score(&format!("constraint[{i}].score"), &c.score)?;
            if c.min.is_none() && c.max.is_none() {
                return Err(bad(
                    &format!("constraint[{i}]"),
                    &c.score,
                    "needs min or max",
                ));
            }
        }
        self.optimiser.validate(self.variables.len())?;
        if !(self.evaluation.wall_limit_s > 0.0) {
            return Err(bad(
                "evaluation.wall_limit_s",
                self.evaluation.wall_limit_s,
                "must be > 0 s",
            ));
        }
        if !self.evaluation.penalty.is_finite() {
            return Err(bad(
                "evaluation.penalty",
                self.evaluation.penalty,
                "must be finite",
            ));
        }
        Ok(())
    }

    /// The base model: MODEL.md defaults, the case, the model file (relative
    /// to `dir`), then the overrides. Checks that every variable is a model key.
    pub fn base_model(&self, dir: &Path) -> anyhow::Result<Model> {
        let mut model = match &self.base.case {
            Some(name) => cases::case(name)?,
            None => Model::default(),
        };
        if let Some(file) = &self.base.model {
            model = crate::cli::overlay_file(&model, &dir.join(file))?;
        }
        let model = model.with_overrides(&self.base.set)?;
        model.validate()?;
        for v in &self.variables {
            let probe = format!("{}={}", v.key, v.value(0.5));
            model.with_overrides(&[probe]).map_err(|e| {
                anyhow::anyhow!("variable `{}` is not a usable model key: {e}", v.key)
            })?;
        }
        Ok(model)
    }
}

/// Check a list of `[[variable]]`s: at least one, finite bounds with
/// min < max, positive bounds on a log scale, no key twice.
pub fn validate_variables(variables: &[Variable], what: &str) -> Result<(), ConfigError> {
    if variables.is_empty() {
        return Err(bad(
            "variable",
            "none",
            format!("a {what} needs at least one [[variable]]"),
        ));
    }
    for (i, v) in variables.iter().enumerate() {
        let k = format!("variable[{i}] ({})", v.key);
        if !(v.min.is_finite() && v.max.is_finite() && v.min < v.max) {
            return Err(bad(
                &format!("{k}.min/max"),
                format!("[{}, {}]", v.min, v.max),
                "must be finite with min < max",
            ));
        }
        if v.log && v.min <= 0.0 {
            return Err(bad(
                &format!("{k}.min"),
                v.min,
                "must be > 0 for a log-scaled variable",
            ));
        }
        if variables[..i].iter().any(|w| w.key == v.key) {
            return Err(bad(&k, &v.key, "appears twice"));
        }
    }
    Ok(())
}

/// Read and check a study file.
pub fn load(path: &Path) -> anyhow::Result<(StudySpec, Model)> {
    use anyhow::Context;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read study file {}", path.display()))?;
    let spec = StudySpec::from_toml_str(&text)
        .with_context(|| format!("in study file {}", path.display()))?;
    spec.validate()
        .with_context(|| format!("in study file {}", path.display()))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let base = spec
        .base_model(dir)
        .with_context(|| format!("in study file {}", path.display()))?;
    Ok((spec, base))
}
