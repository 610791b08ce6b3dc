//! `vamp compare`: run every variant of a comparison file in parallel (each
//! re-optimised first when the file asks), then write the table, the
//! overlaid time histories, the bar chart and a README that ranks them.

use super::common::{open_journal, pool, progress};
use super::optimise::write_evaluations;
use crate::config::Model;
use crate::report::plot::{
    colours, write_bar_chart, write_figure, BarChart, BarMarkers, BarPanel, Colour, Corner, Figure,
    Line, Panel, Stroke, YScale,
};
use crate::sim::{modal_analysis, simulate, Run};
use crate::study::compare::{
    self, model_value, ranking, ComparisonSpec, Outcome, Reoptimised, Variant,
};
use crate::study::evaluate::{Evaluator, Record};
use crate::study::{optimise, Journal};
use anyhow::{Context, Result};
use indicatif::ProgressBar;
use rayon::prelude::*;
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// Options of `vamp compare` besides the comparison file and the output folder.
#[derive(Debug, Clone, Default)]
pub struct CompareArgs {
    pub resume: bool,
    pub threads: Option<usize>,
    pub quiet: bool,
}

/// Folder of the figures, relative to the output folder.
pub const FIGURES: &str = "figures";

/// One finished variant: what the table needs and its run.
struct Done {
    outcome: Outcome,
    run: Option<Run>,
    wall_s: f64,
    simulations: usize,
}

/// Run `vamp compare`.
pub fn compare(file: &Path, out: &Path, args: &CompareArgs) -> Result<()> {
    let start = Instant::now();
    let (spec, models) = compare::load(file)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    // every journal is opened before anything runs, so a refusal comes first
    let journals: Vec<Option<Journal>> = spec
        .variants
        .iter()
        .map(|v| match spec.reoptimise {
            Some(_) => open_journal(&out.join(&v.name), args.resume).map(Some),
            None => Ok(None),
        })
        .collect::<Result<_>>()?;
    let pool = pool(args.threads)?;
    let per_variant = spec.reoptimise.as_ref().map_or(1, |r| r.budget + 1);
    let pb = progress(spec.variants.len() * per_variant, args.quiet);
    let done: Vec<Done> = pool.install(|| {
        spec.variants
            .par_iter()
            .zip(models.par_iter())
            .zip(journals.par_iter())
            .map(|((v, m), j)| run_variant(&spec, v, m, j.as_ref(), out, &pb))
            .collect::<Result<_>>()
    })?;
    pb.finish_and_clear();
    let ran = start.elapsed().as_secs_f64();

    let outcomes: Vec<Outcome> = done.iter().map(|d| d.outcome.clone()).collect();
    let order = ranking(&outcomes);
    let figures = out.join(FIGURES);
    write_figure(
        &figures,
        "time_history",
        &time_history(&spec, &done, &order),
    )?;
    write_bar_chart(&figures, "bars", &bars(&done, &order))?;
    let wall = start.elapsed().as_secs_f64();
    let simulations: usize = done.iter().map(|d| d.simulations).sum();
    let threads = pool.current_num_threads();
    let readme = readme(
        &spec,
        file,
        out,
        &outcomes,
        &order,
        &Timing {
            wall_s: wall,
            ran_s: ran,
            threads,
            simulations,
            per_variant: done.iter().map(|d| d.wall_s).collect(),
        },
    );
    let path = out.join("README.md");
    crate::report::files::write_atomic(&path, readme)
        .with_context(|| format!("cannot write {}", path.display()))?;
    let report = json!({
        "comparison": spec,
        "ranking": order.iter().map(|&i| outcomes[i].name.clone()).collect::<Vec<_>>(),
        "variants": outcomes,
        "run": {
            "wall_time_s": wall,
            "threads": threads,
            "simulations_run": simulations,
        },
    });
    crate::report::files::write_json(&out.join("comparison.json"), &report, None)?;
    write_table_csv(&out.join("table.csv"), &spec, &outcomes, &order)?;

    crate::outln!(
        "{}: {} variants, {} simulations in {:.1} s on {} threads",
        spec.comparison.name,
        outcomes.len(),
        simulations,
        wall,
        threads
    );
    let mut rank = 0;
    for &i in &order {
        let o = &outcomes[i];
        let place = if o.decay_rate().is_some() {
            rank += 1;
            format!("{rank:>3}.")
        } else {
            "  -.".into()
        };
        let what = match o.decay_rate() {
            Some(r) => format!(
                "decay_rate_energy {r:.4} 1/s, modal ζω {}",
                o.modal_decay_rate()
                    .map_or("n/a".into(), |m| format!("{m:.4} 1/s"))
            ),
            None => format!(
                "{}: {}",
                o.status,
                o.reason.clone().unwrap_or_else(|| "no decay rate".into())
            ),
        };
        crate::outln!("{place} {:<24} {what}", o.name);
    }
    crate::outln!("results in {}", out.display());
    Ok(())
}

/// Re-optimise (if asked), run and analyse one variant; write its folder.
fn run_variant(
    spec: &ComparisonSpec,
    v: &Variant,
    base: &Model,
    journal: Option<&Journal>,
    out: &Path,
    pb: &ProgressBar,
) -> Result<Done> {
    let start = Instant::now();
    let dir = out.join(&v.name);
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut simulations = 0;
    let (model, reoptimised) = match &spec.reoptimise {
        None => (base.clone(), None),
        Some(_) => {
            let study = spec.study_for(v)?;
            let ev = Evaluator::new(&study, base.clone(), journal).with_observer(|_: &Record| {
                pb.inc(1);
            });
            let stopped = optimise::run(&ev);
            // the variant's own settings too, so re-optimising never makes it worse
            let own: Option<Vec<f64>> = study
                .variables
                .iter()
                .map(|var| model_value(base, &var.key).filter(|x| *x >= var.min && *x <= var.max))
                .collect();
            let start_eval = own.as_ref().map(|vals| {
                let unit: Vec<f64> = study
                    .variables
                    .iter()
                    .zip(vals)
                    .map(|(var, x)| var.unit(*x))
                    .collect();
                ev.evaluate(own_stream(&study), 0, &unit)
            });
            if start_eval.is_none() {
                pb.inc(1);
            }
            let records = ev.records();
            write_evaluations(&dir.join("evaluations.csv"), &ev, &records)?;
            simulations += records
                .iter()
                .filter(|r| !r.reused)
                .map(|r| r.eval.simulations)
                .sum::<usize>();
            let best = optimise::best(&records);
            let values: Vec<f64> = match (best, &own) {
                (Some(b), _) => b.eval.values.clone(),
                (None, Some(own)) => own.clone(),
                (None, None) => study
                    .variables
                    .iter()
                    .map(|var| model_value(base, &var.key).unwrap_or(var.value(0.5)))
                    .collect(),
            };
            let model = match best {
                Some(b) => ev
                    .model_at_point(&Evaluator::point_of(&b.eval))
                    .map_err(anyhow::Error::msg)?,
                None => base.clone(),
            };
            let r = Reoptimised {
                values: study
                    .variables
                    .iter()
                    .zip(&values)
                    .map(|(var, x)| (var.key.clone(), *x))
                    .collect(),
                feasible: best.is_some(),
                objective: best.and_then(|b| b.eval.objective),
                start_objective: start_eval.and_then(|e| e.objective),
                evaluations: records.len(),
                infeasible: records.iter().filter(|r| !r.eval.feasible).count(),
                timeouts: records
                    .iter()
                    .filter(|r| r.eval.status == "timeout")
                    .count(),
                reused: records.iter().filter(|r| r.reused).count(),
                stopped,
            };
            (model, Some(r))
        }
    };
    if spec.reoptimise.is_none() {
        pb.inc(1);
    }
    crate::report::files::write_atomic(dir.join("model.toml"), model.to_toml_string())?;
    let run = simulate(&model);
    simulations += 1;
    let modes = modal_analysis(&model);
    let (status, reason, summary) = match &run {
        Ok(r) => (
            serde_json::to_value(r.summary.status)?
                .as_str()
                .unwrap_or("ok")
                .to_string(),
            r.summary.reason.clone(),
            Some(r.summary.clone()),
        ),
        Err(e) => ("invalid".to_string(), Some(e.to_string()), None),
    };
    let (first_mode, modal_error, generator_ratio) = match &modes {
        Ok(m) => {
            let ratio = if model.generator.joint == 2 {
                m.dphi2_dw
            } else {
                m.dphi1_dw
            };
            (m.damped.first().copied(), None, Some(ratio.abs()))
        }
        Err(e) => (None, Some(e.to_string()), None),
    };
    if let Some(s) = &summary {
        crate::report::files::write_json(&dir.join("summary.json"), s, None)?;
    }
    if let Ok(m) = &modes {
        crate::report::files::write_json(&dir.join("modes.json"), m, None)?;
    }
    let outcome = Outcome {
        name: v.name.clone(),
        about: v.about.clone(),
        status,
        reason,
        summary,
        first_mode,
        modal_error,
        generator_ratio,
        reoptimised,
    };
    Ok(Done {
        outcome,
        run: run.ok(),
        wall_s: start.elapsed().as_secs_f64(),
        simulations,
    })
}

/// The stream number of the evaluation at a variant's own settings in its
/// `evaluations.csv`: the one after the optimiser's streams.
fn own_stream(study: &crate::study::StudySpec) -> usize {
    match study.optimiser.method {
        crate::study::spec::Method::NelderMead => study.optimiser.starts,
        _ => 1,
    }
}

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
fn time_history(spec: &ComparisonSpec, done: &[Done], order: &[usize]) -> Figure {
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
fn bars(done: &[Done], order: &[usize]) -> BarChart {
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

/// One row per variant, in ranking order.
fn write_table_csv(
    path: &Path,
    spec: &ComparisonSpec,
    outcomes: &[Outcome],
    order: &[usize],
) -> Result<()> {
    let mut w = crate::report::files::csv_writer(path)?;
    let vars: Vec<String> = spec
        .reoptimise
        .iter()
        .flat_map(|r| r.variables.iter().map(|v| v.key.clone()))
        .collect();
    let mut header: Vec<String> = [
        "rank",
        "variant",
        "status",
        "decay_rate_energy (1/s)",
        "decay_rate_envelope (1/s)",
        "settling_time (s)",
        "min_reach_margin (m)",
        "peak_current_a (A)",
        "first_mode_freq (Hz)",
        "first_mode_damping_ratio",
        "first_mode_zeta_omega (1/s)",
        "generator_ratio (rad/m)",
        "actuator_work (J)",
        "l2_travel_m (m)",
        "limit_time (s)",
    ]
    .map(String::from)
    .to_vec();
    header.extend(vars.iter().cloned());
    header.push("reason".into());
    w.write_record(&header)?;
    let f = |v: Option<f64>| v.map(|x| format!("{x:e}")).unwrap_or_default();
    let mut rank = 0;
    for &i in order {
        let o = &outcomes[i];
        let s = o.summary.as_ref();
        let r = if o.decay_rate().is_some() {
            rank += 1;
            rank.to_string()
        } else {
            String::new()
        };
        let mut row = vec![
            r,
            o.name.clone(),
            o.status.clone(),
            f(s.and_then(|s| s.decay_rate_energy)),
            f(s.and_then(|s| s.decay_rate_envelope)),
            f(s.and_then(|s| s.settling_time)),
            f(s.map(|s| s.min_reach_margin)),
            f(s.map(|s| s.peak_current_a)),
            f(o.first_mode.map(|m| m.freq_hz)),
            f(o.first_mode.map(|m| m.damping_ratio)),
            f(o.modal_decay_rate()),
            f(o.generator_ratio),
            f(s.map(|s| s.actuator_work_j)),
            f(s.map(|s| s.l2_travel_m)),
            f(s.and_then(|s| s.limit_time)),
        ];
        for k in 0..vars.len() {
            row.push(f(o
                .reoptimised
                .as_ref()
                .and_then(|r| r.values.get(k))
                .map(|(_, x)| *x)));
        }
        row.push(o.reason.clone().unwrap_or_default());
        w.write_record(&row)?;
    }
    crate::report::files::finish_csv(w)?;
    Ok(())
}

/// How long the comparison took.
struct Timing {
    wall_s: f64,
    ran_s: f64,
    threads: usize,
    simulations: usize,
    per_variant: Vec<f64>,
}

/// The generated README: the ranking, why the best is best, the table, the
/// figures, the variants and how to rerun.
fn readme(
    spec: &ComparisonSpec,
    file: &Path,
    out: &Path,
    outcomes: &[Outcome],
    order: &[usize],
    t: &Timing,
) -> String {
    let c = &spec.comparison;
    let mut s = String::new();
    let _ = write!(
        s,
        "# Comparison: {}\n\n\
         Generated by `vamp compare`; do not edit by hand. To regenerate it:\n\n\
         ```sh\ncargo run --release -- compare {} --out {}\n```\n\n",
        c.name,
        file.display(),
        out.display()
    );
    if !c.about.trim().is_empty() {
        let _ = write!(s, "{}\n\n", c.about.trim());
    }
    let base = match (&spec.base.case, &spec.base.model) {
        (Some(case), _) => format!("the built-in case `{case}`"),
        (None, Some(m)) => format!("the model file `{}`", m.display()),
        (None, None) => "MODEL.md's defaults".into(),
    };
    let base_set = if spec.base.set.is_empty() {
        String::new()
    } else {
        format!(
            " with {}",
            spec.base
                .set
                .iter()
                .map(|x| format!("`{x}`"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    let _ = write!(
        s,
        "Every variant is {base}{base_set}, then the variant's own keys. "
    );
    match &spec.reoptimise {
        Some(r) => {
            let vars: Vec<String> = r
                .variables
                .iter()
                .map(|v| {
                    format!(
                        "`{}` in [{}, {}]{}",
                        v.key,
                        v.min,
                        v.max,
                        if v.log { " (log scale)" } else { "" }
                    )
                })
                .collect();
            let cons: Vec<String> = r
                .constraints
                .iter()
                .map(|c| match (c.min, c.max) {
                    (Some(lo), Some(hi)) => format!("{lo} <= {} <= {hi}", c.score),
                    (Some(lo), None) => format!("{} >= {lo}", c.score),
                    (None, Some(hi)) => format!("{} <= {hi}", c.score),
                    (None, None) => c.score.clone(),
                })
                .collect();
            let _ = write!(
                s,
                "Each variant was re-optimised before it was compared, so that each geometry is \
                 compared at its best settings and not at one geometry's: {} searched by {} \
                 with {} evaluations per variant (seed {}) for the {} {} of `{}`{}; the variant's \
                 own settings were evaluated too, so re-optimising never makes a variant worse. \
                 The table shows the nominal run at the best settings found; in each variant's \
                 `evaluations.csv` the last stream is the variant's own settings.\n\n",
                vars.join(", "),
                serde_json::to_value(r.optimiser.method)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_string))
                    .unwrap_or_default(),
                r.budget,
                r.seed,
                match r.objective.sense {
                    crate::study::spec::Sense::Maximise => "largest",
                    crate::study::spec::Sense::Minimise => "least",
                },
                match spec
                    .study_for(&spec.variants[0])
                    .map(|st| st.robust())
                    .unwrap_or(crate::study::spec::Robust::None)
                {
                    crate::study::spec::Robust::None => "nominal value",
                    crate::study::spec::Robust::Mean => "ensemble mean",
                    crate::study::spec::Robust::Quantile => "ensemble quantile",
                },
                r.objective.score,
                if cons.is_empty() {
                    String::new()
                } else {
                    format!(", subject to {}", cons.join(" and "))
                }
            );
        }
        None => s.push_str("No setting is re-optimised: every variant runs as given.\n\n"),
    }
    let _ = write!(
        s,
        "Wall time: {:.1} s for the whole comparison ({:.1} s running the variants, {} \
         simulations, on {} threads); the slowest variant took {:.1} s.\n\n",
        t.wall_s,
        t.ran_s,
        t.simulations,
        t.threads,
        t.per_variant.iter().copied().fold(0.0, f64::max)
    );
    s.push_str(
        "## Ranking\n\nBy decay_rate_energy, MODEL.md's primary score (highest first), with the \
         first coupled mode's ζω from the linear modal analysis beside it as the prediction.\n\n",
    );
    let mut rank = 0;
    for &i in order {
        let o = &outcomes[i];
        match o.decay_rate() {
            Some(r) => {
                rank += 1;
                let _ = writeln!(
                    s,
                    "{rank}. **{}**: decay_rate_energy {r:.4} 1/s (modal ζω {}){}",
                    o.name,
                    o.modal_decay_rate()
                        .map_or("n/a".into(), |m| format!("{m:.4} 1/s")),
                    if o.about.is_empty() {
                        String::new()
                    } else {
                        format!(" - {}", o.about)
                    }
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "- **{}**: not ranked, status `{}`: {}",
                    o.name,
                    o.status,
                    o.reason
                        .clone()
                        .unwrap_or_else(|| "no decay rate could be fitted".into())
                );
            }
        }
    }
    let _ = write!(
        s,
        "\n## Why the best is best\n\n{}\n\n",
        compare::verdict(outcomes, spec)
    );
    let _ = write!(
        s,
        "## Table\n\n{}\n\
         Decay rates, settling time, least reach margin, peak current, actuator work W_a and \
         arm-length travel are the run's scores (MODEL.md section 7; each variant's \
         `summary.json`). The first mode, its damping ratio and ζω = -Re(λ) come from the damped \
         modal analysis about the rest state (`modes.json`); in the linear limit the beam energy \
         falls as exp(-2ζωt), so ζω predicts decay_rate_energy. The generator ratio is |dφ/dw_a| \
         of the generator's joint at rest: the velocity amplification the dyad gives the \
         generator. A variant that could not start or stopped at the hard limit is listed with \
         its status and not ranked.\n\n",
        compare::table(outcomes, order, spec)
    );
    s.push_str(&format!(
        "## Figures\n\n![Time histories]({FIGURES}/time_history.png)\n\n\
         The attachment-node displacement (top) and the beam energy on a log scale (bottom) of \
         every variant, overlaid; a straight line is an exponential decay, and ln E_b falls at \
         twice decay_rate_energy. ([SVG]({FIGURES}/time_history.svg))\n\n\
         ![Bar chart]({FIGURES}/bars.png)\n\n\
         Best first: the simulated decay rate with the modal prediction ζω as a black tick, the \
         least reach margin, the generator's velocity ratio and the peak generator current. ([SVG]({FIGURES}/bars.svg))\n\n"
    ));
    s.push_str("## Variants\n\n| variant | about | keys | files |\n|---|---|---|---|\n");
    for v in &spec.variants {
        let keys = if v.set.is_empty() {
            "(the base)".to_string()
        } else {
            v.set
                .iter()
                .map(|x| format!("`{x}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let n = &v.name;
        let mut files = vec![format!("[model.toml]({n}/model.toml)")];
        let o = outcomes.iter().find(|o| &o.name == n);
        if o.is_some_and(|o| o.summary.is_some()) {
            files.push(format!("[summary.json]({n}/summary.json)"));
        }
        if o.is_some_and(|o| o.first_mode.is_some() || o.generator_ratio.is_some()) {
            files.push(format!("[modes.json]({n}/modes.json)"));
        }
        if spec.reoptimise.is_some() {
            files.push(format!("[evaluations.csv]({n}/evaluations.csv)"));
        }
        let _ = writeln!(s, "| {n} | {} | {keys} | {} |", v.about, files.join(", "));
    }
    let _ = write!(
        s,
        "\nEach folder's `model.toml` is the exact model of the row (after any re-optimisation); \
         `vamp simulate --config {}/<variant>/model.toml --out DIR` reruns it and writes its \
         time series. `table.csv` holds the table at full precision and `comparison.json` \
         everything above.",
        out.display()
    );
    if spec.reoptimise.is_some() {
        s.push_str(
            " A comparison that was interrupted continues from the journals in each variant's \
             folder with `--resume`.",
        );
    }
    s.push('\n');
    s
}
