//! `vamp thresholds` (tune the controller threshold of each mechanism, check
//! the tuning with a fine sweep and tune again under other assumptions) and
//! `vamp calibrate` (search the assumed parameters for a set under which the
//! paper's thresholds and claims come out). Both write a JSON, CSV tables,
//! figures and a generated README into their output folder.

use super::optimise::{open_journal, pool, progress};
use crate::report::plot::{colours, write_figure, Colour, Corner, Figure, Line, Panel, Stroke};
use crate::sim::simulate;
use crate::study::calibrate as cal;
use crate::study::evaluate::{Evaluator, Record};
use crate::study::thresholds::{
    self as th, inner_spec, tune, AssumptionPoint, ExplainRun, MechanismResult, Pick, Picked,
    Plateau, Point, SweepRow, ThresholdReport, ThresholdStudy, Tuned,
};
use crate::study::{optimise, Journal};
use crate::Model;
use anyhow::{Context, Result};
use rayon::prelude::*;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering as AtomicOrdering};
use std::time::Instant;

/// Options of `vamp thresholds` and `vamp calibrate` besides the study file.
#[derive(Debug, Clone, Default)]
pub struct StudyArgs {
    pub threads: Option<usize>,
    pub resume: bool,
    pub quiet: bool,
}

/// Evaluations seen, answered without simulating, and simulations run.
#[derive(Default)]
pub(crate) struct Counters {
    pub evaluations: AtomicUsize,
    pub reused: AtomicUsize,
    pub simulations: AtomicUsize,
}

impl Counters {
    pub fn count(&self, r: &Record) {
        self.evaluations.fetch_add(1, AtomicOrdering::Relaxed);
        if r.reused {
            self.reused.fetch_add(1, AtomicOrdering::Relaxed);
        } else {
            self.simulations
                .fetch_add(r.eval.simulations, AtomicOrdering::Relaxed);
        }
    }

    pub fn get(&self) -> (usize, usize, usize) {
        (
            self.evaluations.load(AtomicOrdering::Relaxed),
            self.reused.load(AtomicOrdering::Relaxed),
            self.simulations.load(AtomicOrdering::Relaxed),
        )
    }
}

/// Add this invocation to `timing.json` in `out` (a fresh run starts it anew).
fn update_timing(out: &Path, resume: bool, wall: f64, simulations: usize) -> Result<th::Timing> {
    let path = out.join("timing.json");
    let before = if resume {
        std::fs::read_to_string(&path)
            .ok()
            .and_then(|t| serde_json::from_str::<th::Timing>(&t).ok())
            .unwrap_or_default()
    } else {
        th::Timing::default()
    };
    let now = before.add(wall, simulations);
    super::files::write_json(&path, &now, None)
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(now)
}

/// Stream numbers of the evaluations of one mechanism (see `Record`).
const SWEEP_STREAM: usize = 0;
const NOMINAL_STREAM: usize = 1;
const ROBUST_STREAM: usize = 3;

/// The threshold of an evaluation request in the fine sweep.
fn sweep_rows(ev: &Evaluator<'_>, grid: &[f64], step: f64) -> Vec<SweepRow> {
    let v = &ev.spec.variables[0];
    grid.par_iter()
        .enumerate()
        .map(|(k, &t)| {
            let e = ev.evaluate(SWEEP_STREAM, k, &[v.unit(t)]);
            SweepRow::from_evaluation(t, &e, step)
        })
        .collect()
}

/// The nominal and robust tunings over one evaluator.
fn tune_both(ev: &Evaluator<'_>, spec: &ThresholdStudy, paper: f64) -> (Tuned, Tuned) {
    let nominal = tune(
        &Picked {
            ev,
            pick: Pick::Nominal,
        },
        &spec.tuning,
        &[paper],
        spec.study.seed,
        NOMINAL_STREAM,
    );
    let robust = tune(
        &Picked {
            ev,
            pick: Pick::Robust,
        },
        &spec.tuning,
        &[paper],
        spec.study.seed,
        ROBUST_STREAM,
    );
    (nominal, robust)
}

/// The nominal and robust plateaus of a mechanism, by name.
type PlateausOf<'a> = dyn Fn(&str) -> (Option<Plateau>, Option<Plateau>) + 'a;

/// Run `vamp thresholds`.
pub fn thresholds(study: &Path, out: &Path, args: &StudyArgs) -> Result<()> {
    let (spec, models) = th::load(study)?;
    let journal = open_journal(out, args.resume)?;
    let pool = pool(args.threads)?;
    let start = Instant::now();
    let per_tuning = spec.tuning.coarse + 1 + spec.tuning.budget;
    let combos: Vec<(usize, usize, usize)> = spec
        .assumptions
        .iter()
        .enumerate()
        .flat_map(|(a, asm)| {
            let n = models.len();
            (0..asm.values.len()).flat_map(move |v| (0..n).map(move |m| (a, v, m)))
        })
        .collect();
    let total = models.len() * (spec.sweep.points + 2 * per_tuning) + combos.len() * 2 * per_tuning;
    let pb = progress(total, args.quiet);
    let counters = Counters::default();
    let inner = inner_spec(
        &spec.study.name,
        spec.study.seed,
        spec.bounds(),
        Some(&spec.robust),
        &spec.evaluation,
    )?;
    let observe = |r: &Record| {
        pb.inc(1);
        counters.count(r);
    };
    let (mechanisms, assumptions) = pool.install(|| -> Result<_> {
        let mut mechanisms = Vec::new();
        for (entry, model) in spec.mechanisms.iter().zip(&models) {
            pb.set_message(format!("{}: sweep and tuning", entry.name));
            let ev = Evaluator::new(&inner, model.clone(), Some(&journal)).with_observer(observe);
            let sweep = sweep_rows(&ev, &spec.sweep_grid(), model.controller.step);
            let (nominal, robust) = tune_both(&ev, &spec, entry.paper);
            mechanisms.push(mechanism_result(
                &spec, entry, model, sweep, nominal, robust,
            )?);
        }
        pb.set_message("assumption sweeps");
        let assumptions: Vec<AssumptionPoint> = combos
            .par_iter()
            .map(|&(a, v, m)| -> Result<AssumptionPoint> {
                let asm = &spec.assumptions[a];
                let value = asm.values[v];
                let entry = &spec.mechanisms[m];
                let base = models[m].with_overrides(&[format!("{}={value:?}", asm.key)])?;
                let ev = Evaluator::new(&inner, base, Some(&journal)).with_observer(observe);
                let (nominal, robust) = tune_both(&ev, &spec, entry.paper);
                Ok(AssumptionPoint {
                    key: asm.key.clone(),
                    value,
                    mechanism: entry.name.clone(),
                    nominal: nominal.plateau,
                    robust: robust.plateau,
                    at_paper: nominal.value_at(entry.paper).flatten(),
                })
            })
            .collect::<Result<_>>()?;
        Ok((mechanisms, assumptions))
    })?;
    pb.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let entries = |pick: &PlateausOf| {
        spec.mechanisms
            .iter()
            .map(|m| {
                let (a, b) = pick(&m.name);
                (m.name.clone(), m.paper, a, b)
            })
            .collect::<Vec<_>>()
    };
    let ordering = th::paper_ordering(&entries(&|name| {
        let r = mechanisms.iter().find(|r| r.name == name);
        (
            r.and_then(|r| r.nominal_plateau),
            r.and_then(|r| r.robust_plateau),
        )
    }));
    let mut ordering_by_assumption = Vec::new();
    for asm in &spec.assumptions {
        for &value in &asm.values {
            let o = th::paper_ordering(&entries(&|name| {
                let p = assumptions
                    .iter()
                    .find(|p| p.key == asm.key && p.value == value && p.mechanism == name);
                (p.and_then(|p| p.nominal), p.and_then(|p| p.robust))
            }));
            ordering_by_assumption.push((asm.key.clone(), value, o));
        }
    }
    let (evaluations, reused, simulations) = counters.get();
    let report = ThresholdReport {
        assumption_defaults: spec
            .assumptions
            .iter()
            .map(|a| (a.key.clone(), th::model_value(&models[0], &a.key)))
            .collect(),
        study: spec.clone(),
        mechanisms,
        assumptions,
        ordering,
        ordering_by_assumption,
        duration_s: models[0].simulation.duration,
        timing: update_timing(out, args.resume, wall, simulations)?,
        wall_time_s: wall,
        threads: pool.current_num_threads(),
        evaluations,
        reused,
        simulations,
    };
    write_thresholds(out, &report)?;
    crate::outln!(
        "{}: {} evaluations ({} answered from the journal or an identical request, {} simulations) in {:.1} s on {} threads",
        spec.study.name,
        evaluations,
        reused,
        simulations,
        wall,
        report.threads
    );
    for m in &report.mechanisms {
        let show = |p: Option<Plateau>| {
            p.map_or("none feasible".to_string(), |p| {
                format!(
                    "{:.4} rad ({:.4} 1/s; plateau [{:.4}, {:.4}])",
                    p.at, p.value, p.lo, p.hi
                )
            })
        };
        crate::outln!(
            "{}: paper {:.2} rad; nominal optimum {}; robust optimum {}",
            m.name,
            m.paper,
            show(m.nominal_plateau),
            show(m.robust_plateau)
        );
    }
    if let Some(o) = &report.ordering {
        crate::outln!(
            "the paper's ordering ({} tuned lower than {}): {}",
            o.lower,
            o.higher,
            if o.nominal { "holds" } else { "does not hold" }
        );
    }
    crate::outln!("results in {}", out.display());
    Ok(())
}

/// Gather one mechanism's result: plateaus over the sweep and the tuning,
/// and the explaining runs.
fn mechanism_result(
    spec: &ThresholdStudy,
    entry: &th::MechanismEntry,
    model: &Model,
    sweep: Vec<SweepRow>,
    nominal: Tuned,
    robust: Tuned,
) -> Result<MechanismResult> {
    let rel = spec.tuning.plateau;
    let pts = |pick: fn(&SweepRow) -> Option<f64>, t: &Tuned| {
        let mut p: Vec<Point> = sweep
            .iter()
            .map(|r| Point {
                threshold: r.threshold,
                value: pick(r),
            })
            .collect();
        p.extend(t.samples.iter().copied());
        p
    };
    let nom_pts = pts(
        |r| (r.status == "ok").then_some(r.nominal).flatten(),
        &nominal,
    );
    let rob_pts = pts(|r| r.feasible.then_some(r.robust).flatten(), &robust);
    let nominal_plateau = th::plateau(&nom_pts, rel);
    let robust_plateau = th::plateau(&rob_pts, rel);
    let agrees = |t: &Tuned, all: &Option<Plateau>| match (t.plateau, all) {
        (Some(a), Some(b)) => a.value >= b.level,
        _ => false,
    };
    let sweep_agrees = (
        agrees(&nominal, &nominal_plateau),
        agrees(&robust, &robust_plateau),
    );
    let at_paper = (
        nominal.value_at(entry.paper).flatten(),
        robust.value_at(entry.paper).flatten(),
    );
    let mut wanted: Vec<(String, Option<f64>)> = vec![
        ("paper".into(), Some(entry.paper)),
        ("nominal optimum".into(), nominal_plateau.map(|p| p.at)),
        ("robust optimum".into(), robust_plateau.map(|p| p.at)),
        ("top of the range".into(), Some(spec.tuning.max)),
        ("no control".into(), None),
    ];
    wanted.retain(|(l, t)| l == "no control" || t.is_some());
    let explain: Vec<ExplainRun> = wanted
        .par_iter()
        .map(|(label, t)| -> Result<ExplainRun> {
            let set = match t {
                Some(t) => format!("{}={t:?}", th::THRESHOLD_KEY),
                None => "controller.kind=none".to_string(),
            };
            let m = model.with_overrides(&[set])?;
            let run = simulate(&m).with_context(|| format!("{}: {label}", entry.name))?;
            Ok(ExplainRun::from_summary(label, *t, &run.summary))
        })
        .collect::<Result<_>>()?;
    Ok(MechanismResult {
        name: entry.name.clone(),
        case: entry.case.clone(),
        paper: entry.paper,
        nominal,
        robust,
        sweep,
        nominal_plateau,
        robust_plateau,
        sweep_agrees,
        at_paper,
        explain,
    })
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:e}")).unwrap_or_default()
}

/// thresholds.json, sweep.csv, assumptions.csv, the figures and README.md.
fn write_thresholds(out: &Path, report: &ThresholdReport) -> Result<()> {
    super::files::write_json(
        &out.join("thresholds.json"),
        report,
        Some(report.study.study.seed),
    )?;
    let mut csv = super::files::csv_writer(out.join("sweep.csv"))?;
    csv.write_record([
        "mechanism",
        "threshold (rad)",
        "status",
        "limit_time (s)",
        "decay_rate_energy nominal (1/s)",
        "decay_rate_energy robust mean (1/s)",
        "feasible",
        "min_reach_margin (m)",
        "ramps",
        "reason",
    ])?;
    for m in &report.mechanisms {
        for r in &m.sweep {
            csv.write_record([
                m.name.clone(),
                format!("{:e}", r.threshold),
                r.status.clone(),
                opt(r.limit_time),
                opt(r.nominal),
                opt(r.robust),
                r.feasible.to_string(),
                opt(r.min_reach_margin),
                r.ramps.map(|v| v.to_string()).unwrap_or_default(),
                r.reason.clone().unwrap_or_default(),
            ])?;
        }
    }
    super::files::finish_csv(csv)?;
    let mut csv = super::files::csv_writer(out.join("assumptions.csv"))?;
    csv.write_record([
        "key",
        "value",
        "mechanism",
        "nominal optimum (rad)",
        "nominal decay rate (1/s)",
        "plateau lo (rad)",
        "plateau hi (rad)",
        "robust optimum (rad)",
        "robust decay rate (1/s)",
        "robust plateau lo (rad)",
        "robust plateau hi (rad)",
        "nominal decay rate at the paper's threshold (1/s)",
    ])?;
    for p in &report.assumptions {
        let n = p.nominal;
        let r = p.robust;
        csv.write_record([
            p.key.clone(),
            format!("{:e}", p.value),
            p.mechanism.clone(),
            opt(n.map(|p| p.at)),
            opt(n.map(|p| p.value)),
            opt(n.map(|p| p.lo)),
            opt(n.map(|p| p.hi)),
            opt(r.map(|p| p.at)),
            opt(r.map(|p| p.value)),
            opt(r.map(|p| p.lo)),
            opt(r.map(|p| p.hi)),
            opt(p.at_paper),
        ])?;
    }
    super::files::finish_csv(csv)?;
    write_figure(out, DECAY_FIGURE, &decay_figure(report))?;
    if !report.assumptions.is_empty() {
        write_figure(out, ASSUMPTION_FIGURE, &assumption_figure(report))?;
    }
    let readme = th::readme(report, DECAY_FIGURE, ASSUMPTION_FIGURE);
    super::files::write_atomic(out.join("README.md"), readme)?;
    Ok(())
}

/// Stems of the figures of `vamp thresholds`.
pub const DECAY_FIGURE: &str = "decay_vs_threshold";
pub const ASSUMPTION_FIGURE: &str = "threshold_vs_assumptions";

/// The colour of the i-th mechanism.
fn mech_colour(i: usize) -> Colour {
    [
        colours::BLUE,
        colours::GREEN,
        colours::ORANGE,
        colours::GREY,
    ][i % 4]
}

/// A vertical segment.
fn vline(label: Option<&str>, x: f64, (y0, y1): (f64, f64), c: Colour, s: Stroke, w: u32) -> Line {
    Line::new(label, vec![x, x], vec![y0, y1], c).styled(s, w)
}

/// The span of the finite values, or (0, 1).
fn yspan<'a>(v: impl Iterator<Item = &'a f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &x in v.filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if lo.is_finite() {
        (lo, hi)
    } else {
        (0.0, 1.0)
    }
}

/// The decay rate against the threshold: both mechanisms on one panel,
/// then one panel each with the plateaus, the optima and the paper's value.
fn decay_figure(report: &ThresholdReport) -> Figure {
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
                    .filter(|r| r.status == "ok" && !r.feasible)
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
fn assumption_figure(report: &ThresholdReport) -> Figure {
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

/// Streams of the calibration's evaluations besides the optimiser's.
const DEFAULTS_STREAM: usize = 999;
const SLICE_STREAM: usize = 1000;
const BEST_SWEEP_STREAM: usize = 2000;

/// Run `vamp calibrate`.
pub fn calibrate(study: &Path, out: &Path, args: &StudyArgs) -> Result<()> {
    let (spec, controls) = cal::load(study)?;
    let journal = open_journal(out, args.resume)?;
    // the outer journal in a folder of its own, under the name journals go by
    let outer_dir = out.join("outer");
    std::fs::create_dir_all(&outer_dir)
        .with_context(|| format!("cannot create {}", outer_dir.display()))?;
    let outer = Journal::open(&outer_dir.join("journal.jsonl"), args.resume)?;
    let pool = pool(args.threads)?;
    let start = Instant::now();
    let d = spec.variables.len();
    let total = spec.study.budget + 1 + d * spec.region.points;
    let pb = progress(total, args.quiet);
    let best_cost = std::sync::Mutex::new(f64::INFINITY);
    let defaults_values: Option<Vec<f64>> = spec
        .variables
        .iter()
        .map(|v| th::model_value(&controls[0], &v.key))
        .collect();
    let calibrator = cal::Calibrator::new(&spec, controls, Some(&journal), Some(&outer))?
        .with_observer(|r: &cal::OuterRecord| {
            pb.inc(1);
            let mut b = best_cost.lock().expect("best lock");
            if r.eval.cost < *b {
                *b = r.eval.cost;
                pb.set_message(format!("best mismatch {:.4}", r.eval.cost));
            }
        });
    let units = |values: &[f64]| -> Vec<f64> {
        spec.variables
            .iter()
            .zip(values)
            .map(|(v, x)| v.unit(*x))
            .collect()
    };
    let report = pool.install(|| -> Result<cal::CalibrationReport> {
        let stopped = optimise::minimise(
            &calibrator,
            d,
            &spec.optimiser,
            spec.study.budget,
            spec.study.seed,
        );
        let records = calibrator.records();
        let mut best = cal::best(&records).map(|r| r.eval.clone());
        let defaults = defaults_values
            .as_ref()
            .map(|v| calibrator.evaluate(DEFAULTS_STREAM, 0, &units(v)));
        let mut slices = Vec::new();
        let mut best_sweeps = Vec::new();
        let mut best_cases = Vec::new();
        if let Some(b) = &mut best {
            let bu = units(&b.values);
            let p = spec.region.points;
            let pairs: Vec<(usize, usize)> =
                (0..d).flat_map(|i| (0..p).map(move |k| (i, k))).collect();
            let evals: Vec<cal::OuterEval> = pairs
                .par_iter()
                .map(|&(i, k)| {
                    let mut u = bu.clone();
                    u[i] = k as f64 / (p.max(2) - 1) as f64;
                    calibrator.evaluate(SLICE_STREAM + i, k, &u)
                })
                .collect();
            for (i, v) in spec.variables.iter().enumerate() {
                slices.push(cal::Slice {
                    key: v.key.clone(),
                    evals: evals[i * p..(i + 1) * p].to_vec(),
                });
            }
            if let Ok(claims) = calibrator.claims(&b.values) {
                b.claims = claims;
            }
            if let Ok(outcomes) = calibrator.outcomes(&b.values) {
                best_cases = outcomes
                    .iter()
                    .map(|o| (o.name.clone(), o.scores.decay_rate_energy))
                    .collect();
            }
            if spec.region.sweep >= 2 {
                let grid = th::linspace(spec.tuning.min, spec.tuning.max, spec.region.sweep);
                for (i, m) in spec.mechanisms.iter().enumerate() {
                    let mut g = grid.clone();
                    g.push(m.paper);
                    let pts = calibrator
                        .sweep(&b.values, i, &g, BEST_SWEEP_STREAM + i)
                        .map_err(anyhow::Error::msg)?;
                    best_sweeps.push((m.name.clone(), pts));
                }
            }
        }
        let all = calibrator.records();
        let optimiser: Vec<cal::OuterEval> = all
            .iter()
            .filter(|r| r.stream < DEFAULTS_STREAM)
            .map(|r| r.eval.clone())
            .collect();
        let refs: Vec<&cal::OuterEval> = optimiser.iter().collect();
        let criteria = cal::criteria_met(&refs, &spec.matching);
        let reused = all.iter().filter(|r| r.reused).count();
        let simulations = all
            .iter()
            .filter(|r| !r.reused)
            .map(|r| r.eval.simulations)
            .sum();
        Ok(cal::CalibrationReport {
            study: spec.clone(),
            evaluations: optimiser,
            stopped,
            best,
            defaults,
            best_sweeps,
            slices,
            best_cases,
            criteria,
            wall_time_s: 0.0,
            timing: th::Timing::default(),
            threads: pool.current_num_threads(),
            outer_evaluations: all.len(),
            reused,
            simulations,
        })
    })?;
    pb.finish_and_clear();
    let mut report = report;
    report.wall_time_s = start.elapsed().as_secs_f64();
    report.timing = update_timing(out, args.resume, report.wall_time_s, report.simulations)?;
    write_calibration(out, &report)?;
    crate::outln!(
        "{}: {} outer evaluations ({} answered from the journal or an identical request, {} simulations) in {:.1} s on {} threads",
        spec.study.name,
        report.outer_evaluations,
        report.reused,
        report.simulations,
        report.wall_time_s,
        report.threads
    );
    if let Some(b) = &report.best {
        let vars: Vec<String> = spec
            .variables
            .iter()
            .zip(&b.values)
            .map(|(v, x)| format!("{} = {x:.5}", v.key))
            .collect();
        crate::outln!(
            "best mismatch {:.4} ({}): {}",
            b.cost,
            if b.reproduces {
                "reproduces the paper"
            } else {
                "does not reproduce the paper"
            },
            vars.join(", ")
        );
        for m in &b.mechanisms {
            crate::outln!(
                "  {}: paper {:.2} rad, tuned {} (distance {:.4} rad)",
                m.name,
                m.paper,
                m.optimum
                    .map(|p| format!("{:.4} rad, plateau [{:.4}, {:.4}]", p.at, p.lo, p.hi))
                    .unwrap_or_else(|| "none feasible".into()),
                m.distance
            );
        }
        let failing: Vec<&str> = b
            .claims
            .iter()
            .filter(|c| !c.holds)
            .map(|c| c.id.as_str())
            .collect();
        crate::outln!(
            "  claims: {} of {} hold{}",
            b.claims.len() - failing.len(),
            b.claims.len(),
            if failing.is_empty() {
                String::new()
            } else {
                format!(" (not: {})", failing.join(", "))
            }
        );
    }
    crate::outln!("results in {}", out.display());
    Ok(())
}

/// calibration.json, evaluations.csv, the figures and README.md.
fn write_calibration(out: &Path, report: &cal::CalibrationReport) -> Result<()> {
    super::files::write_json(
        &out.join("calibration.json"),
        report,
        Some(report.study.study.seed),
    )?;
    let spec = &report.study;
    let mut csv = super::files::csv_writer(out.join("evaluations.csv"))?;
    let mut header = vec!["seq".to_string()];
    header.extend(spec.variables.iter().map(|v| v.key.clone()));
    header.extend(["status", "mismatch", "reproduces"].map(String::from));
    for m in &spec.mechanisms {
        header.push(format!("{} tuned (rad)", m.name));
        header.push(format!("{} plateau lo (rad)", m.name));
        header.push(format!("{} plateau hi (rad)", m.name));
        header.push(format!("{} distance (rad)", m.name));
    }
    for id in cal::claim_ids() {
        header.push(format!("{id} shortfall"));
    }
    header.push("reason".into());
    csv.write_record(&header)?;
    for (k, e) in report.evaluations.iter().enumerate() {
        let mut row = vec![k.to_string()];
        row.extend(e.values.iter().map(|v| format!("{v:e}")));
        row.push(e.status.clone());
        row.push(format!("{:e}", e.cost));
        row.push(e.reproduces.to_string());
        for m in &spec.mechanisms {
            let f = e.mechanisms.iter().find(|x| x.name == m.name);
            let p = f.and_then(|f| f.optimum);
            row.push(opt(p.map(|p| p.at)));
            row.push(opt(p.map(|p| p.lo)));
            row.push(opt(p.map(|p| p.hi)));
            row.push(opt(f.map(|f| f.distance)));
        }
        for id in cal::claim_ids() {
            row.push(opt(e
                .claims
                .iter()
                .find(|c| c.id == id)
                .map(|c| c.shortfall)));
        }
        row.push(e.reason.clone().unwrap_or_default());
        csv.write_record(&row)?;
    }
    super::files::finish_csv(csv)?;
    write_figure(out, CONVERGENCE_FIGURE, &convergence_figure(report))?;
    if !report.slices.is_empty() {
        write_figure(out, SLICE_FIGURE, &slice_figure(report))?;
    }
    if !report.best_sweeps.is_empty() {
        write_figure(out, BEST_SWEEP_FIGURE, &best_sweep_figure(report))?;
    }
    let readme = cal::readme(report, CONVERGENCE_FIGURE, SLICE_FIGURE, BEST_SWEEP_FIGURE);
    super::files::write_atomic(out.join("README.md"), readme)?;
    Ok(())
}

/// Stems of the figures of `vamp calibrate`.
pub const CONVERGENCE_FIGURE: &str = "convergence";
pub const SLICE_FIGURE: &str = "slices";
pub const BEST_SWEEP_FIGURE: &str = "best_set_decay_vs_threshold";

/// The mismatch of every outer evaluation and the best so far.
fn convergence_figure(report: &cal::CalibrationReport) -> Figure {
    use crate::report::plot::YScale;
    let floor = 1e-2;
    let (mut x, mut y, mut bx, mut by) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut best = f64::INFINITY;
    for (i, e) in report.evaluations.iter().enumerate() {
        if e.status != "ok" {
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
fn slice_figure(report: &cal::CalibrationReport) -> Figure {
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
fn best_sweep_figure(report: &cal::CalibrationReport) -> Figure {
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
        if let Some(pl) = th::plateau(&p, report.study.tuning.plateau) {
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
