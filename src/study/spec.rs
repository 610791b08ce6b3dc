//! Study files: the base design, the variables with their bounds, the
//! objective (nominal or robust), constraints, the optimiser and the budget.
//!
//! A study is a TOML file (see `studies/`); unknown keys are rejected with
//! their full path, and every value is checked with the key named.

use crate::cases;
use crate::config::{bad, ConfigError, Model};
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

/// `[[variable]]`: one MODEL.md key searched between bounds, over a list
/// of choices, or both (see [`super::space`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variable {
    pub key: String,
    /// Lower bound (numeric variables).
    #[serde(default = "nan", skip_serializing_if = "is_nan")]
    pub min: f64,
    /// Upper bound (numeric variables).
    #[serde(default = "nan", skip_serializing_if = "is_nan")]
    pub max: f64,
    /// Search in log space (for scale parameters such as a resistance).
    #[serde(default, skip_serializing_if = "is_false")]
    pub log: bool,
    /// Round to whole numbers (integer keys such as mechanism.attach_node).
    #[serde(default, skip_serializing_if = "is_false")]
    pub integer: bool,
    /// The values of a categorical variable; `"range"` stands for `[min, max]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub choices: Option<Vec<toml::Value>>,
    /// `KEY=VALUE`: the variable counts only where the categorical variable KEY is VALUE.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub when: Option<String>,
}

fn nan() -> f64 {
    f64::NAN
}
fn is_nan(v: &f64) -> bool {
    v.is_nan()
}
fn is_false(v: &bool) -> bool {
    !*v
}

impl Variable {
    /// A numeric variable between `min` and `max`.
    pub fn numeric(key: &str, min: f64, max: f64, log: bool) -> Variable {
        Variable {
            key: key.into(),
            min,
            max,
            log,
            integer: false,
            choices: None,
            when: None,
        }
    }

    /// The physical value at unit coordinate `u` in [0, 1] (rounded for an integer variable).
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let v = if self.log {
            (self.min.ln() + u * (self.max.ln() - self.min.ln())).exp()
        } else {
            self.min + u * (self.max - self.min)
        };
        if self.integer {
            v.round()
        } else {
            v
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
            scores: None,
            senses: None,
            reference: None,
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
    /// Mixed spaces: up to this many combinations of the categorical
    /// variables are searched one by one; more, by a relaxed swarm.
    #[serde(default = "default_max_combinations")]
    pub max_combinations: usize,
    /// Population of NSGA-II (multi-objective studies).
    #[serde(default = "default_population")]
    pub population: usize,
}

fn default_population() -> usize {
    40
}

fn default_max_combinations() -> usize {
    16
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
            max_combinations: default_max_combinations(),
            population: default_population(),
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
        if self.population < 4 {
            return Err(bad(
                "optimiser.population",
                self.population,
                "must be at least 4",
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
pub const SCORES: [(&str, &str); super::score::TABLE.len()] = super::score::NAMES_AND_UNITS;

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
        if let Some(scores) = &self.objective.scores {
            if !(2..=3).contains(&scores.len()) {
                return Err(bad(
                    "objective.scores",
                    format!("{scores:?}"),
                    "a trade-off front takes two or three scores",
                ));
            }
            for (i, s) in scores.iter().enumerate() {
                check_score(&format!("objective.scores[{i}]"), s)?;
                if scores[..i].contains(s) {
                    return Err(bad(&format!("objective.scores[{i}]"), s, "appears twice"));
                }
            }
            match &self.objective.senses {
                None => {
                    return Err(bad(
                        "objective.senses",
                        "missing",
                        format!(
                            "give one sense (\"maximise\" or \"minimise\") per score: {} scores",
                            scores.len()
                        ),
                    ))
                }
                Some(s) if s.len() != scores.len() => {
                    return Err(bad(
                        "objective.senses",
                        format!("{} senses", s.len()),
                        format!(
                            "conflicts with objective.scores: give one sense per score ({})",
                            scores.len()
                        ),
                    ))
                }
                _ => {}
            }
            if let Some(r) = &self.objective.reference {
                if r.len() != scores.len() || r.iter().any(|v| !v.is_finite()) {
                    return Err(bad(
                        "objective.reference",
                        format!("{r:?}"),
                        format!("must give one finite value per score ({})", scores.len()),
                    ));
                }
            }
        } else if self.objective.senses.is_some() || self.objective.reference.is_some() {
            return Err(bad(
                "objective.senses",
                "given",
                "senses and reference belong to a multi-objective study: give objective.scores too",
            ));
        }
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
        let mixed = self
            .variables
            .iter()
            .any(|v| v.is_categorical() || v.when.is_some());
        if mixed {
            // each combination's numeric subspace picks its own method (see study::mixed)
            let numeric = self.variables.iter().filter(|v| v.has_range()).count();
            let mut op = self.optimiser.clone();
            if matches!(op.method, Method::Brent | Method::GoldenSection) && numeric > 1 {
                op.method = Method::ParticleSwarm;
            }
            op.validate(numeric.max(1))?;
        } else {
            self.optimiser.validate(self.variables.len())?;
        }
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
            model = overlay_file(&model, &dir.join(file))?;
        }
        let model = model.with_overrides(&self.base.set)?;
        model.validate()?;
        super::space::Space::new(&self.variables, &model)?;
        for v in self.variables.iter().filter(|v| v.has_range()) {
            let probe = format!("{}={}", v.key, v.value(0.5));
            model.with_overrides(&[probe]).map_err(|e| {
                anyhow::anyhow!("variable `{}` is not a usable model key: {e}", v.key)
            })?;
        }
        Ok(model)
    }
}

/// Check that a study kind that samples a numeric box (sensitivity,
/// calibration) got only plain numeric variables.
pub fn require_numeric(variables: &[Variable], what: &str) -> Result<(), ConfigError> {
    for (i, v) in variables.iter().enumerate() {
        if v.is_categorical() || v.when.is_some() {
            return Err(bad(
                &format!("variable[{i}] ({})", v.key),
                if v.is_categorical() { "choices" } else { "when" },
                format!(
                    "a {what} samples a numeric box: give min and max only, and run one study per choice (vamp optimise handles categorical and conditional variables)"
                ),
            ));
        }
    }
    Ok(())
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
        if !v.has_range() {
            if !(v.min.is_nan() && v.max.is_nan()) {
                return Err(bad(
                    &format!("{k}.min/max"),
                    format!("[{}, {}]", v.min, v.max),
                    "a categorical variable takes bounds only with \"range\" among its choices",
                ));
            }
            if variables[..i].iter().any(|w| w.key == v.key) {
                return Err(bad(&k, &v.key, "appears twice"));
            }
            continue;
        }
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
    let spec = read_file(path, "study", StudySpec::from_toml_str)?;
    spec.validate().with_context(|| in_file("study", path))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let base = spec
        .base_model(dir)
        .with_context(|| in_file("study", path))?;
    Ok((spec, base))
}

/// Apply a model file's keys on top of `base`.
pub fn overlay_file(base: &Model, path: &Path) -> anyhow::Result<Model> {
    use anyhow::Context as _;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read model file {}", path.display()))?;
    let file: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| ConfigError::Parse(format!("{}: {e}", path.display())))?;
    base.overlay(file)
        .with_context(|| format!("in model file {}", path.display()))
}

/// Read and parse a study-like file (`kind`: "study" or "comparison"),
/// naming the file in any error.
pub fn read_file<T>(
    path: &Path,
    kind: &str,
    parse: impl FnOnce(&str) -> Result<T, ConfigError>,
) -> anyhow::Result<T> {
    use anyhow::Context as _;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read {kind} file {}", path.display()))?;
    parse(&text).with_context(|| in_file(kind, path))
}

/// The context of a problem found in a study-like file.
pub fn in_file(kind: &str, path: &Path) -> String {
    format!("in {kind} file {}", path.display())
}
