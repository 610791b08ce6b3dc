//! A study's committed answer held against an independent search of its
//! design space (`vamp::study::independent`: Nelder-Mead from random starts
//! per combination, sharing no code with the study's optimisers), with the
//! study's budget and its own evaluator, at full size.
//!
//! `cargo run --release --example independent_search -- STUDY [STARTS] [BUDGET]`
//!
//! STARTS (default 16) random starts per combination share BUDGET
//! evaluations (default: the study's `study.budget`). The
//! committed answer is read from `results/NAME/best.json` (NAME: the
//! study's `study.name`); the line says whether the independent search
//! beats it, and by how much. Where the objective is an ensemble's, a last
//! line scores the independent search's design on the study's fresh
//! ensemble beside the committed answer's fresh score.

#[macro_use]
mod common;

use std::path::Path;
use std::time::Instant;
use vamp::study::evaluate::Evaluator;
use vamp::study::independent;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    common::finish(run())
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let study = args
        .next()
        .ok_or("usage: independent_search STUDY [STARTS] [BUDGET]")?;
    let mut whole = |what: &str| -> Result<Option<usize>, String> {
        args.next()
            .map(|s| {
                s.parse()
                    .map_err(|_| format!("{what} `{s}` is not a whole number"))
            })
            .transpose()
    };
    let starts = whole("STARTS")?.unwrap_or(16);
    let budget = whole("BUDGET")?;
    let (spec, base) = vamp::study::spec::load(Path::new(&study))?;
    let budget = budget.unwrap_or(spec.study.budget);
    let name = &spec.study.name;
    let committed = Path::new("results").join(name).join("best.json");
    let best = std::fs::read_to_string(&committed)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok());
    let answer = best.as_ref().and_then(|b| b["best"]["objective"].as_f64());
    let answer_fresh = best
        .as_ref()
        .and_then(|b| b["fresh_ensemble"]["best"]["objective"].as_f64());
    let ev = Evaluator::new(&spec, base, None);
    let started = Instant::now();
    let found = independent::search(&ev, starts, budget, 0x5eed);
    let theirs = spec.objective.sense.flip(found.cost);
    say!(
        "{name}: the independent search ({starts} starts per combination, {} evaluations, {:.0} s) finds {} = {theirs:.6} at {}",
        found.evaluations,
        started.elapsed().as_secs_f64(),
        spec.objective.score,
        found.words
    );
    match answer {
        Some(a) => {
            let beaten = spec.objective.sense.better(theirs, a);
            say!(
                "{name}: committed answer {a:.6} ({}): {}",
                committed.display(),
                if beaten {
                    format!("BEATEN by {:.3} %", 100.0 * (theirs - a).abs() / a.abs())
                } else {
                    format!("holds, {:.3} % ahead", 100.0 * (a - theirs).abs() / a.abs())
                }
            );
        }
        None => say!("{name}: no committed answer at {}", committed.display()),
    }
    // a robust objective's winner is flattered by the few members it was
    // chosen on: both answers on the study's fresh, larger ensemble
    if let Some(fresh) = vamp::study::fresh_ensemble::spec(&spec) {
        let fev = Evaluator::new(&fresh, ev.base.clone(), None);
        let e = fev.evaluate_point(independent::STREAM, 0, &found.point);
        let words = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{v:.6}"));
        say!(
            "{name}: on the fresh ensemble of {} members, the independent search's design {}, the committed answer {}",
            fresh.members(),
            words(e.objective.filter(|_| e.feasible)),
            words(answer_fresh)
        );
    }
    Ok(())
}
