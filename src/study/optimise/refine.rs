//! The refinement of a search's answer (`optimiser.refine`): each numeric
//! variable tuned alone from the best design, the others held there, in
//! sweeps until one gains nothing (at most [`MAX_SWEEPS`]). On a
//! staircase objective a search can stop where one variable moved alone
//! still gains; refined, the answer is no longer left there (as far as
//! this 1-D search sees, and unless every sweep gains).
//!
//! Each variable's move is [`crate::study::baselines::alone`]'s grid and
//! golden section on a stream of its own ([`REFINE_STREAM`] on), so the
//! refinement is journalled, resumable, the same for any thread count,
//! and run once after the shards of a split study are merged. Its
//! evaluations lie outside the search's budget, as the baselines' do.

use crate::study::baselines::{alone, BASELINE_STREAM};
use crate::study::evaluate::{Evaluator, Record};
use crate::study::space::Level;

/// First stream of the refinement's records (after the baselines').
pub const REFINE_STREAM: usize = BASELINE_STREAM + (1 << 20);

/// The most sweeps over the variables.
pub const MAX_SWEEPS: usize = 3;

/// Refine `best` (a record of `ev`'s search) by sweeps of one variable
/// at a time; the moves are `ev`'s records, so the study's best record
/// afterwards is the refined design.
pub fn refine(ev: &Evaluator<'_>, best: &Record) {
    let vars = &ev.spec.variables;
    let mut point = Evaluator::point_of(&best.eval);
    let mut cost = best.eval.cost;
    for sweep in 0..MAX_SWEEPS {
        let mut gained = false;
        for (i, v) in vars.iter().enumerate() {
            if point.levels[i] != Level::Number || !v.has_range() {
                continue;
            }
            let stream = REFINE_STREAM + sweep * vars.len() + i;
            let at = |u: f64| {
                let mut q = point.clone();
                q.values[i] = v.value(u);
                q
            };
            let (u, e) = alone(|seq, u| ev.evaluate_point(stream, seq, &at(u)));
            if e.feasible && e.cost < cost {
                point = at(u);
                cost = e.cost;
                gained = true;
            }
        }
        if !gained {
            break;
        }
    }
}
