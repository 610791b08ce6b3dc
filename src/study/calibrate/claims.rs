//! The paper's claims at one set of assumptions: each claim's shortfall
//! from holding, the control-gain checks, and the mismatch that sums them.

use super::spec::Matching;
use crate::study::paper::{self, CaseOutcome, Claim, ClaimId, Mechanism, ASYMMETRY_THRESHOLD};
use serde::{Deserialize, Serialize};

/// One claim at one set of assumptions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClaimCheck {
    pub id: String,
    pub holds: bool,
    /// How far it is from holding (0 when it holds; see the module docs).
    pub shortfall: f64,
    /// The numbers that decide it (cleared in the journalled outer points).
    #[serde(default)]
    pub evidence: String,
    #[serde(default)]
    pub reason: Option<String>,
}

fn relu(x: f64) -> f64 {
    x.max(0.0)
}

/// The shortfall of one claim from the six cases.
pub fn shortfall(id: &str, cases: &[CaseOutcome]) -> f64 {
    let a = ASYMMETRY_THRESHOLD;
    let off = |c: &CaseOutcome, beam: bool| {
        if beam {
            c.beam_asymmetry()
        } else {
            c.joint1_asymmetry()
        }
        .map(|x| x.offset.abs())
    };
    match ClaimId::parse(id) {
        Some(ClaimId::DecayOrder(mech)) => {
            let rate = |c| paper::find(cases, mech, c).and_then(|x| x.scores.decay_rate_energy);
            match (
                rate(paper::Circuit::Open),
                rate(paper::Circuit::Resistor),
                rate(paper::Circuit::Control),
            ) {
                (Some(o), Some(r), Some(c)) => {
                    let s = r.abs().max(1e-12);
                    relu((o - r) / s) + relu((r - c) / s)
                }
                _ => 1.0,
            }
        }
        Some(ClaimId::Joint1NonSymmetric) => cases
            .iter()
            .map(|c| off(c, false).map_or(1.0, |o| relu(a - o) / a))
            .sum(),
        Some(ClaimId::InertialBeamNonSymmetric) => cases
            .iter()
            .map(|c| match (c.mechanism, off(c, true)) {
                (_, None) => 1.0,
                (Mechanism::Inertial, Some(o)) => relu(a - o) / a,
                (Mechanism::InertiaFree, Some(o)) => relu(o - a) / a,
            })
            .sum(),
        Some(ClaimId::InertialLowersFrequency) | None => 1.0,
    }
}

/// Every claim of [`paper::assess`] with its shortfall, then, with a
/// positive `gain`, the significance check of each mechanism's control
/// (`control-gain-inertia-free`, `control-gain-inertial`): its decay rate at
/// least `1 + gain` times the resistor case's, the shortfall
/// `max(0, (1 + gain) r - c) / r`.
pub fn claim_checks(cases: &[CaseOutcome], gain: f64) -> Vec<ClaimCheck> {
    let mut out: Vec<ClaimCheck> = paper::assess(cases)
        .into_iter()
        .map(|c: Claim| ClaimCheck {
            id: c.id.to_string(),
            holds: c.holds,
            shortfall: if c.holds {
                0.0
            } else {
                shortfall(c.id, cases).max(1e-3)
            },
            evidence: c.evidence,
            reason: c.reason,
        })
        .collect();
    if gain > 0.0 {
        for mech in [Mechanism::InertiaFree, Mechanism::Inertial] {
            let rate = |c| paper::find(cases, mech, c).and_then(|x| x.scores.decay_rate_energy);
            let (r, c) = (
                rate(paper::Circuit::Resistor),
                rate(paper::Circuit::Control),
            );
            let (holds, short, evidence) = match (r, c) {
                (Some(r), Some(c)) => {
                    let s = relu(((1.0 + gain) * r - c) / r.abs().max(1e-12));
                    (
                        s == 0.0,
                        s,
                        format!(
                            "control {c:.4} 1/s against resistor {r:.4} 1/s: a gain of {:+.1} % \
                             (at least {:.0} % asked)",
                            100.0 * (c / r - 1.0),
                            100.0 * gain
                        ),
                    )
                }
                _ => (false, 1.0, "a decay rate is missing".to_string()),
            };
            out.push(ClaimCheck {
                id: control_gain_id(mech),
                holds,
                shortfall: if holds { 0.0 } else { short.max(1e-3) },
                evidence,
                reason: (!holds).then(|| {
                    format!(
                        "the {} control is not significantly better than the resistor",
                        mech.label()
                    )
                }),
            });
        }
    }
    out
}

/// The outer cost (see the module docs).
pub fn mismatch(distances: &[f64], claims: &[ClaimCheck], m: &Matching) -> f64 {
    distances.iter().sum::<f64>() / m.tolerance
        + m.claim_weight * claims.iter().map(|c| c.shortfall).sum::<f64>()
}

/// Whether a set reproduces the paper: every threshold within the tolerance
/// and every claim holding.
pub fn reproduces(distances: &[f64], claims: &[ClaimCheck], m: &Matching) -> bool {
    distances.iter().all(|d| *d <= m.tolerance) && claims.iter().all(|c| c.holds)
}

/// The id of a mechanism's control-gain check.
pub fn control_gain_id(mech: Mechanism) -> String {
    format!("{CONTROL_GAIN}{}", mech.label())
}

/// What the id of every control-gain check starts with.
pub const CONTROL_GAIN: &str = "control-gain-";

/// The ids of the checks of [`claim_checks`], in its order: the paper's
/// claims, then the control-gain checks.
pub fn claim_ids() -> Vec<String> {
    ClaimId::ALL
        .iter()
        .map(|c| c.as_str().to_string())
        .chain([Mechanism::InertiaFree, Mechanism::Inertial].map(control_gain_id))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(id: &str, holds: bool, shortfall: f64) -> ClaimCheck {
        ClaimCheck {
            id: id.into(),
            holds,
            shortfall,
            evidence: String::new(),
            reason: None,
        }
    }

    /// A case of `mechanism` and `circuit` with decay rate `rate` and no series.
    fn case(mechanism: Mechanism, circuit: paper::Circuit, rate: Option<f64>) -> CaseOutcome {
        CaseOutcome {
            name: String::new(),
            about: String::new(),
            mechanism,
            circuit,
            series: crate::sim::TimeSeries::default(),
            scores: paper::CaseScores {
                decay_rate_energy: rate,
                ..paper::CaseScores::default()
            },
            phi1_rest: Vec::new(),
            first_mode: None,
        }
    }

    /// The three inertia-free cases with decay rates open, resistor, control,
    /// beside inertial ones that decay in the wrong order.
    fn cases(open: f64, resistor: f64, control: f64) -> Vec<CaseOutcome> {
        use paper::Circuit::*;
        let (free, inertial) = (Mechanism::InertiaFree, Mechanism::Inertial);
        vec![
            case(free, Open, Some(open)),
            case(free, Resistor, Some(resistor)),
            case(free, Control, Some(control)),
            case(inertial, Open, Some(9.0)),
            case(inertial, Resistor, Some(1.0)),
            case(inertial, Control, Some(0.1)),
        ]
    }

    #[test]
    fn the_decay_order_falls_short_by_each_wrong_step_relative_to_the_resistor_rate() {
        let id = ClaimId::DecayOrder(Mechanism::InertiaFree).as_str();
        let close = |x: f64, y: f64| (x - y).abs() < 1e-12;
        assert_eq!(shortfall(id, &cases(0.1, 0.2, 0.3)), 0.0);
        assert!(close(shortfall(id, &cases(0.25, 0.2, 0.4)), 0.25));
        assert!(close(shortfall(id, &cases(0.3, 0.2, 0.1)), 1.0));
        // the inertial cases decay open > resistor > control: (9 - 1) + (1 - 0.1)
        let inertial = ClaimId::DecayOrder(Mechanism::Inertial).as_str();
        assert!(close(shortfall(inertial, &cases(0.1, 0.2, 0.3)), 8.9));
        // a case without a decay rate, or missing: the whole claim falls short
        let mut c = cases(0.1, 0.2, 0.3);
        c[2].scores.decay_rate_energy = None;
        assert_eq!(shortfall(id, &c), 1.0);
        assert_eq!(shortfall(id, &c[..2]), 1.0);
    }

    #[test]
    fn a_case_without_a_measurable_swing_falls_short_of_the_symmetry_claims_by_one() {
        let c = cases(0.1, 0.2, 0.3);
        for id in [
            ClaimId::Joint1NonSymmetric,
            ClaimId::InertialBeamNonSymmetric,
        ] {
            assert_eq!(shortfall(id.as_str(), &c), 6.0, "{id:?}");
        }
        // a claim without a shortfall measure, and an unknown id
        assert_eq!(
            shortfall(ClaimId::InertialLowersFrequency.as_str(), &c),
            1.0
        );
        assert_eq!(shortfall("no-such-claim", &c), 1.0);
    }

    #[test]
    fn the_outer_cost_weighs_distances_by_the_tolerance_and_shortfalls_by_the_claim_weight() {
        let m = Matching {
            tolerance: 0.01,
            claim_weight: 10.0,
            control_gain: 0.0,
        };
        let claims = [check("a", true, 0.0), check("b", false, 0.25)];
        let cost = mismatch(&[0.02, 0.005], &claims, &m);
        assert!((cost - (2.5 + 2.5)).abs() < 1e-12, "{cost}");
        assert!(!reproduces(&[0.02, 0.005], &claims, &m));
        // every threshold within the tolerance, but a claim fails
        assert!(!reproduces(&[0.01, 0.005], &claims, &m));
        assert!(reproduces(&[0.01, 0.005], &claims[..1], &m));
    }

    #[test]
    fn the_ids_are_the_paper_claims_then_one_control_gain_check_per_mechanism() {
        let ids = claim_ids();
        assert_eq!(ids.len(), ClaimId::ALL.len() + 2);
        assert!(ids[..ClaimId::ALL.len()]
            .iter()
            .all(|id| !id.starts_with(CONTROL_GAIN)));
        assert!(ids[ClaimId::ALL.len()..]
            .iter()
            .all(|id| id.starts_with(CONTROL_GAIN)));
    }
}
