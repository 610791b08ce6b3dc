//! The figures of an optimisation: the best objective against evaluations,
//! and the best design's run beside the base design's.

use crate::report::plot::{Figure, Line, Panel};
use crate::study::evaluate::Record;
use crate::study::score::unit;
use crate::study::spec::{Sense, StudySpec};
use crate::Run;

/// Best feasible objective against evaluations.
pub fn convergence(spec: &StudySpec, records: &[Record]) -> Figure {
    let (mut x, mut y, mut px, mut py) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut best: Option<f64> = None;
    for (i, r) in records.iter().enumerate() {
        if let Some(v) = r.eval.objective {
            px.push((i + 1) as f64);
            py.push(v);
            best = Some(match (best, spec.objective.sense) {
                (None, _) => v,
                (Some(b), Sense::Maximise) => b.max(v),
                (Some(b), Sense::Minimise) => b.min(v),
            });
        }
        if let Some(b) = best {
            x.push((i + 1) as f64);
            y.push(b);
        }
    }
    let unit = unit(&spec.objective.score);
    let label = format!("{} ({unit})", spec.objective.score);
    use crate::report::plot::{colours as palette, Stroke};
    Figure::column(
        &format!("{}: convergence", spec.study.name),
        vec![Panel::new(
            "best feasible objective so far",
            "evaluation",
            &label,
            vec![
                Line::new(Some("feasible evaluations"), px, py, palette::GREY)
                    .styled(Stroke::Markers, 2),
                Line::new(Some("best so far"), x, y, palette::BLUE),
            ],
        )],
    )
}

/// The best design's response beside the base design's.
pub fn comparison(base: &Run, best: &Run) -> Figure {
    use crate::report::plot::colours as palette;
    let two = |f: fn(&crate::sim::TimeSeries) -> &Vec<f64>| {
        vec![
            Line::new(
                Some("base design"),
                base.series.t.clone(),
                f(&base.series).clone(),
                palette::GREY,
            ),
            Line::new(
                Some("best design"),
                best.series.t.clone(),
                f(&best.series).clone(),
                palette::BLUE,
            ),
        ]
    };
    Figure::column(
        "best design against the base design",
        vec![
            Panel::new(
                "attachment-node displacement",
                "time t (s)",
                "w_attach (m)",
                two(|s| &s.w_attach),
            ),
            Panel::new(
                "joint-1 angle",
                "time t (s)",
                "phi1 (rad)",
                two(|s| &s.phi1),
            ),
            Panel::new("arm-2 length", "time t (s)", "l2 (m)", two(|s| &s.l2)),
        ],
    )
}
