//! The output folder of `vamp optimise` over a typed [`OptimiseReport`]:
//! `evaluations.csv`, `best.json`, `best.toml`, `run.json`, the figures and
//! the README, and the lines the command prints.

mod figures;
mod readme;

pub use figures::{comparison, convergence};
pub use readme::{design_words, front_readme, num, readme, FrontView, OptimiseView};

use super::evaluations::write_evaluations;
use super::files;
use super::plot::write_figure;
use crate::config::Model;
use crate::study::evaluate::Evaluator;
use crate::study::optimise::OptimiseReport;
use crate::study::score::unit;
use anyhow::Result;
use serde_json::json;
use std::path::Path;

/// Write every file of a single-objective study into `out`; `study_file`
/// is the study file as the command named it.
pub fn write(out: &Path, study_file: &Path, r: &OptimiseReport<'_>) -> Result<()> {
    let ev = &r.ev;
    let spec = ev.spec;
    write_evaluations(&out.join("evaluations.csv"), spec, &r.records)?;
    let mut report = json!({
        "verdict": r.verdict,
        "study": spec,
        "evaluations": r.records.len(),
        "infeasible": r.infeasible,
        "timeouts": r.timeouts,
        "stopped": r.search.stopped,
        "search": r.search.mixed,
        "base": {
            "objective_nominal": r.base_score,
            "status": r.base_run.summary.status,
        },
        "baselines": r.baselines,
    });
    if let Some(c) = &r.refinement {
        report["refinement"] = json!(c);
    }
    if let Some(c) = &r.combinations {
        report["combinations"] = json!(c
            .iter()
            .map(|c| json!({
                "label": c.search.label,
                "dimensions": c.search.dimensions,
                "budget": c.search.budget,
                "best": c.best.as_ref().map(|e| json!({
                    "variables": design_json(ev, e),
                    "objective": e.objective,
                    "scores": e.scores,
                })),
            }))
            .collect::<Vec<_>>());
    }
    if let (Some(b), Some(model), Some(run)) = (&r.best, &r.best_model, &r.best_run) {
        report["best"] = json!({
            "variables": design_json(ev, &b.eval),
            "objective": b.eval.objective,
            "objective_nominal": b.eval.nominal,
            "objective_robust": b.eval.robust,
            "scores": b.eval.scores,
            "status": b.eval.status,
            "evaluation": { "stream": b.stream, "seq": b.seq },
        });
        if let Some(f) = &r.full_beam {
            report["full_beam_check"] = json!({
                "objective": f.objective,
                "objective_nominal": f.nominal,
                "objective_robust": f.robust,
                "feasible": f.feasible,
                "reason": f.reason,
                "scores": f.scores,
                "status": f.status,
            });
        }
        if let Some(f) = &r.fresh {
            let judged = |e: &crate::study::evaluate::Evaluation| {
                json!({
                    "objective": e.objective,
                    "feasible": e.feasible,
                    "reason": e.reason,
                    "status": e.status,
                })
            };
            report["fresh_ensemble"] = json!({
                "members": f.members,
                "search_members": f.search_members,
                "best": judged(&f.best),
                "strongest_baseline": f.baseline.as_ref().map(|b| {
                    let mut j = judged(&b.fresh);
                    j["label"] = json!(b.label);
                    j["objective_search"] = json!(b.search);
                    j
                }),
            });
        }
        report["model"] = serde_json::to_value(model)?;
        write_design(
            &out.join("best.toml"),
            &format!("best design of study `{}`", spec.study.name),
            model,
        )?;
        write_figure(out, "best_vs_base", &comparison(&r.base_run, run))?;
    }
    let strategy = r.search.mixed.as_ref().map(|m| m.strategy.as_str());
    let combinations = || r.combinations.iter().flatten().map(|c| &c.search);
    let panels = swarm_searches(spec, combinations(), strategy)
        .or_else(|| Some(searched_combinations(combinations(), strategy)).filter(|c| c.len() > 1));
    write_figure(
        out,
        "convergence",
        &convergence(spec, &r.records, panels.as_deref()),
    )?;
    files::write_json(&out.join("best.json"), &report, Some(spec.study.seed))?;
    // the search's own evaluations over its wall time (the refinement's
    // come after it)
    let searched = r
        .records
        .iter()
        .filter(|x| x.stream < crate::study::optimise::refine::REFINE_STREAM && !x.reused)
        .count();
    let stats = json!({
        "wall_time_s": r.wall_s,
        "search_wall_time_s": r.search_wall_s,
        "threads": r.threads,
        "evaluations": r.records.len(),
        "reused": r.reused,
        "simulations_run": r.simulations,
        "evaluations_per_s": searched as f64 / r.search_wall_s,
    });
    files::write_json(&out.join("run.json"), &stats, Some(spec.study.seed))?;
    let text = readme(&OptimiseView {
        study_file,
        out,
        ev,
        records: &r.records,
        best: r.best.as_ref().map(|b| &b.eval),
        baselines: &r.baselines,
        refinement: r.refinement.as_deref(),
        verdict: &r.verdict,
        full_beam: r.full_beam.as_ref(),
        fresh: r.fresh.is_some(),
        combinations: r.combinations.as_ref().map(|c| {
            c.iter()
                .map(|c| (c.search.clone(), c.best.clone()))
                .collect()
        }),
        strategy: r.search.mixed.as_ref().map(|m| m.strategy.clone()),
        base_run: &r.base_run,
        best_run: r.best_run.as_ref(),
        wall_s: r.wall_s,
        threads: r.threads,
    });
    files::write_atomic(out.join("README.md"), text)
}

/// The searches that run several particle swarms, each as its label (a
/// combination's, or none for a plain space) and its first stream; `None`
/// where the study runs one swarm or another method.
pub fn swarm_searches<'a>(
    spec: &crate::study::spec::StudySpec,
    combinations: impl IntoIterator<Item = &'a crate::study::mixed::CombinationSearch>,
    strategy: Option<&str>,
) -> Option<Vec<(Option<&'a str>, usize)>> {
    let o = &spec.optimiser;
    if o.swarms <= 1 || o.method != crate::study::spec::Method::ParticleSwarm {
        return None;
    }
    // a plain space's swarms, or each searched combination's
    let per_combination = searched_combinations(combinations, strategy);
    Some(if per_combination.is_empty() {
        vec![(None, 0)]
    } else {
        per_combination
    })
}

/// The combinations of a mixed space searched each on its own, as their
/// labels and first streams (none for another strategy or a plain space).
fn searched_combinations<'a>(
    combinations: impl IntoIterator<Item = &'a crate::study::mixed::CombinationSearch>,
    strategy: Option<&str>,
) -> Vec<(Option<&'a str>, usize)> {
    combinations
        .into_iter()
        .filter(|cs| strategy == Some("per-combination") && cs.dimensions > 0)
        .map(|cs| (Some(cs.label.as_str()), cs.first_stream))
        .collect()
}

/// What `vamp optimise` prints: the verdict, the counts, the best design.
pub fn summary(r: &OptimiseReport<'_>, out: &Path) -> Vec<String> {
    let ev = &r.ev;
    let spec = ev.spec;
    let unit = unit(&spec.objective.score);
    let mut lines = vec![
        r.verdict.clone(),
        format!(
            "{}: {} evaluations ({} answered from the journal or an identical request, {} infeasible, {} timed out, {} simulations) and {} baselines in {:.1} s on {} threads",
            spec.study.name,
            r.records.len(),
            r.reused,
            r.infeasible,
            r.timeouts,
            r.simulations,
            r.baselines.len(),
            r.wall_s,
            r.threads
        ),
    ];
    match &r.best {
        Some(b) => {
            lines.push(format!(
                "best {} = {:.5} {unit} (nominal {}, base design {}): {}",
                spec.objective.score,
                b.eval.objective.unwrap_or(f64::NAN),
                b.eval.nominal.map_or("n/a".into(), |v| format!("{v:.5}")),
                r.base_score.map_or("n/a".into(), |v| format!("{v:.5}")),
                design_words(ev, &b.eval)
            ));
        }
        None => lines.push(format!(
            "no feasible design found; see {}",
            out.join("evaluations.csv").display()
        )),
    }
    lines
}

/// A design as a model file that `vamp simulate --config` reruns, with a
/// comment saying what it is.
pub fn write_design(path: &Path, what: &str, model: &Model) -> Result<()> {
    files::write_atomic(
        path,
        format!(
            "# {what} (vamp optimise); rerun with\n# vamp simulate --config {}\n{}",
            path.display(),
            model.to_toml_string()
        ),
    )
}

/// A design's variables as JSON: numbers, choices as their values, inactive ones left out.
pub fn design_json(ev: &Evaluator<'_>, e: &crate::study::Evaluation) -> serde_json::Value {
    let p = Evaluator::point_of(e);
    let mut m = serde_json::Map::new();
    for (i, v) in ev.space.variables.iter().enumerate() {
        match p.levels[i] {
            crate::study::space::Level::Number if v.integer => {
                m.insert(v.key.clone(), json!(p.values[i].round() as i64));
            }
            crate::study::space::Level::Number => {
                m.insert(v.key.clone(), json!(p.values[i]));
            }
            crate::study::space::Level::Choice(k) => {
                m.insert(
                    v.key.clone(),
                    serde_json::to_value(&v.options()[k]).unwrap_or(serde_json::Value::Null),
                );
            }
            crate::study::space::Level::Inactive => {}
        }
    }
    serde_json::Value::Object(m)
}
