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
use super::optimise::minimise;
use super::problem::Problem;
use super::space::{Combination, Level, Point, Space};
use super::spec::{Method, Optimiser};
use crate::config::Model;
use serde::Serialize;

/// Stream numbers reserved for each combination.
pub const STREAMS: usize = 1024;

/// A study's cost of a design of its mixed space, as the mixed search
/// minimises it.
pub struct PointCost<'a, 'e>(pub &'a Evaluator<'e>);

impl Problem for PointCost<'_, '_> {
    type Input = Point;
    type Output = f64;

    fn evaluate(&self, stream: usize, seq: usize, point: &Point) -> f64 {
        self.0.evaluate_point(stream, seq, point).cost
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

/// One combination's numeric subspace, at unit coordinates.
struct Sub<'a> {
    space: &'a Space,
    cost: &'a dyn Problem<Input = Point, Output = f64>,
    combo: &'a Combination,
    first_stream: usize,
}

impl Problem for Sub<'_> {
    type Input = [f64];
    type Output = f64;

    fn evaluate(&self, stream: usize, seq: usize, unit: &[f64]) -> f64 {
        let p = self.space.point(self.combo, unit);
        self.cost.evaluate(self.first_stream + stream, seq, &p)
    }
}

/// The relaxed encoding: one coordinate per variable (a categorical one
/// picks its option by interval).
struct Relaxed<'a> {
    space: &'a Space,
    cost: &'a dyn Problem<Input = Point, Output = f64>,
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

/// The relaxed encoding of a design whose unset variables stand at the base
/// (a baseline): its unit coordinates, and the same design with every
/// active variable set explicitly, to the exact value it stands for, so
/// that evaluating that design is evaluating the baseline itself (the unit
/// coordinates decode to it only up to rounding). None where the encoding
/// cannot hold the design: a base value outside the variable's bounds or
/// choices, or a number on a categorical variable's `range` choice.
pub fn relaxed_unit(space: &Space, base: &Model, p: &Point) -> Option<(Vec<f64>, Point)> {
    let vars = &space.variables;
    // a number on a categorical variable's range would share its coordinate
    // with the choice
    if vars
        .iter()
        .zip(&p.levels)
        .any(|(v, l)| v.is_categorical() && *l == Level::Number)
    {
        return None;
    }
    let combo = space.choices_in_effect(base, p);
    let numbers = space.explicit_numbers(base, p);
    let n = vars.len();
    let mut unit = vec![0.5; n];
    let mut explicit = Point {
        values: vec![0.0; n],
        levels: vec![Level::Inactive; n],
    };
    for (i, v) in vars.iter().enumerate() {
        if !space.active(i, &combo) {
            continue;
        }
        if v.is_categorical() {
            let k = combo[i].filter(|&k| !v.is_range(k))?;
            unit[i] = (k as f64 + 0.5) / v.options().len() as f64;
            explicit.levels[i] = Level::Choice(k);
            continue;
        }
        let x = (numbers.levels[i] == Level::Number).then(|| numbers.values[i])?;
        if !(x >= v.min && x <= v.max) {
            return None;
        }
        unit[i] = v.unit(x);
        explicit.values[i] = x;
        explicit.levels[i] = Level::Number;
    }
    // the unit coordinates must decode to the same choices and numbers
    (relaxed_point(space, &unit).levels == explicit.levels).then_some((unit, explicit))
}

impl Problem for Relaxed<'_> {
    type Input = [f64];
    type Output = f64;

    fn evaluate(&self, stream: usize, seq: usize, unit: &[f64]) -> f64 {
        self.cost
            .evaluate(stream, seq, &relaxed_point(self.space, unit))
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

/// The method that searches `d` numeric dimensions of a subspace: the
/// study's, except the 1-D methods, which search only one; otherwise the
/// swarm.
pub fn method_for(method: Method, d: usize) -> Method {
    match method {
        Method::Brent | Method::GoldenSection if d != 1 => Method::ParticleSwarm,
        m => m,
    }
}

/// Search a mixed space with the optimiser settings `op`, at most about
/// `budget` evaluations, seeded by `seed`.
pub fn search(
    space: &Space,
    cost: &dyn Problem<Input = Point, Output = f64>,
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
            cost.evaluate(first_stream, 0, &space.point(combo, &[]));
            vec!["one design: no numeric variable".to_string()]
        } else {
            let sub = Sub {
                space,
                cost,
                combo,
                first_stream,
            };
            let sub_op = Optimiser {
                method: method_for(op.method, d),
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
