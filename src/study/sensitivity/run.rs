//! The driver of `vamp sensitivity`: check the study and its base design,
//! then run one method over the study's evaluator (nominal runs, journaled)
//! and gather what it found into a [`Report`].

use super::report::{ranked, BaseDesign, MethodResult, Report, ScoreInfo};
use super::{local, morris, oat, sobol, Method, Response, SensitivitySettings};
use crate::config::Model;
use crate::study::best::read_best;
use crate::study::evaluate::{Evaluation, Evaluator, Record};
use crate::study::problem::Problem;
use crate::study::progress::Progress;
use crate::study::score::unit;
use crate::study::spec::{Robust, StudySpec};
use crate::study::Journal;
use anyhow::{bail, Context, Result};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// The study's evaluator seen as a sensitivity [`Response`]: the requested
/// scores of a design's nominal run, `None` unless the run ended `ok`.
struct StudyResponse<'a, 'e> {
    ev: &'a Evaluator<'e>,
    scores: &'a [String],
    progress: &'a dyn Progress,
}

impl Problem for StudyResponse<'_, '_> {
    type Input = [f64];
    type Output = Vec<Option<f64>>;

    fn evaluate(&self, stream: usize, seq: usize, unit: &[f64]) -> Vec<Option<f64>> {
        let e = self.ev.evaluate(stream, seq, unit);
        ok_scores(&e, self.scores)
    }
}

impl Response for StudyResponse<'_, '_> {
    fn outputs(&self) -> usize {
        self.scores.len()
    }

    fn announce(&self, n: usize) {
        self.progress.inc_length(n as u64);
    }
}

fn ok_scores(e: &Evaluation, scores: &[String]) -> Vec<Option<f64>> {
    scores
        .iter()
        .map(|s| {
            if e.status.is_ok() {
                e.scores.get(s).copied().flatten().filter(|v| v.is_finite())
            } else {
                None
            }
        })
        .collect()
}

/// The value of a numeric model key such as `mechanism.l2`.
fn base_value(model: &Model, key: &str) -> Result<f64> {
    match model.number(key) {
        Some(x) => Ok(x),
        None => bail!("the base design has no numeric key {key}"),
    }
}

/// A sensitivity run checked and ready: the study, the one it evaluates
/// (the nominal run of each design), the method's settings, the scores and
/// the base design.
#[derive(Debug, Clone)]
pub struct Plan {
    pub spec: StudySpec,
    /// The study as evaluated: no robust ensemble, the nominal run only.
    pub nominal: StudySpec,
    pub settings: SensitivitySettings,
    pub scores: Vec<String>,
    pub base_model: Model,
    /// "the study's `[base]`" or the best.json it came from.
    pub source: String,
    pub base_values: Vec<f64>,
    pub base_unit: Vec<f64>,
}

/// Check a sensitivity study read from `study` (its base design
/// `study_base`): `method` overrides `sensitivity.method`, `at` names a
/// best.json whose model is the base design instead.
pub fn plan(
    spec: StudySpec,
    study_base: Model,
    study: &Path,
    method: Option<&str>,
    at: Option<&Path>,
) -> Result<Plan> {
    crate::study::spec::require_numeric(&spec.variables, "sensitivity study")
        .with_context(|| format!("in study file {}", study.display()))?;
    let mut settings = spec.sensitivity.clone().unwrap_or_default();
    if let Some(m) = method {
        settings.method = Method::parse(m).context("--method")?;
    }
    settings
        .validate()
        .with_context(|| format!("in study file {}", study.display()))?;
    let scores = settings.scores_for(&spec);
    let vars = &spec.variables;

    // the base design: the study's, or the model of a best.json
    let (base_model, source) = match at {
        Some(p) => (read_best(p)?, format!("the model of `{}`", p.display())),
        None => (study_base, "the study's `[base]`".to_string()),
    };
    let base_values: Vec<f64> = vars
        .iter()
        .map(|v| base_value(&base_model, &v.key))
        .collect::<Result<_>>()?;
    if matches!(settings.method, Method::Oat | Method::Local) {
        for (v, x) in vars.iter().zip(&base_values) {
            let tol = 1e-9 * (v.max - v.min);
            if *x < v.min - tol || *x > v.max + tol {
                bail!(
                    "the base design's {} = {x} lies outside the variable's bounds [{}, {}]; widen them or choose another base",
                    v.key,
                    v.min,
                    v.max
                );
            }
        }
    }
    let base_unit: Vec<f64> = vars
        .iter()
        .zip(&base_values)
        .map(|(v, x)| v.unit(*x))
        .collect();

    let mut nominal = spec.clone();
    nominal.objective.robust = Some(Robust::None);
    Ok(Plan {
        spec,
        nominal,
        settings,
        scores,
        base_model,
        source,
        base_values,
        base_unit,
    })
}

/// Run the plan's method on the current rayon pool. `study_file` and
/// `command` are what the report says made it; its `figures` are left for
/// the writer to fill in.
pub fn run(
    plan: &Plan,
    study_file: &str,
    command: String,
    journal: Option<&Journal>,
    progress: &dyn Progress,
) -> (Report, Vec<Record>) {
    let Plan {
        spec,
        nominal,
        settings,
        scores,
        base_model,
        ..
    } = plan;
    let method = settings.method;
    let vars = &spec.variables;
    let base_unit = &plan.base_unit;
    progress.set_message(method.name().into());
    let ev =
        Evaluator::new(nominal, base_model.clone(), journal).with_observer(|_| progress.inc(1));
    let resp = StudyResponse {
        ev: &ev,
        scores,
        progress,
    };
    let start = Instant::now();
    let seed = spec.study.seed;
    let result = match method {
        Method::Oat => MethodResult::Oat(oat::run(&resp, vars, base_unit, &settings.oat)),
        Method::Local => MethodResult::Local(local::run(&resp, vars, base_unit, &settings.local)),
        Method::Morris => {
            MethodResult::Morris(morris::run(&resp, vars.len(), &settings.morris, seed))
        }
        Method::Sobol => MethodResult::Sobol(sobol::run(&resp, vars.len(), &settings.sobol, seed)),
    };
    let wall = start.elapsed().as_secs_f64();
    let records = ev.records();
    let mut not_ok = BTreeMap::new();
    for r in &records {
        if !r.eval.status.is_ok() {
            *not_ok.entry(r.eval.status.to_string()).or_insert(0) += 1;
        }
    }
    let crate::study::evaluate::Tally {
        reused,
        simulations,
    } = crate::study::evaluate::Tally::of(&records);
    let ranking = scores
        .iter()
        .enumerate()
        .map(|(o, s)| {
            (
                s.clone(),
                ranked(&result, o)
                    .into_iter()
                    .map(|i| vars[i].key.clone())
                    .collect(),
            )
        })
        .collect();
    let report = Report {
        study: spec.study.name.clone(),
        study_file: study_file.to_string(),
        command,
        vamp_version: env!("CARGO_PKG_VERSION").into(),
        seed,
        base: BaseDesign {
            source: plan.source.clone(),
            values: plan.base_values.clone(),
        },
        variables: vars.clone(),
        scores: scores
            .iter()
            .map(|n| ScoreInfo {
                name: n.clone(),
                unit: unit(n).to_string(),
            })
            .collect(),
        settings: settings.clone(),
        evaluations: records.len(),
        reused,
        simulations,
        not_ok,
        wall_time_s: wall,
        threads: rayon::current_num_threads(),
        ranking,
        figures: Vec::new(),
        result,
    };
    (report, records)
}
