//! The output folder of a multi-objective study: the trade-off front between
//! each pair of objectives (with the feasible designs, the knee and the
//! baselines), `pareto.csv`, `pareto.json`, `knee.toml` and the README.

use super::evaluations::write_evaluations;
use super::files;
use super::optimise::{design_json, front_readme, write_design, FrontView};
use super::plot::{colours, write_figure, Figure, Line, Panel, Stroke};
use crate::study::baselines::Baseline;
use crate::study::evaluate::Evaluator;
use crate::study::front::FrontReport;
use crate::study::pareto::Member;
use crate::study::score::unit;
use crate::study::spec::{Sense, StudySpec, SCORES};
use anyhow::Result;
use serde_json::json;
use std::path::Path;

#[allow(clippy::too_many_arguments)]
pub fn front_figure(
    spec: &StudySpec,
    scores: &[String],
    senses: &[Sense],
    pts: &[Vec<f64>],
    all: &[Member],
    knee: Option<usize>,
    baselines: &[Baseline],
) -> Figure {
    let un = |v: f64, k: usize| senses[k].flip(v);
    let pairs: Vec<(usize, usize)> = if scores.len() == 2 {
        vec![(0, 1)]
    } else {
        vec![(0, 1), (0, 2), (1, 2)]
    };
    let feasible: Vec<&Member> = all.iter().filter(|m| m.violation == 0.0).collect();
    let panels = pairs
        .iter()
        .map(|&(a, b)| {
            let label = |k: usize| format!("{} ({})", scores[k], unit(&scores[k]));
            let mut lines = vec![
                Line::new(
                    Some("feasible designs"),
                    feasible.iter().map(|m| un(m.objectives[a], a)).collect(),
                    feasible.iter().map(|m| un(m.objectives[b], b)).collect(),
                    colours::GREY,
                )
                .styled(Stroke::Markers, 1),
                Line::new(
                    Some("front"),
                    pts.iter().map(|p| un(p[a], a)).collect(),
                    pts.iter().map(|p| un(p[b], b)).collect(),
                    colours::BLUE,
                )
                .styled(Stroke::Markers, 3),
            ];
            if let Some(k) = knee {
                lines.push(
                    Line::new(
                        Some("knee"),
                        vec![un(all[k].objectives[a], a)],
                        vec![un(all[k].objectives[b], b)],
                        colours::RED,
                    )
                    .styled(Stroke::Markers, 6),
                );
            }
            let (bx, by): (Vec<f64>, Vec<f64>) = baselines
                .iter()
                .filter(|bl| bl.evaluation.feasible)
                .filter_map(|bl| {
                    let o = &bl.evaluation.objectives;
                    Some((o.get(a).copied().flatten()?, o.get(b).copied().flatten()?))
                })
                .unzip();
            if !bx.is_empty() {
                lines.push(
                    Line::new(Some("baselines"), bx, by, colours::ORANGE)
                        .styled(Stroke::Markers, 5),
                );
            }
            Panel::new(
                &format!("{} against {}", scores[b], scores[a]),
                &label(a),
                &label(b),
                lines,
            )
        })
        .collect();
    Figure::column(&format!("{}: trade-off front", spec.study.name), panels)
}

/// Write every file of a multi-objective study into `out`: `evaluations.csv`,
/// `pareto.csv`, `knee.toml`, `pareto.json`, the figure and the README.
pub fn write(out: &Path, r: &FrontReport<'_>) -> Result<()> {
    let ev = &r.ev;
    let spec = ev.spec;
    let scores = spec.objective.scores.clone().unwrap_or_default();
    let senses = spec.objective.senses.clone().unwrap_or_default();
    write_evaluations(&out.join("evaluations.csv"), spec, &r.records)?;
    // pareto.csv: variables and every score
    let mut w = files::csv_writer(out.join("pareto.csv"))?;
    let mut header: Vec<String> = spec.variables.iter().map(|v| v.key.clone()).collect();
    header.extend(
        scores
            .iter()
            .map(|s| format!("objective: {s} ({})", unit(s))),
    );
    header.extend(SCORES.iter().map(|(n, u)| format!("{n} ({u})")));
    header.push("knee".into());
    w.write_record(&header)?;
    for &i in &r.front {
        let Some(rec) = r.record_of(i) else {
            continue;
        };
        let p = Evaluator::point_of(&rec.eval);
        let mut row: Vec<String> = (0..spec.variables.len())
            .map(|k| ev.space.describe(k, &p))
            .collect();
        row.extend(
            rec.eval
                .objectives
                .iter()
                .map(|v| v.map(|x| format!("{x:e}")).unwrap_or_default()),
        );
        row.extend(SCORES.iter().map(|(n, _)| {
            rec.eval
                .scores
                .get(*n)
                .copied()
                .flatten()
                .map(|x| format!("{x:e}"))
                .unwrap_or_default()
        }));
        row.push((Some(i) == r.knee).to_string());
        w.write_record(&row)?;
    }
    files::finish_csv(w)?;
    // the knee as a model file
    let knee = r.knee.and_then(|k| r.record_of(k));
    let mut knee_json = serde_json::Value::Null;
    if let Some(k) = knee {
        let model = ev
            .model_at_point(&Evaluator::point_of(&k.eval))
            .map_err(anyhow::Error::msg)?;
        write_design(
            &out.join("knee.toml"),
            &format!("knee design of the front of study `{}`", spec.study.name),
            &model,
        )?;
        knee_json = json!({
            "variables": design_json(ev, &k.eval),
            "objectives": k.eval.objectives,
            "scores": k.eval.scores,
        });
    }
    let reference = r.unminimised(&r.reference);
    let report = json!({
        "study": spec,
        "method": format!("NSGA-II, population {}, {} evaluations", r.settings.population, spec.study.budget),
        "seeded_baselines": r.seeded,
        "evaluations": r.records.len(),
        "front_size": r.front.len(),
        "hypervolume": r.hypervolume,
        "hypervolume_reference": reference,
        "hypervolume_note": "of the front in minimised form (maximised scores negated), against the reference point; default reference: the front's worst value of each score widened by 10 % of its range",
        "knee": knee_json,
        "baselines": r.baselines,
        "wall_time_s": r.wall_s,
        "threads": r.threads,
    });
    files::write_json(&out.join("pareto.json"), &report, Some(spec.study.seed))?;
    // the figure: the front, the knee, the baselines
    let fig = front_figure(
        spec,
        &scores,
        &senses,
        &r.points,
        &r.all,
        r.knee,
        &r.baselines,
    );
    write_figure(out, "pareto", &fig)?;
    let text = front_readme(&FrontView {
        spec,
        ev,
        scores: &scores,
        senses: &senses,
        front: &r
            .front
            .iter()
            .filter_map(|&i| r.record_of(i).map(|rec| rec.eval.clone()))
            .collect::<Vec<_>>(),
        knee: knee.map(|k| k.eval.clone()),
        hypervolume: r.hypervolume,
        reference: &reference,
        baselines: &r.baselines,
        seeded: r.seeded,
        evaluations: r.records.len(),
        wall_s: r.wall_s,
        threads: r.threads,
    });
    files::write_atomic(out.join("README.md"), text)
}

/// What `vamp optimise` prints for a front.
pub fn summary(r: &FrontReport<'_>) -> String {
    format!(
        "{}: {} evaluations, {} designs on the front, hypervolume {:.6e}, in {:.1} s on {} threads",
        r.ev.spec.study.name,
        r.records.len(),
        r.front.len(),
        r.hypervolume,
        r.wall_s,
        r.threads
    )
}
