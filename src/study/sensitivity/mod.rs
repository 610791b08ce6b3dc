//! Sensitivity of a study's scores to its variables, by four methods:
//! one-at-a-time sweeps ([`oat`]), local elasticities by central differences
//! with jump detection ([`local`]), Morris elementary effects ([`morris`])
//! and Sobol indices from a Saltelli sample ([`sobol`]).
//!
//! Every method samples a [`Response`]: a function of the unit coordinates
//! of the study variables (each in [0, 1], mapped to its bounds linearly or
//! in log space as [`Variable::value`] does) that returns one value per
//! output, `None` where the evaluation failed. The estimators here know
//! nothing of the simulator, so they are tested on functions with known
//! indices; `vamp sensitivity` plugs the study's evaluator in.
//!
//! Failed evaluations are data, never a NaN. A point counts as failed for
//! an output when the run did not end with status `ok` (hit the hard
//! limit, diverged, a design the model rejects) or the output is undefined
//! there. Each method states what it does with them:
//! - `oat`: the failed points are left out of the swing and counted; the
//!   plots mark them;
//! - `local`: a derivative needs all five stencil points; with a failed one
//!   the variable is reported as `failed` with the count and the nearest
//!   failing value, no derivative;
//! - `morris`: an elementary effect needs both ends of its step; mu, mu* and
//!   sigma are over the effects that exist, with the count lost;
//! - `sobol`: the estimators use the rows of the Saltelli sample whose
//!   `d + 2` evaluations all exist (complete cases); the number of rows
//!   dropped is reported, and with drops the indices describe the score on
//!   the feasible part of the box.
//!
//! Every sample point is tagged with a stream and a sequence number, so
//! that the evaluations are journaled and listed in a fixed order, and the
//! random designs and bootstrap resamples are drawn from the study's seed:
//! the same seed gives the same indices with any thread count.

pub mod local;
pub mod morris;
pub mod oat;
pub mod report;
pub mod run;
pub mod sobol;

use super::problem::Problem;
use super::spec::{StudySpec, Variable, SCORES};
use crate::config::{bad, ConfigError};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

pub use local::LocalSettings;
pub use morris::MorrisSettings;
pub use oat::OatSettings;
pub use sobol::SobolSettings;

/// A sensitivity method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// One-at-a-time sweeps across the bounds.
    Oat,
    /// Local elasticities at the base design.
    Local,
    /// Morris elementary effects.
    Morris,
    /// Sobol first-order and total indices.
    Sobol,
}

impl Method {
    /// Every method, in the order a report lists them.
    pub const ALL: [Method; 4] = [Method::Oat, Method::Local, Method::Morris, Method::Sobol];

    /// The name used in study files, on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            Method::Oat => "oat",
            Method::Local => "local",
            Method::Morris => "morris",
            Method::Sobol => "sobol",
        }
    }

    /// The method of a name.
    pub fn parse(name: &str) -> Result<Method, ConfigError> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| {
                bad(
                    "sensitivity.method",
                    name,
                    "must be one of oat, local, morris, sobol",
                )
            })
    }
}

fn default_method() -> Method {
    Method::Oat
}

/// `[sensitivity]` of a study file: the method, the scores analysed and
/// each method's settings (`[sensitivity.oat]`, `[sensitivity.local]`,
/// `[sensitivity.morris]`, `[sensitivity.sobol]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensitivitySettings {
    /// The method `vamp sensitivity` runs without `--method`.
    #[serde(default = "default_method")]
    pub method: Method,
    /// Scores analysed; empty: the objective's score and each constrained score.
    #[serde(default)]
    pub scores: Vec<String>,
    #[serde(default)]
    pub oat: OatSettings,
    #[serde(default)]
    pub local: LocalSettings,
    #[serde(default)]
    pub morris: MorrisSettings,
    #[serde(default)]
    pub sobol: SobolSettings,
}

impl Default for SensitivitySettings {
    fn default() -> Self {
        SensitivitySettings {
            method: default_method(),
            scores: Vec::new(),
            oat: OatSettings::default(),
            local: LocalSettings::default(),
            morris: MorrisSettings::default(),
            sobol: SobolSettings::default(),
        }
    }
}

impl SensitivitySettings {
    /// The scores analysed: the listed ones, or the objective's score and
    /// the constrained scores, each once.
    pub fn scores_for(&self, spec: &StudySpec) -> Vec<String> {
        if !self.scores.is_empty() {
            return self.scores.clone();
        }
        let mut out = vec![spec.objective.score.clone()];
        for c in &spec.constraints {
            if !out.contains(&c.score) {
                out.push(c.score.clone());
            }
        }
        out
    }

    /// Check every setting, naming the key of a bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let names: Vec<&str> = SCORES.iter().map(|(s, _)| *s).collect();
        for (i, s) in self.scores.iter().enumerate() {
            if !names.contains(&s.as_str()) {
                return Err(bad(
                    &format!("sensitivity.scores[{i}]"),
                    s,
                    format!("must be one of {}", names.join(", ")),
                ));
            }
            if self.scores[..i].contains(s) {
                return Err(bad(&format!("sensitivity.scores[{i}]"), s, "appears twice"));
            }
        }
        self.oat.validate()?;
        self.local.validate()?;
        self.morris.validate()?;
        self.sobol.validate()?;
        Ok(())
    }
}

/// What a sensitivity method samples: a [`Problem`] that gives, at unit
/// coordinates, one value per output, `None` where the evaluation failed
/// or the output is undefined.
pub trait Response: Problem<Input = [f64], Output = Vec<Option<f64>>> {
    /// Number of outputs of every evaluation.
    fn outputs(&self) -> usize;
    /// `n` more evaluations are coming (for a progress display); every
    /// method announces its evaluations before it asks for them.
    fn announce(&self, _n: usize) {}
}

/// A scalar function of the unit coordinates as a one-output [`Response`].
pub struct Scalar<F>(pub F);

impl<F: Fn(&[f64]) -> Option<f64> + Sync> Problem for Scalar<F> {
    type Input = [f64];
    type Output = Vec<Option<f64>>;

    fn evaluate(&self, _stream: usize, _seq: usize, unit: &[f64]) -> Vec<Option<f64>> {
        vec![(self.0)(unit)]
    }
}

impl<F: Fn(&[f64]) -> Option<f64> + Sync> Response for Scalar<F> {
    fn outputs(&self) -> usize {
        1
    }
}

/// One sample point of a design: where, and its tag.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    pub stream: usize,
    pub seq: usize,
    pub unit: Vec<f64>,
}

/// Evaluate the jobs in parallel; the results are in job order, whatever
/// the thread count. A non-finite value counts as failed.
pub fn evaluate(r: &dyn Response, jobs: &[Job]) -> Vec<Vec<Option<f64>>> {
    let n = r.outputs();
    r.announce(jobs.len());
    jobs.par_iter()
        .map(|j| {
            let mut v = r.evaluate(j.stream, j.seq, &j.unit);
            v.resize(n, None);
            v.into_iter().map(|x| x.filter(|x| x.is_finite())).collect()
        })
        .collect()
}

/// The physical values of unit coordinates.
pub fn values(vars: &[Variable], unit: &[f64]) -> Vec<f64> {
    vars.iter().zip(unit).map(|(v, u)| v.value(*u)).collect()
}

/// The equal-tailed percentile interval of `samples` at `confidence`
/// (linear interpolation between order statistics); `None` without samples.
pub fn percentile_interval(samples: &[f64], confidence: f64) -> Option<(f64, f64)> {
    let mut s: Vec<f64> = samples.iter().copied().filter(|v| v.is_finite()).collect();
    if s.is_empty() {
        return None;
    }
    s.sort_by(|a, b| a.total_cmp(b));
    let q = |p: f64| {
        let pos = p * (s.len() - 1) as f64;
        let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
        s[lo] + (pos - lo as f64) * (s[hi] - s[lo])
    };
    let tail = (1.0 - confidence) / 2.0;
    Some((q(tail), q(1.0 - tail)))
}

/// Check a bootstrap setting pair.
pub(crate) fn check_bootstrap(
    section: &str,
    replicates: usize,
    confidence: f64,
) -> Result<(), ConfigError> {
    if replicates < 10 {
        return Err(bad(
            &format!("sensitivity.{section}.bootstrap"),
            replicates,
            "must be at least 10 resamples",
        ));
    }
    crate::config::check_cap(&format!("sensitivity.{section}.bootstrap"), replicates)?;
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(bad(
            &format!("sensitivity.{section}.confidence"),
            confidence,
            "must be in (0, 1)",
        ));
    }
    Ok(())
}
