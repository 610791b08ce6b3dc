//! A single-objective study from start to report: the search, then the
//! simple alternatives (baselines), the best design's run and the base's,
//! as one typed [`OptimiseReport`] for [`crate::report::optimise`] to write.
//!
//! The search and its conclusion are two calls, so that a caller that runs
//! only a shard of the search can stop between them.

use super::refine::Climb;
use super::{best, run_search, Search};
use crate::config::Model;
use crate::sim::{simulate, Run};
use crate::study::baselines::{self, Baseline};
use crate::study::evaluate::{score_of, Evaluation, Evaluator, Failures, Record, Tally};
use crate::study::fresh_ensemble::{self, FreshEnsemble};
use crate::study::full_beam;
use crate::study::mixed::{CombinationSearch, STREAMS};
use crate::study::progress::Progress;
use crate::study::spec::StudySpec;
use crate::study::Journal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// A study's search, done: its evaluator (with the records) and what
/// each stream did.
pub struct Searched<'a> {
    pub ev: Evaluator<'a>,
    pub search: Search,
    /// Wall time of the search, s.
    pub search_wall_s: f64,
    start: Instant,
    journal: Option<&'a Journal>,
    /// Set once the search is done: the evaluations after it (the
    /// refinement's) lengthen the progress bar, whose length is the budget.
    beyond_budget: Arc<AtomicBool>,
}

/// Run a study's optimiser to its budget, telling `progress` of every
/// evaluation and of the best objective so far.
pub fn search<'a>(
    spec: &'a StudySpec,
    base: &Model,
    journal: Option<&'a Journal>,
    progress: &'a dyn Progress,
) -> Searched<'a> {
    let start = Instant::now();
    let sense = spec.objective.sense;
    let best_so_far: Mutex<Option<f64>> = Mutex::new(None);
    let beyond_budget = Arc::new(AtomicBool::new(false));
    let beyond = Arc::clone(&beyond_budget);
    let ev = Evaluator::new(spec, base.clone(), journal).with_observer(move |r: &Record| {
        if beyond.load(Ordering::Relaxed) {
            progress.inc_length(1);
        }
        progress.inc(1);
        if let Some(v) = r.eval.objective {
            let mut b = best_so_far.lock().expect("best lock");
            if b.is_none_or(|x| sense.better(v, x)) {
                *b = Some(v);
                progress.set_message(format!("best {} = {v:.5}", spec.objective.score));
            }
        }
    });
    let search = run_search(&ev);
    Searched {
        ev,
        search,
        search_wall_s: start.elapsed().as_secs_f64(),
        start,
        journal,
        beyond_budget,
    }
}

/// Each combination's best design in a mixed space.
pub struct CombinationBest {
    pub search: CombinationSearch,
    pub best: Option<Evaluation>,
}

/// What a single-objective study found, beside its simple alternatives.
pub struct OptimiseReport<'a> {
    pub ev: Evaluator<'a>,
    pub records: Vec<Record>,
    pub search: Search,
    /// The base design, the controller switched off, one parameter alone...
    pub baselines: Vec<Baseline>,
    /// What each start of the refinement did, where the study refines.
    pub refinement: Option<Vec<Climb>>,
    /// The best feasible evaluation, if any.
    pub best: Option<Record>,
    /// The verdict against the baselines, in words (with the full-beam
    /// check where there is one).
    pub verdict: String,
    /// The best design evaluated again on the full beam, where the study
    /// searched a reduced one ([`full_beam`]).
    pub full_beam: Option<Evaluation>,
    /// The best design and the strongest baseline on a fresh, larger
    /// ensemble, where the objective is robust ([`fresh_ensemble`]).
    pub fresh: Option<FreshEnsemble>,
    /// Each combination's best (mixed spaces).
    pub combinations: Option<Vec<CombinationBest>>,
    /// The base design's run and its objective score.
    pub base_run: Run,
    pub base_score: Option<f64>,
    /// The best design's model and run.
    pub best_model: Option<Model>,
    pub best_run: Option<Run>,
    /// Evaluations that were infeasible, timed out, or answered without a
    /// simulation; simulations run.
    pub infeasible: usize,
    pub timeouts: usize,
    pub reused: usize,
    pub simulations: usize,
    /// Wall time of the search and of the whole study, s.
    pub search_wall_s: f64,
    pub wall_s: f64,
    pub threads: usize,
}

impl<'a> Searched<'a> {
    /// Evaluate the baselines (on their own evaluator, outside the budget),
    /// pick the best design and run it and the base design.
    pub fn conclude(self, progress: &dyn Progress) -> anyhow::Result<OptimiseReport<'a>> {
        let Searched {
            ev,
            search,
            search_wall_s,
            start,
            journal,
            beyond_budget,
        } = self;
        let spec = ev.spec;
        let mut records = ev.records();
        // the answer refined one variable at a time, where the study asks
        let refinement = if spec.optimiser.refine {
            progress.set_message("refinement".into());
            beyond_budget.store(true, Ordering::Relaxed);
            let climbs = super::refine::refine(&ev);
            records = ev.records();
            Some(climbs)
        } else {
            None
        };
        progress.set_message("baselines".into());
        let bev = Evaluator::new(spec, ev.base.clone(), journal).with_observer(|_: &Record| {
            progress.inc_length(1);
            progress.inc(1);
        });
        let baselines = baselines::evaluate(&bev);
        let best = best(&records).cloned();
        let verdict = baselines::verdict(
            best.as_ref().map(|b| &b.eval),
            &baselines,
            spec.objective.sense,
            &spec.objective.score,
        );
        let best_model = match &best {
            Some(b) => Some(
                ev.model_at_point(&Evaluator::point_of(&b.eval))
                    .map_err(anyhow::Error::msg)?,
            ),
            None => None,
        };
        let (mut warnings, mut notes) = (Vec::new(), Vec::new());
        // a design found on a reduced beam is evaluated again on the full
        // one, on an evaluator of its own (outside the search's records)
        let full_beam = match (&best, &best_model) {
            (Some(b), Some(model)) if full_beam::is_reduced(model) => {
                progress.set_message("full-beam check".into());
                let fev = Evaluator::new(spec, ev.base.clone(), journal);
                let p = Evaluator::point_of(&b.eval);
                let check = fev.evaluate_with(b.stream, b.seq, &p, &[full_beam::FULL_BEAM.into()]);
                let words = full_beam::words(&b.eval, &check, &spec.objective.score);
                if full_beam::holds(&check) {
                    notes.push(words);
                } else {
                    warnings.push(words);
                }
                Some(check)
            }
            _ => None,
        };
        // a robust answer is scored again on draws it was not chosen on
        let fresh = match (&best, fresh_ensemble::spec(spec)) {
            (Some(b), Some(fspec)) => {
                progress.set_message("fresh ensemble".into());
                let fev = Evaluator::new(&fspec, ev.base.clone(), journal);
                let f = fresh_ensemble::evaluate(
                    &fev,
                    (b.stream, b.seq, &b.eval),
                    &baselines,
                    spec.members(),
                );
                let sense = spec.objective.sense;
                let words = fresh_ensemble::words(&b.eval, &f, &spec.objective.score, sense);
                if fresh_ensemble::warns(&b.eval, &f, sense) {
                    warnings.push(words);
                } else {
                    notes.push(words);
                }
                Some(f)
            }
            _ => None,
        };
        // the checks' warnings lead the verdict, in the order they ran;
        // the checks that hold follow it
        let verdict = warnings
            .into_iter()
            .chain(std::iter::once(verdict))
            .chain(notes)
            .collect::<Vec<_>>()
            .join(" ");
        let wall_s = start.elapsed().as_secs_f64();
        let Failures {
            infeasible,
            timeouts,
        } = Failures::of(&records);
        let Tally {
            reused,
            simulations,
        } = Tally::of(&records);
        let combinations = search.mixed.as_ref().map(|m| {
            m.combinations
                .iter()
                .map(|cs| {
                    let lo = cs.first_stream;
                    let hi = if m.strategy == "per-combination" {
                        lo + STREAMS
                    } else {
                        usize::MAX
                    };
                    let inside = records.iter().filter(|r| r.stream >= lo && r.stream < hi);
                    CombinationBest {
                        search: cs.clone(),
                        best: super::best(inside).map(|r| r.eval.clone()),
                    }
                })
                .collect()
        });
        let base_run = simulate(&ev.base)?;
        let base_score = score_of(&base_run.summary, &spec.objective.score);
        let best_run = match &best_model {
            Some(model) => Some(simulate(model)?),
            None => None,
        };
        Ok(OptimiseReport {
            ev,
            records,
            search,
            baselines,
            refinement,
            best,
            verdict,
            full_beam,
            fresh,
            combinations,
            base_run,
            base_score,
            best_model,
            best_run,
            infeasible,
            timeouts,
            reused,
            simulations,
            search_wall_s,
            wall_s,
            threads: rayon::current_num_threads(),
        })
    }
}
