//! Shipped studies' answers held against an independent search of the same
//! design space ([`vamp::study::independent`]): an optimum that a simple
//! alternative beats is a defect.
//!
//! Each study is cut to CI size: 5 s simulated instead of 10, and
//! optimise-inertial's budget cut from 6400 to 1600 (the unrated studies'
//! budget); everything else as shipped (the ensemble, the constraints, the
//! optimiser). The independent search gets the study's budget: Nelder-Mead
//! from eight random starts per combination. These checks fail without the
//! fixes they hold: optimise-inertial's copy without `refine` answers
//! 0.891 1/s against the independent search's 0.927, and gear-vs-dyad's
//! copy without the swarm's polish answers 5.75 1/s (5.20 before the
//! refinement) against its 6.06.

mod common;

use common::{tmp, vamp};
use std::path::Path;
use toml::{Table, Value};
use vamp::study::evaluate::Evaluator;
use vamp::study::independent;

/// Random starts of the independent search per combination.
const STARTS: usize = 8;
/// Seed of the independent search's starts.
const SEED: u64 = 0x5eed;

/// The shipped study cut to CI size: 5 s simulated, and the budget cut to
/// `budget` where one is given.
fn ci_sized(text: &str, budget: Option<usize>) -> Table {
    let mut t: Table = toml::from_str(text).unwrap();
    if let Some(b) = budget {
        let study = t["study"].as_table_mut().unwrap();
        study.insert("budget".into(), Value::Integer(b as i64));
    }
    let base = t["base"].as_table_mut().unwrap();
    let set = base["set"].as_array_mut().unwrap();
    set.push(Value::String("simulation.duration=5".into()));
    t
}

/// Runs the CI-sized copy of `study`, then the independent search of its
/// space with the copy's budget: the study's answer must not fall short of
/// the independent search's by more than 0.1 %.
fn not_beaten(study: &str, budget: Option<usize>) {
    let name = Path::new(study).file_stem().unwrap().to_str().unwrap();
    let dir = tmp(name);
    let t = ci_sized(&std::fs::read_to_string(study).unwrap(), budget);
    let copy = dir.join(format!("{name}.toml"));
    std::fs::write(&copy, toml::to_string(&t).unwrap()).unwrap();
    let out = dir.join("out");
    let (code, _, err) = vamp(&[
        "optimise",
        copy.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("best.json")).unwrap()).unwrap();
    let answer = best["best"]["objective"].as_f64().unwrap();
    let (spec, base) = vamp::study::spec::load(&copy).unwrap();
    let ev = Evaluator::new(&spec, base, None);
    let found = independent::search(&ev, STARTS, spec.study.budget, SEED);
    assert!(
        found.evaluations <= spec.study.budget,
        "{}",
        found.evaluations
    );
    let sense = spec.objective.sense;
    let theirs = sense.flip(found.cost);
    eprintln!(
        "{name}: the study {answer}, the independent search {theirs} at {}",
        found.words
    );
    assert!(
        !sense.better(theirs, answer) || (theirs - answer).abs() <= 1e-3 * answer.abs(),
        "{name}: the study answers {answer}, an independent search of its space finds {theirs} at {}",
        found.words
    );
}

#[test]
fn the_inertial_study_is_not_beaten_by_an_independent_search() {
    not_beaten("studies/optimise-inertial.toml", Some(1600));
}

#[test]
fn the_unrated_inertia_free_study_is_not_beaten_by_an_independent_search() {
    not_beaten("studies/optimise-inertia-free-unrated.toml", None);
}

#[test]
fn the_gear_study_is_not_beaten_by_an_independent_search() {
    not_beaten("studies/gear-vs-dyad.toml", None);
}
