//! Figures of the sensitivity methods: one-at-a-time sweeps, the tornado
//! chart of local elasticities, Morris' sigma against mu*, and bar charts
//! of Sobol indices with their confidence intervals.

use crate::report::plot::{colours, Colour, Corner, Figure, Line, Panel, Stroke};
use crate::study::sensitivity::local::{LocalResult, Outcome};
use crate::study::sensitivity::morris::MorrisResult;
use crate::study::sensitivity::oat::Sweep;
use crate::study::sensitivity::sobol::SobolResult;
use crate::study::spec::Variable;

/// A score's name and unit.
pub type ScoreName<'a> = (&'a str, &'a str);

/// Colours for one marker series per variable (cycled).
const SERIES: [Colour; 6] = [
    colours::BLUE,
    colours::RED,
    colours::GREEN,
    colours::ORANGE,
    colours::GREY,
    colours::BLACK,
];

/// What happened at one point of a sweep, for the plot.
#[derive(Debug, Clone, PartialEq)]
pub enum PointStatus {
    Ok,
    /// The run hit the hard limit; its scores are over the span it ran.
    Limit(Vec<Option<f64>>),
    /// Diverged, rejected, or the score is undefined.
    Failed,
}

/// One variable's sweep: a panel per score against the variable, failed
/// points marked, the base design marked.
pub fn oat_sweep(
    study: &str,
    var: &Variable,
    sweep: &Sweep,
    status: &[PointStatus],
    scores: &[ScoreName],
) -> Figure {
    let xb = sweep.values[sweep.base];
    let panels = scores
        .iter()
        .enumerate()
        .map(|(o, (name, u))| {
            let (mut x, mut y, mut lx, mut ly, mut fx) = (vec![], vec![], vec![], vec![], vec![]);
            for (k, &xv) in sweep.values.iter().enumerate() {
                match (&status[k], sweep.outputs[k][o]) {
                    (PointStatus::Ok, Some(v)) => {
                        x.push(xv);
                        y.push(v);
                    }
                    (PointStatus::Limit(s), _) => match s.get(o).copied().flatten() {
                        Some(v) => {
                            lx.push(xv);
                            ly.push(v);
                        }
                        None => fx.push(xv),
                    },
                    _ => fx.push(xv),
                }
            }
            let all: Vec<f64> = y.iter().chain(&ly).copied().collect();
            let (lo, hi) = all
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(*v), b.max(*v))
                });
            let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
            let mut lines = vec![
                Line::new(None, x.clone(), y.clone(), colours::BLUE),
                Line::new(Some("status ok"), x, y, colours::BLUE).styled(Stroke::Markers, 3),
            ];
            if !lx.is_empty() {
                lines.push(
                    Line::new(
                        Some("status limit (scored over the span run)"),
                        lx,
                        ly,
                        colours::RED,
                    )
                    .styled(Stroke::Markers, 4),
                );
            }
            for (k, xf) in fx.iter().enumerate() {
                lines.push(
                    Line::new(
                        (k == 0).then_some("no score (failed)"),
                        vec![*xf, *xf],
                        vec![lo, hi],
                        colours::RED,
                    )
                    .styled(Stroke::Dashed, 1),
                );
            }
            lines.push(
                Line::new(None, vec![xb, xb], vec![lo, hi], colours::ORANGE)
                    .styled(Stroke::Dashed, 2),
            );
            if let Some(v) = sweep.outputs[sweep.base][o] {
                lines.push(
                    Line::new(Some("base design"), vec![xb], vec![v], colours::ORANGE)
                        .styled(Stroke::Markers, 6),
                );
            }
            let mut p = Panel::new(name, &var.key, &format!("{name} ({u})"), lines);
            p.x_range = Some((var.min, var.max));
            p
        })
        .collect();
    let mut f = Figure::column(
        &format!(
            "{study}: one at a time, {}{}",
            var.key,
            if var.log { " (log-spaced points)" } else { "" }
        ),
        panels,
    );
    f.panel_size = (960, 300);
    f
}

/// Horizontal bars from 0 to `v` at `y`, drawn as thick lines.
fn bar(label: Option<&str>, y: f64, v: f64, colour: Colour, width: u32) -> Line {
    Line::new(label, vec![0.0, v], vec![y, y], colour).styled(Stroke::Solid, width)
}

fn whisker(y: f64, lo: f64, hi: f64) -> Line {
    Line::new(None, vec![lo, hi], vec![y, y], colours::BLACK).styled(Stroke::Solid, 2)
}

/// Height of a bar-chart panel with `n` categories, px.
fn bar_panel_height(n: usize) -> u32 {
    (140 + 48 * n as u32).max(300)
}

/// Width of each of `bars` bars per category, px.
fn bar_width(n: usize, bars: usize) -> u32 {
    let per = bar_panel_height(n).saturating_sub(110) as f64 / (n * bars).max(1) as f64;
    (per * 0.55).clamp(4.0, 40.0) as u32
}

fn bar_figure(title: &str, panels: Vec<Panel>, n: usize) -> Figure {
    let mut f = Figure::column(title, panels);
    f.panel_size = (960, bar_panel_height(n));
    f
}

/// The tornado chart of elasticities: one panel per score, the largest at
/// the top, error bars from the two step sizes; jumps and failures marked.
pub fn tornado(study: &str, vars: &[Variable], r: &LocalResult, scores: &[ScoreName]) -> Figure {
    let n = vars.len();
    let w = bar_width(n, 1);
    let panels = scores
        .iter()
        .enumerate()
        .map(|(o, (name, _))| {
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by(|&a, &b| {
                r.indices[a][o]
                    .outcome
                    .rank_key()
                    .total_cmp(&r.indices[b][o].outcome.rank_key())
            });
            let mut lines = Vec::new();
            let (mut jumps, mut fails) = (false, false);
            let mut cats = Vec::new();
            for (y, &i) in order.iter().enumerate() {
                cats.push(vars[i].key.clone());
                let y = y as f64;
                match &r.indices[i][o].outcome {
                    Outcome::Derivative {
                        elasticity: Some(e),
                        elasticity_error,
                        ..
                    } => {
                        let colour = if *e >= 0.0 {
                            colours::BLUE
                        } else {
                            colours::ORANGE
                        };
                        lines.push(bar(None, y, *e, colour, w));
                        if let Some(err) = elasticity_error {
                            lines.push(whisker(y, e - err, e + err));
                        }
                    }
                    Outcome::Jump { .. } => {
                        lines.push(
                            Line::new(
                                (!jumps).then_some("jump inside the step (see the table)"),
                                vec![0.0],
                                vec![y],
                                colours::RED,
                            )
                            .styled(Stroke::Markers, 7),
                        );
                        jumps = true;
                    }
                    _ => {
                        lines.push(
                            Line::new(
                                (!fails).then_some("failed or undefined (see the table)"),
                                vec![0.0],
                                vec![y],
                                colours::GREY,
                            )
                            .styled(Stroke::Markers, 7),
                        );
                        fails = true;
                    }
                }
            }
            lines.push(
                Line::new(Some("positive"), vec![], vec![], colours::BLUE).styled(Stroke::Solid, 8),
            );
            lines.push(
                Line::new(Some("negative"), vec![], vec![], colours::ORANGE)
                    .styled(Stroke::Solid, 8),
            );
            // symmetric x range about 0
            let m = lines
                .iter()
                .flat_map(|l| l.x.iter())
                .fold(0.0_f64, |m, v| m.max(v.abs()))
                .max(1e-12)
                * 1.1;
            let mut p = Panel::new(name, "elasticity d ln(score) / d ln(p) (1)", "", lines);
            p.x_range = Some((-m, m));
            p.y_categories = cats;
            p.legend = Corner::LowerRight;
            p
        })
        .collect();
    bar_figure(
        &format!("{study}: local elasticities at the base design"),
        panels,
        n,
    )
}

/// Morris' sigma against mu*: one panel per score, one marker per variable.
pub fn morris(study: &str, vars: &[Variable], r: &MorrisResult, scores: &[ScoreName]) -> Figure {
    let panels = scores
        .iter()
        .enumerate()
        .map(|(o, (name, u))| {
            let mut lines = Vec::new();
            let mut top = 0.0_f64;
            for (i, v) in vars.iter().enumerate() {
                let m = &r.indices[i][o];
                if let (Some(ms), Some(sd)) = (m.mu_star, m.sigma) {
                    top = top.max(ms).max(sd);
                    for [_, hi] in m.mu_star_ci.iter().chain(&m.sigma_ci) {
                        top = top.max(*hi);
                    }
                    let c = SERIES[i % SERIES.len()];
                    let size = 6 + 2 * (i / SERIES.len()) as u32;
                    lines.push(
                        Line::new(Some(&v.key), vec![ms], vec![sd], c)
                            .styled(Stroke::Markers, size),
                    );
                    if let Some([lo, hi]) = m.mu_star_ci {
                        lines.push(
                            Line::new(None, vec![lo, hi], vec![sd, sd], c).styled(Stroke::Solid, 1),
                        );
                    }
                    if let Some([lo, hi]) = m.sigma_ci {
                        lines.push(
                            Line::new(None, vec![ms, ms], vec![lo, hi], c).styled(Stroke::Solid, 1),
                        );
                    }
                }
            }
            let top = if top > 0.0 { top * 1.1 } else { 1.0 };
            lines.push(
                Line::new(
                    Some("sigma = mu*"),
                    vec![0.0, top],
                    vec![0.0, top],
                    colours::GREY,
                )
                .styled(Stroke::Dashed, 1),
            );
            let mut p = Panel::new(
                name,
                &format!("mu*: mean |elementary effect| ({u} per range)"),
                &format!("sigma ({u} per range)"),
                lines,
            );
            p.x_range = Some((0.0, top));
            p.y_range = Some((0.0, top));
            p.legend = Corner::UpperLeft;
            p
        })
        .collect();
    let mut f = Figure::column(&format!("{study}: Morris elementary effects"), panels);
    f.panel_size = (960, 420);
    f
}

/// First-order and total Sobol indices with their confidence intervals:
/// one panel per score, the largest total index on top.
pub fn sobol(study: &str, vars: &[Variable], r: &SobolResult, scores: &[ScoreName]) -> Figure {
    let n = vars.len();
    let w = bar_width(n, 2);
    let panels = scores
        .iter()
        .enumerate()
        .map(|(o, (name, _))| {
            let out = &r.outputs[o];
            let mut lines = Vec::new();
            let mut cats: Vec<String> = vars.iter().map(|v| v.key.clone()).collect();
            let title = match (&out.indices, &out.note) {
                (Some(_), _) if out.rows_dropped > 0 => format!(
                    "{name} ({} of {} rows used, {} dropped for failures)",
                    out.rows_used,
                    out.rows_used + out.rows_dropped,
                    out.rows_dropped
                ),
                (Some(_), _) => name.to_string(),
                (None, note) => format!(
                    "{name}: no indices ({})",
                    note.as_deref().unwrap_or("undefined")
                ),
            };
            if let Some(idx) = &out.indices {
                let mut order: Vec<usize> = (0..n).collect();
                order.sort_by(|&a, &b| idx[a].st.total_cmp(&idx[b].st));
                cats = order.iter().map(|&i| vars[i].key.clone()).collect();
                for (y, &i) in order.iter().enumerate() {
                    let y = y as f64;
                    let x = &idx[i];
                    let first = y == (n - 1) as f64;
                    lines.push(bar(
                        first.then_some("total ST"),
                        y + 0.17,
                        x.st,
                        colours::ORANGE,
                        w,
                    ));
                    lines.push(bar(
                        first.then_some("first order S1"),
                        y - 0.17,
                        x.s1,
                        colours::BLUE,
                        w,
                    ));
                    lines.push(whisker(y + 0.17, x.st_ci[0], x.st_ci[1]));
                    lines.push(whisker(y - 0.17, x.s1_ci[0], x.s1_ci[1]));
                }
            }
            let hi = lines
                .iter()
                .flat_map(|l| l.x.iter())
                .fold(1.0_f64, |m, v| m.max(*v))
                .min(1.5);
            let lo = lines
                .iter()
                .flat_map(|l| l.x.iter())
                .fold(0.0_f64, |m, v| m.min(*v))
                .max(-0.5);
            let mut p = Panel::new(
                &title,
                "Sobol index (share of the score's variance)",
                "",
                lines,
            );
            p.x_range = Some((lo.min(0.0) - 0.02, hi + 0.02));
            p.y_categories = cats;
            p.legend = Corner::LowerRight;
            p
        })
        .collect();
    bar_figure(
        &format!("{study}: Sobol indices, {}-row Saltelli sample", r.samples),
        panels,
        n,
    )
}
