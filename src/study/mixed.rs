//! Searching a mixed design space (see [`super::space`]).
//!
//! With few combinations of the categorical variables (at most
//! `optimiser.max_combinations`, 16 by default) each combination's numeric
//! subspace is searched on its own by the study's continuous method, with a
//! share of the budget proportional to its dimension plus one (a
//! combination without numeric variables costs one evaluation), so that
//! every combination gets its best and the report can name them all. With
//! more combinations this enumeration would starve each subspace, so the
//! whole space is searched at once by a particle swarm over a relaxed
//! encoding: each categorical variable is one more unit coordinate, cut into
//! equal intervals, one per choice.
//!
//! Streams: combination `c` uses the stream numbers `c * STREAMS ..`, so its
//! records sort after those of combination `c - 1`; the relaxed swarm is
//! stream 0. The request order, and so the result, does not depend on the
//! thread count.

use super::evaluate::Evaluator;
use super::optimise::{minimise, UnitCost};
use super::space::{Combination, Point, Space};
use super::spec::{Method, Optimiser};
use serde::Serialize;

/// Stream numbers reserved for each combination.
pub const STREAMS: usize = 1024;

/// A cost over the designs of a mixed space, told which stream and request asks.
pub trait PointCost: Sync {
    fn cost(&self, stream: usize, seq: usize, point: &Point) -> f64;
}

impl PointCost for Evaluator<'_> {
    fn cost(&self, stream: usize, seq: usize, point: &Point) -> f64 {
        self.evaluate_point(stream, seq, point).cost
    }
}

/// How one combination was searched.
#[derive(Debug, Clone, Serialize)]
pub struct CombinationSearch {
    /// The option of each categorical variable (null: numeric or inactive).
    pub combination: Combination,
    /// In words.
    pub label: String,
    /// Numeric variables searched.
    pub dimensions: usize,
    /// Evaluations allotted.
    pub budget: usize,
    /// First stream number of its records.
    pub first_stream: usize,
    /// Why each of its optimiser streams stopped.
    pub stopped: Vec<String>,
}

/// What a mixed search did.
#[derive(Debug, Clone, Serialize)]
pub struct MixedSearch {
    /// "per-combination" or "relaxed particle swarm".
    pub strategy: String,
    pub combinations: Vec<CombinationSearch>,
}

struct Sub<'a> {
    space: &'a Space,
    cost: &'a dyn PointCost,
    combo: &'a Combination,
    first_stream: usize,
}

impl UnitCost for Sub<'_> {
    fn cost(&self, stream: usize, seq: usize, unit: &[f64]) -> f64 {
        let p = self.space.point(self.combo, unit);
        self.cost.cost(self.first_stream + stream, seq, &p)
    }
}

/// The relaxed encoding: one coordinate per variable (a categorical one
/// picks its option by interval).
struct Relaxed<'a> {
    space: &'a Space,
    cost: &'a dyn PointCost,
}

/// The design of the relaxed encoding at `unit` (one coordinate per
/// variable; a categorical one picks its choice by equal intervals).
pub fn relaxed_point(space: &Space, unit: &[f64]) -> Point {
    let vars = &space.variables;
    let mut combo: Combination = vars
        .iter()
        .zip(unit)
        .map(|(v, u)| {
            let k = v.options().len();
            (k > 0).then(|| ((u * k as f64).floor() as usize).min(k - 1))
        })
        .collect();
    for i in 0..vars.len() {
        if !space.active(i, &combo) {
            combo[i] = None;
        }
    }
    let dims = space.numeric_dims(&combo);
    let sub: Vec<f64> = dims.iter().map(|&i| unit[i]).collect();
    space.point(&combo, &sub)
}

impl UnitCost for Relaxed<'_> {
    fn cost(&self, stream: usize, seq: usize, unit: &[f64]) -> f64 {
        self.cost
            .cost(stream, seq, &relaxed_point(self.space, unit))
    }
}

/// Budget shares proportional to dimension + 1, at least one each, summing to at most `budget`
/// (or to the number of combinations, if that is larger).
pub fn shares(dims: &[usize], budget: usize) -> Vec<usize> {
    let weight: usize = dims.iter().map(|d| d + 1).sum();
    dims.iter()
        .map(|d| {
            if *d == 0 {
                1
            } else {
                (budget * (d + 1) / weight.max(1)).max(d + 2)
            }
        })
        .collect()
}

/// Search a mixed space with the optimiser settings `op`, at most about
/// `budget` evaluations, seeded by `seed`.
pub fn search(
    space: &Space,
    cost: &dyn PointCost,
    op: &Optimiser,
    budget: usize,
    seed: u64,
) -> MixedSearch {
    let combos = space.combinations();
    if combos.len() > op.max_combinations {
        let relaxed = Relaxed { space, cost };
        let swarm = Optimiser {
            method: Method::ParticleSwarm,
            ..op.clone()
        };
        let stopped = minimise(&relaxed, space.variables.len(), &swarm, budget, seed);
        return MixedSearch {
            strategy: "relaxed particle swarm".into(),
            combinations: vec![CombinationSearch {
                combination: vec![None; space.variables.len()],
                label: format!("all {} combinations at once", combos.len()),
                dimensions: space.variables.len(),
                budget,
                first_stream: 0,
                stopped,
            }],
        };
    }
    let dims: Vec<usize> = combos.iter().map(|c| space.numeric_dims(c).len()).collect();
    let share = shares(&dims, budget);
    let mut out = Vec::with_capacity(combos.len());
    for (c, combo) in combos.iter().enumerate() {
        let first_stream = c * STREAMS;
        let d = dims[c];
        let stopped = if d == 0 {
            cost.cost(first_stream, 0, &space.point(combo, &[]));
            vec!["one design: no numeric variable".to_string()]
        } else {
            let sub = Sub {
                space,
                cost,
                combo,
                first_stream,
            };
            // the 1-D methods only for one dimension; otherwise the swarm
            let method = match op.method {
                Method::Brent | Method::GoldenSection if d != 1 => Method::ParticleSwarm,
                m => m,
            };
            let sub_op = Optimiser {
                method,
                ..op.clone()
            };
            let sub_seed = seed.wrapping_add((c as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15));
            minimise(&sub, d, &sub_op, share[c], sub_seed)
        };
        out.push(CombinationSearch {
            combination: combo.clone(),
            label: space.describe_combination(combo),
            dimensions: d,
            budget: share[c],
            first_stream,
            stopped,
        });
    }
    MixedSearch {
        strategy: "per-combination".into(),
        combinations: out,
    }
}
