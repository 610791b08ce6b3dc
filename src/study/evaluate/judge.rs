//! Judging a design from its runs: feasibility, the objective (nominal or
//! robust over the ensemble) and the cost, by the rule the module states.

use super::{EvalStatus, Evaluation, Evaluator};
use crate::sim::{Status, Summary};
use crate::study::space::Point;
use crate::study::spec::{Over, Robust, Sense};
use std::collections::BTreeMap;

/// Value of a named score of a run summary.
pub fn score_of(s: &Summary, name: &str) -> Option<f64> {
    crate::study::score::value(s, name)
}

impl Evaluator<'_> {
    /// Feasibility, objective and cost of a design from its runs.
    pub(super) fn judge(
        &self,
        key: String,
        p: &Point,
        runs: &[Result<Summary, String>],
        wall: f64,
    ) -> Evaluation {
        let spec = self.spec;
        let obj = &spec.objective.score;
        let mut violation = 0.0;
        let mut reasons: Vec<String> = Vec::new();
        let (mut status, scores, limit_time, nominal) = match &runs[0] {
            Ok(s) => {
                let scores: BTreeMap<String, Option<f64>> = crate::study::spec::SCORES
                    .iter()
                    .map(|(n, _)| (n.to_string(), score_of(s, n)))
                    .collect();
                match s.status {
                    Status::Ok => {}
                    Status::Limit => {
                        let t = s.limit_time.unwrap_or(0.0);
                        violation += 1.0 + (1.0 - t / s.end_time.max(t).max(1e-300));
                        reasons.push(
                            s.reason
                                .clone()
                                .unwrap_or_else(|| "hit the hard limit".into()),
                        );
                    }
                    Status::Diverged => {
                        violation += 2.0;
                        reasons.push(s.reason.clone().unwrap_or_else(|| "diverged".into()));
                    }
                    Status::Timeout => {
                        // unknown, not bad: the optimiser is told what a
                        // divergence costs, and the record is not kept
                        violation += 2.0;
                        reasons.push(s.reason.clone().unwrap_or_else(|| "timed out".into()));
                    }
                }
                (
                    EvalStatus::from(s.status),
                    scores,
                    s.limit_time,
                    score_of(s, obj),
                )
            }
            Err(e) => {
                violation += 3.0;
                reasons.push(e.clone());
                (EvalStatus::Invalid, BTreeMap::new(), None, None)
            }
        };
        let multi = spec.objective.scores.as_deref().unwrap_or(&[]);
        if status.is_ok() {
            if nominal.is_none() && multi.is_empty() {
                violation += 1.0;
                reasons.push(format!("{obj} could not be fitted"));
            }
            for c in &spec.constraints {
                if let Some((v, why)) = c.breach(scores.get(&c.score).copied().flatten()) {
                    violation += v;
                    reasons.push(why);
                }
            }
        }
        // the first constraint checked on the whole ensemble that a member breaks
        let broken = |s: &Summary| {
            spec.constraints
                .iter()
                .filter(|c| c.over == Over::Ensemble)
                .find_map(|c| c.breach(score_of(s, &c.score)))
                .map(|(_, why)| format!("breaks its constraint: {why}"))
        };
        // the robust objective over the members
        let robust = if spec.robust() == Robust::None {
            None
        } else {
            let mut vals = Vec::with_capacity(runs.len() - 1);
            let mut failed = 0;
            // how the first failed member failed, in words
            let mut first: Option<String> = None;
            for (m, r) in runs[1..].iter().enumerate() {
                let why = match r {
                    Ok(s) if s.status == Status::Timeout => {
                        status = EvalStatus::Timeout;
                        Some("timed out".to_string())
                    }
                    Ok(s) if s.status == Status::Ok => match (score_of(s, obj), broken(s)) {
                        (_, Some(why)) => Some(why),
                        (Some(v), None) => {
                            // the worst corner guards feasibility alone
                            if m < self.members.len() {
                                vals.push(v);
                            }
                            None
                        }
                        (None, None) => Some(format!("{obj} could not be fitted")),
                    },
                    Ok(s) => Some(match (s.limit_time, &s.reason) {
                        (Some(t), _) => format!("hit the hard limit at t = {t:.3} s"),
                        (None, Some(why)) => format!("ended {}: {why}", s.status.name()),
                        (None, None) => format!("ended {}", s.status.name()),
                    }),
                    Err(e) => Some(format!("cannot start: {e}")),
                };
                if let Some(why) = why {
                    failed += 1;
                    if first.is_none() {
                        first = Some(match self.members.get(m) {
                            Some(mm) => format!(
                                "member {} (amplitude factor {}) {why}",
                                m + 1,
                                mm.amplitude
                            ),
                            None => format!(
                                "the worst corner (amplitude factor {}, each jittered variable at the end of its jitter nearer the hard limit) {why}",
                                self.corner_amplitude()
                            ),
                        });
                    }
                }
            }
            if failed > 0 {
                violation += failed as f64 / (runs.len() - 1) as f64;
                reasons.push(format!(
                    "{failed} of {} ensemble members failed (the first: {})",
                    runs.len() - 1,
                    first.unwrap_or_default()
                ));
                None
            } else {
                Some(summarise(
                    &mut vals,
                    spec.robust(),
                    spec.objective.quantile,
                    spec.objective.sense,
                ))
            }
        };
        // a front's scores, each summarised over the ensemble like the objective
        let senses = spec.objective.senses.as_deref().unwrap_or(&[]);
        let objectives: Vec<Option<f64>> = multi
            .iter()
            .zip(senses)
            .map(|(name, sense)| {
                if spec.robust() == Robust::None {
                    return scores.get(name).copied().flatten();
                }
                let drawn = &runs[1..=self.members.len()];
                let mut vals: Vec<f64> = drawn
                    .iter()
                    .filter_map(|r| match r {
                        Ok(s) if s.status == Status::Ok => score_of(s, name),
                        _ => None,
                    })
                    .collect();
                (vals.len() == drawn.len() && !vals.is_empty())
                    .then(|| summarise(&mut vals, spec.robust(), spec.objective.quantile, *sense))
            })
            .collect();
        if status.is_ok() {
            for (name, v) in multi.iter().zip(&objectives) {
                if v.is_none() {
                    violation += 1.0;
                    reasons.push(format!("{name} is undefined"));
                }
            }
        }
        let feasible = violation == 0.0;
        let objective = if feasible {
            if spec.robust() == Robust::None {
                nominal
            } else {
                robust
            }
        } else {
            None
        };
        let cost = match objective {
            Some(v) => spec.objective.sense.flip(v),
            None => spec.evaluation.penalty + violation,
        };
        Evaluation {
            key,
            values: p.values.clone(),
            levels: p.levels_for_record(),
            status,
            reason: (!reasons.is_empty()).then(|| reasons.join("; ")),
            feasible,
            objective,
            nominal,
            robust,
            objectives,
            scores,
            limit_time,
            cost,
            simulations: runs.len(),
            wall_time_s: wall,
        }
    }
}

/// The mean, or the low quantile (the bad side for the sense), of the values.
pub fn summarise(vals: &mut [f64], robust: Robust, q: f64, sense: Sense) -> f64 {
    match robust {
        Robust::Mean | Robust::None => vals.iter().sum::<f64>() / vals.len() as f64,
        Robust::Quantile => {
            vals.sort_by(|a, b| a.total_cmp(b));
            // the pessimistic quantile: low for a maximised score, high for a minimised one
            let p = match sense {
                Sense::Maximise => q,
                Sense::Minimise => 1.0 - q,
            };
            let pos = p * (vals.len() - 1) as f64;
            let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
            vals[lo] + (pos - lo as f64) * (vals[hi] - vals[lo])
        }
    }
}
