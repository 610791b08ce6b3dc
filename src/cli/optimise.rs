//! `vamp optimise`: run a study's optimiser with a progress bar, then write
//! the evaluations, the best design and its figures.

use super::common::{open_journal, pool, progress};
use anyhow::{bail, Result};
use serde_json::json;
use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;
use vamp::report::evaluations::write_evaluations;
use vamp::report::plot::write_figure;
use vamp::sim::simulate;
use vamp::study::evaluate::{Evaluator, Record};
use vamp::study::journal::ShardBy;
use vamp::study::optimise;
use vamp::study::spec::{Sense, SCORES};

/// Options of `vamp optimise` besides the study file.
#[derive(Debug, Clone, Default)]
pub struct OptimiseArgs {
    pub budget: Option<usize>,
    pub seed: Option<u64>,
    pub threads: Option<usize>,
    pub resume: bool,
    pub quiet: bool,
}

/// Run `vamp optimise`.
pub fn optimise(study: &Path, out: &Path, args: &OptimiseArgs) -> Result<()> {
    let (mut spec, base) = vamp::study::load(study)?;
    if let Some(b) = args.budget {
        if b == 0 {
            bail!("--budget = 0: give at least 1 evaluation");
        }
        spec.study.budget = b;
    }
    if let Some(s) = args.seed {
        spec.study.seed = s;
    }
    if let Some(note) = optimise::gear_margin_note(&spec, &base) {
        eprintln!("{note}");
    }
    if spec.objective.scores.is_some() {
        return super::front::front(&spec, &base, out, args);
    }
    // Nelder-Mead's starts are independent: a shard runs a share of them
    let journal = if spec.optimiser.method == vamp::study::spec::Method::NelderMead {
        super::cluster::open_sharded(out, args.resume, ShardBy::Stream)?
    } else {
        open_journal(out, args.resume)?
    };
    let pool = pool(args.threads)?;
    let start = Instant::now();
    let pb = progress(spec.study.budget, args.quiet);
    let sense = spec.objective.sense;
    let best_so_far: Mutex<Option<f64>> = Mutex::new(None);
    let ev = Evaluator::new(&spec, base.clone(), Some(&journal)).with_observer(|r: &Record| {
        pb.inc(1);
        if let Some(v) = r.eval.objective {
            let mut b = best_so_far.lock().expect("best lock");
            let better = match (*b, sense) {
                (None, _) => true,
                (Some(x), Sense::Maximise) => v > x,
                (Some(x), Sense::Minimise) => v < x,
            };
            if better {
                *b = Some(v);
                pb.set_message(format!("best {} = {v:.5}", spec.objective.score));
            }
        }
    });
    let search = pool.install(|| optimise::run_search(&ev));
    pb.finish_and_clear();
    if super::cluster::evaluated(&journal, out)? {
        return Ok(());
    }
    let records = ev.records();
    let search_wall = start.elapsed().as_secs_f64();
    // the simple alternatives, on their own evaluator (not in the budget)
    let bpb = progress(0, args.quiet);
    bpb.set_message("baselines");
    let bev = Evaluator::new(&spec, base.clone(), Some(&journal)).with_observer(|_: &Record| {
        bpb.inc(1);
    });
    let baselines = pool.install(|| vamp::study::baselines::evaluate(&bev));
    bpb.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    write_evaluations(&out.join("evaluations.csv"), ev.spec, &records)?;
    let best = optimise::best(&records);
    let verdict = vamp::study::baselines::verdict(
        best.map(|b| &b.eval),
        &baselines,
        sense,
        &spec.objective.score,
    );
    let failures = records.iter().filter(|r| !r.eval.feasible).count();
    let timeouts = records
        .iter()
        .filter(|r| r.eval.status == vamp::study::evaluate::EvalStatus::Timeout)
        .count();
    let reused = records.iter().filter(|r| r.reused).count();
    let simulations: usize = records
        .iter()
        .filter(|r| !r.reused)
        .map(|r| r.eval.simulations)
        .sum();
    let combos = search.mixed.as_ref().map(|m| {
        m.combinations
            .iter()
            .enumerate()
            .map(|(c, cs)| {
                let lo = cs.first_stream;
                let hi = if m.strategy == "per-combination" {
                    lo + vamp::study::mixed::STREAMS
                } else {
                    usize::MAX
                };
                let inside: Vec<Record> = records
                    .iter()
                    .filter(|r| r.stream >= lo && r.stream < hi)
                    .cloned()
                    .collect();
                let b = optimise::best(&inside).map(|r| r.eval.clone());
                (c, cs.clone(), b)
            })
            .collect::<Vec<_>>()
    });
    let base_run = simulate(&base)?;
    let base_score = vamp::study::evaluate::score_of(&base_run.summary, &spec.objective.score);
    let mut report = json!({
        "verdict": verdict,
        "study": spec,
        "evaluations": records.len(),
        "infeasible": failures,
        "timeouts": timeouts,
        "stopped": search.stopped,
        "search": search.mixed,
        "base": {
            "objective_nominal": base_score,
            "status": base_run.summary.status,
        },
        "baselines": baselines,
    });
    if let Some(c) = &combos {
        report["combinations"] = json!(c
            .iter()
            .map(|(_, cs, b)| json!({
                "label": cs.label,
                "dimensions": cs.dimensions,
                "budget": cs.budget,
                "best": b.as_ref().map(|e| json!({
                    "variables": vamp::report::optimise::design_json(&ev, e),
                    "objective": e.objective,
                    "scores": e.scores,
                })),
            }))
            .collect::<Vec<_>>());
    }
    let mut best_run = None;
    if let Some(b) = best {
        let point = Evaluator::point_of(&b.eval);
        let model = ev.model_at_point(&point).map_err(anyhow::Error::msg)?;
        report["best"] = json!({
            "variables": vamp::report::optimise::design_json(&ev, &b.eval),
            "objective": b.eval.objective,
            "objective_nominal": b.eval.nominal,
            "objective_robust": b.eval.robust,
            "scores": b.eval.scores,
            "status": b.eval.status,
            "evaluation": { "stream": b.stream, "seq": b.seq },
        });
        report["model"] = serde_json::to_value(&model)?;
        vamp::report::optimise::write_design(
            &out.join("best.toml"),
            &format!("best design of study `{}`", spec.study.name),
            &model,
        )?;
        let run = simulate(&model)?;
        write_figure(
            out,
            "best_vs_base",
            &vamp::report::optimise::comparison(&base_run, &run),
        )?;
        best_run = Some(run);
    }
    write_figure(
        out,
        "convergence",
        &vamp::report::optimise::convergence(&spec, &records),
    )?;
    vamp::report::files::write_json(&out.join("best.json"), &report, Some(spec.study.seed))?;
    let stats = json!({
        "wall_time_s": wall,
        "search_wall_time_s": search_wall,
        "threads": pool.current_num_threads(),
        "evaluations": records.len(),
        "reused": reused,
        "simulations_run": simulations,
        "evaluations_per_s": (records.len() - reused) as f64 / search_wall,
    });
    vamp::report::files::write_json(&out.join("run.json"), &stats, Some(spec.study.seed))?;
    let readme = vamp::report::optimise::readme(&vamp::report::optimise::OptimiseView {
        study_file: study,
        out,
        ev: &ev,
        records: &records,
        best: best.map(|b| &b.eval),
        baselines: &baselines,
        verdict: &verdict,
        combinations: combos
            .as_ref()
            .map(|c| c.iter().map(|(_, cs, b)| (cs.clone(), b.clone())).collect()),
        strategy: search.mixed.as_ref().map(|m| m.strategy.clone()),
        base_run: &base_run,
        best_run: best_run.as_ref(),
        wall_s: wall,
        threads: pool.current_num_threads(),
    });
    vamp::report::files::write_atomic(out.join("README.md"), readme)?;
    let unit = SCORES
        .iter()
        .find(|(n, _)| *n == spec.objective.score)
        .map_or("", |(_, u)| u);
    crate::outln!("{verdict}");
    crate::outln!(
        "{}: {} evaluations ({} answered from the journal or an identical request, {} infeasible, {} timed out, {} simulations) and {} baselines in {:.1} s on {} threads",
        spec.study.name,
        records.len(),
        reused,
        failures,
        timeouts,
        simulations,
        baselines.len(),
        wall,
        pool.current_num_threads()
    );
    match best {
        Some(b) => {
            let p = Evaluator::point_of(&b.eval);
            let vars: Vec<String> = (0..spec.variables.len())
                .filter(|&i| p.levels[i] != vamp::study::space::Level::Inactive)
                .map(|i| format!("{} = {}", spec.variables[i].key, ev.space.describe(i, &p)))
                .collect();
            crate::outln!(
                "best {} = {:.5} {unit} (nominal {}, base design {}): {}",
                spec.objective.score,
                b.eval.objective.unwrap_or(f64::NAN),
                b.eval.nominal.map_or("n/a".into(), |v| format!("{v:.5}")),
                base_score.map_or("n/a".into(), |v| format!("{v:.5}")),
                vars.join(", ")
            );
        }
        None => crate::outln!(
            "no feasible design found; see {}",
            out.join("evaluations.csv").display()
        ),
    }
    crate::outln!("results in {}", out.display());
    Ok(())
}
