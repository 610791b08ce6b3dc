//! The full-beam check of a design found on a reduced beam: a study whose
//! base sets `solver.reduction = "modal"` searches faster, and its best
//! design is evaluated once more on every mode of the beam (the reference
//! model), so that the answer it reports is known to hold there too.

use crate::config::{Model, ReductionKind};
use crate::study::evaluate::Evaluation;
use crate::study::score::unit;

/// The study's base on the full beam, or `None` where it is already full.
pub fn reference_base(base: &Model) -> Option<Model> {
    if base.solver.reduction == ReductionKind::None {
        return None;
    }
    let mut full = base.clone();
    full.solver.reduction = ReductionKind::None;
    Some(full)
}

/// The check in words, for the verdict: the objective on both beams and
/// whether the design still meets its constraints on the full one.
pub fn words(found: &Evaluation, check: &Evaluation, score: &str) -> String {
    let unit = unit(score);
    let on = "Checked on the full beam (solver.reduction = \"none\")";
    match (found.objective, check.objective) {
        (Some(r), Some(f)) if check.feasible => {
            let gap = if r != 0.0 { (f - r) / r.abs() } else { f - r };
            format!(
                "{on}: {score} = {f:.6} {unit} against {r:.6} on the reduced beam ({gap:+.1e} relative), and every constraint holds there too."
            )
        }
        _ => format!(
            "WARNING: {on}, the best design does not hold: {}. Rerun the study without solver.reduction, or with room on the binding constraint, before relying on it.",
            check
                .reason
                .clone()
                .unwrap_or_else(|| format!("its evaluation ended {}", check.status.as_str()))
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::evaluate::EvalStatus;

    fn evaluation(objective: Option<f64>, feasible: bool, reason: Option<&str>) -> Evaluation {
        Evaluation {
            key: String::new(),
            values: vec![],
            levels: vec![],
            status: EvalStatus::Ok,
            reason: reason.map(str::to_string),
            feasible,
            objective,
            nominal: objective,
            robust: objective,
            objectives: vec![],
            scores: Default::default(),
            limit_time: None,
            cost: 0.0,
            simulations: 6,
            wall_time_s: 0.0,
        }
    }

    #[test]
    fn a_design_that_fails_on_the_full_beam_is_a_warning_with_its_reason() {
        let found = evaluation(Some(0.25), true, None);
        let failed = evaluation(
            None,
            false,
            Some("peak_current_a = 0.2521 A above its max 0.252"),
        );
        let w = words(&found, &failed, "decay_rate_energy");
        assert!(w.starts_with("WARNING"), "{w}");
        assert!(
            w.contains("peak_current_a = 0.2521 A above its max 0.252"),
            "{w}"
        );
        let held = evaluation(Some(0.2501), true, None);
        let w = words(&found, &held, "decay_rate_energy");
        assert!(!w.contains("WARNING"), "{w}");
        assert!(
            w.contains("0.250100 1/s against 0.250000") && w.contains("+4.0e-4"),
            "{w}"
        );
    }

    #[test]
    fn only_a_reduced_base_has_a_reference() {
        let mut m = Model::default();
        assert!(reference_base(&m).is_none());
        m.solver.reduction = ReductionKind::Modal;
        let full = reference_base(&m).unwrap();
        assert_eq!(full.solver.reduction, ReductionKind::None);
        assert_eq!(full.to_toml_string(), Model::default().to_toml_string());
    }
}
