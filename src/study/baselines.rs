//! The simple alternatives every optimum is held against: the base design,
//! the base with each categorical variable at each of its other choices
//! (above all the controller switched off, whether or not the study varies
//! it), and each numeric variable tuned alone with the others at the base.
//!
//! A baseline that beats the optimum is a defect of the study, not a
//! finding: [`verdict`] says whether the box excluded it (the baseline lies
//! outside the variables' bounds or choices) or the optimiser missed it.
//!
//! Baselines run through their own [`Evaluator`] (sharing the study's
//! journal), so they never count towards the study's budget or its optimum.

use super::evaluate::{Evaluation, Evaluator};
use super::space::{base_value, value_text, Level, Point};
use super::spec::Sense;
use crate::config::ControllerKind;
use serde::Serialize;

/// First stream number of the baseline records.
pub const BASELINE_STREAM: usize = 1 << 30;

/// Evaluations for one variable tuned alone: a coarse grid, then a golden
/// section in the bracket around its best point.
pub const ALONE_BUDGET: usize = 13;

/// What a baseline is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BaselineKind {
    /// The base design as the study file gives it.
    Base,
    /// The base with one categorical variable at another choice.
    Choice,
    /// The base with its controller switched off (when the base has one).
    ControllerOff,
    /// One numeric variable tuned alone, the others at the base.
    Alone,
}

/// One baseline and its evaluation.
#[derive(Debug, Clone, Serialize)]
pub struct Baseline {
    pub kind: BaselineKind,
    /// In words, e.g. "generator.resistance alone".
    pub label: String,
    /// The overrides of the base that make it, as `KEY=VALUE`.
    pub sets: Vec<String>,
    /// Whether the design lies inside the study's bounds and choices.
    pub in_box: bool,
    /// Why not, when it does not.
    pub outside: Option<String>,
    pub evaluation: Evaluation,
    /// The overrides beyond the design's point (the controller switched
    /// off where the study cannot say it), to evaluate it again.
    #[serde(skip)]
    pub extra: Vec<String>,
    /// The design, its unset variables at the base.
    #[serde(skip)]
    pub point: Point,
}

/// Whether the base value of every variable lies in its range or choices;
/// the first variable that does not, in words.
fn base_outside(ev: &Evaluator<'_>, except: Option<usize>) -> Option<String> {
    for (i, v) in ev.space.variables.iter().enumerate() {
        if Some(i) == except {
            continue;
        }
        let Some(b) = base_value(&ev.base, &v.key) else {
            continue;
        };
        let in_choices = v.options().iter().any(|c| value_text(c) == value_text(&b));
        let in_range = v.has_range()
            && b.as_float()
                .or_else(|| b.as_integer().map(|x| x as f64))
                .is_some_and(|x| x >= v.min && x <= v.max);
        if !(in_choices || in_range) {
            return Some(format!(
                "{} = {} at the base lies outside the study's {}",
                v.key,
                value_text(&b),
                if v.is_categorical() {
                    "choices"
                } else {
                    "bounds"
                }
            ));
        }
    }
    None
}

/// Every variable inactive: the base design itself.
fn base_point(n: usize) -> Point {
    Point {
        values: vec![0.0; n],
        levels: vec![Level::Inactive; n],
    }
}

/// Evaluate the baselines of a study, in a fixed order.
pub fn evaluate(ev: &Evaluator<'_>) -> Vec<Baseline> {
    let vars = &ev.space.variables;
    let n = vars.len();
    let mut out = Vec::new();
    let mut stream = BASELINE_STREAM;
    let mut push = |kind,
                    label: String,
                    p: &Point,
                    extra: Vec<String>,
                    outside: Option<String>,
                    stream: usize| {
        let e = ev.evaluate_with(stream, 0, p, &extra);
        let mut sets = ev.space.sets(p);
        sets.extend(extra.iter().cloned());
        out.push(Baseline {
            kind,
            label,
            sets,
            in_box: outside.is_none(),
            outside,
            evaluation: e,
            extra,
            point: p.clone(),
        });
    };
    let base = base_point(n);
    push(
        BaselineKind::Base,
        "base design".into(),
        &base,
        Vec::new(),
        base_outside(ev, None),
        stream,
    );
    stream += 1;
    // each categorical variable at each of its other choices
    for (i, v) in vars.iter().enumerate() {
        let b = base_value(&ev.base, &v.key).map(|b| value_text(&b));
        for (k, c) in v.options().iter().enumerate() {
            if v.is_range(k) || Some(value_text(c)) == b {
                continue;
            }
            let mut p = base_point(n);
            p.levels[i] = Level::Choice(k);
            push(
                BaselineKind::Choice,
                format!("base with {} = {}", v.key, value_text(c)),
                &p,
                Vec::new(),
                base_outside(ev, Some(i)),
                stream,
            );
            stream += 1;
        }
    }
    // the controller switched off, where the study cannot say it
    let varies_kind = vars
        .iter()
        .any(|v| v.key == "controller.kind" && v.options().iter().any(|c| value_text(c) == "none"));
    if ev.base.controller.kind != ControllerKind::None && !varies_kind {
        push(
            BaselineKind::ControllerOff,
            "base with the controller off".into(),
            &base,
            vec!["controller.kind=none".into()],
            Some("controller.kind = none is not among the study's choices".into()),
            stream,
        );
        stream += 1;
    }
    // each numeric variable alone
    for (i, v) in vars.iter().enumerate() {
        if !v.has_range() {
            continue;
        }
        let at = |u: f64| {
            let mut p = base_point(n);
            p.levels[i] = Level::Number;
            p.values[i] = v.value(u);
            p
        };
        let (u, _) = alone(|seq, u| ev.evaluate_point(stream, seq, &at(u)));
        let p = at(u);
        push(
            BaselineKind::Alone,
            format!("{} alone", v.key),
            &p,
            Vec::new(),
            base_outside(ev, Some(i)),
            stream,
        );
        stream += 1;
    }
    out
}

/// A 1-D search of `f(seq, u)` over [0, 1]: a grid of 7, then a golden
/// section in the bracket around the grid's best, [`ALONE_BUDGET`] in all.
/// Returns the best unit coordinate and its evaluation.
pub fn alone(f: impl Fn(usize, f64) -> Evaluation) -> (f64, Evaluation) {
    let mut seq = 0;
    let mut eval = |u: f64| {
        let e = f(seq, u);
        seq += 1;
        (u, e)
    };
    let grid: Vec<(f64, Evaluation)> = (0..7).map(|k| eval(k as f64 / 6.0)).collect();
    let (kbest, _) = grid
        .iter()
        .enumerate()
        .min_by(|a, b| a.1 .1.cost.total_cmp(&b.1 .1.cost))
        .expect("seven points");
    let mut best = grid[kbest].clone();
    let (mut a, mut b) = (
        (kbest as f64 - 1.0).max(0.0) / 6.0,
        (kbest as f64 + 1.0).min(6.0) / 6.0,
    );
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let mut fc = eval(c);
    let mut fd = eval(d);
    for _ in 0..(ALONE_BUDGET - 9) {
        if fc.1.cost <= fd.1.cost {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = eval(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = eval(d);
        }
    }
    for cand in [fc, fd] {
        if cand.1.cost < best.1.cost {
            best = cand;
        }
    }
    best
}

/// The feasible baseline with the best objective (the first of equals), the
/// one the verdict and the fresh ensemble both name.
pub fn strongest(baselines: &[Baseline], sense: Sense) -> Option<&Baseline> {
    baselines
        .iter()
        .filter(|b| b.evaluation.objective.is_some())
        .reduce(
            |x, y| match (x.evaluation.objective, y.evaluation.objective) {
                (Some(a), Some(b)) if sense.better(b, a) => y,
                _ => x,
            },
        )
}

/// The baselines without an objective: a failed run or a broken constraint.
pub fn infeasible(baselines: &[Baseline]) -> impl Iterator<Item = &Baseline> {
    baselines
        .iter()
        .filter(|b| b.evaluation.objective.is_none())
}

/// The first line of a report: whether a baseline beats the optimum, and why.
pub fn verdict(
    best: Option<&Evaluation>,
    baselines: &[Baseline],
    sense: Sense,
    score: &str,
) -> String {
    let better = |a: f64, b: f64| match sense {
        Sense::Maximise => a > b * (1.0 + 1e-9) + 1e-12,
        Sense::Minimise => a < b * (1.0 - 1e-9) - 1e-12,
    };
    let top = strongest(baselines, sense).and_then(|b| b.evaluation.objective.map(|v| (b, v)));
    match (best.and_then(|e| e.objective), top) {
        (None, Some((b, v))) => format!(
            "WARNING: the search found no feasible design, but the baseline \"{}\" is feasible with {score} = {v:.6}.",
            b.label
        ),
        (None, None) => "WARNING: neither the search nor any baseline found a feasible design.".into(),
        (Some(opt), Some((b, v))) if better(v, opt) => {
            let why = match &b.outside {
                Some(o) => format!("the box excluded it ({o})"),
                None => "it lies inside the box, so the optimiser failed to find it; raise study.budget or change optimiser.method".into(),
            };
            format!(
                "WARNING: the baseline \"{}\" ({score} = {v:.6}) beats the optimum ({opt:.6}): {why}.",
                b.label
            )
        }
        (Some(opt), _) => {
            let all: Vec<&str> = baselines.iter().map(|b| b.label.as_str()).collect();
            let failed: Vec<&str> = infeasible(baselines).map(|b| b.label.as_str()).collect();
            let mut v = format!(
                "The optimum ({score} = {opt:.6}) beats all {} baselines ({})",
                baselines.len(),
                all.join(", ")
            );
            match failed.len() {
                0 => {}
                1 => v += &format!("; one is infeasible ({})", failed[0]),
                k => v += &format!("; {k} are infeasible ({})", failed.join(", ")),
            }
            v + "."
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn baseline(label: &str, objective: f64) -> Baseline {
        Baseline {
            kind: BaselineKind::Alone,
            label: label.into(),
            sets: Vec::new(),
            in_box: true,
            outside: None,
            evaluation: Evaluation::stub(Some(objective), None),
            extra: Vec::new(),
            point: Point::numbers(&[]),
        }
    }

    #[test]
    fn the_verdict_names_the_baseline_the_fresh_ensemble_scores() {
        // two baselines 1e-10 apart (relative): the second is the strongest
        let close = [
            baseline("a alone", 0.5),
            baseline("b alone", 0.5 * (1.0 + 1e-10)),
        ];
        assert_eq!(strongest(&close, Sense::Maximise).unwrap().label, "b alone");
        let optimum = Evaluation::stub(Some(0.4), None);
        let v = verdict(Some(&optimum), &close, Sense::Maximise, "decay_rate_energy");
        assert!(v.starts_with("WARNING") && v.contains("\"b alone\""), "{v}");
        // an infeasible baseline is beaten, and named as infeasible
        let mut failed = baseline("c alone", 0.9);
        failed.evaluation.objective = None;
        let v = verdict(
            Some(&optimum),
            &[baseline("a alone", 0.3), failed],
            Sense::Maximise,
            "decay_rate_energy",
        );
        assert_eq!(
            v,
            "The optimum (decay_rate_energy = 0.400000) beats all 2 baselines (a alone, c alone); one is infeasible (c alone)."
        );
        // of equals, the first
        let equal = [baseline("a alone", 0.5), baseline("b alone", 0.5)];
        assert_eq!(strongest(&equal, Sense::Maximise).unwrap().label, "a alone");
        assert_eq!(strongest(&equal, Sense::Minimise).unwrap().label, "a alone");
    }
}
