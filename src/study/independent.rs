//! An independent search of a study's design space, to hold its answer
//! against: an optimum that a simple alternative beats is a defect.
//!
//! It shares no code with the study's optimisers (no argmin, no budget
//! streams, no swarm, polish or refinement): for each combination of the
//! categorical choices, a plain Nelder-Mead written here runs from seeded
//! random starts in the unit box, each with an equal share of the budget
//! and no stopping test. It scores designs with the study's own
//! [`Evaluator`], so it searches the same objective (the ensemble, the
//! constraints first).

use super::evaluate::Evaluator;
use super::space::Point;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Streams of the independent search's records, apart from any study's.
pub const STREAM: usize = 1 << 30;

/// What the independent search found.
#[derive(Debug, Clone)]
pub struct Found {
    /// The least cost (the objective as a minimiser sees it).
    pub cost: f64,
    /// The design, every variable that counts at it.
    pub point: Point,
    /// The design in words: `key = value, ...`.
    pub words: String,
    /// Evaluations asked for.
    pub evaluations: usize,
}

/// The best design `starts` Nelder-Mead starts per combination of `ev`'s
/// space find with `budget` evaluations in all (an equal share each);
/// `seed` draws the starts. The starts run in parallel; the answer is the
/// same on any number of threads.
pub fn search(ev: &Evaluator, starts: usize, budget: usize, seed: u64) -> Found {
    let combinations = ev.space.combinations();
    let starts = starts.max(1);
    let share = budget / (combinations.len() * starts);
    let jobs: Vec<(usize, usize)> = (0..combinations.len())
        .flat_map(|c| (0..starts).map(move |s| (c, s)))
        .collect();
    let runs: Vec<(f64, usize, Vec<f64>, usize)> = jobs
        .par_iter()
        .map(|&(c, start)| {
            let combo = &combinations[c];
            let d = ev.space.numeric_dims(combo).len();
            let mut state = seed ^ (start as u64 + 1).wrapping_mul(0x1234_5678_9abc_def1);
            let x0: Vec<f64> = (0..d).map(|_| uniform(&mut state)).collect();
            let stream = STREAM + c * starts + start;
            let seq = AtomicUsize::new(0);
            let f = |u: &[f64]| {
                let n = seq.fetch_add(1, Ordering::Relaxed);
                ev.evaluate_point(stream, n, &ev.space.point(combo, u)).cost
            };
            let (cost, u) = nelder_mead(&f, &x0, share);
            (cost, c, u, seq.into_inner())
        })
        .collect();
    let evaluations = runs.iter().map(|r| r.3).sum();
    // the least cost, ties to the first job
    let (cost, c, u, _) = runs
        .into_iter()
        .reduce(|a, b| if b.0 < a.0 { b } else { a })
        .expect("a space has at least one combination");
    let point = ev.space.point(&combinations[c], &u);
    Found {
        cost,
        words: ev.space.describe_point(&point),
        point,
        evaluations,
    }
}

/// SplitMix64: the starts' uniform numbers in [0, 1).
fn uniform(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

/// Nelder-Mead with the standard coefficients (reflection 1, expansion 2,
/// contraction 1/2, shrink 1/2) on `f` in the unit box, every point
/// clamped into it, from `x0` with a first simplex 0.15 along each axis
/// (inward at the box's edge), until `budget` evaluations are spent: the
/// least value found and where.
pub fn nelder_mead(f: &dyn Fn(&[f64]) -> f64, x0: &[f64], budget: usize) -> (f64, Vec<f64>) {
    let d = x0.len();
    if d == 0 || budget <= d + 1 {
        return (f(x0), x0.to_vec());
    }
    let clamp = |x: Vec<f64>| -> Vec<f64> { x.into_iter().map(|v| v.clamp(0.0, 1.0)).collect() };
    let used = std::cell::Cell::new(0);
    let eval = |x: &[f64]| {
        used.set(used.get() + 1);
        f(x)
    };
    let mut simplex: Vec<(f64, Vec<f64>)> = vec![(eval(x0), x0.to_vec())];
    for i in 0..d {
        let mut x = x0.to_vec();
        x[i] += if x[i] + 0.15 <= 1.0 { 0.15 } else { -0.15 };
        simplex.push((eval(&x), x));
    }
    loop {
        simplex.sort_by(|a, b| a.0.total_cmp(&b.0));
        // a step needs at most two evaluations, a shrink d
        let left = budget.saturating_sub(used.get());
        if left < 2 {
            break;
        }
        let centroid: Vec<f64> = (0..d)
            .map(|i| simplex[..d].iter().map(|p| p.1[i]).sum::<f64>() / d as f64)
            .collect();
        let worst = simplex[d].1.clone();
        let towards = |t: f64| -> Vec<f64> {
            clamp(
                (0..d)
                    .map(|i| centroid[i] + t * (worst[i] - centroid[i]))
                    .collect(),
            )
        };
        let xr = towards(-1.0);
        let fr = eval(&xr);
        if fr < simplex[0].0 {
            let xe = towards(-2.0);
            let fe = eval(&xe);
            simplex[d] = if fe < fr { (fe, xe) } else { (fr, xr) };
        } else if fr < simplex[d - 1].0 {
            simplex[d] = (fr, xr);
        } else {
            let xc = towards(if fr < simplex[d].0 { -0.5 } else { 0.5 });
            let fc = eval(&xc);
            if fc < fr.min(simplex[d].0) {
                simplex[d] = (fc, xc);
            } else if left - 2 >= d {
                let best = simplex[0].1.clone();
                for p in simplex.iter_mut().skip(1) {
                    let x: Vec<f64> = (0..d).map(|i| 0.5 * (best[i] + p.1[i])).collect();
                    *p = (eval(&x), x);
                }
            } else {
                break;
            }
        }
    }
    simplex.sort_by(|a, b| a.0.total_cmp(&b.0));
    simplex.swap_remove(0)
}

#[cfg(test)]
mod tests {
    use super::nelder_mead;

    /// It finds a bowl's minimum inside the box, and one outside it on the
    /// box's edge, within its budget.
    #[test]
    fn nelder_mead_finds_a_bowl_s_minimum_in_the_box() {
        let inside = |x: &[f64]| (x[0] - 0.3).powi(2) + 2.0 * (x[1] - 0.7).powi(2);
        let (v, x) = nelder_mead(&inside, &[0.9, 0.1], 200);
        assert!(v < 1e-8 && (x[0] - 0.3).abs() < 1e-4, "{v} at {x:?}");
        let outside = |x: &[f64]| (x[0] - 1.4).powi(2) + (x[1] - 0.5).powi(2);
        let (v, x) = nelder_mead(&outside, &[0.2, 0.2], 200);
        assert!((v - 0.16).abs() < 1e-6 && x[0] == 1.0, "{v} at {x:?}");
        let calls = std::cell::Cell::new(0);
        let counted = |x: &[f64]| {
            calls.set(calls.get() + 1);
            inside(x)
        };
        let _ = nelder_mead(&counted, &[0.5, 0.5], 37);
        assert!(calls.get() <= 37, "{} evaluations", calls.get());
    }
}
