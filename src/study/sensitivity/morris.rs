//! Morris elementary effects on trajectories (Morris 1991; the absolute
//! mean mu* of Campolongo, Cariboni and Saltelli 2007).
//!
//! **Design.** The unit box is a grid of `levels` (even) values per
//! variable, and every step is `delta = levels / (2 (levels - 1))`. A
//! trajectory starts from a random grid point `x*` in the lower half of the
//! grid, picks a random direction per variable (up from `x*`, or down from
//! `x* + delta`) and a random order of the variables, and moves one variable
//! at a time: `d + 1` points, one elementary effect per variable. Every
//! coordinate is then uniform over the grid, so the effects sample the
//! whole box. Trajectory `t` is stream `t`, its points numbered in order.
//!
//! **Effects.** `EE_i = (f(x + s delta e_i) - f(x)) / (s delta)` in unit
//! coordinates: the change of the score across the variable's whole range,
//! linearised (so effects of different variables compare directly).
//! Per variable and score: `mu` (the mean, signed), `mu*` (the mean of
//! `|EE|`: the overall influence) and `sigma` (the sample standard
//! deviation: non-linearity and interactions). `sigma / mu*` below about
//! 0.1 marks a nearly linear, additive effect, above 1 a strongly
//! non-linear or interacting one. Confidence intervals of `mu*` and `sigma`
//! are percentile bootstrap intervals over the variable's effects.
//!
//! **Failures.** An effect needs both ends of its step; an effect with a
//! failed end is dropped and counted. `mu`, `mu*` and `sigma` are over the
//! effects that exist (`sigma` needs two).

use super::{bad, check_bootstrap, evaluate, percentile_interval, Job, Response};
use crate::config::ConfigError;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

/// `[sensitivity.morris]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MorrisSettings {
    /// Trajectories `r`; the design has `r (d + 1)` points.
    #[serde(default = "default_trajectories")]
    pub trajectories: usize,
    /// Grid levels per variable (even).
    #[serde(default = "default_levels")]
    pub levels: usize,
    /// Bootstrap resamples for the confidence intervals.
    #[serde(default = "default_bootstrap")]
    pub bootstrap: usize,
    #[serde(default = "default_confidence")]
    pub confidence: f64,
}

fn default_trajectories() -> usize {
    20
}
fn default_levels() -> usize {
    4
}
pub(crate) fn default_bootstrap() -> usize {
    1000
}
pub(crate) fn default_confidence() -> f64 {
    0.95
}

impl Default for MorrisSettings {
    fn default() -> Self {
        MorrisSettings {
            trajectories: default_trajectories(),
            levels: default_levels(),
            bootstrap: default_bootstrap(),
            confidence: default_confidence(),
        }
    }
}

impl MorrisSettings {
    pub fn validate(&self) -> Result<(), ConfigError> {
        crate::config::check_count("sensitivity.morris.trajectories", self.trajectories, 2)?;
        if self.levels < 2 || self.levels % 2 == 1 {
            return Err(bad(
                "sensitivity.morris.levels",
                self.levels,
                "must be even and at least 2",
            ));
        }
        crate::config::check_cap("sensitivity.morris.levels", self.levels)?;
        check_bootstrap("morris", self.bootstrap, self.confidence)
    }

    /// The step in unit coordinates.
    pub fn delta(&self) -> f64 {
        self.levels as f64 / (2.0 * (self.levels as f64 - 1.0))
    }
}

/// One trajectory of the design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// The variable moved at each step.
    pub order: Vec<usize>,
    /// The direction of each variable's step (+1 or -1), by variable.
    pub signs: Vec<f64>,
    /// The `d + 1` points, unit coordinates.
    pub points: Vec<Vec<f64>>,
}

/// The Morris design: `trajectories` trajectories in `d` variables.
pub fn design(d: usize, s: &MorrisSettings, seed: u64) -> Vec<Trajectory> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x6d6f_7272_6973_0001);
    let p = s.levels;
    let delta = s.delta();
    (0..s.trajectories)
        .map(|_| {
            let lower: Vec<f64> = (0..d)
                .map(|_| rng.random_range(0..p / 2) as f64 / (p - 1) as f64)
                .collect();
            let signs: Vec<f64> = (0..d)
                .map(|_| if rng.random_bool(0.5) { 1.0 } else { -1.0 })
                .collect();
            let mut order: Vec<usize> = (0..d).collect();
            order.shuffle(&mut rng);
            let mut x: Vec<f64> = lower
                .iter()
                .zip(&signs)
                .map(|(l, s)| if *s > 0.0 { *l } else { l + delta })
                .collect();
            let mut points = vec![x.clone()];
            for &i in &order {
                x[i] = if signs[i] > 0.0 {
                    lower[i] + delta
                } else {
                    lower[i]
                };
                points.push(x.clone());
            }
            Trajectory {
                order,
                signs,
                points,
            }
        })
        .collect()
}

/// Morris measures of one output for one variable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MorrisIndex {
    pub mu: Option<f64>,
    pub mu_star: Option<f64>,
    pub sigma: Option<f64>,
    pub mu_star_ci: Option<[f64; 2]>,
    pub sigma_ci: Option<[f64; 2]>,
    /// Effects used.
    pub effects: usize,
    /// Effects lost to a failed end.
    pub failed: usize,
}

/// The design, the effects and the measures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MorrisResult {
    pub delta: f64,
    pub trajectories: Vec<Trajectory>,
    /// `[variable][output]`: the effects that exist, in trajectory order.
    pub effects: Vec<Vec<Vec<f64>>>,
    /// `[variable][output]`.
    pub indices: Vec<Vec<MorrisIndex>>,
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn std_dev(v: &[f64]) -> Option<f64> {
    (v.len() >= 2).then(|| {
        let m = mean(v);
        (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    })
}

/// mu, mu*, sigma and their bootstrap intervals from a variable's effects.
pub fn measures(
    effects: &[f64],
    failed: usize,
    s: &MorrisSettings,
    rng: &mut Xoshiro256PlusPlus,
) -> MorrisIndex {
    if effects.is_empty() {
        return MorrisIndex {
            mu: None,
            mu_star: None,
            sigma: None,
            mu_star_ci: None,
            sigma_ci: None,
            effects: 0,
            failed,
        };
    }
    let abs: Vec<f64> = effects.iter().map(|e| e.abs()).collect();
    let n = effects.len();
    let (mut ms, mut sd) = (
        Vec::with_capacity(s.bootstrap),
        Vec::with_capacity(s.bootstrap),
    );
    let mut pick = vec![0.0; n];
    for _ in 0..s.bootstrap {
        for p in pick.iter_mut() {
            *p = effects[rng.random_range(0..n)];
        }
        ms.push(pick.iter().map(|e| e.abs()).sum::<f64>() / n as f64);
        if let Some(v) = std_dev(&pick) {
            sd.push(v);
        }
    }
    let sigma = std_dev(effects);
    MorrisIndex {
        mu: Some(mean(effects)),
        mu_star: Some(mean(&abs)),
        sigma,
        mu_star_ci: percentile_interval(&ms, s.confidence).map(|(a, b)| [a, b]),
        sigma_ci: sigma
            .and(percentile_interval(&sd, s.confidence))
            .map(|(a, b)| [a, b]),
        effects: n,
        failed,
    }
}

/// Elementary effects of every output to each of `d` variables.
pub fn run(r: &dyn Response, d: usize, s: &MorrisSettings, seed: u64) -> MorrisResult {
    let traj = design(d, s, seed);
    let n = r.outputs();
    let delta = s.delta();
    let jobs: Vec<Job> = traj
        .iter()
        .enumerate()
        .flat_map(|(t, tr)| {
            tr.points.iter().enumerate().map(move |(k, p)| Job {
                stream: t,
                seq: k,
                unit: p.clone(),
            })
        })
        .collect();
    let out = evaluate(r, &jobs);
    let mut effects = vec![vec![Vec::new(); n]; d];
    let mut failed = vec![vec![0usize; n]; d];
    for (t, tr) in traj.iter().enumerate() {
        let y = &out[t * (d + 1)..(t + 1) * (d + 1)];
        for (k, &i) in tr.order.iter().enumerate() {
            for o in 0..n {
                match (y[k][o], y[k + 1][o]) {
                    (Some(a), Some(b)) => effects[i][o].push((b - a) / (tr.signs[i] * delta)),
                    _ => failed[i][o] += 1,
                }
            }
        }
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x6d6f_7272_6973_0002);
    let indices = (0..d)
        .map(|i| {
            (0..n)
                .map(|o| measures(&effects[i][o], failed[i][o], s, &mut rng))
                .collect()
        })
        .collect();
    MorrisResult {
        delta,
        trajectories: traj,
        effects,
        indices,
    }
}
