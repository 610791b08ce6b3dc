//! The best design on a fresh ensemble. A robust objective is the mean (or
//! a quantile) over a few perturbed members drawn once, and the best of
//! hundreds of designs scored on the same few members is flattered by them
//! (the winner's curse). So the best design and the strongest baseline are
//! scored again on an ensemble [`MULTIPLE`] times larger, drawn from another
//! seed. That says what the answer is worth on draws it was not chosen on,
//! and whether its lead over the simple alternatives is larger than the
//! ensemble's noise.

use crate::study::baselines::Baseline;
use crate::study::evaluate::{Evaluation, Evaluator};
use crate::study::score::unit;
use crate::study::spec::{Robust, Sense, StudySpec};

/// The fresh ensemble has this many times the search's members.
pub const MULTIPLE: usize = 4;

/// Mixed into the study's seed for the fresh draws, so that no member
/// repeats one of the search's.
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
    fresh.objective.members = Some(MULTIPLE * spec.members());
    Some(fresh)
}

/// The best design and the strongest baseline, scored on the fresh ensemble.
#[derive(Debug, Clone)]
pub struct FreshEnsemble {
    /// Members of the fresh ensemble, and of the search's.
    pub members: usize,
    pub search_members: usize,
    pub best: Evaluation,
    /// The baseline with the best objective on the search's ensemble, by
    /// label, and its evaluation on the fresh one.
    pub baseline: Option<(String, Evaluation)>,
}

/// The feasible baseline with the best objective on the search's ensemble.
pub fn strongest(baselines: &[Baseline], sense: Sense) -> Option<&Baseline> {
    baselines
        .iter()
        .filter(|b| b.evaluation.objective.is_some())
        .reduce(|x, y| {
            let (a, b) = (x.evaluation.objective, y.evaluation.objective);
            let better = match sense {
                Sense::Maximise => b > a,
                Sense::Minimise => b < a,
            };
            if better {
                y
            } else {
                x
            }
        })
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
    let baseline = strongest(baselines, fev.spec.objective.sense).map(|b| {
        let e = fev.evaluate_with(
            crate::study::baselines::BASELINE_STREAM,
            0,
            &Evaluator::point_of(&b.evaluation),
            &b.extra,
        );
        (b.label.clone(), e)
    });
    FreshEnsemble {
        members: fev.spec.members(),
        search_members,
        best,
        baseline,
    }
}

/// Whether the answer holds on the fresh ensemble: the best design stays
/// feasible there and no worse than the strongest baseline there.
pub fn holds(fresh: &FreshEnsemble, sense: Sense) -> bool {
    let Some(b) = fresh.best.objective else {
        return false;
    };
    match fresh.baseline.as_ref().and_then(|(_, e)| e.objective) {
        Some(v) => match sense {
            Sense::Maximise => b >= v,
            Sense::Minimise => b <= v,
        },
        None => true,
    }
}

/// The fresh ensemble in words, for the verdict; a warning (the verdict
/// then starts with it) where the answer does not hold there.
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
        return format!(
            "WARNING: {on}, the best design is infeasible: {}. Its answer rests on the search's few draws; raise objective.members and rerun.",
            fresh
                .best
                .reason
                .clone()
                .unwrap_or_else(|| format!("its evaluation ended {}", fresh.best.status.as_str()))
        );
    };
    let mine = format!("the best design scores {score} = {b:.6} {unit} ({search} on the search's)");
    match &fresh.baseline {
        Some((label, e)) => match e.objective {
            Some(v) if !holds(fresh, sense) => format!(
                "WARNING: {on}, the baseline \"{label}\" ({v:.6} {unit}) beats the optimum: {mine}. The optimum's lead lies within the ensemble's noise; raise objective.members and rerun."
            ),
            Some(v) => format!("{on}, {mine}, the strongest baseline (\"{label}\") {v:.6}."),
            None => format!(
                "{on}, {mine}; the strongest baseline (\"{label}\") is infeasible there."
            ),
        },
        None => format!("{on}, {mine}."),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::evaluate::EvalStatus;

    fn evaluation(objective: Option<f64>, reason: Option<&str>) -> Evaluation {
        Evaluation {
            key: String::new(),
            values: vec![],
            levels: vec![],
            status: EvalStatus::Ok,
            reason: reason.map(str::to_string),
            feasible: objective.is_some(),
            objective,
            nominal: objective,
            robust: objective,
            objectives: vec![],
            scores: Default::default(),
            limit_time: None,
            cost: 0.0,
            simulations: 21,
            wall_time_s: 0.0,
        }
    }

    fn fresh(best: Option<f64>, baseline: Option<f64>) -> FreshEnsemble {
        FreshEnsemble {
            members: 20,
            search_members: 5,
            best: evaluation(best, best.is_none().then_some("a member hit the limit")),
            baseline: Some(("mechanism.l2 alone".into(), evaluation(baseline, None))),
        }
    }

    #[test]
    fn a_baseline_that_wins_on_the_fresh_ensemble_is_a_warning() {
        let found = evaluation(Some(1.30), None);
        let s = "decay_rate_energy";
        let held = fresh(Some(1.24), Some(1.10));
        assert!(holds(&held, Sense::Maximise));
        let w = words(&found, &held, s, Sense::Maximise);
        assert!(!w.contains("WARNING"), "{w}");
        assert!(
            w.contains("(20 members drawn from another seed, against the search's 5)")
                && w.contains("1.240000 1/s (1.300000 on the search's)")
                && w.contains("(\"mechanism.l2 alone\") 1.100000"),
            "{w}"
        );
        let lost = fresh(Some(1.24), Some(1.25));
        assert!(!holds(&lost, Sense::Maximise));
        assert!(holds(&lost, Sense::Minimise));
        let w = words(&found, &lost, s, Sense::Maximise);
        assert!(
            w.starts_with("WARNING") && w.contains("beats the optimum"),
            "{w}"
        );
        let infeasible = fresh(None, Some(1.10));
        assert!(!holds(&infeasible, Sense::Maximise));
        let w = words(&found, &infeasible, s, Sense::Maximise);
        assert!(
            w.starts_with("WARNING") && w.contains("a member hit the limit"),
            "{w}"
        );
        let alone = fresh(Some(1.24), None);
        assert!(holds(&alone, Sense::Maximise));
        assert!(words(&found, &alone, s, Sense::Maximise).contains("infeasible there"));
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
