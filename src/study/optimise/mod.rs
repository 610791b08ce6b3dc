//! The outer optimisers (argmin) over the unit cube of the study variables.
//!
//! Bounds: every method works on unit coordinates `u in [0, 1]^d`, mapped to
//! each variable's bounds (linearly, or in log space for `log = true`).
//! Particle swarm clamps its particles to the cube itself; Brent and golden
//! section bracket [0, 1]; Nelder-Mead's trial points are projected onto the
//! cube and evaluated there, with a cost surcharge of 1 per unit of distance
//! outside it so that the simplex comes back.
//!
//! Budget: each evaluation request is numbered within its stream; a request
//! past the stream's share of `study.budget` ends that optimiser run.
//! The 1-D methods are one stream; each of `swarms` particle swarms is one
//! stream (2i) and its polish another (2i + 1), with an equal share;
//! Nelder-Mead has one stream per start with an equal share. Swarms and
//! starts run in parallel.
//! The request order, and so the result, is the same for any thread count.

mod driver;
pub mod refine;

pub use driver::{search, CombinationBest, OptimiseReport, Searched};

use super::evaluate::{Evaluator, Record};
use super::mixed::{MixedSearch, PointCost};
use super::problem::Problem;
use super::spec::{Method, Optimiser, StudySpec};
use crate::config::Model;
use crate::study::journal::ShardBy;
use argmin::core::{CostFunction, Error, Executor, SendAlias, SyncAlias};
use argmin::solver::brent::BrentOpt;
use argmin::solver::goldensectionsearch::GoldenSectionSearch;
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use std::sync::Mutex;

/// The error that ends an optimiser run when its budget is spent.
#[derive(Debug, thiserror::Error)]
#[error("evaluation budget spent")]
struct BudgetSpent;

/// A study's cost at unit coordinates of its plain space, as the
/// optimisers minimise it.
struct UnitCost<'a, 'e>(&'a Evaluator<'e>);

impl Problem for UnitCost<'_, '_> {
    type Input = [f64];
    type Output = f64;

    fn evaluate(&self, stream: usize, seq: usize, unit: &[f64]) -> f64 {
        self.0.evaluate(stream, seq, unit).cost
    }
}

/// One optimiser stream's view of the study: a cost over unit coordinates.
struct Stream<'e> {
    ev: &'e dyn Problem<Input = [f64], Output = f64>,
    id: usize,
    next: Mutex<usize>,
    budget: usize,
    /// The least cost seen, its request number and its point (ties to the
    /// earlier request, so the thread count cannot change it).
    best: Mutex<Option<(f64, usize, Vec<f64>)>>,
}

impl<'e> Stream<'e> {
    fn new(ev: &'e dyn Problem<Input = [f64], Output = f64>, id: usize, budget: usize) -> Self {
        Stream {
            ev,
            id,
            next: Mutex::new(0),
            budget,
            best: Mutex::new(None),
        }
    }

    /// The point of the least cost seen.
    fn best_point(&self) -> Option<Vec<f64>> {
        let best = self.best.lock().expect("stream lock");
        best.as_ref().map(|(_, _, x)| x.clone())
    }
}

impl Stream<'_> {
    /// Reserve `n` request numbers; fewer if the budget runs out.
    fn reserve(&self, n: usize) -> (usize, usize) {
        let mut next = self.next.lock().expect("stream lock");
        let first = *next;
        let take = n.min(self.budget.saturating_sub(first));
        *next += take;
        (first, take)
    }

    fn cost_at(&self, seq: usize, x: &[f64]) -> f64 {
        let mut outside = 0.0;
        let unit: Vec<f64> = x
            .iter()
            .map(|&v| {
                let c = if v.is_finite() {
                    v.clamp(0.0, 1.0)
                } else {
                    0.5
                };
                outside += (v - c).abs();
                c
            })
            .collect();
        let cost = self.ev.evaluate(self.id, seq, &unit) + outside;
        let mut best = self.best.lock().expect("stream lock");
        let better = match &*best {
            None => true,
            Some((c, q, _)) => cost < *c || (cost == *c && seq < *q),
        };
        if better {
            *best = Some((cost, seq, unit));
        }
        cost
    }
}

impl CostFunction for &Stream<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        let (seq, take) = self.reserve(1);
        if take == 0 {
            return Err(BudgetSpent.into());
        }
        Ok(self.cost_at(seq, x))
    }

    /// A swarm's evaluations run in parallel, numbered in particle order.
    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, Error>
    where
        P: std::borrow::Borrow<Vec<f64>> + SyncAlias,
        f64: SendAlias,
        Self: SyncAlias,
    {
        let (first, take) = self.reserve(params.len());
        let owned: Vec<Vec<f64>> = params[..take].iter().map(|p| p.borrow().clone()).collect();
        let costs: Vec<f64> = owned
            .par_iter()
            .enumerate()
            .map(|(i, p)| self.cost_at(first + i, p))
            .collect();
        if take < params.len() {
            return Err(BudgetSpent.into());
        }
        Ok(costs)
    }
}

/// The same stream for the one-dimensional methods.
struct Line<'s, 'e>(&'s Stream<'e>);

impl CostFunction for Line<'_, '_> {
    type Param = f64;
    type Output = f64;

    fn cost(&self, x: &f64) -> Result<f64, Error> {
        self.0.cost(&vec![*x])
    }
}

/// Run a study's optimiser to its budget. Returns why each stream stopped.
pub fn run(ev: &Evaluator<'_>) -> Vec<String> {
    let s = run_search(ev);
    match s.mixed {
        None => s.stopped,
        Some(m) => m.combinations.into_iter().flat_map(|c| c.stopped).collect(),
    }
}

/// What a study's search did.
#[derive(Debug, Clone)]
pub struct Search {
    /// Why each stream stopped (a plain space).
    pub stopped: Vec<String>,
    /// The per-combination record of a mixed space.
    pub mixed: Option<MixedSearch>,
}

/// Run a study's search: the continuous method over the unit cube for a
/// plain space, the mixed search (see [`super::mixed`]) otherwise.
pub fn run_search(ev: &Evaluator<'_>) -> Search {
    let spec = ev.spec;
    if ev.space.is_plain() {
        Search {
            stopped: minimise(
                &UnitCost(ev),
                spec.variables.len(),
                &spec.optimiser,
                spec.study.budget,
                spec.study.seed,
            ),
            mixed: None,
        }
    } else {
        let m = super::mixed::search(
            &ev.space,
            &PointCost(ev),
            &spec.optimiser,
            spec.study.budget,
            spec.study.seed,
        );
        Search {
            stopped: Vec::new(),
            mixed: Some(m),
        }
    }
}

/// Minimise `ev`'s cost over `[0, 1]^d` with the method `op`, at most
/// `budget` evaluations, seeded by `seed`. Returns why each stream stopped.
pub fn minimise(
    ev: &dyn Problem<Input = [f64], Output = f64>,
    d: usize,
    op: &Optimiser,
    budget: usize,
    seed: u64,
) -> Vec<String> {
    match op.method {
        Method::ParticleSwarm => {
            // independent swarms, each on its own streams (2i for the swarm,
            // 2i + 1 for its polish) with an equal share of the budget, the
            // first one seeded by `seed` itself so that one swarm is the
            // plain method
            let swarms = op.swarms.max(1);
            (0..swarms)
                .into_par_iter()
                .map(|i| {
                    let share = budget / swarms + usize::from(i < budget % swarms);
                    let sub_seed = seed.wrapping_add((i as u64).wrapping_mul(SWARM_SEED_STRIDE));
                    let stopped = swarm(ev, d, op, share, sub_seed, SWARM_STREAMS * i);
                    if swarms == 1 {
                        stopped
                    } else {
                        stopped
                            .into_iter()
                            .map(|s| format!("swarm {}: {s}", i + 1))
                            .collect()
                    }
                })
                .collect::<Vec<_>>()
                .concat()
        }
        Method::NelderMead => {
            let starts = op.starts;
            let share = (budget / starts).max(Optimiser::least_per_start(d));
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let points: Vec<Vec<f64>> = (0..starts)
                .map(|s| {
                    if s == 0 {
                        vec![0.5; d]
                    } else {
                        (0..d).map(|_| rng.random_range(0.05..0.95)).collect()
                    }
                })
                .collect();
            points
                .par_iter()
                .enumerate()
                .map(|(s, x0)| {
                    let stream = Stream::new(ev, s, share);
                    ended(nelder_mead(&stream, x0.clone(), 0.15, op.tolerance))
                })
                .collect()
        }
        Method::Brent | Method::GoldenSection => {
            let stream = Stream::new(ev, 0, budget);
            let line = Line(&stream);
            let r = if op.method == Method::Brent {
                let solver = BrentOpt::new(0.0, 1.0).set_tolerance(1e-8, op.tolerance);
                Executor::new(line, solver)
                    .configure(|s| s.max_iters(budget as u64))
                    .run()
                    .map(|r| format!("{:?}", r.state().termination_status))
            } else {
                GoldenSectionSearch::new(0.0, 1.0)
                    .and_then(|g| g.with_tolerance(op.tolerance))
                    .and_then(|solver| {
                        Executor::new(line, solver)
                            .configure(|s| s.param(0.5).max_iters(budget as u64))
                            .run()
                            .map(|r| format!("{:?}", r.state().termination_status))
                    })
            };
            vec![ended(r)]
        }
    }
}

/// Optimiser streams of one swarm: the swarm's (`SWARM_STREAMS * i`) and
/// its polish's (the next), read back by the reports and the shards.
pub const SWARM_STREAMS: usize = 2;

/// Seeds of a study's swarms after the first, apart from each other and
/// from the per-combination seeds of a mixed space.
const SWARM_SEED_STRIDE: u64 = 0xbf58_476d_1ce4_e5b9;

/// One particle swarm of `budget` evaluations on stream `stream`, its
/// polish (if any) on `stream + 1`. Returns why each stopped.
fn swarm(
    ev: &dyn Problem<Input = [f64], Output = f64>,
    d: usize,
    op: &Optimiser,
    budget: usize,
    seed: u64,
    stream: usize,
) -> Vec<String> {
    let polish = polish_budget(op, d, budget);
    let search = Stream::new(ev, stream, budget - polish);
    let solver = ParticleSwarm::new((vec![0.0; d], vec![1.0; d]), op.particles)
        .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(seed));
    let iters = ((budget - polish) / op.particles) as u64 + 1;
    let r = Executor::new(&search, solver)
        .configure(|s| s.max_iters(iters))
        .run()
        .map(|r| format!("{:?}", r.state().termination_status));
    let mut stopped = vec![ended(r)];
    if let (true, Some(x0)) = (polish > 0, search.best_point()) {
        let local = Stream::new(ev, stream + 1, polish);
        stopped.push(format!(
            "polish: {}",
            ended(nelder_mead(&local, x0, POLISH_STEP, op.tolerance))
        ));
    }
    stopped
}

/// Why an optimiser run ended, for the report.
fn ended(r: Result<String, Error>) -> String {
    match r {
        Ok(s) => s,
        Err(e) if e.is::<BudgetSpent>() => "evaluation budget spent".to_string(),
        Err(e) => format!("optimiser stopped: {e}"),
    }
}

/// Side of the polish's first simplex in unit coordinates: local, a third
/// of a fresh Nelder-Mead start's 0.15.
const POLISH_STEP: f64 = 0.05;

/// The share of a swarm's budget that polishes its best point: none where
/// it would not pay for a simplex and a few moves.
fn polish_budget(op: &Optimiser, d: usize, budget: usize) -> usize {
    let polish = (op.polish * budget as f64).round() as usize;
    if polish >= 3 * (d + 1) && budget - polish >= op.particles {
        polish
    } else {
        0
    }
}

/// Nelder-Mead on `stream` from `x0`, its first simplex `step` along each
/// axis (inward at the box's edge), until the simplex's spread falls below
/// `tolerance` or the stream's budget is spent.
fn nelder_mead(
    stream: &Stream<'_>,
    x0: Vec<f64>,
    step: f64,
    tolerance: f64,
) -> Result<String, Error> {
    let mut simplex = vec![x0.clone()];
    for i in 0..x0.len() {
        let mut v = x0.clone();
        v[i] = if v[i] + step <= 1.0 {
            v[i] + step
        } else {
            v[i] - step
        };
        simplex.push(v);
    }
    let iters = 10 * stream.budget as u64;
    NelderMead::new(simplex)
        .with_sd_tolerance(tolerance * tolerance)
        .and_then(|nm| {
            Executor::new(stream, nm)
                .configure(|s| s.max_iters(iters))
                .run()
                .map(|r| format!("{:?}", r.state().termination_status))
        })
}

/// How a study's search divides among shards, if it does: by start for
/// Nelder-Mead, by search (each swarm with its polish, each combination of
/// a mixed space searched on its own) where there are several, `None` for
/// one search, whose evaluations depend on each other's results.
pub fn shard_division(spec: &StudySpec, base: &Model) -> Option<ShardBy> {
    let op = &spec.optimiser;
    if op.method == Method::NelderMead {
        return Some(ShardBy::Stream);
    }
    let combinations = if spec.is_mixed() {
        super::space::Space::new(&spec.variables, base)
            .map(|s| s.combinations().len())
            .unwrap_or(1)
    } else {
        1
    };
    // a mixed space's numeric subspaces fall back on swarms (study::mixed)
    let swarms = if op.method == Method::ParticleSwarm || spec.is_mixed() {
        op.swarms
    } else {
        1
    };
    // past max_combinations, one relaxed search over them all
    let searches = if combinations <= op.max_combinations {
        combinations * swarms
    } else {
        swarms
    };
    (searches > 1).then_some(ShardBy::Swarm(op.swarms))
}

/// The best feasible record of each of `swarms` swarms (with its polish)
/// whose streams start at `first_stream`: how much one swarm's answer
/// depends on its seed.
pub fn swarm_bests(records: &[Record], first_stream: usize, swarms: usize) -> Vec<Option<&Record>> {
    (0..swarms)
        .map(|i| {
            let first = first_stream + SWARM_STREAMS * i;
            let own = first..first + SWARM_STREAMS;
            best(records.iter().filter(|r| own.contains(&r.stream)))
        })
        .collect()
}

/// The best feasible record: least cost, ties to the earliest request.
pub fn best<'a>(records: impl IntoIterator<Item = &'a Record>) -> Option<&'a Record> {
    records
        .into_iter()
        .filter(|r| r.eval.feasible)
        .min_by(|a, b| a.eval.cost.total_cmp(&b.eval.cost))
}

/// A reach-margin constraint on a study that can choose the gear: the
/// note that the gear meets it trivially (it has no reach limit).
pub fn gear_margin_note(spec: &StudySpec, base: &Model) -> Option<&'static str> {
    let gear_possible = base.is_gear()
        || spec.variables.iter().any(|v| {
            v.key == "mechanism.kind" && v.options().iter().any(|c| c.as_str() == Some("gear"))
        });
    (gear_possible
        && spec
            .constraints
            .iter()
            .any(|c| c.score == "min_reach_margin"))
    .then_some(
        "note: the min_reach_margin constraint is met trivially by the gear, which has no reach limit; it binds only the dyad",
    )
}
