//! The figures of `vamp thresholds`: the decay rate against the threshold
//! and the tuned threshold against each assumed parameter.

use crate::report::plot::{
    colours, mech_colour, vline, yspan, Corner, Figure, Line, Panel, Stroke,
};
use crate::study::thresholds::{AssumptionPoint, MechanismResult, ThresholdReport};

/// Stems of the figures of `vamp thresholds`.
pub const DECAY_FIGURE: &str = "decay_vs_threshold";
pub const ASSUMPTION_FIGURE: &str = "threshold_vs_assumptions";

/// The decay rate against the threshold: both mechanisms on one panel,
/// then one panel each with the plateaus, the optima and the paper's value.
pub fn decay_figure(report: &ThresholdReport) -> Figure {
    let nan = f64::NAN;
    let series = |m: &MechanismResult, robust: bool| -> (Vec<f64>, Vec<f64>) {
        m.sweep
            .iter()
            .map(|r| {
                let v = if robust {
                    r.feasible.then_some(r.robust).flatten()
                } else {
                    r.nominal
                };
                (r.threshold, v.unwrap_or(nan))
            })
            .unzip()
    };
    let mut both = Vec::new();
    let mut panels = Vec::new();
    for (i, m) in report.mechanisms.iter().enumerate() {
        let c = mech_colour(i);
        let (x, y) = series(m, false);
        let (xr, yr) = series(m, true);
        let all: Vec<f64> = y
            .iter()
            .chain(&yr)
            .copied()
            .chain(m.uncontrolled())
            .collect();
        let span = yspan(all.iter());
        both.push(Line::new(
            Some(&format!("{} nominal", m.name)),
            x.clone(),
            y.clone(),
            c,
        ));
        both.push(
            Line::new(
                Some(&format!("{} robust mean", m.name)),
                xr.clone(),
                yr.clone(),
                c,
            )
            .styled(Stroke::Dashed, 2),
        );
        let mut lines = vec![
            Line::new(Some("nominal"), x.clone(), y.clone(), c),
            Line::new(Some("robust mean over the ensemble"), xr, yr, c).styled(Stroke::Dashed, 2),
        ];
        if let Some(u) = m.uncontrolled() {
            lines.push(
                Line::new(
                    Some("no control (resistor)"),
                    vec![x[0], x[x.len() - 1]],
                    vec![u, u],
                    colours::GREY,
                )
                .styled(Stroke::Dashed, 1),
            );
        }
        lines.push(vline(
            Some(&format!("paper {:.2} rad", m.paper)),
            m.paper,
            span,
            colours::ORANGE,
            Stroke::Dashed,
            2,
        ));
        if let Some(p) = m.nominal_plateau {
            lines.push(
                Line::new(
                    Some(&format!("nominal plateau [{:.3}, {:.3}] rad", p.lo, p.hi)),
                    vec![p.lo, p.hi],
                    vec![p.level, p.level],
                    colours::BLACK,
                )
                .styled(Stroke::Solid, 4),
            );
            lines.push(
                Line::new(
                    Some(&format!("nominal optimum {:.3} rad", p.at)),
                    vec![p.at],
                    vec![p.value],
                    colours::BLACK,
                )
                .styled(Stroke::Markers, 6),
            );
        }
        if let Some(p) = m.robust_plateau {
            lines.push(
                Line::new(
                    Some(&format!("robust optimum {:.3} rad", p.at)),
                    vec![p.at],
                    vec![p.value],
                    colours::RED,
                )
                .styled(Stroke::Markers, 6),
            );
        }
        let lim = m.limit_thresholds();
        let lim_y: Vec<f64> = m
            .sweep
            .iter()
            .filter(|r| r.hit_limit())
            .map(|r| r.nominal.unwrap_or(span.0))
            .collect();
        let member = m.member_failures();
        for l in [&mut lines, &mut both] {
            if !lim.is_empty() {
                l.push(
                    Line::new(
                        Some(&format!("{}: nominal run hits the hard limit", m.name)),
                        lim.clone(),
                        lim_y.clone(),
                        colours::RED,
                    )
                    .styled(Stroke::Markers, 4),
                );
            }
            if !member.is_empty() {
                let y: Vec<f64> = m
                    .sweep
                    .iter()
                    .filter(|r| r.status.is_ok() && !r.feasible)
                    .map(|r| r.nominal.unwrap_or(span.0))
                    .collect();
                l.push(
                    Line::new(
                        Some(&format!("{}: an ensemble member hits the limit", m.name)),
                        member.clone(),
                        y,
                        colours::ORANGE,
                    )
                    .styled(Stroke::Markers, 3),
                );
            }
        }
        let mut p = Panel::new(
            &format!(
                "{}: decay rate against the threshold ({} sweep points)",
                m.name,
                m.sweep.len()
            ),
            "controller.threshold (rad)",
            "decay_rate_energy (1/s)",
            lines,
        );
        p.legend = Corner::LowerRight;
        panels.push(p);
    }
    let none_hit = report
        .mechanisms
        .iter()
        .all(|m| m.limit_thresholds().is_empty() && m.member_failures().is_empty());
    let mut top = Panel::new(
        &format!(
            "both mechanisms{}",
            if none_hit {
                " (no threshold of the sweep hits the hard limit)"
            } else {
                " (markers: thresholds where the hard limit is hit)"
            }
        ),
        "controller.threshold (rad)",
        "decay_rate_energy (1/s)",
        both,
    );
    top.legend = Corner::UpperLeft;
    panels.insert(0, top);
    let mut fig = Figure::column(
        "the energy decay rate against the controller threshold",
        panels,
    );
    fig.panel_size = (1000, 380);
    fig
}

/// The tuned threshold against each assumption: one panel per assumption.
pub fn assumption_figure(report: &ThresholdReport) -> Figure {
    let mut panels = Vec::new();
    for (ai, asm) in report.study.assumptions.iter().enumerate() {
        let mut lines = Vec::new();
        let mut ys = Vec::new();
        for (i, m) in report.study.mechanisms.iter().enumerate() {
            let c = mech_colour(i);
            let pts: Vec<&AssumptionPoint> = report
                .assumptions
                .iter()
                .filter(|p| p.key == asm.key && p.mechanism == m.name)
                .collect();
            let nan = f64::NAN;
            let x: Vec<f64> = pts.iter().map(|p| p.value).collect();
            let yn: Vec<f64> = pts
                .iter()
                .map(|p| p.nominal.map_or(nan, |q| q.at))
                .collect();
            let yr: Vec<f64> = pts.iter().map(|p| p.robust.map_or(nan, |q| q.at)).collect();
            ys.extend(yn.iter().chain(&yr).copied());
            ys.push(m.paper);
            lines.push(Line::new(
                Some(&format!("{} nominal", m.name)),
                x.clone(),
                yn.clone(),
                c,
            ));
            lines.push(Line::new(None, x.clone(), yn, c).styled(Stroke::Markers, 4));
            lines.push(
                Line::new(Some(&format!("{} robust", m.name)), x.clone(), yr, c)
                    .styled(Stroke::Dashed, 2),
            );
            for (k, p) in pts.iter().enumerate() {
                if let Some(q) = p.nominal {
                    ys.extend([q.lo, q.hi]);
                    lines.push(vline(
                        (k == 0).then_some(&*format!("{} plateau", m.name)),
                        p.value,
                        (q.lo, q.hi),
                        c,
                        Stroke::Solid,
                        1,
                    ));
                }
            }
            if let (Some(&x0), Some(&x1)) = (x.first(), x.last()) {
                lines.push(
                    Line::new(
                        Some(&format!("paper, {}", m.name)),
                        vec![x0, x1],
                        vec![m.paper, m.paper],
                        c,
                    )
                    .styled(Stroke::Dashed, 1),
                );
            }
        }
        if let Some((_, Some(d))) = report.assumption_defaults.get(ai) {
            lines.push(vline(
                Some("MODEL.md value"),
                *d,
                yspan(ys.iter()),
                colours::GREY,
                Stroke::Dashed,
                1,
            ));
        }
        let label = asm.label.clone().unwrap_or_else(|| asm.key.clone());
        let top = yspan(ys.iter()).1;
        let mut p = Panel::new(
            &format!("tuned threshold against {}", asm.key),
            &label,
            "tuned controller.threshold (rad)",
            lines,
        );
        p.legend = Corner::UpperRight;
        // room above the data for the legend
        p.y_range = Some((0.0, 1.75 * top.max(0.05)));
        panels.push(p);
    }
    let mut fig = Figure::column(
        "the tuned threshold against each assumed parameter (others at the study's values)",
        panels,
    );
    fig.columns = 2;
    fig.panel_size = (760, 420);
    fig
}
