//! The refinement of a search's answer (`optimiser.refine`): each numeric
//! variable tuned alone from a design, the others held there, in sweeps
//! until one gains nothing (at most [`MAX_SWEEPS`]). On a staircase
//! objective a search can stop where one variable moved alone still
//! gains; refined, the answer is no longer left there (as far as this 1-D
//! search sees, and unless every sweep gains).
//!
//! It also starts from each design the study file names (`[[design]]`,
//! [`crate::study::spec::KnownDesign`]): an engineer's own, or another
//! search's answer, swept like the search's best, so that the answer is
//! never worse than a design already known.
//!
//! In a space with categorical variables the refinement starts from more
//! than the best design ([`starts`]): from each combination's best, and
//! from each combination's best carried into every other combination,
//! the numbers they share taken from it. That is the move an engineer
//! makes by hand: switch the controller on at the best uncontrolled
//! design, tune the controller for it, then tune everything. So a carried
//! design's own numbers (those the other combination does not have) are
//! first searched with the carried ones held (the study's method, with
//! one search's share of the combination's budget: [`carried_budget`]),
//! and the sweeps start from the best of that. The combinations' searches
//! run apart and settle in basins of their own; the carried design can
//! lie in one that the other combination's search never found.
//!
//! Each variable's move is [`crate::study::baselines::alone`]'s grid and
//! golden section on a stream of its own ([`REFINE_STREAM`] on), so the
//! refinement is journalled, resumable, the same for any thread count,
//! and run once after the shards of a split study are merged. Its
//! evaluations lie outside the search's budget, as the baselines' do.

use super::minimise;
use crate::study::baselines::{alone, BASELINE_STREAM};
use crate::study::evaluate::{Evaluator, Record};
use crate::study::mixed::{method_for, shares};
use crate::study::problem::Problem;
use crate::study::space::{Level, Point};
use crate::study::spec::{Method, Optimiser};
use rayon::prelude::*;
use std::sync::Mutex;

/// First stream of the refinement's records (after the baselines').
pub const REFINE_STREAM: usize = BASELINE_STREAM + (1 << 20);

/// Streams of one start: its sweeps (one stream per sweep and variable),
/// the carried design's own evaluation, then the carried search's.
pub const START_STREAMS: usize = 1 << 12;

/// The most sweeps over the variables.
pub const MAX_SWEEPS: usize = 3;

/// Where a refinement starts.
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    /// Where it comes from, in words.
    pub from: String,
    pub point: Point,
    /// Its cost where a search record holds it; `None` for a carried
    /// design, which is evaluated first.
    pub cost: Option<f64>,
    /// Its objective where a search record holds it.
    pub objective: Option<f64>,
    /// A carried design's numbers taken from the other combination, held
    /// while its own are searched (empty for a combination's own best).
    pub held: Vec<usize>,
    /// A design the study file names (`[[design]]`): evaluated, then
    /// swept like the search's best, with no search of its own.
    pub known: bool,
}

/// The refinement's starts from the search's `records`: the best feasible
/// design first, then the study file's known designs (`[[design]]`); then,
/// in a space with categorical variables, each other
/// combination's best, and each combination's best carried into the best
/// design's combination and the best design's combination's best carried
/// into each other one (its numbers where both have them, the rest the
/// other's best), in the order of
/// [`crate::study::space::Space::combinations`]. Repeats are dropped. So
/// k combinations give at most 2 (k - 1) carried designs, not k (k - 1).
pub fn starts(ev: &Evaluator<'_>, records: &[Record]) -> Vec<Start> {
    let Some(best) = super::best(records) else {
        return Vec::new();
    };
    let mut out = vec![Start {
        from: "the search's best".into(),
        point: Evaluator::point_of(&best.eval),
        cost: Some(best.eval.cost),
        objective: best.eval.objective,
        held: Vec::new(),
        known: false,
    }];
    // the study file's own designs (checked when the study was loaded)
    for (i, d) in ev.spec.designs.iter().enumerate() {
        if let Ok(point) = d.point(i, &ev.space, &ev.base) {
            if !out.iter().any(|o| o.point == point) {
                out.push(Start {
                    from: format!("the study's design \"{}\"", d.name),
                    point,
                    cost: None,
                    objective: None,
                    held: Vec::new(),
                    known: true,
                });
            }
        }
    }
    if ev.space.is_plain() {
        return out;
    }
    let of: Vec<_> = records
        .iter()
        .map(|r| ev.space.combination_of(&Evaluator::point_of(&r.eval)))
        .collect();
    let best_combination = ev.space.combination_of(&Evaluator::point_of(&best.eval));
    let bests: Vec<(String, bool, &Record)> = ev
        .space
        .combinations()
        .into_iter()
        .filter_map(|combo| {
            let inside = records.iter().zip(&of).filter(|(_, c)| **c == combo);
            let label = ev.space.describe_combination(&combo);
            let is_best = combo == best_combination;
            super::best(inside.map(|(r, _)| r)).map(|r| (label, is_best, r))
        })
        .collect();
    let mut push = |s: Start| {
        if !out.iter().any(|o| o.point == s.point) {
            out.push(s);
        }
    };
    for (label, _, r) in &bests {
        push(Start {
            from: format!("the best of {label}"),
            point: Evaluator::point_of(&r.eval),
            cost: Some(r.eval.cost),
            objective: r.eval.objective,
            held: Vec::new(),
            known: false,
        });
    }
    for (into, into_best, t) in &bests {
        for (of, of_best, o) in &bests {
            let (target, source) = (Evaluator::point_of(&t.eval), Evaluator::point_of(&o.eval));
            // the pairs with the best design's combination on one side
            if source == target || !(*into_best || *of_best) {
                continue;
            }
            let held: Vec<usize> = (0..target.values.len())
                .filter(|&i| target.levels[i] == Level::Number && source.levels[i] == Level::Number)
                .collect();
            let mut p = target.clone();
            for &i in &held {
                p.values[i] = source.values[i];
            }
            push(Start {
                from: format!("the best of {of} carried into {into}"),
                point: p,
                cost: None,
                objective: None,
                held,
                known: false,
            });
        }
    }
    out
}

/// The budget of a carried design's search: one search's share (a swarm,
/// or a Nelder-Mead start) of its combination's share of `study.budget`,
/// and at most `study.budget / carried` (of `carried` carried designs),
/// so that all of them together spend no more than the search did.
pub fn carried_budget(ev: &Evaluator<'_>, point: &Point, carried: usize) -> usize {
    let combos = ev.space.combinations();
    let dims: Vec<usize> = combos
        .iter()
        .map(|c| ev.space.numeric_dims(c).len())
        .collect();
    let share = shares(&dims, ev.spec.study.budget);
    let combo = ev.space.combination_of(point);
    let c = combos.iter().position(|x| *x == combo).unwrap_or(0);
    let op = &ev.spec.optimiser;
    let searches = match op.method {
        Method::ParticleSwarm => op.swarms.max(1),
        Method::NelderMead => op.starts.max(1),
        _ => 1,
    };
    (share[c] / searches).min(ev.spec.study.budget / carried.max(1))
}

/// What one start of the refinement did, for the report.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Climb {
    /// Where it started, in words.
    pub from: String,
    /// The variables held while a carried design's own were searched.
    pub held: Vec<String>,
    /// The objective at the start (`None` where the design is infeasible).
    pub start_objective: Option<f64>,
    /// The best feasible objective the start reached, itself included.
    pub best_objective: Option<f64>,
    /// Its evaluations.
    pub evaluations: usize,
}

/// Refine from each of [`starts`] of `ev`'s search records; the moves
/// are `ev`'s records, so the study's best record afterwards is the best
/// refined design. The starts climb in parallel, each on streams of its
/// own. Returns what each start did.
pub fn refine(ev: &Evaluator<'_>) -> Vec<Climb> {
    let records = ev.records();
    let starts = starts(ev, &records);
    let carried = starts
        .iter()
        .filter(|s| s.cost.is_none() && !s.known)
        .count();
    let at_start: Vec<Option<f64>> = starts
        .par_iter()
        .enumerate()
        .map(|(k, s)| climb(ev, k, s, carried))
        .collect();
    let after = ev.records();
    let vars = &ev.spec.variables;
    starts
        .iter()
        .zip(at_start)
        .enumerate()
        .map(|(k, (s, start_objective))| {
            let first = REFINE_STREAM + k * START_STREAMS;
            let own: Vec<&Record> = after
                .iter()
                .filter(|r| (first..first + START_STREAMS).contains(&r.stream))
                .collect();
            let reached = super::best(own.iter().copied()).and_then(|r| r.eval.objective);
            let sense = ev.spec.objective.sense;
            let best_objective = match (start_objective, reached) {
                (Some(a), Some(b)) => Some(if sense.better(b, a) { b } else { a }),
                (a, b) => a.or(b),
            };
            Climb {
                from: s.from.clone(),
                held: if searched(ev, s).is_empty() {
                    Vec::new()
                } else {
                    s.held.iter().map(|&i| vars[i].key.clone()).collect()
                },
                start_objective,
                best_objective,
                evaluations: own.len(),
            }
        })
        .collect()
}

/// A design found on the way: whether it is feasible, its cost and its
/// request tag, in the order that ranks them (feasible first, then the
/// least cost, then the earliest request, so that no thread count changes
/// which is kept), and the design.
type Found = ((bool, f64, usize, usize), Point);

/// Whether a design of cost `c` (feasible `f`) replaces the current one:
/// a feasible design is left only for a cheaper feasible one, an
/// infeasible one for any feasible one or a smaller violation.
fn replaces(c: f64, f: bool, cost: f64, feasible: bool) -> bool {
    if feasible {
        f && c < cost
    } else {
        f || c < cost
    }
}

/// A design's variables `own` at unit coordinates, the rest held at
/// `point`'s values, on streams from `first`; it keeps the best it saw.
struct Held<'a, 'e> {
    ev: &'a Evaluator<'e>,
    point: &'a Point,
    own: &'a [usize],
    first: usize,
    best: Mutex<Option<Found>>,
}

impl Held<'_, '_> {
    fn at(&self, unit: &[f64]) -> Point {
        let mut q = self.point.clone();
        for (&i, &u) in self.own.iter().zip(unit) {
            q.values[i] = self.ev.spec.variables[i].value(u);
        }
        q
    }
}

impl Problem for Held<'_, '_> {
    type Input = [f64];
    type Output = f64;

    fn evaluate(&self, stream: usize, seq: usize, unit: &[f64]) -> f64 {
        let q = self.at(unit);
        let e = self.ev.evaluate_point(self.first + stream, seq, &q);
        let rank = (!e.feasible, e.cost, stream, seq);
        let mut best = self.best.lock().expect("held lock");
        let better = best.as_ref().is_none_or(|(r, _)| {
            let order = rank.0.cmp(&r.0).then(rank.1.total_cmp(&r.1));
            order.then((rank.2, rank.3).cmp(&(r.2, r.3))).is_lt()
        });
        if better {
            *best = Some((rank, q));
        }
        e.cost
    }
}

/// The variables a carried start searches with the held ones fixed: its
/// own numbers (none for a combination's own best).
fn searched(ev: &Evaluator<'_>, start: &Start) -> Vec<usize> {
    if start.cost.is_some() || start.known {
        return Vec::new();
    }
    let vars = &ev.spec.variables;
    (0..vars.len())
        .filter(|&i| {
            start.point.levels[i] == Level::Number
                && vars[i].has_range()
                && !start.held.contains(&i)
        })
        .collect()
}

/// Refine start number `k`: a carried design's own numbers searched
/// first, then sweeps of one variable at a time. Returns the objective
/// at the start (`None` where it is infeasible).
fn climb(ev: &Evaluator<'_>, k: usize, start: &Start, carried: usize) -> Option<f64> {
    let vars = &ev.spec.variables;
    let first = REFINE_STREAM + k * START_STREAMS;
    let mut point = start.point.clone();
    let (mut cost, mut feasible, at_start) = match start.cost {
        Some(c) => (c, true, start.objective),
        None => {
            let e = ev.evaluate_point(first + MAX_SWEEPS * vars.len(), 0, &point);
            let objective = e.objective.filter(|_| e.feasible);
            (e.cost, e.feasible, objective)
        }
    };
    let own = searched(ev, start);
    if !own.is_empty() {
        let held = Held {
            ev,
            point: &point,
            own: &own,
            first: first + MAX_SWEEPS * vars.len() + 1,
            best: Mutex::new(None),
        };
        let op = &ev.spec.optimiser;
        let budget = carried_budget(ev, &point, carried);
        if op.method == Method::NelderMead {
            // one start, from the carried design's own values
            let x0: Vec<f64> = own.iter().map(|&i| vars[i].unit(point.values[i])).collect();
            let stream = super::Stream::new(&held, 0, budget);
            let _ = super::nelder_mead(&stream, x0, 0.15, op.tolerance);
        } else {
            // one swarm (and its polish), or a 1-D method on one variable
            let one = Optimiser {
                method: method_for(op.method, own.len()),
                swarms: 1,
                ..op.clone()
            };
            let seed = ev.spec.study.seed;
            let seed = seed.wrapping_add((k as u64).wrapping_mul(CARRIED_SEED_STRIDE));
            minimise(&held, own.len(), &one, budget, seed);
        }
        if let Some(((infeasible, c, _, _), q)) = held.best.into_inner().expect("held lock") {
            if replaces(c, !infeasible, cost, feasible) {
                (point, cost, feasible) = (q, c, !infeasible);
            }
        }
    }
    for sweep in 0..MAX_SWEEPS {
        let mut gained = false;
        for (i, v) in vars.iter().enumerate() {
            if point.levels[i] != Level::Number || !v.has_range() {
                continue;
            }
            let stream = first + sweep * vars.len() + i;
            let at = |u: f64| {
                let mut q = point.clone();
                q.values[i] = v.value(u);
                q
            };
            let (u, e) = alone(|seq, u| ev.evaluate_point(stream, seq, &at(u)));
            if replaces(e.cost, e.feasible, cost, feasible) {
                point = at(u);
                (cost, feasible) = (e.cost, e.feasible);
                gained = true;
            }
        }
        if !gained {
            break;
        }
    }
    at_start
}

/// Seeds of the carried searches, apart from the swarms' and the
/// combinations' (see [`super::minimise`] and [`crate::study::mixed`]).
const CARRIED_SEED_STRIDE: u64 = 0x94d0_49bb_1331_11eb;
