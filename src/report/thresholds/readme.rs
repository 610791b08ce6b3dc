//! The generated README of `vamp thresholds`: the tuned thresholds as
//! intervals, the physics behind the paper's ordering, and how the tuning
//! moves with each assumption.

use crate::report::format::{f3, f4, o4, pct};
use crate::study::thresholds::{
    ExplainRun, MechanismResult, Ordering, Plateau, SweepRow, ThresholdReport,
};

/// "[lo, hi]" with "<=" / ">=" marking an end where the plateau reaches
/// the range searched (it may go on beyond).
pub fn interval_text(p: &Plateau) -> String {
    format!(
        "[{}{}, {}{}]",
        if p.open_below() { "<=" } else { "" },
        f3(p.lo),
        if p.open_above() { ">=" } else { "" },
        f3(p.hi)
    )
}

/// The interval with its width: between the sampled width and the gap
/// between the first samples outside, or "or more" for an open plateau.
pub fn plateau_text(p: &Plateau) -> String {
    let width = match (p.outer_lo, p.outer_hi) {
        (Some(a), Some(b)) => format!("width {} to {}", f3(p.width), f3(b - a)),
        _ => format!("width {} or more", f3(p.width)),
    };
    format!("{} ({width})", interval_text(p))
}

/// The explaining run of a label.
fn explain<'r>(m: &'r MechanismResult, label: &str) -> Option<&'r ExplainRun> {
    m.explain.iter().find(|e| e.label == label)
}

/// The physics behind the ordering, from the explaining runs.
fn why(report: &ThresholdReport, o: &Ordering) -> String {
    use std::fmt::Write as _;
    let find = |n: &str| report.mechanisms.iter().find(|m| m.name == n);
    let (Some(lo), Some(hi)) = (find(&o.lower), find(&o.higher)) else {
        return String::new();
    };
    let mut s = String::new();
    let (Some(pl), Some(ph)) = (lo.nominal_plateau, hi.nominal_plateau) else {
        return "A mechanism has no feasible threshold, so there is no ordering to explain.".into();
    };
    let run = |m: &MechanismResult, label: &str| explain(m, label).cloned();
    let wa = |e: &ExplainRun| {
        format!(
            "W_a = {:+.4} J ({} of E(0))",
            e.actuator_work_j,
            pct(e.actuator_work_j, e.initial_energy_j)
        )
    };
    let first = |e: &ExplainRun| {
        e.first_ramp
            .map(|t| format!("{} ramps from t = {:.2} s", e.ramps, t))
            .unwrap_or_else(|| "no ramp".into())
    };
    // the mechanism the paper tuned higher
    if let (Some(opt), Some(top)) = (run(hi, "nominal optimum"), run(hi, "top of the range")) {
        let cheap = opt.actuator_work_j.abs() < 0.1 * opt.initial_energy_j
            && top.actuator_work_j.abs() < 0.1 * top.initial_energy_j;
        let _ = write!(
            s,
            "For the {} mechanism, at its optimum ({} rad) the actuator's work is {} over {}, and \
             at the top of the range ({} rad) {} over {}{}. Each ramp moves the singular position \
             towards the swinging dyad, which raises the velocity amplification and with it the \
             generator's damping, so the sooner the arm is shortened the better. The threshold \
             only decides how soon: a ramp may start once a swing falls below it, and the margin \
             rule (`l1 + l2 - step - r_peak >= margin`) paces the ramps after that. ",
            hi.name,
            f3(ph.at),
            wa(&opt),
            first(&opt),
            f3(report.study.tuning.max),
            wa(&top),
            first(&top),
            if cheap {
                ": the massless arms store no kinetic energy, so the ramps cost little"
            } else {
                ""
            },
        );
        if ph.open_above() {
            let _ = write!(
                s,
                "Its plateau is open above: from {} rad on, every larger threshold gives the same \
                 decay within {} %. A larger one starts the first ramp earlier (t = {} s at the \
                 top of the range against {} s at the optimum) but not the last ({} s against {} \
                 s, the arm then at {:.1} mm against {:.1} mm): the ramps after the first wait for \
                 the margin rule, not for the threshold. The tuned value is the least threshold \
                 that achieves the plateau. ",
                f3(ph.lo),
                100.0 * report.study.tuning.plateau,
                top.first_ramp.map_or("n/a".into(), |t| format!("{t:.2}")),
                opt.first_ramp.map_or("n/a".into(), |t| format!("{t:.2}")),
                top.last_ramp.map_or("n/a".into(), |t| format!("{t:.2}")),
                opt.last_ramp.map_or("n/a".into(), |t| format!("{t:.2}")),
                1e3 * top.final_l2,
                1e3 * opt.final_l2,
            );
        }
    }
    if let (Some(opt), Some(top), Some(none)) = (
        run(lo, "nominal optimum"),
        run(lo, "top of the range"),
        run(lo, "no control"),
    ) {
        let _ = write!(
            s,
            "For the {} mechanism the shortening is imposed on arms that carry mass: near the \
             singular position a small change of l2 swings the arms (with the effective mass \
             they add at the attachment node, 6.8 kg for MODEL.md's dyad) through a large \
             angle, and the actuator exchanges energy with them, in or out depending on where in \
             the swing each ramp falls. At its optimum ({} rad, {} 1/s against {} 1/s without \
             control) {} over {}; at the top of the range ({} rad, {} 1/s) {} over {}",
            lo.name,
            f3(pl.at),
            f4(pl.value),
            o4(none.decay_rate_energy),
            wa(&opt),
            first(&opt),
            f3(report.study.tuning.max),
            o4(top.decay_rate_energy),
            wa(&top),
            first(&top),
        );
        if let Some(p) = run(lo, "paper") {
            let _ = write!(
                s,
                "; at the paper's {} rad ({} 1/s) {} over {}",
                f3(lo.paper),
                o4(p.decay_rate_energy),
                wa(&p),
                first(&p)
            );
        }
        s.push_str(". ");
        let early_costs = top.actuator_work_j > opt.actuator_work_j
            && top
                .first_ramp
                .zip(opt.first_ramp)
                .is_some_and(|(a, b)| a < b);
        if early_costs && !pl.open_above() {
            let _ = write!(
                s,
                "Early ramps, taken while the swing is still large, put energy into the system \
                 instead of taking it out, so a large threshold is penalised and the optimum is \
                 a window bounded above ({} rad here), below the {} mechanism's. ",
                f3(pl.hi),
                hi.name
            );
        }
    }
    if o.nominal && o.plateaus {
        s.push_str(
            "That is why the ordering holds, and robustly: the whole near-optimal window of the \
             one lies below the other's.",
        );
    } else if o.nominal {
        s.push_str(
            "The optima are in the paper's order, but the plateaus overlap, so the order \
             rests on where inside its plateau each optimum happens to fall.",
        );
    } else {
        s.push_str("Here the optima are not in the paper's order.");
    }
    s
}

/// The generated README of `vamp thresholds`.
pub fn readme(report: &ThresholdReport, decay_stem: &str, assumption_stem: &str) -> String {
    use std::fmt::Write as _;
    let st = &report.study;
    let rel = 100.0 * st.tuning.plateau;
    let mut s = String::new();
    let _ = write!(
        s,
        "# The tuned thresholds ({name})\n\n\
         Generated by `vamp thresholds`; do not edit by hand. The paper reports controller \
         thresholds tuned with R = 10 ohm and the initial arm length 0.224 m; this study tunes \
         `controller.threshold` for each mechanism under exactly those conditions \
         (`{set}`), checks the tuning with a fine sweep, and tunes again while one assumed \
         parameter of MODEL.md at a time is changed. To regenerate it:\n\n\
         ```sh\ncargo run --release -- thresholds studies/{name}.toml --out results/{name}\n```\n\n\
         {timing}. This invocation: {ev} evaluations ({reused} answered from the journal or an \
         identical request), {sims} simulations.\n\n",
        name = st.study.name,
        set = if st.base.set.is_empty() {
            "no overrides".to_string()
        } else {
            st.base.set.join("`, `")
        },
        timing = report.timing.text(
            report.wall_time_s,
            report.threads,
            &format!("simulations of {} s each", report.duration_s)
        ),
        ev = report.evaluations,
        reused = report.reused,
        sims = report.simulations,
    );
    s.push_str("## Verdict\n\n");
    if let Some(o) = &report.ordering {
        let holds = o.nominal;
        let _ = write!(
            s,
            "**The paper's ordering ({} tuned lower than {}) {} in vamp.** ",
            o.lower,
            o.higher,
            if holds { "holds" } else { "does not hold" }
        );
        let pick = |n: &str| report.mechanisms.iter().find(|m| m.name == n);
        if let (Some(a), Some(b)) = (pick(&o.lower), pick(&o.higher)) {
            let _ = write!(
                s,
                "Nominal optima: {} {} rad against {} {} rad (the paper: {} and {} rad); robust \
                 optima {} against {} rad ({}); the {} near-optimal plateau {} the {} one.\n\n",
                a.name,
                a.nominal_plateau.map_or("n/a".into(), |p| f3(p.at)),
                b.name,
                b.nominal_plateau.map_or("n/a".into(), |p| f3(p.at)),
                f3(a.paper),
                f3(b.paper),
                a.robust_plateau.map_or("n/a".into(), |p| f3(p.at)),
                b.robust_plateau.map_or("n/a".into(), |p| f3(p.at)),
                if o.robust {
                    "in the same order"
                } else {
                    "not in that order"
                },
                a.name,
                if o.plateaus {
                    "lies wholly below"
                } else {
                    "overlaps or lies above"
                },
                b.name
            );
        }
        let _ = write!(s, "**Why, in the physics.** {}\n\n", why(report, o));
        let by = &report.ordering_by_assumption;
        if !by.is_empty() {
            let held = by
                .iter()
                .filter(|(_, _, o)| o.as_ref().is_some_and(|o| o.nominal))
                .count();
            let fails: Vec<String> = by
                .iter()
                .filter(|(_, _, o)| !o.as_ref().is_some_and(|o| o.nominal))
                .map(|(k, v, _)| format!("{k} = {v}"))
                .collect();
            let _ = write!(
                s,
                "**Dependence on the assumptions.** Tuned again at {} values of the assumed \
                 parameters (one at a time, the others at MODEL.md's values), the ordering holds \
                 at {held} of them{}. The tuned values themselves move a lot: see \
                 [the table below](#the-tuned-threshold-against-the-assumptions).\n\n",
                by.len(),
                if fails.is_empty() {
                    String::new()
                } else {
                    format!(" and fails at {}", fails.join(", "))
                }
            );
        }
    }
    s.push_str(
        "| mechanism | paper (rad) | nominal optimum (rad) | decay rate there (1/s) | nominal plateau (rad) \
         | robust optimum (rad) | robust mean there (1/s) | robust plateau (rad) | decay rate at the paper's \
         threshold, nominal / robust (1/s) | without control (1/s) | hard limit hit in the sweep |\n\
         |---|---:|---:|---:|---|---:|---:|---|---:|---:|---|\n",
    );
    for m in &report.mechanisms {
        let n = m.nominal_plateau;
        let r = m.robust_plateau;
        let lim = m.limit_thresholds();
        let mem = m.member_failures();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} / {} | {} | {} |",
            m.name,
            f3(m.paper),
            n.map_or("n/a".into(), |p| f3(p.at)),
            n.map_or("n/a".into(), |p| f4(p.value)),
            n.map_or("n/a".into(), |p| plateau_text(&p)),
            r.map_or("n/a".into(), |p| f3(p.at)),
            r.map_or("n/a".into(), |p| f4(p.value)),
            r.map_or("n/a".into(), |p| plateau_text(&p)),
            o4(m.at_paper.0),
            o4(m.at_paper.1),
            o4(m.uncontrolled()),
            match (lim.is_empty(), mem.is_empty()) {
                (true, true) => "never".to_string(),
                _ => format!(
                    "nominal at {} thresholds, an ensemble member at {} more",
                    lim.len(),
                    mem.len()
                ),
            }
        );
    }
    let _ = write!(
        s,
        "\nThe optimum is the best sample (ties to the smallest threshold) over the fine sweep \
         and the tuning's own samples together; the plateau is the run of consecutive samples \
         around it within {rel} % of its decay rate (see [definitions](#definitions)).\n\n"
    );
    let _ = write!(
        s,
        "## The decay rate against the threshold\n\n![decay rate against the threshold]({decay_stem}.png)\n\n\
         ([SVG]({decay_stem}.svg)) The top panel shows both mechanisms on one axis, the others \
         one each with the plateau (black bar), the optima and the paper's value. The curves are \
         staircases: a ramp starts at an extremum whose swing is below the threshold, so the \
         run changes only where the threshold crosses one of the swings it sees, and there the \
         decay rate jumps, up or down, when one ramp decision flips. {}\n\n",
        if report
            .mechanisms
            .iter()
            .all(|m| m.limit_thresholds().is_empty() && m.member_failures().is_empty())
        {
            "No threshold of the sweep hits the hard limit, for the nominal run or any ensemble \
             member: the margin rule keeps every ramp clear of it."
                .to_string()
        } else {
            let mut t = String::from("Markers show where the hard limit is hit:");
            for m in &report.mechanisms {
                let lim = m.limit_thresholds();
                if !lim.is_empty() {
                    let _ = write!(
                        t,
                        " {} nominal runs at {} sweep thresholds from {} to {} rad;",
                        m.name,
                        lim.len(),
                        f3(lim[0]),
                        f3(lim[lim.len() - 1])
                    );
                }
                let mem = m.member_failures();
                if !mem.is_empty() {
                    let _ = write!(
                        t,
                        " {} ensemble members (nominal run ok) at {} thresholds from {} to {} rad;",
                        m.name,
                        mem.len(),
                        f3(mem[0]),
                        f3(mem[mem.len() - 1])
                    );
                }
            }
            t.pop();
            t.push('.');
            t
        }
    );
    for m in &report.mechanisms {
        let none: Vec<&SweepRow> = m
            .sweep
            .iter()
            .take_while(|r| r.ramps == Some(0.0))
            .collect();
        if let Some(last) = none.last() {
            let _ = write!(
                s,
                "Up to {} rad no ramp starts in a run of the {} mechanism (no swing of the run \
                 is that small while the margin rule allows a step): its decay rate there is the \
                 uncontrolled one, {} 1/s. ",
                f3(last.threshold),
                m.name,
                o4(last.nominal)
            );
        } else if let Some(first) = m.sweep.first() {
            let _ = write!(
                s,
                "Already at {} rad, the smallest threshold swept, the {} mechanism's controller \
                 starts ramps. ",
                f3(first.threshold),
                m.name
            );
        }
    }
    s.push_str("\n\nAround the paper's values the sweep shows how sharp the steps are:");
    for m in &report.mechanisms {
        let near: Vec<String> = m
            .sweep
            .iter()
            .filter(|r| (r.threshold - m.paper).abs() <= 0.0061)
            .map(|r| {
                format!(
                    "{} rad: {} 1/s, {} ramps",
                    f3(r.threshold),
                    o4(r.nominal),
                    r.ramps.map_or("?".into(), |k| format!("{k}"))
                )
            })
            .collect();
        if !near.is_empty() {
            let _ = write!(s, " {} {};", m.name, near.join(", "));
        }
    }
    s.pop();
    s.push_str(
        ". A step of the decay rate comes with a change of the ramp schedule: one extremum \
         more or less starts a ramp, which shifts every later decision.\n\n\
         ### The bracketing search checked by the sweep\n\n",
    );
    for m in &report.mechanisms {
        for (label, t, all, agrees) in [
            ("nominal", &m.nominal, &m.nominal_plateau, m.sweep_agrees.0),
            ("robust", &m.robust, &m.robust_plateau, m.sweep_agrees.1),
        ] {
            let found = t.plateau.map_or("nothing feasible".into(), |p| {
                format!("{} rad ({} 1/s)", f3(p.at), f4(p.value))
            });
            let _ = writeln!(
                s,
                "- {} {}: the coarse sweep ({} points) and the bracketing search in [{}, {}] rad \
                 ({} evaluations, {}) found {}; {}.",
                m.name,
                label,
                st.tuning.coarse,
                f3(t.bracket.0),
                f3(t.bracket.1),
                t.samples.len(),
                t.stopped,
                found,
                match (agrees, all) {
                    (true, _) => "the fine sweep finds nothing better (it agrees within the plateau tolerance)".to_string(),
                    (false, Some(p)) => format!(
                        "**the fine sweep finds better**: {} rad ({} 1/s), a step the coarse grid \
                         stepped over; the optimum reported above is the sweep's",
                        f3(p.at),
                        f4(p.value)
                    ),
                    (false, None) => "the sweep has nothing feasible either".to_string(),
                }
            );
        }
    }
    s.push_str(
        "\n### What the runs do at the chosen thresholds\n\n\
         | mechanism | run | threshold (rad) | decay rate (1/s) | ramps | first / last ramp (s) \
         | W_a (J) | D_j (J) | D_s (J) | least margin (mm) | final l2 (mm) |\n\
         |---|---|---:|---:|---:|---|---:|---:|---:|---:|---:|\n",
    );
    for m in &report.mechanisms {
        for e in &m.explain {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {:+.4} | {:.4} | {:.4} | {:.2} | {:.1} |",
                m.name,
                e.label,
                e.threshold.map_or("-".into(), f3),
                o4(e.decay_rate_energy),
                e.ramps,
                match (e.first_ramp, e.last_ramp) {
                    (Some(a), Some(b)) => format!("{a:.2} / {b:.2}"),
                    _ => "-".into(),
                },
                e.actuator_work_j,
                e.joule_loss_j,
                e.structural_loss_j,
                1e3 * e.min_reach_margin,
                1e3 * e.final_l2
            );
        }
    }
    s.push_str(
        "\nW_a is the actuator's work on the arm length (positive: energy put in), D_j the Joule \
         loss, D_s the structural loss, all over the whole run; E(0) is the same in every run.\n\n",
    );
    if !report.assumptions.is_empty() {
        let _ = write!(
            s,
            "## The tuned threshold against the assumptions\n\n\
             ![tuned threshold against each assumption]({assumption_stem}.png)\n\n\
             ([SVG]({assumption_stem}.svg)) Each assumed parameter in turn, the others at MODEL.md's \
             values; at each value both thresholds are tuned again (coarse sweep and bracketing \
             search, nominal and robust; no fine sweep, so a narrow step between coarse points can \
             be missed). Vertical bars are the nominal plateaus; the dashed horizontals the paper's \
             values. In the tables `<=` and `>=` mark a plateau that reaches the end of the range \
             searched ([{min}, {max}] rad) and may go on beyond it. A robust optimum at the bottom \
             of the range, with its plateau open below, is a threshold too small for any ramp to \
             start when no ramp starts there (see the sweep's no-ramp range above): on the \
             ensemble mean, not controlling at all is then as good as any threshold tried.\n\n",
            min = st.tuning.min,
            max = st.tuning.max
        );
        for a in &st.assumptions {
            let def = report
                .assumption_defaults
                .iter()
                .find(|(k, _)| *k == a.key)
                .and_then(|(_, v)| *v);
            let _ = write!(
                s,
                "**{}** (MODEL.md: {})\n\n| value |",
                a.key,
                def.map_or("n/a".into(), |v| format!("{v}"))
            );
            for m in &st.mechanisms {
                let _ = write!(
                    s,
                    " {0} nominal (rad) | {0} plateau (rad) | {0} robust (rad) | {0} robust plateau (rad) |",
                    m.name
                );
            }
            s.push_str(" paper's ordering |\n|---:|");
            for _ in &st.mechanisms {
                s.push_str("---:|---|---:|---|");
            }
            s.push_str("---|\n");
            for &v in &a.values {
                let _ = write!(s, "| {v} |");
                for m in &st.mechanisms {
                    let p = report
                        .assumptions
                        .iter()
                        .find(|p| p.key == a.key && p.value == v && p.mechanism == m.name);
                    let n = p.and_then(|p| p.nominal);
                    let r = p.and_then(|p| p.robust);
                    let _ = write!(
                        s,
                        " {} | {} | {} | {} |",
                        n.map_or("n/a".into(), |p| f3(p.at)),
                        n.map_or("n/a".into(), |p| interval_text(&p)),
                        r.map_or("n/a".into(), |p| f3(p.at)),
                        r.map_or("n/a".into(), |p| interval_text(&p)),
                    );
                }
                let o = report
                    .ordering_by_assumption
                    .iter()
                    .find(|(k, x, _)| *k == a.key && *x == v)
                    .and_then(|(_, _, o)| o.as_ref());
                let _ = writeln!(
                    s,
                    " {} |",
                    match o {
                        Some(o) if o.nominal && o.plateaus => "holds (plateaus apart)",
                        Some(o) if o.nominal => "holds (plateaus overlap)",
                        Some(_) => "does not hold",
                        None => "n/a",
                    }
                );
            }
            s.push('\n');
        }
    }
    let _ = write!(
        s,
        "## Definitions\n\n\
         - **Decay rate**: `decay_rate_energy` of MODEL.md section 7, the primary score, \
         maximised.\n\
         - **Nominal**: the run of the study's model at that threshold.\n\
         - **Robust**: the mean of the decay rate over an ensemble of {n} runs, \
         `initial.w_attach` scaled by each of {f:?} and the threshold jittered by up to \
         +-{j} % (the same perturbations at every threshold); infeasible when the nominal run or \
         a member does not end `ok`.\n\
         - **Tuning**: {c} evenly spaced thresholds over [{min}, {max}] rad plus the paper's \
         value, then {meth:?} with {b} evaluations inside the best coarse sample's bracket \
         (its two neighbours). A threshold whose run hits the hard limit is infeasible.\n\
         - **Fine sweep**: {p} evenly spaced thresholds over [{smin}, {smax}] rad.\n\
         - **Plateau**: around the optimum, the run of consecutive samples (sweep and tuning \
         together, in threshold order) whose decay rate is within {rel} % of the optimum's; an \
         infeasible sample ends it. Its width is from its lowest to its highest sample, a \
         lower bound of the true width (the samples outside it bound it from above); \"open\" \
         means it reaches the end of the range searched and may go on.\n\
         - **Ordering**: the mechanism with the lower paper threshold has the lower nominal \
         optimum; \"plateaus apart\" when its whole plateau lies below the other's.\n\
         - Files: `thresholds.json` (everything), `sweep.csv`, `assumptions.csv`, and \
         `journal.jsonl` (every evaluation; `--resume` answers from it).\n",
        n = st.robust.members(),
        f = st.robust.amplitude_factors,
        j = 100.0 * st.robust.jitter,
        c = st.tuning.coarse,
        min = st.tuning.min,
        max = st.tuning.max,
        meth = st.tuning.method,
        b = st.tuning.budget,
        p = st.sweep.points,
        smin = st.sweep_range().0,
        smax = st.sweep_range().1,
    );
    s
}
