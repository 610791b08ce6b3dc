//! The figures of `vamp compare`: the time histories of the variants and
//! the bars of their scores, coloured by rank.

use crate::report::plot::{
    colours, BarChart, BarMarkers, BarPanel, Colour, Corner, Figure, Line, Panel, Stroke, YScale,
};
use crate::study::compare::{ComparisonSpec, Outcome, VariantRun};

/// Line colours by rank: the palette of `report::plot`, then a few more;
/// past them the colours repeat dashed.
const PALETTE: [Colour; 10] = [
    colours::BLUE,
    colours::RED,
    colours::GREEN,
    colours::ORANGE,
    (120, 60, 170),
    (86, 160, 220),
    colours::BLACK,
    (200, 100, 160),
    (140, 110, 40),
    colours::GREY,
];

fn style_of(rank: usize) -> (Colour, Stroke) {
    let c = PALETTE[rank % PALETTE.len()];
    let s = if rank < PALETTE.len() {
        Stroke::Solid
    } else {
        Stroke::Dashed
    };
    (c, s)
}

/// The beam energy of every variant overlaid, and the attachment-node
/// displacement of the best, the reference (the first in the file) and the
/// last-ranked.
pub fn time_history(spec: &ComparisonSpec, done: &[VariantRun], order: &[usize]) -> Figure {
    let mut w = Vec::new();
    let mut e = Vec::new();
    let last = order.len().saturating_sub(1);
    for (rank, &i) in order.iter().enumerate() {
        let d = &done[i];
        let Some(run) = &d.run else { continue };
        let s = &run.series;
        let (colour, stroke) = style_of(rank);
        let label = match d.outcome.decay_rate() {
            Some(r) => format!("{}, {r:.3} 1/s", d.outcome.name),
            None => format!("{} ({})", d.outcome.name, d.outcome.status),
        };
        if rank == 0 || i == 0 || rank == last {
            let role = if rank == 0 {
                "best"
            } else if i == 0 {
                "reference"
            } else {
                "last"
            };
            w.push(
                Line::new(
                    Some(&format!("{} ({role})", d.outcome.name)),
                    s.t.clone(),
                    s.w_attach.iter().map(|x| 1e3 * x).collect(),
                    colour,
                )
                .styled(stroke, 1),
            );
        }
        let e0 = s.beam_energy.first().copied().unwrap_or(1.0);
        e.push(
            Line::new(
                Some(&label),
                s.t.clone(),
                s.beam_energy.iter().map(|v| v / e0).collect(),
                colour,
            )
            .styled(stroke, 2),
        );
    }
    // the best drawn last, on top
    w.reverse();
    let mut pw = Panel::new(
        "attachment-node displacement: the best, the reference and the last-ranked variant",
        "time t (s)",
        "displacement w_a (mm)",
        w,
    );
    pw.legend = Corner::UpperRight;
    let mut pe = Panel::new(
        "beam energy of every variant (legend: variant, decay_rate_energy; best first)",
        "time t (s)",
        "beam energy E_b / E_b(0)",
        e,
    );
    pe.y_scale = YScale::Log10 { floor: 1e-8 };
    pe.y_range = Some((1e-8, 1.0));
    pe.legend = Corner::LowerLeft;
    let mut f = Figure::column(
        &format!("{}: time histories of the variants", spec.comparison.name),
        vec![pw, pe],
    );
    f.panel_size = (1100, 460);
    f
}

/// Bars by rank: the decay rate with the modal prediction, the least reach
/// margin and the peak current.
pub fn bars(done: &[VariantRun], order: &[usize]) -> BarChart {
    let pick = |f: &dyn Fn(&Outcome) -> Option<f64>| -> Vec<Option<f64>> {
        order.iter().map(|&i| f(&done[i].outcome)).collect()
    };
    let cols: Vec<Colour> = (0..order.len()).map(|r| style_of(r).0).collect();
    let categories: Vec<String> = order
        .iter()
        .map(|&i| {
            let o = &done[i].outcome;
            if o.decay_rate().is_some() {
                o.name.clone()
            } else {
                format!("{} ({})", o.name, o.status)
            }
        })
        .collect();
    let summary = |f: fn(&crate::sim::Summary) -> f64| move |o: &Outcome| o.summary.as_ref().map(f);
    BarChart {
        title: Some("Variants ranked by decay_rate_energy".into()),
        categories,
        panels: vec![
            BarPanel {
                title: "decay rate: bars simulated, black ticks modal ζω".into(),
                x_label: "decay_rate_energy (1/s)".into(),
                values: pick(&|o| o.decay_rate()),
                colours: cols.clone(),
                bar_label: None,
                markers: Some(BarMarkers {
                    label: None,
                    values: pick(&|o| o.modal_decay_rate()),
                    colour: colours::BLACK,
                }),
            },
            BarPanel {
                title: "least reach margin".into(),
                x_label: "min_reach_margin (mm)".into(),
                values: pick(&|o| summary(|s| 1e3 * s.min_reach_margin)(o)),
                colours: cols.clone(),
                bar_label: None,
                markers: None,
            },
            BarPanel {
                title: "velocity ratio at the generator".into(),
                x_label: "|dφ/dw_a| of the generator joint (rad/m)".into(),
                values: pick(&|o| o.generator_ratio),
                colours: cols.clone(),
                bar_label: None,
                markers: None,
            },
            BarPanel {
                title: "peak generator current".into(),
                x_label: "peak_current (A)".into(),
                values: pick(&|o| summary(|s| s.peak_current_a)(o)),
                colours: cols,
                bar_label: None,
                markers: None,
            },
        ],
        panel_size: (440, 120 + 34 * order.len().max(2) as u32),
    }
}
