//! `vamp optimise` with `objective.scores`: the trade-off front by NSGA-II,
//! with the baselines marked, the hypervolume and the knee design.

use super::common::{open_journal, pool, progress};
use super::optimise::OptimiseArgs;
use anyhow::Result;
use serde_json::json;
use std::path::Path;
use std::time::Instant;
use vamp::report::evaluations::write_evaluations;
use vamp::report::front::{front_figure, unit_of};
use vamp::report::optimise::design_json;
use vamp::report::plot::write_figure;
use vamp::study::evaluate::{Evaluator, Record};
use vamp::study::front::FrontCost;
use vamp::study::pareto::{self, Member, Nsga2};
use vamp::study::spec::{Sense, SCORES};
use vamp::study::StudySpec;
use vamp::Model;

/// Run a multi-objective study.
pub fn front(spec: &StudySpec, base: &Model, out: &Path, args: &OptimiseArgs) -> Result<()> {
    let scores = spec.objective.scores.clone().unwrap_or_default();
    let senses = spec.objective.senses.clone().unwrap_or_default();
    let journal = open_journal(out, args.resume)?;
    let pool = pool(args.threads)?;
    let start = Instant::now();
    let pb = progress(spec.study.budget, args.quiet);
    let ev = Evaluator::new(spec, base.clone(), Some(&journal)).with_observer(|_: &Record| {
        pb.inc(1);
    });
    let cost = FrontCost {
        ev: &ev,
        senses: senses.clone(),
    };
    let settings = Nsga2 {
        population: spec.optimiser.population,
        budget: spec.study.budget,
        seed: spec.study.seed,
    };
    let all: Vec<Member> = pool.install(|| pareto::run(&cost, spec.variables.len(), &settings));
    pb.finish_and_clear();
    let records = ev.records();
    let bev = Evaluator::new(spec, base.clone(), Some(&journal));
    let baselines = pool.install(|| vamp::study::baselines::evaluate(&bev));
    let wall = start.elapsed().as_secs_f64();
    write_evaluations(&out.join("evaluations.csv"), ev.spec, &records)?;
    // the front over every feasible evaluation
    let nd = pareto::non_dominated(&all);
    let mut front: Vec<usize> = nd;
    front.sort_by(|&a, &b| all[a].objectives[0].total_cmp(&all[b].objectives[0]));
    let pts: Vec<Vec<f64>> = front.iter().map(|&i| all[i].objectives.clone()).collect();
    let reference: Vec<f64> = match &spec.objective.reference {
        Some(r) => r
            .iter()
            .zip(&senses)
            .map(|(v, s)| if *s == Sense::Maximise { -v } else { *v })
            .collect(),
        None => (0..scores.len())
            .map(|k| {
                let lo = pts.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
                let hi = pts.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
                hi + 0.1 * (hi - lo).max(hi.abs() * 1e-3).max(1e-12)
            })
            .collect(),
    };
    let hv = pareto::hypervolume(&pts, &reference);
    let knee = pareto::knee(&pts).map(|k| front[k]);
    let record_of = |m: &Member| records.iter().find(|r| r.stream == 0 && r.seq == m.seq);
    // pareto.csv: variables and every score
    let mut w = vamp::report::files::csv_writer(out.join("pareto.csv"))?;
    let mut header: Vec<String> = spec.variables.iter().map(|v| v.key.clone()).collect();
    header.extend(
        scores
            .iter()
            .map(|s| format!("objective: {s} ({})", unit_of(s))),
    );
    header.extend(SCORES.iter().map(|(n, u)| format!("{n} ({u})")));
    header.push("knee".into());
    w.write_record(&header)?;
    for &i in &front {
        let Some(r) = record_of(&all[i]) else {
            continue;
        };
        let p = Evaluator::point_of(&r.eval);
        let mut row: Vec<String> = (0..spec.variables.len())
            .map(|k| ev.space.describe(k, &p))
            .collect();
        row.extend(
            r.eval
                .objectives
                .iter()
                .map(|v| v.map(|x| format!("{x:e}")).unwrap_or_default()),
        );
        row.extend(SCORES.iter().map(|(n, _)| {
            r.eval
                .scores
                .get(*n)
                .copied()
                .flatten()
                .map(|x| format!("{x:e}"))
                .unwrap_or_default()
        }));
        row.push((Some(i) == knee).to_string());
        w.write_record(&row)?;
    }
    vamp::report::files::finish_csv(w)?;
    // the knee as a model file
    let mut knee_json = serde_json::Value::Null;
    if let Some(k) = knee.and_then(|k| record_of(&all[k])) {
        let model = ev
            .model_at_point(&Evaluator::point_of(&k.eval))
            .map_err(anyhow::Error::msg)?;
        vamp::report::optimise::write_design(
            &out.join("knee.toml"),
            &format!("knee design of the front of study `{}`", spec.study.name),
            &model,
        )?;
        knee_json = json!({
            "variables": design_json(&ev, &k.eval),
            "objectives": k.eval.objectives,
            "scores": k.eval.scores,
        });
    }
    let un = |v: f64, s: &Sense| if *s == Sense::Maximise { -v } else { v };
    let report = json!({
        "study": spec,
        "method": format!("NSGA-II, population {}, {} evaluations", settings.population, spec.study.budget),
        "evaluations": records.len(),
        "front_size": front.len(),
        "hypervolume": hv,
        "hypervolume_reference": reference.iter().zip(&senses).map(|(v, s)| un(*v, s)).collect::<Vec<_>>(),
        "hypervolume_note": "of the front in minimised form (maximised scores negated), against the reference point; default reference: the front's worst value of each score widened by 10 % of its range",
        "knee": knee_json,
        "baselines": baselines,
        "wall_time_s": wall,
        "threads": pool.current_num_threads(),
    });
    vamp::report::files::write_json(&out.join("pareto.json"), &report, Some(spec.study.seed))?;
    // the figure: the front, the knee, the baselines
    let fig = front_figure(spec, &scores, &senses, &pts, &all, knee, &baselines);
    write_figure(out, "pareto", &fig)?;
    let readme = vamp::report::optimise::front_readme(&vamp::report::optimise::FrontView {
        spec,
        ev: &ev,
        scores: &scores,
        senses: &senses,
        front: &front
            .iter()
            .filter_map(|&i| record_of(&all[i]).map(|r| r.eval.clone()))
            .collect::<Vec<_>>(),
        knee: knee.and_then(|k| record_of(&all[k]).map(|r| r.eval.clone())),
        hypervolume: hv,
        reference: &reference
            .iter()
            .zip(&senses)
            .map(|(v, s)| un(*v, s))
            .collect::<Vec<_>>(),
        baselines: &baselines,
        evaluations: records.len(),
        wall_s: wall,
        threads: pool.current_num_threads(),
    });
    vamp::report::files::write_atomic(out.join("README.md"), readme)?;
    crate::outln!(
        "{}: {} evaluations, {} designs on the front, hypervolume {hv:.6e}, in {wall:.1} s on {} threads",
        spec.study.name,
        records.len(),
        front.len(),
        pool.current_num_threads()
    );
    crate::outln!("results in {}", out.display());
    Ok(())
}
