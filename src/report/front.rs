//! The figure of a multi-objective study: the trade-off front between each
//! pair of objectives, with the feasible designs, the knee and the baselines.

use super::plot::{colours, Figure, Line, Panel, Stroke};
use crate::study::baselines::Baseline;
use crate::study::pareto::Member;
use crate::study::spec::{Sense, StudySpec};

/// The unit of a score ("" for a name that is not one).
pub fn unit_of(score: &str) -> &'static str {
    crate::study::score::find(score).map_or("", |s| s.unit)
}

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
    let un = |v: f64, k: usize| if senses[k] == Sense::Maximise { -v } else { v };
    let pairs: Vec<(usize, usize)> = if scores.len() == 2 {
        vec![(0, 1)]
    } else {
        vec![(0, 1), (0, 2), (1, 2)]
    };
    let feasible: Vec<&Member> = all.iter().filter(|m| m.violation == 0.0).collect();
    let panels = pairs
        .iter()
        .map(|&(a, b)| {
            let label = |k: usize| format!("{} ({})", scores[k], unit_of(&scores[k]));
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
