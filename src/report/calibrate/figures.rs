//! The figures of `vamp calibrate`: the convergence of the mismatch, the
//! tuned thresholds along slices through the best set, and the decay rate
//! against the threshold at the best set.

use crate::report::plot::{
    colours, mech_colour, vline, yspan, Corner, Figure, Line, Panel, Stroke,
};
use crate::study::calibrate::CalibrationReport;
use crate::study::thresholds::{plateau, Point};

/// Stems of the figures of `vamp calibrate`.
pub const CONVERGENCE_FIGURE: &str = "convergence";
pub const SLICE_FIGURE: &str = "slices";
pub const BEST_SWEEP_FIGURE: &str = "best_set_decay_vs_threshold";

/// The mismatch of every outer evaluation and the best so far.
pub fn convergence_figure(report: &CalibrationReport) -> Figure {
    use crate::report::plot::YScale;
    let floor = 1e-2;
    let (mut x, mut y, mut bx, mut by) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut best = f64::INFINITY;
    for (i, e) in report.evaluations.iter().enumerate() {
        if !e.status.is_ok() {
            continue;
        }
        x.push((i + 1) as f64);
        y.push(e.cost.max(floor));
        best = best.min(e.cost);
        bx.push((i + 1) as f64);
        by.push(best.max(floor));
    }
    let mut p = Panel::new(
        &format!(
            "mismatch of each set of assumptions (0 = reproduces the paper, drawn at {floor})"
        ),
        "outer evaluation",
        "mismatch",
        vec![
            Line::new(Some("evaluations"), x, y, colours::GREY).styled(Stroke::Markers, 2),
            Line::new(Some("best so far"), bx, by, colours::BLUE),
        ],
    );
    p.y_scale = YScale::Log10 { floor };
    Figure::column(
        &format!("{}: convergence", report.study.study.name),
        vec![p],
    )
}

/// The tuned thresholds along one-variable slices through the best set.
pub fn slice_figure(report: &CalibrationReport) -> Figure {
    let spec = &report.study;
    let best = report.best.as_ref();
    let mut panels = Vec::new();
    for (i, (v, s)) in spec.variables.iter().zip(&report.slices).enumerate() {
        let mut lines = Vec::new();
        let x: Vec<f64> = s.evals.iter().map(|e| e.values[i]).collect();
        let mut ys = Vec::new();
        for (j, m) in spec.mechanisms.iter().enumerate() {
            let c = mech_colour(j);
            let y: Vec<f64> = s
                .evals
                .iter()
                .map(|e| {
                    e.mechanisms
                        .get(j)
                        .and_then(|f| f.optimum)
                        .map_or(f64::NAN, |p| p.at)
                })
                .collect();
            ys.extend(y.iter().copied());
            ys.push(m.paper);
            lines.push(Line::new(
                Some(&format!("{} tuned", m.name)),
                x.clone(),
                y.clone(),
                c,
            ));
            lines.push(Line::new(None, x.clone(), y, c).styled(Stroke::Markers, 4));
            for (k, e) in s.evals.iter().enumerate() {
                if let Some(p) = e.mechanisms.get(j).and_then(|f| f.optimum) {
                    ys.extend([p.lo, p.hi]);
                    lines.push(vline(
                        (k == 0).then_some(&*format!("{} plateau", m.name)),
                        e.values[i],
                        (p.lo, p.hi),
                        c,
                        Stroke::Solid,
                        1,
                    ));
                }
            }
            lines.push(
                Line::new(
                    Some(&format!("paper, {}", m.name)),
                    vec![x[0], x[x.len() - 1]],
                    vec![m.paper, m.paper],
                    c,
                )
                .styled(Stroke::Dashed, 1),
            );
        }
        let (rx, ry): (Vec<f64>, Vec<f64>) = s
            .evals
            .iter()
            .filter(|e| e.reproduces)
            .map(|e| (e.values[i], 0.0))
            .unzip();
        if !rx.is_empty() {
            lines.push(
                Line::new(Some("reproduces the paper"), rx, ry, colours::BLACK)
                    .styled(Stroke::Markers, 6),
            );
        }
        let span = yspan(ys.iter());
        if let Some(b) = best {
            lines.push(vline(
                Some("best set"),
                b.values[i],
                (0.0, span.1),
                colours::RED,
                Stroke::Dashed,
                1,
            ));
        }
        let mut p = Panel::new(
            &format!("slice through the best set along {}", v.key),
            &v.key,
            "tuned controller.threshold (rad)",
            lines,
        );
        p.y_range = Some((-0.02, 1.6 * span.1.max(0.1)));
        panels.push(p);
    }
    let mut fig = Figure::column(
        "the tuned thresholds along one-variable slices through the best set",
        panels,
    );
    fig.columns = 2;
    fig.panel_size = (760, 420);
    fig
}

/// The decay rate against the threshold at the best set.
pub fn best_sweep_figure(report: &CalibrationReport) -> Figure {
    let mut panels = Vec::new();
    for (j, (name, pts)) in report.best_sweeps.iter().enumerate() {
        let c = mech_colour(j);
        let mut p: Vec<Point> = pts.clone();
        p.sort_by(|a, b| a.threshold.total_cmp(&b.threshold));
        let x: Vec<f64> = p.iter().map(|q| q.threshold).collect();
        let y: Vec<f64> = p.iter().map(|q| q.value.unwrap_or(f64::NAN)).collect();
        let span = yspan(y.iter());
        let mut lines = vec![Line::new(Some("nominal decay rate"), x.clone(), y, c)];
        let resistor = report
            .best_cases
            .iter()
            .find(|(n, _)| n.starts_with(name.as_str()) && n.ends_with("-resistor"))
            .and_then(|(_, v)| *v);
        if let Some(r) = resistor {
            lines.push(
                Line::new(
                    Some("no control (resistor)"),
                    vec![x[0], x[x.len() - 1]],
                    vec![r, r],
                    colours::GREY,
                )
                .styled(Stroke::Dashed, 1),
            );
        }
        if let Some(m) = report.study.mechanisms.get(j) {
            lines.push(vline(
                Some(&format!("paper {:.2} rad", m.paper)),
                m.paper,
                span,
                colours::ORANGE,
                Stroke::Dashed,
                2,
            ));
        }
        if let Some(pl) = plateau(&p, report.study.tuning.plateau) {
            lines.push(
                Line::new(
                    Some(&format!("plateau [{:.3}, {:.3}] rad", pl.lo, pl.hi)),
                    vec![pl.lo, pl.hi],
                    vec![pl.level, pl.level],
                    colours::BLACK,
                )
                .styled(Stroke::Solid, 4),
            );
        }
        let mut panel = Panel::new(
            &format!("{name} at the best set of assumptions"),
            "controller.threshold (rad)",
            "decay_rate_energy (1/s)",
            lines,
        );
        panel.legend = Corner::LowerRight;
        panels.push(panel);
    }
    Figure::column(
        "the decay rate against the threshold at the best set of assumptions",
        panels,
    )
}
