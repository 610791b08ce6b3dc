//! What one finished variant gave (its run, its first mode, its
//! re-optimisation) and the rankings by simulation and by the modal
//! prediction.

use crate::sim::modal::DampedMode;
use crate::sim::Summary;
use crate::study::evaluate::EvalStatus;
use serde::Serialize;

/// What the re-optimisation of one variant found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Reoptimised {
    /// The best feasible values (the variant's own where none was feasible),
    /// in `[[reoptimise.variable]]` order.
    pub values: Vec<(String, f64)>,
    /// Whether a feasible design was found.
    pub feasible: bool,
    /// The optimised objective at the best design (robust or nominal).
    pub objective: Option<f64>,
    /// The objective at the variant's own values, when they are inside the bounds.
    pub start_objective: Option<f64>,
    pub evaluations: usize,
    pub infeasible: usize,
    /// Of the infeasible, those stopped by the wall-clock limit (status
    /// "timeout": not journaled, run again by a resume).
    pub timeouts: usize,
    /// Answered from the journal (or an identical earlier request).
    pub reused: usize,
    /// Why each optimiser stream stopped.
    pub stopped: Vec<String>,
}

/// Everything the table needs from one finished variant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    pub name: String,
    pub about: String,
    /// ok, limit, diverged, timeout, or invalid (the run could not start).
    pub status: EvalStatus,
    /// Why the run did not reach its end time (or could not start).
    pub reason: Option<String>,
    /// The run's summary (none when it could not start).
    pub summary: Option<Summary>,
    /// First oscillatory mode of the damped modal analysis about the rest state.
    pub first_mode: Option<DampedMode>,
    /// Why the modal analysis failed, if it did.
    pub modal_error: Option<String>,
    /// |d phi / d w_a| of the generator's joint at rest, rad/m.
    pub generator_ratio: Option<f64>,
    pub reoptimised: Option<Reoptimised>,
}

impl Outcome {
    /// The primary score, when the run ended `ok` and it could be fitted.
    pub fn decay_rate(&self) -> Option<f64> {
        if !self.status.is_ok() {
            return None;
        }
        self.summary.as_ref().and_then(|s| s.decay_rate_energy)
    }

    /// The first mode's decay rate `zeta * omega` = `-Re(lambda)`, 1/s.
    pub fn modal_decay_rate(&self) -> Option<f64> {
        self.first_mode.map(|m| modal_decay_rate(&m))
    }
}

/// `zeta * omega` of a damped mode: `-Re(lambda)`, 1/s. The beam energy of a
/// run dominated by this mode falls as `exp(-2 zeta omega t)`, so this is
/// what `decay_rate_energy` measures in the linear limit.
pub fn modal_decay_rate(m: &DampedMode) -> f64 {
    m.damping_ratio * 2.0 * std::f64::consts::PI * m.freq_hz
}

/// Indices of the outcomes, best first: the variants that ran `ok` by
/// `decay_rate_energy` (highest first; ties keep file order), then the rest
/// in file order.
pub fn ranking(outcomes: &[Outcome]) -> Vec<usize> {
    let mut ranked: Vec<usize> = (0..outcomes.len())
        .filter(|&i| outcomes[i].decay_rate().is_some())
        .collect();
    ranked.sort_by(|&a, &b| {
        let (x, y) = (outcomes[a].decay_rate(), outcomes[b].decay_rate());
        y.unwrap_or(f64::NEG_INFINITY)
            .total_cmp(&x.unwrap_or(f64::NEG_INFINITY))
            .then(a.cmp(&b))
    });
    ranked.extend((0..outcomes.len()).filter(|&i| outcomes[i].decay_rate().is_none()));
    ranked
}

/// Indices of the outcomes by the modal prediction `zeta * omega` (highest
/// first), among those that have both a ranked run and a first mode.
pub fn modal_ranking(outcomes: &[Outcome]) -> Vec<usize> {
    let mut v: Vec<usize> = (0..outcomes.len())
        .filter(|&i| outcomes[i].decay_rate().is_some() && outcomes[i].first_mode.is_some())
        .collect();
    v.sort_by(|&a, &b| {
        let (x, y) = (
            outcomes[a].modal_decay_rate(),
            outcomes[b].modal_decay_rate(),
        );
        y.unwrap_or(0.0)
            .total_cmp(&x.unwrap_or(0.0))
            .then(a.cmp(&b))
    });
    v
}

/// Pairs (better, worse) by the simulation that the modal prediction orders
/// the other way round, among the variants both rank.
pub fn modal_disagreements(outcomes: &[Outcome]) -> Vec<(usize, usize)> {
    let ranked: Vec<usize> = ranking(outcomes)
        .into_iter()
        .filter(|&i| outcomes[i].decay_rate().is_some() && outcomes[i].first_mode.is_some())
        .collect();
    let mut out = Vec::new();
    for (p, &a) in ranked.iter().enumerate() {
        for &b in &ranked[p + 1..] {
            let (ma, mb) = (
                outcomes[a].modal_decay_rate(),
                outcomes[b].modal_decay_rate(),
            );
            if let (Some(ma), Some(mb)) = (ma, mb) {
                if mb > ma {
                    out.push((a, b));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Model;
    use crate::sim::simulate;

    /// A variant that ended `status` with decay rate `rate` and, with
    /// `mode`, a first mode whose `zeta omega` is `mode`.
    fn outcome(status: EvalStatus, rate: Option<f64>, mode: Option<f64>) -> Outcome {
        // a real run's summary (so that it has every field), its rates replaced
        static RUN: std::sync::OnceLock<Summary> = std::sync::OnceLock::new();
        let mut summary = RUN
            .get_or_init(|| simulate(&Model::default()).unwrap().summary)
            .clone();
        summary.decay_rate_energy = rate;
        summary.decay_rate_envelope = rate;
        // zeta * 2 pi f = mode with f = 1 Hz
        let first_mode = mode.map(|r| DampedMode {
            freq_hz: 1.0,
            damped_freq_hz: 1.0,
            damping_ratio: r / (2.0 * std::f64::consts::PI),
        });
        Outcome {
            name: String::new(),
            about: String::new(),
            status,
            reason: None,
            summary: Some(summary),
            first_mode,
            modal_error: None,
            generator_ratio: None,
            reoptimised: None,
        }
    }

    #[test]
    fn variants_rank_by_decay_rate_ties_in_file_order_then_the_unranked_in_file_order() {
        let ok = EvalStatus::Ok;
        let outcomes = [
            outcome(ok, Some(0.5), None),
            // a run that hit the limit is not ranked, whatever its rate
            outcome(EvalStatus::Limit, Some(2.0), None),
            outcome(ok, Some(1.0), None),
            outcome(ok, None, None),
            outcome(ok, Some(0.5), None),
            outcome(ok, Some(1.0), None),
            outcome(EvalStatus::Invalid, None, None),
        ];
        assert_eq!(ranking(&outcomes), [2, 5, 0, 4, 1, 3, 6]);
        assert!(ranking(&[]).is_empty());
    }

    #[test]
    fn the_modal_ranking_and_its_disagreements_with_the_simulated_one() {
        let ok = EvalStatus::Ok;
        let outcomes = [
            outcome(ok, Some(1.0), Some(0.4)),
            outcome(ok, Some(3.0), Some(0.3)),
            // no first mode: not in the modal ranking
            outcome(ok, Some(2.0), None),
            outcome(ok, Some(0.5), Some(0.5)),
            // not ranked by the simulation: not in the modal ranking either
            outcome(EvalStatus::Diverged, None, Some(9.0)),
        ];
        assert!((outcomes[0].modal_decay_rate().unwrap() - 0.4).abs() < 1e-12);
        assert_eq!(modal_ranking(&outcomes), [3, 0, 1]);
        // by simulation 1 > 0 > 3; the modal prediction puts 3 above both
        // and 0 above 1
        assert_eq!(modal_disagreements(&outcomes), [(1, 0), (1, 3), (0, 3)]);
    }
}
