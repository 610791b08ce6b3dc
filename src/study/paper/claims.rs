//! The paper's claims (MODEL.md section 8) and our verdict on each, with
//! the numbers that decide it and, when it fails, the reason found.

use super::case::{CaseOutcome, Circuit, Mechanism};
use crate::sim::signal::ASYMMETRY_THRESHOLD;
use crate::sim::Status;
use std::fmt::Write as _;

/// The claims [`assess`] decides, each with one stable name: the names the
/// README, the calibration's tables and its journal use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClaimId {
    /// Decay rate open < resistor < control, for one mechanism.
    DecayOrder(Mechanism),
    /// The inertial mechanism lowers the frequency.
    InertialLowersFrequency,
    /// Joint 1 swings non-symmetrically in every case.
    Joint1NonSymmetric,
    /// The beam swings non-symmetrically with the inertial mechanism only.
    InertialBeamNonSymmetric,
}

impl ClaimId {
    /// Every claim, in the order [`assess`] returns them.
    pub const ALL: [ClaimId; 5] = [
        ClaimId::DecayOrder(Mechanism::InertiaFree),
        ClaimId::DecayOrder(Mechanism::Inertial),
        ClaimId::InertialLowersFrequency,
        ClaimId::Joint1NonSymmetric,
        ClaimId::InertialBeamNonSymmetric,
    ];

    /// The stable name, e.g. `decay-order-inertial`.
    pub fn as_str(self) -> &'static str {
        match self {
            ClaimId::DecayOrder(Mechanism::InertiaFree) => "decay-order-inertia-free",
            ClaimId::DecayOrder(Mechanism::Inertial) => "decay-order-inertial",
            ClaimId::InertialLowersFrequency => "inertial-lowers-frequency",
            ClaimId::Joint1NonSymmetric => "joint1-non-symmetric",
            ClaimId::InertialBeamNonSymmetric => "inertial-beam-non-symmetric",
        }
    }

    /// The claim of a stable name.
    pub fn parse(name: &str) -> Option<ClaimId> {
        ClaimId::ALL.into_iter().find(|c| c.as_str() == name)
    }
}

/// A claim of the paper and our verdict on it.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// A short stable name, e.g. `decay-order-inertial`.
    pub id: &'static str,
    /// What the paper says.
    pub statement: String,
    /// Whether our runs bear it out.
    pub holds: bool,
    /// The numbers that decide it.
    pub evidence: String,
    /// Why it does not hold, when it does not.
    pub reason: Option<String>,
}

fn f4(v: f64) -> String {
    format!("{v:.4}")
}

fn opt4(v: Option<f64>) -> String {
    v.map(f4).unwrap_or_else(|| "n/a".into())
}

fn signed3(v: f64) -> String {
    format!("{v:+.3}")
}

/// "<", ">" or "=" between two rates.
fn relation(a: Option<f64>, b: Option<f64>) -> &'static str {
    match (a, b) {
        (Some(a), Some(b)) if a < b => "<",
        (Some(a), Some(b)) if a > b => ">",
        (Some(_), Some(_)) => "=",
        _ => "?",
    }
}

fn chain(o: Option<f64>, r: Option<f64>, c: Option<f64>) -> String {
    format!(
        "open {} {} resistor {} {} control {}",
        opt4(o),
        relation(o, r),
        opt4(r),
        relation(r, c),
        opt4(c)
    )
}

/// The paper's first claim for one mechanism: the decay rate grows from the
/// open circuit to the resistor to the control. Decided on
/// `decay_rate_energy` (the primary score); the envelope fit is reported
/// beside it. `other_control` is the other mechanism's control run, quoted
/// for comparison when the claim fails.
pub fn decay_order(
    mechanism: Mechanism,
    open: &CaseOutcome,
    resistor: &CaseOutcome,
    control: &CaseOutcome,
    other_control: Option<&CaseOutcome>,
) -> Claim {
    let (o, r, c) = (
        open.scores.decay_rate_energy,
        resistor.scores.decay_rate_energy,
        control.scores.decay_rate_energy,
    );
    let holds = matches!((o, r, c), (Some(o), Some(r), Some(c)) if o < r && r < c);
    let env = (
        open.scores.decay_rate_envelope,
        resistor.scores.decay_rate_envelope,
        control.scores.decay_rate_envelope,
    );
    let mut evidence = format!(
        "decay_rate_energy {} 1/s (decay_rate_envelope {} 1/s)",
        chain(o, r, c),
        chain(env.0, env.1, env.2)
    );
    if let (Some(r), Some(c)) = (r, c) {
        if r > 0.0 {
            let _ = write!(evidence, "; control/resistor = {:.2}", c / r);
        }
    }
    let reason = (!holds).then(|| decay_reason(open, resistor, control, other_control));
    Claim {
        id: ClaimId::DecayOrder(mechanism).as_str(),
        statement: format!(
            "{} mechanism: the open circuit decays slowly, the resistor damps better, \
             the control damps better still (decay rate open < resistor < control)",
            capitalise(mechanism.label())
        ),
        holds,
        evidence,
        reason,
    }
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().collect::<String>() + c.as_str(),
        None => String::new(),
    }
}

fn pct(part: f64, whole: f64) -> String {
    if whole > 0.0 {
        format!("{:.1} %", 100.0 * part / whole)
    } else {
        "n/a".into()
    }
}

/// Why the decay order fails, from the scores and the energy audit.
fn decay_reason(
    open: &CaseOutcome,
    resistor: &CaseOutcome,
    control: &CaseOutcome,
    other_control: Option<&CaseOutcome>,
) -> String {
    let (o, r, c) = (
        open.scores.decay_rate_energy,
        resistor.scores.decay_rate_energy,
        control.scores.decay_rate_energy,
    );
    let (Some(o), Some(r), Some(c)) = (o, r, c) else {
        return "a decay rate could not be fitted (fewer than two output points in the window)"
            .into();
    };
    if o >= r {
        let s = &resistor.scores;
        return format!(
            "the resistor does not make the beam energy fall faster than the open circuit: \
             its Joule loss D_j = {:.4} J ({} of E(0) = {:.4} J) against the structural loss \
             D_s = {:.4} J",
            s.joule_loss_j,
            pct(s.joule_loss_j, s.initial_energy_j),
            s.initial_energy_j,
            s.structural_loss_j
        );
    }
    debug_assert!(r >= c);
    let (sr, sc) = (&resistor.scores, &control.scores);
    if sc.status != Status::Ok {
        return format!(
            "the control run stopped early (status {}{}), and its rate is fitted over the span it ran",
            sc.status.name(),
            sc.limit_time
                .map(|t| format!(" at t = {t:.3} s"))
                .unwrap_or_default()
        );
    }
    if sc.ramp_starts.is_empty() {
        return "the controller never shortened the arm (no joint-1 swing fell below the \
                threshold while the margin allowed a step), so the control run is the resistor run"
            .into();
    }
    let wa = sc.actuator_work_j;
    let extra_dj = sc.joule_loss_j - sr.joule_loss_j;
    let (er, ec) = (sr.final_energy_j(), sc.final_energy_j());
    let ramps = format!(
        "{} ramp{} from t = {:.3} s to {:.3} s",
        sc.ramp_starts.len(),
        if sc.ramp_starts.len() == 1 { "" } else { "s" },
        sc.ramp_starts[0],
        sc.ramp_starts[sc.ramp_starts.len() - 1]
    );
    let mut s = if wa > extra_dj {
        format!(
            "the arm-length actuator puts energy in: W_a = {wa:.4} J ({} of E(0) = {:.4} J) \
             over {ramps} (before the first ramp the control run is the resistor run), more \
             than the extra Joule loss the ramps bring (D_j = {:.4} J against {:.4} J, \
             {extra_dj:+.4} J); by the energy audit E(T) = E(0) - D_s - D_j + W_a the control \
             run ends with {ec:.4} J against {er:.4} J{}",
            pct(wa, sc.initial_energy_j),
            sc.initial_energy_j,
            sc.joule_loss_j,
            sr.joule_loss_j,
            if er > 0.0 {
                format!(" ({:.1} times as much)", ec / er)
            } else {
                String::new()
            }
        )
    } else {
        format!(
            "the energy audit does not explain it: the actuator work W_a = {wa:.4} J over \
             {ramps} stays below the extra Joule loss {extra_dj:+.4} J and the control run \
             ends with {ec:.4} J against {er:.4} J; the difference lies in how E_b falls over \
             the fitting window [0, {:.3} s]",
            sc.fit_window_end
        )
    };
    let _ = write!(
        s,
        "; the ramps take the least reach margin to {:.2} mm ({:.2} mm without control) and arm 2 \
         to {:.1} mm",
        1e3 * sc.min_reach_margin,
        1e3 * sr.min_reach_margin,
        1e3 * sc.final_l2
    );
    if let Some(other) = other_control {
        let so = &other.scores;
        let _ = write!(
            s,
            ". The shortening is imposed (rheonomic), so the actuator supplies whatever the \
             arms' inertia and the generator demand; the {} control run{} needed W_a = {:.4} J \
             ({} of E(0))",
            other.mechanism.label(),
            if other.mechanism == Mechanism::InertiaFree {
                ", whose arms carry no inertia,"
            } else {
                ""
            },
            so.actuator_work_j,
            pct(so.actuator_work_j, so.initial_energy_j)
        );
    }
    s
}

/// The paper's second claim: the inertial mechanism lowers the frequency.
/// Decided on the first coupled mode of the damped modal analysis and on the
/// frequency observed in the runs, for every circuit where both mechanisms ran.
/// Each pair is (inertia-free, inertial).
pub fn frequency_lowered(pairs: &[(&CaseOutcome, &CaseOutcome)]) -> Claim {
    let mut holds = !pairs.is_empty();
    let mut modal = Vec::new();
    let mut seen = Vec::new();
    for (free, inertial) in pairs {
        let label = free.circuit.label();
        match (free.first_mode, inertial.first_mode) {
            (Some(a), Some(b)) => {
                holds &= b.freq_hz < a.freq_hz;
                modal.push(format!("{label} {:.4} -> {:.4} Hz", a.freq_hz, b.freq_hz));
            }
            _ => {
                holds = false;
                modal.push(format!("{label} n/a"));
            }
        }
        match (free.observed_frequency(), inertial.observed_frequency()) {
            (Some(a), Some(b)) => {
                holds &= b < a;
                seen.push(format!("{label} {a:.3} -> {b:.3} Hz"));
            }
            _ => {
                holds = false;
                seen.push(format!("{label} n/a"));
            }
        }
    }
    let evidence = format!(
        "first coupled mode of the damped modal analysis, inertia-free -> inertial: {}; \
         frequency of w_a in the runs (half-cycles between turning points): {}",
        modal.join(", "),
        seen.join(", ")
    );
    let reason = (!holds).then(|| {
        "in at least one circuit the inertial mechanism's frequency is not below the \
         inertia-free one (or could not be measured)"
            .to_string()
    });
    Claim {
        id: ClaimId::InertialLowersFrequency.as_str(),
        statement: "The inertial mechanism lowers the frequency".into(),
        holds,
        evidence,
        reason,
    }
}

/// The paper's claim that the joint-1 response is non-symmetric in every
/// case: decided on the offset of the joint-1 angle from its equilibrium.
pub fn joint1_non_symmetric(cases: &[CaseOutcome]) -> Claim {
    let mut holds = !cases.is_empty();
    let mut offsets = Vec::new();
    let mut shapes = Vec::new();
    let mut symmetric = Vec::new();
    for c in cases {
        match c.joint1_asymmetry() {
            Some(a) => {
                if !a.is_non_symmetric() {
                    holds = false;
                    symmetric.push(c.name.clone());
                }
                offsets.push(format!("{} {}", c.name, signed3(a.offset)));
                shapes.push(signed3(a.shape));
            }
            None => {
                holds = false;
                symmetric.push(c.name.clone());
                offsets.push(format!("{} n/a", c.name));
                shapes.push("n/a".into());
            }
        }
    }
    let evidence = format!(
        "offset of phi1 from its equilibrium angle (cycle mean minus equilibrium, in half-ranges; \
         non-symmetric when |offset| >= {ASYMMETRY_THRESHOLD}): {}; for reference, the mean \
         against the midpoint of the range: {}",
        offsets.join(", "),
        shapes.join(", ")
    );
    let reason = (!holds).then(|| {
        format!(
            "the joint-1 angle oscillates symmetrically (|offset| < {ASYMMETRY_THRESHOLD}) or \
             has no full cycle in: {}",
            symmetric.join(", ")
        )
    });
    Claim {
        id: ClaimId::Joint1NonSymmetric.as_str(),
        statement: "The joint-1 response is non-symmetric in every case".into(),
        holds,
        evidence,
        reason,
    }
}

/// The paper's claim that the inertial mechanism makes the beam response
/// vertically non-symmetric: every inertial run's attachment node swings
/// about a centre off its rest position, every inertia-free run's does not.
pub fn beam_non_symmetric(cases: &[CaseOutcome]) -> Claim {
    let mut holds = cases.iter().any(|c| c.mechanism == Mechanism::Inertial);
    let mut parts = Vec::new();
    let mut wrong = Vec::new();
    let mut below = true;
    for mech in [Mechanism::Inertial, Mechanism::InertiaFree] {
        let mut items = Vec::new();
        for c in cases.iter().filter(|c| c.mechanism == mech) {
            let a = c.beam_asymmetry();
            let ok = match (mech, a) {
                (Mechanism::Inertial, Some(a)) => {
                    below &= a.offset < 0.0;
                    a.is_non_symmetric()
                }
                (Mechanism::InertiaFree, Some(a)) => !a.is_non_symmetric(),
                (_, None) => false,
            };
            if !ok {
                holds = false;
                wrong.push(c.name.clone());
            }
            items.push(format!(
                "{} {}",
                c.circuit.label(),
                a.map(|a| signed3(a.offset)).unwrap_or_else(|| "n/a".into())
            ));
        }
        if !items.is_empty() {
            parts.push(format!("{}: {}", mech.label(), items.join(", ")));
        }
    }
    let mut evidence = format!(
        "offset of w_a from the rest position w = 0 (cycle mean, in half-ranges; non-symmetric \
         when |offset| >= {ASYMMETRY_THRESHOLD}): {}",
        parts.join("; ")
    );
    if holds && below {
        evidence.push_str(
            "; negative: the inertial beam swings about a centre below its rest position, \
             towards the singular position",
        );
    }
    let reason = (!holds).then(|| {
        format!(
            "these runs contradict it (an inertial run that swings symmetrically, or an \
             inertia-free run that does not): {}",
            wrong.join(", ")
        )
    });
    Claim {
        id: ClaimId::InertialBeamNonSymmetric.as_str(),
        statement: "The inertial mechanism makes the beam response vertically non-symmetric".into(),
        holds,
        evidence,
        reason,
    }
}

/// The case of a mechanism and circuit, if it ran.
pub fn find(cases: &[CaseOutcome], m: Mechanism, c: Circuit) -> Option<&CaseOutcome> {
    cases.iter().find(|x| x.mechanism == m && x.circuit == c)
}

/// Every claim of MODEL.md section 8, in order.
pub fn assess(cases: &[CaseOutcome]) -> Vec<Claim> {
    let mut claims = Vec::new();
    for (mech, other) in [
        (Mechanism::InertiaFree, Mechanism::Inertial),
        (Mechanism::Inertial, Mechanism::InertiaFree),
    ] {
        let get = |c| find(cases, mech, c);
        match (
            get(Circuit::Open),
            get(Circuit::Resistor),
            get(Circuit::Control),
        ) {
            (Some(o), Some(r), Some(c)) => claims.push(decay_order(
                mech,
                o,
                r,
                c,
                find(cases, other, Circuit::Control),
            )),
            _ => claims.push(Claim {
                id: ClaimId::DecayOrder(mech).as_str(),
                statement: format!(
                    "{} mechanism: decay rate open < resistor < control",
                    capitalise(mech.label())
                ),
                holds: false,
                evidence: "not all three circuits ran".into(),
                reason: Some("missing runs".into()),
            }),
        }
    }
    let pairs: Vec<(&CaseOutcome, &CaseOutcome)> = Circuit::ALL
        .iter()
        .filter_map(|&c| {
            Some((
                find(cases, Mechanism::InertiaFree, c)?,
                find(cases, Mechanism::Inertial, c)?,
            ))
        })
        .collect();
    claims.push(frequency_lowered(&pairs));
    claims.push(joint1_non_symmetric(cases));
    claims.push(beam_non_symmetric(cases));
    claims
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn claim_names_read_back() {
        for c in ClaimId::ALL {
            assert_eq!(ClaimId::parse(c.as_str()), Some(c));
        }
        assert_eq!(ClaimId::parse("no-such-claim"), None);
    }
}
