//! The best design on a fresh ensemble. A robust objective is the mean (or
//! a quantile) over a few perturbed members drawn once, and the best of
//! hundreds of designs scored on the same few members is flattered by them
//! (the winner's curse). So the best design and the strongest baseline are
//! scored again on an ensemble [`MULTIPLE`] times larger, drawn from another
//! seed. That says what the answer is worth on draws it was not chosen on,
//! and whether its lead over the simple alternatives survives them.

use crate::study::baselines::Baseline;
use crate::study::evaluate::{EvalStatus, Evaluation, Evaluator};
use crate::study::score::unit;
use crate::study::spec::{Robust, Sense, StudySpec};

/// The fresh ensemble has this many times the search's members.
pub const MULTIPLE: usize = 4;

/// Mixed into the study's seed, so that the fresh draws are not the
/// search's.
const SEED_SALT: u64 = 0x6a09_e667_f3bc_c908;

/// The study with the fresh ensemble in place of the search's: the same
/// amplitude factors and jitter, [`MULTIPLE`] times the members, another
/// seed. `None` where the objective has no ensemble.
pub fn spec(spec: &StudySpec) -> Option<StudySpec> {
    if spec.robust() == Robust::None {
        return None;
    }
    let mut fresh = spec.clone();
    fresh.study.seed ^= SEED_SALT;
    fresh.objective.members = Some(spec.members().saturating_mul(MULTIPLE));
    Some(fresh)
}

/// The best design and the strongest baseline, scored on the fresh ensemble.
#[derive(Debug, Clone)]
pub struct FreshEnsemble {
    /// Members of the fresh ensemble, and of the search's.
    pub members: usize,
    pub search_members: usize,
    pub best: Evaluation,
    /// The baseline with the best objective on the search's ensemble.
    pub baseline: Option<FreshBaseline>,
}

/// The strongest baseline on both ensembles.
#[derive(Debug, Clone)]
pub struct FreshBaseline {
    pub label: String,
    /// Its objective on the search's ensemble.
    pub search: Option<f64>,
    pub fresh: Evaluation,
}

/// Score the best design (`found`, evaluated by the search) and the
/// strongest baseline on the fresh ensemble of `fev`, an evaluator of
/// [`spec`]'s study.
pub fn evaluate(
    fev: &Evaluator<'_>,
    found: (usize, usize, &Evaluation),
    baselines: &[Baseline],
    search_members: usize,
) -> FreshEnsemble {
    let (stream, seq, eval) = found;
    let best = fev.evaluate_point(stream, seq, &Evaluator::point_of(eval));
    let baseline =
        super::baselines::strongest(baselines, fev.spec.objective.sense).map(|b| FreshBaseline {
            label: b.label.clone(),
            search: b.evaluation.objective,
            fresh: fev.evaluate_with(
                crate::study::baselines::BASELINE_STREAM,
                0,
                &Evaluator::point_of(&b.evaluation),
                &b.extra,
            ),
        });
    FreshEnsemble {
        members: fev.spec.members(),
        search_members,
        best,
        baseline,
    }
}

/// Whether the answer holds on the fresh ensemble: the best design is
/// scored there and no baseline scored there beats it.
pub fn holds(fresh: &FreshEnsemble, sense: Sense) -> bool {
    let Some(b) = fresh.best.objective else {
        return false;
    };
    match fresh.baseline.as_ref().and_then(|x| x.fresh.objective) {
        Some(v) => !sense.better(v, b),
        None => true,
    }
}

/// Whether the optimum beat the strongest baseline on the search's draws.
fn led(found: &Evaluation, fresh: &FreshEnsemble, sense: Sense) -> bool {
    let search = fresh.baseline.as_ref().and_then(|x| x.search);
    match (found.objective, search) {
        (Some(o), Some(s)) => sense.better(o, s),
        (Some(_), None) => true,
        _ => false,
    }
}

/// Whether the fresh ensemble overturns the search's answer, so that its
/// words lead the verdict: the best design has no score there, or a lead
/// it had over the strongest baseline is lost there. (A baseline that beat
/// the optimum on the search's draws already leads the verdict.)
pub fn warns(found: &Evaluation, fresh: &FreshEnsemble, sense: Sense) -> bool {
    fresh.best.objective.is_none() || (!holds(fresh, sense) && led(found, fresh, sense))
}

/// Why an evaluation has no objective on the fresh ensemble, in words.
fn why_not(e: &Evaluation) -> String {
    if e.status == EvalStatus::Timeout {
        return "a member hit the study's evaluation.wall_limit_s (raise it and rerun with --resume)".into();
    }
    e.why_not()
}

/// The fresh ensemble in words, for the verdict: a warning where
/// [`warns`] says it overturns the search's answer.
pub fn words(found: &Evaluation, fresh: &FreshEnsemble, score: &str, sense: Sense) -> String {
    let unit = unit(score);
    let on = format!(
        "On a fresh ensemble ({} members drawn from another seed, against the search's {})",
        fresh.members, fresh.search_members
    );
    let search = found
        .objective
        .map_or("none".to_string(), |v| format!("{v:.6}"));
    let Some(b) = fresh.best.objective else {
        let timed_out = fresh.best.status == EvalStatus::Timeout;
        return format!(
            "WARNING: {on}, the best design {}: {}.{}",
            if timed_out {
                "could not be scored"
            } else {
                "is infeasible"
            },
            why_not(&fresh.best),
            if timed_out {
                ""
            } else {
                " Its answer rests on the search's few draws; rerun with objective.worst_corner = true where a member fails near the hard limit, or with more objective.members."
            }
        );
    };
    let mine = format!("the best design scores {score} = {b:.6} {unit} ({search} on the search's)");
    let Some(base) = &fresh.baseline else {
        return format!("{on}, {mine}.");
    };
    let label = &base.label;
    match base.fresh.objective {
        Some(v) if sense.better(v, b) => {
            if led(found, fresh, sense) {
                format!(
                    "WARNING: {on}, the baseline \"{label}\" ({v:.6} {unit}) beats the optimum: {mine}; its lead on the search's draws ({search} against {}) lies within the ensemble's noise; raise objective.members and rerun.",
                    base.search.map_or("none".into(), |s| format!("{s:.6}"))
                )
            } else {
                format!(
                    "{on}, {mine}; the baseline \"{label}\" beats it there too ({v:.6} {unit})."
                )
            }
        }
        Some(v) => format!("{on}, {mine}, the strongest baseline (\"{label}\") {v:.6} {unit}."),
        None => format!(
            "{on}, {mine}; the strongest baseline (\"{label}\") has no score there: {}.",
            why_not(&base.fresh)
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fresh(best: Option<f64>, baseline: Option<f64>) -> FreshEnsemble {
        FreshEnsemble {
            members: 20,
            search_members: 5,
            best: Evaluation::stub(best, best.is_none().then_some("a member hit the limit")),
            baseline: Some(FreshBaseline {
                label: "mechanism.l2 alone".into(),
                search: Some(1.20),
                fresh: Evaluation::stub(baseline, None),
            }),
        }
    }

    #[test]
    fn a_baseline_that_wins_on_the_fresh_ensemble_is_a_warning() {
        let found = Evaluation::stub(Some(1.30), None);
        let s = "decay_rate_energy";
        let held = fresh(Some(1.24), Some(1.10));
        assert!(holds(&held, Sense::Maximise));
        let w = words(&found, &held, s, Sense::Maximise);
        assert!(!w.contains("WARNING"), "{w}");
        assert!(
            w.contains("(20 members drawn from another seed, against the search's 5)")
                && w.contains("1.240000 1/s (1.300000 on the search's)")
                && w.contains("(\"mechanism.l2 alone\") 1.100000 1/s."),
            "{w}"
        );
        assert!(!warns(&found, &held, Sense::Maximise));
        let lost = fresh(Some(1.24), Some(1.25));
        assert!(!holds(&lost, Sense::Maximise));
        assert!(holds(&lost, Sense::Minimise));
        assert!(warns(&found, &lost, Sense::Maximise));
        let w = words(&found, &lost, s, Sense::Maximise);
        assert!(
            w.starts_with("WARNING")
                && w.contains("(1.250000 1/s) beats the optimum")
                && w.contains("its lead on the search's draws (1.300000 against 1.200000)"),
            "{w}"
        );
        // a baseline that won on the search's draws too had no lead to lose
        let behind = Evaluation::stub(Some(1.15), None);
        assert!(!warns(&behind, &lost, Sense::Maximise));
        let w = words(&behind, &lost, s, Sense::Maximise);
        assert!(
            !w.contains("WARNING") && w.contains("beats it there too (1.250000 1/s)"),
            "{w}"
        );
        let infeasible = fresh(None, Some(1.10));
        assert!(!holds(&infeasible, Sense::Maximise));
        assert!(warns(&found, &infeasible, Sense::Maximise));
        let w = words(&found, &infeasible, s, Sense::Maximise);
        assert!(
            w.starts_with("WARNING") && w.contains("is infeasible: a member hit the limit"),
            "{w}"
        );
        // a timeout says nothing about the design
        let mut timed_out = fresh(None, Some(1.10));
        timed_out.best.status = EvalStatus::Timeout;
        let w = words(&found, &timed_out, s, Sense::Maximise);
        assert!(
            w.starts_with("WARNING")
                && w.contains("could not be scored")
                && w.contains("wall_limit_s")
                && !w.contains("infeasible"),
            "{w}"
        );
        let alone = fresh(Some(1.24), None);
        assert!(holds(&alone, Sense::Maximise));
        assert!(words(&found, &alone, s, Sense::Maximise).contains("has no score there"));
    }

    #[test]
    fn the_fresh_ensemble_is_larger_and_drawn_apart() {
        let text = r#"
[study]
name = "t"
seed = 7
[base]
case = "inertial-control"
[[variable]]
key = "controller.threshold"
min = 0.02
max = 1.0
[objective]
score = "decay_rate_energy"
amplitude_factors = [0.9, 1.0, 1.1]
"#;
        let spec = StudySpec::from_toml_str(text).unwrap();
        let f = super::spec(&spec).unwrap();
        assert_eq!(spec.members(), 3);
        assert_eq!(f.members(), 12);
        assert_ne!(f.study.seed, spec.study.seed);
        assert_eq!(
            f.objective.amplitude_factors,
            spec.objective.amplitude_factors
        );
        let base = spec.base_model(std::path::Path::new(".")).unwrap();
        let (a, b) = (
            Evaluator::new(&spec, base.clone(), None),
            Evaluator::new(&f, base, None),
        );
        for m in &b.members {
            assert!(a.members.iter().all(|n| n.jitter != m.jitter));
        }
        // a nominal objective has no ensemble to draw again
        let nominal = text
            .replace("controller.threshold", "mechanism.l2")
            .replace("min = 0.02\nmax = 1.0", "min = 0.2205\nmax = 0.232");
        assert!(super::spec(&StudySpec::from_toml_str(&nominal).unwrap()).is_none());
    }
}
