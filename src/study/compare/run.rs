//! The driver of `vamp compare`: every variant re-optimised (if the file
//! asks), run and analysed, in parallel.

use super::outcome::{Outcome, Reoptimised};
use super::spec::{ComparisonSpec, Variant};
use crate::config::Model;
use crate::sim::{modal_analysis, simulate, ModalReport, Run};
use crate::study::evaluate::{EvalStatus, Failures, Tally};
use crate::study::evaluate::{Evaluator, Record};
use crate::study::progress::Progress;
use crate::study::{optimise, Journal, StudySpec};
use anyhow::Result;
use rayon::prelude::*;
use std::time::Instant;

/// One finished variant: what the table needs, its model, run and modal
/// analysis, and the re-optimisation's study and evaluations.
pub struct VariantRun {
    pub outcome: Outcome,
    pub model: Model,
    pub run: Option<Run>,
    pub modes: Option<ModalReport>,
    /// The variant's re-optimisation study and its evaluations in request
    /// order, when the file asks for one.
    pub evaluations: Option<(StudySpec, Vec<Record>)>,
    pub wall_s: f64,
    pub simulations: usize,
}

/// The number of evaluations a comparison asks for (for a progress bar).
pub fn planned_evaluations(spec: &ComparisonSpec) -> usize {
    let per_variant = spec.reoptimise.as_ref().map_or(1, |r| r.budget + 1);
    spec.variants.len() * per_variant
}

/// Run every variant of `spec` (`models` as [`super::load`] returns them)
/// on the current rayon pool, variant `i` re-optimised with `journals[i]`.
pub fn run(
    spec: &ComparisonSpec,
    models: &[Model],
    journals: &[Option<Journal>],
    progress: &dyn Progress,
) -> Result<Vec<VariantRun>> {
    spec.variants
        .par_iter()
        .zip(models.par_iter())
        .zip(journals.par_iter())
        .map(|((v, m), j)| run_variant(spec, v, m, j.as_ref(), progress))
        .collect()
}

/// Re-optimise (if asked), run and analyse one variant.
fn run_variant(
    spec: &ComparisonSpec,
    v: &Variant,
    base: &Model,
    journal: Option<&Journal>,
    progress: &dyn Progress,
) -> Result<VariantRun> {
    let start = Instant::now();
    let mut simulations = 0;
    let (model, reoptimised, evaluations) = match &spec.reoptimise {
        None => (base.clone(), None, None),
        Some(_) => {
            let study = spec.study_for(v);
            let ev = Evaluator::new(&study, base.clone(), journal).with_observer(|_: &Record| {
                progress.inc(1);
            });
            let stopped = optimise::run(&ev);
            // the variant's own settings too, so re-optimising never makes it worse
            let own: Option<Vec<f64>> = study
                .variables
                .iter()
                .map(|var| {
                    base.number(&var.key)
                        .filter(|x| *x >= var.min && *x <= var.max)
                })
                .collect();
            let start_eval = own.as_ref().map(|vals| {
                let unit: Vec<f64> = study
                    .variables
                    .iter()
                    .zip(vals)
                    .map(|(var, x)| var.unit(*x))
                    .collect();
                ev.evaluate(own_stream(&study), 0, &unit)
            });
            if start_eval.is_none() {
                progress.inc(1);
            }
            let records = ev.records();
            simulations += Tally::of(&records).simulations;
            let best = optimise::best(&records);
            let values: Vec<f64> = match (best, &own) {
                (Some(b), _) => b.eval.values.clone(),
                (None, Some(own)) => own.clone(),
                (None, None) => study
                    .variables
                    .iter()
                    .map(|var| base.number(&var.key).unwrap_or(var.value(0.5)))
                    .collect(),
            };
            let model = match best {
                Some(b) => ev
                    .model_at_point(&Evaluator::point_of(&b.eval))
                    .map_err(anyhow::Error::msg)?,
                None => base.clone(),
            };
            let failures = Failures::of(&records);
            let r = Reoptimised {
                values: study
                    .variables
                    .iter()
                    .zip(&values)
                    .map(|(var, x)| (var.key.clone(), *x))
                    .collect(),
                feasible: best.is_some(),
                objective: best.and_then(|b| b.eval.objective),
                start_objective: start_eval.and_then(|e| e.objective),
                evaluations: records.len(),
                infeasible: failures.infeasible,
                timeouts: failures.timeouts,
                reused: Tally::of(&records).reused,
                stopped,
            };
            (model, Some(r), Some((study.clone(), records)))
        }
    };
    if spec.reoptimise.is_none() {
        progress.inc(1);
    }
    let run = simulate(&model);
    simulations += 1;
    let modes = modal_analysis(&model);
    let (status, reason, summary) = match &run {
        Ok(r) => (
            EvalStatus::from(r.summary.status),
            r.summary.reason.clone(),
            Some(r.summary.clone()),
        ),
        Err(e) => (EvalStatus::Invalid, Some(e.to_string()), None),
    };
    let (first_mode, modal_error, generator_ratio) = match &modes {
        Ok(m) => {
            let ratio = if model.generator.joint == 2 {
                m.dphi2_dw
            } else {
                m.dphi1_dw
            };
            (m.damped.first().copied(), None, Some(ratio.abs()))
        }
        Err(e) => (None, Some(e.to_string()), None),
    };
    let outcome = Outcome {
        name: v.name.clone(),
        about: v.about.clone(),
        status,
        reason,
        summary,
        first_mode,
        modal_error,
        generator_ratio,
        reoptimised,
    };
    Ok(VariantRun {
        outcome,
        model,
        run: run.ok(),
        modes: modes.ok(),
        evaluations,
        wall_s: start.elapsed().as_secs_f64(),
        simulations,
    })
}

/// The stream number of the evaluation at a variant's own settings in its
/// `evaluations.csv`: the one after the optimiser's streams.
fn own_stream(study: &StudySpec) -> usize {
    match study.optimiser.method {
        crate::study::spec::Method::NelderMead => study.optimiser.starts,
        _ => 1,
    }
}
