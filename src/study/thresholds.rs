//! Tuning the range-threshold controller's threshold, one mechanism at a
//! time: the study file of `vamp thresholds`, the plateau of a staircase
//! objective, and the inner 1-D tuning (a coarse sweep, then a bracketing
//! search inside the best bracket).
//!
//! The decay rate against the threshold is a staircase: a ramp starts at an
//! extremum whose swing is below the threshold, so the schedule of ramps, and
//! with it the run, changes only where the threshold crosses one of the
//! finitely many swings the run sees. Between those crossings the decay rate
//! is exactly constant; at a crossing it jumps, up or down. A "tuned
//! threshold" is therefore an interval, and this module reports it as one.
//!
//! **Plateau.** Given samples `(threshold, value)` of a maximised objective,
//! the optimum is the best sample (ties to the smallest threshold). The
//! near-optimal level is `best - rel * |best|` (`rel` = `tuning.plateau`,
//! 1 % by default). The plateau is the run of consecutive samples, in
//! threshold order, that contains the optimum and stays at or above that
//! level; an infeasible sample ends it. Its `lo` and `hi` are the outermost
//! samples in the run, so `hi - lo` is a lower bound of the true width; the
//! first samples outside (`outer_lo`, `outer_hi`) bound it from above. A
//! plateau that reaches the first or last sample is open on that side: it
//! may go on beyond the range searched.
//!
//! **Inner tuning.** `tuning.coarse` evenly spaced thresholds over
//! `[tuning.min, tuning.max]`, plus any extra thresholds asked for (the
//! paper's value), are evaluated in parallel; the bracket is the best
//! sample's two neighbours in threshold order; Brent's method (or golden
//! section) then spends `tuning.budget` evaluations inside it, through
//! [`optimise::minimise`]. Every sample counts for the optimum and the
//! plateau. An infeasible threshold (hard limit, failed run) costs
//! [`INFEASIBLE_COST`] in the bracketing search, worse than any decaying run.

use super::evaluate::Evaluator;
use super::optimise::{self, UnitCost};
use super::spec::{
    Base, EvaluationSettings, Method, Objective, Optimiser, Robust, Sense, StudyInfo, StudySpec,
    Variable,
};
use crate::cases;
use crate::config::{ConfigError, ControllerKind, Model};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Mutex;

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

/// `[robust]`: the ensemble of the robust optimum (the [`Evaluator`]'s:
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

pub(crate) fn bad(
    key: &str,
    value: impl std::fmt::Display,
    allowed: impl Into<String>,
) -> ConfigError {
    ConfigError::OutOfRange {
        key: key.to_string(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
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
        if self.coarse < 3 {
            return Err(bad(
                &format!("{key}.coarse"),
                self.coarse,
                "must be at least 3",
            ));
        }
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
        if self.amplitude_factors.is_empty()
            || self
                .amplitude_factors
                .iter()
                .any(|f| f.is_nan() || *f <= 0.0)
        {
            return Err(bad(
                "robust.amplitude_factors",
                format!("{:?}", self.amplitude_factors),
                "must be a non-empty list of positive factors",
            ));
        }
        if !(self.jitter >= 0.0 && self.jitter < 0.5) {
            return Err(bad("robust.jitter", self.jitter, "must be in [0, 0.5)"));
        }
        if self.members() < 1 {
            return Err(bad("robust.members", 0, "must be at least 1"));
        }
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
        .with_overrides(&[format!("{key}={value:?}")])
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
        if self.sweep.points < 2 {
            return Err(bad("sweep.points", self.sweep.points, "must be at least 2"));
        }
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
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read study file {}", path.display()))?;
    let spec = ThresholdStudy::from_toml_str(&text)
        .with_context(|| format!("in study file {}", path.display()))?;
    let models = spec
        .validate()
        .with_context(|| format!("in study file {}", path.display()))?;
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

/// The one-variable study an [`Evaluator`] needs to evaluate thresholds in
/// `[lo, hi]`: the decay rate maximised, robust (the ensemble mean) when
/// `robust` is given, no constraint beyond a run that ends `ok`. Built
/// through the study file's own format, so every section this does not name
/// takes its documented default.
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
    let value = |v: &dyn erased::Ser| v.to_value();
    let mut t = toml::Table::new();
    t.insert(
        "study".into(),
        value(&StudyInfo {
            name: name.to_string(),
            seed,
            budget: 1,
        })?,
    );
    t.insert(
        "variable".into(),
        toml::Value::Array(vec![value(&Variable::numeric(
            THRESHOLD_KEY,
            lo,
            hi,
            false,
        ))?]),
    );
    t.insert("objective".into(), value(&objective)?);
    t.insert(
        "optimiser".into(),
        value(&Optimiser {
            method: Method::Brent,
            ..Optimiser::default()
        })?,
    );
    t.insert("evaluation".into(), value(evaluation)?);
    let spec: StudySpec = toml::Value::Table(t)
        .try_into()
        .map_err(|e: toml::de::Error| ConfigError::Parse(format!("inner study: {e}")))?;
    spec.validate()?;
    Ok(spec)
}

/// Serialising the inner study's sections to TOML values.
mod erased {
    use crate::config::ConfigError;

    pub trait Ser {
        fn to_value(&self) -> Result<toml::Value, ConfigError>;
    }

    impl<T: serde::Serialize> Ser for T {
        fn to_value(&self) -> Result<toml::Value, ConfigError> {
            toml::Value::try_from(self).map_err(|e| ConfigError::Parse(format!("inner study: {e}")))
        }
    }
}

/// A maximised objective of the threshold, told which stream and request
/// number asks (so evaluations are ordered and journaled).
pub trait ThresholdObjective: Sync {
    /// The value at `threshold`; `None` when the threshold is infeasible.
    fn value(&self, stream: usize, seq: usize, threshold: f64) -> Option<f64>;
}

/// Which value of an [`Evaluator`]'s evaluation is tuned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Pick {
    /// The nominal run's decay rate (feasible when it ends `ok`).
    Nominal,
    /// The mean over the ensemble (feasible when the nominal run and every
    /// member end `ok`).
    Robust,
}

/// An [`Evaluator`] over `controller.threshold` seen as a [`ThresholdObjective`].
pub struct Picked<'e, 'a> {
    pub ev: &'e Evaluator<'a>,
    pub pick: Pick,
}

impl ThresholdObjective for Picked<'_, '_> {
    fn value(&self, stream: usize, seq: usize, threshold: f64) -> Option<f64> {
        let v = &self.ev.spec.variables[0];
        let e = self.ev.evaluate(stream, seq, &[v.unit(threshold)]);
        match self.pick {
            Pick::Nominal => (e.status == "ok").then_some(e.nominal).flatten(),
            Pick::Robust => e.feasible.then_some(e.robust).flatten(),
        }
    }
}

/// One sample of a threshold objective.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// rad
    pub threshold: f64,
    /// `None`: infeasible.
    pub value: Option<f64>,
}

/// The plateau around the optimum of a staircase (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Plateau {
    /// The best sample's threshold, rad (ties to the smallest).
    pub at: f64,
    /// Its value.
    pub value: f64,
    /// The near-optimal level, `value - rel * |value|`.
    pub level: f64,
    /// Outermost samples of the plateau, rad.
    pub lo: f64,
    pub hi: f64,
    /// `hi - lo`, rad: a lower bound of the width.
    pub width: f64,
    /// First samples outside the plateau, when there are any, rad.
    pub outer_lo: Option<f64>,
    pub outer_hi: Option<f64>,
    /// Samples on the plateau.
    pub samples: usize,
}

impl Plateau {
    /// The middle of the plateau, rad: the threshold farthest from its known edges.
    pub fn centre(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }

    /// Whether the plateau reaches the lowest sample (it may go on below).
    pub fn open_below(&self) -> bool {
        self.outer_lo.is_none()
    }

    /// Whether the plateau reaches the highest sample (it may go on above).
    pub fn open_above(&self) -> bool {
        self.outer_hi.is_none()
    }

    /// Whether a threshold lies on the plateau's sampled interval.
    pub fn contains(&self, t: f64) -> bool {
        self.lo <= t && t <= self.hi
    }

    /// Distance from a threshold to the plateau's sampled interval, rad.
    pub fn distance(&self, t: f64) -> f64 {
        (self.lo - t).max(t - self.hi).max(0.0)
    }
}

/// Samples sorted by threshold, one per threshold (the first kept).
fn sorted(points: &[Point]) -> Vec<Point> {
    let mut p: Vec<Point> = points
        .iter()
        .copied()
        .filter(|p| p.threshold.is_finite())
        .collect();
    p.sort_by(|a, b| a.threshold.total_cmp(&b.threshold));
    p.dedup_by(|b, a| a.threshold == b.threshold);
    p
}

/// The best feasible sample: largest value, ties to the smallest threshold.
pub fn best(points: &[Point]) -> Option<Point> {
    sorted(points)
        .into_iter()
        .filter(|p| p.value.is_some_and(f64::is_finite))
        .fold(None, |acc: Option<Point>, p| match acc {
            Some(a) if a.value >= p.value => Some(a),
            _ => Some(p),
        })
}

/// The plateau around the best sample at relative tolerance `rel`; `None`
/// when no sample is feasible.
pub fn plateau(points: &[Point], rel: f64) -> Option<Plateau> {
    let p = sorted(points);
    let b = best(&p)?;
    let value = b.value?;
    let level = value - rel * value.abs();
    let i = p.iter().position(|q| q.threshold == b.threshold)?;
    let on = |q: &Point| q.value.is_some_and(|v| v >= level);
    let mut lo = i;
    while lo > 0 && on(&p[lo - 1]) {
        lo -= 1;
    }
    let mut hi = i;
    while hi + 1 < p.len() && on(&p[hi + 1]) {
        hi += 1;
    }
    Some(Plateau {
        at: b.threshold,
        value,
        level,
        lo: p[lo].threshold,
        hi: p[hi].threshold,
        width: p[hi].threshold - p[lo].threshold,
        outer_lo: (lo > 0).then(|| p[lo - 1].threshold),
        outer_hi: (hi + 1 < p.len()).then(|| p[hi + 1].threshold),
        samples: hi - lo + 1,
    })
}

/// Distance from `t` to the nearest near-optimal sample (any sample at or
/// above the plateau's level, on the optimum's plateau or on another one of
/// the same height), rad; 0 when `t` itself is one.
pub fn distance_to_optimal(points: &[Point], rel: f64, t: f64) -> Option<f64> {
    let pl = plateau(points, rel)?;
    points
        .iter()
        .filter(|p| p.value.is_some_and(|v| v >= pl.level))
        .map(|p| (p.threshold - t).abs())
        .min_by(f64::total_cmp)
}

/// The outcome of one inner tuning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tuned {
    /// The bracket the search ran in, rad.
    pub bracket: (f64, f64),
    /// Every sample: the coarse sweep and the extras first (in that order),
    /// then the bracketing search's, in request order.
    pub samples: Vec<Point>,
    /// The optimum and its plateau over all samples; `None` when none is feasible.
    pub plateau: Option<Plateau>,
    /// Why the bracketing search stopped.
    pub stopped: String,
}

impl Tuned {
    /// The tuned threshold, rad.
    pub fn optimum(&self) -> Option<f64> {
        self.plateau.map(|p| p.at)
    }

    /// The sample at a threshold, if one was evaluated there.
    pub fn value_at(&self, t: f64) -> Option<Option<f64>> {
        self.samples
            .iter()
            .find(|p| p.threshold == t)
            .map(|p| p.value)
    }
}

/// The bracketing search's view of the objective: unit coordinate `u` in
/// `[0, 1]` is threshold `lo + u (hi - lo)`.
struct Bracketed<'o> {
    obj: &'o dyn ThresholdObjective,
    lo: f64,
    hi: f64,
    stream: usize,
    log: Mutex<Vec<(usize, Point)>>,
}

impl UnitCost for Bracketed<'_> {
    fn cost(&self, _stream: usize, seq: usize, unit: &[f64]) -> f64 {
        let t = self.lo + unit[0].clamp(0.0, 1.0) * (self.hi - self.lo);
        let value = self.obj.value(self.stream, seq, t);
        self.log.lock().expect("log lock").push((
            seq,
            Point {
                threshold: t,
                value,
            },
        ));
        match value {
            Some(v) if v.is_finite() => -v,
            _ => INFEASIBLE_COST,
        }
    }
}

/// Tune the threshold (see the module docs): the coarse sweep and `extra`
/// thresholds on stream `stream`, the bracketing search on `stream + 1`.
pub fn tune(
    obj: &dyn ThresholdObjective,
    s: &Tuning,
    extra: &[f64],
    seed: u64,
    stream: usize,
) -> Tuned {
    let mut xs = s.grid();
    xs.extend(extra.iter().copied().filter(|t| t.is_finite()));
    let values: Vec<Option<f64>> = xs
        .par_iter()
        .enumerate()
        .map(|(k, &t)| obj.value(stream, k, t))
        .collect();
    let mut samples: Vec<Point> = xs
        .iter()
        .zip(values)
        .map(|(&threshold, value)| Point { threshold, value })
        .collect();
    let ordered = sorted(&samples);
    let Some(b) = best(&ordered) else {
        return Tuned {
            bracket: (s.min, s.max),
            plateau: None,
            samples,
            stopped: "no feasible threshold in the coarse sweep".into(),
        };
    };
    let i = ordered
        .iter()
        .position(|p| p.threshold == b.threshold)
        .unwrap_or(0);
    let lo = ordered[i.saturating_sub(1)].threshold;
    let hi = ordered[(i + 1).min(ordered.len() - 1)].threshold;
    let stopped = if s.budget == 0 || hi <= lo {
        "no bracketing search (budget 0)".to_string()
    } else {
        let br = Bracketed {
            obj,
            lo,
            hi,
            stream: stream + 1,
            log: Mutex::new(Vec::new()),
        };
        let op = Optimiser {
            method: s.method,
            tolerance: s.tolerance,
            ..Optimiser::default()
        };
        let stops = optimise::minimise(&br, 1, &op, s.budget, seed);
        let mut log = br.log.into_inner().expect("log lock");
        log.sort_by_key(|(seq, _)| *seq);
        samples.extend(log.into_iter().map(|(_, p)| p));
        stops.join("; ")
    };
    Tuned {
        bracket: (lo, hi),
        plateau: plateau(&samples, s.plateau),
        samples,
        stopped,
    }
}

/// One threshold of the fine sweep, from its evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRow {
    /// rad
    pub threshold: f64,
    /// Of the nominal run: "ok", "limit", "diverged", "timeout" or "invalid".
    pub status: String,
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
    pub fn from_evaluation(threshold: f64, e: &super::evaluate::Evaluation, step: f64) -> SweepRow {
        let score = |n: &str| e.scores.get(n).copied().flatten();
        SweepRow {
            threshold,
            status: e.status.clone(),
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
        self.status == "limit"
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
    pub status: String,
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
            status: s.status.name().into(),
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
            .filter(|r| r.status == "ok" && !r.feasible)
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

/// The numeric value of a `section.key` of a model, if it has one.
pub fn model_value(model: &Model, key: &str) -> Option<f64> {
    let (section, name) = key.split_once('.')?;
    let t = model.to_table();
    let v = t.get(section)?.as_table()?.get(name)?;
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

fn f3(v: f64) -> String {
    format!("{v:.3}")
}

fn f4(v: f64) -> String {
    format!("{v:.4}")
}

fn o4(v: Option<f64>) -> String {
    v.map(f4).unwrap_or_else(|| "n/a".into())
}

/// "[lo, hi]" with "<=" / ">=" marking an end where the plateau reaches
/// the range searched (it may go on beyond).
pub fn interval_text(p: &Plateau) -> String {
    format!(
        "[{}{}, {}{}]",
        if p.open_below() { "<=" } else { "" },
        f3(p.lo),
        if p.open_above() { ">=" } else { "" },
        f3(p.hi)
    )
}

/// The interval with its width: between the sampled width and the gap
/// between the first samples outside, or "or more" for an open plateau.
pub fn plateau_text(p: &Plateau) -> String {
    let width = match (p.outer_lo, p.outer_hi) {
        (Some(a), Some(b)) => format!("width {} to {}", f3(p.width), f3(b - a)),
        _ => format!("width {} or more", f3(p.width)),
    };
    format!("{} ({width})", interval_text(p))
}

fn pct(part: f64, whole: f64) -> String {
    if whole > 0.0 {
        format!("{:.1} %", 100.0 * part / whole)
    } else {
        "n/a".into()
    }
}

/// The explaining run of a label.
fn explain<'r>(m: &'r MechanismResult, label: &str) -> Option<&'r ExplainRun> {
    m.explain.iter().find(|e| e.label == label)
}

/// The physics behind the ordering, from the explaining runs.
fn why(report: &ThresholdReport, o: &Ordering) -> String {
    use std::fmt::Write as _;
    let find = |n: &str| report.mechanisms.iter().find(|m| m.name == n);
    let (Some(lo), Some(hi)) = (find(&o.lower), find(&o.higher)) else {
        return String::new();
    };
    let mut s = String::new();
    let (Some(pl), Some(ph)) = (lo.nominal_plateau, hi.nominal_plateau) else {
        return "A mechanism has no feasible threshold, so there is no ordering to explain.".into();
    };
    let run = |m: &MechanismResult, label: &str| explain(m, label).cloned();
    let wa = |e: &ExplainRun| {
        format!(
            "W_a = {:+.4} J ({} of E(0))",
            e.actuator_work_j,
            pct(e.actuator_work_j, e.initial_energy_j)
        )
    };
    let first = |e: &ExplainRun| {
        e.first_ramp
            .map(|t| format!("{} ramps from t = {:.2} s", e.ramps, t))
            .unwrap_or_else(|| "no ramp".into())
    };
    // the mechanism the paper tuned higher
    if let (Some(opt), Some(top)) = (run(hi, "nominal optimum"), run(hi, "top of the range")) {
        let cheap = opt.actuator_work_j.abs() < 0.1 * opt.initial_energy_j
            && top.actuator_work_j.abs() < 0.1 * top.initial_energy_j;
        let _ = write!(
            s,
            "For the {} mechanism, at its optimum ({} rad) the actuator's work is {} over {}, and \
             at the top of the range ({} rad) {} over {}{}. Each ramp moves the singular position \
             towards the swinging dyad, which raises the velocity amplification and with it the \
             generator's damping, so the sooner the arm is shortened the better. The threshold \
             only decides how soon: a ramp may start once a swing falls below it, and the margin \
             rule (`l1 + l2 - step - r_peak >= margin`) paces the ramps after that. ",
            hi.name,
            f3(ph.at),
            wa(&opt),
            first(&opt),
            f3(report.study.tuning.max),
            wa(&top),
            first(&top),
            if cheap {
                ": the massless arms store no kinetic energy, so the ramps cost little"
            } else {
                ""
            },
        );
        if ph.open_above() {
            let _ = write!(
                s,
                "Its plateau is open above: from {} rad on, every larger threshold gives the same \
                 decay within {} %. A larger one starts the first ramp earlier (t = {} s at the \
                 top of the range against {} s at the optimum) but not the last ({} s against {} \
                 s, the arm then at {:.1} mm against {:.1} mm): the ramps after the first wait for \
                 the margin rule, not for the threshold. The tuned value is the least threshold \
                 that achieves the plateau. ",
                f3(ph.lo),
                100.0 * report.study.tuning.plateau,
                top.first_ramp.map_or("n/a".into(), |t| format!("{t:.2}")),
                opt.first_ramp.map_or("n/a".into(), |t| format!("{t:.2}")),
                top.last_ramp.map_or("n/a".into(), |t| format!("{t:.2}")),
                opt.last_ramp.map_or("n/a".into(), |t| format!("{t:.2}")),
                1e3 * top.final_l2,
                1e3 * opt.final_l2,
            );
        }
    }
    if let (Some(opt), Some(top), Some(none)) = (
        run(lo, "nominal optimum"),
        run(lo, "top of the range"),
        run(lo, "no control"),
    ) {
        let _ = write!(
            s,
            "For the {} mechanism the shortening is imposed on arms that carry mass: near the \
             singular position a small change of l2 swings the arms (with the effective mass \
             they add at the attachment node, 6.8 kg for MODEL.md's dyad) through a large \
             angle, and the actuator exchanges energy with them, in or out depending on where in \
             the swing each ramp falls. At its optimum ({} rad, {} 1/s against {} 1/s without \
             control) {} over {}; at the top of the range ({} rad, {} 1/s) {} over {}",
            lo.name,
            f3(pl.at),
            f4(pl.value),
            o4(none.decay_rate_energy),
            wa(&opt),
            first(&opt),
            f3(report.study.tuning.max),
            o4(top.decay_rate_energy),
            wa(&top),
            first(&top),
        );
        if let Some(p) = run(lo, "paper") {
            let _ = write!(
                s,
                "; at the paper's {} rad ({} 1/s) {} over {}",
                f3(lo.paper),
                o4(p.decay_rate_energy),
                wa(&p),
                first(&p)
            );
        }
        s.push_str(". ");
        let early_costs = top.actuator_work_j > opt.actuator_work_j
            && top
                .first_ramp
                .zip(opt.first_ramp)
                .is_some_and(|(a, b)| a < b);
        if early_costs && !pl.open_above() {
            let _ = write!(
                s,
                "Early ramps, taken while the swing is still large, put energy into the system \
                 instead of taking it out, so a large threshold is penalised and the optimum is \
                 a window bounded above ({} rad here), below the {} mechanism's. ",
                f3(pl.hi),
                hi.name
            );
        }
    }
    if o.nominal && o.plateaus {
        s.push_str(
            "That is why the ordering holds, and robustly: the whole near-optimal window of the \
             one lies below the other's.",
        );
    } else if o.nominal {
        s.push_str(
            "The optima are in the paper's order, but the plateaus overlap, so the order \
             rests on where inside its plateau each optimum happens to fall.",
        );
    } else {
        s.push_str("Here the optima are not in the paper's order.");
    }
    s
}

/// The generated README of `vamp thresholds`.
pub fn readme(report: &ThresholdReport, decay_stem: &str, assumption_stem: &str) -> String {
    use std::fmt::Write as _;
    let st = &report.study;
    let rel = 100.0 * st.tuning.plateau;
    let mut s = String::new();
    let _ = write!(
        s,
        "# The tuned thresholds ({name})\n\n\
         Generated by `vamp thresholds`; do not edit by hand. The paper reports controller \
         thresholds tuned with R = 10 ohm and the initial arm length 0.224 m; this study tunes \
         `controller.threshold` for each mechanism under exactly those conditions \
         (`{set}`), checks the tuning with a fine sweep, and tunes again while one assumed \
         parameter of MODEL.md at a time is changed. To regenerate it:\n\n\
         ```sh\ncargo run --release -- thresholds studies/{name}.toml --out results/{name}\n```\n\n\
         {timing}. This invocation: {ev} evaluations ({reused} answered from the journal or an \
         identical request), {sims} simulations.\n\n",
        name = st.study.name,
        set = if st.base.set.is_empty() {
            "no overrides".to_string()
        } else {
            st.base.set.join("`, `")
        },
        timing = report.timing.text(
            report.wall_time_s,
            report.threads,
            &format!("simulations of {} s each", report.duration_s)
        ),
        ev = report.evaluations,
        reused = report.reused,
        sims = report.simulations,
    );
    s.push_str("## Verdict\n\n");
    if let Some(o) = &report.ordering {
        let holds = o.nominal;
        let _ = write!(
            s,
            "**The paper's ordering ({} tuned lower than {}) {} in vamp.** ",
            o.lower,
            o.higher,
            if holds { "holds" } else { "does not hold" }
        );
        let pick = |n: &str| report.mechanisms.iter().find(|m| m.name == n);
        if let (Some(a), Some(b)) = (pick(&o.lower), pick(&o.higher)) {
            let _ = write!(
                s,
                "Nominal optima: {} {} rad against {} {} rad (the paper: {} and {} rad); robust \
                 optima {} against {} rad ({}); the {} near-optimal plateau {} the {} one.\n\n",
                a.name,
                a.nominal_plateau.map_or("n/a".into(), |p| f3(p.at)),
                b.name,
                b.nominal_plateau.map_or("n/a".into(), |p| f3(p.at)),
                f3(a.paper),
                f3(b.paper),
                a.robust_plateau.map_or("n/a".into(), |p| f3(p.at)),
                b.robust_plateau.map_or("n/a".into(), |p| f3(p.at)),
                if o.robust {
                    "in the same order"
                } else {
                    "not in that order"
                },
                a.name,
                if o.plateaus {
                    "lies wholly below"
                } else {
                    "overlaps or lies above"
                },
                b.name
            );
        }
        let _ = write!(s, "**Why, in the physics.** {}\n\n", why(report, o));
        let by = &report.ordering_by_assumption;
        if !by.is_empty() {
            let held = by
                .iter()
                .filter(|(_, _, o)| o.as_ref().is_some_and(|o| o.nominal))
                .count();
            let fails: Vec<String> = by
                .iter()
                .filter(|(_, _, o)| !o.as_ref().is_some_and(|o| o.nominal))
                .map(|(k, v, _)| format!("{k} = {v}"))
                .collect();
            let _ = write!(
                s,
                "**Dependence on the assumptions.** Tuned again at {} values of the assumed \
                 parameters (one at a time, the others at MODEL.md's values), the ordering holds \
                 at {held} of them{}. The tuned values themselves move a lot: see \
                 [the table below](#the-tuned-threshold-against-the-assumptions).\n\n",
                by.len(),
                if fails.is_empty() {
                    String::new()
                } else {
                    format!(" and fails at {}", fails.join(", "))
                }
            );
        }
    }
    s.push_str(
        "| mechanism | paper (rad) | nominal optimum (rad) | decay rate there (1/s) | nominal plateau (rad) \
         | robust optimum (rad) | robust mean there (1/s) | robust plateau (rad) | decay rate at the paper's \
         threshold, nominal / robust (1/s) | without control (1/s) | hard limit hit in the sweep |\n\
         |---|---:|---:|---:|---|---:|---:|---|---:|---:|---|\n",
    );
    for m in &report.mechanisms {
        let n = m.nominal_plateau;
        let r = m.robust_plateau;
        let lim = m.limit_thresholds();
        let mem = m.member_failures();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} / {} | {} | {} |",
            m.name,
            f3(m.paper),
            n.map_or("n/a".into(), |p| f3(p.at)),
            n.map_or("n/a".into(), |p| f4(p.value)),
            n.map_or("n/a".into(), |p| plateau_text(&p)),
            r.map_or("n/a".into(), |p| f3(p.at)),
            r.map_or("n/a".into(), |p| f4(p.value)),
            r.map_or("n/a".into(), |p| plateau_text(&p)),
            o4(m.at_paper.0),
            o4(m.at_paper.1),
            o4(m.uncontrolled()),
            match (lim.is_empty(), mem.is_empty()) {
                (true, true) => "never".to_string(),
                _ => format!(
                    "nominal at {} thresholds, an ensemble member at {} more",
                    lim.len(),
                    mem.len()
                ),
            }
        );
    }
    let _ = write!(
        s,
        "\nThe optimum is the best sample (ties to the smallest threshold) over the fine sweep \
         and the tuning's own samples together; the plateau is the run of consecutive samples \
         around it within {rel} % of its decay rate (see [definitions](#definitions)).\n\n"
    );
    let _ = write!(
        s,
        "## The decay rate against the threshold\n\n![decay rate against the threshold]({decay_stem}.png)\n\n\
         ([SVG]({decay_stem}.svg)) The top panel shows both mechanisms on one axis, the others \
         one each with the plateau (black bar), the optima and the paper's value. The curves are \
         staircases: a ramp starts at an extremum whose swing is below the threshold, so the \
         run changes only where the threshold crosses one of the swings it sees, and there the \
         decay rate jumps, up or down, when one ramp decision flips. {}\n\n",
        if report
            .mechanisms
            .iter()
            .all(|m| m.limit_thresholds().is_empty() && m.member_failures().is_empty())
        {
            "No threshold of the sweep hits the hard limit, for the nominal run or any ensemble \
             member: the margin rule keeps every ramp clear of it."
                .to_string()
        } else {
            let mut t = String::from("Markers show where the hard limit is hit:");
            for m in &report.mechanisms {
                let lim = m.limit_thresholds();
                if !lim.is_empty() {
                    let _ = write!(
                        t,
                        " {} nominal runs at {} sweep thresholds from {} to {} rad;",
                        m.name,
                        lim.len(),
                        f3(lim[0]),
                        f3(lim[lim.len() - 1])
                    );
                }
                let mem = m.member_failures();
                if !mem.is_empty() {
                    let _ = write!(
                        t,
                        " {} ensemble members (nominal run ok) at {} thresholds from {} to {} rad;",
                        m.name,
                        mem.len(),
                        f3(mem[0]),
                        f3(mem[mem.len() - 1])
                    );
                }
            }
            t.pop();
            t.push('.');
            t
        }
    );
    for m in &report.mechanisms {
        let none: Vec<&SweepRow> = m
            .sweep
            .iter()
            .take_while(|r| r.ramps == Some(0.0))
            .collect();
        if let Some(last) = none.last() {
            let _ = write!(
                s,
                "Up to {} rad no ramp starts in a run of the {} mechanism (no swing of the run \
                 is that small while the margin rule allows a step): its decay rate there is the \
                 uncontrolled one, {} 1/s. ",
                f3(last.threshold),
                m.name,
                o4(last.nominal)
            );
        } else if let Some(first) = m.sweep.first() {
            let _ = write!(
                s,
                "Already at {} rad, the smallest threshold swept, the {} mechanism's controller \
                 starts ramps. ",
                f3(first.threshold),
                m.name
            );
        }
    }
    s.push_str("\n\nAround the paper's values the sweep shows how sharp the steps are:");
    for m in &report.mechanisms {
        let near: Vec<String> = m
            .sweep
            .iter()
            .filter(|r| (r.threshold - m.paper).abs() <= 0.0061)
            .map(|r| {
                format!(
                    "{} rad: {} 1/s, {} ramps",
                    f3(r.threshold),
                    o4(r.nominal),
                    r.ramps.map_or("?".into(), |k| format!("{k}"))
                )
            })
            .collect();
        if !near.is_empty() {
            let _ = write!(s, " {} {};", m.name, near.join(", "));
        }
    }
    s.pop();
    s.push_str(
        ". A step of the decay rate comes with a change of the ramp schedule: one extremum \
         more or less starts a ramp, which shifts every later decision.\n\n\
         ### The bracketing search checked by the sweep\n\n",
    );
    for m in &report.mechanisms {
        for (label, t, all, agrees) in [
            ("nominal", &m.nominal, &m.nominal_plateau, m.sweep_agrees.0),
            ("robust", &m.robust, &m.robust_plateau, m.sweep_agrees.1),
        ] {
            let found = t.plateau.map_or("nothing feasible".into(), |p| {
                format!("{} rad ({} 1/s)", f3(p.at), f4(p.value))
            });
            let _ = writeln!(
                s,
                "- {} {}: the coarse sweep ({} points) and the bracketing search in [{}, {}] rad \
                 ({} evaluations, {}) found {}; {}.",
                m.name,
                label,
                st.tuning.coarse,
                f3(t.bracket.0),
                f3(t.bracket.1),
                t.samples.len(),
                t.stopped,
                found,
                match (agrees, all) {
                    (true, _) => "the fine sweep finds nothing better (it agrees within the plateau tolerance)".to_string(),
                    (false, Some(p)) => format!(
                        "**the fine sweep finds better**: {} rad ({} 1/s), a step the coarse grid \
                         stepped over; the optimum reported above is the sweep's",
                        f3(p.at),
                        f4(p.value)
                    ),
                    (false, None) => "the sweep has nothing feasible either".to_string(),
                }
            );
        }
    }
    s.push_str(
        "\n### What the runs do at the chosen thresholds\n\n\
         | mechanism | run | threshold (rad) | decay rate (1/s) | ramps | first / last ramp (s) \
         | W_a (J) | D_j (J) | D_s (J) | least margin (mm) | final l2 (mm) |\n\
         |---|---|---:|---:|---:|---|---:|---:|---:|---:|---:|\n",
    );
    for m in &report.mechanisms {
        for e in &m.explain {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {:+.4} | {:.4} | {:.4} | {:.2} | {:.1} |",
                m.name,
                e.label,
                e.threshold.map_or("-".into(), f3),
                o4(e.decay_rate_energy),
                e.ramps,
                match (e.first_ramp, e.last_ramp) {
                    (Some(a), Some(b)) => format!("{a:.2} / {b:.2}"),
                    _ => "-".into(),
                },
                e.actuator_work_j,
                e.joule_loss_j,
                e.structural_loss_j,
                1e3 * e.min_reach_margin,
                1e3 * e.final_l2
            );
        }
    }
    s.push_str(
        "\nW_a is the actuator's work on the arm length (positive: energy put in), D_j the Joule \
         loss, D_s the structural loss, all over the whole run; E(0) is the same in every run.\n\n",
    );
    if !report.assumptions.is_empty() {
        let _ = write!(
            s,
            "## The tuned threshold against the assumptions\n\n\
             ![tuned threshold against each assumption]({assumption_stem}.png)\n\n\
             ([SVG]({assumption_stem}.svg)) Each assumed parameter in turn, the others at MODEL.md's \
             values; at each value both thresholds are tuned again (coarse sweep and bracketing \
             search, nominal and robust; no fine sweep, so a narrow step between coarse points can \
             be missed). Vertical bars are the nominal plateaus; the dashed horizontals the paper's \
             values. In the tables `<=` and `>=` mark a plateau that reaches the end of the range \
             searched ([{min}, {max}] rad) and may go on beyond it. A robust optimum at the bottom \
             of the range, with its plateau open below, is a threshold too small for any ramp to \
             start when no ramp starts there (see the sweep's no-ramp range above): on the \
             ensemble mean, not controlling at all is then as good as any threshold tried.\n\n",
            min = st.tuning.min,
            max = st.tuning.max
        );
        for a in &st.assumptions {
            let def = report
                .assumption_defaults
                .iter()
                .find(|(k, _)| *k == a.key)
                .and_then(|(_, v)| *v);
            let _ = write!(
                s,
                "**{}** (MODEL.md: {})\n\n| value |",
                a.key,
                def.map_or("n/a".into(), |v| format!("{v}"))
            );
            for m in &st.mechanisms {
                let _ = write!(
                    s,
                    " {0} nominal (rad) | {0} plateau (rad) | {0} robust (rad) | {0} robust plateau (rad) |",
                    m.name
                );
            }
            s.push_str(" paper's ordering |\n|---:|");
            for _ in &st.mechanisms {
                s.push_str("---:|---|---:|---|");
            }
            s.push_str("---|\n");
            for &v in &a.values {
                let _ = write!(s, "| {v} |");
                for m in &st.mechanisms {
                    let p = report
                        .assumptions
                        .iter()
                        .find(|p| p.key == a.key && p.value == v && p.mechanism == m.name);
                    let n = p.and_then(|p| p.nominal);
                    let r = p.and_then(|p| p.robust);
                    let _ = write!(
                        s,
                        " {} | {} | {} | {} |",
                        n.map_or("n/a".into(), |p| f3(p.at)),
                        n.map_or("n/a".into(), |p| interval_text(&p)),
                        r.map_or("n/a".into(), |p| f3(p.at)),
                        r.map_or("n/a".into(), |p| interval_text(&p)),
                    );
                }
                let o = report
                    .ordering_by_assumption
                    .iter()
                    .find(|(k, x, _)| *k == a.key && *x == v)
                    .and_then(|(_, _, o)| o.as_ref());
                let _ = writeln!(
                    s,
                    " {} |",
                    match o {
                        Some(o) if o.nominal && o.plateaus => "holds (plateaus apart)",
                        Some(o) if o.nominal => "holds (plateaus overlap)",
                        Some(_) => "does not hold",
                        None => "n/a",
                    }
                );
            }
            s.push('\n');
        }
    }
    let _ = write!(
        s,
        "## Definitions\n\n\
         - **Decay rate**: `decay_rate_energy` of MODEL.md section 7, the primary score, \
         maximised.\n\
         - **Nominal**: the run of the study's model at that threshold.\n\
         - **Robust**: the mean of the decay rate over an ensemble of {n} runs, \
         `initial.w_attach` scaled by each of {f:?} and the threshold jittered by up to \
         +-{j} % (the same perturbations at every threshold); infeasible when the nominal run or \
         a member does not end `ok`.\n\
         - **Tuning**: {c} evenly spaced thresholds over [{min}, {max}] rad plus the paper's \
         value, then {meth:?} with {b} evaluations inside the best coarse sample's bracket \
         (its two neighbours). A threshold whose run hits the hard limit is infeasible.\n\
         - **Fine sweep**: {p} evenly spaced thresholds over [{smin}, {smax}] rad.\n\
         - **Plateau**: around the optimum, the run of consecutive samples (sweep and tuning \
         together, in threshold order) whose decay rate is within {rel} % of the optimum's; an \
         infeasible sample ends it. Its width is from its lowest to its highest sample, a \
         lower bound of the true width (the samples outside it bound it from above); \"open\" \
         means it reaches the end of the range searched and may go on.\n\
         - **Ordering**: the mechanism with the lower paper threshold has the lower nominal \
         optimum; \"plateaus apart\" when its whole plateau lies below the other's.\n\
         - Files: `thresholds.json` (everything), `sweep.csv`, `assumptions.csv`, and \
         `journal.jsonl` (every evaluation; `--resume` answers from it).\n",
        n = st.robust.members(),
        f = st.robust.amplitude_factors,
        j = 100.0 * st.robust.jitter,
        c = st.tuning.coarse,
        min = st.tuning.min,
        max = st.tuning.max,
        meth = st.tuning.method,
        b = st.tuning.budget,
        p = st.sweep.points,
        smin = st.sweep_range().0,
        smax = st.sweep_range().1,
    );
    s
}
