//! `[optimiser]`: which method drives the search, its settings and their
//! checks.

use crate::config::{bad, check_count, ConfigError};
use serde::{Deserialize, Serialize};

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
    /// Particle swarm: independent swarms, each seeded apart with an equal
    /// share of the budget and its own polish; the best of all is the
    /// answer. Several swarms guard against one swarm's luck on a
    /// staircase objective.
    #[serde(default = "default_swarms", skip_serializing_if = "is_one")]
    pub swarms: usize,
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
    /// Particle swarm: the share of the budget that polishes the swarm's
    /// best point by Nelder-Mead afterwards (a swarm of a few hundred
    /// evaluations finds the right region, not the optimum on a
    /// constraint's edge); 0, the default, leaves the whole budget to the
    /// swarm.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub polish: f64,
    /// After the search, tune each numeric variable alone from the best
    /// design (and, with categorical variables, from each combination's
    /// best and each best carried into the other combinations), in sweeps
    /// until none gains (see
    /// [`crate::study::optimise::refine`]); its evaluations lie outside
    /// the budget. Single-objective studies.
    #[serde(default, skip_serializing_if = "is_false")]
    pub refine: bool,
}

fn is_false(v: &bool) -> bool {
    !*v
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn is_one(v: &usize) -> bool {
    *v == 1
}

fn default_swarms() -> usize {
    1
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
            swarms: default_swarms(),
            tolerance: default_tolerance(),
            max_combinations: default_max_combinations(),
            population: default_population(),
            polish: 0.0,
            refine: false,
        }
    }
}

impl Optimiser {
    /// The least evaluations a Nelder-Mead start takes over `dims`
    /// variables, whatever its share of the budget: its first simplex and
    /// one move.
    pub fn least_per_start(dims: usize) -> usize {
        dims + 2
    }

    /// Settings given a value of their own that the chosen method never
    /// reads, each as a note for the user (a plain space: in a mixed one a
    /// combination may run another method). `fronts`: NSGA-II drives the
    /// study, which reads `population` alone.
    pub fn unused_settings(&self, mixed: bool, fronts: bool) -> Vec<String> {
        let mut notes = Vec::new();
        // the method as a study file spells it
        let method = serde_json::to_value(self.method)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default();
        let mut unused = |key: &str, value: String, why: String| {
            notes.push(format!(
                "note: optimiser.{key} = {value} has no effect: {why}"
            ));
        };
        if fronts {
            if self.particles != default_particles() {
                unused(
                    "particles",
                    self.particles.to_string(),
                    "a multi-objective study runs NSGA-II, sized by optimiser.population".into(),
                );
            }
            if self.polish > 0.0 {
                unused(
                    "polish",
                    self.polish.to_string(),
                    "a multi-objective study runs NSGA-II, which has no polish".into(),
                );
            }
            if self.refine {
                unused(
                    "refine",
                    "true".into(),
                    "a multi-objective study's answer is its front, not one design".into(),
                );
            }
            if self.swarms != default_swarms() {
                unused(
                    "swarms",
                    self.swarms.to_string(),
                    "a multi-objective study runs one NSGA-II population".into(),
                );
            }
            return notes;
        }
        if self.population != default_population() {
            unused(
                "population",
                self.population.to_string(),
                "it sizes NSGA-II, which runs only for studies with objective.scores".into(),
            );
        }
        if mixed {
            return notes;
        }
        if self.method != Method::ParticleSwarm && self.particles != default_particles() {
            unused(
                "particles",
                self.particles.to_string(),
                format!("method = \"{method}\" has no swarm"),
            );
        }
        if self.method != Method::NelderMead && self.starts != default_starts() {
            unused(
                "starts",
                self.starts.to_string(),
                format!("method = \"{method}\" runs from one start (starts are Nelder-Mead's)"),
            );
        }
        if self.method != Method::ParticleSwarm && self.swarms != default_swarms() {
            unused(
                "swarms",
                self.swarms.to_string(),
                format!("method = \"{method}\" has no swarm"),
            );
        }
        if self.method != Method::ParticleSwarm && self.polish > 0.0 {
            unused(
                "polish",
                self.polish.to_string(),
                format!("it polishes a swarm's best, and method = \"{method}\" has no swarm"),
            );
        }
        notes
    }

    /// Check the settings for a search over `dims` variables.
    pub fn validate(&self, dims: usize) -> Result<(), ConfigError> {
        if matches!(self.method, Method::Brent | Method::GoldenSection) && dims != 1 {
            return Err(bad(
                "optimiser.method",
                format!("{:?}", self.method),
                format!("is for one variable; this study has {dims}"),
            ));
        }
        check_count("optimiser.particles", self.particles, 2)?;
        check_count("optimiser.population", self.population, 4)?;
        check_count("optimiser.max_combinations", self.max_combinations, 1)?;
        if !(0.0..0.9).contains(&self.polish) {
            return Err(bad(
                "optimiser.polish",
                self.polish,
                "must be in [0, 0.9): the share of a swarm's budget for its polish",
            ));
        }
        check_count("optimiser.starts", self.starts, 1)?;
        check_count("optimiser.swarms", self.swarms, 1)?;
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
