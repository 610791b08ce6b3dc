//! The paper's claims (MODEL.md section 8) checked against our runs.
//!
//! Everything here is a pure function of finished runs: the measures of
//! asymmetry and frequency read off a time series, the verdict on each claim
//! with the numbers that decide it, and the Markdown of the generated
//! `results/paper/README.md`. Running the cases, drawing the figures and
//! writing files happen at the edge (`cli::paper`, `report`).
//!
//! The verdicts never tune anything: a claim that our runs do not bear out
//! is reported as not holding, with the numbers and the reason found.

use crate::cases::Case;
use crate::config::{ControllerKind, Model, Resistance};
use crate::model::dyad::Dyad;
use crate::sim::{ModalReport, Run, Status, Summary, TimeSeries};
use std::fmt::Write as _;

/// The least |offset| (in cycle half-ranges) that counts as a non-symmetric
/// oscillation. A decaying sinusoid, or a linear beam's sum of modes, scores
/// below 0.003; the mechanism's nonlinearity gives several hundredths.
pub const ASYMMETRY_THRESHOLD: f64 = 0.02;

/// A turning point counts once the signal has come back from it by this
/// fraction of its whole range, so ripples of the higher beam modes do not
/// split a swing in two.
pub const TURN_FRACTION: f64 = 0.05;

/// Which dyad a case uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mechanism {
    /// `m_i = J_i = 0`.
    InertiaFree,
    /// The arms have mass and inertia.
    Inertial,
}

impl Mechanism {
    pub fn label(self) -> &'static str {
        match self {
            Mechanism::InertiaFree => "inertia-free",
            Mechanism::Inertial => "inertial",
        }
    }
}

/// The generator circuit and control of a case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Circuit {
    /// Open circuit, no control.
    Open,
    /// Closed on a resistor, no control.
    Resistor,
    /// Closed on a resistor, with the arm-length control.
    Control,
}

impl Circuit {
    pub fn label(self) -> &'static str {
        match self {
            Circuit::Open => "open",
            Circuit::Resistor => "resistor",
            Circuit::Control => "control",
        }
    }

    /// All three, in the paper's order.
    pub const ALL: [Circuit; 3] = [Circuit::Open, Circuit::Resistor, Circuit::Control];
}

/// The scores of a run that the claims and the table use (from `summary.json`).
#[derive(Debug, Clone, PartialEq)]
pub struct CaseScores {
    pub status: Status,
    /// s
    pub limit_time: Option<f64>,
    /// 1/s
    pub decay_rate_energy: Option<f64>,
    /// 1/s
    pub decay_rate_envelope: Option<f64>,
    /// s
    pub settling_time: f64,
    /// m
    pub min_reach_margin: f64,
    /// m
    pub final_l2: f64,
    /// Total energy E(0), J.
    pub initial_energy_j: f64,
    /// D_s at the end, J.
    pub structural_loss_j: f64,
    /// D_j at the end, J.
    pub joule_loss_j: f64,
    /// W_a at the end, J.
    pub actuator_work_j: f64,
    /// s
    pub ramp_starts: Vec<f64>,
    /// End of the fitting window t_w, s.
    pub fit_window_end: f64,
    /// s
    pub end_time: f64,
}

impl Default for CaseScores {
    fn default() -> Self {
        CaseScores {
            status: Status::Ok,
            limit_time: None,
            decay_rate_energy: None,
            decay_rate_envelope: None,
            settling_time: 0.0,
            min_reach_margin: 0.0,
            final_l2: 0.0,
            initial_energy_j: 0.0,
            structural_loss_j: 0.0,
            joule_loss_j: 0.0,
            actuator_work_j: 0.0,
            ramp_starts: Vec::new(),
            fit_window_end: 0.0,
            end_time: 0.0,
        }
    }
}

impl From<&Summary> for CaseScores {
    fn from(s: &Summary) -> Self {
        CaseScores {
            status: s.status,
            limit_time: s.limit_time,
            decay_rate_energy: s.decay_rate_energy,
            decay_rate_envelope: s.decay_rate_envelope,
            settling_time: s.settling_time.unwrap_or(s.end_time),
            min_reach_margin: s.min_reach_margin,
            final_l2: s.final_l2,
            initial_energy_j: s.initial_energy_j,
            structural_loss_j: s.structural_loss_j,
            joule_loss_j: s.joule_loss_j,
            actuator_work_j: s.actuator_work_j,
            ramp_starts: s.ramp_starts.clone(),
            fit_window_end: s.fit_window_end,
            end_time: s.end_time,
        }
    }
}

impl CaseScores {
    /// The energy left at the end by the audit, `E(0) - D_s - D_j + W_a`, J.
    pub fn final_energy_j(&self) -> f64 {
        self.initial_energy_j - self.structural_loss_j - self.joule_loss_j + self.actuator_work_j
    }
}

/// The first oscillatory mode of the damped modal analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstMode {
    /// Natural frequency |lambda| / 2 pi, Hz.
    pub freq_hz: f64,
    pub damping_ratio: f64,
}

/// One finished case, with what the claims need besides its run.
#[derive(Debug, Clone)]
pub struct CaseOutcome {
    pub name: String,
    /// One line about the case.
    pub about: String,
    pub mechanism: Mechanism,
    pub circuit: Circuit,
    pub series: TimeSeries,
    pub scores: CaseScores,
    /// The equilibrium joint-1 angle (beam at rest, arm 2 as long as it is
    /// then) at each output time, rad.
    pub phi1_rest: Vec<f64>,
    pub first_mode: Option<FirstMode>,
}

impl CaseOutcome {
    /// Asymmetry of the joint-1 angle about its equilibrium.
    pub fn joint1_asymmetry(&self) -> Option<Asymmetry> {
        asymmetry(&self.series.t, &self.series.phi1, Some(&self.phi1_rest))
    }

    /// Asymmetry of the attachment-node displacement about the beam's rest
    /// position `w = 0` (displacements are measured from the static
    /// equilibrium, MODEL.md section 1).
    pub fn beam_asymmetry(&self) -> Option<Asymmetry> {
        asymmetry(&self.series.t, &self.series.w_attach, None)
    }

    /// The frequency of the attachment-node oscillation, Hz.
    pub fn observed_frequency(&self) -> Option<f64> {
        observed_frequency(&self.series.t, &self.series.w_attach)
    }
}

/// A turning point of a signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Turn {
    Max,
    Min,
}

/// The alternating maxima and minima of `x` that stand out: a turning
/// point counts once the signal has come back from it by more than
/// `fraction` of the whole range of `x`. The first sample is one when the
/// signal moves away from it (a run released from rest starts at one); the
/// last extreme is not, since the signal never comes back from it.
/// Returns (sample index, kind).
pub fn turning_points(x: &[f64], fraction: f64) -> Vec<(usize, Turn)> {
    let mut out = Vec::new();
    if x.len() < 3 || x.iter().any(|v| !v.is_finite()) {
        return out;
    }
    let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let eps = fraction * (hi - lo);
    if eps <= 0.0 || eps.is_nan() {
        return out;
    }
    // +1 rising (looking for a maximum), -1 falling, 0 not yet known
    let mut dir = 0i8;
    let (mut imax, mut imin) = (0usize, 0usize);
    for i in 1..x.len() {
        if dir >= 0 && x[i] > x[imax] {
            imax = i;
        }
        if dir <= 0 && x[i] < x[imin] {
            imin = i;
        }
        if dir >= 0 && x[imax] - x[i] > eps {
            out.push((imax, Turn::Max));
            dir = -1;
            imin = i;
        } else if dir <= 0 && x[i] - x[imin] > eps {
            out.push((imin, Turn::Min));
            dir = 1;
            imax = i;
        }
    }
    out
}

/// How far an oscillation is from symmetric, measured cycle by cycle.
///
/// A cycle runs from one turning point to the next of the same kind
/// (maximum to maximum, or minimum to minimum; both families are used and
/// averaged, which cancels the bias of a decaying amplitude to first order).
/// Over each cycle, with `d = x - rest`: `mean` is the time mean of `d`,
/// `mid` the midpoint of its range (the two bounding turns averaged, and the
/// opposite turn between them), `half` its half-range. Summed over the
/// cycles of a family, each measure is a ratio of sums, so large swings weigh
/// more than small ones.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Asymmetry {
    /// `sum(mean) / sum(half)`: where the oscillation is centred against its
    /// rest value, in half-ranges. 0 for an oscillation symmetric about its
    /// rest value; negative when it swings about a centre below it.
    pub offset: f64,
    /// `sum(mean - mid) / sum(half)`: the mean against the midpoint of the
    /// range, in half-ranges. 0 for a shape symmetric about its own centre,
    /// blind to a shifted centre.
    pub shape: f64,
    /// Cycles measured (both families).
    pub cycles: usize,
}

impl Asymmetry {
    /// Whether the offset says non-symmetric (|offset| >= [`ASYMMETRY_THRESHOLD`]).
    pub fn is_non_symmetric(&self) -> bool {
        self.offset.abs() >= ASYMMETRY_THRESHOLD
    }
}

/// The [`Asymmetry`] of `x(t)` about `rest` (per sample; `None`: 0).
/// `None` when the signal has no complete cycle.
pub fn asymmetry(t: &[f64], x: &[f64], rest: Option<&[f64]>) -> Option<Asymmetry> {
    let n = t.len().min(x.len());
    let d: Vec<f64> = (0..n)
        .map(|k| x[k] - rest.and_then(|r| r.get(k).copied()).unwrap_or(0.0))
        .collect();
    let turns = turning_points(&d, TURN_FRACTION);
    let mut offsets = Vec::new();
    let mut shapes = Vec::new();
    let mut cycles = 0;
    for kind in [Turn::Max, Turn::Min] {
        let (mut s_mean, mut s_shape, mut s_half) = (0.0, 0.0, 0.0);
        for j in 0..turns.len().saturating_sub(2) {
            let (a, ka) = turns[j];
            let (m, _) = turns[j + 1];
            let (b, _) = turns[j + 2];
            if ka != kind || b <= a {
                continue;
            }
            let mut area = 0.0;
            for k in a..b {
                area += 0.5 * (d[k] + d[k + 1]) * (t[k + 1] - t[k]);
            }
            let mean = area / (t[b] - t[a]);
            let outer = 0.5 * (d[a] + d[b]);
            let inner = d[m];
            s_mean += mean;
            s_shape += mean - 0.5 * (outer + inner);
            s_half += 0.5 * (outer - inner).abs();
            cycles += 1;
        }
        if s_half > 0.0 {
            offsets.push(s_mean / s_half);
            shapes.push(s_shape / s_half);
        }
    }
    if offsets.is_empty() {
        return None;
    }
    let avg = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    Some(Asymmetry {
        offset: avg(&offsets),
        shape: avg(&shapes),
        cycles,
    })
}

/// The oscillation frequency of `x(t)` about zero from its turning points:
/// half-cycles counted over the time between the first and the last, Hz.
pub fn observed_frequency(t: &[f64], x: &[f64]) -> Option<f64> {
    let turns = turning_points(x, TURN_FRACTION);
    if turns.len() < 3 {
        return None;
    }
    let t0 = t[turns[0].0];
    let t1 = t[turns[turns.len() - 1].0];
    (t1 > t0).then(|| (turns.len() - 1) as f64 / (2.0 * (t1 - t0)))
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
        id: match mechanism {
            Mechanism::InertiaFree => "decay-order-inertia-free",
            Mechanism::Inertial => "decay-order-inertial",
        },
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
            status_word(sc.status),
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

fn status_word(s: Status) -> &'static str {
    s.name()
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
        id: "inertial-lowers-frequency",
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
        id: "joint1-non-symmetric",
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
        id: "inertial-beam-non-symmetric",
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
                id: match mech {
                    Mechanism::InertiaFree => "decay-order-inertia-free",
                    Mechanism::Inertial => "decay-order-inertial",
                },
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

/// A figure as the README lists it.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureEntry {
    /// The paper's figure, e.g. "Fig. 8", or "-" for one of ours.
    pub paper: String,
    pub caption: String,
    /// Path relative to the README, without extension (`.png` and `.svg` exist).
    pub stem: String,
}

fn status_cell(s: &CaseScores) -> String {
    match (s.status, s.limit_time) {
        (Status::Limit, Some(t)) => format!("limit at {t:.3} s"),
        (st, _) => status_word(st).into(),
    }
}

/// The Markdown table of the cases.
pub fn case_table(cases: &[CaseOutcome]) -> String {
    let mut s = String::new();
    s.push_str(
        "| case | status | decay_rate_energy (1/s) | decay_rate_envelope (1/s) | settling_time (s) \
         | min_reach_margin (mm) | final_l2 (mm) | first mode (Hz) | damping ratio | \
         W_a (J) | ramps | phi1 offset | w_a offset |\n",
    );
    s.push_str("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for c in cases {
        let sc = &c.scores;
        let off = |a: Option<Asymmetry>| a.map(|a| signed3(a.offset)).unwrap_or("n/a".into());
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.3} | {:.3} | {:.1} | {} | {} | {:.4} | {} | {} | {} |",
            c.name,
            status_cell(sc),
            opt4(sc.decay_rate_energy),
            opt4(sc.decay_rate_envelope),
            sc.settling_time,
            1e3 * sc.min_reach_margin,
            1e3 * sc.final_l2,
            c.first_mode
                .map(|m| f4(m.freq_hz))
                .unwrap_or_else(|| "n/a".into()),
            c.first_mode
                .map(|m| format!("{:.5}", m.damping_ratio))
                .unwrap_or_else(|| "n/a".into()),
            sc.actuator_work_j,
            sc.ramp_starts.len(),
            off(c.joint1_asymmetry()),
            off(c.beam_asymmetry()),
        );
    }
    s
}

/// One Markdown list item per claim.
pub fn claim_lines(claims: &[Claim]) -> String {
    let mut s = String::new();
    for c in claims {
        let _ = write!(
            s,
            "- **{}.** {}. *Numbers:* {}.",
            if c.holds { "Holds" } else { "Does not hold" },
            c.statement,
            c.evidence
        );
        if let Some(r) = &c.reason {
            let _ = write!(s, " *Why not:* {r}.");
        }
        s.push('\n');
    }
    s
}

/// The generated `results/paper/README.md`.
pub fn readme(
    cases: &[CaseOutcome],
    claims: &[Claim],
    figures: &[FigureEntry],
    overview: &str,
) -> String {
    let mut s = String::new();
    let held = claims.iter().filter(|c| c.holds).count();
    let _ = write!(
        s,
        "# The paper's six tests, reproduced\n\n\
         Generated by `vamp paper`; do not edit by hand. It runs the six cases of MODEL.md \
         section 8 with MODEL.md's defaults (nothing here is tuned to make a claim pass), \
         writes each case's time series and summary, draws the figures and checks the \
         paper's claims. To regenerate it:\n\n\
         ```sh\ncargo run --release -- paper --out results/paper\n```\n\n\
         - [Overview figure](#overview)\n- [Claims](#claims): {held} of {} hold\n\
         - [Cases](#cases): the table of scores\n- [Figures](#figures)\n\
         - [How the numbers are measured](#how-the-numbers-are-measured)\n\n",
        claims.len()
    );
    let _ = write!(
        s,
        "## Overview\n\n![Overview: the three circuits of each mechanism]({overview}.png)\n\n\
         The three circuits overlaid for each mechanism: the attachment-node displacement \
         (top) and the beam energy on a log scale (bottom), where a straight line is an \
         exponential decay and ln E_b falls at twice the decay rate. ([SVG]({overview}.svg))\n\n"
    );
    let _ = write!(s, "## Claims\n\n{}\n", claim_lines(claims));
    let _ = write!(
        s,
        "## Cases\n\n{}\n\
         Status, decay rates, settling time, least reach margin and final arm length are the \
         run's scores (MODEL.md section 7, in each case's `summary.json`); the first mode and \
         its damping ratio come from the damped modal analysis about the rest state (for the \
         control cases, at the initial arm length); W_a is the actuator work on the arm \
         length and ramps the number of arm-length ramps; the two offsets are the \
         asymmetry measures below.\n\n",
        case_table(cases)
    );
    s.push_str("| case | about | files |\n|---|---|---|\n");
    for c in cases {
        let _ = writeln!(
            s,
            "| {0} | {1} | [timeseries.csv]({0}/timeseries.csv), [summary.json]({0}/summary.json), [model.toml]({0}/model.toml) |",
            c.name, c.about
        );
    }
    s.push_str("\n## Figures\n\n| paper | figure | files |\n|---|---|---|\n");
    for f in figures {
        let _ = writeln!(
            s,
            "| {} | {} | [PNG]({2}.png), [SVG]({2}.svg) |",
            f.paper, f.caption, f.stem
        );
    }
    let _ = write!(
        s,
        "\n## How the numbers are measured\n\n\
         - **Decay order.** Decided on `decay_rate_energy`, the primary score: minus half the \
         slope of the least-squares line through ln E_b over the fitting window. \
         `decay_rate_envelope` is quoted beside it.\n\
         - **Frequency.** The first oscillatory mode of the damped modal analysis, and the \
         frequency seen in the run: half-cycles of w_a between its first and last turning \
         points.\n\
         - **Asymmetry.** The signal is cut into cycles at its turning points (a turning point \
         counts once the signal has come back from it by {turn:.0} % of its whole range, so \
         ripples of the higher beam modes do not split a swing); a cycle runs from a maximum \
         to the next maximum, or from a minimum to the next minimum, and both families are \
         averaged, which cancels a decaying amplitude to first order. The **offset** is the \
         time mean of the signal over each cycle minus its rest value (the equilibrium \
         joint-1 angle for the arm length at that time; w = 0 for the beam), summed over the \
         cycles and divided by the summed half-ranges: 0 for an oscillation symmetric about \
         its rest value, negative for one centred below it. A response is called \
         non-symmetric when |offset| >= {thr}. A sinusoid decaying as fast as any case here, or \
         the linear beam alone (inertia-free dyad, open circuit), scores below 0.003. The claims quote, for \
         reference, the mean against the midpoint of each cycle's range too; that measure is \
         blind to a shifted centre and counts the linear beam's own second-mode content \
         (its second frequency is four times its first) as asymmetry, so it decides nothing.\n",
        turn = 100.0 * TURN_FRACTION,
        thr = ASYMMETRY_THRESHOLD,
    );
    s
}

/// Which dyad and circuit a model has.
pub fn classify(model: &Model) -> (Mechanism, Circuit) {
    let m = &model.mechanism;
    let mechanism = if m.mass.iter().chain(&m.inertia).all(|&v| v == 0.0) {
        Mechanism::InertiaFree
    } else {
        Mechanism::Inertial
    };
    let circuit = match (model.generator.resistance, model.controller.kind) {
        (Resistance::Open, _) => Circuit::Open,
        (_, ControllerKind::None) => Circuit::Resistor,
        (_, ControllerKind::RangeThreshold) => Circuit::Control,
    };
    (mechanism, circuit)
}

/// The equilibrium joint-1 angle (beam at rest, `w_a = 0`) for each arm-2
/// length of a run, rad; NaN where the arms cannot reach.
pub fn equilibrium_phi1(model: &Model, l2: &[f64]) -> Vec<f64> {
    let m = &model.mechanism;
    let h = model.beam.length / model.beam.elements as f64;
    let x_a = (m.attach_node - 1) as f64 * h;
    let dyad = Dyad::new(m, x_a);
    let mut last: Option<(f64, f64)> = None;
    l2.iter()
        .map(|&l| match last {
            Some((ll, v)) if ll == l => v,
            _ => {
                let v = dyad
                    .pose([x_a, 0.0], l)
                    .map(|p| p.phi1())
                    .unwrap_or(f64::NAN);
                last = Some((l, v));
                v
            }
        })
        .collect()
}

/// What the claims need from one finished case.
pub fn outcome(case: &Case, model: &Model, run: &Run, modes: &ModalReport) -> CaseOutcome {
    let (mechanism, circuit) = classify(model);
    CaseOutcome {
        name: case.name.into(),
        about: case.about.into(),
        mechanism,
        circuit,
        phi1_rest: equilibrium_phi1(model, &run.series.l2),
        series: run.series.clone(),
        scores: CaseScores::from(&run.summary),
        first_mode: modes.damped.first().map(|m| FirstMode {
            freq_hz: m.freq_hz,
            damping_ratio: m.damping_ratio,
        }),
    }
}
