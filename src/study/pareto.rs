//! Trade-off fronts: NSGA-II (Deb et al. 2002) over the unit cube, the
//! non-dominated set, the hypervolume and the knee.
//!
//! Objectives are minimised (a maximised score enters negated). Constraints
//! use Deb's constrained domination: a feasible design dominates an
//! infeasible one, and of two infeasible designs the smaller violation wins.
//! Offspring come from binary tournaments, Deb's bounded simulated binary
//! crossover (eta 15, probability 0.9, each coordinate with probability
//! 0.5) and polynomial mutation (eta 20, probability 1/d per coordinate), all drawn from one seeded generator in a fixed
//! order; a generation's evaluations run in parallel and are numbered in
//! population order, so the result does not depend on the thread count.
//! Categorical variables use the relaxed encoding of [`super::mixed`].

use super::problem::Problem;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;

/// One evaluated member.
#[derive(Debug, Clone)]
pub struct Member {
    pub unit: Vec<f64>,
    pub objectives: Vec<f64>,
    pub violation: f64,
    /// Request number.
    pub seq: usize,
}

/// Whether `a` dominates `b` under constrained domination.
pub fn dominates(a: &Member, b: &Member) -> bool {
    if a.violation > 0.0 || b.violation > 0.0 {
        return a.violation < b.violation;
    }
    dominates_objectives(&a.objectives, &b.objectives)
}

/// Pareto domination of objective vectors (minimised).
pub fn dominates_objectives(a: &[f64], b: &[f64]) -> bool {
    let mut strictly = false;
    for (x, y) in a.iter().zip(b) {
        if x > y {
            return false;
        }
        if x < y {
            strictly = true;
        }
    }
    strictly
}

/// Fast non-dominated sorting: the fronts as index lists, best first.
pub fn fronts(pop: &[Member]) -> Vec<Vec<usize>> {
    let n = pop.len();
    let mut dominated_by = vec![0usize; n];
    let mut dominates_list: Vec<Vec<usize>> = vec![Vec::new(); n];
    for i in 0..n {
        for j in (i + 1)..n {
            if dominates(&pop[i], &pop[j]) {
                dominates_list[i].push(j);
                dominated_by[j] += 1;
            } else if dominates(&pop[j], &pop[i]) {
                dominates_list[j].push(i);
                dominated_by[i] += 1;
            }
        }
    }
    let mut out = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&i| dominated_by[i] == 0).collect();
    while !current.is_empty() {
        let mut next = Vec::new();
        for &i in &current {
            for &j in &dominates_list[i] {
                dominated_by[j] -= 1;
                if dominated_by[j] == 0 {
                    next.push(j);
                }
            }
        }
        next.sort_unstable();
        out.push(current);
        current = next;
    }
    out
}

/// Crowding distance of each member of one front (infinite at the extremes).
pub fn crowding(pop: &[Member], front: &[usize]) -> Vec<f64> {
    let m = pop[front[0]].objectives.len();
    let mut d = vec![0.0; front.len()];
    for k in 0..m {
        let mut order: Vec<usize> = (0..front.len()).collect();
        order.sort_by(|&a, &b| {
            pop[front[a]].objectives[k]
                .total_cmp(&pop[front[b]].objectives[k])
                .then(a.cmp(&b))
        });
        let lo = pop[front[order[0]]].objectives[k];
        let hi = pop[front[*order.last().unwrap()]].objectives[k];
        d[order[0]] = f64::INFINITY;
        d[*order.last().unwrap()] = f64::INFINITY;
        if hi > lo {
            for w in 1..order.len().saturating_sub(1) {
                let prev = pop[front[order[w - 1]]].objectives[k];
                let next = pop[front[order[w + 1]]].objectives[k];
                d[order[w]] += (next - prev) / (hi - lo);
            }
        }
    }
    d
}

/// NSGA-II settings.
#[derive(Debug, Clone, Copy)]
pub struct Nsga2 {
    pub population: usize,
    /// Total evaluations, the initial population included.
    pub budget: usize,
    pub seed: u64,
}

/// Deb's bounded simulated binary crossover of one coordinate in [0, 1].
fn sbx(rng: &mut Xoshiro256PlusPlus, a: f64, b: f64) -> (f64, f64) {
    const ETA: f64 = 15.0;
    if (a - b).abs() <= 1e-14 {
        return (a, b);
    }
    let (lo, hi) = (a.min(b), a.max(b));
    let u: f64 = rng.random();
    let spread = |beta: f64| {
        let alpha = 2.0 - beta.powf(-(ETA + 1.0));
        if u <= 1.0 / alpha {
            (u * alpha).powf(1.0 / (ETA + 1.0))
        } else {
            (1.0 / (2.0 - u * alpha)).powf(1.0 / (ETA + 1.0))
        }
    };
    let q1 = spread(1.0 + 2.0 * lo / (hi - lo));
    let q2 = spread(1.0 + 2.0 * (1.0 - hi) / (hi - lo));
    let c1 = (0.5 * ((lo + hi) - q1 * (hi - lo))).clamp(0.0, 1.0);
    let c2 = (0.5 * ((lo + hi) + q2 * (hi - lo))).clamp(0.0, 1.0);
    if rng.random::<f64>() < 0.5 {
        (c2, c1)
    } else {
        (c1, c2)
    }
}

fn mutate(rng: &mut Xoshiro256PlusPlus, x: f64) -> f64 {
    const ETA: f64 = 20.0;
    let u: f64 = rng.random();
    let delta = if u < 0.5 {
        (2.0 * u + (1.0 - 2.0 * u) * (1.0 - x).powf(ETA + 1.0)).powf(1.0 / (ETA + 1.0)) - 1.0
    } else {
        1.0 - (2.0 * (1.0 - u) + 2.0 * (u - 0.5) * x.powf(ETA + 1.0)).powf(1.0 / (ETA + 1.0))
    };
    (x + delta).clamp(0.0, 1.0)
}

/// Rank and crowding of every member of a population.
fn rank_and_crowd(pop: &[Member]) -> (Vec<usize>, Vec<f64>) {
    let mut rank = vec![0; pop.len()];
    let mut crowd = vec![0.0; pop.len()];
    for (r, f) in fronts(pop).iter().enumerate() {
        let c = crowding(pop, f);
        for (k, &i) in f.iter().enumerate() {
            rank[i] = r;
            crowd[i] = c[k];
        }
    }
    (rank, crowd)
}

/// Run NSGA-II over `[0, 1]^d`, asking `cost` for a design's objectives (to
/// minimise) and its constraint violation (0 when feasible), every request
/// on stream 0. The first population is drawn at random and `seeds` join
/// it (within the budget), evaluated after the random members. Returns
/// every member evaluated, in request order.
pub fn run(
    cost: &dyn Problem<Input = [f64], Output = (Vec<f64>, f64)>,
    d: usize,
    s: &Nsga2,
    seeds: &[Vec<f64>],
) -> Vec<Member> {
    let n = s.population.max(4) & !1;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(s.seed);
    let mut all: Vec<Member> = Vec::new();
    let eval = |first: usize, xs: Vec<Vec<f64>>| -> Vec<Member> {
        xs.into_par_iter()
            .enumerate()
            .map(|(i, unit)| {
                let (objectives, violation) = cost.evaluate(0, first + i, &unit);
                Member {
                    unit,
                    objectives,
                    violation,
                    seq: first + i,
                }
            })
            .collect()
    };
    let first_n = n.min(s.budget);
    let mut init: Vec<Vec<f64>> = (0..first_n)
        .map(|_| (0..d).map(|_| rng.random::<f64>()).collect())
        .collect();
    // the seeds join the random members (which they leave as they are, and
    // diverse); the first selection brings the population back to n
    init.extend(seeds.iter().take(s.budget - first_n).cloned());
    let mut pop = eval(0, init);
    all.extend(pop.iter().cloned());
    while all.len() < s.budget {
        let (rank, crowd) = rank_and_crowd(&pop);
        let better = |a: usize, b: usize| {
            if rank[a] != rank[b] {
                rank[a] < rank[b]
            } else {
                crowd[a] > crowd[b]
            }
        };
        let take = n.min(s.budget - all.len());
        let mut kids: Vec<Vec<f64>> = Vec::with_capacity(take + 1);
        while kids.len() < take {
            let mut pick = || {
                let a = rng.random_range(0..pop.len());
                let b = rng.random_range(0..pop.len());
                if better(a, b) {
                    a
                } else {
                    b
                }
            };
            let (p1, p2) = (pick(), pick());
            let (mut c1, mut c2) = (pop[p1].unit.clone(), pop[p2].unit.clone());
            if rng.random::<f64>() < 0.9 {
                for k in 0..d {
                    if rng.random::<f64>() < 0.5 {
                        let (x, y) = sbx(&mut rng, c1[k], c2[k]);
                        c1[k] = x;
                        c2[k] = y;
                    }
                }
            }
            for c in [&mut c1, &mut c2] {
                for x in c.iter_mut() {
                    if rng.random::<f64>() < 1.0 / d as f64 {
                        *x = mutate(&mut rng, *x);
                    }
                }
            }
            kids.push(c1);
            kids.push(c2);
        }
        kids.truncate(take);
        let offspring = eval(all.len(), kids);
        all.extend(offspring.iter().cloned());
        // environmental selection from parents and offspring
        let mut merged = pop;
        merged.extend(offspring);
        let mut next: Vec<Member> = Vec::with_capacity(n);
        for f in fronts(&merged) {
            if next.len() + f.len() <= n {
                next.extend(f.iter().map(|&i| merged[i].clone()));
            } else {
                let c = crowding(&merged, &f);
                let mut order: Vec<usize> = (0..f.len()).collect();
                order.sort_by(|&a, &b| c[b].total_cmp(&c[a]).then(a.cmp(&b)));
                for &k in order.iter().take(n - next.len()) {
                    next.push(merged[f[k]].clone());
                }
                break;
            }
        }
        pop = next;
    }
    all
}

/// Indices of the feasible, non-dominated members (duplicates kept once), in order.
pub fn non_dominated(all: &[Member]) -> Vec<usize> {
    let feasible: Vec<usize> = (0..all.len())
        .filter(|&i| all[i].violation == 0.0)
        .collect();
    let mut out: Vec<usize> = Vec::new();
    for &i in &feasible {
        let dominated = feasible
            .iter()
            .any(|&j| dominates_objectives(&all[j].objectives, &all[i].objectives));
        let duplicate = out.iter().any(|&j| all[j].objectives == all[i].objectives);
        if !dominated && !duplicate {
            out.push(i);
        }
    }
    out
}

/// The hypervolume (minimised objectives) dominated by `points` and bounded
/// by `reference`; points not strictly better than the reference in every
/// objective add nothing. Exact for two and three objectives.
pub fn hypervolume(points: &[Vec<f64>], reference: &[f64]) -> f64 {
    let pts: Vec<&Vec<f64>> = points
        .iter()
        .filter(|p| p.iter().zip(reference).all(|(x, r)| x < r))
        .collect();
    // no point dominates anything, whatever the reference
    if pts.is_empty() {
        return 0.0;
    }
    match reference.len() {
        2 => hv2(
            &pts.iter().map(|p| [p[0], p[1]]).collect::<Vec<_>>(),
            [reference[0], reference[1]],
        ),
        3 => {
            // slices along the third objective
            let mut order: Vec<&Vec<f64>> = pts.clone();
            order.sort_by(|a, b| a[2].total_cmp(&b[2]));
            let mut total = 0.0;
            for (k, p) in order.iter().enumerate() {
                let top = order.get(k + 1).map_or(reference[2], |q| q[2]);
                let slab = top - p[2];
                if slab <= 0.0 {
                    continue;
                }
                let below: Vec<[f64; 2]> = order[..=k].iter().map(|q| [q[0], q[1]]).collect();
                total += slab * hv2(&below, [reference[0], reference[1]]);
            }
            total
        }
        _ => f64::NAN,
    }
}

fn hv2(points: &[[f64; 2]], r: [f64; 2]) -> f64 {
    let mut p: Vec<[f64; 2]> = points.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut area = 0.0;
    let mut y = r[1];
    for q in p {
        if q[1] < y {
            area += (r[0] - q[0]) * (y - q[1]);
            y = q[1];
        }
    }
    area
}

/// The knee of a front (minimised objectives): the point farthest below
/// the line through the two extremes in normalised objectives (two
/// objectives; nearest the ideal point where no point lies below that
/// line), or nearest the ideal point (three).
pub fn knee(points: &[Vec<f64>]) -> Option<usize> {
    if points.is_empty() {
        return None;
    }
    let m = points[0].len();
    let lo: Vec<f64> = (0..m)
        .map(|k| points.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min))
        .collect();
    let hi: Vec<f64> = (0..m)
        .map(|k| {
            points
                .iter()
                .map(|p| p[k])
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .collect();
    let norm = |p: &Vec<f64>| -> Vec<f64> {
        (0..m)
            .map(|k| {
                if hi[k] > lo[k] {
                    (p[k] - lo[k]) / (hi[k] - lo[k])
                } else {
                    0.0
                }
            })
            .collect()
    };
    let ideal = |p: &Vec<f64>| -norm(p).iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut score: Vec<f64> = if m == 2 {
        // the extremes in normalised form are (0, 1) and (1, 0): distance below x + y = 1
        points
            .iter()
            .map(|p| {
                let q = norm(p);
                (1.0 - q[0] - q[1]) / 2f64.sqrt()
            })
            .collect()
    } else {
        points.iter().map(ideal).collect()
    };
    // a straight or concave front has no bulge: take the point nearest the ideal
    if m == 2 && score.iter().all(|v| *v <= 1e-12) {
        score = points.iter().map(ideal).collect();
    }
    (0..points.len()).max_by(|&a, &b| score[a].total_cmp(&score[b]).then(b.cmp(&a)))
}
