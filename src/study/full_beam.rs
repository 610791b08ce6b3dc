//! The full-beam check of a design found on a reduced beam: a study whose
//! designs run on `solver.reduction = "modal"` searches faster, and its
//! best design is evaluated once more on every mode of the beam (the
//! reference model), so that the answer it reports is known to hold there
//! too.

use crate::config::{Model, ReductionKind};
use crate::study::evaluate::{EvalStatus, Evaluation};
use crate::study::score::unit;

/// The override that puts a design on the full beam, applied after the
/// design's own settings (so that a study varying `solver.reduction` is
/// checked on the full beam too).
pub const FULL_BEAM: &str = "solver.reduction=\"none\"";

/// Whether a design's model runs on a reduced beam, so that its answer
/// needs the check.
pub fn is_reduced(model: &Model) -> bool {
    model.solver.reduction != ReductionKind::None
}

/// Whether the check found the design whole on the full beam: it finished
/// in time, and meets every constraint there.
pub fn holds(check: &Evaluation) -> bool {
    check.status != EvalStatus::Timeout && check.feasible && check.objective.is_some()
}

/// The check in words, for the verdict: the objective on both beams and
/// whether the design still meets its constraints on the full one. A
/// warning (the verdict then starts with it) where it does not, or where
/// the check could not finish.
pub fn words(found: &Evaluation, check: &Evaluation, score: &str) -> String {
    let unit = unit(score);
    let on = "Checked on the full beam (solver.reduction = \"none\")";
    if check.status == EvalStatus::Timeout {
        return format!(
            "WARNING: {on}, the best design could not be checked: a run hit the study's evaluation.wall_limit_s (the full beam runs 1.2 to 1.5 times longer than the reduced one); raise it and rerun with --resume."
        );
    }
    match (found.objective, check.objective) {
        (Some(r), Some(f)) if holds(check) => {
            let gap = if r != 0.0 {
                format!("{:+.1e} relative", (f - r) / r.abs())
            } else {
                format!("{:+.1e} {unit} apart", f - r)
            };
            format!(
                "{on}: {score} = {f:.6} {unit} against {r:.6} on the reduced beam ({gap}), and every constraint holds there too."
            )
        }
        _ => format!(
            "WARNING: {on}, the best design does not hold: {}. Rerun the study without solver.reduction, or with room on the binding constraint, before relying on it.",
            check.why_not()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_design_that_fails_on_the_full_beam_is_a_warning_with_its_reason() {
        let found = Evaluation::stub(Some(0.25), None);
        let failed = Evaluation::stub(None, Some("peak_current_a = 0.2521 A above its max 0.252"));
        let w = words(&found, &failed, "decay_rate_energy");
        assert!(w.starts_with("WARNING"), "{w}");
        assert!(
            w.contains("peak_current_a = 0.2521 A above its max 0.252"),
            "{w}"
        );
        let held = Evaluation::stub(Some(0.2501), None);
        let w = words(&found, &held, "decay_rate_energy");
        assert!(!w.contains("WARNING"), "{w}");
        assert!(
            w.contains("0.250100 1/s against 0.250000") && w.contains("+4.0e-4 relative"),
            "{w}"
        );
        let mut timed_out = Evaluation::stub(None, Some("timed out"));
        timed_out.status = EvalStatus::Timeout;
        let w = words(&found, &timed_out, "decay_rate_energy");
        assert!(
            w.starts_with("WARNING") && w.contains("could not be checked"),
            "{w}"
        );
        assert!(!w.contains("does not hold"), "{w}");
    }

    #[test]
    fn the_override_puts_a_reduced_model_on_the_full_beam() {
        let mut m = Model::default();
        assert!(!is_reduced(&m));
        m.solver.reduction = ReductionKind::Modal;
        assert!(is_reduced(&m));
        let full = m.with_overrides(&[FULL_BEAM]).unwrap();
        assert!(!is_reduced(&full));
        assert_eq!(full.to_toml_string(), Model::default().to_toml_string());
    }
}
