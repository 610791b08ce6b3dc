//! The figures of the paper reproduction: one per paper figure (Figs. 7-15)
//! and an overview of the three circuits of each mechanism.

use super::FigureEntry;
use crate::report::plot::{
    colours, write_figure, Corner, Figure, Line, Panel, PlotError, Stroke, YScale,
};
use crate::report::shape::BeamShape;
use crate::study::paper::{find, CaseOutcome, Circuit, Mechanism};
use std::path::Path;

const T_LABEL: &str = "time t (s)";
const W_LABEL: &str = "displacement w_a (mm)";
const PHI1_LABEL: &str = "joint-1 angle φ1 (rad)";

/// The stem (path without extension) of a figure, relative to `out`.
fn stem(folder: &str, name: &str) -> String {
    format!("{folder}/{name}")
}

fn mm(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| 1e3 * x).collect()
}

fn circuit_colour(c: Circuit) -> (u8, u8, u8) {
    match c {
        Circuit::Open => colours::GREY,
        Circuit::Resistor => colours::BLUE,
        Circuit::Control => colours::RED,
    }
}

/// Fig. 7: the initial beam deformation.
pub fn initial_deformation(shape: &BeamShape, attach_node: usize, force_node: usize) -> Figure {
    let mut lines = vec![
        Line::new(
            Some("beam (Hermite-cubic elements)"),
            shape.x.clone(),
            mm(&shape.w),
            colours::BLUE,
        ),
        Line::new(
            Some("nodes"),
            shape.node_x.clone(),
            mm(&shape.node_w),
            colours::BLACK,
        )
        .styled(Stroke::Markers, 3),
        Line::new(
            None,
            vec![shape.x[0], shape.x[shape.x.len() - 1]],
            vec![0.0, 0.0],
            colours::GREY,
        )
        .styled(Stroke::Dashed, 1),
    ];
    let at = |node: usize| {
        (
            vec![shape.node_x[node - 1]],
            vec![1e3 * shape.node_w[node - 1]],
        )
    };
    let (ax, aw) = at(attach_node);
    let label = if attach_node == force_node {
        format!("attachment node {attach_node}, where the force acts")
    } else {
        format!("attachment node {attach_node}")
    };
    lines.push(Line::new(Some(&label), ax, aw, colours::RED).styled(Stroke::Markers, 6));
    if force_node != attach_node {
        let (fx, fw) = at(force_node);
        lines.push(
            Line::new(
                Some(&format!("force node {force_node}")),
                fx,
                fw,
                colours::ORANGE,
            )
            .styled(Stroke::Markers, 6),
        );
    }
    let mut p = Panel::new(
        "Static deflection under one transverse force, released at t = 0",
        "position along the beam x (m)",
        "deflection w (mm)",
        lines,
    );
    p.legend = Corner::LowerRight;
    let mut f = Figure::column("Fig. 7 - Initial beam deformation", vec![p]);
    f.panel_size = (960, 420);
    f
}

/// Figs. 8-13: one case's attachment-node displacement (a) and joint-1 angle (b).
pub fn case_response(number: usize, c: &CaseOutcome) -> Figure {
    let s = &c.series;
    let a = Panel::new(
        "(a) attachment-node displacement",
        T_LABEL,
        W_LABEL,
        vec![Line::new(None, s.t.clone(), mm(&s.w_attach), colours::BLUE)],
    );
    let b = Panel::new(
        "(b) joint-1 angle",
        T_LABEL,
        PHI1_LABEL,
        vec![
            Line::new(Some("φ1"), s.t.clone(), s.phi1.clone(), colours::GREEN),
            Line::new(
                Some("equilibrium angle"),
                s.t.clone(),
                c.phi1_rest.clone(),
                colours::GREY,
            )
            .styled(Stroke::Dashed, 2),
        ],
    );
    Figure::column(
        &format!("Fig. {number} - {}: {}", c.name, c.about),
        vec![a, b],
    )
}

/// A figure with one panel per case, the same quantity in each.
fn per_case(
    title: &str,
    cases: &[&CaseOutcome],
    y_label: &str,
    colour: (u8, u8, u8),
    value: impl Fn(&CaseOutcome) -> Vec<f64>,
) -> Figure {
    let panels = cases
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let letter = (b'a' + i as u8) as char;
            Panel::new(
                &format!("({letter}) {}", c.name),
                T_LABEL,
                y_label,
                vec![Line::new(None, c.series.t.clone(), value(c), colour)],
            )
        })
        .collect();
    Figure::column(title, panels)
}

/// The overview: for each mechanism, the three circuits overlaid.
pub fn overview(cases: &[CaseOutcome]) -> Figure {
    let mut top = Vec::new();
    let mut bottom = Vec::new();
    for m in [Mechanism::InertiaFree, Mechanism::Inertial] {
        let mut w = Vec::new();
        let mut e = Vec::new();
        for circuit in Circuit::ALL {
            let Some(c) = find(cases, m, circuit) else {
                continue;
            };
            let s = &c.series;
            let rate = c
                .scores
                .decay_rate_energy
                .map(|r| format!(", {r:.3} 1/s"))
                .unwrap_or_default();
            let label = format!("{}{rate}", circuit.label());
            let colour = circuit_colour(circuit);
            w.push(
                Line::new(Some(&label), s.t.clone(), mm(&s.w_attach), colour)
                    .styled(Stroke::Solid, 1),
            );
            let e0 = s.beam_energy.first().copied().unwrap_or(1.0);
            e.push(Line::new(
                Some(&label),
                s.t.clone(),
                s.beam_energy.iter().map(|v| v / e0).collect(),
                colour,
            ));
        }
        let name = m.label();
        let mut pw = Panel::new(
            &format!("{name} mechanism: attachment-node displacement"),
            T_LABEL,
            W_LABEL,
            w,
        );
        pw.legend = Corner::LowerRight;
        let mut pe = Panel::new(
            &format!("{name} mechanism: beam energy (legend: decay_rate_energy)"),
            T_LABEL,
            "beam energy E_b / E_b(0)",
            e,
        );
        pe.y_scale = YScale::Log10 { floor: 1e-8 };
        pe.y_range = Some((1e-8, 1.0));
        pe.legend = Corner::LowerLeft;
        top.push(pw);
        bottom.push(pe);
    }
    Figure {
        title: Some("Overview - open circuit, resistor and control for each mechanism".into()),
        panels: top.into_iter().chain(bottom).collect(),
        columns: 2,
        panel_size: (760, 380),
    }
}

/// Everything the README lists, in order, with the figures to draw.
pub fn paper_figures(
    cases: &[CaseOutcome],
    shape: &BeamShape,
    attach_node: usize,
    force_node: usize,
    folder: &str,
) -> Vec<(FigureEntry, Figure)> {
    let mut out = Vec::new();
    out.push((
        FigureEntry {
            paper: "Fig. 7".into(),
            caption: "Initial beam deformation".into(),
            stem: stem(folder, "fig07_initial_deformation"),
        },
        initial_deformation(shape, attach_node, force_node),
    ));
    for (i, c) in cases.iter().enumerate() {
        let number = 8 + i;
        out.push((
            FigureEntry {
                paper: format!("Fig. {number}"),
                caption: format!(
                    "{}: attachment-node displacement (a), joint-1 angle (b)",
                    c.name
                ),
                stem: stem(folder, &format!("fig{number:02}_{}", c.name)),
            },
            case_response(number, c),
        ));
    }
    let resistors: Vec<&CaseOutcome> = [Mechanism::InertiaFree, Mechanism::Inertial]
        .iter()
        .filter_map(|&m| find(cases, m, Circuit::Resistor))
        .collect();
    out.push((
        FigureEntry {
            paper: "Fig. 14".into(),
            caption: "Generator current, the two resistor cases".into(),
            stem: stem(folder, "fig14_current_resistor"),
        },
        per_case(
            "Fig. 14 - Generator current, 10 Ω circuit without control",
            &resistors,
            "current I (A)",
            colours::BLUE,
            |c| c.series.current.clone(),
        ),
    ));
    let controls: Vec<&CaseOutcome> = [Mechanism::InertiaFree, Mechanism::Inertial]
        .iter()
        .filter_map(|&m| find(cases, m, Circuit::Control))
        .collect();
    out.push((
        FigureEntry {
            paper: "Fig. 15".into(),
            caption: "Arm-2 length, the two controlled cases".into(),
            stem: stem(folder, "fig15_arm_length_control"),
        },
        per_case(
            "Fig. 15 - Length of arm 2 under the range-threshold control",
            &controls,
            "arm-2 length l2 (mm)",
            colours::RED,
            |c| mm(&c.series.l2),
        ),
    ));
    out.push((
        FigureEntry {
            paper: "-".into(),
            caption: "Overview: open, resistor and control overlaid for each mechanism".into(),
            stem: stem(folder, "overview"),
        },
        overview(cases),
    ));
    out
}

/// Write one figure at `out/<stem>.{png,svg}`.
pub fn write_entry(out: &Path, entry: &FigureEntry, fig: &Figure) -> Result<(), PlotError> {
    let path = out.join(&entry.stem);
    let dir = path.parent().unwrap_or(out);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    write_figure(dir, &name, fig).map(|_| ())
}
